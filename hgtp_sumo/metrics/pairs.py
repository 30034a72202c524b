"""Nearby pairs of vehicles, step by step: the pairwise part of the episode metrics in one pass.

Input: one *row* per (step, present vehicle) -- step ``k_r``, vehicle index ``c_r``, centre
``(s_r, d_r)``, half extents ``(h_s,r, h_d,r)`` of the footprint's axis-aligned box and the speed
along the road ``u_r = v cos psi`` (the notation of :mod:`hgtp_sumo.metrics.episode`). The rows are
sorted by ``(step, s)`` once; within a step, the pairs ``(a, b)`` (``a`` before ``b``) are visited
in order of ``s_b - s_a`` and a pair further apart than is needed is never visited:

- *box candidates*: pairs whose axis-aligned boxes touch (``|s_j - s_i| <= h_s,i + h_s,j`` and
  ``|d_j - d_i| <= h_d,i + h_d,j``). They are within ``reach = 2 max h_s`` along the road, so only
  pairs with ``s_b - s_a <= reach`` can be one. The exact oriented-rectangle test runs on these few
  only (in :mod:`~hgtp_sumo.metrics.episode`).
- *the smallest time to collision* over all pairs and steps (``TTC = g / c`` at lateral overlap,
  ``g >= 0``, ``c > 0``, with the bumper gap ``g`` and the closing speed ``c`` of the follower on the
  leader), and which pair and step have it: ties go to the smaller vehicle indices ``(i, j)``, then
  the earlier step -- the key ``(TTC, i, j, k)`` is minimised. A pair further apart along the road
  than ``reach`` is visited only while it could still beat the best TTC found so far: the follower
  of a pair is the one behind (``b`` ahead of ``a``: ``a`` follows), so ``a`` closes on no row ahead
  of it faster than ``c_a = u_a - min_{b ahead} u_b``, and every such pair with ``s_b - s_a = D``
  has ``TTC >= (D - h_s,a - max h_s) / c_a``; once that bound exceeds the best (with a relative
  margin of 1e-9 against rounding), the rest of ``a``'s partners are skipped (all of them when
  ``c_a <= 0``). The result is exact (the same as over all pairs); the work is the pairs within
  ``reach``, plus, for the TTC, those within ``best TTC x c_a`` of a car -- a few car lengths in
  traffic; all pairs of a step only while no finite TTC has been found.

Every quantity of a pair ``(i, j)`` (``i < j``, vehicle indices) is computed in the same floating
point order as the per-pair formulas of :mod:`~hgtp_sumo.metrics.episode`
(``ds = s_j - s_i``, ``g = |ds| - h_s,i - h_s,j``), so the values are the same to the last bit.
:func:`near_pairs` is the entry point; ``_scan`` the numba kernel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

#: Relative margin of the TTC pruning bound (a pair is skipped only when its lower bound exceeds
#: the best TTC by this much), so that rounding never skips a pair that could tie or win.
_PRUNE_MARGIN = 1e-9


@dataclass(frozen=True)
class NearPairs:
    """What :func:`near_pairs` found.

    ``cand_row_i`` / ``cand_row_j`` (C,): the rows (input order) of each box candidate, the row of
    the smaller vehicle index first. ``ttc_s``: the smallest TTC [s] (inf: none finite), at step
    ``ttc_step`` between vehicles ``ttc_i < ttc_j`` (-1 when inf); ``pairs_visited``: how many
    pairs the scan looked at (a measure of its work)."""

    cand_row_i: np.ndarray
    cand_row_j: np.ndarray
    ttc_s: float
    ttc_i: int
    ttc_j: int
    ttc_step: int
    pairs_visited: int


@njit(cache=True)
def _scan(step, veh, s, d, hs, hd, u, n_steps, reach, hs_max, with_ttc, cand, best, best_idx):
    """Visit the nearby pairs of every step (module docstring).

    Per row (R,): ``step`` (int64, in ``[0, n_steps)``), ``veh`` (int64), ``s``, ``d``, ``hs``,
    ``hd``, ``u`` (float64), any order. ``reach``, ``hs_max`` [m]; ``with_ttc``: also find the
    smallest TTC. Out: ``cand`` (cap, 2) candidate rows (smaller vehicle index first; only the first
    ``cap`` written), ``best`` (1,) TTC [s] and ``best_idx`` (3,) ``(i, j, step)`` (in: inf / -1).
    Returns ``(candidates, pairs visited)``.
    """
    R = s.shape[0]
    # rows grouped by step (counting sort), then by s within each step, gathered contiguously
    start = np.zeros(n_steps + 1, dtype=np.int64)
    for r in range(R):
        start[step[r] + 1] += 1
    for k in range(n_steps):
        start[k + 1] += start[k]
    fill = start[:-1].copy()
    by_step = np.empty(R, dtype=np.int64)
    for r in range(R):
        by_step[fill[step[r]]] = r
        fill[step[r]] += 1
    order = np.empty(R, dtype=np.int64)
    for k in range(n_steps):
        lo, hi = start[k], start[k + 1]
        if hi - lo > 1:
            seg = by_step[lo:hi]
            order[lo:hi] = seg[np.argsort(s[seg], kind="mergesort")]
        elif hi > lo:
            order[lo] = by_step[lo]
    S = s[order]
    Dd = d[order]
    HS = hs[order]
    HD = hd[order]
    U = u[order]
    V = veh[order]
    tail_min = np.empty(R)  # min u over the rows after each row in its step
    cap = cand.shape[0]
    n_cand = 0
    visited = 0
    for k in range(n_steps):
        lo, hi = start[k], start[k + 1]
        if hi - lo < 2:
            continue
        m = np.inf
        for q in range(hi - 1, lo - 1, -1):
            tail_min[q] = m
            m = min(m, U[q])
        for a in range(lo, hi - 1):
            # the largest closing speed of a on any row ahead of it (b with s_b > s_a)
            c_a = U[a] - tail_min[a]
            for b in range(a + 1, hi):
                gap_ab = S[b] - S[a]
                if gap_ab > reach:
                    if not with_ttc or not c_a > 0.0:
                        break
                    bound = gap_ab - HS[a] - hs_max
                    if bound > best[0] * c_a * (1.0 + _PRUNE_MARGIN) + _PRUNE_MARGIN:
                        break
                visited += 1
                if V[a] < V[b]:
                    qi, qj = a, b
                else:
                    qi, qj = b, a
                ds = S[qj] - S[qi]
                dd = Dd[qj] - Dd[qi]
                hsum_s = HS[qi] + HS[qj]
                hsum_d = HD[qi] + HD[qj]
                if abs(ds) <= hsum_s and abs(dd) <= hsum_d:
                    if n_cand < cap:
                        cand[n_cand, 0] = order[qi]
                        cand[n_cand, 1] = order[qj]
                    n_cand += 1
                if with_ttc and abs(dd) < hsum_d:
                    gap = abs(ds) - HS[qi] - HS[qj]
                    if ds >= 0:
                        closing = U[qi] - U[qj]
                    else:
                        closing = U[qj] - U[qi]
                    if gap >= 0 and closing > 0:
                        ttc = gap / closing
                        i, j = V[qi], V[qj]
                        if ttc < best[0] or (ttc == best[0] and (i < best_idx[0] or (i == best_idx[0] and (
                                j < best_idx[1] or (j == best_idx[1] and k < best_idx[2]))))):
                            best[0] = ttc
                            best_idx[0], best_idx[1], best_idx[2] = i, j, k
    return n_cand, visited


@njit(cache=True)
def _clearance(ia, ib, s, d, cos_psi, sin_psi, length, width, out):
    """Distance [m] between the footprints of rows ``ia[q]`` and ``ib[q]`` into ``out[q]``: the
    smallest vertex-to-edge distance both ways (exact for disjoint convex polygons; the caller sets
    0 where they intersect). Per row: centre ``s``, ``d``, ``cos psi``, ``sin psi``, ``length``,
    ``width``; corners counter-clockwise from front-right, as :func:`hgtp_sumo.geometry.corners`."""
    lx = np.empty(4)
    ly = np.empty(4)
    pa = np.empty((4, 2))
    pb = np.empty((4, 2))
    for q in range(ia.shape[0]):
        for which in range(2):
            r = ia[q] if which == 0 else ib[q]
            P = pa if which == 0 else pb
            hl, hw = 0.5 * length[r], 0.5 * width[r]
            lx[0], lx[1], lx[2], lx[3] = hl, hl, -hl, -hl
            ly[0], ly[1], ly[2], ly[3] = -hw, hw, hw, -hw
            c, si = cos_psi[r], sin_psi[r]
            for v in range(4):
                P[v, 0] = s[r] + lx[v] * c - ly[v] * si
                P[v, 1] = d[r] + lx[v] * si + ly[v] * c
        best = np.inf
        for which in range(2):
            pts = pa if which == 0 else pb
            poly = pb if which == 0 else pa
            for e in range(4):
                ax, ay = poly[e, 0], poly[e, 1]
                abx, aby = poly[(e + 1) % 4, 0] - ax, poly[(e + 1) % 4, 1] - ay
                denom = max(abx * abx + aby * aby, 1e-300)
                for v in range(4):
                    apx, apy = pts[v, 0] - ax, pts[v, 1] - ay
                    t = min(max((apx * abx + apy * aby) / denom, 0.0), 1.0)
                    dx, dy = apx - t * abx, apy - t * aby
                    dist2 = dx * dx + dy * dy
                    best = min(best, dist2)
        out[q] = math.sqrt(best)


def near_pairs(step: np.ndarray, veh: np.ndarray, s: np.ndarray, d: np.ndarray, hs: np.ndarray, hd: np.ndarray,
               u: np.ndarray | None = None) -> NearPairs:
    """The box candidates and (with ``u``) the smallest TTC among the rows (module docstring).

    Rows (R,) each: ``step`` (int >= 0), ``veh`` vehicle index (int; a vehicle has at most one row
    per step), ``s``, ``d`` [m], ``hs``, ``hd`` half extents [m], ``u`` speed along the road [m/s]
    (None: no TTC). All finite."""
    step = np.ascontiguousarray(step, dtype=np.int64)
    veh = np.ascontiguousarray(veh, dtype=np.int64)
    s, d, hs, hd = (np.ascontiguousarray(a, dtype=np.float64) for a in (s, d, hs, hd))
    with_ttc = u is not None
    u = np.ascontiguousarray(u if with_ttc else np.zeros(s.shape), dtype=np.float64)
    empty = np.zeros(0, dtype=np.int64)
    if s.size < 2:
        return NearPairs(empty, empty, math.inf, -1, -1, -1, 0)
    hs_max = float(hs.max())
    n_steps = int(step.max()) + 1
    cap = max(64, s.size // 16)
    while True:
        cand = np.empty((cap, 2), dtype=np.int64)
        best = np.array([np.inf])
        best_idx = np.full(3, -1, dtype=np.int64)
        n_cand, visited = _scan(step, veh, s, d, hs, hd, u, n_steps, 2.0 * hs_max, hs_max, with_ttc, cand, best,
                                best_idx)
        if n_cand <= cap:
            break
        cap = n_cand
    return NearPairs(cand[:n_cand, 0].copy(), cand[:n_cand, 1].copy(), float(best[0]), int(best_idx[0]),
                     int(best_idx[1]), int(best_idx[2]), int(visited))


def footprint_distances(ia: np.ndarray, ib: np.ndarray, s: np.ndarray, d: np.ndarray, psi: np.ndarray,
                        length: np.ndarray, width: np.ndarray) -> np.ndarray:
    """Distance [m] between the footprints ``[s, d, psi, L, W]`` of rows ``ia`` and rows ``ib``
    (index arrays (Q,) into the row arrays (R,)) -> (Q,); where the two intersect the value is
    not 0 but a vertex-to-edge distance (callers set those to 0)."""
    ia = np.ascontiguousarray(ia, dtype=np.int64)
    ib = np.ascontiguousarray(ib, dtype=np.int64)
    out = np.empty(ia.size)
    arrays = [np.ascontiguousarray(a, dtype=np.float64) for a in (s, d, np.cos(psi), np.sin(psi), length, width)]
    _clearance(ia, ib, *arrays, out)
    return out
