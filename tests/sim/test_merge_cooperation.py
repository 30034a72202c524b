"""A dense merge on the repository's on-ramp net (real libsumo): the planner ego, whose lane ends
and whose target lane is dense, is handed to SUMO's own driver for the merge
(hgtp_sumo/sim/cooperation.py), merges as SUMO's own ego does at the same seed, and is taken back
once it is in a lane that continues along its route."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from hgtp_sumo.config.scenario import load_scenario
from hgtp_sumo.runner.run import run_scenario

REPO = Path(__file__).resolve().parents[2]
GAINS = "{leader: {lane_gains: [1.0, 4.0, 1.0]}, follower: {lane_gains: [1.0, 4.0, 1.0]}}"
# at this seed and 2100 veh/h/lane the planner alone waits in the acceleration lane for 90 s,
# SUMO's own ego merges at 5.8 s
SEED = 7002


def _run(tmp_path, driver: str):
    sc = load_scenario(REPO / "scenarios" / "traffic" / "dense_onramp.yaml",
                       [f"ego.driver={driver}", "traffic.flows.0.vehs_per_hour=2100", "simulation.duration_s=12.0",
                        "outputs.plot=false", "outputs.tripinfo=false", "outputs.statistics=false"], seed=SEED)
    r = run_scenario(sc, tmp_path)
    z = np.load(r.run_dir / "episode.npz", allow_pickle=True)
    return r, z["states"][:, 0], json.loads(str(z["meta"]))["events"]


def test_planner_ego_merges_into_dense_lane_with_sumo_cooperation(tmp_path):
    r, X, events = _run(tmp_path / "planner", f"{{type: hierarchical_3d, tactical: {GAINS}}}")
    m = r.metrics
    assert m.status == "ok", m.reason
    assert not m.traffic.ego_collisions and len(m.traffic.hard_braking) == 0
    kinds = [e["kind"] for e in events if e["kind"].startswith("merge_")]
    assert kinds[:2] == ["merge_handover", "merge_takeback"]
    taken_back = next(e["time_s"] for e in events if e["kind"] == "merge_takeback")
    assert "continues along the route" in next(e["detail"] for e in events if e["kind"] == "merge_takeback")
    merged = np.flatnonzero(X[:, 1] > -1.85)  # the centre out of the acceleration lane
    assert merged.size and merged[0] * 0.1 < 10.0
    # the planner drives again after the takeback, in the through lane to the end
    assert taken_back < 10.0 and (X[merged[0]:, 1] > -1.85).all()

    _, Xs, _ = _run(tmp_path / "sumo", "{type: sumo, car_following_model: IDM, desired_speed_mps: 30.0}")
    sumo_merged = np.flatnonzero(Xs[:, 1] > -1.85)
    assert sumo_merged.size and abs(merged[0] - sumo_merged[0]) * 0.1 < 2.0  # as soon as SUMO's own ego
