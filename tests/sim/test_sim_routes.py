"""SUMO on route roads (real nets, real libsumo): frame agreement, lane keeping on the S-bend,
episode end at the route's end, and SUMO's own driver reacting to the ego after a junction."""

from __future__ import annotations

from pathlib import Path

import libsumo
import numpy as np
import pytest

from hgtp_sumo.config.scenario import parse_scenario
from hgtp_sumo.policies.registry import build_all
from hgtp_sumo.sim import SumoSession, run_episode

NETS = Path(__file__).resolve().parents[2] / "sumo_nets"
CURVED = {"net": str(NETS / "curved2.net.xml"), "from_edge": "s0", "to_edge": "s4"}


def _scenario(road, ego_start, ego_driver, human_start, human_driver, duration_s=10.0, safety=True):
    data = {
        "name": "routes", "simulation": {"duration_s": duration_s, "seed": 1}, "road": road,
        "safety": {"enabled": safety},
        "ego": {"id": "ego", "start": ego_start, "driver": ego_driver},
        "humans": [{"id": "human", "start": human_start, "driver": human_driver}],
        "success": {"kind": "no_collision"},
    }
    return parse_scenario(data, NETS / "routes_test.yaml")


def test_sumo_edge_and_lane_agree_with_our_frame_at_every_step_across_junctions():
    # the ego changes lane twice on the S-bend, a SUMO IDM car follows: every step, SUMO's edge
    # and lane index of both cars are the lane our frame puts them in, and the lateral offset
    # from SUMO's lane centre matches ours
    sc = _scenario(CURVED, {"s_m": 120.0, "lane": 0, "speed_mps": 30.0},
                   {"type": "scripted", "profile": [{"t_s": 2.0, "speed_mps": 30.0, "lane": 1},
                                                    {"t_s": 9.0, "speed_mps": 30.0, "lane": 0}]},
                   {"s_m": 60.0, "lane": 0, "speed_mps": 28.0},
                   {"type": "sumo", "car_following_model": "IDM", "desired_speed_mps": 30.0, "lane_changing": False},
                   duration_s=16.0)
    pols = build_all(sc)
    road = sc.road
    checked = junction_steps = boundary_steps = 0
    edges_seen = set()
    worst_pos = [0.0, 0.0]  # lane position error [m] on normal lanes, on junction (internal) lanes
    with SumoSession(sc) as sim:
        for pol in pols.values():
            pol.reset(road, sim.dt_s, 1)
        from hgtp_sumo.types import Observation, VehicleState
        for k in range(160):
            states = {vid: sim.state(vid) for vid in sim.vehicle_ids}
            for vid, st in states.items():
                edge, lane, lid = road.sumo_lane(st.s_m, st.d_m)
                sumo_lane = libsumo.vehicle.getLaneID(vid)
                # SUMO places the *front* bumper; our lane is at the centre: compare there
                front_s = st.s_m + 0.5 * st.length_m * np.cos(st.heading_rad)
                front_d = st.d_m + 0.5 * st.length_m * np.sin(st.heading_rad)
                f_edge, f_lane, f_lid = road.sumo_lane(front_s, front_d)
                # SUMO's position along its lane = our s (of the front) mapped onto that lane
                pos_err = abs(libsumo.vehicle.getLanePosition(vid) - road.lanes.lane_pos(sumo_lane, front_s, front_d))
                worst_pos[sumo_lane.startswith(":")] = max(worst_pos[sumo_lane.startswith(":")], pos_err)
                if sumo_lane != f_lid:
                    # at an edge/junction boundary (the lane table's 1 m nodes), or straddling a
                    # lane border mid lane change: SUMO keeps the hinted lane (the centre's)
                    near = {road.sumo_lane(front_s + ds, front_d)[2] for ds in (-1.0, 1.0)} | {lid}
                    if sumo_lane.startswith(":"):
                        # a junction lane shorter than the table's 1 m nodes (curved2's: 0.28 m) is
                        # in no node: SUMO's is right where its own arc covers the front laterally
                        S, Dl, _ = road.lanes.lane_arcs[sumo_lane]
                        if S[0] - 1.0 <= front_s <= S[-1] + 1.0 and abs(np.interp(front_s, S, Dl) - front_d) < 1.85:
                            near.add(sumo_lane)
                    assert sumo_lane in near, (k, vid, sumo_lane, f_lid, near)
                    boundary_steps += 1
                    continue
                if f_lid.startswith(":"):
                    junction_steps += 1
                else:
                    assert libsumo.vehicle.getRoadID(vid) == f_edge and libsumo.vehicle.getLaneIndex(vid) == f_lane
                    edges_seen.add(f_edge)
                checked += 1
            obs = Observation(k * sim.dt_s, k, sim.dt_s, "ego", states, {})
            sim.apply("ego", pols["ego"].act(obs))
            sim.step()
    assert checked + boundary_steps == 320 and boundary_steps < 20
    assert edges_seen >= {"s0", "c1a", "c1b", "c1c"}  # three junctions crossed by both cars
    print("worst lane position error [m] normal / junction:", worst_pos)
    assert worst_pos[0] < 0.05 and worst_pos[1] < 0.05


