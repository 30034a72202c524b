"""Numba kernel of the belief update: one hypothesis' log-likelihood of one strategic step.

Implements, for one table (notation of :mod:`hgtp_sumo.inference.belief`)::

    q_j   = c_H(a_j) + V_H^1(phi(s, a_A, a_j))                  (the table's one-step backup)
    log P_j = beta (q_j - max q) - log sum_i exp(beta (q_i - max q))  (beta = inf: one-hot on the
                                                                   first q within tie_tol of max)
    z_j^2 = ((d_obs - d_j) / sigma_d)^2 + ((v_obs - v_j) / sigma_v)^2   (d_j, v_j: see belief.py)
    log L = log sum_{j: P_j > 0} exp(log P_j - z_j^2 / 2) - log(2 pi sigma_d sigma_v)

``phi`` is the strategic step of :func:`hgtp_sumo.strategic.game.step_state` (action held for dt,
trapezoid or Euler position update), on the 4-axis state ``s4 = [x_rel, d_A, d_H, v_rel]``; a 3D
table reads ``[x_rel, d_A, v_rel]``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..strategic.interp import _axis_cell


@njit(cache=True)
def _interp_value(values_flat, lo, step, shape, x, j, t):
    """The multilinear interpolant of :func:`hgtp_sumo.strategic.interp.interp_value_grad` at
    ``x`` (same cells, clamping and summation order), value only; ``j`` (d,) int64 and ``t`` (d,)
    float64 are scratch."""
    d = shape.shape[0]
    for i in range(d):
        ji, ti, _ = _axis_cell(lo[i], step[i], shape[i], x[i])
        j[i] = ji
        t[i] = ti
    value = 0.0
    for c in range(1 << d):
        idx = 0
        w = 1.0
        stride = 1
        valid = True
        for i in range(d - 1, -1, -1):
            bit = (c >> (d - 1 - i)) & 1
            if bit == 1 and shape[i] <= 1:
                valid = False
                break
            idx += (j[i] + bit) * stride
            stride *= shape[i]
        if not valid:
            continue
        for i in range(d):
            bit = (c >> (d - 1 - i)) & 1
            w *= t[i] if bit == 1 else 1.0 - t[i]
        value += w * values_flat[idx]
    return value


@njit(cache=True)
def _nearest_action(scaled, scale, w, a):
    """Index of the row of ``scaled`` (n, 2) nearest to ``[w, a] / scale`` (first on ties)."""
    qw = w / scale[0]
    qa = a / scale[1]
    best = 0
    bd = np.inf
    for i in range(scaled.shape[0]):
        dw = scaled[i, 0] - qw
        da = scaled[i, 1] - qa
        dd = dw * dw + da * da
        if dd < bd:
            bd = dd
            best = i
    return best


@njit(cache=True)
def _step_loglik(vh_flat, lo, step, shape, s4, la_scaled, la_scale, ego_w, ego_a, fa, c_f, beta, tie_tol, dt,
                 alpha, trapezoid, d_pred0, v_pred0, k_act, d_obs, v_obs, sig_d, sig_v, out):
    """``out[0]`` = log L, ``out[1]`` = min_j sqrt(z_j^2) over actions with P_j > 0 (module
    docstring). The AV's action is the row of ``la_scaled * la_scale`` nearest to its realised
    ``(ego_w, ego_a)``. ``d_pred0``/``v_pred0``: the human's lateral position and speed at the
    step plus the part of the motion her current rates carry (her action j predicts
    ``d_pred0 + k_act w_j``, ``v_pred0 + k_act acc_j``; ``k_act = dt`` for an action held from the
    start)."""
    dim = shape.shape[0]
    nH = fa.shape[0]
    ia = _nearest_action(la_scaled, la_scale, ego_w, ego_a)
    aA_w = la_scaled[ia, 0] * la_scale[0]
    aA_acc = la_scaled[ia, 1] * la_scale[1]
    q = np.empty(nH)
    x = np.empty(dim)
    jj = np.empty(dim, dtype=np.int64)
    tt = np.empty(dim)
    for j in range(nH):
        v_next = s4[3] + dt * (aA_acc - fa[j, 1] - alpha * s4[3])
        if trapezoid:
            x[0] = s4[0] + dt * 0.5 * (s4[3] + v_next)
        else:
            x[0] = s4[0] + dt * s4[3]
        x[1] = s4[1] + dt * aA_w
        if dim == 4:
            x[2] = s4[2] + dt * fa[j, 0]
        x[dim - 1] = v_next
        q[j] = c_f[j] + _interp_value(vh_flat, lo, step, shape, x, jj, tt)
    qmax = q[0]
    for j in range(1, nH):
        if q[j] > qmax:
            qmax = q[j]
    logp = np.empty(nH)
    if math.isinf(beta):
        first = -1
        for j in range(nH):
            if first < 0 and q[j] >= qmax - tie_tol:
                first = j
            logp[j] = -math.inf
        logp[first] = 0.0
    else:
        s = 0.0
        for j in range(nH):
            e = math.exp(beta * (q[j] - qmax))
            s += e
            logp[j] = beta * (q[j] - qmax) if e > 0.0 else -math.inf
        ls = math.log(s)
        for j in range(nH):
            logp[j] -= ls
    best = -math.inf
    zmin = math.inf
    terms = np.empty(nH)
    for j in range(nH):
        zd = (d_obs - (d_pred0 + k_act * fa[j, 0])) / sig_d
        zv = (v_obs - (v_pred0 + k_act * fa[j, 1])) / sig_v
        z2 = zd * zd + zv * zv
        terms[j] = logp[j] - 0.5 * z2
        if logp[j] > -math.inf:
            if terms[j] > best:
                best = terms[j]
            if z2 < zmin:
                zmin = z2
    acc = 0.0
    for j in range(nH):
        if logp[j] > -math.inf:
            acc += math.exp(terms[j] - best)
    out[0] = best + math.log(acc) - math.log(2.0 * math.pi * sig_d * sig_v)
    out[1] = math.sqrt(zmin)
