"""Where the ego's lane ends, as a stopped obstacle for the safety envelope.

An acceleration lane (or any lane that ends before the route does) is a wall across the lane at
its end: SUMO stops a car there, or lets a car moved from outside leave the net (docs/sumo.md,
'End of route, end of lane').
The envelope (:mod:`hgtp_sumo.safety.envelope`) treats the end of the lane holding the ego's
centre like a stopped car ahead under RSS's rear-car rule: keeping the candidate acceleration
``a`` for its response time ``rho`` and then braking at ``b_e``, the ego must stop
:data:`MERGE_ROOM_M` short of the end -- where it waits for a gap with room to merge from
standing -- and, while it merges out of the lane (the gate passed the change), ``min_gap`` short.
So the ego never drives past the end of its lane. Only RSS's tier: a comfort tier at 2.5 m/s^2
would bind over the whole length of an acceleration lane and keep the ego from reaching the
traffic's speed, and a 4.5 m/s^2 tier stopped the two-car on-ramp ego (``onramp_from_ramp``) before
it could merge ahead of the human (so a car behind the ego in its acceleration lane may have to
brake hard when the ego stops there).

:class:`LaneEnds` precomputes, per node of the road's lane table and lane slot, the ``s`` where
that lane ends (``inf`` where it runs to the route's end): a lane continues from one node to the
next where a lane of the next node has its centre within half a lane width (the tactical layer's
and ``SafetyEnvelope.own_lane_ends``'s test), and stops where it stops continuing along the
vehicle's route even though a lane runs on there (``Road.lane_route_cut_s``: no connection along
the route, or a lane its vClass may not use). Lanes by the project's lane rule
(:meth:`~hgtp_sumo.road.lanes.LaneSet.lane_of`); a car off the road's lanes (e.g. on an on-ramp
beside the road, ``Road.approach``) has no lane end here.
"""

from __future__ import annotations

import math

import numpy as np

from ..road import Road
from ..road.continuation import geometric_lane_ends

#: Where the ego stops [m] short of its lane's end unless it is merging out of it: room to merge
#: from standing (the planners' kinematic bicycle, 3 m wheelbase and 5 deg steering, moves over a
#: 3.7 m lane in about 23 m of travel).
MERGE_ROOM_M = 30.0


class LaneEnds:
    """The ``s`` [m] where each lane of ``road`` ends (module docstring)."""

    def __init__(self, road: Road):
        self.road = road
        table = road.lanes
        self._end: np.ndarray | None = None
        if table is None:  # one straight edge: its lanes run to the route's end
            return
        end = geometric_lane_ends(table)
        if road.lane_route_cut_s is not None:  # lanes that stop continuing along the route earlier
            end = np.minimum(end, road.lane_route_cut_s)
        if np.isfinite(end).any():
            self._end = end

    @property
    def any(self) -> bool:
        """True when some lane of the road ends before the route does."""
        return self._end is not None

    def end_s(self, s_m: float, d_m: float) -> float:
        """``s`` [m] where the lane holding ``d_m`` at ``s_m`` ends; ``inf`` when it runs to the
        route's end or ``d_m`` is in none of the road's lanes there."""
        if self._end is None or not math.isfinite(s_m + d_m):
            return math.inf
        table = self.road.lanes
        lanes = table.at(s_m)
        j = lanes.lane_of(d_m)
        if j < 0:
            return math.inf
        return float(self._end[table.node(s_m), j])


def max_accel_to_stop(gap_m: float, speed_mps: float, response_s: float, decel_mps2: float) -> float:
    """The largest acceleration [m/s^2] that, kept for ``response_s`` and followed by braking at
    ``decel_mps2``, stops a car at ``speed_mps`` within ``gap_m`` (speed floored at 0); ``-inf``
    when even braking at ``decel_mps2`` from now does not."""
    v, rho, b = max(speed_mps, 0.0), response_s, decel_mps2
    if gap_m <= 0.0:
        return 0.0 if v == 0.0 else -math.inf
    if v * v / (2.0 * b) > gap_m:
        return -math.inf
    # speed u after rho (u >= 0): rho (v + u) / 2 + u^2 / (2 b) <= gap
    disc = (0.5 * b * rho) ** 2 + 2.0 * b * (gap_m - 0.5 * rho * v)
    u = -0.5 * b * rho + math.sqrt(disc) if disc >= 0.0 else -1.0
    if u >= 0.0 and rho > 0.0:
        return (u - v) / rho
    return -v * v / (2.0 * gap_m)  # it has to stop within the response time
