"""An ego whose lane leads off its route (the exit lane of a through route) leaves it in time,
with traffic in the lane it must enter, and never stands at the lane's end (the repository's
OSM-like net: ``m1_0`` runs into the exit, ``m1_1`` and ``m1_2`` on along the motorway): the
lane is marked as leading off the route, the approach to its end slows to a creep, the
planner's replan drops the strategic table for a partner in it and caps the ego's speed, and a
real libsumo run with a platoon beside the ego ends past the exit with the ego never near
standing."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from tactical_helpers import smooth_table

from hgtp_sumo.config import parse_scenario
from hgtp_sumo.config.tactical import TacticalConfig
from hgtp_sumo.road import load_road
from hgtp_sumo.tactical.lane_end_approach import (
    APPROACH_DECEL_MPS2,
    APPROACH_ROOM_M,
    CREEP_MPS,
    approach_top_mps,
)
from hgtp_sumo.tactical.planner import TacticalPlanner
from hgtp_sumo.tactical.terms import RP_W_TERMINAL, route_lookahead_m

REPO = Path(__file__).resolve().parents[2]
NET = REPO / "sumo_nets" / "osm_exit_entry.net.xml"
ROUTE = ["m1", "m2", "m3", "m4"]


def test_the_exit_lane_of_a_through_route_leads_off_it_and_is_no_dead_end():
    road = load_road(NET, route=ROUTE)
    i = road.lanes.node(100.0)
    assert road.lanes_at(100.0).lane_ids[:3] == ("m1_0", "m1_1", "m1_2")
    end = road.lane_route_end_s[i, :3]
    assert np.isfinite(end[0]) and np.isinf(end[1]) and np.isinf(end[2])
    assert tuple(road.lane_route_leaves[i, :3]) == (True, False, False)
    assert road.route_leaving(100.0, 0, 10.0 * 30.0) is (float(end[0]) - 100.0 <= 300.0)
    assert road.route_leaving(float(end[0]) - 250.0, 0, 10.0 * 30.0)
    assert not road.route_leaving(float(end[0]) - 250.0, 1, 10.0 * 30.0)


def test_the_approach_to_a_leaving_lanes_end_slows_to_a_creep_and_never_binds_elsewhere():
    road = load_road(NET, route=ROUTE)
    end = float(road.lane_route_end_s[road.lanes.node(100.0), 0])
    d0, d1 = road.lanes_at(100.0).centers_m[:2]
    look = 300.0
    assert math.isinf(approach_top_mps(road, end - 1.5 * look, d0, look))  # not yet within the look-ahead
    s = end - 200.0
    assert approach_top_mps(road, s, d0, look) == pytest.approx(
        math.sqrt(CREEP_MPS**2 + 2.0 * APPROACH_DECEL_MPS2 * (200.0 - APPROACH_ROOM_M)))
    assert approach_top_mps(road, end - APPROACH_ROOM_M + 5.0, d0, look) == pytest.approx(CREEP_MPS)
    assert math.isinf(approach_top_mps(road, s, d1, look))  # the lane that runs on is never capped
    straight = load_road(REPO / "sumo_nets" / "highway2.net.xml")
    assert math.isinf(approach_top_mps(straight, 100.0, 0.0, look))


def test_an_ego_in_the_exit_lane_of_its_through_route_merges_into_traffic_and_goes_on(tmp_path):
    from hgtp_sumo.runner.run import run_scenario

    # the lane it must enter holds a platoon at its own speed, 16 m from front to front, that
    # it is in the middle of and cannot outrun before its lane leads off to the exit: it slows
    # and finds its way in
    humans = [{"id": f"h{k}", "start": {"edge": "m1", "lane": 1, "pos_m": 5.0 + 16.0 * k, "speed_mps": 25.0},
               "driver": {"type": "scripted", "speed_mps": 25.0}} for k in range(30)]
    data = {"name": "leave_exit_lane", "simulation": {"duration_s": 36.0, "seed": 0},
            "road": {"net": str(NET), "route": ROUTE},
            "ego": {"id": "ego", "start": {"edge": "m1", "lane": 0, "pos_m": 247.0, "speed_mps": 25.0},
                    "driver": {"type": "hierarchical_3d",
                               "tactical": {"preset": "paper", "leader": {"goal_speed_mps": 25.0}}}},
            "humans": humans,
            "success": {"kind": "ahead_in_lane", "lane": 1}}
    sc = parse_scenario(data, REPO / "scenarios" / "_test.yaml")
    res = run_scenario(sc, tmp_path)
    assert res.status == "ok", res.reason
    assert not res.metrics.collision
    with open(res.run_dir / "trajectory.csv", encoding="utf-8") as f:
        rows = [r for r in csv.DictReader(f) if r["vehicle_id"] == "ego"]
    lanes = [sc.road.sumo_lane(float(r["s_m"]), float(r["d_m"]))[2] for r in rows]
    assert lanes[0] == "m1_0"
    assert lanes[-1].startswith(("m2_", "m3_", "m4_")), lanes[-1]  # it went on along its route, past the exit
    left = next(k for k, lane in enumerate(lanes) if lane != "m1_0")
    end = float(sc.road.lane_route_end_s[sc.road.lanes.node(0.0), 0])
    assert float(rows[left]["s_m"]) < end - 40.0  # over before it had to wait at the lane's end
    assert min(float(r["speed_mps"]) for r in rows) > 10.0  # it never came near standing


def test_the_planners_replan_drops_the_table_for_a_partner_in_a_leaving_lane_and_caps_the_approach():
    road = load_road(NET, route=ROUTE)
    gains = {"lane_gains": [1.0, 4.0, 4.0]}
    cfg = TacticalConfig.preset("paper", leader=gains, follower=gains)
    assert cfg.leader.route_lookahead_s > 0.0 and cfg.follower.route_lookahead_s == 0.0
    end = float(road.lane_route_end_s[road.lanes.node(100.0), 0])
    s = end - 150.0
    d0, d1 = road.lanes_at(s).centers_m[:2]
    pl = TacticalPlanner(cfg, road, smooth_table(3), warm_up=False)
    scale = cfg.leader.terminal_scale
    # the partner in the lane that leads to the exit: no table for the ego
    res = pl.plan(np.array([s, d0, 0.0, 25.0]), np.array([s - 10.0, d0, 0.0, 25.0]))
    assert pl.problem.rp[0][RP_W_TERMINAL] == 0.0 and pl.problem.rp[1][RP_W_TERMINAL] == scale
    # and the ego in it approaches that lane's end at the profile's speed, never above
    top = approach_top_mps(road, s, d0, route_lookahead_m(25.0, cfg.leader.route_lookahead_s))
    assert top < 25.0 and np.all(res.leader_states[1:, 3] <= max(top, 25.0 - 2.0 * cfg.dt_s) + 1e-9)
    assert np.all(np.diff(res.leader_states[:, 3]) < 0.0)
    # the partner in the lane that runs on: the table's game, as everywhere
    pl.plan(np.array([s, d0, 0.0, 25.0]), np.array([s - 10.0, d1, 0.0, 25.0]))
    assert pl.problem.rp[0][RP_W_TERMINAL] == scale
