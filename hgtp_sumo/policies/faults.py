"""Driver-side injected faults (scenario ``faults`` of kind ``planner_*``), for reliability tests.

A policy that implements ``inject_fault(kind: str) -> None`` (the planners) receives the fault at
its time and must show it through its own machinery: a poisoned optimiser returns NaN, raises or
overruns its deadline, and the planner's safe fallback and its log entry must follow. Any other
policy gets the fault emulated at its boundary -- ``planner_nan`` returns a NaN command (which the
loop must reject, not send) and ``planner_raise`` raises -- so the episode loop's own handling is
exercised. ``planner_overrun`` needs a deadline, so only planners accept it.
"""

from __future__ import annotations

import math

from ..config.base import ConfigError
from ..config.scenario import FaultConfig, Scenario
from ..road import Road
from ..types import Command, Observation
from .base import DriverPolicy

DRIVER_FAULTS = frozenset({"planner_nan", "planner_raise", "planner_overrun"})

#: Scenario fault kind -> the tactical planner's own fault name (``TacticalPlanner.inject_fault``).
PLANNER_FAULT: dict[str, str] = {"planner_nan": "nan", "planner_raise": "raise", "planner_overrun": "overrun"}


class InjectedFault(RuntimeError):
    """Raised by a policy on an injected ``planner_raise`` fault."""


class FaultInjectingPolicy:
    """Wraps ``inner`` and fires each fault once, at the first decision at or after its ``at_s``."""

    def __init__(self, inner: DriverPolicy, faults: list[FaultConfig]):
        self.inner = inner
        self.vehicle_id = inner.vehicle_id
        self.driven_by_sumo = inner.driven_by_sumo
        self._faults = sorted(faults, key=lambda f: f.at_s)
        self._pending: list[FaultConfig] = []

    def reset(self, road: Road, dt_s: float, seed: int) -> None:
        self._pending = list(self._faults)
        self.inner.reset(road, dt_s, seed)

    def act(self, obs: Observation) -> Command:
        emulate = ""
        while self._pending and self._pending[0].at_s <= obs.time_s + 1e-9:
            kind = self._pending.pop(0).kind
            if hasattr(self.inner, "inject_fault"):
                self.inner.inject_fault(kind)
            else:
                emulate = kind
        if emulate == "planner_raise":
            raise InjectedFault(f"injected failure of '{self.vehicle_id}' at t={obs.time_s:.2f} s")
        cmd = self.inner.act(obs)
        if emulate == "planner_nan":
            nan = math.nan
            return Command(nan, nan, nan, nan)
        return cmd


def with_faults(policy: DriverPolicy, scenario: Scenario) -> DriverPolicy:
    """``policy`` wrapped for the scenario's driver faults on its vehicle (itself when none)."""
    mine = [(j, f) for j, f in enumerate(scenario.config.faults) if f.kind in DRIVER_FAULTS and f.vehicle == policy.vehicle_id]
    if not mine:
        return policy
    for j, f in mine:
        if policy.driven_by_sumo:
            raise ConfigError(scenario.source, f"faults.{j}.vehicle", f"'{f.vehicle}' is driven by SUMO; {f.kind} needs an external driver")
        if f.kind == "planner_overrun" and not hasattr(policy, "inject_fault"):
            raise ConfigError(scenario.source, f"faults.{j}.kind", f"planner_overrun needs a planning driver with a deadline; '{f.vehicle}' has none")
    return FaultInjectingPolicy(policy, [f for _, f in mine])
