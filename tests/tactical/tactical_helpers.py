"""Helpers of the tactical tests: tiny analytic value tables."""

import numpy as np

from hgtp_sumo.tactical.problem import TerminalValue


def smooth_table(dim: int) -> TerminalValue:
    """A fine grid sampling smooth known functions of the strategic state (leader and follower)."""
    if dim == 3:
        lo = np.array([-40.0, -1.85, -10.0])
        hi = np.array([40.0, 5.55, 10.0])
        shape = np.array([81, 38, 41])
    else:
        lo = np.array([-40.0, -1.85, -1.85, -10.0])
        hi = np.array([40.0, 5.55, 5.55, 10.0])
        shape = np.array([41, 19, 19, 21])
    step = (hi - lo) / (shape - 1)
    axes = [lo[i] + step[i] * np.arange(shape[i]) for i in range(dim)]
    g = np.meshgrid(*axes, indexing="ij")
    leader = 3.0 * np.tanh(g[0] / 15.0) + np.sin(g[1]) + 0.05 * g[-1] ** 2
    follower = -2.0 * np.tanh(g[0] / 15.0) + 0.3 * np.cos(g[1]) - 0.1 * g[-1]
    if dim == 4:
        leader = leader + 0.5 * np.cos(g[2])
        follower = follower + np.sin(g[2])
    return TerminalValue(dim, lo, step, shape.astype(np.int64), leader.ravel().astype(float), follower.ravel().astype(float))


def linear_table(dim: int, coef_leader, coef_follower, const=0.0) -> TerminalValue:
    """A coarse grid of exactly linear functions (multilinear interpolation reproduces them)."""
    lo = np.array([-60.0, -3.0, -15.0] if dim == 3 else [-60.0, -3.0, -3.0, -15.0])
    shape = np.array([5, 4, 5] if dim == 3 else [5, 4, 4, 5], dtype=np.int64)
    step = -2.0 * lo / (shape - 1)
    axes = [lo[i] + step[i] * np.arange(shape[i]) for i in range(dim)]
    g = np.meshgrid(*axes, indexing="ij")
    lv = const + sum(c * gi for c, gi in zip(coef_leader, g))
    fv = const + sum(c * gi for c, gi in zip(coef_follower, g))
    return TerminalValue(dim, lo, step, shape, np.asarray(lv, float).ravel(), np.asarray(fv, float).ravel())
