"""Numba kernel of one backward step of the feedback Stackelberg DP (Fisac et al. 2019, Alg. 1).

For every grid state ``s`` (4-axis grid ``[x_rel, d_A, d_H, v_rel]``), leader action ``a_A`` and
follower action ``a_H``, with ``s+ = phi(s, a_A, a_H)`` and ``V(s+)`` multilinear in ``V^{k+1}``::

    q_H(a_H | a_A) = c_H(a_H) + V_H^{k+1}(s+)
    P(a_H | a_A)   = exp(beta (q_H - max q_H)) / sum(...)      (beta = inf: one-hot best response)
    q_A(a_A)       = c_A(a_A) + sum_H P(a_H | a_A) V_A^{k+1}(s+)
    a_A*           = first a_A with q_A >= max q_A - tie
    V_A^k(s) = r_A(s) + q_A(a_A*),   V_H^k(s) = r_H(s) + sum_H P(a_H | a_A*) q_H(a_H | a_A*)

(the state rewards ``r(s)`` are the same for every action pair, so they leave the softmax). The
follower's "most likely action" is the first a_H with q_H >= max q_H - tie for a_A*.

Why it is fast (see ``/work/shared/PERF_NOTES.md``): the longitudinal update (x_rel, v_rel)
depends on the actions only through ``da = a_A - a_H`` and is the same for every lateral cell; the
lateral updates depend only on ``(d_A, w_A)`` and ``(d_H, w_H)``. One task handles one
(x_rel, v_rel) node and its whole lateral slice (``L = n_dA * n_dH`` states, the innermost,
vectorised loop): it interpolates ``V^{k+1}`` along (x_rel, v_rel) once per distinct ``da``, then
along d_H once per ``(da, w_H)``, then along d_A once per ``(da, w_A, w_H)``. The softmax is
factored, ``exp(beta q_H) = exp(beta c_H(a_H)) * exp(beta V_H(da, w_A, w_H))``, so there is one
``exp`` per ``(state, da, w_A, w_H)`` rather than per action pair; the maximum subtracted is shared
by the leader actions with the same ``w_A``, and a leader action whose normaliser underflows is
recomputed exactly with its own maximum.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

#: If the shared-maximum normaliser of a leader action is below this, recompute it exactly.
_Z_MIN = 1e-250
_LOG2E = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01
_LN2_LO = 1.90821492927058770002e-10


def pow2_table() -> np.ndarray:
    """``2.0 ** (i - 1023)`` for i = 0..1023: the scale table of :func:`_exp_nonpos`."""
    return np.ldexp(1.0, np.arange(1024) - 1023)


@njit(cache=True, inline="always")
def _exp_nonpos(z, pow2):
    """exp(z) for z <= 0 (z < -700 is treated as -700), ~2 ulp, inlined so loops vectorise.

    Range reduction z = n ln2 + r, |r| <= ln2 / 2, degree-13 Taylor polynomial, scale 2^n from a
    table (numba without SVML calls a slow libm exp that blocks vectorisation).
    """
    if z < -700.0:
        z = -700.0
    n = math.floor(z * _LOG2E + 0.5)
    r = (z - n * _LN2_HI) - n * _LN2_LO
    p = 1.0 / 6227020800.0
    p = p * r + 1.0 / 479001600.0
    p = p * r + 1.0 / 39916800.0
    p = p * r + 1.0 / 3628800.0
    p = p * r + 1.0 / 362880.0
    p = p * r + 1.0 / 40320.0
    p = p * r + 1.0 / 5040.0
    p = p * r + 1.0 / 720.0
    p = p * r + 1.0 / 120.0
    p = p * r + 1.0 / 24.0
    p = p * r + 1.0 / 6.0
    p = p * r + 0.5
    p = p * r + 1.0
    p = p * r + 1.0
    return p * pow2[int(n) + 1023]


@njit(cache=True, parallel=True)
def _backup(va_next, vh_next, r_a, r_h, c_a, c_h, e_ch, pow2,
            lx_j, lx_t, lv_j, lv_t, m_of, n_m,
            a_src0, a_src1, a_t, h_src0, h_src1, h_t,
            n_wa, n_aa, n_wh, n_ah, beta, det, tie,
            va_out, vh_out, pol_a, pol_h):
    """One DP step over the whole grid; value arrays are (nx, nyA, nyH, nv), C order.

    c_a (nA,), c_h (nH,): control rewards; e_ch (nH,) = exp(beta (c_h - max c_h)); pow2: see
    :func:`pow2_table`. lx_j/lx_t, lv_j/lv_t (nx, nv, n_m): cell index and fraction of x_rel+ and
    v_rel+ per distinct da; m_of (n_aa, n_ah): da index of (leader accel, follower accel).
    Lateral slice index L = iyA * nyH + iyH: a_src0/a_src1/a_t (n_wa, L) give the two source slice
    indices and the fraction of the d_A interpolation, h_src0/h_src1/h_t (n_wh, L) those of d_H.
    det: deterministic follower (beta = inf). Outputs va_out, vh_out, pol_a, pol_h (int16).
    """
    nx, nya, nyh, nv = va_next.shape
    n_l = nya * nyh
    n_a = n_wa * n_aa
    n_h = n_wh * n_ah
    for task in prange(nx * nv):
        ix = task // nv
        iv = task % nv
        ua = np.empty((n_m, n_l))
        uh = np.empty((n_m, n_l))
        # 1) along (x_rel, v_rel), once per distinct da, for the whole lateral slice
        for m in range(n_m):
            jx = lx_j[ix, iv, m]
            tx = lx_t[ix, iv, m]
            jv = lv_j[ix, iv, m]
            tv = lv_t[ix, iv, m]
            jx1 = min(jx + 1, nx - 1)
            jv1 = min(jv + 1, nv - 1)
            w00 = (1.0 - tx) * (1.0 - tv)
            w01 = (1.0 - tx) * tv
            w10 = tx * (1.0 - tv)
            w11 = tx * tv
            for a in range(nya):
                for h in range(nyh):
                    li = a * nyh + h
                    ua[m, li] = (w00 * va_next[jx, a, h, jv] + w01 * va_next[jx, a, h, jv1]
                                 + w10 * va_next[jx1, a, h, jv] + w11 * va_next[jx1, a, h, jv1])
                    uh[m, li] = (w00 * vh_next[jx, a, h, jv] + w01 * vh_next[jx, a, h, jv1]
                                 + w10 * vh_next[jx1, a, h, jv] + w11 * vh_next[jx1, a, h, jv1])
        # 2) along d_H, once per (da, w_H)
        ta = np.empty((n_m, n_wh, n_l))
        th = np.empty((n_m, n_wh, n_l))
        for m in range(n_m):
            for wh in range(n_wh):
                for li in range(n_l):
                    s0 = h_src0[wh, li]
                    s1 = h_src1[wh, li]
                    t = h_t[wh, li]
                    ta[m, wh, li] = (1.0 - t) * ua[m, s0] + t * ua[m, s1]
                    th[m, wh, li] = (1.0 - t) * uh[m, s0] + t * uh[m, s1]
        na = np.empty((n_m, n_wh, n_l))
        nh = np.empty((n_m, n_wh, n_l))
        ee = np.empty((n_m, n_wh, n_l))
        big = np.empty(n_l)
        z = np.empty(n_l)
        sa = np.empty(n_l)
        sh = np.empty(n_l)
        qa = np.empty((n_a, n_l))
        qh = np.empty((n_a, n_l))
        for wa in range(n_wa):
            # 3) along d_A for this w_A: next values for every (da, w_H) and lateral state
            for li in range(n_l):
                big[li] = -np.inf
            for m in range(n_m):
                for wh in range(n_wh):
                    for li in range(n_l):
                        s0 = a_src0[wa, li]
                        s1 = a_src1[wa, li]
                        t = a_t[wa, li]
                        na[m, wh, li] = (1.0 - t) * ta[m, wh, s0] + t * ta[m, wh, s1]
                        v = (1.0 - t) * th[m, wh, s0] + t * th[m, wh, s1]
                        nh[m, wh, li] = v
                        big[li] = max(big[li], v)
            if not det:
                for m in range(n_m):
                    for wh in range(n_wh):
                        for li in range(n_l):
                            ee[m, wh, li] = _exp_nonpos(beta * (nh[m, wh, li] - big[li]), pow2)
            for aa in range(n_aa):
                i_a = wa * n_aa + aa
                if det:
                    # best response: first follower action within tie of the best q_H
                    for li in range(n_l):
                        z[li] = -np.inf
                    for i_h in range(n_h):
                        m = m_of[aa, i_h % n_ah]
                        wh = i_h // n_ah
                        c = c_h[i_h]
                        for li in range(n_l):
                            z[li] = max(z[li], c + nh[m, wh, li])
                    for li in range(n_l):
                        sa[li] = 0.0
                        sh[li] = 0.0
                    for i_h in range(n_h - 1, -1, -1):
                        m = m_of[aa, i_h % n_ah]
                        wh = i_h // n_ah
                        c = c_h[i_h]
                        for li in range(n_l):
                            q = c + nh[m, wh, li]
                            if q >= z[li] - tie:
                                sa[li] = na[m, wh, li]
                                sh[li] = q
                    for li in range(n_l):
                        qa[i_a, li] = c_a[i_a] + sa[li]
                        qh[i_a, li] = sh[li]
                    continue
                for li in range(n_l):
                    z[li] = 0.0
                    sa[li] = 0.0
                    sh[li] = 0.0
                for i_h in range(n_h):
                    m = m_of[aa, i_h % n_ah]
                    wh = i_h // n_ah
                    e = e_ch[i_h]
                    c = c_h[i_h]
                    for li in range(n_l):
                        p = e * ee[m, wh, li]
                        z[li] += p
                        sa[li] += p * na[m, wh, li]
                        sh[li] += p * (c + nh[m, wh, li])
                for li in range(n_l):
                    if z[li] < _Z_MIN:
                        # exact path: this leader action's own maximum (rare; large beta only)
                        qmax = -np.inf
                        for i_h in range(n_h):
                            q = c_h[i_h] + nh[m_of[aa, i_h % n_ah], i_h // n_ah, li]
                            qmax = max(qmax, q)
                        zz = 0.0
                        s_a = 0.0
                        s_h = 0.0
                        for i_h in range(n_h):
                            m = m_of[aa, i_h % n_ah]
                            q = c_h[i_h] + nh[m, i_h // n_ah, li]
                            p = math.exp(beta * (q - qmax))
                            zz += p
                            s_a += p * na[m, i_h // n_ah, li]
                            s_h += p * q
                        z[li] = zz
                        sa[li] = s_a
                        sh[li] = s_h
                    qa[i_a, li] = c_a[i_a] + sa[li] / z[li]
                    qh[i_a, li] = sh[li] / z[li]
        # 4) the leader's choice per lateral state: first action within tie of the best
        for li in range(n_l):
            best = -np.inf
            for i_a in range(n_a):
                best = max(best, qa[i_a, li])
            pick = 0
            for i_a in range(n_a - 1, -1, -1):
                if qa[i_a, li] >= best - tie:
                    pick = i_a
            a = li // nyh
            h = li % nyh
            va_out[ix, a, h, iv] = r_a[ix, a, h, iv] + qa[pick, li]
            vh_out[ix, a, h, iv] = r_h[ix, a, h, iv] + qh[pick, li]
            pol_a[ix, a, h, iv] = pick
            # follower's most likely response to a_A*: recompute its q_H exactly as in step 3
            wa = pick // n_aa
            aa = pick % n_aa
            s0 = a_src0[wa, li]
            s1 = a_src1[wa, li]
            t = a_t[wa, li]
            qmax = -np.inf
            for i_h in range(n_h):
                m = m_of[aa, i_h % n_ah]
                wh = i_h // n_ah
                q = c_h[i_h] + ((1.0 - t) * th[m, wh, s0] + t * th[m, wh, s1])
                qmax = max(qmax, q)
            ph = 0
            for i_h in range(n_h - 1, -1, -1):
                m = m_of[aa, i_h % n_ah]
                wh = i_h // n_ah
                q = c_h[i_h] + ((1.0 - t) * th[m, wh, s0] + t * th[m, wh, s1])
                if q >= qmax - tie:
                    ph = i_h
            pol_h[ix, a, h, iv] = ph
