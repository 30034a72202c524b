"""The road a scenario is played on: a straight single edge or a route through a net.

Road frame (docs/design.md, 'Road frame'): ``s`` along the road, ``d`` lateral, + to the left.

*Straight road* (one straight edge, the paper's net; ``line is None``): with unit direction ``t``
and left normal ``n = (-t_y, t_x)``, ``s = (p - o) . t`` and ``d = (p - o) . n``, where ``o`` is the
first point of lane 0's shape, so ``d = 0`` is lane 0's centre. Lane ``i`` has its centre at
``d = lane_centers_m[i]`` everywhere; these formulas are kept exactly as they were (bit-identical
trajectories).

*Route* (``line`` is a :class:`~hgtp_sumo.road.frame.ReferenceLine`): ``s`` along the route's
reference line (the centre line of the lane chain that runs through the whole route, smoothed),
``d`` from it; the lanes present at each ``s`` come from a :class:`~hgtp_sumo.road.lanes.LaneTable`.
``lane_centers_m`` / ``lane_widths_m`` / ``speed_limits_mps`` are then the lanes at ``s = 0``; code
that must work on any road asks :meth:`Road.lanes_at`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .frame import ReferenceLine
from .lanes import LaneGrid, LaneSet, LaneTable, lane_rule


@dataclass(frozen=True, slots=True, eq=False)
class Road:
    """A multi-lane road (module docstring). Lane tuples have one entry per lane, lane 0 rightmost."""

    net_path: Path
    edge_id: str
    length_m: float
    origin_xy: tuple[float, float]
    direction_xy: tuple[float, float]
    lane_centers_m: tuple[float, ...]
    lane_widths_m: tuple[float, ...]
    speed_limits_mps: tuple[float, ...]
    #: Edges of the route, in driving order (a straight road: its one edge).
    route_edges: tuple[str, ...] = ()
    line: ReferenceLine | None = None
    lanes: LaneTable | None = None
    #: Where each route edge starts along the reference line [m] (routes only).
    edge_starts_m: tuple[float, ...] = field(default=())
    #: Centre line (k, 2) of every lane of the route's edges, by SUMO lane id.
    lane_shapes: dict = field(default_factory=dict)
    #: Lanes of the vehicles' approaches (e.g. an on-ramp) projected into this frame; None if none.
    approach: LaneTable | None = None
    #: The route's lane graph (:class:`~hgtp_sumo.road.continuation.RouteLanes`: usable lanes,
    #: lane changes needed, continuing lengths per edge and lane); None on a straight road.
    route_lanes: object = None
    #: Per node of ``lanes`` and lane slot (n, K): the ``s`` [m] where that lane stops continuing
    #: along the route without a lane change (``inf``: it runs to the route's end;
    #: :func:`~hgtp_sumo.road.continuation.lane_route_ends`); None on a straight road.
    lane_route_end_s: np.ndarray | None = None
    #: Per node and lane slot (n, K), bool: that lane's route end is where it leads off the route
    #: (an exit not on the route, the motorway past the route's exit, a lane its vClass may not
    #: use), not a dead end (:func:`~hgtp_sumo.road.continuation.lane_route_leaves`); None on a
    #: straight road.
    lane_route_leaves: np.ndarray | None = None
    #: The same where it comes before the lane's geometric end (n, K; ``inf`` elsewhere): a lane
    #: that runs on into one it has no connection to, or one its vClass may not use
    #: (:func:`~hgtp_sumo.road.continuation.route_cuts`); None on a straight road.
    lane_route_cut_s: np.ndarray | None = None

    #: Per node and lane slot (n, K): the lane changes from that lane to the nearest one that
    #: continues farther along the route (:func:`~hgtp_sumo.road.continuation.route_changes`).
    lane_route_changes: np.ndarray | None = None
    #: The net's edges that meet the route (:func:`~hgtp_sumo.road.net.meeting_edges`): its own,
    #: every edge starting or ending at one of its junctions, and those junctions' internal
    #: edges. A car on any other edge -- a ramp on a bridge over the route, a road beside it --
    #: cannot reach the route's lanes there; None (a straight road): every edge may.
    meeting_edges: frozenset[str] | None = None
    #: Lanes off the route that lead into it at its junctions (the motorway beside an on-ramp),
    #: by SUMO lane id (:func:`~hgtp_sumo.road.feeders.feeder_lanes`); None on a straight road.
    feeder_lanes: dict | None = None

    def route_urgent(self, s_m: float, k: int, lookahead_m: float) -> bool:
        """True when lane ``k`` at ``s_m`` needs two or more lane changes to a lane that
        continues farther along the route and its route end is within ``lookahead_m`` [m] per
        change needed: the urgency of SUMO's strategic lane change, which grows with the changes
        left (one change is the lane-end rule the planners already apply)."""
        if self.lane_route_changes is None:
            return False
        i = self.lanes.node(s_m)
        ch = int(self.lane_route_changes[i, k])
        return ch >= 2 and float(self.lane_route_end_s[i, k]) - s_m <= ch * lookahead_m

    def route_leaving(self, s_m: float, k: int, lookahead_m: float) -> bool:
        """True when lane ``k`` at ``s_m`` leads off the route (:attr:`lane_route_leaves`), needs
        ``n >= 1`` lane changes to a lane that continues farther along it, and its route end is
        within ``n`` times ``lookahead_m`` [m]: a driver who knows its route leaves such a lane
        well before it leads away (LC2013's strategic look-ahead, per change needed), while a dead
        end (an acceleration lane) is left to the merge."""
        if self.lane_route_leaves is None or self.lane_route_changes is None or lookahead_m <= 0.0:
            return False
        i = self.lanes.node(s_m)
        if not self.lane_route_leaves[i, k]:
            return False
        ch = int(self.lane_route_changes[i, k])
        return ch >= 1 and float(self.lane_route_end_s[i, k]) - s_m <= ch * lookahead_m

    def route_cut_s(self, s_m: float, k: int) -> float:
        """:attr:`lane_route_cut_s` of lane ``k`` (index among :meth:`lanes_at` ``(s_m)``) [m]."""
        if self.lane_route_cut_s is None:
            return math.inf
        return float(self.lane_route_cut_s[self.lanes.node(s_m), k])

    # --------------------------------------------------------------------------- kind
    @property
    def is_straight(self) -> bool:
        """True for the one-straight-edge road (exact affine frame)."""
        return self.line is None

    @property
    def edges(self) -> tuple[str, ...]:
        """The route's edge ids (one for a straight road)."""
        return self.route_edges or (self.edge_id,)

    # --------------------------------------------------------------------------- lanes
    @property
    def n_lanes(self) -> int:
        """Lanes at the start of the road (everywhere on a straight road)."""
        return len(self.lane_centers_m)

    @property
    def max_lanes(self) -> int:
        """Most lanes present at any ``s``."""
        return self.n_lanes if self.lanes is None else self.lanes.max_lanes

    @property
    def min_lanes(self) -> int:
        """Fewest lanes present at any ``s``."""
        return self.n_lanes if self.lanes is None else self.lanes.min_lanes

    @property
    def edge_lo_m(self) -> float:
        """Right road edge (d of the outer border of lane 0) [m]; on a route, the rightmost edge
        anywhere along it."""
        if self.lanes is not None:
            return float(self.lanes.edges_lo_hi()[0].min())
        return self.lane_centers_m[0] - 0.5 * self.lane_widths_m[0]

    @property
    def edge_hi_m(self) -> float:
        """Left road edge [m]; on a route, the leftmost edge anywhere along it."""
        if self.lanes is not None:
            return float(self.lanes.edges_lo_hi()[1].max())
        return self.lane_centers_m[-1] + 0.5 * self.lane_widths_m[-1]

    def lanes_at(self, s_m: float) -> LaneSet:
        """The lanes present at ``s_m``, right to left."""
        if self.lanes is None:
            return LaneSet(self.lane_centers_m, self.lane_widths_m, self.speed_limits_mps,
                           tuple(f"{self.edge_id}_{i}" for i in range(self.n_lanes)))
        return self.lanes.at(s_m)

    def lanes_near(self, s_m: float, d_m: float) -> LaneSet:
        """The lanes a car at ``(s, d)`` drives among: the road's lanes at ``s``, or, when ``d`` is
        off them and inside a lane of a vehicle's approach there (:attr:`approach`, e.g. an
        on-ramp beside the road), that approach lane alone (so a car on the ramp is held in the
        ramp's lane until it joins, rather than drawn across the gore)."""
        here = self.lanes_at(s_m)
        if self.approach is None or here.lane_of(d_m) >= 0 or d_m != d_m:
            return here
        near = self.approach.at(s_m)
        if near.n_lanes == 0:
            return here
        j = near.nearest(d_m)
        if abs(d_m - near.centers_m[j]) > 0.5 * near.widths_m[j] + 0.5 * here.widths_m[0]:
            return here
        return LaneSet((near.centers_m[j],), (near.widths_m[j],), (near.speed_limits_mps[j],), (near.lane_ids[j],))

    def lane_of(self, d_m: float, s_m: float | None = None) -> int:
        """Index of the lane holding ``d_m`` at ``s_m`` by the lane rule
        (:func:`~hgtp_sumo.road.lanes.lane_rule`; on a route the start when ``s_m`` is omitted);
        -1 if off the paved road."""
        if self.lanes is not None:
            return self.lanes.at(0.0 if s_m is None else s_m).lane_of(d_m)
        return lane_rule(d_m, self.lane_centers_m, self.lane_widths_m, self.n_lanes, False)

    @property
    def lane_grid(self) -> LaneGrid:
        """The lanes at every ``s`` as plain arrays (:class:`~hgtp_sumo.road.lanes.LaneGrid`; one
        cross-section on a straight road), for code that must not hold the road (episode logs)."""
        if self.lanes is None:
            return LaneGrid.single(self.lane_centers_m, self.lane_widths_m)
        return self.lanes.grid()

    def sumo_lane(self, s_m: float, d_m: float) -> tuple[str, int, str]:
        """``(edge id, lane index on that edge, lane id)`` of the SUMO lane at ``(s, d)`` (the
        nearest lane when off the paved road). Internal junction lanes have ids ``:...``."""
        if self.lanes is None:
            i = self.lane_of(d_m)
            i = int(np.argmin(np.abs(np.asarray(self.lane_centers_m) - d_m))) if i < 0 else i
            return self.edge_id, i, f"{self.edge_id}_{i}"
        got = self.lanes.sumo_lane(s_m, d_m)
        if got is None:
            raise ValueError(f"no lane at s={s_m:.1f} m")
        return got

    # --------------------------------------------------------------------------- frame
    @property
    def heading_rad(self) -> float:
        """Direction of the road at its start in the SUMO x-y plane, CCW from +x [rad]."""
        return math.atan2(self.direction_xy[1], self.direction_xy[0])

    def heading_at(self, s_m):
        """Road direction at ``s`` [rad, CCW from +x] (scalar or array like ``s_m``)."""
        if self.line is None:
            return np.full(np.shape(s_m), self.heading_rad) if np.ndim(s_m) else self.heading_rad
        h = self.line.heading_at(s_m)
        return float(h) if np.ndim(s_m) == 0 else h

    def curvature_at(self, s_m):
        """Curvature of the reference line at ``s`` [1/m], + turning left (0 on a straight road)."""
        if self.line is None:
            return np.zeros(np.shape(s_m)) if np.ndim(s_m) else 0.0
        k = self.line.curvature_at(s_m)
        return float(k) if np.ndim(s_m) == 0 else k

    def to_road(self, x: float, y: float, hint_s: float = math.nan) -> tuple[float, float]:
        """SUMO world point (x, y) [m] -> road frame (s, d) [m] (near ``hint_s`` on a route)."""
        if self.line is None:
            tx, ty = self.direction_xy
            dx, dy = x - self.origin_xy[0], y - self.origin_xy[1]
            return dx * tx + dy * ty, -dx * ty + dy * tx
        s, d, _ = self.line.frame1(x, y, hint_s)
        return s, d

    def to_world(self, s: float, d: float) -> tuple[float, float]:
        """Road frame (s, d) [m] -> SUMO world point (x, y) [m]."""
        if self.line is None:
            tx, ty = self.direction_xy
            return self.origin_xy[0] + s * tx - d * ty, self.origin_xy[1] + s * ty + d * tx
        x, y, _ = self.line.xy1(s, d)
        return x, y

    def to_frame(self, x, y, hint_s=None) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised: points (k,) -> ``(s (k,), d (k,))``; ``hint_s`` (scalar or (k,)) is where to
        search on a route (None: each point near the previous one's ``s``, the first globally)."""
        if self.line is None:
            tx, ty = self.direction_xy
            dx = np.asarray(x, dtype=np.float64) - self.origin_xy[0]
            dy = np.asarray(y, dtype=np.float64) - self.origin_xy[1]
            return np.atleast_1d(dx * tx + dy * ty), np.atleast_1d(-dx * ty + dy * tx)
        return self.line.to_frame(x, y, hint_s)

    def to_xy(self, s, d) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised: frame points (k,) -> world ``(x (k,), y (k,))``."""
        if self.line is None:
            tx, ty = self.direction_xy
            s = np.asarray(s, dtype=np.float64)
            d = np.asarray(d, dtype=np.float64)
            return np.atleast_1d(self.origin_xy[0] + s * tx - d * ty), np.atleast_1d(self.origin_xy[1] + s * ty + d * tx)
        return self.line.to_xy(s, d)
