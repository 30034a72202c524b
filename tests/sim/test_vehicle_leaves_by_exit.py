"""A car SUMO drives may leave the road's route by an exit: its own route is handed to SUMO, it
takes the exit, and it is seen where it is, beside the road (real libsumo run); a car our
planners move may not (it has no frame off the road)."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from hgtp_sumo.config import ConfigError, parse_scenario
from hgtp_sumo.runner.run import run_scenario

REPO = Path(__file__).resolve().parents[2]
NET = REPO / "sumo_nets" / "osm_exit_entry.net.xml"


def _data(driver: str) -> dict:
    return {"name": "exit_human", "simulation": {"duration_s": 30.0, "seed": 0},
            "road": {"net": str(NET), "route": ["m1", "m2", "m3", "m4"]},
            "ego": {"id": "ego", "start": {"edge": "m1", "lane": 2, "pos_m": 50.0, "speed_mps": 25.0},
                    "driver": {"type": "constant"}},
            "humans": [{"id": "human", "route": ["m1", "exit"], "driver": {"type": driver},
                        "start": {"edge": "m1", "lane": 1, "pos_m": 80.0, "speed_mps": 25.0}}],
            "success": {"kind": "ahead_in_lane", "lane": 0}}


def test_a_sumo_driven_car_leaves_by_the_exit_and_is_seen_beside_the_road(tmp_path):
    sc = parse_scenario(_data("sumo"), REPO / "scenarios" / "_test.yaml")
    res = run_scenario(sc, tmp_path)
    assert res.status == "ok", res.reason
    rows = [r for r in csv.DictReader(open(res.run_dir / "trajectory.csv")) if r["vehicle_id"] == "human"]
    s = [float(r["s_m"]) for r in rows]
    d = [float(r["d_m"]) for r in rows]
    diverge_s = sc.road.edge_starts_m[1]  # where m1 ends and the exit leaves
    assert max(s) > diverge_s + 100.0
    # past the diverge it is off the road's lanes, to the right, and moving away
    assert d[-1] < sc.road.lanes_at(s[-1]).edge_lo_m - 10.0


def test_a_planned_car_may_not_leave_the_roads_route():
    with pytest.raises(ConfigError, match="driver type 'sumo'"):
        parse_scenario(_data("constant"), REPO / "scenarios" / "_test.yaml")
