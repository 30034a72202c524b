"""Is a vehicle on SUMO's road, by SUMO's own map of it (not our road frame's lane table)?

SUMO maps every vehicle onto a lane (``vehicle.getLaneID``) with its lateral offset from that
lane's centre (``getLateralLanePosition``, + to the left). With the widths of the edge's lanes
(lane 0 rightmost) the vehicle's centre lies ``y = sum(w_0..w_{i-1}) + w_i / 2 + offset`` from the
edge's right border; its footprint (half width ``h`` [m]) is off the road when ``y - h < 0`` or
``y + h > sum(w)``, or when SUMO maps it onto no lane. Junction lanes (ids starting with ``:``)
count as on the road. This is the judgement SUMO's own driver gets too, whatever lanes our road
frame of the vehicle's route holds (the frame keeps one lane chain; an OSM edge's extra lanes are
SUMO's road all the same).
"""

from __future__ import annotations


class SumoRoadCheck:
    """Per-step off-road test of vehicles in the simulation behind ``api`` (module docstring);
    lane widths cached per edge."""

    def __init__(self, api):
        self._v = api.vehicle
        self._lane = api.lane
        self._edge = api.edge
        self._widths: dict[str, tuple[float, ...]] = {}

    def _edge_widths(self, edge: str) -> tuple[float, ...]:
        w = self._widths.get(edge)
        if w is None:
            n = int(self._edge.getLaneNumber(edge))
            w = tuple(float(self._lane.getWidth(f"{edge}_{i}")) for i in range(n))
            self._widths[edge] = w
        return w

    def off_road(self, vid: str, half_width_m: float) -> bool:
        """True when ``vid``'s footprint leaves its SUMO edge's lanes, or SUMO maps it onto none."""
        lane = self._v.getLaneID(vid)
        if not lane:
            return True
        if lane.startswith(":"):
            return False
        edge, _, idx = lane.rpartition("_")
        widths = self._edge_widths(edge)
        i = int(idx)
        y = sum(widths[:i]) + 0.5 * widths[i] + float(self._v.getLateralLanePosition(vid))
        return y - half_width_m < -1e-9 or y + half_width_m > sum(widths) + 1e-9
