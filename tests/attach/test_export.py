"""``hgtp-sumo export`` writes what a run simulates: for every shipped scenario (own routes,
on-ramp starts, ``traffic:`` flows) SUMO loading the exported ``.sumocfg`` puts every listed car
where the run inserts it, at the run's insertion time; the background traffic is the run's."""

from __future__ import annotations

import math
from pathlib import Path

import libsumo

from hgtp_sumo.config import load_scenario
from hgtp_sumo.takeover.export import export_scenario, insertion_time_s
from hgtp_sumo.sim.session import SumoSession

REPO = Path(__file__).resolve().parents[2]


def _poses(api, ids):
    return {vid: (*api.vehicle.getPosition(vid), api.vehicle.getAngle(vid), api.vehicle.getSpeed(vid),
                  api.vehicle.getRoadID(vid)) for vid in ids}


def _exported_start(ex, sc):
    """SUMO on the exported files, stepped to the step where the run's rows begin."""
    libsumo.start(["sumo", "-c", str(ex.sumocfg), "--no-step-log", "true", "--no-warnings", "true"])
    try:
        t_row0 = insertion_time_s(sc) + sc.config.simulation.step_s
        while libsumo.simulation.getTime() < t_row0 - 1e-9:
            libsumo.simulationStep()
        ids = [v.id for v in sc.config.vehicles]
        return _poses(libsumo, ids), set(libsumo.vehicle.getIDList()) - set(ids)
    finally:
        libsumo.close()


def _run_start(sc):
    with SumoSession(sc) as sim:
        api = sim._sumo.api
        ids = list(sim.vehicle_ids)
        return _poses(api, ids), set(api.vehicle.getIDList()) - set(ids), set(sim.cleared)


def test_every_shipped_scenario_exports_what_the_run_inserts(tmp_path):
    paths = sorted(p for p in (REPO / "scenarios").rglob("*.yaml") if "sweeps" not in p.parts)
    kinds = set()
    for path in paths:
        sc = load_scenario(path)
        if sc.config.traffic is not None and path.stem != "dense_curved":
            continue  # one traffic scenario (the warm-up costs a second each)
        ex = export_scenario(sc, tmp_path / path.stem)
        assert ex.sumocfg.is_file() and ex.routes.is_file() and ex.net.is_file() and ex.controller.is_file()
        ref, ref_bg, cleared = _run_start(sc)
        got, got_bg = _exported_start(ex, sc)
        for v in sc.config.vehicles:
            (x0, y0, a0, v0, e0), (x1, y1, a1, v1, e1) = ref[v.id], got[v.id]
            where = f"{path.stem}/{v.id}"
            # the front bumper exactly where the run puts it, on the same edge, at the start speed
            assert math.hypot(x1 - x0, y1 - y0) < 1e-6, (where, x0, y0, x1, y1)
            assert e1 == e0 and v1 == v0, where
            if sc.start_heading(v) == 0.0 or v.id in sc.approach_starts:
                # SUMO heads a departing car along its lane's chord, a run along our smoothed
                # line's tangent: the same to 0.05 deg at these starts (exactly on straight
                # edges; a 5 m chord on the S-bend's R = 300 m turns by up to 0.48 deg)
                assert abs((a1 - a0 + 180.0) % 360.0 - 180.0) < 0.05, (where, a0, a1)
        kinds |= {"own_route"} if sc.vehicle_routes else set()
        kinds |= {"ramp_start"} if sc.approach_starts else set()
        if sc.config.traffic is not None:
            kinds.add("traffic")
            assert ex.notes and "insertion zones" in ex.notes[-1]
            # the same background cars (SUMO's flows, same seed), but for those the run removed
            assert len(ref_bg) > 20 and got_bg == ref_bg | cleared, (sorted(ref_bg ^ got_bg), cleared)
        if not sc.road.is_straight and any(v.id not in sc.approach_starts for v in sc.config.vehicles):
            kinds.add("route_road")
    assert kinds == {"own_route", "ramp_start", "traffic", "route_road"}, kinds


