"""The envelope as the ego's driver wrapper: on by default, off on request, and it tells the planner."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hgtp_sumo.config import load_scenario
from hgtp_sumo.policies import build_all
from hgtp_sumo.policies.planners import PlannerPolicy
from hgtp_sumo.policies.shield import ShieldedPolicy
from hgtp_sumo.types import Observation, VehicleState

SCEN = Path(__file__).resolve().parents[2] / "scenarios"


def test_every_external_ego_is_shielded_by_default_and_sumo_ego_is_not():
    for drv in ("tactical", "hierarchical_3d", "constant", "scripted"):
        sc = load_scenario(SCEN / "overtaking.yaml", [f"ego.driver={{type: {drv}}}"])
        pols = build_all(sc)
        assert isinstance(pols["ego"], ShieldedPolicy), drv
        assert not isinstance(pols["human"], ShieldedPolicy)
    off = load_scenario(SCEN / "overtaking.yaml", ["safety.enabled=false"])
    assert isinstance(build_all(off)["ego"], PlannerPolicy)
    sumo_ego = load_scenario(SCEN / "overtaking.yaml", ["ego.driver={type: sumo, desired_speed_mps: 34.0}"])
    assert not isinstance(build_all(sumo_ego)["ego"], ShieldedPolicy)


def test_planner_warm_starts_from_what_the_envelope_executed():
    sc = load_scenario(SCEN / "overtaking.yaml", ["ego.driver={type: hierarchical_3d}"])
    ego = build_all(sc)["ego"]
    ego.reset(sc.road, 0.1, 0)
    # closing at 8 m/s on a car 7 m ahead in the ego's lane: the envelope must brake
    vs = {"ego": VehicleState(200.0, 3.7, 0.0, 34.0, 4.5, 1.8), "human": VehicleState(211.5, 3.7, 0.0, 26.0, 4.5, 1.8)}
    cmd = ego.act(Observation(0.0, 0, 0.1, "ego", vs, {}))
    assert cmd.shield is not None and cmd.accel_mps2 < 0.0
    warm_L, _ = ego.inner.planner.previous_plans
    planner = ego.inner.planner
    want = np.clip(cmd.plan.controls, planner.model.control_lo, planner.model.control_hi)
    np.testing.assert_allclose(warm_L, want)
