"""The lanes present at every ``s`` of a route (lane drops, added lanes, 2 -> 3 -> 4 lanes).

Notation: on the reference line's grid ``s_i = i * ds`` node ``i`` holds ``count_i`` lanes, sorted
right to left, each with a centre ``d`` [m] (+ left of the reference line), a width [m], a speed
limit [m/s] and the SUMO lane it is (edge id, lane index on that edge, lane id; internal junction
lanes have ids starting with ``:``). Lane index ``k`` at ``s`` counts from the rightmost lane
present there (DESIGN.md). Queries use the nearest node (``round(s / ds)``, clamped to the line);
the road edges at ``s`` are the outer borders of the outermost lanes present.

Built by projecting every lane's centre line into the road frame (:func:`build_lane_table`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .frame import ReferenceLine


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

    def lane_of(self, d_m: float) -> int:
        """Index of the lane containing ``d_m`` (borders halfway between adjacent lanes' edges);
        -1 off the paved road."""
        if not (self.edge_lo_m <= d_m <= self.edge_hi_m):
            return -1
        for k in range(self.n_lanes - 1):
            border = 0.5 * (self.centers_m[k] + 0.5 * self.widths_m[k] + self.centers_m[k + 1] - 0.5 * self.widths_m[k + 1])
            if d_m < border:
                return k
        return self.n_lanes - 1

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
    #: LaneSet per node, made on first use (the planners ask every replan).
    _sets: dict = field(default_factory=dict, repr=False, compare=False)
    _refs: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def n_nodes(self) -> int:
        return self.count.shape[0]

    @property
    def max_lanes(self) -> int:
        return int(self.count.max())

    @property
    def min_lanes(self) -> int:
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
        """``(edge id, lane index on the edge, lane id)`` of the lane containing ``(s, d)``; the
        nearest lane when off the paved road; None on an empty node."""
        ls = self.at(s_m)
        if ls.n_lanes == 0:
            return None
        c = ls.centers_m
        j, best = 0, abs(c[0] - d_m)
        for k in range(1, len(c)):  # pure Python: a handful of lanes, called every step
            e = abs(c[k] - d_m)
            if e < best:
                j, best = k, e
        ref = self._refs.get(ls.lane_ids[j])
        if ref is None:
            r = self.lane_ids.index(ls.lane_ids[j])
            ref = self._refs[ls.lane_ids[j]] = (self.edge_of[r], self.index_on_edge[r], self.lane_ids[r])
        return ref

    def edges_lo_hi(self) -> tuple[np.ndarray, np.ndarray]:
        """Right and left road edge at every node, (n,) each."""
        idx = np.arange(self.n_nodes)
        last = np.maximum(self.count - 1, 0)
        lo = self.centers[idx, 0] - 0.5 * self.widths[idx, 0]
        hi = self.centers[idx, last] + 0.5 * self.widths[idx, last]
        return lo, hi


def build_lane_table(line: ReferenceLine, lanes: list[tuple[str, str, int, np.ndarray, float, float, bool]]) -> LaneTable:
    """Project lanes into ``line``'s frame. ``lanes``: ``(lane id, edge id, index on edge,
    shape (k, 2), width, speed, internal)``. Where two lanes cover the same place (junction
    boundaries, lanes converging inside a junction) the normal-edge lane is kept."""
    n = line.x.shape[0]
    ds = line.ds_m
    per_node: list[list[tuple[float, float, float, int, bool]]] = [[] for _ in range(n)]
    ids, edges, idxs = [], [], []
    for ref, (lid, eid, li, shape, width, speed, internal) in enumerate(lanes):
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
        if np.any(np.diff(S) <= 0):
            order = np.argsort(S)
            S, Dd = S[order], Dd[order]
        i0 = max(int(math.ceil(S[0] / ds - 1e-9)), 0)
        i1 = min(int(math.floor(S[-1] / ds + 1e-9)), n - 1)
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
    table = LaneTable(ds, count, C, W, V, R, tuple(ids), tuple(edges), tuple(idxs))
    for i in range(n):  # every node's LaneSet up front: the per-step path only looks them up
        table.at(i * ds)
    return table
