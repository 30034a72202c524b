"""Route-aware lane choice: lanes that stop continuing along the vehicle's own route -- the lanes
left of an exit, a lane running on into a bus lane -- are fenced and lose their gain in time, so
an ego on an exit route ends in a lane that continues along its route (real libsumo run)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config import parse_scenario
from hgtp_sumo.config.tactical import CarRewardConfig
from hgtp_sumo.road import load_road
from hgtp_sumo.safety.lane_end import LaneEnds
from hgtp_sumo.tactical.terms import lanes_for_car

REPO = Path(__file__).resolve().parents[2]
NETS = REPO / "sumo_nets"


def test_the_lanes_left_of_an_exit_lose_their_gain_by_the_changes_they_need():
    road = load_road(NETS / "osm_exit_entry.net.xml", route=["m1", "exit"])
    end = road.lane_route_end_s[road.lanes.node(100.0)]
    assert np.isinf(end[0]) and end[1] == pytest.approx(698.0, abs=1.0) and end[2] == pytest.approx(698.0, abs=1.0)
    assert tuple(road.lane_route_changes[road.lanes.node(100.0), :3]) == (0, 1, 2)
    cfg = CarRewardConfig()
    v = 30.0
    look = v * cfg.lane_end_lookahead_s
    early = lanes_for_car(road, cfg, 100.0, v, 6.4)[1]
    assert np.all(early > 0.0)
    s2 = 698.0 - 2.0 * look + 5.0  # within two look-aheads of the end: the lane two changes away goes
    c, g, lo, hi = lanes_for_car(road, cfg, s2, v, 6.4)
    assert g[-1] == 0.0 or c.shape[0] < 3
    assert hi < road.lanes_at(s2).edge_hi_m  # fenced: the left edge the car sees moved in
    s1 = 698.0 - look + 5.0
    c, g, lo, hi = lanes_for_car(road, cfg, s1, v, 0.0)
    assert c.shape[0] == 1 and g[0] > 0.0  # only the exit lane is offered


def test_a_lane_that_runs_on_into_a_bus_lane_ends_for_a_passenger_car():
    road = load_road(NETS / "osm_lane_drop.net.xml", route="n1 n2 n3 n4".split())
    s_bus = 2500.0
    lanes = road.lanes_at(s_bus)
    assert lanes.lane_ids[0] == "n4_0"
    cut = road.route_cut_s(s_bus, 0)
    assert cut < s_bus and np.isinf(road.route_cut_s(s_bus, 1))
    assert LaneEnds(road).end_s(s_bus, lanes.centers_m[0]) == pytest.approx(cut)
    bus = load_road(NETS / "osm_lane_drop.net.xml", route="n1 n2 n3 n4".split(), vclass="bus")
    assert np.isinf(bus.route_cut_s(s_bus, 0))


def test_an_ego_on_an_exit_route_ends_in_a_lane_that_continues_along_it(tmp_path):
    from hgtp_sumo.runner.run import run_scenario

    data = {"name": "exit_lane", "simulation": {"duration_s": 26.0, "seed": 0},
            "road": {"net": str(NETS / "osm_exit_entry.net.xml"), "route": ["m1", "exit"]},
            "ego": {"id": "ego", "start": {"edge": "m1", "lane": 2, "pos_m": 50.0, "speed_mps": 25.0},
                    "driver": {"type": "hierarchical_3d"}},
            "humans": [{"id": "human", "start": {"edge": "m1", "lane": 0, "pos_m": 5.0, "speed_mps": 20.0},
                        "driver": {"type": "scripted", "speed_mps": 20.0}}],
            "success": {"kind": "ahead_in_lane", "lane": 0}}
    sc = parse_scenario(data, REPO / "scenarios" / "_test.yaml")
    res = run_scenario(sc, tmp_path)
    assert res.status == "ok", res.reason
    rows = [r for r in csv.DictReader(open(res.run_dir / "trajectory.csv")) if r["vehicle_id"] == "ego"]
    lanes = [sc.road.sumo_lane(float(r["s_m"]), float(r["d_m"]))[2] for r in rows]
    assert lanes[0] == "m1_2" and lanes[-1] == "exit_0"
    # it moved over in time: never braked hard for its lane's end, never slowed below 20 m/s
    assert not any(r["shield"] == "brake_emergency" for r in rows)
    assert min(float(r["speed_mps"]) for r in rows) > 20.0
