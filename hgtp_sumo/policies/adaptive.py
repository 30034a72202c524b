"""The ``hierarchical_adaptive`` planner: infer online which human model explains her, and plan
with it.

It is the hierarchical planner of :mod:`hgtp_sumo.policies.planners` whose terminal value is a
:class:`~hgtp_sumo.tactical.problem.MixtureTerminalValue` over the ``adaptive.hypotheses``' tables
(default: the paper's 4D and 3D games at beta 0.1, 0.3, 1, 3). Every control step, before it
replans, it feeds the ego's and the human's observed states to that human's
:class:`~hgtp_sumo.inference.belief.HumanTracker` (one per human id, created with the prior when
she is first planned against), which updates the belief once per strategic step (0.5 s). Then:

- the AV's (leader's) terminal value is ``sum_m b_m V_m^A(g_m(x_A, x_H))`` (``mode: expectation``,
  QMDP-like: it ignores the value of information) or the value of the hysteresis MAP hypothesis
  alone (``mode: map``);
- the tactical prediction of the human (the follower's terminal term) always uses the MAP
  hypothesis' human value (with the same hysteresis): the tactical game needs one model of
  her best response, and a mixture of her values is not the value of any human. Her other
  tactical rewards are the ``tactical.follower`` rewards, as for every planner.

The belief enters the episode log through the replan record's ``series``: ``belief_<name>`` per
hypothesis and ``belief_map`` (the MAP index) at every step, for the partner (chosen by the rule
of :mod:`hgtp_sumo.scene.partner`; one tracker per vehicle id, so a partner switch resumes that
car's own belief; no partner: no belief columns that step). The
replan time it reports includes the belief update.
"""

from __future__ import annotations

import dataclasses
import time
from types import MappingProxyType

import numpy as np

from ..config.drivers import AdaptiveConfig, HierarchicalAdaptiveDriver
from ..config.scenario import Scenario, VehicleConfig
from ..config.tactical import TacticalConfig
from ..inference.belief import Belief, HumanTracker, HypothesisModel, step_likelihood
from ..road import Road
from ..tactical.problem import MixtureTerminalValue, TerminalValue
from ..types import Command, Observation
from .planners import PlannerPolicy, state_array


class AdaptivePlannerPolicy(PlannerPolicy):
    """``hierarchical_adaptive`` (module docstring); built by the registry with :meth:`from_config`."""

    def __init__(self, vehicle_id: str, tactical: TacticalConfig, adaptive: AdaptiveConfig, tables,
                 human_id: str | None = None, partner=None):
        self.adaptive = adaptive
        self.tables = tuple(tables)
        self.models = tuple(HypothesisModel.from_table(t) for t in self.tables)
        self.names = adaptive.names
        self.mixture = MixtureTerminalValue([TerminalValue.from_table(t) for t in self.tables], self.names)
        super().__init__(vehicle_id, "hierarchical_adaptive", tactical, self.mixture, human_id, partner)
        self.trackers: dict[str, HumanTracker] = {}

    @classmethod
    def from_config(cls, vehicle: VehicleConfig, scenario: Scenario, cache_dir=None) -> "AdaptivePlannerPolicy":
        """Load (or solve, the missing ones in parallel) every hypothesis' table."""
        drv = vehicle.driver
        if not isinstance(drv, HierarchicalAdaptiveDriver):
            raise TypeError(f"vehicle '{vehicle.id}': expected a hierarchical_adaptive driver, got {type(drv).__name__}")
        from ..strategic.cache import get_or_build_many

        tables = get_or_build_many([h.strategic for h in drv.adaptive.hypotheses], cache_dir)
        return cls(vehicle.id, drv.tactical, drv.adaptive, tables, drv.human, drv.partner)

    def reset(self, road: Road, dt_s: float, seed: int) -> None:
        super().reset(road, dt_s, seed)
        # compile (or load) the likelihood kernel now, outside any replan deadline
        x = np.array([0.0, float(road.lane_centers_m[-1]), 0.0, 30.0])
        step_likelihood(self.models, x, x + [20.0, 0, 0, 0], x + [15.0, 0, 0, 0], x + [35.0, 0, 0, 0], 0.15, 0.5, 0.3)
        self.trackers = {}
        self._apply(np.asarray(self.adaptive.prior, dtype=np.float64) / sum(self.adaptive.prior), None)

    def tracker(self, human_id: str) -> HumanTracker:
        """The belief tracker of ``human_id`` (created with the prior on first use)."""
        tr = self.trackers.get(human_id)
        if tr is None:
            a = self.adaptive
            tr = HumanTracker(self.models, Belief(a.prior, a.epsilon, a.floor, a.outlier_sigma), a.map_margin,
                              a.noise.lateral_m, a.noise.speed_mps, a.noise.tracking_time_constant_s)
            self.trackers[human_id] = tr
        return tr

    def _apply(self, b: np.ndarray, map_index: int | None) -> None:
        i = int(np.argmax(b)) if map_index is None else map_index
        one_hot = np.zeros(b.size)
        one_hot[i] = 1.0
        self.mixture.set_weights(b if self.adaptive.mode == "expectation" else one_hot, one_hot)

    def act(self, obs: Observation) -> Command:
        t0 = time.perf_counter()
        hid = self.choose_partner(obs)
        series: dict[str, float] = {}
        if hid is not None:
            tr = self.tracker(hid)
            tr.observe(obs.time_s, state_array(obs.vehicles[self.vehicle_id]), state_array(obs.vehicles[hid]))
            self._apply(tr.belief.b, tr.map.index)
            series = {f"belief_{n}": float(v) for n, v in zip(self.names, tr.belief.b)}
            series["belief_map"] = float(tr.map.index)
        infer_ms = 1e3 * (time.perf_counter() - t0)
        cmd = self.act_with_partner(obs, hid)
        info = cmd.replan
        if info is not None:
            info = dataclasses.replace(info, wall_ms=info.wall_ms + infer_ms, series=MappingProxyType(series))
        return dataclasses.replace(cmd, replan=info)
