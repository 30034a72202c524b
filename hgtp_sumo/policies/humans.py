"""Model-driven humans: ``optimizer``, ``follower`` and ``boltzmann`` (Fisac et al. 2019, Sec. V).

All three act after the ego in each step and read its command from ``obs.commands[obs.ego_id]``.

- ``optimizer`` -- the paper's simulated human: her own tactical optimiser (the ``follower``
  rewards of her :class:`~hgtp_sumo.config.tactical.TacticalConfig`, no strategic term) that
  best-responds to the AV's *actual* plan over her horizon (accurate short-term knowledge). The
  AV's plan controls are used for her M steps (padded with the last control; when the AV has no
  plan, e.g. a scripted ego, it is assumed to keep its speed). The other cars of her scene (the
  ``tactical.others`` nearest to her, with their predictions, :mod:`hgtp_sumo.scene`) are in her
  reward too, so she avoids them as the AV does. The ego is the partner of her scene, logged as
  her ``partner`` (older logs have '' there).
- ``follower`` -- executes exactly the AV's prediction of her (``predictions[her id]``): the human
  who adapts to the AV's plan (the AV's game puts the other cars in her reward too). Without a
  prediction (she is not the AV's partner) she keeps her lane and speed, braking for the other
  cars ahead by the rule of :mod:`hgtp_sumo.policies.avoid` (and back to her start speed after).
- ``boltzmann`` -- every ``period_s`` samples her strategic action from the strategic model's
  ``P(a_H | s, a_A)`` (``ValueTable.follower_action_probs``) at the current strategic state, for
  the AV's current strategic action (the action nearest to the AV's planned lateral rate and
  acceleration, or the table's Stackelberg action when the AV has no plan). The sampled lateral
  rate ``w`` and acceleration ``a`` are tracked by first-order lags
  (``d' <- d' + (w - d') dt / tau_lat``, ``a_cur <- a_cur + (a - a_cur) dt / tau_acc``), the
  lateral position kept between the outer lane centres at her s. Her generator is seeded per episode
  from the episode seed and her id, so a scenario and seed give one trajectory. The other cars
  (not the ego) cap her acceleration and stop a lateral move into an occupied lane
  (:mod:`hgtp_sumo.policies.avoid`).
"""

from __future__ import annotations

import dataclasses
import math
import zlib
from types import MappingProxyType

import numpy as np

from ..config.drivers import AvoidConfig, BoltzmannHumanDriver, FollowerHumanDriver, OptimizerHumanDriver
from ..config.scenario import Scenario, VehicleConfig
from ..config.tactical import TacticalConfig
from ..road import Road
from ..tactical.inits import initial_plan
from ..tactical.planner import PlanResult, TacticalPlanner
from ..types import Command, Observation, Plan
from ..scene.model import build_scene
from .avoid import accel_cap, lane_blocked
from .faults import PLANNER_FAULT
from .planners import command_from_plan, half_lane_m, state_array

_NONE = MappingProxyType({})


def _keep_lane(obs: Observation, vehicle_id: str) -> Command:
    me = obs.vehicles[vehicle_id]
    return Command(me.s_m + me.speed_mps * obs.dt_s, me.d_m, 0.0, me.speed_mps, 0.0, 0.0, None, _NONE, None)


def _plan_controls(plan: Plan | None, M: int, dt_s: float) -> np.ndarray | None:
    """The first M controls of ``plan`` (padded with its last), or None if it has none usable."""
    if plan is None or plan.controls.ndim != 2 or plan.controls.shape[0] == 0 or abs(plan.dt_s - dt_s) > 1e-9:
        return None
    U = np.asarray(plan.controls, dtype=np.float64)
    if U.shape[0] >= M:
        return np.ascontiguousarray(U[:M])
    return np.vstack([U, np.repeat(U[-1:], M - U.shape[0], axis=0)])


