"""The edges that meet a route: an interchange's exit and entry ramps cross on the OSM-like net
without a junction (a bridge drawn without levels); a car on the one never meets a car on the
other, and a takeover on the exit route does not see the entry ramp's cars, though they pass
within metres of it."""

from __future__ import annotations

import math
from pathlib import Path

from hgtp_sumo.road import load_road

NETS = Path(__file__).resolve().parents[2] / "sumo_nets"


def test_the_exit_route_meets_the_motorway_but_not_the_entry_ramp_crossing_it():
    road = load_road(NETS / "osm_exit_entry.net.xml", route=["m1", "exit"])
    meets = road.meeting_edges
    assert {"m1", "exit", "m2"} <= meets  # its own edges and the motorway on from its junction
    assert "entry" not in meets and "m4" not in meets
    assert any(e.startswith(":") for e in meets)  # the junctions' internal edges
    through = load_road(NETS / "osm_exit_entry.net.xml", route=["m1", "m2", "m3", "m4"])
    assert {"entry", "exit"} <= through.meeting_edges  # both ramps join the motorway at its junctions


def test_a_takeover_on_the_exit_ramp_ignores_the_entry_ramps_cars_on_the_bridge():
    import libsumo

    from hgtp_sumo import Controller

    libsumo.start(["sumo", "-c", str(NETS / "osm_exit_entry.sumocfg"), "--no-step-log", "true"])
    try:
        ctl = Controller.from_config(None, ego_id="exit.2")
        nearest, seen = math.inf, set()
        for _ in range(900):
            out = ctl.step(libsumo)
            if out.active:
                ex, ey = libsumo.vehicle.getPosition("exit.2")
                for vid in libsumo.vehicle.getIDList():
                    if libsumo.vehicle.getRoadID(vid) == "entry":
                        x, y = libsumo.vehicle.getPosition(vid)
                        nearest = min(nearest, math.hypot(x - ex, y - ey))
                seen |= {v for v in out.states if libsumo.vehicle.getRoadID(v) == "entry"} if out.states else set()
            if out.done:
                break
            libsumo.simulationStep()
        assert out.done and ctl.reached_handback
        assert nearest < 30.0  # an entry car passed close by, across the bridge
        assert not seen
    finally:
        libsumo.close()
