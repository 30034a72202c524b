"""The AV planners as driver policies: ``tactical``, ``tactical_long``, ``hierarchical_3d/4d``.

Each step the ego replans receding-horizon with :class:`~hgtp_sumo.tactical.planner.TacticalPlanner`
in its scene (:mod:`hgtp_sumo.scene`): the *partner* it plays the game with -- the driver's
``human`` id when given, else chosen by the rule of :mod:`hgtp_sumo.scene.partner` (with
hysteresis; settings ``partner:``) -- and the K nearest other cars (``tactical.others``) with
their predictions, in both cars' rewards. The ego is the tactical ``leader``, the partner the
``follower``. The command is the first step of the plan; it carries the plan, the prediction of
the partner (``predictions[partner_id]``, what the ``follower`` human executes and the
``optimizer`` human is *not* told), the replan diagnostics and the partner's id
(``ReplanInfo.partner``, the episode's ``partner`` column). Hierarchical planners add the
strategic terminal value of a table from :func:`hgtp_sumo.strategic.cache.get_or_build`, loaded
once when the policy is built (never per step). With no partner the ego drives alone: no pair
terms, no terminal value, the others still in its reward (no phantom car).
"""

from __future__ import annotations

import dataclasses
import math
from types import MappingProxyType

import numpy as np

from ..config.drivers import DEFAULT_PARTNER_WINDOW_M, PartnerConfig, PlannerDriver
from ..config.scenario import Scenario, VehicleConfig
from ..config.tactical import TacticalConfig
from ..road import Road
from ..scene.model import Scene, build_scene
from ..scene.partner import PartnerSelector
from ..tactical.planner import PlanResult, TacticalPlanner
from ..tactical.problem import TerminalValue
from ..types import Command, Observation, Plan, VehicleState
from .faults import PLANNER_FAULT


def half_lane_m(road: Road) -> float:
    """Half the mean lane width of ``road`` [m] (the scene's "same lane" distance)."""
    return 0.5 * float(np.mean(road.lane_widths_m))


def state_array(st: VehicleState) -> np.ndarray:
    """``[s, d, heading, speed]`` (4,) of an observed vehicle."""
    return np.array([st.s_m, st.d_m, st.heading_rad, st.speed_mps])


def command_from_plan(vehicle_id: str, t0_s: float, sim_dt_s: float, plan_dt_s: float, controls: np.ndarray,
                      states: np.ndarray, predictions: dict[str, Plan], replan) -> Command:
    """The command for t0 + sim_dt from a plan (states (M+1, >=4), controls (M, 2))."""
    plan = Plan(vehicle_id, t0_s, plan_dt_s, np.ascontiguousarray(states[:, :4]), np.ascontiguousarray(controls))
    nxt = states[1, :4] if abs(sim_dt_s - plan_dt_s) < 1e-12 else plan.state_at(t0_s + sim_dt_s)
    return Command(float(nxt[0]), float(nxt[1]), float(nxt[2]), max(float(nxt[3]), 0.0),
                   float(controls[0, 1]), float(controls[0, 0]), plan, MappingProxyType(predictions), replan)


