"""The AV's approach to the end of a lane that leads off its route: it slows in time to merge
behind, and never comes to rest before it must.

A lane that leads off the AV's route (``Road.route_leaving``: the exit lane of a through route,
the motorway's lanes on an exit route, a lane running into one its vClass may not use) has to be
left before its route end ``s_e`` (``Road.lane_route_end_s``). The lane terms fence it well before
(``tactical.terms.lanes_for_car``, ``route_lookahead_s``); when the lane it must enter is full
beside it, the AV must not race on to the end and stand there -- a standing bicycle cannot move
sideways, and a car entering a moving lane from rest needs a gap that dense traffic never leaves.
So while the AV's centre is in such a lane, its top speed at ``s`` is

    v_top(s) = sqrt(v_c^2 + 2 b max(s_e - R - s, 0))

(``b`` = :data:`APPROACH_DECEL_MPS2`, ``R`` = :data:`APPROACH_ROOM_M`, ``v_c`` =
:data:`CREEP_MPS`): it slows gently, the cars beside it pass and open a gap behind them, and it
reaches the waiting point ``R`` short of the end at a creep speed at which it still steers. The
profile is the same kind as the speed limits' (``tactical.speed_limits``) and is applied through
the same hard bound of the leader's acceleration. A dead end (an acceleration lane, a dropped
lane) is not capped: the merge game runs there to the lane's end, which the safety envelope's
lane-end rule guards (``safety.lane_end``).
"""

from __future__ import annotations

import math

from ..road import Road

#: Deceleration [m/s^2] of the approach profile (the speed limits' top-speed profile's).
APPROACH_DECEL_MPS2 = 2.0
#: Where the profile reaches the creep speed [m] before the lane's route end: the safety
#: envelope's waiting point (30 m of room to merge from standing, half a car and its 1 m gap)
#: and a few metres, so the profile, not the envelope's emergency tier, slows the car.
APPROACH_ROOM_M = 40.0
#: The speed [m/s] the profile never goes below: the bicycle turns toward the next lane.
CREEP_MPS = 3.0


def approach_top_mps(road: Road, s_m: float, d_m: float, lookahead_m: float) -> float:
    """The top speed [m/s] of an AV at ``(s_m, d_m)`` on ``road`` approaching the route end of
    the lane its centre is in (module docstring), or ``inf`` when that lane does not lead off the
    route within ``lookahead_m`` [m] per lane change (``Road.route_leaving``; always on a road
    whose lanes all run to the route's end)."""
    if road.lane_route_leaves is None or road.lanes is None or not math.isfinite(s_m + d_m):
        return math.inf
    lanes = road.lanes_at(s_m)
    k = lanes.lane_of(d_m)
    if k < 0 or not road.route_leaving(s_m, k, lookahead_m):
        return math.inf
    s_end = float(road.lane_route_end_s[road.lanes.node(s_m), k])
    room = max(s_end - APPROACH_ROOM_M - s_m, 0.0)
    return math.sqrt(CREEP_MPS * CREEP_MPS + 2.0 * APPROACH_DECEL_MPS2 * room)
