"""Initial plans for the tactical solvers (multi-start and warm start).

Names (``config.tactical.InitName``), each a plan (M, 2) of ``[steer_rad, accel_mps2]``:

- ``shifted``: the previous plan advanced by ``shift`` steps, its last control repeated (the
  receding-horizon warm start; the authors' ``prev_opt``); ``keep_speed`` when there is none.
- ``straight``: no steering, no acceleration.
- ``left`` / ``right``: full steering to the left (+) / right (-), no acceleration (the authors'
  ``lsr`` set with ``straight``).
- ``keep_speed``, ``keep_speed_left``, ``keep_speed_right``: the same steering with the
  acceleration that cancels the drag at the current speed (``a = alpha v^2``).
"""

from __future__ import annotations

import numpy as np

from ..dynamics import ACCEL, SPEED, STEER, VehicleModel


def shift_plan(U: np.ndarray, shift: int = 1) -> np.ndarray:
    """``U`` (M, 2) advanced by ``shift`` >= 0 steps, padded with its last row."""
    U = np.asarray(U, dtype=np.float64)
    if shift <= 0:
        return U.copy()
    M = U.shape[0]
    out = np.empty_like(U)
    n = max(M - shift, 0)
    out[:n] = U[shift:]
    out[n:] = U[-1]
    return out


def initial_plan(name: str, model: VehicleModel, horizon_steps: int, x0: np.ndarray,
                 previous: np.ndarray | None = None, shift: int = 1) -> np.ndarray:
    """The initial plan ``name`` (module docstring), shape (M, 2), inside the control bounds."""
    M = horizon_steps
    if name == "shifted":
        if previous is not None and np.asarray(previous).shape == (M, 2) and np.all(np.isfinite(previous)):
            U = shift_plan(previous, shift)
            return np.clip(U, model.control_lo, model.control_hi)
        name = "keep_speed"
    U = np.zeros((M, 2))
    keep = model.drag_per_m * float(x0[SPEED]) ** 2
    if name in ("left", "keep_speed_left"):
        U[:, STEER] = model.steer_max_rad
    elif name in ("right", "keep_speed_right"):
        U[:, STEER] = -model.steer_max_rad
    elif name not in ("straight", "keep_speed"):
        raise ValueError(f"init: unknown initialisation {name!r}")
    if name.startswith("keep_speed"):
        U[:, ACCEL] = min(keep, model.accel_max_mps2)
    return U
