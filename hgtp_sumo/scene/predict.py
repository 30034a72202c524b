"""Predictions of the scene's other cars over the planning horizon (numba kernels).

States ``[s, d, heading, speed]`` (road frame, SI) at ``t_k = k dt``, k = 0..M. Each prediction is
fixed for one replan: it does not depend on the plans being optimised (so it carries no gradient
in the tactical problem).

*Constant velocity* (the default)::

    s_k = s_0 + k dt v cos(psi),  d_k = d_0 + k dt v sin(psi),  psi_k = psi,  v_k = v

*IDM car-following* (Treiber, Hennecke, Helbing 2000): each predicted car keeps its lane
(``d_k = d_0``, ``psi_k = 0``) and follows the nearest car ahead whose centre is within
``half_lane_m`` laterally (among all cars of the call, the *context* cars -- the planning car and
its partner -- moving at constant velocity), with the bumper gap
``gap = s_lead - s - (L + L_lead) / 2``::

    a = a_max [1 - (v / v0)^delta - (s* / gap)^2],  s* = s0 + max(0, v T + v (v - v_lead) / (2 sqrt(a_max b)))

clipped to ``[-max_decel, a_max]``; then ``v_{k+1} = max(v_k + a dt, 0)`` and
``s_{k+1} = s_k + dt (v_k + v_{k+1}) / 2``. ``v0 <= 0`` in the desired speeds means "the car's
current speed". All cars are advanced from the step-k states (a Jacobi sweep), so the result does
not depend on the cars' order.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: Packed IDM parameters: a_max, b, T, s0, delta, max_decel (see module docstring).
IDM_A, IDM_B, IDM_T, IDM_S0, IDM_DELTA, IDM_MAXDEC = range(6)


@njit(cache=True)
def _constant_velocity(x0, M, dt, out):
    """Fill ``out`` (n, M+1, 4) from states ``x0`` (n, 4) (module docstring)."""
    for i in range(x0.shape[0]):
        s, d, psi, v = x0[i, 0], x0[i, 1], x0[i, 2], x0[i, 3]
        vs = v * math.cos(psi)
        vd = v * math.sin(psi)
        for k in range(M + 1):
            out[i, k, 0] = s + k * dt * vs
            out[i, k, 1] = d + k * dt * vd
            out[i, k, 2] = psi
            out[i, k, 3] = v


@njit(cache=True)
def _idm(x0, lengths, v0, n_pred, M, dt, idm, half_lane_m, out):
    """IDM predictions (module docstring): the first ``n_pred`` rows of ``x0`` (n, 4) are
    predicted by IDM, the remaining rows (the context cars) at constant velocity; all n rows
    are written into ``out`` (n, M+1, 4). ``lengths`` (n,) [m], ``v0`` (n,) desired speeds [m/s]
    (<= 0: the current speed), ``idm`` (6,) packed parameters."""
    n = x0.shape[0]
    a_max, b, T, s0, delta, max_dec = idm[IDM_A], idm[IDM_B], idm[IDM_T], idm[IDM_S0], idm[IDM_DELTA], idm[IDM_MAXDEC]
    root = 2.0 * math.sqrt(a_max * b)
    for i in range(n):
        out[i, 0, 0] = x0[i, 0]
        out[i, 0, 1] = x0[i, 1]
        out[i, 0, 2] = x0[i, 2] if i >= n_pred else 0.0
        out[i, 0, 3] = x0[i, 3]
    acc = np.zeros(n)
    for k in range(M):
        for i in range(n_pred):
            s = out[i, k, 0]
            d = out[i, k, 1]
            v = out[i, k, 3]
            best = math.inf
            v_lead = 0.0
            for j in range(n):
                if j == i:
                    continue
                ds = out[j, k, 0] - s
                if ds > 0.0 and abs(out[j, k, 1] - d) < half_lane_m:
                    gap = ds - 0.5 * (lengths[i] + lengths[j])
                    if gap < best:
                        best = gap
                        v_lead = out[j, k, 3]
            vd = v0[i] if v0[i] > 0.0 else x0[i, 3]
            free = (v / vd) ** delta if vd > 0.0 else 0.0
            a = a_max * (1.0 - free)
            if best < math.inf:
                s_star = s0 + max(0.0, v * T + v * (v - v_lead) / root)
                g = max(best, 0.1)
                a -= a_max * (s_star / g) ** 2
            acc[i] = min(max(a, -max_dec), a_max)
        for i in range(n):
            if i < n_pred:
                v = out[i, k, 3]
                v1 = max(v + acc[i] * dt, 0.0)
                out[i, k + 1, 0] = out[i, k, 0] + 0.5 * dt * (v + v1)
                out[i, k + 1, 1] = out[i, k, 1]
                out[i, k + 1, 2] = 0.0
                out[i, k + 1, 3] = v1
            else:
                psi = x0[i, 2]
                v = x0[i, 3]
                out[i, k + 1, 0] = out[i, k, 0] + dt * v * math.cos(psi)
                out[i, k + 1, 1] = out[i, k, 1] + dt * v * math.sin(psi)
                out[i, k + 1, 2] = psi
                out[i, k + 1, 3] = v


def pack_idm(cfg) -> np.ndarray:
    """The packed parameters (6,) of an :class:`~hgtp_sumo.config.tactical.IdmPredictionConfig`."""
    p = np.empty(6)
    p[IDM_A] = cfg.accel_mps2
    p[IDM_B] = cfg.decel_mps2
    p[IDM_T] = cfg.time_headway_s
    p[IDM_S0] = cfg.min_gap_m
    p[IDM_DELTA] = cfg.delta
    p[IDM_MAXDEC] = cfg.max_decel_mps2
    return p


def constant_velocity(x0: np.ndarray, horizon_steps: int, dt_s: float) -> np.ndarray:
    """Constant-velocity predictions (n, M+1, 4) of states ``x0`` (n, 4)."""
    x0 = np.ascontiguousarray(np.atleast_2d(x0), dtype=np.float64)
    if x0.ndim != 2 or x0.shape[1] < 4:
        raise ValueError(f"x0: expected shape (n, 4), got {x0.shape}")
    out = np.empty((x0.shape[0], int(horizon_steps) + 1, 4))
    _constant_velocity(x0, int(horizon_steps), float(dt_s), out)
    return out


def idm(x0: np.ndarray, lengths_m: np.ndarray, horizon_steps: int, dt_s: float, cfg, half_lane_m: float,
        context: np.ndarray | None = None, context_lengths_m: np.ndarray | None = None) -> np.ndarray:
    """IDM predictions (n, M+1, 4) of states ``x0`` (n, 4) with lengths (n,) [m], following each
    other and the ``context`` cars (c, 4) (constant velocity; e.g. the planning car and its
    partner), with an :class:`~hgtp_sumo.config.tactical.IdmPredictionConfig` ``cfg``."""
    x0 = np.ascontiguousarray(np.atleast_2d(x0), dtype=np.float64)
    n = x0.shape[0]
    L = np.asarray(lengths_m, dtype=np.float64).reshape(-1)
    if x0.shape[1] < 4 or L.shape != (n,):
        raise ValueError(f"x0, lengths_m: expected shapes (n, 4), (n,), got {x0.shape}, {L.shape}")
    if context is None or len(context) == 0:
        ctx = np.zeros((0, 4))
        ctx_L = np.zeros(0)
    else:
        ctx = np.ascontiguousarray(np.atleast_2d(context)[:, :4], dtype=np.float64)
        ctx_L = np.asarray(context_lengths_m, dtype=np.float64).reshape(-1)
    allx = np.ascontiguousarray(np.vstack([x0[:, :4], ctx]))
    allL = np.concatenate([L, ctx_L])
    v0 = np.full(allx.shape[0], -1.0 if cfg.desired_speed_mps is None else float(cfg.desired_speed_mps))
    out = np.empty((allx.shape[0], int(horizon_steps) + 1, 4))
    _idm(allx, allL, v0, n, int(horizon_steps), float(dt_s), pack_idm(cfg), float(half_lane_m), out)
    return out[:n]
