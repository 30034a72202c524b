"""The route's lane graph (:mod:`hgtp_sumo.road.continuation`): which lanes continue along a
vehicle's own route and how far, checked by hand on the OSM-like nets and against SUMO's own
``vehicle.getBestLanes`` on real runs over the corpus (every lane of every route edge)."""

from __future__ import annotations

import pytest

from hgtp_sumo.road import load_road
from hgtp_sumo.road.continuation import SUMO_BEST_LANES_MIN_EDGES

from road_corpus import GAME_ROUTES, NETS, REPO_ROUTES, game_dir


def test_lane_drop_on_the_left_an_added_lane_and_a_bus_lane():
    g = load_road(NETS / "osm_lane_drop.net.xml", route="n1 n2 n3 n4".split()).route_lanes
    assert g.changes == ((0, 1), (0, 0, 1), (0, 0), (-1, 0, 0))  # n2_2 is dropped; n4_0 is a bus lane
    assert g.usable[3] == (False, True, True)
    assert g.offset[0] == (0, -1) and g.offset[1] == (0, 0, -1) and g.offset[3] == (1, 0, 0)
    # n1_1 runs into n2_2, which ends at r: its run is n1 + n2
    assert g.run_m[0][1] == pytest.approx(g.lane_lengths_m[0][1] + g.lane_lengths_m[1][2])
    bus = load_road(NETS / "osm_lane_drop.net.xml", route="n1 n2 n3 n4".split(), vclass="bus").route_lanes
    assert bus.changes[3] == (0, 0, 0) and bus.changes[2] == (0, 0)


def test_an_exit_needs_the_right_lane_and_an_entry_the_lane_change_off_the_acceleration_lane():
    ex = load_road(NETS / "osm_exit_entry.net.xml", route="m1 exit".split()).route_lanes
    assert ex.changes == ((0, 1, 2), (0,)) and ex.offset[0] == (0, -1, -2)
    en = load_road(NETS / "osm_exit_entry.net.xml", route="entry m3 m4".split()).route_lanes
    assert en.changes == ((1,), (1, 0, 0), (0, 0))
    assert en.run_m[1][0] == pytest.approx(en.lane_lengths_m[1][0])  # the acceleration lane ends


def _best_lanes_on_a_run(net, routes, step_s=0.1):
    """SUMO's ``getBestLanes`` of one car per route, read on the first step it is on each route
    edge: ``{(route index, edge): [(lane id, length, offset), ...]}``. Traffic lights are
    switched off (the net alone has no programs to run its ramp meters by)."""
    import libsumo

    libsumo.start(["sumo", "-n", str(net), "--no-step-log", "true", "--no-warnings", "true",
                   "--step-length", str(step_s), "--time-to-teleport", "-1"])
    try:
        for tl in libsumo.trafficlight.getIDList():  # ramp meters and signals off: the cars drive through
            libsumo.trafficlight.setProgram(tl, "off")
        for i, r in enumerate(routes):
            libsumo.route.add(f"r{i}", r)
            libsumo.vehicle.add(f"v{i}", f"r{i}", depart=str(3.0 * i), departLane="best", departSpeed="max")
        seen: dict = {}
        for _ in range(20000):
            libsumo.simulationStep()
            if libsumo.simulation.getMinExpectedNumber() == 0:
                break
            for v in libsumo.vehicle.getIDList():
                e = libsumo.vehicle.getRoadID(v)
                key = (int(v[1:]), e)
                if not e.startswith(":") and key not in seen:
                    seen[key] = [(b[0], b[1], b[3]) for b in libsumo.vehicle.getBestLanes(v)]
    finally:
        libsumo.close()
    return seen


def _compare(net, routes):
    """Our best lanes against SUMO's on every route edge: equal lengths (to 5 cm) and offsets within
    SUMO's look-ahead of the route's end; farther from it SUMO's horizon cuts the length short
    (never longer than ours) and the offsets still agree. Returns the lanes compared exactly."""
    seen = _best_lanes_on_a_run(net, routes)
    compared = 0
    for (i, edge), sumo_lanes in seen.items():
        g = load_road(net, route=routes[i]).route_lanes
        k = routes[i].index(edge)
        within = len(routes[i]) - k <= SUMO_BEST_LANES_MIN_EDGES
        ours = [(f"{edge}_{j}", g.length_m[k][j], g.offset[k][j]) for j in range(len(g.length_m[k]))]
        assert [s[0] for s in sumo_lanes] == [o[0] for o in ours]
        for s, o in zip(sumo_lanes, ours):
            if within:
                assert o[1] == pytest.approx(s[1], abs=0.05), (routes[i], s, o)
                compared += 1
            else:
                assert s[1] <= o[1] + 0.05, (routes[i], s, o)
            assert o[2] == s[2], (routes[i], s, o)
    # the cars drove their whole routes: every route edge seen but those a car crosses within a
    # step or two (a few metres at a junction of the OSM interchange)
    import sumolib

    lengths = {e.getID(): e.getLength() for e in sumolib.net.readNet(str(net)).getEdges()}
    missed = [(i, e) for i, r in enumerate(routes) for e in r if (i, e) not in seen]
    assert all(lengths[e] < 10.0 for _, e in missed), missed
    return compared


@pytest.mark.parametrize("net", sorted({n for n, _, _ in REPO_ROUTES}))
def test_our_best_lanes_are_sumos_on_the_repository_nets(net):
    routes = [r.split() for n, _, r in REPO_ROUTES if n == net]
    assert _compare(NETS / net, routes) >= 15


@pytest.mark.parametrize("net", sorted({n for n, _, _ in GAME_ROUTES}))
def test_our_best_lanes_are_sumos_on_the_wheels_example_nets(tmp_path, net):
    routes = [r.split() for n, _, r in GAME_ROUTES if n == net]
    assert _compare(game_dir(tmp_path) / net, routes) >= 10
