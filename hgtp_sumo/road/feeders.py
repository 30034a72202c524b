"""Lanes that feed into a route at its junctions, and where a car on one of them will join it.

At a junction of the route another road may lead into the route's next edge: the motorway into
which an on-ramp's acceleration lane opens, an off-ramp's branch joining a collector road. A car on
such a *feeder lane* is beside the route's frame, not on it (the frame there holds the route's own
lanes: the ramp), so a projection onto the frame misses it until it crosses the junction -- for a
motorway car at 25 m/s, a few metres behind an ego that has just entered its acceleration lane.
:func:`feeder_lanes` maps each feeder lane (and the junction lanes of its connection) to the
route lane it leads into; :meth:`FeederLane.centre_s_m` places a car on it in the frame where it will
be: as far before the start of that route lane, along its own lanes, as it is from there now, on
that lane's centre, heading along it. Once on that route lane, a car still turning into it at the
junction corner has its centre beside the frame's lanes there (before the lane starts in the
frame, or outside its edges), where a projection misses it again; :func:`centre_on_lane` places it
by its position along that lane: the same rule continued.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .continuation import via_chain


@dataclass(frozen=True, slots=True)
class FeederLane:
    """A lane leading into the route's lane ``target_lane``, which starts at ``s_join_m``,
    ``d_join_m`` of the route's frame [m]; ``to_join_m``: from this lane's end to that start
    along the connection's junction lanes [m]; ``length_m``: this lane's length (SUMO's)."""

    target_lane: str
    s_join_m: float
    d_join_m: float
    to_join_m: float
    length_m: float

    def centre_s_m(self, lane_pos_m: float, length_m: float) -> float:
        """The frame ``s`` [m] of the centre of a car of ``length_m`` whose front is at
        ``lane_pos_m`` on this lane: its front as far before ``s_join_m`` as it is from it."""
        return self.s_join_m - self.to_join_m - (self.length_m - lane_pos_m) - 0.5 * length_m


def feeder_lanes(net, edges: list, lane_arcs: dict) -> dict[str, FeederLane]:
    """The feeder lanes of the route ``edges`` (sumolib edges, driving order) on ``net``
    (sumolib, read with its internal lanes), by SUMO lane id (module docstring): every lane of an
    edge off the route that has a connection into a route edge at that edge's first junction onto a
    lane the route's previous edge does not lead into (a lane beside the route's, not a merge
    into one of them), and the junction lanes of that connection. ``lane_arcs``: the route lanes' ``(s, d, pos)`` arcs in
    the frame (:attr:`~hgtp_sumo.road.lanes.LaneTable.lane_arcs`); a target lane with none is
    left out."""
    on_route = {e.getID() for e in edges}
    out: dict[str, FeederLane] = {}
    for k in range(1, len(edges)):
        edge = edges[k]
        # lanes the route's own previous edge also enters are a merge into the route's lanes
        # (a zipper), not a road beside them
        own = {c.getToLane().getID() for c in edges[k - 1].getConnections(edge)}
        for inc in edge.getFromNode().getIncoming():
            if inc.getID() in on_route or inc.getFunction() == "internal":
                continue
            for conn in inc.getConnections(edge):
                target = conn.getToLane().getID()
                if target in own:
                    continue
                arc = lane_arcs.get(target)
                if arc is None or len(arc[0]) == 0:
                    continue
                s0, d0 = float(arc[0][0]), float(arc[1][0])
                vias = via_chain(net, conn)
                rest = float(sum(v.getLength() for v in vias))
                lane = conn.getFromLane()
                out.setdefault(lane.getID(), FeederLane(target, s0, d0, rest, float(lane.getLength())))
                for v in vias:
                    rest -= float(v.getLength())
                    out.setdefault(v.getID(), FeederLane(target, s0, d0, rest, float(v.getLength())))
    return out


def centre_on_lane(arc: tuple, lane_pos_m: float, length_m: float) -> tuple[float, float, float]:
    """``(s, d, heading)`` in the frame [m, m, rad] of the centre of a car of ``length_m`` [m] whose
    front is at ``lane_pos_m`` (SUMO's lane position) on a route lane with the frame arc ``arc``
    (``(s, d, pos)`` arrays, :attr:`~hgtp_sumo.road.lanes.LaneTable.lane_arcs`): the arc's point at
    the centre's lane position, heading along the lane there; a centre before the arc's first
    point is as far before it in ``s`` as along the lane, at that point's ``d``, heading along the
    frame (the rule of :meth:`FeederLane.centre_s_m` continued onto the lane it joins)."""
    S, D, P = arc
    pos = float(lane_pos_m) - 0.5 * float(length_m)
    if pos <= P[0] or S.shape[0] < 2:
        return float(S[0]) + pos - float(P[0]), float(D[0]), 0.0
    i = min(int(np.searchsorted(P, pos)) - 1, S.shape[0] - 2)
    heading = math.atan2(float(D[i + 1] - D[i]), max(float(S[i + 1] - S[i]), 1e-9))
    return float(np.interp(pos, P, S)), float(np.interp(pos, P, D)), heading
