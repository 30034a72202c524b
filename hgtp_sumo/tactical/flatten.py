"""The one place where plans meet scipy's flat vectors.

A plan is a time-major control array ``U`` of shape (M, 2) (``[steer_rad, accel_mps2]`` per step);
scipy optimises a vector ``z`` of shape (2M,) with ``z[2k + j] = U[k, j]`` (C order), and box
bounds in the same order. The response Jacobian of the influence term uses the same order. (The
numba L-BFGS of :mod:`hgtp_sumo.tactical.lbfgs` never leaves compiled code; its internal vector is
this layout divided by the control scales.)
"""

from __future__ import annotations

import numpy as np


def to_vector(U: np.ndarray) -> np.ndarray:
    """Plan (M, 2) -> flat vector (2M,) (a copy)."""
    return np.array(U, dtype=np.float64).reshape(-1)


def to_plan(z: np.ndarray, horizon_steps: int) -> np.ndarray:
    """Flat vector (2M,) -> plan (M, 2) (a view when possible)."""
    return np.ascontiguousarray(z, dtype=np.float64).reshape(horizon_steps, 2)


def box_bounds(horizon_steps: int, lo: np.ndarray, hi: np.ndarray, accel_ceiling: np.ndarray | None = None,
               steer_window: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """Bounds (2M, 2) ``[[lo, hi], ...]`` of the flat vector from per-control bounds lo, hi (2,);
    ``accel_ceiling`` (M,): a per-step upper bound of the acceleration under ``hi`` (inf: none);
    ``steer_window`` ``(lo (M,), hi (M,))``: a per-step steering window inside lo, hi (-inf/inf: none)."""
    lo_v = np.tile(np.asarray(lo, dtype=np.float64), horizon_steps)
    hi_v = np.tile(np.asarray(hi, dtype=np.float64), horizon_steps)
    if accel_ceiling is not None:
        hi_v[1::2] = np.minimum(hi_v[1::2], accel_ceiling)
    if steer_window is not None:
        lo_v[0::2] = np.maximum(lo_v[0::2], steer_window[0])
        hi_v[0::2] = np.minimum(hi_v[0::2], steer_window[1])
    return np.column_stack([lo_v, hi_v])
