"""Routes over the real-world corpus load as one road frame each -- exits, entries, lane indices
that shift at junctions, lanes dropped on either side, edges cut at an angle -- and the frame
names the lane SUMO has a car on, all along SUMO's own run of the route."""

from __future__ import annotations

import math

import pytest

from hgtp_sumo.road import load_road

from road_corpus import GAME_ROUTES, NETS, REPO_ROUTES, game_dir

CASES = [(NETS, n, k, r) for n, k, r in REPO_ROUTES] + [(None, n, k, r) for n, k, r in GAME_ROUTES]


def _net(tmp_path_factory, base, name):
    return (base if base is not None else game_dir(tmp_path_factory.getbasetemp())) / name


@pytest.mark.parametrize("base, net, kind, route", CASES, ids=[f"{n.split('/')[0]}-{k}-{i}" for i, (_, n, k, _) in enumerate(CASES)])
def test_the_route_loads_with_every_lane_of_its_first_edge_at_its_start(tmp_path_factory, base, net, kind, route):
    import sumolib

    path = _net(tmp_path_factory, base, net)
    road = load_road(path, route=route.split())
    assert road.edges == tuple(route.split())
    first = sumolib.net.readNet(str(path)).getEdge(route.split()[0])
    assert road.lanes.count[0] == first.getLaneNumber()
    assert road.lanes.min_lanes >= 1
    assert road.lanes.at(0.0).lane_ids == tuple(ln.getID() for ln in first.getLanes())
    # the route can be driven: some lane of every edge reaches the route's end
    assert road.route_lanes.blocked_at() is None


@pytest.mark.parametrize("base, net", sorted({(b, n) for b, n, _, _ in CASES}, key=lambda x: x[1]))
def test_the_frame_names_the_lane_sumo_drives_on(tmp_path_factory, base, net):
    """SUMO's own cars (lane changes on) drive every route of the net; each 0.5 s their centre is
    mapped into their route's frame and back to a SUMO lane, which must be the lane SUMO reports
    (cars in the middle of a lane change or on a junction are skipped)."""
    import libsumo

    path = _net(tmp_path_factory, base, net)
    routes = [r.split() for b, n, _, r in CASES if n == net]
    roads = [load_road(path, route=r) for r in routes]
    libsumo.start(["sumo", "-n", str(path), "--no-step-log", "true", "--no-warnings", "true",
                   "--step-length", "0.1", "--time-to-teleport", "-1"])
    checked, wrong = 0, []
    try:
        for tl in libsumo.trafficlight.getIDList():
            libsumo.trafficlight.setProgram(tl, "off")
        for i, r in enumerate(routes):
            libsumo.route.add(f"r{i}", r)
            for j in range(3):
                libsumo.vehicle.add(f"v{i}.{j}", f"r{i}", depart=str(2.0 * (3 * i + j)), departLane="random",
                                    departSpeed="max")
        hints: dict = {}
        for step in range(20000):
            libsumo.simulationStep()
            if libsumo.simulation.getMinExpectedNumber() == 0:
                break
            if step % 5:
                continue
            for v in libsumo.vehicle.getIDList():
                lane = libsumo.vehicle.getLaneID(v)
                if lane.startswith(":") or abs(libsumo.vehicle.getLateralLanePosition(v)) > 0.3:
                    continue
                pos = libsumo.vehicle.getLanePosition(v)
                length = libsumo.lane.getLength(lane)
                half = 0.5 * libsumo.vehicle.getLength(v)
                if pos - half < 1.0 or pos > length - 1.0:
                    continue  # centre near a lane end: the next or previous lane may hold it
                road = roads[int(v[1:].split(".")[0])]
                x, y = libsumo.vehicle.getPosition(v)
                a = math.radians(libsumo.vehicle.getAngle(v))
                s, d = road.to_road(x - half * math.sin(a), y - half * math.cos(a), hints.get(v, math.nan))
                hints[v] = s
                got = road.sumo_lane(s, d)[2]
                checked += 1
                if got != lane:
                    wrong.append((v, round(s, 1), round(d, 2), lane, got))
    finally:
        libsumo.close()
    assert checked >= 100
    assert not wrong, wrong[:10]
