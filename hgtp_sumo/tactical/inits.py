"""Initial plans for the tactical solvers (multi-start and warm start).

Names (``config.tactical.InitName``), each a plan (M, 2) of ``[steer_rad, accel_mps2]``:

- ``shifted``: the previous plan advanced by ``shift`` steps, its last control repeated (the
  receding-horizon warm start); ``keep_speed`` when there is none.
- ``straight``: no steering, no acceleration.
- ``left`` / ``right``: full steering to the left (+) / right (-), no acceleration.
- ``keep_speed``, ``keep_speed_left``, ``keep_speed_right``: the same steering with the
  acceleration that cancels the drag at the current speed (``a = alpha v^2``).

The authors' ``INIT_PLAN_SCHEME`` options (``personalDriving/optimizer.py``,
``NestedMaximizer.get_init_plan_*_fn_*``), as they are coded -- their ``Trajectory.move`` does
not advance the stored plan, so "previous" means the previous optimum *as planned*, not shifted:

- ``prev_opt``: the previous plan's first M-1 controls followed by the zero control
  (``plan[:-1] + [default_control]``); all zeros before the first plan (their plans start at 0).
- ``previous``: the previous plan unchanged (all zeros before the first plan): the warm start
  of their ``SimpleOptimizerCar`` (scipy started from the current plan values).
- ``maintain_speed_prev_steer``: the steering of ``prev_opt`` with the drag-cancelling
  acceleration ``alpha v^2`` at the current speed on every step.
- ``max_speed_prev_steer``: the steering of ``prev_opt`` with the maximum acceleration.
- schemes of several plans (:data:`SCHEMES`, expanded by :func:`expand_inits`): ``lsr`` =
  ``right, straight, left`` (their order: ``CAR_CONTROL_BOUNDS[0][0]`` = full right first) and
  ``maintain_speed_lsr`` = ``keep_speed_right, keep_speed, keep_speed_left``.
"""

from __future__ import annotations

import numpy as np

from ..dynamics import ACCEL, SPEED, STEER, VehicleModel

#: Names that stand for several initial plans, solved one after the other (the authors'
#: ``INIT_PLAN_SCHEME_TO_NUM_OPTS_R`` = 3 for both).
SCHEMES: dict[str, tuple[str, ...]] = {
    "lsr": ("right", "straight", "left"),
    "maintain_speed_lsr": ("keep_speed_right", "keep_speed", "keep_speed_left"),
}


def expand_inits(names) -> tuple[str, ...]:
    """``names`` with every scheme of :data:`SCHEMES` replaced by its plans, duplicates dropped
    (first occurrence kept, order kept)."""
    out: list[str] = []
    for n in names:
        for m in SCHEMES.get(n, (n,)):
            if m not in out:
                out.append(m)
    return tuple(out)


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


def _previous_or_zeros(previous: np.ndarray | None, M: int) -> np.ndarray:
    if previous is not None and np.asarray(previous).shape == (M, 2) and np.isfinite(previous).all():
        return np.array(previous, dtype=np.float64)
    return np.zeros((M, 2))


def initial_plan(name: str, model: VehicleModel, horizon_steps: int, x0: np.ndarray,
                 previous: np.ndarray | None = None, shift: int = 1) -> np.ndarray:
    """The initial plan ``name`` (module docstring), shape (M, 2), inside the control bounds."""
    M = horizon_steps
    keep = min(model.drag_per_m * float(x0[SPEED]) ** 2, model.accel_max_mps2)
    if name == "shifted":
        if previous is not None and np.asarray(previous).shape == (M, 2) and np.isfinite(previous).all():
            U = shift_plan(previous, shift)
            return U.clip(model.control_lo, model.control_hi)
        name = "keep_speed"
    if name in ("prev_opt", "previous", "maintain_speed_prev_steer", "max_speed_prev_steer"):
        U = _previous_or_zeros(previous, M)
        if name != "previous":
            U[-1] = 0.0  # their default_control
        if name == "maintain_speed_prev_steer":
            U[:, ACCEL] = keep
        elif name == "max_speed_prev_steer":
            U[:, ACCEL] = model.accel_max_mps2
        return np.clip(U, model.control_lo, model.control_hi)
    U = np.zeros((M, 2))
    if name in ("left", "keep_speed_left"):
        U[:, STEER] = model.steer_max_rad
    elif name in ("right", "keep_speed_right"):
        U[:, STEER] = -model.steer_max_rad
    elif name not in ("straight", "keep_speed"):
        raise ValueError(f"init: unknown initialisation {name!r}")
    if name.startswith("keep_speed"):
        U[:, ACCEL] = keep
    return U