class OptimizerHuman:
    """The ``optimizer`` human (module docstring)."""

    driven_by_sumo = False

    def __init__(self, vehicle_id: str, tactical: TacticalConfig):
        self.vehicle_id = vehicle_id
        self.tactical = tactical
        self.planner: TacticalPlanner | None = None
        self.last: PlanResult | None = None

    @classmethod
    def from_config(cls, vehicle: VehicleConfig, scenario: Scenario) -> "OptimizerHuman":
        drv = vehicle.driver
        if not isinstance(drv, OptimizerHumanDriver):
            raise TypeError(f"vehicle '{vehicle.id}': expected an optimizer driver, got {type(drv).__name__}")
        return cls(vehicle.id, drv.tactical)

    def reset(self, road: Road, dt_s: float, seed: int) -> None:
        self.planner = TacticalPlanner(self.tactical, road, None)
        self.last = None
        self._half_lane = half_lane_m(road)

    def inject_fault(self, kind: str) -> None:
        """Scenario fault hook (see :mod:`hgtp_sumo.policies.faults`)."""
        if self.planner is None:
            raise RuntimeError("inject_fault before reset")
        self.planner.inject_fault(PLANNER_FAULT[kind])

    def act(self, obs: Observation) -> Command:
        if self.planner is None:
            raise RuntimeError(f"policy of '{self.vehicle_id}' used before reset")
        ego_id = obs.ego_id
        if ego_id == self.vehicle_id or ego_id not in obs.vehicles:
            return _keep_lane(obs, self.vehicle_id)
        me = state_array(obs.vehicles[self.vehicle_id])
        ego = state_array(obs.vehicles[ego_id])
        M, dt = self.tactical.horizon_steps, self.tactical.dt_s
        cmd = obs.commands.get(ego_id)
        UL = _plan_controls(cmd.plan if cmd is not None else None, M, dt)
        if UL is None:
            UL = initial_plan("keep_speed", self.planner.model, M, ego)
        scene = build_scene(obs, self.vehicle_id, ego_id, self.tactical.others, M, dt, self._half_lane)
        r = self.planner.respond(ego, me, UL, others=scene.predictions)
        self.last = r
        return command_from_plan(self.vehicle_id, obs.time_s, obs.dt_s, dt, r.follower_controls, r.follower_states,
                                 {}, dataclasses.replace(r.replan_info(), partner=scene.partner_id or "",
                                                         others=scene.other_ids))


class FollowerHuman:
    """The ``follower`` human (module docstring)."""

    driven_by_sumo = False

    def __init__(self, vehicle_id: str, avoid: AvoidConfig | None = None, start_speed_mps: float | None = None):
        self.vehicle_id = vehicle_id
        self.avoid = avoid or AvoidConfig()
        self.start_speed_mps = start_speed_mps

    @classmethod
    def from_config(cls, vehicle: VehicleConfig, scenario: Scenario) -> "FollowerHuman":
        if not isinstance(vehicle.driver, FollowerHumanDriver):
            raise TypeError(f"vehicle '{vehicle.id}': expected a follower driver, got {type(vehicle.driver).__name__}")
        return cls(vehicle.id, vehicle.driver.avoid, vehicle.start.speed_mps)

    def reset(self, road: Road, dt_s: float, seed: int) -> None:
        self._half_lane = half_lane_m(road)
        self._braked = False

    def _keep_lane_avoiding(self, obs: Observation) -> Command:
        """Keep lane and speed; brake for another car ahead, back to the start speed after."""
        me = obs.vehicles[self.vehicle_id]
        cap = accel_cap(obs, self.vehicle_id, me.d_m, self._half_lane, self.avoid) if len(obs.vehicles) > 2 else math.inf
        v0 = self.start_speed_mps if self.start_speed_mps is not None else me.speed_mps
        if cap == math.inf and not (self._braked and me.speed_mps < v0):
            return _keep_lane(obs, self.vehicle_id)
        dt = obs.dt_s
        a_free = min(max((v0 - me.speed_mps) / dt, -self.avoid.comfort_decel_mps2), self.avoid.accel_mps2)
        a = min(a_free, cap)
        self._braked = self._braked or a < 0.0
        v1 = max(me.speed_mps + a * dt, 0.0)
        return Command(me.s_m + 0.5 * dt * (me.speed_mps + v1), me.d_m, 0.0, v1, (v1 - me.speed_mps) / dt, 0.0, None,
                       _NONE, None)

    def act(self, obs: Observation) -> Command:
        cmd = obs.commands.get(obs.ego_id)
        pred = cmd.predictions.get(self.vehicle_id) if cmd is not None else None
        if pred is None or pred.states.shape[0] < 2:
            return self._keep_lane_avoiding(obs)
        nxt = pred.state_at(obs.time_s + obs.dt_s)
        U = pred.controls
        a = float(U[0, 1]) if U.shape[0] else math.nan
        st = float(U[0, 0]) if U.shape[0] else math.nan
        return Command(float(nxt[0]), float(nxt[1]), float(nxt[2]), max(float(nxt[3]), 0.0), a, st, None, _NONE, None)


