"""A 12 m truck queued through a junction corner keeps its front bumper on SUMO's lane: SUMO's own
ramp example (eclipse-sumo wheel, ``tools/game/ramp.sumocfg``, its own demand and 0.2 s step), the
exit vehicle ``offramp.9`` (vType ``truck``, 12 m) taken over with default settings. Behind the
queue of the off-ramp it crawls into the corner of junction ``gneJ5`` (curvature up to 0.157 1/m,
a 6.4 m radius) and stands there with its centre in the corner and its front on edge ``gneE16``,
which SUMO maps onto a lane and judges. Its front stays on that lane (0 steps off SUMO's road);
the trip ends with the simulation, before its handback point, as SUMO's own driver's does
(real libsumo; the configuration's end cut to a few seconds after it stops)."""

from __future__ import annotations

from ramp_takeover import attach_on_ramp

#: offramp.9 departs at 32.8 s, its centre reaches the corner (s = 495-502 m of its route) at
#: 80-85 s and stands there from 88 s.
END_S = 92.0


def test_a_truck_standing_in_a_tight_corner_keeps_its_front_in_the_lane(tmp_path):
    run = attach_on_ramp(tmp_path, "offramp.9", END_S)
    trip, log = run.trip, run.log
    ego = log.vehicle_ids.index("offramp.9")
    s, speed = log.states[:, ego, 0], log.states[:, ego, 3]
    assert 497.0 < s[-1] < 505.0, s[-1]  # it ends in the corner
    assert (speed[-10:] < 0.1).all(), speed[-10:]  # standing
    assert trip["sumo_offroad_steps"] == 0, trip
    assert trip["reason"] == "stalled" and "before the simulation's end" in trip["detail"], trip
    assert not trip.get("collision", False), trip
