"""Lanes that lead into a route beside its own: on SUMO's ramp example (eclipse-sumo wheel,
``tools/game/ramp``) the on-ramp route's acceleration lane opens onto the motorway, whose two
lanes come from ``gneE3`` into the route's ``gneE7``; the off-ramp's ``gneE16`` joins the on-ramp's
``gneE18`` in its one lane (a zipper, not a lane beside the route's). A takeover of an on-ramp car
sees the motorway's cars where they will join its road before they cross the junction (real
libsumo)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from hgtp_sumo.bench.realworld import CORPUS, Net, copy_config
from hgtp_sumo.road import load_road

ENTRY = "gneE15 gneE17 gneE18 gneE13 gneE14 gneE7 gneE8 gneE11".split()
RAMP = next(net for net in CORPUS if net.name == "ramp")


def _net() -> Path:
    import sumo

    return Path(sumo.SUMO_HOME) / "tools" / "game" / "ramp" / "ramp.net.xml"


def test_the_motorway_feeds_the_lanes_beside_the_acceleration_lane_and_the_zipper_is_left_out():
    road = load_road(_net(), route=ENTRY)
    feeders = road.feeder_lanes
    assert feeders is not None
    assert {f.target_lane for f in feeders.values()} == {"gneE7_1", "gneE7_2"}
    assert feeders["gneE3_0"].target_lane == "gneE7_1" and feeders["gneE3_1"].target_lane == "gneE7_2"
    assert not any(lid.startswith("gneE16") for lid in feeders)  # a merge into the route's own lane
    j = road.edge_starts_m[ENTRY.index("gneE7")]
    for lid, lane in (("gneE3_0", 1), ("gneE3_1", 2)):
        f = feeders[lid]
        assert f.s_join_m == pytest.approx(j, abs=2.0)
        here = road.lanes_at(f.s_join_m + 1.0)
        assert f.d_join_m == pytest.approx(here.centers_m[lane], abs=0.2)
        assert f.to_join_m > 0.0
        # a 5 m car with its front 10 m before the end of gneE3: its centre that far (and the
        # junction lanes) before the lane it joins, less half its length
        assert f.centre_s_m(f.length_m - 10.0, 5.0) == pytest.approx(f.s_join_m - f.to_join_m - 10.0 - 2.5)
    # the junction lanes of the connection are feeders too, nearer the join
    vias = [f for lid, f in feeders.items() if lid.startswith(":")]
    assert vias and all(0.0 <= f.to_join_m < feeders["gneE3_0"].to_join_m for f in vias)


def test_a_takeover_at_the_on_ramp_sees_the_motorway_car_before_it_crosses_the_junction(tmp_path):
    import libsumo

    from hgtp_sumo import Controller

    cfg = copy_config(Net(RAMP.name, RAMP.source, RAMP.sumocfg, RAMP.files, 70.0, ("onramp.12",)), tmp_path / "ramp")
    libsumo.start(["sumo", "-c", str(cfg), "--no-step-log", "true"])
    try:
        ctl = Controller.from_config(None, ego_id="onramp.12")
        seen: list[tuple[float, float, float]] = []
        while libsumo.simulation.getTime() < 67.0:
            out = ctl.step(libsumo)
            if out.active:
                ego = out.states["onramp.12"]
                for vid, st in out.states.items():
                    if vid != "onramp.12" and libsumo.vehicle.getRoadID(vid) == "gneE3":
                        seen.append((st.s_m - ego.s_m, st.d_m, ego.s_m))
                        assert vid in ctl.link.joining  # marked: not where the log puts cars
            libsumo.simulationStep()
    finally:
        ctl.release("test over")
        libsumo.close()
    # cars still on gneE3 are in the ego's scene, on the motorway lanes beside its acceleration
    # lane, while the ego is on the ramp before that junction
    assert seen
    assert any(gap < 0.0 and -60.0 < gap and abs(d - 3.17) < 0.3 and s < 395.0 for gap, d, s in seen), seen[:20]
    assert all(math.isfinite(gap) and (abs(d - 3.17) < 0.3 or abs(d - 6.37) < 0.3) for gap, d, _ in seen)