def test_car_following_the_s_bend_lane_at_30_mps_stays_within_20cm_of_the_lane_centre():
    sc = _scenario(CURVED, {"s_m": 20.0, "lane": 1, "speed_mps": 30.0}, {"type": "constant"},
                   {"s_m": 40.0, "lane": 0, "speed_mps": 30.0}, {"type": "constant"}, duration_s=35.0)
    pols = build_all(sc)
    worst = 0.0
    with SumoSession(sc) as sim:
        from hgtp_sumo.types import Observation
        for pol in pols.values():
            pol.reset(sc.road, sim.dt_s, 1)
        for k in range(350):
            states = {vid: sim.state(vid) for vid in sim.vehicle_ids}
            for vid in sim.vehicle_ids:
                if not libsumo.vehicle.getLaneID(vid).startswith(":"):
                    worst = max(worst, abs(libsumo.vehicle.getLateralLanePosition(vid)))
            obs = Observation(k * sim.dt_s, k, sim.dt_s, "ego", states, {})
            for vid in sim.vehicle_ids:
                sim.apply(vid, pols[vid].act(obs))
            sim.step()
        s_end = sim.state("ego").s_m
    assert s_end > 1000.0  # through all three arcs
    assert worst < 0.2


def test_episode_ends_at_the_routes_end_not_an_edges(tmp_path):
    sc = _scenario(CURVED, {"s_m": 1900.0, "lane": 1, "speed_mps": 30.0}, {"type": "constant"},
                   {"s_m": 1880.0, "lane": 0, "speed_mps": 30.0}, {"type": "constant"}, duration_s=20.0)
    log = run_episode(sc, build_all(sc))
    assert log.status == "ok"
    assert any(e.kind == "road_end" for e in log.events)
    assert log.states[-1, 0, 0] + 2.25 >= sc.road.length_m - sc.config.simulation.end_margin_m
    assert log.time_s[-1] < 3.0
    from hgtp_sumo.metrics.plots import plot_xy

    png = plot_xy(log, sc.road, tmp_path / "xy.png")  # the run in SUMO's x-y plane
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _merge_after_junction(merge: bool) -> np.ndarray:
    # curved2's junction c1d -> c2a (the end of the first arc) is at s = 361 m. The SUMO IDM human drives lane 1 at 30 m/s;
    # the ego, 25 m/s in lane 0 ahead of her, changes into her lane right after the junction.
    profile = [{"t_s": 1.0, "speed_mps": 25.0, "lane": 1}] if merge else []
    sc = _scenario(CURVED, {"s_m": 355.0, "lane": 0, "speed_mps": 25.0}, {"type": "scripted", "profile": profile},
                   {"s_m": 318.0, "lane": 1, "speed_mps": 30.0},
                   {"type": "sumo", "car_following_model": "IDM", "desired_speed_mps": 30.0, "lane_changing": False},
                   duration_s=8.0, safety=False)  # the envelope would (rightly) abort this cut-in
    log = run_episode(sc, build_all(sc))
    assert log.status == "ok" and not log.sumo_collisions
    return log.states[:, 1, 3]


def test_sumo_idm_human_brakes_for_the_ego_merging_in_front_right_after_a_junction():
    v_merge = _merge_after_junction(True)
    v_keep = _merge_after_junction(False)
    assert v_keep.min() > 29.9  # alone in her lane she keeps 30 m/s
    assert v_merge.min() < 27.0  # with the ego cut in after the junction she brakes
