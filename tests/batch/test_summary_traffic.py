"""The batch summary is honest in traffic runs: its headline collisions and min-TTC percentiles
are the traffic figures there (every car, ours and SUMO's), while two-car groups keep the
listed-pair figures unchanged (pure function of result rows; no SUMO)."""

from __future__ import annotations

import math

import pytest

from hgtp_sumo.runner.batch import summarise


def _row(i, **kw):
    base = {"index": i, "run_name": f"r{i}", "ego_driver": "hierarchical_3d", "human_driver": "optimizer",
            "status": "ok", "success": True, "collision": False, "min_ttc_s": "inf", "ego_replan_p95_ms": 2.0,
            "n_steps": 101, "shield_interventions": 0, "ego_caused_collisions": 0}
    base.update(kw)
    return base


def test_traffic_groups_take_the_traffic_figures_two_car_groups_do_not_change():
    two = [_row(0, min_ttc_s=4.0), _row(1, min_ttc_s=2.0, collision=True), _row(2)]
    traffic = [_row(3 + k, human_driver="traffic", traffic_vph_per_lane=1500.0, traffic_ego_min_ttc_s=ttc,
                    traffic_ego_collision_count=ego, traffic_other_collision_count=other,
                    traffic_ego_travel_time_s=80.0 + k)
               for k, (ttc, ego, other) in enumerate(((3.5, 0, 0), (1.25, 1, 0), ("inf", 0, 2), (6.0, 0, 0)))]
    s = summarise(two + traffic)
    t2 = s["hierarchical_3d vs optimizer"]
    assert t2["collisions"] == 1 and t2["min_ttc_s_p5"] == pytest.approx(2.1)  # finite listed TTCs only
    assert "headline_source" not in t2
    tt = s["hierarchical_3d vs traffic @ 1500 veh/h/lane"]
    assert tt["headline_source"] == "traffic"
    # the listed pairs saw nothing (collision False, TTC inf in every row); the traffic did
    assert tt["collisions"] == 2 and tt["traffic_runs_with_ego_collision"] == 1
    assert tt["min_ttc_s_p5"] == tt["traffic_ego_min_ttc_s_p5"] == 1.25
    assert tt["min_ttc_s_p50"] == 3.5 and math.isfinite(tt["traffic_travel_time_s_mean"])
