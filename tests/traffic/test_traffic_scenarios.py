"""The shipped traffic scenarios and sweep load, and the batch tables carry the traffic metrics."""

from __future__ import annotations

import json
import math
from pathlib import Path

from hgtp_sumo.runner.batch import RESULT_COLUMNS, TRAFFIC_COLUMNS, _row, summarise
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
    # a real metrics.json (tests/data/metrics) with its traffic figures changed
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


SCENE = {"ego": {"n_decisions": 100, "partner_share": 0.75, "partner_switches": 2, "partner_acquired": 1,
                 "partner_lost": 1, "longest_partner_s": 4.5, "longest_partner": "main.3", "n_partners": 3,
                 "others_mean": 5.5, "others_max": 8}}


def test_traffic_tables_carry_the_egos_scene_two_car_tables_keep_their_bytes():
    from hgtp_sumo.runner.batch import SCENE_COLUMNS, TRAFFIC_LATE_COLUMNS, _csv_text

    spec = load_sweep(ROOT / "scenarios" / "sweeps" / "traffic.yaml").runs[0]
    metrics = json.loads((ROOT / "tests" / "data" / "metrics" / "traffic.json").read_text())
    row = _row(spec, {"status": "ok", "metrics": {**metrics, "scene": SCENE}})
    assert [row[c] for c in SCENE_COLUMNS] == [0.75, 2, 1, 1, 4.5, 5.5, 8]
    header = _csv_text([row]).splitlines()[0].split(",")
    assert header == list(RESULT_COLUMNS + TRAFFIC_LATE_COLUMNS) and set(SCENE_COLUMNS) <= set(header)
    # a run without the section (SUMO's own ego, or results written before it) has empty cells
    old = _row(spec, {"status": "ok", "metrics": metrics})
    assert all(old[c] == "" for c in SCENE_COLUMNS)
    (g,) = summarise([row, old, dict(row, scene_ego_partner_switches=5, scene_ego_partner_share=0.25)]).values()
    assert (g["scene_ego_runs"], g["scene_ego_partner_switches"], g["scene_ego_partner_switches_max"]) == (2, 7, 5)
    assert g["scene_ego_partner_share_mean"] == 0.5 and g["scene_ego_others_max"] == 8
    (none,) = summarise([old]).values()  # no run with the scene figures (SUMO's ego): unknown, not 0
    assert none["scene_ego_runs"] == 0 and none["scene_ego_partner_switches"] is None
    assert math.isnan(none["scene_ego_partner_share_mean"])
    # a two-car run with a scene section: its table and summary are those without one, byte for byte
    spec2 = load_sweep(ROOT / "scenarios" / "sweeps" / "yield.yaml").runs[0]
    assert spec2.scenario.config.traffic is None
    two = json.loads((ROOT / "tests" / "data" / "metrics" / "two.json").read_text())
    with_scene = _row(spec2, {"status": "ok", "metrics": {**two, "scene": {**SCENE, "human": SCENE["ego"]}}})
    without = _row(spec2, {"status": "ok", "metrics": two})
    assert _csv_text([with_scene]) == _csv_text([without])
    assert _csv_text([with_scene]).splitlines()[0] == ",".join(RESULT_COLUMNS)
    assert json.dumps(summarise([with_scene])) == json.dumps(summarise([without]))
    assert not any(k.startswith("scene") for k in with_scene)
