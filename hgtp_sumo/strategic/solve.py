"""Solve the strategic game: Algorithm 1 of Fisac et al. (2019), backward from k = K to k = 0.

``V^K(s) = r(s)`` (the terminal state reward, if enabled; else 0) and for k = K-1..0 one backup
step of :mod:`hgtp_sumo.strategic.kernels`. Next states that leave the grid are projected onto it
(each coordinate clamped into [lo, hi]), the authors' documented fix; no value is ever -inf.
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

import numba
import numpy as np

from ..config.strategic import TIE_TOL, StrategicConfig
from . import kernels
from .game import GameArrays, build_game, position_update
from .table import SolveDiagnostics, ValueTable


#: Target number of grid states per kernel task (a block of v_rel nodes with their lateral
#: slices): long enough inner loops to vectorise, small enough to stay in cache.
VBLOCK_STATES = 512


def axis_cells(lo: float, step: float, n: int, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cell index in [0, n-2] and fraction in [0, 1] of coordinates ``x`` after clamping to the axis.

    Same rule as :func:`hgtp_sumo.strategic.interp._axis_cell`; a single-node axis gives (0, 0).
    """
    x = np.asarray(x, dtype=np.float64)
    if n <= 1:
        return np.zeros(x.shape, dtype=np.int64), np.zeros(x.shape)
    hi = lo + step * (n - 1)
    f = (np.clip(x, lo, hi) - lo) / step
    j = np.clip(np.floor(f).astype(np.int64), 0, n - 2)
    t = np.clip(f - j, 0.0, 1.0)
    return j, t


