"""The envelope as a driver wrapper: every externally driven ego's commands pass through it.

:func:`with_safety` wraps the ego's policy (after the fault wrapper, so injected planner faults
reach the planner underneath) when the scenario's ``safety.enabled`` is true. The wrapped policy
never knows: it plans as always, and the wrapper replaces its command when the envelope says so.
The planner is then *told* through the optional hook ``executed(command)`` of the innermost
policy that has one (the planners shift their next warm start from what was actually executed).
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


class ShieldedPolicy:
    """``inner`` with its commands filtered by a :class:`SafetyEnvelope` of ``cfg``."""

    def __init__(self, inner: DriverPolicy, cfg: SafetyConfig, length_m: float, width_m: float,
                 apparent_decel_mps2: float = SUMO_PASSENGER_DECEL_MPS2):
        self.inner = inner
        self.vehicle_id = inner.vehicle_id
        self.driven_by_sumo = inner.driven_by_sumo
        self.cfg = cfg
        self.length_m = float(length_m)
        self.width_m = float(width_m)
        self.apparent_decel_mps2 = float(apparent_decel_mps2)
        self.envelope: SafetyEnvelope | None = None
        self._notify = _hook(inner)

    def reset(self, road: Road, dt_s: float, seed: int) -> None:
        self.inner.reset(road, dt_s, seed)
        self.envelope = SafetyEnvelope(self.cfg, road, dt_s, self.length_m, self.width_m,
                                       apparent_decel_mps2=self.apparent_decel_mps2)
        self.envelope.warm_up()

    def act(self, obs: Observation) -> Command:
        if self.envelope is None:
            raise RuntimeError(f"policy of '{self.vehicle_id}' used before reset")
        cmd = self.inner.act(obs)
        if not isinstance(cmd, Command):
            return cmd
        try:  # the sum of the four is finite only when each is
            finite = math.isfinite(cmd.s_m + cmd.d_m + cmd.heading_rad + cmd.speed_mps)
        except TypeError:
            finite = False
        if not finite:
            return cmd
        decision = self.envelope.intervention(obs, self.vehicle_id, cmd)
        if decision is None:
            return cmd
        if self._notify is not None:
            self._notify(decision.command)
        return decision.command


def _hook(policy):
    """The ``executed`` method of the innermost wrapped policy that has one, else None."""
    found = None
    p = policy
    while p is not None:
        fn = getattr(type(p), "executed", None)
        if fn is not None:
            found = getattr(p, "executed")
        p = getattr(p, "inner", None)
    return found


def with_safety(policy: DriverPolicy, cfg: SafetyConfig, length_m: float, width_m: float,
                apparent_decel_mps2: float = SUMO_PASSENGER_DECEL_MPS2) -> DriverPolicy:
    """``policy`` behind the envelope when ``cfg.enabled`` and the vehicle is driven externally;
    ``apparent_decel_mps2`` is its deceleration as SUMO's cars assume it (the vType's
    ``apparentDecel``: SUMO's passenger car for the vehicles a scenario lists)."""
    if not cfg.enabled or policy.driven_by_sumo:
        return policy
    return ShieldedPolicy(policy, cfg, length_m, width_m, apparent_decel_mps2)
