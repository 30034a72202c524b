"""The shipped traffic scenarios and sweep load, and the batch tables carry the traffic metrics."""

from __future__ import annotations

import json
import math
from pathlib import Path

from hgtp_sumo.batch import RESULT_COLUMNS, TRAFFIC_COLUMNS, _row, summarise
from hgtp_sumo.config import load_scenario
from hgtp_sumo.config.sweep import load_sweep

ROOT = Path(__file__).resolve().parents[2]


def test_traffic_scenarios_load():
    files = sorted((ROOT / "scenarios" / "traffic").glob("*.yaml"))
    assert {f.stem for f in files} >= {"dense_highway", "dense_highway3", "dense_curved"}
    for f in files:
        sc = load_scenario(f)
        assert sc.config.traffic is not None and sc.config.success.kind == "distance"
    dense = load_scenario(ROOT / "scenarios" / "traffic" / "dense_highway.yaml")
    assert dense.config.success.distance_m == 2000.0 and dense.config.traffic.truck_share == 0.2


def test_traffic_sweep_is_at_least_60_runs_over_four_ego_drivers():
    sweep = load_sweep(ROOT / "scenarios" / "sweeps" / "traffic.yaml")
    assert len(sweep.runs) >= 60
    drivers = {r.scenario.config.ego.driver.type for r in sweep.runs}
    assert drivers == {"hierarchical_3d", "hierarchical_4d", "tactical", "sumo"}
    vph = {r.scenario.config.traffic.flows[0].vehs_per_hour for r in sweep.runs}
    assert len(vph) >= 3 and min(vph) >= 1200.0 and max(vph) <= 1800.0


def test_batch_rows_and_summary_carry_the_traffic_metrics():
    sweep = load_sweep(ROOT / "scenarios" / "sweeps" / "traffic.yaml")
    spec = sweep.runs[0]
    # a real metrics.json (session 4's, tests/data/metrics) with its traffic figures changed
    metrics = json.loads((ROOT / "tests" / "data" / "metrics" / "traffic.json").read_text())
    tr = metrics["traffic"]
    col = {"vehicles": ["ego", "x"], "first_time_s": 1.0, "last_time_s": 1.0, "n_steps": 1, "source": "both"}
    tr["collisions"] = [dict(col, ego_involved=True)] + [dict(col, vehicles=["a", f"b{i}"], ego_involved=False) for i in range(2)]
    tr.update(ego_min_ttc_s=1.5, ego_travel_time_s=90.0, insertion_backlog_final=7,
              hard_braking=[{"vehicle": f"c{i}", "time_s": 2.0, "decel_mps2": 4.0, "lane_change_time_s": 1.0, "lane": 1}
                            for i in range(3)])
    row = _row(spec, {"status": "ok", "metrics": metrics})
    assert (row["traffic_ego_collision_count"], row["traffic_other_collision_count"], row["traffic_hard_braking_caused"],
            row["traffic_insertion_backlog_final"], row["traffic_ego_min_ttc_s"]) == (1, 2, 3, 7, 1.5)
    assert set(TRAFFIC_COLUMNS) <= set(RESULT_COLUMNS)
    assert row["human_driver"] == "traffic" and row["traffic_vph_per_lane"] == spec.scenario.config.traffic.flows[0].vehs_per_hour
    other = dict(row, traffic_ego_collision_count=0, traffic_other_collision_count=0, traffic_ego_min_ttc_s="inf", traffic_ego_travel_time_s=None,
                 traffic_hard_braking_caused=0)
    s = summarise([row, other])
    (key, g), = s.items()
    assert key.endswith("veh/h/lane")
    assert g["traffic_ego_collisions"] == 1 and g["traffic_runs_with_ego_collision"] == 1
    assert g["traffic_other_collisions"] == 2 and g["traffic_hard_braking_caused"] == 3
    assert g["traffic_reached"] == 1 and g["traffic_travel_time_s_mean"] == 90.0
    assert math.isinf(g["traffic_ego_min_ttc_s_p50"]) is False and g["traffic_ego_min_ttc_s_p5"] >= 1.5
