"""Vehicles on their own routes (real on-ramp net, real libsumo): a SUMO-driven car and an
externally moved car come from the on-ramp onto the ego's road. Each is inserted on its own
route; the externally moved one gets the hints of the lane it is in (the ramp's while it is off
the road's lanes); SUMO's lane of both agrees with ours at every step; both are observed in the
road's frame (on the ramp: the projection onto the road's reference line, beside the road)."""

from __future__ import annotations

from pathlib import Path

import libsumo
import numpy as np

from hgtp_sumo.config.scenario import parse_scenario
from hgtp_sumo.policies.registry import build_all
from hgtp_sumo.sim import SumoSession
from hgtp_sumo.sim.vtypes import additional_xml
from hgtp_sumo.types import Observation

NETS = Path(__file__).resolve().parents[2] / "sumo_nets"
RAMP = ["ramp", "merge", "out"]


def _scenario():
    data = {
        "name": "ramp_routes", "simulation": {"duration_s": 14.0, "seed": 1},
        "road": {"net": str(NETS / "onramp.net.xml"), "route": ["in", "merge", "out"]},
        "safety": {"enabled": False},
        "ego": {"id": "ego", "start": {"s_m": 560.0, "lane": 1, "speed_mps": 25.0}, "driver": {"type": "constant"}},
        "humans": [
            {"id": "idm", "route": RAMP, "start": {"edge": "ramp", "lane": 0, "pos_m": 150.0, "speed_mps": 25.0},
             "driver": {"type": "sumo", "car_following_model": "IDM", "lane_changing": True}},
            {"id": "scripted", "route": RAMP, "start": {"edge": "ramp", "lane": 0, "pos_m": 270.0, "speed_mps": 25.0},
             "driver": {"type": "scripted", "profile": [{"t_s": 0.5, "speed_mps": 25.0, "lane": 0},
                                                         {"t_s": 6.0, "speed_mps": 25.0, "lane": 2}]}},
        ],
        "success": {"kind": "no_collision"},
    }
    return parse_scenario(data, NETS / "ramp_routes_test.yaml")


def test_cars_from_the_ramp_are_inserted_on_their_route_and_agree_with_sumo_at_every_step():
    sc = _scenario()
    assert 'edges="ramp merge out"' in additional_xml(sc)
    road = sc.road
    pols = build_all(sc)
    lanes_seen: dict[str, list[str]] = {"idm": [], "scripted": []}
    s_seen: dict[str, list[float]] = {"idm": [], "scripted": []}
    checked = boundary = 0
    worst_pos = 0.0
    with SumoSession(sc) as sim:
        for pol in pols.values():
            pol.reset(road, sim.dt_s, 1)
        assert libsumo.vehicle.getRoute("idm") == tuple(RAMP)
        assert libsumo.vehicle.getRoute("scripted") == tuple(RAMP)
        for k in range(130):
            states = {vid: sim.state(vid) for vid in sim.vehicle_ids}
            for vid in ("idm", "scripted"):
                st = states[vid]
                x, y = libsumo.vehicle.getPosition(vid)
                # observed in the road frame: the projection of SUMO's centre point
                phi = np.radians(90.0 - libsumo.vehicle.getAngle(vid))
                xc, yc = x - 2.25 * np.cos(phi), y - 2.25 * np.sin(phi)
                xr, yr = road.to_xy(st.s_m, st.d_m)
                assert np.hypot(xr[0] - xc, yr[0] - yc) < 0.01
                lid = libsumo.vehicle.getLaneID(vid)
                front = (st.s_m + 2.25 * np.cos(st.heading_rad), st.d_m + 2.25 * np.sin(st.heading_rad))
                # SUMO's lane position = our s of the front mapped onto SUMO's lane (the ramp too)
                table = road.lanes if lid in road.lanes.lane_arcs else road.approach
                pos_err = abs(libsumo.vehicle.getLanePosition(vid) - table.lane_pos(lid, front[0], front[1]))
                worst_pos = max(worst_pos, pos_err)
                ours = sim.sumo_lane(vid, *front)[2]
                if lid != ours:
                    # within 1 m of an edge/junction boundary (the tables' nodes), or straddling a
                    # lane border while changing lanes: SUMO keeps the hinted lane (the centre's)
                    near = {sim.sumo_lane(vid, front[0] + ds, front[1])[2] for ds in (-1.0, 1.0)}
                    near.add(sim.sumo_lane(vid, st.s_m, st.d_m)[2])
                    assert lid in near, (k, vid, lid, ours, near)
                    boundary += 1
                else:
                    checked += 1
                if lid == "ramp_0":  # beside the road: off its lanes by the lane rule
                    assert road.lanes_at(st.s_m).lane_of(st.d_m) == -1
                lanes_seen[vid].append(lid)
                s_seen[vid].append(st.s_m)
            obs = Observation(k * sim.dt_s, k, sim.dt_s, "ego", states, {})
            for vid in sim.vehicle_ids:
                if vid not in sim.sumo_driven:
                    sim.apply(vid, pols[vid].act(obs))
            sim.step()
    assert boundary < 10 and checked + boundary == 260
    print("worst lane position error [m]:", worst_pos)
    assert worst_pos < 0.05
    for vid in ("idm", "scripted"):
        assert lanes_seen[vid][0] == "ramp_0"
        assert any(lid.startswith("merge_") for lid in lanes_seen[vid])  # it joined the ego's road
        assert np.all(np.diff(s_seen[vid]) > 0)  # s continuous and increasing from the ramp on
    # its lanes are counted at its s: lane 2 on "merge" is the left lane
    assert lanes_seen["scripted"][-1] == "merge_2"


