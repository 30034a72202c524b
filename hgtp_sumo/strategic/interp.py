"""Multilinear interpolation of a value grid, with its gradient, for any number of axes.

On a regular grid with nodes ``lo_i + j * step_i`` (``j = 0..n_i-1``, C-order flattening), at a
point ``x`` with cell index ``j_i`` and fraction ``t_i = (x_i - lo_i) / step_i - j_i`` in [0, 1]::

    V(x)        = sum_{c in {0,1}^d} prod_i w_i(c_i) * V[j + c],   w_i(0) = 1 - t_i, w_i(1) = t_i
    dV/dx_k(x)  = sum_c (dw_k(c_k)/dt_k / step_k) * prod_{i != k} w_i(c_i) * V[j + c]

Off-grid policy (documented, used everywhere): each coordinate is first clamped into
``[lo_i, hi_i]``; along an axis where ``x_i`` is strictly outside that range the gradient component
is 0 (the clamped interpolant is constant there). At ``x_i == hi_i`` the last cell is used (a
one-sided derivative); at interior nodes the cell to the right of the node is used. A single-node
axis (``n_i = 1``) contributes weight 1 and gradient 0.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _axis_cell(lo: float, step: float, n: int, x: float) -> tuple[int, float, bool]:
    """Cell index ``j`` in [0, n-2], fraction ``t`` in [0, 1] and whether x was inside [lo, hi]."""
    if n <= 1:
        return 0, 0.0, False
    hi = lo + step * (n - 1)
    inside = True
    if x < lo:
        x = lo
        inside = False
    elif x > hi:
        x = hi
        inside = False
    f = (x - lo) / step
    j = int(np.floor(f))
    if j > n - 2:
        j = n - 2
    if j < 0:
        j = 0
    t = f - j
    if t > 1.0:
        t = 1.0
    elif t < 0.0:
        t = 0.0
    return j, t, inside


@njit(cache=True)
def interp_value_grad(values_flat, lo, step, shape, x, grad_out) -> float:
    """Value of the multilinear interpolant at ``x`` and its gradient (written into ``grad_out``).

    values_flat: (prod(shape),) float64, the grid values in C order; lo, step: (d,) float64;
    shape: (d,) int64; x: (d,) float64 query point; grad_out: (d,) float64, overwritten with dV/dx.
    Off-grid: see the module docstring (clamp; zero gradient along a clamped axis). Callable from
    other numba functions; allocates only two small (d,) work arrays.
    """
    d = shape.shape[0]
    j = np.empty(d, dtype=np.int64)
    t = np.empty(d)
    live = np.empty(d, dtype=np.bool_)
    for i in range(d):
        ji, ti, inside = _axis_cell(lo[i], step[i], shape[i], x[i])
        j[i] = ji
        t[i] = ti
        live[i] = inside
        grad_out[i] = 0.0
    # strides of the C-order flattening
    strides = np.empty(d, dtype=np.int64)
    s = 1
    for i in range(d - 1, -1, -1):
        strides[i] = s
        s *= shape[i]
    value = 0.0
    for c in range(1 << d):
        idx = 0
        w = 1.0
        valid = True
        for i in range(d):
            bit = (c >> (d - 1 - i)) & 1
            if bit == 1 and shape[i] <= 1:
                valid = False
                break
            idx += (j[i] + bit) * strides[i]
            w *= t[i] if bit == 1 else 1.0 - t[i]
        if not valid:
            continue
        v = values_flat[idx]
        value += w * v
        # gradient: replace axis k's weight by its derivative +-1/step_k
        for k in range(d):
            if not live[k]:
                continue
            g = 1.0
            for i in range(d):
                bit = (c >> (d - 1 - i)) & 1
                if i == k:
                    g *= (1.0 if bit == 1 else -1.0) / step[i]
                else:
                    g *= t[i] if bit == 1 else 1.0 - t[i]
            grad_out[k] += g * v
    return value


@njit(cache=True)
def _interp_batch(values_flat, lo, step, shape, xs, out_v, out_g):
    g = np.empty(xs.shape[1])
    for n in range(xs.shape[0]):
        out_v[n] = interp_value_grad(values_flat, lo, step, shape, xs[n], g)
        for i in range(xs.shape[1]):
            out_g[n, i] = g[i]


def _check(values_flat: np.ndarray, lo: np.ndarray, step: np.ndarray, shape: np.ndarray, d: int) -> None:
    if values_flat.dtype != np.float64 or values_flat.ndim != 1 or not values_flat.flags.c_contiguous:
        raise ValueError("values_flat must be a C-contiguous 1-D float64 array")
    if lo.shape != (d,) or step.shape != (d,) or shape.shape != (d,):
        raise ValueError(f"lo, step and shape must have shape ({d},) like the query points")
    if int(np.prod(shape)) != values_flat.size:
        raise ValueError(f"values_flat has {values_flat.size} entries but prod(shape) = {int(np.prod(shape))}")
    if np.any(step <= 0.0):
        raise ValueError("step must be > 0 on every axis")


def interp(values_flat: np.ndarray, lo: np.ndarray, step: np.ndarray, shape: np.ndarray,
           x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Numpy wrapper: values and gradients at one point ``(d,)`` or a batch ``(n, d)``.

    Returns ``(value, grad)`` with shapes ``()`` and ``(d,)`` for one point, ``(n,)`` and ``(n, d)``
    for a batch. Non-finite query coordinates are an error (they have no defined clamp).
    """
    lo = np.ascontiguousarray(lo, dtype=np.float64)
    step = np.ascontiguousarray(step, dtype=np.float64)
    shape = np.ascontiguousarray(shape, dtype=np.int64)
    xa = np.asarray(x, dtype=np.float64)
    single = xa.ndim == 1
    xs = np.ascontiguousarray(xa.reshape(1, -1) if single else xa)
    if xs.ndim != 2:
        raise ValueError(f"x must have shape (d,) or (n, d), got {xa.shape}")
    _check(values_flat, lo, step, shape, xs.shape[1])
    if not np.all(np.isfinite(xs)):
        raise ValueError("query states must be finite")
    out_v = np.empty(xs.shape[0])
    out_g = np.empty(xs.shape)
    _interp_batch(values_flat, lo, step, shape, xs, out_v, out_g)
    if single:
        return out_v[0], out_g[0]
    return out_v, out_g
