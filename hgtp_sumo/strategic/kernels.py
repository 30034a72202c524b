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

Why it is fast: the longitudinal update (x_rel, v_rel)
depends on the actions only through ``da = a_A - a_H`` and is the same for every lateral cell; the
lateral updates depend only on ``(d_A, w_A)`` and ``(d_H, w_H)``. One task handles one
x_rel node and a block of v_rel nodes with their whole lateral slices (``L = n_v_block * n_dA *
n_dH`` states, the innermost, vectorised loop): it interpolates ``V^{k+1}`` along (x_rel, v_rel)
once per distinct ``da``, then along d_H once per ``(da, w_H)``, then along d_A once per
``(da, w_A, w_H)``. The softmax is factored: with the separable control reward
``c_H = cw(w_H) + ca(a_H)``, ``exp(beta q_H) = ea(a_H) * ew(w_H) * exp(beta V_H(da, w_A, w_H))``,
so there is one ``exp`` per ``(state, da, w_A, w_H)`` rather than per action pair, and the sums
over ``w_H`` are shared by the leader accelerations with the same ``da``. The maximum subtracted
is shared by the leader actions with the same ``w_A``; a leader action whose normaliser underflows
is recomputed exactly with its own maximum. Each inner loop writes one array (so LLVM vectorises it
without giving up on runtime alias checks). 3D games with five follower accelerations have their
own kernel, :func:`_backup_soft3` (one x_rel node's whole plane per task; see its section).

The backups take a range of tasks and release the GIL: :func:`hgtp_sumo.strategic.solve.solve`
runs one contiguous share of the tasks per thread (tasks are independent, so the result does not
depend on the split).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: If the shared-maximum normaliser of a leader action is below this, recompute it exactly.
_Z_MIN = 1e-250
_RZ_MAX = 1.0 / _Z_MIN
_LOG2E = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01
_LN2_LO = 1.90821492927058770002e-10


@njit(cache=True, inline="always", fastmath={"contract"})
def _exp_poly(z, scale_bits, i):
    """exp(z) = p(r) 2^n, z = n ln2 + r, for z <= 0 (clamped at -700): returns p(r), writes the IEEE bits of
    2^n into ``scale_bits[i]`` (viewed as float64 by the caller). Integer bit assembly instead of
    a table gather keeps both loops vectorisable; ~2 ulp (degree-12 Taylor polynomial on |r| <= ln2/2;
    numba without SVML calls a slow libm exp that also blocks vectorisation).
    """
    if z < -700.0:
        z = -700.0
    n = math.floor(z * _LOG2E + 0.5)
    r = (z - n * _LN2_HI) - n * _LN2_LO
    p = 1.0 / 479001600.0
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
    scale_bits[i] = (np.int64(n) + 1023) << 52
    return p


# fastmath 'contract' only: fused multiply-adds (deterministic for a given machine code; no
# reassociation, no NaN/inf assumptions).
_FM = {"contract"}


@njit(cache=True, fastmath=_FM)
def _longitudinal(va_next, vh_next, lx_j, lx_t, lv_j, lv_t, ix, iv0, nb, h_src0, h_src1, h_t, n_m):
    """Steps 1-2 of a task: V^{k+1} interpolated along (x_rel, v_rel) per distinct da, then along
    d_H per (da, w_H). Returns ta, th of shape (n_m, n_wh, nb * nyA * nyH)."""
    nx, nya, nyh, nv = va_next.shape
    n_lat = nya * nyh
    n_l = nb * n_lat
    n_wh = h_src0.shape[0]
    ua = np.empty((n_m, n_l))
    uh = np.empty((n_m, n_l))
    # flat C-order views: lateral index l = iyA * nyH + iyH sits at stride nv, so the whole
    # lateral slice of one (x_rel, v_rel) node is one strided run (cheap index arithmetic)
    vaf = va_next.reshape(-1)
    vhf = vh_next.reshape(-1)
    for b in range(nb):
        iv = iv0 + b
        base = b * n_lat
        for m in range(n_m):
            jx = lx_j[ix, iv, m]
            tx = lx_t[ix, iv, m]
            jv = lv_j[ix, iv, m]
            tv = lv_t[ix, iv, m]
            jx1 = min(jx + 1, nx - 1)
            dv = min(jv + 1, nv - 1) - jv
            w00 = (1.0 - tx) * (1.0 - tv)
            w01 = (1.0 - tx) * tv
            w10 = tx * (1.0 - tv)
            w11 = tx * tv
            o0 = jx * n_lat * nv + jv
            o1 = jx1 * n_lat * nv + jv
            for l in range(n_lat):
                k0 = o0 + l * nv
                k1 = o1 + l * nv
                ua[m, base + l] = w00 * vaf[k0] + w01 * vaf[k0 + dv] + w10 * vaf[k1] + w11 * vaf[k1 + dv]
            for l in range(n_lat):
                k0 = o0 + l * nv
                k1 = o1 + l * nv
                uh[m, base + l] = w00 * vhf[k0] + w01 * vhf[k0 + dv] + w10 * vhf[k1] + w11 * vhf[k1 + dv]
    ta = np.empty((n_m, n_wh, n_l))
    th = np.empty((n_m, n_wh, n_l))
    for m in range(n_m):
        for wh in range(n_wh):
            for li in range(n_l):
                t = h_t[wh, li]
                ta[m, wh, li] = (1.0 - t) * ua[m, h_src0[wh, li]] + t * ua[m, h_src1[wh, li]]
            for li in range(n_l):
                t = h_t[wh, li]
                th[m, wh, li] = (1.0 - t) * uh[m, h_src0[wh, li]] + t * uh[m, h_src1[wh, li]]
    return ta, th


@njit(cache=True, fastmath=_FM)
def _lateral_a(ta, th, run_n, run_a0, run_len, run_s0, run_s1, a_t, wa, nb, nya, nyh, na, nh):
    """Step 3 for one w_A: next values ``na``, ``nh`` (n_m, n_wh, n_l) after the d_A interpolation.

    Block index li = b * nyA * nyH + iyA * nyH + iyH: a run of d_A nodes with the same source
    shift (see :func:`hgtp_sumo.strategic.solve.d_runs`) is one contiguous stretch of each v_rel
    node's lateral slice, so the loads are contiguous, not gathers (which LLVM does not vectorise
    here). Indices are cast to unsigned: numba's negative-index wrap-around would turn the
    contiguous loads back into gathers.
    """
    n_m, n_wh, n_l = ta.shape
    n_lat = nya * nyh
    tw = a_t[wa]
    for m in range(n_m):
        for wh in range(n_wh):
            tam = ta[m, wh]
            thm = th[m, wh]
            nam = na[m, wh]
            nhm = nh[m, wh]
            for b in range(nb):
                for r in range(run_n[wa]):
                    d0 = b * n_lat + run_a0[wa, r] * nyh
                    n = run_len[wa, r] * nyh
                    b0 = b * n_lat + run_s0[wa, r] * nyh
                    b1 = b * n_lat + run_s1[wa, r] * nyh
                    for i in range(n):
                        t = tw[np.uint64(d0 + i)]
                        nam[np.uint64(d0 + i)] = (1.0 - t) * tam[np.uint64(b0 + i)] + t * tam[np.uint64(b1 + i)]
                    for i in range(n):
                        t = tw[np.uint64(d0 + i)]
                        nhm[np.uint64(d0 + i)] = (1.0 - t) * thm[np.uint64(b0 + i)] + t * thm[np.uint64(b1 + i)]


@njit(cache=True, fastmath=_FM)
def _choose(qa, qh, th, r_a, r_h, c_a, cw_h, ca_h, m_of, a_src0, a_src1, a_t, ix, iv0, nya, nyh, tie,
            va_out, vh_out, pol_a, pol_h):
    """Step 4: the leader's choice per state (first action within tie of the best), the values,
    and the follower's most likely response (its q_H recomputed exactly as in step 3)."""
    n_a, n_l = qa.shape
    n_wh = cw_h.shape[0]
    n_aa, n_ah = m_of.shape
    n_lat = nya * nyh
    for li in range(n_l):
        best = -np.inf
        for i_a in range(n_a):
            best = max(best, qa[i_a, li])
        pick = -1
        for i_a in range(n_a):
            if pick < 0 and qa[i_a, li] >= best - tie:
                pick = i_a
        b = li // n_lat
        lat = li - b * n_lat
        a = lat // nyh
        h = lat - a * nyh
        iv = iv0 + b
        va_out[ix, a, h, iv] = r_a[ix, a, h, iv] + qa[pick, li]
        vh_out[ix, a, h, iv] = r_h[ix, a, h, iv] + qh[pick, li]
        pol_a[ix, a, h, iv] = pick
        wa = pick // n_aa
        aa = pick - wa * n_aa
        s0 = a_src0[wa, li]
        s1 = a_src1[wa, li]
        t = a_t[wa, li]
        qmax = -np.inf
        for wh in range(n_wh):
            for ah in range(n_ah):
                m = m_of[aa, ah]
                qmax = max(qmax, cw_h[wh] + ca_h[ah] + ((1.0 - t) * th[m, wh, s0] + t * th[m, wh, s1]))
        ph = -1
        for wh in range(n_wh):
            for ah in range(n_ah):
                m = m_of[aa, ah]
                q = cw_h[wh] + ca_h[ah] + ((1.0 - t) * th[m, wh, s0] + t * th[m, wh, s1])
                if ph < 0 and q >= qmax - tie:
                    ph = wh * n_ah + ah
        pol_h[ix, a, h, iv] = ph


@njit(cache=True, fastmath=_FM)
def _exact_softmax(nh, na, cw_h, ca_h, m_of, aa, li, beta):
    """(z, sum p V_A, sum p q_H) of one leader action at one state with its own maximum."""
    n_wh = cw_h.shape[0]
    n_ah = ca_h.shape[0]
    qmax = -np.inf
    for wh in range(n_wh):
        for ah in range(n_ah):
            qmax = max(qmax, cw_h[wh] + ca_h[ah] + nh[m_of[aa, ah], wh, li])
    zz = 0.0
    s_a = 0.0
    s_h = 0.0
    for wh in range(n_wh):
        for ah in range(n_ah):
            m = m_of[aa, ah]
            q = cw_h[wh] + ca_h[ah] + nh[m, wh, li]
            p = math.exp(beta * (q - qmax))
            zz += p
            s_a += p * na[m, wh, li]
            s_h += p * q
    return zz, s_a, s_h


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _task_soft(task, n_vb, vblock, va_next, vh_next, r_a, r_h, c_a, cw_h, ca_h, ew_h, ea_h,
               lx_j, lx_t, lv_j, lv_t, m_of, n_m, a_src0, a_src1, a_t, h_src0, h_src1, h_t,
               run_n, run_a0, run_len, run_s0, run_s1,
               beta, tie, va_out, vh_out, pol_a, pol_h):
    """One task (x_rel node, block of v_rel nodes) of the Boltzmann-follower backup."""
    nx, nya, nyh, nv = va_next.shape
    ix = task // n_vb
    iv0 = (task - ix * n_vb) * vblock
    nb = min(vblock, nv - iv0)
    n_l = nb * nya * nyh
    n_wa = a_src0.shape[0]
    n_wh = h_src0.shape[0]
    n_aa, n_ah = m_of.shape
    ta, th = _longitudinal(va_next, vh_next, lx_j, lx_t, lv_j, lv_t, ix, iv0, nb, h_src0, h_src1, h_t, n_m)
    na = np.empty((n_m, n_wh, n_l))
    nh = np.empty((n_m, n_wh, n_l))
    ee = np.empty((n_m, n_wh, n_l))
    g0 = np.empty((n_m, n_l))
    ga = np.empty((n_m, n_l))
    gh = np.empty((n_m, n_l))
    big = np.empty(n_l)
    z = np.empty(n_l)
    sa = np.empty(n_l)
    sh = np.empty(n_l)
    qa = np.empty((n_wa * n_aa, n_l))
    qh = np.empty((n_wa * n_aa, n_l))
    scale_bits = np.empty(n_l, dtype=np.int64)
    scale = scale_bits.view(np.float64)
    for wa in range(n_wa):
        _lateral_a(ta, th, run_n, run_a0, run_len, run_s0, run_s1, a_t, wa, nb, nya, nyh, na, nh)
        for li in range(n_l):
            big[li] = -np.inf
        for m in range(n_m):
            for wh in range(n_wh):
                for li in range(n_l):
                    big[li] = max(big[li], nh[m, wh, li])
        for m in range(n_m):
            for wh in range(n_wh):
                for li in range(n_l):
                    ee[m, wh, li] = _exp_poly(beta * (nh[m, wh, li] - big[li]), scale_bits, li)
                for li in range(n_l):
                    ee[m, wh, li] *= scale[li] * ew_h[wh]
        # sums over w_H, shared by all leader accelerations (they differ only through da)
        for m in range(n_m):
            for li in range(n_l):
                g0[m, li] = 0.0
            for li in range(n_l):
                ga[m, li] = 0.0
            for li in range(n_l):
                gh[m, li] = 0.0
            for wh in range(n_wh):
                for li in range(n_l):
                    g0[m, li] += ee[m, wh, li]
                for li in range(n_l):
                    ga[m, li] += ee[m, wh, li] * na[m, wh, li]
                c = cw_h[wh]
                for li in range(n_l):
                    gh[m, li] += ee[m, wh, li] * (c + nh[m, wh, li])
        for aa in range(n_aa):
            i_a = wa * n_aa + aa
            for li in range(n_l):
                z[li] = 0.0
            for li in range(n_l):
                sa[li] = 0.0
            for li in range(n_l):
                sh[li] = 0.0
            for ah in range(n_ah):
                m = m_of[aa, ah]
                e = ea_h[ah]
                c = ca_h[ah]
                for li in range(n_l):
                    z[li] += e * g0[m, li]
                for li in range(n_l):
                    sa[li] += e * ga[m, li]
                for li in range(n_l):
                    sh[li] += e * (gh[m, li] + c * g0[m, li])
            for li in range(n_l):
                if z[li] < _Z_MIN:
                    # exact path: this leader action's own maximum (rare; large beta only)
                    z[li], sa[li], sh[li] = _exact_softmax(nh, na, cw_h, ca_h, m_of, aa, li, beta)
            for li in range(n_l):
                qa[i_a, li] = c_a[i_a] + sa[li] / z[li]
            for li in range(n_l):
                qh[i_a, li] = sh[li] / z[li]
    _choose(qa, qh, th, r_a, r_h, c_a, cw_h, ca_h, m_of, a_src0, a_src1, a_t, ix, iv0, nya, nyh, tie,
            va_out, vh_out, pol_a, pol_h)


@njit(cache=True, fastmath=_FM)
def _task_det(task, n_vb, vblock, va_next, vh_next, r_a, r_h, c_a, cw_h, ca_h,
              lx_j, lx_t, lv_j, lv_t, m_of, n_m, a_src0, a_src1, a_t, h_src0, h_src1, h_t,
              run_n, run_a0, run_len, run_s0, run_s1,
              tie, va_out, vh_out, pol_a, pol_h):
    """One task of the deterministic-follower (beta = inf) backup: the follower's best response is
    the first action (index order) within tie of the best q_H."""
    nx, nya, nyh, nv = va_next.shape
    ix = task // n_vb
    iv0 = (task - ix * n_vb) * vblock
    nb = min(vblock, nv - iv0)
    n_l = nb * nya * nyh
    n_wa = a_src0.shape[0]
    n_wh = h_src0.shape[0]
    n_aa, n_ah = m_of.shape
    ta, th = _longitudinal(va_next, vh_next, lx_j, lx_t, lv_j, lv_t, ix, iv0, nb, h_src0, h_src1, h_t, n_m)
    na = np.empty((n_m, n_wh, n_l))
    nh = np.empty((n_m, n_wh, n_l))
    z = np.empty(n_l)
    sa = np.empty(n_l)
    sh = np.empty(n_l)
    qa = np.empty((n_wa * n_aa, n_l))
    qh = np.empty((n_wa * n_aa, n_l))
    for wa in range(n_wa):
        _lateral_a(ta, th, run_n, run_a0, run_len, run_s0, run_s1, a_t, wa, nb, nya, nyh, na, nh)
        for aa in range(n_aa):
            i_a = wa * n_aa + aa
            for li in range(n_l):
                z[li] = -np.inf
            for wh in range(n_wh):
                for ah in range(n_ah):
                    m = m_of[aa, ah]
                    c = cw_h[wh] + ca_h[ah]
                    for li in range(n_l):
                        z[li] = max(z[li], c + nh[m, wh, li])
            for li in range(n_l):
                sa[li] = np.nan
            for wh in range(n_wh):
                for ah in range(n_ah):
                    m = m_of[aa, ah]
                    c = cw_h[wh] + ca_h[ah]
                    for li in range(n_l):
                        if np.isnan(sa[li]) and c + nh[m, wh, li] >= z[li] - tie:
                            sa[li] = na[m, wh, li]
                            sh[li] = c + nh[m, wh, li]
            for li in range(n_l):
                qa[i_a, li] = c_a[i_a] + sa[li]
            for li in range(n_l):
                qh[i_a, li] = sh[li]
    _choose(qa, qh, th, r_a, r_h, c_a, cw_h, ca_h, m_of, a_src0, a_src1, a_t, ix, iv0, nya, nyh, tie,
            va_out, vh_out, pol_a, pol_h)


@njit(cache=True, nogil=True)
def _backup_soft(t0, t1, va_next, vh_next, r_a, r_h, c_a, cw_h, ca_h, ew_h, ea_h,
                 lx_j, lx_t, lv_j, lv_t, m_of, n_m, vblock,
                 a_src0, a_src1, a_t, h_src0, h_src1, h_t, run_n, run_a0, run_len, run_s0, run_s1,
                 beta, tie, va_out, vh_out, pol_a, pol_h):
    """One DP step of the tasks t0 <= task < t1, Boltzmann follower; value arrays (nx, nyA, nyH, nv),
    C order. A task is one x_rel node with a block of ``vblock`` v_rel nodes (task = ix * n_vb +
    block); tasks are independent, so a thread can take any share of them (the result does not
    depend on the split).

    c_a (nA,): leader control rewards (index i_lat * n_acc + i_acc); the follower's control reward
    is ``cw_h[w_H] + ca_h[a_H]`` with ``ew_h = exp(beta (cw_h - max))``, ``ea_h`` likewise.
    lx_j/lx_t, lv_j/lv_t (nx, nv, n_m): cell index and fraction of x_rel+ and v_rel+ per distinct
    da; m_of (n_aa, n_ah): da index of (leader accel, follower accel). vblock: v_rel nodes per task.
    Block index li = b * (nyA * nyH) + iyA * nyH + iyH (b: v_rel node within the block):
    a_src0/a_src1/a_t (n_wa, vblock * nyA * nyH) give the source block indices and fraction of the
    d_A interpolation, h_src0/h_src1/h_t (n_wh, ...) those of d_H; run_n .. run_s1 the runs of
    :func:`hgtp_sumo.strategic.solve.d_runs` of the d_A cells (for the contiguous d_A step). Outputs va_out, vh_out, pol_a,
    pol_h (int16: leader action, follower's most likely action).
    """
    nv = va_next.shape[3]
    n_vb = (nv + vblock - 1) // vblock
    for task in range(t0, t1):
        _task_soft(task, n_vb, vblock, va_next, vh_next, r_a, r_h, c_a, cw_h, ca_h, ew_h, ea_h,
                   lx_j, lx_t, lv_j, lv_t, m_of, n_m, a_src0, a_src1, a_t, h_src0, h_src1, h_t,
                   run_n, run_a0, run_len, run_s0, run_s1, beta, tie, va_out, vh_out, pol_a, pol_h)


@njit(cache=True, nogil=True)
def _backup_det(t0, t1, va_next, vh_next, r_a, r_h, c_a, cw_h, ca_h,
                lx_j, lx_t, lv_j, lv_t, m_of, n_m, vblock,
                a_src0, a_src1, a_t, h_src0, h_src1, h_t, run_n, run_a0, run_len, run_s0, run_s1,
                tie, va_out, vh_out, pol_a, pol_h):
    """As :func:`_backup_soft` (tasks t0 <= task < t1) for the deterministic follower (beta = inf)."""
    nv = va_next.shape[3]
    n_vb = (nv + vblock - 1) // vblock
    for task in range(t0, t1):
        _task_det(task, n_vb, vblock, va_next, vh_next, r_a, r_h, c_a, cw_h, ca_h,
                  lx_j, lx_t, lv_j, lv_t, m_of, n_m, a_src0, a_src1, a_t, h_src0, h_src1, h_t,
                  run_n, run_a0, run_len, run_s0, run_s1, tie, va_out, vh_out, pol_a, pol_h)


# ---------------------------------------------------------------------------------------------
# 3D specialisation (single-node d_H axis, one follower lateral rate, five follower
# accelerations): the value arrays are (nx, nyA, 1, nv) with v_rel contiguous, so a task is one
# x_rel node with its whole (d_A, v_rel) plane (block index li = iyA * nv + iv, the memory order).
# The d_A interpolation of a leader lateral rate then reads contiguous v_rel rows with weights
# shared along the row (no per-element index gathers, which LLVM does not vectorise on this CPU),
# the identity d_H stage is skipped, the leader's choice is vectorised over the plane, and the
# follower's expected value is formed only for the chosen leader action. Same formulas (and tie
# rules) as the general kernel.


@njit(cache=True, nogil=True, fastmath=_FM, error_model="numpy")
def _backup_soft3(x0, x1, va_next, vh_next, r_a, r_h, c_a, cw0, ca_h, ea_h, lx_j, lx_t, lv_j, lv_t, m_of, n_m,
                  la_j, run_n, run_a0, run_len, run_s0, run_s1, run_t, beta, tie,
                  va_out, vh_out, pol_a, pol_h):
    """One DP step of a 3D game (nyH = 1, one follower lateral rate, five follower accelerations),
    Boltzmann follower, for the x_rel nodes x0 <= ix < x1 (see above; a thread calls it for its
    share of the nodes, which are independent: the result does not depend on the split).

    As :func:`_backup_soft` with ``cw0`` the follower's lateral control reward and la_j
    (nyA, n_wa) the cell index of d_A+ per (d_A node, leader lateral rate); run_*
    (n_wa, R): for each leader lateral rate, ``run_n[wa]`` runs of consecutive d_A nodes starting at
    ``run_a0`` (``run_len`` nodes) whose two interpolation sources are the nodes ``run_s0 + i`` and
    ``run_s1 + i`` (see :func:`hgtp_sumo.strategic.solve.d_runs`); run_t (n_wa, nyA * nv): the
    fraction ``la_t`` of each plane index.
    """
    nx, nya, nyh, nv = va_next.shape
    n_l = nya * nv
    n_wa = la_j.shape[1]
    n_aa, n_ah = m_of.shape  # n_ah == 5 (the dispatcher's condition)
    n_a = n_wa * n_aa
    vaf = va_next.reshape(-1)
    vhf = vh_next.reshape(-1)
    e0, e1, e2, e3, e4 = ea_h[0], ea_h[1], ea_h[2], ea_h[3], ea_h[4]
    # scratch, allocated once per call: ua, uh, na (n_m, n_l); nh, ee, gh (n_wa, n_m, n_l);
    # qa (n_a, n_l); big, rz, scale_bits, pick (n_l,), with the plane index li = iyA * nv + iv
    ua = np.empty((n_m, n_l))
    uh = np.empty((n_m, n_l))
    na = np.empty((n_m, n_l))
    nh = np.empty((n_wa, n_m, n_l))
    ee = np.empty((n_wa, n_m, n_l))
    gh = np.empty((n_wa, n_m, n_l))
    big = np.empty(n_l)
    rz = np.empty(n_l)
    qa = np.empty((n_a, n_l))
    scale_bits = np.empty(n_l, dtype=np.int64)
    scale = scale_bits.view(np.float64)
    pick = np.empty(n_l, dtype=np.int64)
    eef = ee.reshape(-1)
    ghf = gh.reshape(-1)
    nhf = nh.reshape(-1)
    row_off = np.empty((n_a, n_ah), dtype=np.uint64)  # flat offset of row (w_A, da) of each action pair
    for i_a in range(n_a):
        wa = i_a // n_aa
        for ah in range(n_ah):
            row_off[i_a, ah] = (wa * n_m + m_of[i_a - wa * n_aa, ah]) * n_l
    for ix in range(x0, x1):
        rao = r_a[ix].reshape(-1)  # (plane index li)
        rho = r_h[ix].reshape(-1)
        vao = va_out[ix].reshape(-1)
        vho = vh_out[ix].reshape(-1)
        pao = pol_a[ix].reshape(-1)
        pho = pol_h[ix].reshape(-1)
        # step 1: V^{k+1} along (x_rel, v_rel) per distinct da (inner loop over d_A, stride nv)
        for m in range(n_m):
            for iv in range(nv):
                jx = lx_j[ix, iv, m]
                tx = lx_t[ix, iv, m]
                jv = lv_j[ix, iv, m]
                tv = lv_t[ix, iv, m]
                jx1 = min(jx + 1, nx - 1)
                dv = min(jv + 1, nv - 1) - jv
                w00 = (1.0 - tx) * (1.0 - tv)
                w01 = (1.0 - tx) * tv
                w10 = tx * (1.0 - tv)
                w11 = tx * tv
                # (unsigned indices: no negative-index wrap-around selects in this strided loop)
                o0 = np.uint64(jx * n_l + jv)
                o1 = np.uint64(jx1 * n_l + jv)
                udv = np.uint64(dv)
                uam = ua[m]
                uhm = uh[m]
                for a in range(nya):
                    st = np.uint64(a * nv)
                    k0 = o0 + st
                    k1 = o1 + st
                    uam[st + np.uint64(iv)] = (w00 * vaf[k0] + w01 * vaf[k0 + udv] + w10 * vaf[k1]
                                               + w11 * vaf[k1 + udv])
                for a in range(nya):
                    st = np.uint64(a * nv)
                    k0 = o0 + st
                    k1 = o1 + st
                    uhm[st + np.uint64(iv)] = (w00 * vhf[k0] + w01 * vhf[k0 + udv] + w10 * vhf[k1]
                                               + w11 * vhf[k1 + udv])
        for wa in range(n_wa):
            # step 2: along d_A. A run of d_A nodes with the same source shift (all but the clamped
            # edge nodes) is one contiguous stretch of the plane: no index gathers.
            # (indices cast to unsigned: numba's negative-index wrap-around would turn the contiguous
            # loads into gathers, which are not vectorised)
            tw = run_t[wa]
            for m in range(n_m):
                uam = ua[m]
                uhm = uh[m]
                nam = na[m]
                nhm = nh[wa, m]
                for r in range(run_n[wa]):
                    d0 = run_a0[wa, r] * nv
                    n = run_len[wa, r] * nv
                    b0 = run_s0[wa, r] * nv
                    b1 = run_s1[wa, r] * nv
                    for i in range(n):
                        t = tw[np.uint64(d0 + i)]
                        nam[np.uint64(d0 + i)] = (1.0 - t) * uam[np.uint64(b0 + i)] + t * uam[np.uint64(b1 + i)]
                    for i in range(n):
                        t = tw[np.uint64(d0 + i)]
                        nhm[np.uint64(d0 + i)] = (1.0 - t) * uhm[np.uint64(b0 + i)] + t * uhm[np.uint64(b1 + i)]
            # step 3: factored softmax (one follower lateral rate: ew = 1); ee holds the weights with
            # the shared maximum subtracted, na is overwritten by ee * na (the leader's weighted terms)
            nhw = nh[wa]
            eew = ee[wa]
            ghw = gh[wa]
            for li in range(n_l):
                big[li] = -np.inf
            for m in range(n_m):
                for li in range(n_l):
                    big[li] = max(big[li], nhw[m, li])
            for m in range(n_m):
                for li in range(n_l):
                    eew[m, li] = _exp_poly(beta * (nhw[m, li] - big[li]), scale_bits, li)
                for li in range(n_l):
                    eew[m, li] *= scale[li]
                for li in range(n_l):
                    na[m, li] = eew[m, li] * na[m, li]
                for li in range(n_l):
                    ghw[m, li] = eew[m, li] * (cw0 + nhw[m, li])
            for aa in range(n_aa):
                i_a = wa * n_aa + aa
                ci = c_a[i_a]
                qai = qa[i_a]
                # the five follower accelerations in one pass (one load/store of the sums)
                m0, m1, m2, m3, m4 = m_of[aa, 0], m_of[aa, 1], m_of[aa, 2], m_of[aa, 3], m_of[aa, 4]
                # (one division per pair: the reciprocal of the normaliser; z < _Z_MIN <=> rz > 1 / _Z_MIN)
                for li in range(n_l):
                    rz[li] = 1.0 / (e0 * eew[m0, li] + e1 * eew[m1, li] + e2 * eew[m2, li] + e3 * eew[m3, li]
                                    + e4 * eew[m4, li])
                for li in range(n_l):
                    qai[li] = ci + (e0 * na[m0, li] + e1 * na[m1, li] + e2 * na[m2, li] + e3 * na[m3, li]
                                    + e4 * na[m4, li]) * rz[li]
                n_small = 0
                for li in range(n_l):
                    n_small += rz[li] > _RZ_MAX
                for li in range(n_l if n_small > 0 else 0):
                    if rz[li] > _RZ_MAX:
                        # exact path with this leader action's own maximum (rare; large beta only):
                        # recompute the leader's interpolated values of this pair
                        t = run_t[wa, li]
                        a = li // nv
                        s0 = la_j[a, wa] * nv + li - a * nv
                        s1 = min(la_j[a, wa] + 1, nya - 1) * nv + li - a * nv
                        qmax = -np.inf
                        for ah in range(n_ah):
                            qmax = max(qmax, cw0 + ca_h[ah] + nhw[m_of[aa, ah], li])
                        zz = 0.0
                        s_a = 0.0
                        for ah in range(n_ah):
                            m = m_of[aa, ah]
                            p = math.exp(beta * (cw0 + ca_h[ah] + nhw[m, li] - qmax))
                            zz += p
                            s_a += p * ((1.0 - t) * ua[m, s0] + t * ua[m, s1])
                        qai[li] = ci + s_a / zz
        # step 4: the leader's choice (first action within tie of the best), vectorised over the plane
        for li in range(n_l):
            big[li] = -np.inf
        for i_a in range(n_a):
            for li in range(n_l):
                big[li] = max(big[li], qa[i_a, li])
        for li in range(n_l):
            pick[li] = -1
        for i_a in range(n_a):
            for li in range(n_l):
                if pick[li] < 0 and qa[i_a, li] >= big[li] - tie:
                    pick[li] = i_a
        # step 5: the follower's expected value and most likely action under the chosen leader action
        # (flat row offsets per (leader action, follower accel) and unsigned indices: no integer
        # divisions or wrap-around selects in this scalar loop)
        for li in range(n_l):
            i_a = pick[li]
            uli = np.uint64(li)
            z = 0.0
            s_h = 0.0
            qmax = -np.inf
            for ah in range(n_ah):
                o = row_off[i_a, ah] + uli
                z += ea_h[ah] * eef[o]
                s_h += ea_h[ah] * (ghf[o] + ca_h[ah] * eef[o])
                qmax = max(qmax, cw0 + ca_h[ah] + nhf[o])
            if 1.0 / z > _RZ_MAX:
                z = 0.0
                s_h = 0.0
                for ah in range(n_ah):
                    q = cw0 + ca_h[ah] + nhf[row_off[i_a, ah] + uli]
                    p = math.exp(beta * (q - qmax))
                    z += p
                    s_h += p * q
            ph = -1
            for ah in range(n_ah):
                if ph < 0 and cw0 + ca_h[ah] + nhf[row_off[i_a, ah] + uli] >= qmax - tie:
                    ph = ah
            vao[uli] = rao[uli] + qa[i_a, li]
            vho[uli] = rho[uli] + s_h / z
            pao[uli] = i_a
            pho[uli] = ph
