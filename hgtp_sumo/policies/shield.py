"""The envelope as a driver wrapper: every externally driven ego's commands pass through it.

:func:`with_safety` wraps the ego's policy (after the fault wrapper, so injected planner faults
reach the planner underneath) when the scenario's ``safety.enabled`` is true. The wrapped policy
never knows: it plans as always, and the wrapper replaces its command when the envelope says so.
The planner is then *told* through the optional hook ``executed(command)`` of the innermost
policy that has one (the planners shift their next warm start from what was actually executed).
With ``advise_planner`` (a vehicle taken over in a user's SUMO simulation,
:mod:`hgtp_sumo.takeover.controller`, setting ``plan_within_envelope``), before it plans, the
innermost policy with the hook ``limit_next_speed(speed_mps, within_s)`` (the planners) is given
the envelope's own longitudinal bound for this step (the speed after one step;
:meth:`~hgtp_sumo.safety.envelope.SafetyEnvelope.safe_speed_mps`, for its ``accel_max_mps2``): a
planner that plans within it keeps the following distance the envelope's rule asks for, so the
envelope does not have to cap it (the check itself is unchanged and still runs on every command).
When the envelope refuses a lane change (``abort_lane_change``, ``yield_lane_change``), an advised
planner with the hook ``refused_lane_change(side, until_s)`` is told the side, and keeps out of the
lanes on that side for :data:`REFUSAL_HOLD_S` (instead of trying again at every step); after that,
before each replan, the envelope's gate is asked about that change again
(:meth:`~hgtp_sumo.safety.envelope.SafetyEnvelope.lane_change_refusal`, at the refused command's
lateral speed and acceleration) and the planner keeps out of that side for the replan as long as
the gate would still refuse it: it tries again once the change would pass, not whenever the hold
runs out (at long SUMO steps a try every hold is one replaced step in a few).
The scenarios' planners are not advised: behind the envelope they plan as the paper's planners do
(the overtaking ego closes in on the car it passes, to the envelope's bound).
Commands that are not finite are passed through untouched: the episode loop rejects them and ends
the episode ``failed`` (a broken driver must not be hidden behind a braking manoeuvre).
"""

from __future__ import annotations

import math

from ..config.safety import SafetyConfig
from ..config.traffic import SUMO_PASSENGER_DECEL_MPS2
from ..road import Road
from ..safety.envelope import SafetyEnvelope
from ..types import Command, Observation
from .base import DriverPolicy


#: How long [s] an advised planner keeps out of the side of a lane change the envelope refused.
REFUSAL_HOLD_S = 2.0