class PlannerPolicy:
    """An AV planner (see module docstring); built by the registry with :meth:`from_config`.

    The base of every planner: it drives any :class:`~hgtp_sumo.config.drivers.PlannerDriver`
    (with the terminal value of the driver's ``value_table()`` when it has one). A planner that
    plans differently subclasses it and overrides :meth:`from_config` and :meth:`act` (as
    :class:`~hgtp_sumo.policies.adaptive.AdaptivePlannerPolicy` does), keeping the replan
    (:meth:`act_with_partner`), the partner choice, the fault hook and the safety envelope's
    ``executed`` hook."""

    driven_by_sumo = False

    def __init__(self, vehicle_id: str, kind: str, tactical: TacticalConfig, terminal: TerminalValue | None = None,
                 human_id: str | None = None, partner: PartnerConfig | None = None):
        self.vehicle_id = vehicle_id
        self.kind = kind
        self.tactical = tactical
        self.terminal = terminal
        self.human_id = human_id
        self.partner_cfg = (partner or PartnerConfig()).with_window(*DEFAULT_PARTNER_WINDOW_M)
        self.planner: TacticalPlanner | None = None
        self.selector: PartnerSelector | None = None
        self.last: PlanResult | None = None
        self.scene: Scene | None = None
        self._last_t: float | None = None
        self._dt = 0.1
        self._speed_limits: tuple = ()
        self._next_speed = (math.inf, 0.0)
        #: Until when [s] the lanes right (index 0) and left (1) of the ego's lane are closed to it.
        self._closed_until = [-math.inf, -math.inf]

    @classmethod
    def from_config(cls, vehicle: VehicleConfig, scenario: Scenario, cache_dir=None) -> "PlannerPolicy":
        """Build from a planner driver config; hierarchical types load (or solve once) their table."""
        drv = vehicle.driver
        if not isinstance(drv, PlannerDriver):
            raise TypeError(f"vehicle '{vehicle.id}': expected a planner driver, got {type(drv).__name__}")
        terminal = None
        table = drv.value_table()
        if table is not None:
            from ..strategic.cache import get_or_build

            terminal = TerminalValue.from_table(get_or_build(table, cache_dir))
        return cls(vehicle.id, drv.type, drv.tactical, terminal, drv.human, drv.partner)

    def set_speed_limits(self, max_speed_mps: float, leader_goal=None, follower_goal=None) -> None:
        """The vehicle's own speeds for every planner built from now on
        (:meth:`TacticalPlanner.set_speed_limits`): its top speed, a hard bound of its plans, and
        the goal-speed rules of both cars (a vehicle taken over from the user's simulation)."""
        self._speed_limits = (max_speed_mps, leader_goal, follower_goal)
        if self.planner is not None:
            self.planner.set_speed_limits(*self._speed_limits)

    def reset(self, road: Road, dt_s: float, seed: int) -> None:
        # Building the planner compiles/loads its kernels (warm-up) outside any replan deadline.
        self.planner = TacticalPlanner(self.tactical, road, self.terminal)
        if self._speed_limits:
            self.planner.set_speed_limits(*self._speed_limits)
        self.selector = PartnerSelector(self.partner_cfg, road, self.human_id)
        self._road = road
        self._half_lane = half_lane_m(road)
        self._dt = float(dt_s)
        self._last_t = None
        self.last = None
        self.scene = None
        self._closed_until = [-math.inf, -math.inf]

    def inject_fault(self, kind: str) -> None:
        """Scenario fault hook: the next replan's optimiser returns NaN, raises or overruns."""
        if self.planner is None:
            raise RuntimeError("inject_fault before reset")
        self.planner.inject_fault(PLANNER_FAULT[kind])

    def executed(self, cmd: Command) -> None:
        """Hook of the safety envelope: ``cmd`` replaced this planner's last command. The next
        replan warm-starts from the envelope's response plan (shifted by the elapsed steps as
        usual), not from the plan that was not executed."""
        if self.planner is not None and cmd.plan is not None and cmd.plan.controls.shape[0] > 0:
            self.planner.set_leader_warm_start(cmd.plan.controls)

    @property
    def accel_max_mps2(self) -> float:
        """The most the planner's plans accelerate [m/s^2] (its vehicle model's bound)."""
        return float(self.tactical.vehicle.accel_max_mps2)

    def limit_next_speed(self, speed_mps: float, within_s: float) -> None:
        """Hook of the safety envelope: the next replan's plan is at most ``speed_mps`` [m/s] fast
        after ``within_s`` [s] (the envelope's longitudinal bound for the step it checks,
        :meth:`~hgtp_sumo.safety.envelope.SafetyEnvelope.safe_speed_mps`; ``inf``: none), for
        that replan only (:meth:`TacticalPlanner.limit_next_speed`)."""
        self._next_speed = (float(speed_mps), float(within_s))

    def refused_lane_change(self, side: float, until_s: float) -> None:
        """Hook of the safety envelope: it refused a lane change toward ``side`` (> 0 left, < 0
        right); until ``until_s`` [s] the planner keeps out of the lanes on that side of the lane
        it is in (:meth:`TacticalPlanner.fence_next`), rather than try again at every step."""
        k = 1 if side > 0.0 else 0
        self._closed_until[k] = max(self._closed_until[k], float(until_s))

    def _fence(self, obs: Observation) -> None:
        """The next replan's lateral fence: the border of the ego's lane on each closed side."""
        left, right = obs.time_s < self._closed_until[1], obs.time_s < self._closed_until[0]
        me = obs.vehicles.get(self.vehicle_id)
        if not (left or right) or me is None or not math.isfinite(me.s_m + me.d_m):
            return
        lanes = self._road.lanes_near(me.s_m, me.d_m)
        j = lanes.lane_of(me.d_m, clamp=True)
        c, w = float(lanes.centers_m[j]), float(lanes.widths_m[j])
        self.planner.fence_next(c - 0.5 * w if right else -math.inf, c + 0.5 * w if left else math.inf)

    def choose_partner(self, obs: Observation) -> str | None:
        """The partner for this replan (the ``human`` id, else the rule of :mod:`hgtp_sumo.scene.partner`);
        None where the road has one lane at the ego's ``s``: there is no game to play (no lane
        to pass in), the ego keeps its lane and follows the cars ahead (they stay in its reward as
        the scene's other cars)."""
        if self.selector is None:
            raise RuntimeError(f"policy of '{self.vehicle_id}' used before reset")
        partner = self.selector.choose(obs, self.vehicle_id)
        if partner is not None and self._road.min_lanes < 2:
            ego = obs.vehicles.get(self.vehicle_id)
            if ego is not None and self._road.lanes_at(ego.s_m).n_lanes < 2:
                return None
        return partner

    def act(self, obs: Observation) -> Command:
        return self.act_with_partner(obs, self.choose_partner(obs))

    def act_with_partner(self, obs: Observation, partner_id: str | None) -> Command:
        """One replan in the scene of ``obs`` with ``partner_id`` (None: alone)."""
        if self.planner is None:
            raise RuntimeError(f"policy of '{self.vehicle_id}' used before reset")
        pdt = self.tactical.dt_s
        scene = build_scene(obs, self.vehicle_id, partner_id, self.tactical.others, self.tactical.horizon_steps, pdt,
                            self._half_lane)
        self.scene = scene
        shift = 1 if self._last_t is None else max(int(round((obs.time_s - self._last_t) / pdt)), 0)
        self._fence(obs)
        if self._next_speed[0] < math.inf:
            self.planner.limit_next_speed(*self._next_speed)
            self._next_speed = (math.inf, 0.0)
        r = self.planner.plan_scene(scene, shift=shift)
        self._last_t = obs.time_s
        self.last = r
        preds: dict[str, Plan] = {}
        pid = scene.partner_id
        if pid is not None:
            preds[pid] = Plan(pid, obs.time_s, pdt, np.ascontiguousarray(r.follower_states[:, :4]),
                              np.ascontiguousarray(r.follower_controls))
        # the scene's other cars go into the log beside the partner (EpisodeLog.others)
        info = dataclasses.replace(r.replan_info(), others=scene.other_ids)
        return command_from_plan(self.vehicle_id, obs.time_s, obs.dt_s, pdt, r.leader_controls, r.leader_states,
                                 preds, info)
