"""Slow, obvious pure-Python version of Algorithm 1 (Fisac et al. 2019), for tests only.

Literally: for k = K-1..0, every grid state s, every leader action a_A, every follower action
a_H: s+ = phi(s, a_A, a_H) projected onto the grid, V(s+) by multilinear interpolation over all
2^4 corners, q_H = c_H(a_H) + V_H(s+), P(a_H | a_A) = softmax(beta q_H) with its own maximum
subtracted (beta = inf: the first a_H within TIE_TOL of the best), q_A = c_A(a_A) +
sum P V_A(s+); the leader takes the first a_A within TIE_TOL of the best. No shared weights,
no factoring: an independent re-derivation for the fast kernel to be checked against.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config.strategic import TIE_TOL, StrategicConfig
from .game import build_game


@dataclass(frozen=True)
class ReferenceResult:
    """Values (k = 0) and policies on the 4-axis grid ``(nx, nyA, nyH, nv)``."""

    leader: np.ndarray
    follower: np.ndarray
    leader_policy: np.ndarray
    follower_policy: np.ndarray


def _interp(values: np.ndarray, lo, step, shape, x) -> float:
    cells = []
    for i in range(4):
        n = int(shape[i])
        if n == 1:
            cells.append([(0, 1.0)])
            continue
        hi = lo[i] + step[i] * (n - 1)
        xi = min(max(x[i], lo[i]), hi)
        f = (xi - lo[i]) / step[i]
        j = min(max(int(math.floor(f)), 0), n - 2)
        t = min(max(f - j, 0.0), 1.0)
        cells.append([(j, 1.0 - t), (j + 1, t)])
    total = 0.0
    for c0 in cells[0]:
        for c1 in cells[1]:
            for c2 in cells[2]:
                for c3 in cells[3]:
                    w = c0[1] * c1[1] * c2[1] * c3[1]
                    total += w * values[c0[0], c1[0], c2[0], c3[0]]
    return total


def solve_reference(config: StrategicConfig) -> ReferenceResult:
    """Run the literal DP; only for small grids (pure Python loops)."""
    g = build_game(config)
    nx, nya, nyh, nv = (int(n) for n in g.shape)
    lo, step, shape = list(g.lo), list(g.step), list(g.shape)
    va = g.r_state_leader.copy() if g.terminal else np.zeros((nx, nya, nyh, nv))
    vh = g.r_state_follower.copy() if g.terminal else np.zeros((nx, nya, nyh, nv))
    pol_a = np.zeros((nx, nya, nyh, nv), dtype=np.int16)
    pol_h = np.zeros((nx, nya, nyh, nv), dtype=np.int16)
    la, fa = g.leader_actions, g.follower_actions
    beta = g.beta
    for _k in range(g.horizon - 1, -1, -1):
        va_new = np.empty_like(va)
        vh_new = np.empty_like(vh)
        for ix in range(nx):
            for ia in range(nya):
                for ih in range(nyh):
                    for iv in range(nv):
                        s = [lo[0] + ix * step[0], lo[1] + ia * step[1], lo[2] + ih * step[2], lo[3] + iv * step[3]]
                        q_a = []
                        exp_h = []
                        q_h_all = []
                        for a in range(la.shape[0]):
                            q_h = []
                            v_a_next = []
                            for h in range(fa.shape[0]):
                                v_next = s[3] + g.dt * (la[a, 1] - fa[h, 1] - g.alpha * s[3])
                                x_next = (s[0] + g.dt * 0.5 * (s[3] + v_next)) if g.trapezoid else (s[0] + g.dt * s[3])
                                nxt = [x_next, s[1] + g.dt * la[a, 0], s[2] + g.dt * fa[h, 0], v_next]
                                q_h.append(g.c_follower[h] + _interp(vh, lo, step, shape, nxt))
                                v_a_next.append(_interp(va, lo, step, shape, nxt))
                            m = max(q_h)
                            if math.isinf(beta):
                                best = next(h for h in range(len(q_h)) if q_h[h] >= m - TIE_TOL)
                                p = [1.0 if h == best else 0.0 for h in range(len(q_h))]
                            else:
                                e = [math.exp(beta * (q - m)) for q in q_h]
                                z = sum(e)
                                p = [x / z for x in e]
                            q_a.append(g.c_leader[a] + sum(pi * vi for pi, vi in zip(p, v_a_next)))
                            exp_h.append(sum(pi * qi for pi, qi in zip(p, q_h)))
                            q_h_all.append(q_h)
                        m_a = max(q_a)
                        pick = next(a for a in range(len(q_a)) if q_a[a] >= m_a - TIE_TOL)
                        va_new[ix, ia, ih, iv] = g.r_state_leader[ix, ia, ih, iv] + q_a[pick]
                        vh_new[ix, ia, ih, iv] = g.r_state_follower[ix, ia, ih, iv] + exp_h[pick]
                        pol_a[ix, ia, ih, iv] = pick
                        qh = q_h_all[pick]
                        m_h = max(qh)
                        pol_h[ix, ia, ih, iv] = next(h for h in range(len(qh)) if qh[h] >= m_h - TIE_TOL)
        va, vh = va_new, vh_new
    return ReferenceResult(va, vh, pol_a, pol_h)
