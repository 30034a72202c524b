"""A box-constrained (projected) L-BFGS best response compiled whole in numba.

Minimises ``F(z) = -R_who(U)`` over the plan of car ``who`` in *scaled* variables
``z = U / scale`` (``scale = [steer_max, accel_max]`` per step, so both controls are O(1) and the
problem is well conditioned), subject to ``lo/scale <= z <= hi/scale``.

Iteration (a projected quasi-Newton method in the spirit of L-BFGS-B, Byrd et al. 1995, without
its Cauchy-point subproblem):

1. stop when the projected gradient ``|P(z - g) - z|_inf <= gtol``;
2. the free set excludes variables at a bound whose gradient pushes outward;
3. direction ``p = -H g`` on the free set from the two-loop recursion over the last ``mem``
   pairs ``(s, y)`` (kept only when ``s.y > 1e-12``), initial ``H0 = (s.y / y.y) I``; steepest
   descent if ``p`` is not a descent direction;
4. safeguarded backtracking (quadratic interpolation, each trial in [0.1, 0.5] of the last; at
   most 30 trials) along the projected path ``P(z + t p)`` until the Armijo condition
   ``F(z_t) <= F(z) + 1e-4 g.(z_t - z)`` holds; first trial ``t = 1`` except on the first
   iteration, where ``|t p|_inf <= 0.25`` (a quarter of the steering range);
5. stop when the relative decrease ``(F - F_new) <= ftol max(|F|, |F_new|, 1)``; a failed line
   search clears the memory and retries along the gradient, a failure along the gradient stops.

Optionally (``J.size > 0``, leader only) the other car's plan follows the first-order response
``U_F = U_F^ref + J (U_L - U_L^ref)`` and the gradient carries the influence term ``J^T dR/dU_F``
(:mod:`hgtp_sumo.tactical.solve`).

The terminal arrays ``tv`` are one table or a packed mixture (:mod:`hgtp_sumo.tactical.terms`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .problem import _objective_ws, _work


@njit(cache=True)
def _eval(who, z, scale, x0L, x0F, U_other, resp, dyn, car, tv, scene, B, g_out, first):
    """F(z) = -R and dF/dz into g_out (n,). ``B = (UL, UF, gUL, gUF, work)`` are scratch
    buffers; after the ``first`` call the other car's rollout in ``work`` is reused (its plan is
    fixed) unless it follows the response model ``resp = (J, UL_ref, UF_ref)``. ``dyn``, ``car``,
    ``tv``, ``scene``: the bundles of :func:`hgtp_sumo.tactical.problem._objective_ws`."""
    UL, UF, gUL, gUF, work = B
    J, UL_ref, UF_ref = resp
    M = UL.shape[0]
    n = 2 * M
    if who == 0:
        for k in range(M):
            UL[k, 0] = z[2 * k] * scale[0]
            UL[k, 1] = z[2 * k + 1] * scale[1]
        if J.shape[0] > 0:
            for i in range(n):
                acc = UF_ref[i // 2, i % 2]
                for j in range(n):
                    acc += J[i, j] * (UL[j // 2, j % 2] - UL_ref[j // 2, j % 2])
                UF[i // 2, i % 2] = acc
        else:
            for k in range(M):
                UF[k, 0] = U_other[k, 0]
                UF[k, 1] = U_other[k, 1]
    else:
        for k in range(M):
            UF[k, 0] = z[2 * k] * scale[0]
            UF[k, 1] = z[2 * k + 1] * scale[1]
            UL[k, 0] = U_other[k, 0]
            UL[k, 1] = U_other[k, 1]
    fixed = (not first) and J.shape[0] == 0
    r = _objective_ws(who, x0L, UL, x0F, UF, dyn, car, tv, scene, work, gUL, gUF, True, fixed)
    gs = gUL if who == 0 else gUF
    for k in range(M):
        g_out[2 * k] = -gs[k, 0] * scale[0]
        g_out[2 * k + 1] = -gs[k, 1] * scale[1]
    if who == 0 and J.shape[0] > 0:
        for j in range(n):
            acc = 0.0
            for i in range(n):
                acc += J[i, j] * gUF[i // 2, i % 2]
            g_out[j] -= acc * scale[j % 2]
    return -r


@njit(cache=True)
def _project(z, zlo, zhi, out):
    for i in range(z.shape[0]):
        v = z[i]
        if v < zlo[i]:
            v = zlo[i]
        elif v > zhi[i]:
            v = zhi[i]
        out[i] = v


@njit(cache=True)
def _best_response(who, x0L, x0F, U_init, U_other, resp, dyn, car, tv, scene, bounds, opts, U_out, info):
    """Best response of car ``who`` (0 leader, 1 follower) to ``U_other`` (M, 2) from ``U_init``
    (M, 2); the plan into U_out (M, 2).

    ``resp = (J, UL_ref, UF_ref)`` (J empty: none) the follower's response model; ``dyn``,
    ``car``, ``tv``, ``scene`` the bundles of :func:`~hgtp_sumo.tactical.problem._objective_ws`;
    ``bounds = (lo, hi, accel_ceiling, steer_lo, steer_hi)``: (2,) control bounds, (M,) a per-step
    upper bound of the acceleration under ``hi`` (inf: none; at least ``lo``) and (M,) a per-step
    steering window inside ``lo``/``hi`` (-inf/inf: none; ``steer_lo <= steer_hi``); ``opts = (max_iter, mem, ftol, gtol)``. ``info``
    (4,) receives [reward, iterations, evaluations, converged (1/0)]. Returns the reward.
    """
    lo, hi, ceil, slo, shi = bounds
    max_iter, mem, ftol, gtol = opts
    M = U_init.shape[0]
    n = 2 * M
    nx = x0L.shape[0]
    B = (np.empty((M, 2)), np.empty((M, 2)), np.empty((M, 2)), np.empty((M, 2)), _work(M, nx))
    scale = np.empty(2)
    scale[0] = max(abs(lo[0]), abs(hi[0]))
    scale[1] = max(abs(lo[1]), abs(hi[1]))
    zlo = np.empty(n)
    zhi = np.empty(n)
    z = np.empty(n)
    for k in range(M):
        for j in range(2):
            zlo[2 * k + j] = lo[j] / scale[j]
            zhi[2 * k + j] = hi[j] / scale[j]
            z[2 * k + j] = U_init[k, j] / scale[j]
        if ceil[k] < hi[1]:
            zhi[2 * k + 1] = ceil[k] / scale[1]
        if slo[k] > lo[0]:
            zlo[2 * k] = slo[k] / scale[0]
        if shi[k] < hi[0]:
            zhi[2 * k] = shi[k] / scale[0]
    _project(z, zlo, zhi, z)
    g = np.empty(n)
    f = _eval(who, z, scale, x0L, x0F, U_other, resp, dyn, car, tv, scene, B, g, True)
    n_eval = 1
    S = np.zeros((mem, n))
    Y = np.zeros((mem, n))
    rho = np.zeros(mem)
    alpha = np.zeros(mem)
    n_pairs = 0
    head = 0
    p = np.empty(n)
    q = np.empty(n)
    zt = np.empty(n)
    gt = np.empty(n)
    free = np.empty(n, dtype=np.bool_)
    converged = False
    it = 0
    gamma = 1.0
    while it < max_iter and np.isfinite(f):
        # 1. projected-gradient test
        pg = 0.0
        for i in range(n):
            v = z[i] - g[i]
            if v < zlo[i]:
                v = zlo[i]
            elif v > zhi[i]:
                v = zhi[i]
            pg = max(pg, abs(v - z[i]))
        if pg <= gtol:
            converged = True
            break
        # 2. free set
        for i in range(n):
            at_lo = z[i] <= zlo[i] + 1e-12 and g[i] > 0.0
            at_hi = z[i] >= zhi[i] - 1e-12 and g[i] < 0.0
            free[i] = not (at_lo or at_hi)
        # 3. two-loop recursion on the free set
        for i in range(n):
            q[i] = g[i] if free[i] else 0.0
        for c in range(n_pairs):
            j = (head - 1 - c) % mem
            a = 0.0
            for i in range(n):
                if free[i]:
                    a += S[j, i] * q[i]
            a *= rho[j]
            alpha[j] = a
            for i in range(n):
                if free[i]:
                    q[i] -= a * Y[j, i]
        for i in range(n):
            q[i] *= gamma
        for c in range(n_pairs - 1, -1, -1):
            j = (head - 1 - c) % mem
            b = 0.0
            for i in range(n):
                if free[i]:
                    b += Y[j, i] * q[i]
            b *= rho[j]
            for i in range(n):
                if free[i]:
                    q[i] += S[j, i] * (alpha[j] - b)
        gd = 0.0
        for i in range(n):
            p[i] = -q[i] if free[i] else 0.0
            gd += p[i] * g[i]
        if not gd < 0.0:
            gd = 0.0
            for i in range(n):
                p[i] = -g[i] if free[i] else 0.0
                gd += p[i] * g[i]
            if not gd < 0.0:
                converged = True
                break
        # 4. projected backtracking line search
        t = 1.0
        if n_pairs == 0:
            pmax = 0.0
            for i in range(n):
                pmax = max(pmax, abs(p[i]))
            if pmax > 0.25:
                t = 0.25 / pmax
        accepted = False
        ft = f
        for _ in range(30):
            for i in range(n):
                zt[i] = z[i] + t * p[i]
            _project(zt, zlo, zhi, zt)
            dec = 0.0
            for i in range(n):
                dec += g[i] * (zt[i] - z[i])
            ft = _eval(who, zt, scale, x0L, x0F, U_other, resp, dyn, car, tv, scene, B, gt, False)
            n_eval += 1
            if np.isfinite(ft) and ft <= f + 1e-4 * dec:
                accepted = True
                break
            if np.isfinite(ft) and dec < 0.0:
                # minimiser of the quadratic through F(0), F'(0) ~ dec / t and F(t), kept in
                # [0.1 t, 0.5 t] (safeguarded backtracking, Nocedal & Wright 3.5)
                tq = -dec * t / (2.0 * (ft - f - dec))
                t = min(max(tq, 0.1 * t), 0.5 * t)
            else:
                t *= 0.1
        it += 1
        if not accepted:
            if n_pairs > 0:
                # the quasi-Newton model misled the search: forget it, retry steepest descent
                n_pairs = 0
                gamma = 1.0
                continue
            break  # no progress even along the gradient (round-off level); keep z
        # 5. curvature pair and the relative-decrease test
        sy = 0.0
        yy = 0.0
        for i in range(n):
            sy += (zt[i] - z[i]) * (gt[i] - g[i])
            yy += (gt[i] - g[i]) * (gt[i] - g[i])
        if sy > 1e-12:  # store only pairs with positive curvature (keeps H positive definite)
            for i in range(n):
                S[head, i] = zt[i] - z[i]
                Y[head, i] = gt[i] - g[i]
            rho[head] = 1.0 / sy
            gamma = sy / yy
            head = (head + 1) % mem
            if n_pairs < mem:
                n_pairs += 1
        df = f - ft
        for i in range(n):
            z[i] = zt[i]
            g[i] = gt[i]
        f_old = f
        f = ft
        if df <= ftol * max(abs(f_old), abs(f), 1.0):
            converged = True
            break
    for k in range(M):
        U_out[k, 0] = z[2 * k] * scale[0]
        U_out[k, 1] = z[2 * k + 1] * scale[1]
    info[0] = -f
    info[1] = it
    info[2] = n_eval
    info[3] = 1.0 if converged else 0.0
    return -f


@njit(cache=True)
def _response_jacobian(x0L, x0F, UL, UF, dyn, car, tv, scene, bounds, h, J):
    """``J = dU_F*/dU_L`` (2M, 2M) into ``J`` at a follower optimum UF (see ``solve``): central
    differences (step h) of the follower's analytic gradient form d2R_F/dU_F2 and d2R_F/dU_F dU_L;
    controls at a bound are held fixed (zero rows); the reduced system is solved by least squares
    (robust to a singular Hessian). Bundles as in :func:`_best_response` (``car``, ``tv``: the
    follower's)."""
    lo, hi = bounds
    M = UL.shape[0]
    n = 2 * M
    nx = x0L.shape[0]
    gUL = np.empty((M, 2))
    gUF = np.empty((M, 2))
    work = _work(M, nx)
    ULp = UL.copy()
    UFp = UF.copy()
    HFF = np.empty((n, n))
    HFL = np.empty((n, n))
    gp = np.empty(n)
    for j in range(n):
        k = j // 2
        c = j % 2
        for which in range(2):
            for sgn in range(2):
                step = h if sgn == 0 else -h
                if which == 0:
                    UFp[k, c] = UF[k, c] + step
                else:
                    ULp[k, c] = UL[k, c] + step
                _objective_ws(1, x0L, ULp, x0F, UFp, dyn, car, tv, scene, work, gUL, gUF, True, False)
                if sgn == 0:
                    for i in range(n):
                        gp[i] = gUF[i // 2, i % 2]
                else:
                    H = HFF if which == 0 else HFL
                    for i in range(n):
                        H[i, j] = (gp[i] - gUF[i // 2, i % 2]) / (2.0 * h)
            UFp[k, c] = UF[k, c]
            ULp[k, c] = UL[k, c]
    free = np.empty(n, dtype=np.bool_)
    nf = 0
    for i in range(n):
        k = i // 2
        c = i % 2
        tol = 1e-9 * max(1.0, abs(lo[c]), abs(hi[c]))
        free[i] = UF[k, c] > lo[c] + tol and UF[k, c] < hi[c] - tol
        if free[i]:
            nf += 1
    J[:, :] = 0.0
    if nf == 0:
        return
    idx = np.empty(nf, dtype=np.int64)
    m = 0
    for i in range(n):
        if free[i]:
            idx[m] = i
            m += 1
    A = np.empty((nf, nf))
    B = np.empty((nf, n))
    for a in range(nf):
        for b in range(nf):
            A[a, b] = 0.5 * (HFF[idx[a], idx[b]] + HFF[idx[b], idx[a]])
        for b in range(n):
            B[a, b] = HFL[idx[a], b]
    X = np.linalg.lstsq(A, B)[0]
    for a in range(nf):
        for b in range(n):
            J[idx[a], b] = -X[a, b]