class ShieldedPolicy:
    """``inner`` with its commands filtered by a :class:`SafetyEnvelope` of ``cfg``."""

    def __init__(self, inner: DriverPolicy, cfg: SafetyConfig, length_m: float, width_m: float,
                 apparent_decel_mps2: float = SUMO_PASSENGER_DECEL_MPS2, advise_planner: bool = False):
        self.inner = inner
        self.vehicle_id = inner.vehicle_id
        self.driven_by_sumo = inner.driven_by_sumo
        self.cfg = cfg
        self.length_m = float(length_m)
        self.width_m = float(width_m)
        self.apparent_decel_mps2 = float(apparent_decel_mps2)
        self.envelope: SafetyEnvelope | None = None
        self._notify = _hook(inner)
        self._advise = _hook(inner, "limit_next_speed") if advise_planner else None
        self._refused = _hook(inner, "refused_lane_change") if advise_planner else None
        #: per side (+1 left, -1 right): ``(time [s], lateral speed [m/s], acceleration [m/s^2])``
        #: of the last refused lane change toward it, kept while the gate would still refuse it
        self._refusals: dict[float, tuple[float, float, float]] = {}
        self._planned: Command | None = None  # the planner's own command at the last step
        owner = getattr(self._advise, "__self__", None)
        self._advise_accel_mps2 = float(getattr(owner, "accel_max_mps2", math.inf))

    def reset(self, road: Road, dt_s: float, seed: int) -> None:
        self.inner.reset(road, dt_s, seed)
        self.envelope = SafetyEnvelope(self.cfg, road, dt_s, self.length_m, self.width_m,
                                       apparent_decel_mps2=self.apparent_decel_mps2)
        self.envelope.warm_up()
        self._refusals = {}
        self._planned = None

    def act(self, obs: Observation) -> Command:
        if self.envelope is None:
            raise RuntimeError(f"policy of '{self.vehicle_id}' used before reset")
        if self._advise is not None and math.isfinite(self._advise_accel_mps2) and self.vehicle_id in obs.vehicles:
            self._advise(self.envelope.safe_speed_mps(obs, self.vehicle_id, self._advise_accel_mps2, self._planned),
                         self.envelope.dt_s)
        if self._refusals:
            self._keep_out_while_refused(obs)
        cmd = self.inner.act(obs)
        if not isinstance(cmd, Command):
            return cmd
        try:  # the sum of the four is finite only when each is
            finite = math.isfinite(cmd.s_m + cmd.d_m + cmd.heading_rad + cmd.speed_mps)
        except TypeError:
            finite = False
        if not finite:
            return cmd
        self._planned = cmd
        decision = self.envelope.intervention(obs, self.vehicle_id, cmd)
        if decision is None:
            return cmd
        if self._notify is not None:
            self._notify(decision.command)
        if decision.info is not None and self._refused is not None and "lane_change" in decision.info.kind:
            me = obs.vehicles[self.vehicle_id]
            side = _side(me.d_m, cmd)
            if side != 0.0:
                self._refused(side, obs.time_s + REFUSAL_HOLD_S)
                u = side * (cmd.d_m - me.d_m) / self.envelope.dt_s
                self._refusals[side] = (obs.time_s, max(u, 0.0), decision.info.planned_accel_mps2)
        return decision.command

    def _keep_out_while_refused(self, obs: Observation) -> None:
        """Past the hold of a refused lane change, the planner keeps out of its side for this
        replan while the envelope's gate would still refuse it (module docstring); the refusal is
        forgotten once the gate would let it pass."""
        if self.vehicle_id not in obs.vehicles:
            return
        dt = self.envelope.dt_s
        for side, (t_refused, u, a) in list(self._refusals.items()):
            if obs.time_s < t_refused + REFUSAL_HOLD_S - 1e-9:
                continue  # the hold itself keeps the planner out
            if self.envelope.lane_change_refusal(obs, self.vehicle_id, side, u, a):
                self._refused(side, obs.time_s + 0.5 * dt)
            else:
                del self._refusals[side]


def _side(d_m: float, cmd: Command) -> float:
    """Which way [sign] a command moves the ego laterally from ``d_m``: its plan's last lateral
    position, else its next position, else its heading; 0 when none moves it."""
    plan = cmd.plan
    if plan is not None and plan.states.shape[0] > 1 and abs(float(plan.states[-1, 1]) - d_m) >= 0.05:
        return math.copysign(1.0, float(plan.states[-1, 1]) - d_m)
    if cmd.d_m != d_m:
        return math.copysign(1.0, cmd.d_m - d_m)
    return 0.0 if cmd.heading_rad == 0.0 else math.copysign(1.0, cmd.heading_rad)


def _hook(policy, name: str = "executed"):
    """The method ``name`` of the innermost wrapped policy that has one, else None."""
    found = None
    p = policy
    while p is not None:
        fn = getattr(type(p), name, None)
        if fn is not None:
            found = getattr(p, name)
        p = getattr(p, "inner", None)
    return found


def with_safety(policy: DriverPolicy, cfg: SafetyConfig, length_m: float, width_m: float,
                apparent_decel_mps2: float = SUMO_PASSENGER_DECEL_MPS2, advise_planner: bool = False) -> DriverPolicy:
    """``policy`` behind the envelope when ``cfg.enabled`` and the vehicle is driven externally;
    ``apparent_decel_mps2`` is its deceleration as SUMO's cars assume it (the vType's
    ``apparentDecel``: SUMO's passenger car for the vehicles a scenario lists); ``advise_planner``:
    the planner is given the envelope's longitudinal bound before it plans (module docstring)."""
    if not cfg.enabled or policy.driven_by_sumo:
        return policy
    return ShieldedPolicy(policy, cfg, length_m, width_m, apparent_decel_mps2, advise_planner)