def distinct_accel_differences(acc_a: np.ndarray, acc_h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distinct values of ``a_A - a_H`` [m/s^2] and the index map ``m_of[i_aA, i_aH]``."""
    da = acc_a[:, None] - acc_h[None, :]
    key = np.round(da, 9)
    values, inverse = np.unique(key, return_inverse=True)
    # use the exact difference of the first pair that maps to each distinct value
    exact = np.empty(values.size)
    flat = da.ravel()
    for m in range(values.size):
        exact[m] = flat[np.flatnonzero(inverse.ravel() == m)[0]]
    return exact, inverse.reshape(da.shape).astype(np.int64)


def d_runs(j: np.ndarray) -> tuple[np.ndarray, ...]:
    """Runs of consecutive nodes with the same interpolation source shift, per column.

    j (n, n_w): cell index of the next lateral position of node i under rate w (sources ``j`` and
    ``min(j + 1, n - 1)``). Returns run_n (n_w,) and (n_w, R) int64 arrays run_a0, run_len, run_s0,
    run_s1 (source nodes of the run's first node): within a run node ``a0 + i`` interpolates
    between nodes ``s0 + i`` and ``s1 + i``.
    """
    n, n_w = j.shape
    runs = []
    for w in range(n_w):
        col = []
        for a in range(n):
            j0 = int(j[a, w])
            j1 = min(j0 + 1, n - 1)
            key = (j0 - a, j1 - a)
            if col and col[-1][0] == key:
                col[-1][2] += 1
            else:
                col.append([key, a, 1, j0, j1])
        runs.append(col)
    r_max = max(len(c) for c in runs)
    run_n = np.array([len(c) for c in runs], dtype=np.int64)
    out = [np.zeros((n_w, r_max), dtype=np.int64) for _ in range(4)]
    for w, col in enumerate(runs):
        for r, (_, a0, ln, s0, s1) in enumerate(col):
            for arr, val in zip(out, (a0, ln, s0, s1)):
                arr[w, r] = val
    return (run_n, *out)


def _prepare(g: GameArrays, cfg: StrategicConfig) -> dict:
    nx, nya, nyh, nv = (int(n) for n in g.shape)
    acc_a = np.asarray(cfg.leader_accel_mps2, dtype=np.float64)
    acc_h = np.asarray(cfg.follower_accel_mps2, dtype=np.float64)
    lat_a = np.asarray(cfg.leader_lat_rate_mps, dtype=np.float64)
    lat_h = np.asarray(cfg.follower_lat_rate_mps, dtype=np.float64)
    da, m_of = distinct_accel_differences(acc_a, acc_h)
    x = g.lo[0] + g.step[0] * np.arange(nx)
    v = g.lo[3] + g.step[3] * np.arange(nv)
    v_next = v[None, :, None] + g.dt * (da[None, None, :] - g.alpha * v[None, :, None]) + 0.0 * x[:, None, None]
    x_next = position_update(x[:, None, None], v[None, :, None], v_next, g.dt, g.trapezoid)
    lx_j, lx_t = axis_cells(g.lo[0], g.step[0], nx, x_next)
    lv_j, lv_t = axis_cells(g.lo[3], g.step[3], nv, v_next)
    ya = g.lo[1] + g.step[1] * np.arange(nya)
    yh = g.lo[2] + g.step[2] * np.arange(nyh)
    la_j, la_t = axis_cells(g.lo[1], g.step[1], nya, ya[:, None] + g.dt * lat_a[None, :])  # (nyA, n_wa)
    lh_j, lh_t = axis_cells(g.lo[2], g.step[2], nyh, yh[:, None] + g.dt * lat_h[None, :])  # (nyH, n_wh)
    # lateral slice index L = iyA * nyH + iyH; source indices of the two interpolation nodes
    a_idx = np.repeat(np.arange(nya), nyh)
    h_idx = np.tile(np.arange(nyh), nya)
    a_src0 = (la_j[a_idx, :].T * nyh + h_idx[None, :]).astype(np.int64)
    a_src1 = (np.minimum(la_j[a_idx, :].T + 1, nya - 1) * nyh + h_idx[None, :]).astype(np.int64)
    a_t = la_t[a_idx, :].T
    h_src0 = (a_idx[None, :] * nyh + lh_j[h_idx, :].T).astype(np.int64)
    h_src1 = (a_idx[None, :] * nyh + np.minimum(lh_j[h_idx, :].T + 1, nyh - 1)).astype(np.int64)
    h_t = lh_t[h_idx, :].T
    beta = g.beta
    det = not np.isfinite(beta)
    # the follower's control reward is separable, c_H = cw(w_H) + ca(a_H): the kernel factors it
    w = cfg.follower_weights.control
    cw = w * (lat_h / cfg.control_ref_lat_rate_mps) ** 2
    ca = w * (acc_h / cfg.control_ref_accel_mps2) ** 2
    if not np.allclose(cw[:, None] + ca[None, :], g.c_follower.reshape(lat_h.size, acc_h.size), rtol=0, atol=1e-12):
        raise AssertionError("follower control reward is not separable as assumed by the kernel")
    ew = np.ones_like(cw) if det else np.exp(beta * (cw - cw.max()))
    ea = np.ones_like(ca) if det else np.exp(beta * (ca - ca.max()))
    n_lat = nya * nyh
    vblock = max(1, min(nv, VBLOCK_STATES // n_lat))
    # expand the lateral source indices to a block of vblock v_rel nodes (li = b * n_lat + l)
    off = (np.repeat(np.arange(vblock) * n_lat, n_lat))[None, :]

    def block(a: np.ndarray, add: bool) -> np.ndarray:
        t = np.tile(a, (1, vblock))
        return t + off if add else t

    a_src0, a_src1, a_t = block(a_src0, True), block(a_src1, True), block(a_t, False)
    h_src0, h_src1, h_t = block(h_src0, True), block(h_src1, True), block(h_t, False)
    c = np.ascontiguousarray
    return dict(
        c_a=c(g.c_leader), cw_h=c(cw), ca_h=c(ca), ew_h=c(ew), ea_h=c(ea),
        vblock=int(vblock), n_tasks=int(nx * ((nv + vblock - 1) // vblock)),
        lx_j=c(lx_j), lx_t=c(lx_t), lv_j=c(lv_j), lv_t=c(lv_t), m_of=c(m_of), n_m=int(da.size),
        a_src0=c(a_src0), a_src1=c(a_src1), a_t=c(a_t), h_src0=c(h_src0), h_src1=c(h_src1), h_t=c(h_t),
        beta=0.0 if det else float(beta), det=det,
        # 3D games (single-node d_H axis, one follower lateral rate, five follower accelerations):
        # the plane kernel
        plane3=bool(nyh == 1 and lat_h.size == 1 and acc_h.size == 5 and not det), cw0=float(cw[0]),
        la_j=c(la_j.astype(np.int64)),
        # runs of the d_A interpolation (all kernels) and its fraction per plane index (3D kernel)
        runs=tuple(c(r) for r in d_runs(la_j)), run_t=c(np.repeat(la_t.T, nv, axis=1)),
    )


_POOL: ThreadPoolExecutor | None = None
_POOL_SIZE = 0


def _run_split(kernel, n_items: int, *args) -> None:
    """Run ``kernel(i0, i1, *args)`` over ``[0, n_items)`` split into one contiguous share per
    thread (``NUMBA_NUM_THREADS``, default the CPU count).

    The kernels are ``nogil`` and their items (grid tasks) independent and written to disjoint
    outputs, so the result does not depend on the split or the thread count. (Python threads over
    ``nogil`` kernels rather than ``prange``: the same speed here, and half the cold compile time.)
    """
    global _POOL, _POOL_SIZE
    n = max(1, min(int(numba.config.NUMBA_NUM_THREADS), n_items))
    if n == 1:
        kernel(0, n_items, *args)
        return
    if _POOL is None or _POOL_SIZE < n:
        if _POOL is not None:
            _POOL.shutdown(wait=False)
        _POOL = ThreadPoolExecutor(max_workers=n, thread_name_prefix="hgtp-dp")
        _POOL_SIZE = n
    per = (n_items + n - 1) // n
    futures = [_POOL.submit(kernel, c * per, min(n_items, (c + 1) * per), *args) for c in range(n)]
    for f in futures:
        f.result()


def solve(config: StrategicConfig) -> ValueTable:
    """Run the DP for ``config`` and return its :class:`ValueTable` (values at k = 0 and k = 1).

    Diagnostics: wall time of the backward pass (excluding table set-up), evaluations
    (states x leader actions x follower actions x K) and evaluations per second.
    """
    g = build_game(config)
    p = _prepare(g, config)
    shape4 = tuple(int(n) for n in g.shape)
    va = g.r_state_leader.copy() if g.terminal else np.zeros(shape4)
    vh = g.r_state_follower.copy() if g.terminal else np.zeros(shape4)
    va_new = np.empty(shape4)
    vh_new = np.empty(shape4)
    pol_a = np.zeros(shape4, dtype=np.int16)
    pol_h = np.zeros(shape4, dtype=np.int16)
    va_k1 = va.copy()
    vh_k1 = vh.copy()
    t0 = time.perf_counter()
    c0 = time.process_time()
    for k in range(g.horizon - 1, -1, -1):
        if p["plane3"]:
            _run_split(kernels._backup_soft3, shape4[0], va, vh, g.r_state_leader, g.r_state_follower, p["c_a"],
                       p["cw0"], p["ca_h"], p["ea_h"], p["lx_j"], p["lx_t"], p["lv_j"], p["lv_t"], p["m_of"],
                       p["n_m"], p["la_j"], *p["runs"], p["run_t"], p["beta"], TIE_TOL, va_new, vh_new, pol_a, pol_h)
        elif p["det"]:
            _run_split(kernels._backup_det, p["n_tasks"], va, vh, g.r_state_leader, g.r_state_follower, p["c_a"],
                       p["cw_h"], p["ca_h"], p["lx_j"], p["lx_t"], p["lv_j"], p["lv_t"], p["m_of"], p["n_m"],
                       p["vblock"], p["a_src0"], p["a_src1"], p["a_t"], p["h_src0"], p["h_src1"], p["h_t"],
                       *p["runs"], TIE_TOL, va_new, vh_new, pol_a, pol_h)
        else:
            _run_split(kernels._backup_soft, p["n_tasks"], va, vh, g.r_state_leader, g.r_state_follower, p["c_a"],
                       p["cw_h"], p["ca_h"], p["ew_h"], p["ea_h"], p["lx_j"], p["lx_t"], p["lv_j"], p["lv_t"],
                       p["m_of"], p["n_m"], p["vblock"], p["a_src0"], p["a_src1"], p["a_t"], p["h_src0"],
                       p["h_src1"], p["h_t"], *p["runs"], p["beta"], TIE_TOL, va_new, vh_new, pol_a, pol_h)
        va, va_new = va_new, va
        vh, vh_new = vh_new, vh
        if k == 1:
            va_k1 = va.copy()
            vh_k1 = vh.copy()
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    if g.horizon == 1:
        va_k1 = g.r_state_leader.copy() if g.terminal else np.zeros(shape4)
        vh_k1 = g.r_state_follower.copy() if g.terminal else np.zeros(shape4)
    n_states = int(np.prod(shape4))
    evals = n_states * g.leader_actions.shape[0] * g.follower_actions.shape[0] * g.horizon
    diag = SolveDiagnostics(wall_s=wall, evals=evals, evals_per_s=evals / wall if wall > 0 else float("inf"),
                            n_states=n_states, horizon=g.horizon,
                            n_leader_actions=int(g.leader_actions.shape[0]),
                            n_follower_actions=int(g.follower_actions.shape[0]),
                            finite=bool(np.all(np.isfinite(va)) and np.all(np.isfinite(vh))), cpu_s=cpu)
    return ValueTable.from_solver(config, va, vh, va_k1, vh_k1, pol_a, pol_h, diag)
