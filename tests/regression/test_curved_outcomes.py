"""The paper's outcomes on real roads: the S-bend (radius 300 m, 18 edges) and the on-ramp.

On the curved net the hard merge and the overtaking reach the straight net's outcomes: the
hierarchical 3D AV merges ahead / overtakes and ends ahead in her lane, the tactical AV does not,
no collisions. On the on-ramp the hierarchical AV leaves the ending acceleration lane ahead of the
human before the lane ends, from seeded perturbed starts (a small subset here; the 20-start sweep
is ``hgtp-sumo batch scenarios/sweeps/onramp.yaml``). Starting ON the ramp (the ego on its own
route ramp -> merge -> out), it keeps to the ramp until it joins, then merges ahead. On the
three-lane highway the hard merge (middle -> left lane, across a junction) reaches the paper's
outcome for both planners, and for the 4D hierarchical planner (the pair rule on three lanes in
closed loop; its paper-size table is the one the policy tests already build in the session's
table cache).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config import load_scenario
from hgtp_sumo.metrics import compute
from hgtp_sumo.policies.registry import build_all
from hgtp_sumo.sim import run_episode

SCEN = Path(__file__).resolve().parents[2] / "scenarios"


def _run(name: str, *overrides: str):
    sc = load_scenario(SCEN / f"{name}.yaml", list(overrides))
    log = run_episode(sc, build_all(sc))
    return sc, log, compute(log, sc.config.success)


@pytest.mark.parametrize("name", ["curved_hard_merge", "curved_overtaking"])
@pytest.mark.parametrize("ego", ["hierarchical_3d", "tactical"])
def test_curved_net_reaches_the_straight_nets_outcomes(name, ego):
    _, log, m = _run(name, f"ego.driver={{type: {ego}}}")
    assert log.status == "ok" and not m.collisions and not log.sumo_collisions
    assert m.success is (ego == "hierarchical_3d"), m.success_reason
    lane_changes = [lc for lc in m.lane_changes if lc.vehicle_id == "ego"]
    if ego == "hierarchical_3d":
        assert len(lane_changes) == (1 if name == "curved_hard_merge" else 2)


@pytest.mark.parametrize("seed", [0, 1])
def test_onramp_hierarchical_merges_before_the_lane_ends(seed):
    rng = np.random.default_rng(seed)
    ds, dv = rng.uniform(-3.0, 3.0), rng.uniform(-2.0, 2.0)
    sc, log, m = _run("onramp_merge", f"ego.start.pos_m={30.0 + ds}", f"ego.start.speed_mps={32.0 + dv}")
    assert log.status == "ok" and not m.collisions
    assert m.success, m.success_reason
    # out of the acceleration lane (d < -1.85 m) before it ends
    ego = log.states[:, 0]
    s_end = max(i * sc.road.lanes.ds_m for i in range(sc.road.lanes.n_nodes)
                if "merge_0" in {sc.road.lanes.lane_ids[r] for r in sc.road.lanes.lane_ref[i, : sc.road.lanes.count[i]]})
    past = ego[:, 0] + 2.25 >= s_end
    assert np.all(ego[past, 1] > -1.85 + 0.9)


def test_onramp_from_the_ramp_edge_stays_in_the_ramp_then_merges_ahead():
    # the ego starts ON the ramp (its own route ramp -> merge -> out) beside the highway: it is
    # held in the ramp lane until it joins (never across the gore: 0 off-road steps, the ramp's
    # lane counts as paved), then merges into the human's lane ahead of her before its lane ends
    sc, log, m = _run("onramp_from_ramp")
    assert log.status == "ok" and not m.collisions and not log.sumo_collisions
    assert m.success, m.success_reason
    assert m.offroad_steps[0] == 0
    ego = log.states[:, 0]
    lanes = sc.road.lane_grid
    on_ramp = lanes.lane_index(ego[:, 0], ego[:, 1], clamp=False) < 0
    assert on_ramp[0] and on_ramp.sum() >= 10  # beside the road (in the road's frame) for >= 1 s
    k_join = int(np.argmin(on_ramp))  # first step on the road: in the acceleration lane
    assert ego[k_join, 1] < -1.85 and not on_ramp[k_join:].any()
    changes = [lc for lc in m.lane_changes if lc.vehicle_id == "ego"]
    assert [(lc.from_lane, lc.to_lane) for lc in changes] == [(0, 1)]  # acceleration lane -> hers
    assert changes[0].time_s > log.time_s[k_join]


@pytest.mark.parametrize("ego", ["hierarchical_3d", "hierarchical_4d", "tactical"])
def test_three_lane_highway_merge_reaches_the_papers_outcome(ego):
    # the hard merge one lane to the left on highway3, across the junction at s = 1000 m: the
    # hierarchical AV (3D and 4D) merges from the middle into the left lane ahead of her, the
    # tactical does not
    sc, log, m = _run("highway3_merge", f"ego.driver.type={ego}")
    assert log.status == "ok" and not m.collisions and not log.sumo_collisions
    assert m.success is (ego != "tactical"), m.success_reason
    changes = [(lc.from_lane, lc.to_lane) for lc in m.lane_changes if lc.vehicle_id == "ego"]
    assert changes == ([(1, 2)] if ego != "tactical" else [])
    if ego == "hierarchical_4d":
        assert not log.fallback[:, 0].any()
    assert m.offroad_steps == (0, 0)
