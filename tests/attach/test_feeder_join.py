"""A motorway car crossing into the lane beside an acceleration lane at a junction corner: SUMO's
own ramp example (eclipse-sumo wheel, ``tools/game/ramp.sumocfg``, its own demand and 0.2 s step),
where the motorway's ``gneE3`` meets the on-ramp route's ``gneE7`` at ``gneJ4`` while the route
turns right there. The truck ``highway1.10`` (12 m) crosses onto ``gneE7_1`` just as the on-ramp
car ``onramp.2``, taken over with default settings, reaches the start of its acceleration lane;
for its first metres on that lane the truck's centre still projects beside the frame's lanes
there. It stays in the ego's scene throughout, beside the acceleration lane, and the ego does not
change lanes into it (real libsumo; the configuration's end cut to just after that moment)."""

from __future__ import annotations

import math

from hgtp_sumo.bench.realworld import Net, copy_config
from ramp_takeover import RAMP, attach_on_ramp

#: onramp.2 departs at 6.2 s; the truck crosses gneJ4 beside it at 38.2-38.8 s.
END_S = 41.0
TRUCK = "highway1.10"


def test_a_car_turning_into_the_lane_beside_the_ego_at_the_junction_stays_in_its_scene(tmp_path):
    import libsumo

    from hgtp_sumo import Controller

    cfg = copy_config(Net(RAMP.name, RAMP.source, RAMP.sumocfg, RAMP.files, END_S, ("onramp.2",)), tmp_path / "ramp")
    libsumo.start(["sumo", "-c", str(cfg), "--no-step-log", "true", "--no-warnings", "true"])
    lanes: list[str] = []
    try:
        ctl = Controller.from_config(None, ego_id="onramp.2")
        while libsumo.simulation.getTime() < END_S - 1.0:
            out = ctl.step(libsumo)
            if out.active and TRUCK in libsumo.vehicle.getIDList():
                lane = libsumo.vehicle.getLaneID(TRUCK)
                if lane in (":gneJ4_1_0", "gneE7_1") and libsumo.vehicle.getLanePosition(TRUCK) < 15.0:
                    lanes.append(lane)
                    st = out.states.get(TRUCK)
                    assert st is not None, f"'{TRUCK}' on {lane} missing from the ego's scene"
                    # beside the acceleration lane, heading along it, its front where SUMO puts it
                    assert abs(st.d_m - 3.17) < 0.3 and abs(st.heading_rad) < 0.15, (lane, st)
                    assert math.isfinite(st.s_m)
            libsumo.simulationStep()
    finally:
        ctl.release("test over")
        libsumo.close()
    assert ":gneJ4_1_0" in lanes and lanes.count("gneE7_1") >= 2, lanes  # the run covers the crossing


def test_the_entry_does_not_change_lanes_into_the_car_crossing_the_junction(tmp_path):
    run = attach_on_ramp(tmp_path, "onramp.2", END_S)
    trip, log = run.trip, run.log
    assert not trip.get("collision", False) and "collision" not in trip["reason"], trip
    assert trip["sumo_offroad_steps"] == 0, trip
    assert not log.sumo_collisions, log.sumo_collisions
    assert log.time_s[-1] > 33.5  # past the moment the truck enters the lane beside the ego
