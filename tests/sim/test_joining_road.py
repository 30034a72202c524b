"""A car on a road that joins the ego's route at a junction is seen beside the road before it
enters: a one-lane road ``side`` runs beside the ego's one-lane road ``in`` and joins it where
``out`` begins with two lanes, ``side`` feeding the left one (an OSM motorway's parallel merge, as
on SUMO's A10KW example, where a lane change into that lane at the junction met a car on the
joining road that the ego did not see). Real netconvert and libsumo."""

from __future__ import annotations

import subprocess
from pathlib import Path

import libsumo
import pytest

from hgtp_sumo.sim.ego_link import EgoLink
from hgtp_sumo.takeover.controller import road_for_route

ROUTE = ["in", "out"]


@pytest.fixture(scope="module")
def merge_net(tmp_path_factory) -> Path:
    import sumo

    folder = tmp_path_factory.mktemp("joining")
    (folder / "m.nod.xml").write_text(
        '<nodes><node id="a" x="0" y="0"/><node id="s" x="0" y="6"/><node id="b" x="500" y="0"/>'
        '<node id="c" x="1000" y="0"/></nodes>', encoding="utf-8")
    (folder / "m.edg.xml").write_text(
        '<edges><edge id="in" from="a" to="b" numLanes="1" speed="30" width="3.2" shape="0,-3.2 500,-3.2"/>'
        '<edge id="side" from="s" to="b" numLanes="1" speed="30" width="3.2" shape="0,6 400,6 500,0"/>'
        '<edge id="out" from="b" to="c" numLanes="2" speed="30" width="3.2"/></edges>', encoding="utf-8")
    (folder / "m.con.xml").write_text(
        '<connections><connection from="in" to="out" fromLane="0" toLane="0"/>'
        '<connection from="side" to="out" fromLane="0" toLane="1"/></connections>', encoding="utf-8")
    net = folder / "m.net.xml"
    subprocess.run([str(Path(sumo.SUMO_HOME) / "bin" / "netconvert"), "-n", "m.nod.xml", "-e", "m.edg.xml",
                    "-x", "m.con.xml", "-o", net.name, "--no-turnarounds", "true"], check=True, cwd=folder,
                   capture_output=True)
    return net


def test_the_joining_edges_are_the_roads_ending_at_the_routes_junctions(merge_net):
    road = road_for_route(merge_net, ROUTE)
    assert "side" in road.joining_edges
    assert not set(ROUTE) & road.joining_edges  # the route's own edges are on the road
    assert road.joining_edges <= road.meeting_edges


def _seen(net: Path, side_pos_m: float) -> tuple[bool, float, float]:
    """(the car on ``side`` is among the ego's observed cars, its d [m], the road's left paved
    edge at its s [m]) with the ego on ``in`` 20 m before the junction and the other car standing
    ``side_pos_m`` along ``side``."""
    libsumo.start(["sumo", "-n", str(net), "--step-length", "0.1", "--no-step-log", "true"])
    try:
        libsumo.route.add("r_in", ROUTE)
        libsumo.route.add("r_side", ["side", "out"])
        libsumo.vehicle.add("ego", "r_in", departLane="0", departPos="480", departSpeed="0")
        libsumo.vehicle.add("other", "r_side", departLane="0", departPos=str(side_pos_m), departSpeed="0")
        libsumo.simulationStep()
        road = road_for_route(net, ROUTE)
        seen = EgoLink(libsumo, "ego", road, 100.0).observe()
        if "other" not in seen:
            return False, float("nan"), float("nan")
        st = seen["other"]
        return True, st.d_m, road.lanes_at(st.s_m).edge_hi_m
    finally:
        libsumo.close()


def test_a_car_on_a_joining_road_beside_the_route_is_seen_before_the_junction(merge_net):
    seen, d, edge = _seen(merge_net, 485.0)
    assert seen, "the car on the joining road, 15 m before it enters the lane beside the ego, was not seen"
    assert 1.0 < d - edge <= 5.0, (d, edge)  # beside the road: beyond the 1 m any car may be off it
    far, _, _ = _seen(merge_net, 300.0)  # where the joining road still runs 7.6 m off the road's edge
    assert not far