class BoltzmannHuman:
    """The ``boltzmann`` human (module docstring)."""

    driven_by_sumo = False

    def __init__(self, vehicle_id: str, table, period_s: float = 0.5, accel_tau_s: float = 0.3, lateral_tau_s: float = 0.3,
                 avoid: AvoidConfig | None = None):
        self.vehicle_id = vehicle_id
        self.avoid = avoid or AvoidConfig()
        self.table = table
        self.period_s = float(period_s)
        self.accel_tau_s = float(accel_tau_s)
        self.lateral_tau_s = float(lateral_tau_s)
        la = np.asarray(table.leader_actions, dtype=np.float64)
        # normalise the two action columns so "nearest" weighs them alike
        self._la_scale = np.maximum(np.abs(la).max(axis=0), 1e-9)
        self._la = la / self._la_scale
        self.actions: list[tuple[float, int]] = []  # (time, sampled action index) of this episode

    @classmethod
    def from_config(cls, vehicle: VehicleConfig, scenario: Scenario, cache_dir=None) -> "BoltzmannHuman":
        drv = vehicle.driver
        if not isinstance(drv, BoltzmannHumanDriver):
            raise TypeError(f"vehicle '{vehicle.id}': expected a boltzmann driver, got {type(drv).__name__}")
        from ..strategic.cache import get_or_build

        table = get_or_build(drv.strategic, cache_dir)
        return cls(vehicle.id, table, drv.period_s, drv.accel_time_constant_s, drv.lateral_time_constant_s, drv.avoid)

    def reset(self, road: Road, dt_s: float, seed: int) -> None:
        self._rng = np.random.default_rng([int(seed), zlib.crc32(self.vehicle_id.encode())])
        self._next_t = 0.0
        self._w = 0.0
        self._a = 0.0
        self._vd = 0.0
        self._acc = 0.0
        self._road = road
        self._d_lo = float(road.lane_centers_m[0])
        self._d_hi = float(road.lane_centers_m[-1])
        self._half_lane = half_lane_m(road)
        self.actions = []

    def _leader_action(self, obs: Observation, state: np.ndarray) -> int:
        cmd = obs.commands.get(obs.ego_id)
        plan = cmd.plan if cmd is not None else None
        if plan is None or plan.states.shape[0] < 2:
            return int(self.table.leader_action(state))
        T = (plan.states.shape[0] - 1) * plan.dt_s
        w = (plan.states[-1, 1] - plan.states[0, 1]) / T
        a = (plan.states[-1, 3] - plan.states[0, 3]) / T
        q = np.array([w, a]) / self._la_scale
        return int(np.argmin(np.sum((self._la - q) ** 2, axis=1)))

    def act(self, obs: Observation) -> Command:
        me = obs.vehicles[self.vehicle_id]
        dt = obs.dt_s
        ego = obs.vehicles.get(obs.ego_id)
        if obs.time_s >= self._next_t - 1e-9:
            self._next_t = obs.time_s + self.period_s
            if ego is not None and obs.ego_id != self.vehicle_id:
                state = self.table.strategic_state(state_array(ego), state_array(me))
                i_a = self._leader_action(obs, state)
                p = self.table.follower_action_probs(state, i_a)
                i = int(self._rng.choice(p.shape[0], p=p))
                self._w, self._a = (float(v) for v in self.table.follower_actions[i])
                self.actions.append((obs.time_s, i))
        self._vd += (self._w - self._vd) * min(dt / self.lateral_tau_s, 1.0)
        self._acc += (self._a - self._acc) * min(dt / self.accel_tau_s, 1.0)
        if self.avoid.enabled and len(obs.vehicles) > 2:
            self._avoid_others(obs, me)
        v1 = max(me.speed_mps + self._acc * dt, 0.0)
        d1 = me.d_m + self._vd * dt
        d_lo, d_hi = self._d_lo, self._d_hi
        if not self._road.is_straight:  # between the outer lane centres at her s
            here = self._road.lanes_at(me.s_m).centers_m
            d_lo, d_hi = here[0], here[-1]
        if d1 <= d_lo or d1 >= d_hi:
            d1 = min(max(d1, d_lo), d_hi)
            self._vd = 0.0
        vd = (d1 - me.d_m) / dt
        vs = math.sqrt(max(me.speed_mps**2 - vd * vd, 0.0))
        return Command(me.s_m + vs * dt, d1, math.atan2(vd, max(vs, 1e-6)), v1, self._acc, math.nan, None, _NONE, None)

    def _avoid_others(self, obs: Observation, me) -> None:
        """The other cars (not the ego): no lateral move into an occupied lane, the acceleration
        capped for the car ahead in her lane and in the lane she is moving into."""
        lanes = self._road.lanes_at(me.s_m)
        here = lanes.lane_of(me.d_m, clamp=True)
        target = lanes.lane_of(me.d_m + 2.0 * self._vd, clamp=True)  # where her lateral motion takes her in 2 s
        d_target = float(lanes.centers_m[target])
        if target != here and lane_blocked(obs, self.vehicle_id, d_target, self._half_lane, self.avoid) is not None:
            self._w = 0.0
            self._vd = 0.0
            target = here
        cap = accel_cap(obs, self.vehicle_id, me.d_m, self._half_lane, self.avoid)
        if target != here:
            cap = min(cap, accel_cap(obs, self.vehicle_id, d_target, self._half_lane, self.avoid))
        if cap < self._acc:
            self._acc = cap