def test_an_approach_start_is_projected_into_the_road_frame():
    sc = _scenario()
    off = sc.approach_starts["idm"]
    assert (off.edge, off.lane, off.pos_m) == ("ramp", 0, 150.0)
    # the ramp runs ~11 degrees to the road, ~27 m to its right at pos 150 m
    assert 440.0 < off.s_m < 455.0 and -30.0 < off.d_m < -24.0
    assert 0.15 < off.heading_rad < 0.25
    assert sc.vehicle_routes["idm"].approach_edges == ("ramp",)
    # the resolved config keeps the approach start in SUMO's terms and loads again
    import yaml

    again = parse_scenario(yaml.safe_load(sc.resolved_yaml()), NETS / "ramp_routes_test.yaml")
    assert again.config_hash == sc.config_hash and again.approach_starts["idm"] == off


def test_replot_remakes_the_xy_picture_with_the_ramp_lane(tmp_path):
    # `hgtp-sumo plot RUN_DIR` (run.plot_run) remakes trajectory_xy.png from the run's resolved
    # scenario, and plot_xy draws the ramp (the ego's approach): both borders of ramp_0 lie half
    # its width from SUMO's own lane shape
    import sumolib

    from hgtp_sumo.metrics.plots import _approach_borders
    from hgtp_sumo.runner.run import plot_run, run_scenario

    data = {
        "name": "ramp_xy", "simulation": {"duration_s": 2.0, "seed": 1},
        "road": {"net": str(NETS / "onramp.net.xml"), "route": ["in", "merge", "out"]},
        "outputs": {"plot": False},
        "ego": {"id": "ego", "route": RAMP, "start": {"edge": "ramp", "lane": 0, "pos_m": 200.0, "speed_mps": 25.0},
                "driver": {"type": "constant"}},
        "humans": [{"id": "human", "start": {"s_m": 560.0, "lane": 1, "speed_mps": 25.0}, "driver": {"type": "constant"}}],
        "success": {"kind": "no_collision"},
    }
    sc = parse_scenario(data, NETS / "ramp_xy_test.yaml")
    res = run_scenario(sc, tmp_path)
    assert not (res.run_dir / "trajectory_xy.png").exists()
    paths = plot_run(res.run_dir)
    assert res.run_dir / "trajectory_xy.png" in paths
    assert (res.run_dir / "trajectory_xy.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    lane = sumolib.net.readNet(str(NETS / "onramp.net.xml")).getLane("ramp_0")
    borders = _approach_borders(sc.road, 0.0, sc.road.length_m)
    assert len(borders) >= 2
    for bx, by in borders[:2]:
        mid = slice(len(bx) // 4, 3 * len(bx) // 4)  # away from the lane's ends
        dist = [sumolib.geomhelper.distancePointToPolygon(tuple(p), lane.getShape()) for p in np.column_stack([bx[mid], by[mid]])]
        assert np.allclose(dist, 0.5 * lane.getWidth(), atol=0.05), (min(dist), max(dist))


def test_replot_of_a_folder_whose_scenario_no_longer_loads_keeps_the_other_pictures(tmp_path, capsys):
    # a run folder from before its net changed (curved2's edge ids did): the x-y picture is skipped
    # with a note naming why, the time-domain pictures are still remade
    from hgtp_sumo.runner.run import plot_run, run_scenario

    data = {
        "name": "replot_old", "simulation": {"duration_s": 1.0, "seed": 1},
        "road": {"net": str(NETS / "onramp.net.xml"), "route": ["in", "merge", "out"]},
        "outputs": {"plot": False},
        "ego": {"id": "ego", "start": {"s_m": 100.0, "lane": 0, "speed_mps": 25.0}, "driver": {"type": "constant"}},
        "humans": [{"id": "human", "start": {"s_m": 160.0, "lane": 1, "speed_mps": 25.0}, "driver": {"type": "constant"}}],
        "success": {"kind": "no_collision"},
    }
    res = run_scenario(parse_scenario(data, NETS / "replot_old_test.yaml"), tmp_path)
    resolved = res.run_dir / "config.resolved.yaml"
    text = resolved.read_text()
    assert "- merge" in text
    resolved.write_text(text.replace("- merge", "- merge_old"))
    paths = plot_run(res.run_dir)
    assert paths and all(p.exists() for p in paths)
    assert not (res.run_dir / "trajectory_xy.png").exists()
    err = capsys.readouterr().err
    assert "note: trajectory_xy.png not remade" in err and "merge_old" in err
