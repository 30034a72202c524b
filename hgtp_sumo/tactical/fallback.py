"""The safe fallback plan: keep the nearest lane and brake within comfort limits.

Used when a replan fails (solver error, non-finite values) or overruns its deadline. A closed-loop
rollout over the horizon of (``FallbackConfig``)::

    c     = centre of the lane nearest to the current d
    psi*  = -clip(k_lat (d - c), -psi_max, psi_max)
    delta = clip(atan(L k_psi (psi* - psi) / max(v, 1)), -delta_max, delta_max)
    a     = -decel (while v > v_min, else the drag-cancelling alpha v^2)
"""

from __future__ import annotations

import math

import numpy as np

from ..config.tactical import FallbackConfig
from ..dynamics import D, HEADING, SPEED, VehicleModel, step


def fallback_plan(model: VehicleModel, x0: np.ndarray, horizon_steps: int, dt_s: float,
                  lane_centers_m: np.ndarray, cfg: FallbackConfig, curvature=None,
                  steer_max_rad: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(controls (M, 2), states (M+1, nx))`` of the fallback from ``x0`` (nx,); ``lane_centers_m``
    are the lanes at the car's ``s``, ``curvature`` the road's (``dynamics.step``; None: straight);
    ``steer_max_rad`` the steering bound (None: the model's)."""
    x = np.asarray(x0, dtype=np.float64).copy()
    lanes = np.asarray(lane_centers_m, dtype=np.float64)
    if not np.all(np.isfinite(x)):
        raise ValueError("x0: the fallback needs a finite state")
    c = float(lanes[int(np.argmin(np.abs(lanes - x[D])))])
    steer_max = model.steer_max_rad if steer_max_rad is None else float(steer_max_rad)
    U = np.empty((horizon_steps, 2))
    X = np.empty((horizon_steps + 1, x.shape[0]))
    X[0] = x
    for k in range(horizon_steps):
        psi_ref = -float(np.clip(cfg.lateral_gain_rad_per_m * (x[D] - c), -cfg.max_heading_rad, cfg.max_heading_rad))
        v = max(float(x[SPEED]), 1.0)
        delta = math.atan(model.wheelbase_m * cfg.heading_gain_per_s * (psi_ref - x[HEADING]) / v)
        delta = float(np.clip(delta, -steer_max, steer_max))
        if x[SPEED] > cfg.min_speed_mps:
            # do not brake below the minimum speed within this step
            a = -min(cfg.decel_mps2, (x[SPEED] - cfg.min_speed_mps) / dt_s + model.drag_per_m * x[SPEED] ** 2)
        else:
            a = model.drag_per_m * x[SPEED] ** 2
        a = float(np.clip(a, model.accel_min_mps2, model.accel_max_mps2))
        U[k] = (delta, a)
        x = step(model, x, U[k], dt_s, curvature)
        X[k + 1] = x
    return U, X
