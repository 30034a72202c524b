"""The lanes present at every ``s`` of a route (lane drops, added lanes, 2 -> 3 -> 4 lanes).

Notation: on the reference line's grid ``s_i = i * ds`` node ``i`` holds ``count_i`` lanes, sorted
right to left, each with a centre ``d`` [m] (+ left of the reference line), a width [m], a speed
limit [m/s] and the SUMO lane it is (edge id, lane index on that edge, lane id; internal junction
lanes have ids starting with ``:``). Lane index ``k`` at ``s`` counts from the rightmost lane
present there (docs/design.md, 'Road frame'). Queries use the nearest node (``round(s / ds)``, clamped to the line);
the road edges at ``s`` are the outer borders of the outermost lanes present.

Built by projecting every lane's centre line into the road frame (:func:`build_lane_table`).

*The lane rule* (the one place every layer takes a lane index from, :func:`lane_rule`): with the
``k`` lanes present at ``s`` (centres ``c_j``, widths ``w_j``, right to left), the border between
lanes ``j`` and ``j + 1`` is halfway between their facing edges,
``b_j = ((c_j + w_j / 2) + (c_{j+1} - w_{j+1} / 2)) / 2``, and a lateral position ``d`` is in lane
``#{j : b_j <= d}`` (a position exactly on a border belongs to the lane on its left). Off the paved
road (``d`` outside ``[c_0 - w_0/2, c_{k-1} + w_{k-1}/2]``) the rule gives -1, or the outermost
lane when *clamped* (metrics count off-road separately); NaN gives -1. :class:`LaneGrid` applies
the rule vectorised to points ``(s, d)``, with the lanes of the node nearest to each ``s``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from numba import njit

from .frame import ReferenceLine


def lane_rule(d, C, W, k, clamp):
    """The lane rule (module docstring): index of the lane holding lateral position ``d`` [m]
    among the first ``k`` entries of ``C`` (centres) and ``W`` (widths) [m], right to left; -1
    off the paved road (``clamp`` False) or the outermost lane (``clamp`` True); -1 for NaN or
    ``k == 0``. Pure Python here; :func:`_lane_rule` is the same source compiled by numba."""
    if k <= 0 or d != d:
        return -1
    if not clamp:
        if d < C[0] - 0.5 * W[0] or d > C[k - 1] + 0.5 * W[k - 1]:
            return -1
    for j in range(k - 1):
        if d < 0.5 * ((C[j] + 0.5 * W[j]) + (C[j + 1] - 0.5 * W[j + 1])):
            return j
    return k - 1


#: :func:`lane_rule` compiled (one source, two callers: Python per step, numba over logs).
_lane_rule = njit(cache=True)(lane_rule)


@njit(cache=True)
def _lane_index_grid(S, D, ds, count, C, W, clamp, out):
    """``out[i]`` = :func:`lane_rule` of ``D[i]`` with the lanes of the node nearest ``S[i]``;
    ``S``, ``D``, ``out`` (m,), ``count`` (n,), ``C``, ``W`` (n, K)."""
    n = count.shape[0]
    for i in range(S.shape[0]):
        s = S[i]
        if s != s:
            out[i] = -1
            continue
        node = int(math.floor(s / ds + 0.5))
        node = min(max(node, 0), n - 1)
        out[i] = _lane_rule(D[i], C[node], W[node], count[node], clamp)


#: Half the span [m] over which a lane's slope is measured (:func:`_lane_slope_grid`): the lane
#: table's centres step by a few centimetres where its sections join, which a difference over the
#: neighbouring nodes (1 m apart) reads as a slope of 0.01-0.03 -- a car keeping its lane at 27 m/s
#: would seem to move sideways at up to 0.9 m/s -- while lanes that run askew to the frame (an
#: acceleration lane's 110 m over which the frame passes from one lane's centre to the next's) keep
#: their slope over 20 m.
SLOPE_HALF_SPAN_M = 10.0


@njit(cache=True)
def _lane_slope_grid(S, D, ds, reach, count, C, W, out):
    """``out[i]`` = the slope ``dc/ds`` of the centre of the lane holding ``(S[i], D[i])`` (the lane
    rule at the node nearest ``S[i]``): the change of that lane's centre over up to ``reach`` nodes
    each way, following the lane node by node (a neighbour's lane counts where its centre lies
    within half the lane's width of the last one's; the walk stops where none does); 0 where it
    reaches no node either way, and off the paved road (a point on none of these lanes has none of
    their headings). ``S``, ``D``, ``out`` (m,), ``count`` (n,), ``C``, ``W`` (n, K)."""
    n = count.shape[0]
    for i in range(S.shape[0]):
        out[i] = 0.0
        s = S[i]
        if s != s or n < 2:
            continue
        node = min(max(int(math.floor(s / ds + 0.5)), 0), n - 1)
        j = _lane_rule(D[i], C[node], W[node], count[node], False)
        if j < 0:
            continue
        half = 0.5 * W[node, j]
        ends_c = (C[node, j], C[node, j])
        ends_n = (node, node)
        for side in range(2):
            step = -1 if side == 0 else 1
            c, at = C[node, j], node
            for _k in range(reach):
                nb = at + step
                if nb < 0 or nb >= n:
                    break
                best = -1
                for q in range(count[nb]):
                    if abs(C[nb, q] - c) < half and (best < 0 or abs(C[nb, q] - c) < abs(C[nb, best] - c)):
                        best = q
                if best < 0:
                    break
                c, at = C[nb, best], nb
            if side == 0:
                ends_c, ends_n = (c, ends_c[1]), (at, ends_n[1])
            else:
                ends_c, ends_n = (ends_c[0], c), (ends_n[0], at)
        if ends_n[1] > ends_n[0]:
            out[i] = (ends_c[1] - ends_c[0]) / ((ends_n[1] - ends_n[0]) * ds)


@dataclass(frozen=True, eq=False)
class LaneGrid:
    """The lanes as functions of ``s`` as plain arrays (what an episode log keeps, so metrics use
    the lanes at each car's ``s``): node ``i`` at ``s = i * ds_m`` holds ``count[i]`` lanes with
    centres ``centers_m[i, :count[i]]`` and widths ``widths_m[i, :count[i]]`` [m], right to left
    (NaN-padded, (n, K)). A straight road is one node (the same lanes everywhere)."""

    ds_m: float
    count: np.ndarray
    centers_m: np.ndarray
    widths_m: np.ndarray

    @classmethod
    def single(cls, centers_m, widths_m) -> "LaneGrid":
        """One cross-section used at every ``s``."""
        c = np.asarray(centers_m, dtype=np.float64).reshape(1, -1)
        w = np.asarray(widths_m, dtype=np.float64).reshape(1, -1)
        return cls(1.0, np.array([c.shape[1]], dtype=np.int64), c, w)

    @property
    def n_nodes(self) -> int:
        return int(self.count.shape[0])

    def node(self, s_m):
        """Index of the node nearest to ``s_m`` (scalar or array; clamped)."""
        i = np.floor(np.asarray(s_m, dtype=np.float64) / self.ds_m + 0.5)
        return np.clip(np.nan_to_num(i), 0, self.n_nodes - 1).astype(np.int64)

    def lane_index(self, s_m, d_m, *, clamp: bool = True) -> np.ndarray:
        """:func:`lane_rule` at points ``(s_m, d_m)`` (broadcast, any shape) -> int array."""
        s, d = np.broadcast_arrays(np.asarray(s_m, dtype=np.float64), np.asarray(d_m, dtype=np.float64))
        out = np.empty(s.size, dtype=np.int64)
        _lane_index_grid(np.ascontiguousarray(s).ravel(), np.ascontiguousarray(d).ravel(), float(self.ds_m),
                         self.count, self.centers_m, self.widths_m, bool(clamp), out)
        return out.reshape(s.shape)

    def lane_slope(self, s_m, d_m) -> np.ndarray:
        """Slope ``dc/ds`` [m/m] of the centre of the lane holding each point ``(s_m, d_m)``
        over :data:`SLOPE_HALF_SPAN_M` each way (:func:`_lane_slope_grid`; broadcast, any shape):
        where lanes run askew to the reference
        line (a frame that passes from one lane's centre to another's), ``atan`` of it is the
        lane's heading in the frame. 0 on a one-node grid and off the paved road."""
        s, d = np.broadcast_arrays(np.asarray(s_m, dtype=np.float64), np.asarray(d_m, dtype=np.float64))
        out = np.empty(s.size, dtype=np.float64)
        reach = max(int(round(SLOPE_HALF_SPAN_M / self.ds_m)), 1)
        _lane_slope_grid(np.ascontiguousarray(s).ravel(), np.ascontiguousarray(d).ravel(), float(self.ds_m), reach,
                         self.count, self.centers_m, self.widths_m, out)
        return out.reshape(s.shape)

    def edges(self, s_m) -> tuple[np.ndarray, np.ndarray]:
        """Right and left road edge [m] at ``s_m`` (array like ``s_m``)."""
        i = self.node(s_m)
        last = np.maximum(self.count[i] - 1, 0)
        return (self.centers_m[i, 0] - 0.5 * self.widths_m[i, 0],
                self.centers_m[i, last] + 0.5 * self.widths_m[i, last])

    def contains(self, s_m, d_lo_m, d_hi_m) -> np.ndarray:
        """True where the lateral extent ``[d_lo, d_hi]`` [m] lies inside one lane present at
        ``s_m`` (broadcast arrays; NaN: False)."""
        s, lo, hi = np.broadcast_arrays(np.asarray(s_m, float), np.asarray(d_lo_m, float), np.asarray(d_hi_m, float))
        mid = 0.5 * (lo + hi)
        j = self.lane_index(s, mid, clamp=False)
        i = self.node(s)
        jj = np.maximum(j, 0)
        c, w = self.centers_m[i, jj], self.widths_m[i, jj]
        with np.errstate(invalid="ignore"):
            return (j >= 0) & (lo >= c - 0.5 * w - 1e-9) & (hi <= c + 0.5 * w + 1e-9)

    def border(self, s_m: float, j: int) -> float:
        """The border [m] between lanes ``j`` and ``j + 1`` at ``s_m`` (the lane rule's ``b_j``)."""
        i = int(self.node(s_m))
        c, w = self.centers_m[i], self.widths_m[i]
        return float(0.5 * ((c[j] + 0.5 * w[j]) + (c[j + 1] - 0.5 * w[j + 1])))

    def lane(self, s_m: float, j: int) -> tuple[float, float]:
        """``(centre, width)`` [m] of lane ``j`` at ``s_m`` (NaN when it is not there)."""
        i = int(self.node(s_m))
        if not 0 <= j < int(self.count[i]):
            return math.nan, math.nan
        return float(self.centers_m[i, j]), float(self.widths_m[i, j])


def _nearest(centres: tuple[float, ...], d_m: float) -> int:
    """Index of the centre nearest to ``d_m`` (the first on ties); -1 for none."""
    if not centres:
        return -1
    j, best = 0, abs(centres[0] - d_m)
    for k in range(1, len(centres)):
        e = abs(centres[k] - d_m)
        if e < best:
            j, best = k, e
    return j


@dataclass(frozen=True, slots=True)
class LaneSet:
    """Lanes present at one ``s``, right to left: tuples of equal length."""

    centers_m: tuple[float, ...]
    widths_m: tuple[float, ...]
    speed_limits_mps: tuple[float, ...]
    lane_ids: tuple[str, ...]

    @property
    def n_lanes(self) -> int:
        return len(self.centers_m)

    @property
    def edge_lo_m(self) -> float:
        return self.centers_m[0] - 0.5 * self.widths_m[0]

    @property
    def edge_hi_m(self) -> float:
        return self.centers_m[-1] + 0.5 * self.widths_m[-1]

    def lane_of(self, d_m: float, *, clamp: bool = False) -> int:
        """Index of the lane containing ``d_m`` by :func:`lane_rule`; -1 off the paved road
        (``clamp``: the outermost lane instead)."""
        return lane_rule(d_m, self.centers_m, self.widths_m, len(self.centers_m), clamp)

    def nearest(self, d_m: float) -> int:
        """Index of the lane whose centre is nearest to ``d_m``."""
        return int(np.argmin(np.abs(np.asarray(self.centers_m) - d_m)))


@dataclass(frozen=True, eq=False)
class LaneTable:
    """Per-node lanes (module docstring): arrays (n, K) NaN-padded, ``count`` (n,), ``lane_ref``
    (n, K) indices into ``lane_ids`` / ``edge_of`` / ``index_on_edge`` (-1 padding)."""

    ds_m: float
    count: np.ndarray
    centers: np.ndarray
    widths: np.ndarray
    speeds: np.ndarray
    lane_ref: np.ndarray
    lane_ids: tuple[str, ...]
    edge_of: tuple[str, ...]
    index_on_edge: tuple[int, ...]
    #: Per SUMO lane id: ``(s (m,), d (m,), pos (m,))``: where the lane's points project into the
    #: frame and their position along the lane in SUMO's terms (``getLanePosition``) [m].
    lane_arcs: dict = field(default_factory=dict, repr=False, compare=False)
    #: LaneSet per node, made on first use (the planners ask every replan).
    _sets: dict = field(default_factory=dict, repr=False, compare=False)
    #: Per-node SUMO lanes for :meth:`sumo_lane`, made on first use (key None).
    _per_node: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def n_nodes(self) -> int:
        return self.count.shape[0]

    @cached_property
    def max_lanes(self) -> int:
        return int(self.count.max())

    @cached_property
    def min_lanes(self) -> int:
        # cached: the planners ask every replan, and ``count`` never changes
        return int(self.count.min())

    def node(self, s_m: float) -> int:
        i = int(math.floor(s_m / self.ds_m + 0.5))
        return min(max(i, 0), self.n_nodes - 1)

    def at(self, s_m: float) -> LaneSet:
        """The lanes present at ``s_m``."""
        i = self.node(s_m)
        got = self._sets.get(i)
        if got is None:
            k = int(self.count[i])
            refs = self.lane_ref[i, :k]
            got = self._sets[i] = LaneSet(
                tuple(float(c) for c in self.centers[i, :k]), tuple(float(w) for w in self.widths[i, :k]),
                tuple(float(v) for v in self.speeds[i, :k]), tuple(self.lane_ids[r] for r in refs),
            )
        return got

    def sumo_lane(self, s_m: float, d_m: float) -> tuple[str, int, str] | None:
        """``(edge id, lane index on the edge, lane id)`` of the lane whose centre is nearest to
        ``d`` at ``s`` (the lane containing ``(s, d)``, or the nearest one off the paved road);
        None on an empty node. The node nearest to ``s`` is ``ds / 2`` away at most; where ``s``
        lies beyond the end (or before the start) of the lane found there, e.g. on a junction
        lane just past a node, the lane is taken from the next (previous) node, so the answer is
        exact up to the lanes' own ends. The per-step path (two calls a step): precomputed
        per-node ``(centres, lanes, spans)`` and a loop over a handful of lanes."""
        nodes = self._per_node.get(None)
        if nodes is None:
            nodes = self._per_node[None] = self._sumo_nodes()
        n = len(nodes)
        i = int(math.floor(s_m / self.ds_m + 0.5))
        i = 0 if i < 0 else (i if i < n else n - 1)
        j = _nearest(nodes[i][0], d_m)
        if j < 0:
            return None
        lo, hi = nodes[i][2][j]
        if s_m > hi and i + 1 < n:
            k = _nearest(nodes[i + 1][0], d_m)
            if k >= 0:
                return nodes[i + 1][1][k]
        elif s_m < lo and i > 0:
            k = _nearest(nodes[i - 1][0], d_m)
            if k >= 0:
                return nodes[i - 1][1][k]
        return nodes[i][1][j]

    def _sumo_nodes(self) -> list[tuple[tuple[float, ...], tuple[tuple[str, int, str], ...], tuple[tuple[float, float], ...]]]:
        """Per node: its lanes' centres [m], ``(edge, index on edge, lane id)`` and ``s`` spans [m]."""
        out = []
        for i in range(self.n_nodes):
            k = int(self.count[i])
            rs = [int(r) for r in self.lane_ref[i, :k]]
            refs = tuple((self.edge_of[r], self.index_on_edge[r], self.lane_ids[r]) for r in rs)
            spans = []
            for r in rs:
                arc = self.lane_arcs.get(self.lane_ids[r])
                spans.append((float(arc[0][0]), float(arc[0][-1])) if arc is not None else (-math.inf, math.inf))
            out.append((tuple(float(c) for c in self.centers[i, :k]), refs, tuple(spans)))
        return out

    def grid(self) -> LaneGrid:
        """The table's lane geometry as a :class:`LaneGrid`."""
        return LaneGrid(float(self.ds_m), self.count.astype(np.int64), self.centers, self.widths)

    def lane_pos(self, lane_id: str, s_m: float, d_m: float | None = None) -> float:
        """Our frame mapped onto SUMO lane ``lane_id``: the position along that lane [m] (SUMO's
        lane position, in the lane's length units) of the lane point that projects to ``s_m``
        (linear between the lane's resampled points, every ``ds / 2``; extrapolated past its
        ends). With ``d_m``, the point ``(s, d)`` is projected onto the lane: for a lane at an angle
        ``alpha`` to the reference line (an on-ramp), ``+ (d - d_lane(s)) sin(alpha)``."""
        S, Dl, P = self.lane_arcs[lane_id]
        if s_m <= S[0]:
            pos, i = float(P[0] + (s_m - S[0])), 0
        elif s_m >= S[-1]:
            pos, i = float(P[-1] + (s_m - S[-1])), S.shape[0] - 2
        else:
            pos = float(np.interp(s_m, S, P))
            i = min(int(np.searchsorted(S, s_m)) - 1, S.shape[0] - 2)
        if d_m is not None and S.shape[0] >= 2:
            i = max(i, 0)
            slope = (Dl[i + 1] - Dl[i]) / max(S[i + 1] - S[i], 1e-9)
            d_lane = Dl[i] + slope * (min(max(s_m, S[0]), S[-1]) - S[i])
            pos += (d_m - d_lane) * slope / math.sqrt(1.0 + slope * slope)
        return pos

    def edges_lo_hi(self) -> tuple[np.ndarray, np.ndarray]:
        """Right and left road edge at every node, (n,) each."""
        idx = np.arange(self.n_nodes)
        last = np.maximum(self.count - 1, 0)
        lo = self.centers[idx, 0] - 0.5 * self.widths[idx, 0]
        hi = self.centers[idx, last] + 0.5 * self.widths[idx, last]
        return lo, hi


#: How far short of the route's start or end [m] a lane of its first or last edge may stop and still
#: be counted there (an edge end cut at 60 degrees across four 3.2 m lanes staggers them by ~7 m).
END_REACH_M = 10.0


def build_lane_table(line: ReferenceLine, lanes: list[tuple], reach_ends: frozenset = frozenset()) -> LaneTable:
    """Project lanes into ``line``'s frame. ``lanes``: ``(lane id, edge id, index on edge,
    shape (k, 2), width, speed, internal[, length])`` (``length``: SUMO's lane length, which
    scales positions along the shape; default the shape's length). Where two lanes cover the same
    place (junction boundaries, lanes converging inside a junction) the normal-edge lane is kept.
    Lanes named in ``reach_ends`` (those of the route's first and last edge) are held at their end
    offset out to the line's first and last node where they stop short of it by less than
    :data:`END_REACH_M`: an edge cut at an angle to the road starts its lanes at staggered ``s``,
    and every one of them is there at the route's start."""
    n = line.x.shape[0]
    ds = line.ds_m
    per_node: list[list[tuple[float, float, float, int, bool]]] = [[] for _ in range(n)]
    ids, edges, idxs = [], [], []
    arcs: dict = {}
    for ref, entry in enumerate(lanes):
        lid, eid, li, shape, width, speed, internal = entry[:7]
        ids.append(lid)
        edges.append(eid)
        idxs.append(li)
        shape = np.asarray(shape, dtype=np.float64)
        seg = np.hypot(*np.diff(shape, axis=0).T)
        if shape.shape[0] < 2 or seg.sum() < 1e-6:
            continue
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        t = np.linspace(0.0, cum[-1], max(int(math.ceil(cum[-1] / (0.5 * ds))), 1) + 1)
        px, py = np.interp(t, cum, shape[:, 0]), np.interp(t, cum, shape[:, 1])
        # hint: the nearest node to the lane's first point (global), then polyline order
        s0, _, _ = line.frame1(px[0], py[0])
        S, Dd = line.to_frame(px, py, np.concatenate([[s0], np.full(px.shape[0] - 1, np.nan)]))
        scale = (float(entry[7]) / cum[-1]) if len(entry) > 7 and entry[7] else 1.0
        pos = t * scale
        if np.any(np.diff(S) <= 0):
            order = np.argsort(S)
            S, Dd, pos = S[order], Dd[order], pos[order]
        arcs[lid] = (S, Dd, pos)
        i0 = max(int(math.ceil(S[0] / ds - 1e-9)), 0)
        i1 = min(int(math.floor(S[-1] / ds + 1e-9)), n - 1)
        if lid in reach_ends:
            if 0 < S[0] < END_REACH_M:
                i0 = 0
            if 0 < (n - 1) * ds - S[-1] < END_REACH_M:
                i1 = n - 1
        for i in range(i0, i1 + 1):
            per_node[i].append((float(np.interp(i * ds, S, Dd)), float(width), float(speed), ref, internal))
    K = max(1, max(len(p) for p in per_node))
    count = np.zeros(n, dtype=np.int64)
    C = np.full((n, K), np.nan)
    W = np.full((n, K), np.nan)
    V = np.full((n, K), np.nan)
    R = np.full((n, K), -1, dtype=np.int64)
    for i, entries in enumerate(per_node):
        entries.sort(key=lambda e: (e[4], e[0]))  # normal lanes first, then by d
        kept: list[tuple[float, float, float, int, bool]] = []
        for e in entries:
            if all(abs(e[0] - k[0]) >= 0.5 * min(e[1], k[1]) for k in kept):
                kept.append(e)
        kept.sort(key=lambda e: e[0])
        count[i] = len(kept)
        for j, e in enumerate(kept):
            C[i, j], W[i, j], V[i, j], R[i, j] = e[0], e[1], e[2], e[3]
    table = LaneTable(ds, count, C, W, V, R, tuple(ids), tuple(edges), tuple(idxs), arcs)
    for i in range(n):  # every node's LaneSet up front: the per-step path only looks them up
        table.at(i * ds)
    return table