def test_the_users_route_files_of_a_traffic_scenario_are_exported(tmp_path):
    own = REPO / "tests" / "traffic" / "data" / "own_traffic.rou.xml"
    sc = load_scenario(REPO / "scenarios" / "traffic" / "dense_highway.yaml",
                       ["traffic.flows=[]", f"traffic.route_files=[{own}]", "traffic.warmup_s=20.0"])
    ex = export_scenario(sc, tmp_path / "exp")
    assert [p.read_text() for p in ex.route_files] == [own.read_text()]
    assert f'value="{ex.routes.name},{ex.route_files[0].name}"' in ex.sumocfg.read_text()
    ref, ref_bg, cleared = _run_start(sc)
    got, got_bg = _exported_start(ex, sc)
    assert any(v.startswith("own.") for v in ref_bg) and got_bg == ref_bg | cleared
    assert math.hypot(got["ego"][0] - ref["ego"][0], got["ego"][1] - ref["ego"][1]) < 1e-6


def test_sumo_departs_a_car_by_its_front_at_departpos_and_poslat_heading_along_its_lanes_chord(tmp_path):
    """The SUMO facts the export relies on (and why export -> attach is not bit for bit on
    curves): with the plain lane-change model SUMO puts a departing car's front bumper at
    ``departPos`` (lane-length units) and ``departPosLat`` exactly, and heads it along the chord of
    its lane polyline from its back to its front -- not along the lane's tangent at the car."""
    import sumolib
    from sumolib import geomhelper as g

    net_path = REPO / "sumo_nets" / "curved2.net.xml"
    net = sumolib.net.readNet(str(net_path))
    path, _ = net.getShortestPath(net.getEdge("s0"), net.getEdge("s4"))
    lane = path[2].getLanes()[1]  # a lane on an arc (whatever the net cuts the arcs into)
    shape, length = lane.getShape(), lane.getLength()
    scale = g.polyLength(shape) / length
    pos, lat = 0.5 * length + 1.3, 0.4  # front bumper off a shape point, 0.4 m left of the centre
    (tmp_path / "r.rou.xml").write_text(
        '<routes><vType id="t" length="4.5" sigma="0"/>'
        f'<route id="r" edges="{" ".join(e.getID() for e in path)}"/>'
        f'<vehicle id="v" type="t" route="r" departEdge="2" depart="0" departLane="1" departPos="{pos!r}" '
        f'departPosLat="{lat!r}" departSpeed="0"/></routes>')
    libsumo.start(["sumo", "-n", str(net_path), "-r", str(tmp_path / "r.rou.xml"), "--step-length", "0.1",
                   "--no-step-log", "true"])
    try:
        libsumo.simulationStep()
        x, y = libsumo.vehicle.getPosition("v")
        angle = libsumo.vehicle.getAngle("v")
    finally:
        libsumo.close()
    fx, fy = g.positionAtShapeOffset(shape, pos * scale)
    rot = g.rotationAtShapeOffset(shape, pos * scale)  # CCW from +x
    assert math.hypot(x - (fx - lat * math.sin(rot)), y - (fy + lat * math.cos(rot))) < 1e-9
    bx, by = g.positionAtShapeOffset(shape, (pos - 4.5) * scale)
    brot = g.rotationAtShapeOffset(shape, (pos - 4.5) * scale)
    # the chord between the back and the front, both lat beside the lane
    dx = fx - lat * math.sin(rot) - (bx - lat * math.sin(brot))
    dy = fy + lat * math.cos(rot) - (by + lat * math.cos(brot))
    chord = (90.0 - math.degrees(math.atan2(dy, dx))) % 360.0
    tangent = (90.0 - math.degrees(rot)) % 360.0
    assert abs(angle - chord) < 1e-9 and abs(angle - tangent) > 1e-3
