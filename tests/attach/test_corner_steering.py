"""Steering through a junction corner where an acceleration lane begins: SUMO's own ramp example
(eclipse-sumo wheel, ``tools/game/ramp.sumocfg``, its own demand and 0.2 s step), the on-ramp
vehicle ``onramp.12`` taken over with default settings. Its route's third corner turns right by
45 degrees within 12 m (radius 6.6 m) exactly where the acceleration lane starts, and the lane
term draws the car into the motorway lane on its left. The car follows the corner: its heading
relative to the road moves by less than 0.2 rad per SUMO step and it stays on SUMO's lanes
(real libsumo; the configuration's end cut to just after the corner)."""

from __future__ import annotations

import numpy as np

from hgtp_sumo.road import load_road
from ramp_takeover import ONRAMP_ROUTE, attach_on_ramp

#: onramp.12 departs at 36 s; the corner (s = 386-398 m of its route) is passed 30-31 s later.
END_S = 67.0


def test_an_entry_follows_a_sharp_corner_where_its_acceleration_lane_begins(tmp_path):
    run = attach_on_ramp(tmp_path, "onramp.12", END_S)
    trip, log = run.trip, run.log
    ego = log.vehicle_ids.index("onramp.12")
    s, heading = log.states[:, ego, 0], log.states[:, ego, 2]
    assert s.max() > 396.0, s.max()  # the run covers the corner
    at = s > 380.0
    assert at.sum() >= 5
    jumps = np.abs(np.diff(heading[at]))
    assert jumps.max() < 0.2, jumps  # it steers with the corner, not across it
    assert np.abs(heading[at]).max() < 0.35, heading[at]
    assert trip["sumo_offroad_steps"] == 0, trip
    # the log holds where cars are: the motorway's cars, which the planner sees where they will
    # join the route while they are still on the road beside the ramp, enter it only on the route
    road = load_road(tmp_path / "ramp" / "ramp" / "ramp.net.xml", route=ONRAMP_ROUTE)
    join_s = road.edge_starts_m[ONRAMP_ROUTE.index("gneE7")]
    others = [j for j, vid in enumerate(log.vehicle_ids) if vid != "onramp.12"]
    before = log.states[:, others, 0] < join_s - 1.0
    beside = np.abs(log.states[:, others, 1] - 3.17) < 0.5
    assert not (before & beside).any(), "a car on the motorway beside the ramp was logged on the route's frame"
    assert not trip.get("collision", False) and "collision" not in trip["reason"], trip
