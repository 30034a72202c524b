"""Vehicle dynamics for every planner, human model and prediction: two bicycle models in numba.

Notation (road frame, SI): ``s`` along the road [m], ``d`` lateral, + left [m], ``psi`` heading
from the road direction, CCW [rad], ``v`` speed [m/s]; controls ``delta`` steering angle [rad] and
``a`` acceleration command [m/s^2].

**Kinematic bicycle with drag** (the model of the authors' code; state ``[s, d, psi, v]``)::

    s'   = v cos(psi)
    d'   = v sin(psi)
    psi' = v tan(delta) / L
    v'   = a - alpha v^2

with wheelbase ``L`` (3 m) and quadratic drag ``alpha`` (5.88e-4 1/m, the authors' 0.016745 per
vis unit divided by 28.46 m per unit).

**Dynamic single-track bicycle with linear tyres** (the model the paper names; state
``[s, d, psi, v, v_y, r]`` with ``v`` the longitudinal and ``v_y`` the lateral body velocity,
``r`` the yaw rate)::

    s'   = v cos(psi) - v_y sin(psi)
    d'   = v sin(psi) + v_y cos(psi)
    psi' = r
    v'   = a - alpha v^2 + r v_y
    v_y' = (F_f cos(delta) + F_r) / m - r v
    r'   = (l_f F_f cos(delta) - l_r F_r) / I_z
    F_f  = C_f (delta - (v_y + l_f r) / max(v, v_min)),   F_r = C_r (l_r r - v_y) / max(v, v_min)

The first four state entries mean the same in both models (:data:`hgtp_sumo.types.S` ...), so
reward terms and the strategic projection read only those; :func:`lift_state` pads an observed
``[s, d, psi, v]`` with ``v_y = r = 0``.

**On a curved road** (Frenet kinematics; ``kappa(s)`` the curvature of the reference line, + to
the left, ``psi`` the heading relative to the road): the along-road rate is divided by
``1 - kappa d`` and the road's own turning is subtracted from the heading rate::

    s'   = v cos(psi) / (1 - kappa(s) d)                         (kinematic)
    s'   = (v cos(psi) - v_y sin(psi)) / (1 - kappa(s) d)        (dynamic)
    psi' = v tan(delta) / L - kappa(s) s'    /   psi' = r - kappa(s) s'

``kappa(s)`` is piecewise linear on a uniform grid (``ds``, samples ``kappa_i``; the road's
:class:`~hgtp_sumo.road.frame.ReferenceLine`), appended to the kernel parameter vector
(:func:`with_curvature`); its slope enters the Jacobians. Without the appendix (straight roads)
the kernels run the equations above with ``kappa = 0`` literally, i.e. the straight-road code,
bit for bit.

**Integration**: explicit (forward) Euler with ``substeps`` equal sub-steps per step ``dt``
(``x <- x + (dt/n) f(x, u)``, controls held constant over the step). One sub-step at 0.1 s is
what the authors used for the kinematic model; the dynamic model's tyre modes have time constants
of ~0.2 s at highway speed (faster at low speed), so it defaults to 5 sub-steps, and the tyre
slip denominators are floored at ``v_min`` to stay stable at low speed.

The step Jacobians ``A = dx_{k+1}/dx_k`` and ``B = dx_{k+1}/du_k`` are exact derivatives of this
discrete map (chained through the sub-steps), so adjoint gradients of any rollout cost are exact
up to round-off. Kernels take the model as a parameter vector (``VehicleModel.params``) so one
compiled kernel serves both models.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numba import njit

from .types import D, HEADING, S, SPEED

#: Control vector layout, shape (2,): steering angle [rad], acceleration [m/s^2].
CONTROL_FIELDS: tuple[str, ...] = ("steer_rad", "accel_mps2")
STEER, ACCEL = 0, 1
#: Extra state entries of the dynamic model: lateral body velocity [m/s], yaw rate [rad/s].
VY, YAW_RATE = 4, 5

KINEMATIC, DYNAMIC = 0, 1

# Layout of the kernel parameter vector (VehicleModel.params); a curved road appends
# [ds, n, kappa_0 .. kappa_{n-1}] (with_curvature).
_P_KIND, _P_L, _P_ALPHA, _P_M, _P_IZ, _P_LF, _P_CF, _P_CR, _P_VMIN, _P_NSUB = range(10)
_N_PARAMS = 10
_P_KDS, _P_KN = 10, 11

__all__ = [
    "ACCEL", "CONTROL_FIELDS", "D", "DYNAMIC", "HEADING", "KINEMATIC", "S", "SPEED", "STEER",
    "VY", "YAW_RATE", "RolloutJacobian", "VehicleModel", "lift_state", "rollout",
    "rollout_jacobian", "rollout_vjp", "step", "step_jacobian", "with_curvature",
]


@dataclass(frozen=True, slots=True)
class VehicleModel:
    """Parameters of one bicycle model (SI). ``kind`` selects the equations (module docstring).

    Control bounds (``steer_max_rad``, ``accel_min_mps2``, ``accel_max_mps2``) are part of the
    vehicle: planners use them as box constraints, the model itself does not clip.
    """

    kind: Literal["kinematic", "dynamic"] = "kinematic"
    wheelbase_m: float = 3.0
    drag_per_m: float = 5.884e-4
    steer_max_rad: float = 0.0867
    accel_min_mps2: float = -5.0
    accel_max_mps2: float = 2.5
    substeps: int = 1
    # dynamic model only
    mass_kg: float = 1500.0
    yaw_inertia_kgm2: float = 2500.0
    front_axle_m: float = 1.4
    cornering_front_n_per_rad: float = 80000.0
    cornering_rear_n_per_rad: float = 80000.0
    min_tyre_speed_mps: float = 5.0

    def __post_init__(self) -> None:
        if self.kind not in ("kinematic", "dynamic"):
            raise ValueError(f"kind: expected 'kinematic' or 'dynamic', got {self.kind!r}")
        for name in ("wheelbase_m", "steer_max_rad", "accel_max_mps2", "mass_kg", "yaw_inertia_kgm2",
                     "cornering_front_n_per_rad", "cornering_rear_n_per_rad", "min_tyre_speed_mps"):
            if not (getattr(self, name) > 0.0 and math.isfinite(getattr(self, name))):
                raise ValueError(f"{name}: expected a finite value > 0, got {getattr(self, name)!r}")
        if not (self.accel_min_mps2 < 0.0):
            raise ValueError(f"accel_min_mps2: expected < 0, got {self.accel_min_mps2!r}")
        if not (0.0 <= self.drag_per_m < 1.0):
            raise ValueError(f"drag_per_m: expected in [0, 1), got {self.drag_per_m!r}")
        if not (0.0 < self.front_axle_m < self.wheelbase_m):
            raise ValueError(f"front_axle_m: expected in (0, wheelbase_m), got {self.front_axle_m!r}")
        if not (isinstance(self.substeps, int) and 1 <= self.substeps <= 100):
            raise ValueError(f"substeps: expected an integer in 1..100, got {self.substeps!r}")

    @property
    def nx(self) -> int:
        """State dimension: 4 (kinematic) or 6 (dynamic)."""
        return 4 if self.kind == "kinematic" else 6

    @property
    def params(self) -> np.ndarray:
        """Kernel parameter vector, shape (10,), float64."""
        p = np.zeros(_N_PARAMS)
        p[_P_KIND] = KINEMATIC if self.kind == "kinematic" else DYNAMIC
        p[_P_L] = self.wheelbase_m
        p[_P_ALPHA] = self.drag_per_m
        p[_P_M] = self.mass_kg
        p[_P_IZ] = self.yaw_inertia_kgm2
        p[_P_LF] = self.front_axle_m
        p[_P_CF] = self.cornering_front_n_per_rad
        p[_P_CR] = self.cornering_rear_n_per_rad
        p[_P_VMIN] = self.min_tyre_speed_mps
        p[_P_NSUB] = self.substeps
        return p

    @property
    def control_lo(self) -> np.ndarray:
        """Lower control bounds ``[steer, accel]``, shape (2,)."""
        return np.array([-self.steer_max_rad, self.accel_min_mps2])

    @property
    def control_hi(self) -> np.ndarray:
        """Upper control bounds ``[steer, accel]``, shape (2,)."""
        return np.array([self.steer_max_rad, self.accel_max_mps2])


def with_curvature(params: np.ndarray, ds_m: float, kappa: np.ndarray) -> np.ndarray:
    """Kernel parameters ``params`` (10,) plus a road curvature ``kappa`` (n,) [1/m] sampled every
    ``ds_m`` [m] from s = 0 (module docstring)."""
    kappa = np.asarray(kappa, dtype=np.float64)
    if kappa.ndim != 1 or kappa.shape[0] < 2 or not ds_m > 0.0:
        raise ValueError("kappa: expected (n >= 2,) samples and ds_m > 0")
    return np.concatenate([np.asarray(params, dtype=np.float64)[:_N_PARAMS], [float(ds_m), float(kappa.shape[0])], kappa])


# ------------------------------------------------------------------------------------ kernels
@njit(cache=True)
def _nx(P):
    return 4 if P[_P_KIND] == KINEMATIC else 6


@njit(cache=True)
def _kappa(P, s):
    """``(kappa(s), dkappa/ds)`` of the appended curvature grid (linear between samples,
    extrapolated linearly beyond the ends)."""
    ds = P[_P_KDS]
    n = int(P[_P_KN])
    i = int(math.floor(s / ds))
    if i < 0:
        i = 0
    elif i > n - 2:
        i = n - 2
    k0 = P[_P_KN + 1 + i]
    k1 = P[_P_KN + 2 + i]
    slope = (k1 - k0) / ds
    return k0 + (s - i * ds) * slope, slope


@njit(cache=True)
def _deriv_jac(x, u, P, f, Fx, Fu, want_jac):
    """Continuous-time f(x, u) into ``f``; if ``want_jac``, df/dx into Fx (nx, nx), df/du into Fu."""
    psi = x[HEADING]
    v = x[SPEED]
    c = math.cos(psi)
    sn = math.sin(psi)
    delta = u[STEER]
    a = u[ACCEL]
    alpha = P[_P_ALPHA]
    if P.shape[0] > _N_PARAMS:
        _deriv_jac_curved(x, u, P, f, Fx, Fu, want_jac)
        return
    if P[_P_KIND] == KINEMATIC:
        L = P[_P_L]
        td = math.tan(delta)
        f[0] = v * c
        f[1] = v * sn
        f[2] = v * td / L
        f[3] = a - alpha * v * v
        if want_jac:
            Fx[:, :] = 0.0
            Fu[:, :] = 0.0
            Fx[0, 2] = -v * sn
            Fx[0, 3] = c
            Fx[1, 2] = v * c
            Fx[1, 3] = sn
            Fx[2, 3] = td / L
            Fx[3, 3] = -2.0 * alpha * v
            Fu[2, 0] = v * (1.0 + td * td) / L
            Fu[3, 1] = 1.0
        return
    # dynamic single track, linear tyres
    vy = x[VY]
    r = x[YAW_RATE]
    m = P[_P_M]
    iz = P[_P_IZ]
    lf = P[_P_LF]
    lr = P[_P_L] - lf
    cf = P[_P_CF]
    cr = P[_P_CR]
    vmin = P[_P_VMIN]
    floored = v < vmin
    vv = vmin if floored else v
    cd = math.cos(delta)
    sd = math.sin(delta)
    ff = cf * (delta - (vy + lf * r) / vv)
    fr = cr * (lr * r - vy) / vv
    f[0] = v * c - vy * sn
    f[1] = v * sn + vy * c
    f[2] = r
    f[3] = a - alpha * v * v + r * vy
    f[4] = (ff * cd + fr) / m - r * v
    f[5] = (lf * ff * cd - lr * fr) / iz
    if want_jac:
        Fx[:, :] = 0.0
        Fu[:, :] = 0.0
        Fx[0, 2] = -v * sn - vy * c
        Fx[0, 3] = c
        Fx[0, 4] = -sn
        Fx[1, 2] = v * c - vy * sn
        Fx[1, 3] = sn
        Fx[1, 4] = c
        Fx[2, 5] = 1.0
        Fx[3, 3] = -2.0 * alpha * v
        Fx[3, 4] = r
        Fx[3, 5] = vy
        dff_dvy = -cf / vv
        dff_dr = -cf * lf / vv
        dfr_dvy = -cr / vv
        dfr_dr = cr * lr / vv
        dff_dv = 0.0 if floored else cf * (vy + lf * r) / (vv * vv)
        dfr_dv = 0.0 if floored else -cr * (lr * r - vy) / (vv * vv)
        Fx[4, 3] = (dff_dv * cd + dfr_dv) / m - r
        Fx[4, 4] = (dff_dvy * cd + dfr_dvy) / m
        Fx[4, 5] = (dff_dr * cd + dfr_dr) / m - v
        Fx[5, 3] = (lf * dff_dv * cd - lr * dfr_dv) / iz
        Fx[5, 4] = (lf * dff_dvy * cd - lr * dfr_dvy) / iz
        Fx[5, 5] = (lf * dff_dr * cd - lr * dfr_dr) / iz
        dfd = cf * cd - ff * sd  # d(F_f cos delta)/d delta
        Fu[3, 1] = 1.0
        Fu[4, 0] = dfd / m
        Fu[5, 0] = lf * dfd / iz


@njit(cache=True)
def _deriv_jac_curved(x, u, P, f, Fx, Fu, want_jac):
    """:func:`_deriv_jac` on a curved road (module docstring): the straight-road derivatives with
    ``s'`` divided by ``1 - kappa d`` and ``kappa s'`` taken off the heading rate. A separate copy
    of the straight-road kernel on purpose: the straight roads' kernel stays the paper's equations
    bit for bit (the regression floor), and a branch on ``kappa`` inside one kernel would change
    its floating-point operations."""
    s = x[S]
    d = x[D]
    psi = x[HEADING]
    v = x[SPEED]
    c = math.cos(psi)
    sn = math.sin(psi)
    delta = u[STEER]
    a = u[ACCEL]
    alpha = P[_P_ALPHA]
    k, kp = _kappa(P, s)
    inv = 1.0 / (1.0 - k * d)
    if want_jac:
        Fx[:, :] = 0.0
        Fu[:, :] = 0.0
    if P[_P_KIND] == KINEMATIC:
        L = P[_P_L]
        td = math.tan(delta)
        g0 = v * c
        f[0] = g0 * inv
        f[1] = v * sn
        f[2] = v * td / L - k * f[0]
        f[3] = a - alpha * v * v
        if want_jac:
            Fx[0, 0] = g0 * inv * inv * kp * d
            Fx[0, 1] = g0 * inv * inv * k
            Fx[0, 2] = -v * sn * inv
            Fx[0, 3] = c * inv
            Fx[1, 2] = v * c
            Fx[1, 3] = sn
            Fx[2, 0] = -kp * f[0] - k * Fx[0, 0]
            Fx[2, 1] = -k * Fx[0, 1]
            Fx[2, 2] = -k * Fx[0, 2]
            Fx[2, 3] = td / L - k * Fx[0, 3]
            Fx[3, 3] = -2.0 * alpha * v
            Fu[2, 0] = v * (1.0 + td * td) / L
            Fu[3, 1] = 1.0
        return
    vy = x[VY]
    r = x[YAW_RATE]
    m = P[_P_M]
    iz = P[_P_IZ]
    lf = P[_P_LF]
    lr = P[_P_L] - lf
    cf = P[_P_CF]
    cr = P[_P_CR]
    vmin = P[_P_VMIN]
    floored = v < vmin
    vv = vmin if floored else v
    cd = math.cos(delta)
    sd = math.sin(delta)
    ff = cf * (delta - (vy + lf * r) / vv)
    fr = cr * (lr * r - vy) / vv
    g0 = v * c - vy * sn
    f[0] = g0 * inv
    f[1] = v * sn + vy * c
    f[2] = r - k * f[0]
    f[3] = a - alpha * v * v + r * vy
    f[4] = (ff * cd + fr) / m - r * v
    f[5] = (lf * ff * cd - lr * fr) / iz
    if want_jac:
        Fx[0, 0] = g0 * inv * inv * kp * d
        Fx[0, 1] = g0 * inv * inv * k
        Fx[0, 2] = (-v * sn - vy * c) * inv
        Fx[0, 3] = c * inv
        Fx[0, 4] = -sn * inv
        Fx[1, 2] = v * c - vy * sn
        Fx[1, 3] = sn
        Fx[1, 4] = c
        Fx[2, 0] = -kp * f[0] - k * Fx[0, 0]
        for j in range(1, 5):
            Fx[2, j] = -k * Fx[0, j]
        Fx[2, 5] = 1.0
        Fx[3, 3] = -2.0 * alpha * v
        Fx[3, 4] = r
        Fx[3, 5] = vy
        dff_dvy = -cf / vv
        dff_dr = -cf * lf / vv
        dfr_dvy = -cr / vv
        dfr_dr = cr * lr / vv
        dff_dv = 0.0 if floored else cf * (vy + lf * r) / (vv * vv)
        dfr_dv = 0.0 if floored else -cr * (lr * r - vy) / (vv * vv)
        Fx[4, 3] = (dff_dv * cd + dfr_dv) / m - r
        Fx[4, 4] = (dff_dvy * cd + dfr_dvy) / m
        Fx[4, 5] = (dff_dr * cd + dfr_dr) / m - v
        Fx[5, 3] = (lf * dff_dv * cd - lr * dfr_dv) / iz
        Fx[5, 4] = (lf * dff_dvy * cd - lr * dfr_dvy) / iz
        Fx[5, 5] = (lf * dff_dr * cd - lr * dfr_dr) / iz
        dfd = cf * cd - ff * sd
        Fu[3, 1] = 1.0
        Fu[4, 0] = dfd / m
        Fu[5, 0] = lf * dfd / iz


@njit(cache=True)
def _step(x, u, dt, P, out, A, B, want_jac, f, Fx, Fu, T):
    """One step of ``dt`` (explicit Euler, P[_P_NSUB] sub-steps) from ``x`` into ``out``.

    With ``want_jac`` also A = d out/dx (nx, nx) and B = d out/du (nx, 2). ``f, Fx, Fu, T`` are
    scratch buffers (nx,), (nx, nx), (nx, 2), (nx, nx).
    """
    nx = x.shape[0]
    nsub = int(P[_P_NSUB])
    h = dt / nsub
    if nsub == 1:
        # single Euler step: A = I + dt Fx, B = dt Fu directly (the common, hot case)
        _deriv_jac(x, u, P, f, Fx, Fu, want_jac)
        for i in range(nx):
            out[i] = x[i] + h * f[i]
        if want_jac:
            for i in range(nx):
                for j in range(nx):
                    A[i, j] = h * Fx[i, j]
                A[i, i] += 1.0
                B[i, 0] = h * Fu[i, 0]
                B[i, 1] = h * Fu[i, 1]
        return
    for i in range(nx):
        out[i] = x[i]
    if want_jac:
        A[:, :] = 0.0
        B[:, :] = 0.0
        for i in range(nx):
            A[i, i] = 1.0
    for _ in range(nsub):
        _deriv_jac(out, u, P, f, Fx, Fu, want_jac)
        if want_jac:
            # A <- (I + h Fx) A ; B <- (I + h Fx) B + h Fu  (Jacobian evaluated before the update)
            for i in range(nx):
                for j in range(nx):
                    acc = A[i, j]
                    for k in range(nx):
                        acc += h * Fx[i, k] * A[k, j]
                    T[i, j] = acc
            for i in range(nx):
                for j in range(2):
                    acc = B[i, j] + h * Fu[i, j]
                    for k in range(nx):
                        acc += h * Fx[i, k] * B[k, j]
                    Fu[i, j] = acc  # Fu no longer needed this sub-step: reuse as the new B
            for i in range(nx):
                for j in range(nx):
                    A[i, j] = T[i, j]
                for j in range(2):
                    B[i, j] = Fu[i, j]
        for i in range(nx):
            out[i] += h * f[i]


@njit(cache=True)
def _rollout(x0, U, dt, P, X, As, Bs, want_jac):
    """States X (M+1, nx) from x0 under controls U (M, 2); with ``want_jac`` the step Jacobians
    As (M, nx, nx) and Bs (M, nx, 2)."""
    nx = x0.shape[0]
    _rollout_ws(x0, U, dt, P, X, As, Bs, want_jac, np.empty(nx), np.empty((nx, nx)), np.empty((nx, 2)),
                np.empty((nx, nx)))


@njit(cache=True)
def _rollout_ws(x0, U, dt, P, X, As, Bs, want_jac, f, Fx, Fu, T):
    """:func:`_rollout` with caller-provided scratch f (nx,), Fx (nx, nx), Fu (nx, 2), T (nx, nx)
    (the solvers' inner loop allocates nothing)."""
    nx = x0.shape[0]
    if P[_P_KIND] == KINEMATIC and P[_P_NSUB] == 1:
        if P.shape[0] > _N_PARAMS:
            _rollout_kinematic_curved(x0, U, dt, P, X, As, Bs, want_jac)
        else:
            _rollout_kinematic(x0, U, dt, P[_P_L], P[_P_ALPHA], X, As, Bs, want_jac)
        return
    for i in range(nx):
        X[0, i] = x0[i]
    for k in range(U.shape[0]):
        _step(X[k], U[k], dt, P, X[k + 1], As[k], Bs[k], want_jac, f, Fx, Fu, T)


@njit(cache=True)
def _rollout_kinematic(x0, U, dt, L, alpha, X, As, Bs, want_jac):
    """The hot case of :func:`_rollout_ws` -- kinematic model, one Euler step per ``dt`` --
    written with scalar indexing (no per-step array views, which cost more than the maths)."""
    for i in range(4):
        X[0, i] = x0[i]
    for k in range(U.shape[0]):
        psi = X[k, 2]
        v = X[k, 3]
        delta = U[k, 0]
        c = math.cos(psi)
        sn = math.sin(psi)
        td = math.tan(delta)
        X[k + 1, 0] = X[k, 0] + dt * v * c
        X[k + 1, 1] = X[k, 1] + dt * v * sn
        X[k + 1, 2] = psi + dt * v * td / L
        X[k + 1, 3] = v + dt * (U[k, 1] - alpha * v * v)
        if want_jac:
            for i in range(4):
                for j in range(4):
                    As[k, i, j] = 0.0
                Bs[k, i, 0] = 0.0
                Bs[k, i, 1] = 0.0
                As[k, i, i] = 1.0
            As[k, 0, 2] = -dt * v * sn
            As[k, 0, 3] = dt * c
            As[k, 1, 2] = dt * v * c
            As[k, 1, 3] = dt * sn
            As[k, 2, 3] = dt * td / L
            As[k, 3, 3] = 1.0 - 2.0 * dt * alpha * v
            Bs[k, 2, 0] = dt * v * (1.0 + td * td) / L
            Bs[k, 3, 1] = dt


@njit(cache=True)
def _rollout_kinematic_curved(x0, U, dt, P, X, As, Bs, want_jac):
    """:func:`_rollout_kinematic` on a curved road (the Frenet equations of the module
    docstring), scalar-indexed like it."""
    L = P[_P_L]
    alpha = P[_P_ALPHA]
    for i in range(4):
        X[0, i] = x0[i]
    for k in range(U.shape[0]):
        s = X[k, 0]
        d = X[k, 1]
        psi = X[k, 2]
        v = X[k, 3]
        delta = U[k, 0]
        c = math.cos(psi)
        sn = math.sin(psi)
        td = math.tan(delta)
        kap, kp = _kappa(P, s)
        inv = 1.0 / (1.0 - kap * d)
        f0 = v * c * inv
        X[k + 1, 0] = s + dt * f0
        X[k + 1, 1] = d + dt * v * sn
        X[k + 1, 2] = psi + dt * (v * td / L - kap * f0)
        X[k + 1, 3] = v + dt * (U[k, 1] - alpha * v * v)
        if want_jac:
            for i in range(4):
                for j in range(4):
                    As[k, i, j] = 0.0
                Bs[k, i, 0] = 0.0
                Bs[k, i, 1] = 0.0
                As[k, i, i] = 1.0
            f0s = f0 * inv * kp * d
            f0d = f0 * inv * kap
            f0p = -v * sn * inv
            f0v = c * inv
            As[k, 0, 0] += dt * f0s
            As[k, 0, 1] = dt * f0d
            As[k, 0, 2] = dt * f0p
            As[k, 0, 3] = dt * f0v
            As[k, 1, 2] = dt * v * c
            As[k, 1, 3] = dt * sn
            As[k, 2, 0] = -dt * (kp * f0 + kap * f0s)
            As[k, 2, 1] = -dt * kap * f0d
            As[k, 2, 2] += -dt * kap * f0p
            As[k, 2, 3] = dt * (td / L - kap * f0v)
            As[k, 3, 3] = 1.0 - 2.0 * dt * alpha * v
            Bs[k, 2, 0] = dt * v * (1.0 + td * td) / L
            Bs[k, 3, 1] = dt


@njit(cache=True)
def _vjp(As, Bs, gX, gU, lam, tmp):
    """Adjoint pass: gU[k] = B_k^T lambda_{k+1} with lambda_M = gX[M],
    lambda_k = gX[k] + A_k^T lambda_{k+1}. ``gX`` (M+1, nx) holds dC/dx_k of a cost C; row 0 is
    ignored (x_0 is fixed). ``lam``, ``tmp`` are scratch (nx,). gU (M, 2) is overwritten."""
    M = Bs.shape[0]
    nx = gX.shape[1]
    for i in range(nx):
        lam[i] = gX[M, i]
    for k in range(M - 1, -1, -1):
        for j in range(2):
            acc = 0.0
            for i in range(nx):
                acc += Bs[k, i, j] * lam[i]
            gU[k, j] = acc
        if k > 0:
            for j in range(nx):
                acc = gX[k, j]
                for i in range(nx):
                    acc += As[k, i, j] * lam[i]
                tmp[j] = acc
            for j in range(nx):
                lam[j] = tmp[j]


# ------------------------------------------------------------------------------ public API
def _check(model: VehicleModel, x: np.ndarray, name: str = "x") -> np.ndarray:
    x = np.ascontiguousarray(x, dtype=np.float64)
    if x.shape != (model.nx,):
        raise ValueError(f"{name}: expected shape ({model.nx},) for the {model.kind} model, got {x.shape}")
    return x


def _check_controls(U: np.ndarray, name: str = "U") -> np.ndarray:
    U = np.ascontiguousarray(U, dtype=np.float64)
    if U.ndim != 2 or U.shape[1] != 2:
        raise ValueError(f"{name}: expected shape (M, 2) [steer_rad, accel_mps2], got {U.shape}")
    return U


def lift_state(model: VehicleModel, x4: np.ndarray) -> np.ndarray:
    """Observed ``[s, d, psi, v]`` (4,) -> the model's state (nx,), extra entries zero."""
    x4 = np.asarray(x4, dtype=np.float64)
    if x4.shape[0] == model.nx:
        return x4.copy()
    if x4.shape != (4,):
        raise ValueError(f"x4: expected shape (4,) or ({model.nx},), got {x4.shape}")
    out = np.zeros(model.nx)
    out[:4] = x4
    return out


def _params(model: VehicleModel, curvature) -> np.ndarray:
    """Kernel parameters of ``model``, with the road's ``curvature = (ds_m, kappa (n,))`` if given."""
    return model.params if curvature is None else with_curvature(model.params, curvature[0], curvature[1])


def step(model: VehicleModel, x: np.ndarray, u: np.ndarray, dt_s: float, curvature=None) -> np.ndarray:
    """State after one step of ``dt_s`` [s] from ``x`` (nx,) with controls ``u`` (2,).
    ``curvature``: ``(ds_m, kappa (n,))`` of a curved road (module docstring); None: straight."""
    return rollout(model, x, np.asarray(u, dtype=np.float64).reshape(1, 2), dt_s, curvature)[1]


def step_jacobian(model: VehicleModel, x: np.ndarray, u: np.ndarray, dt_s: float,
                  curvature=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(x_next (nx,), A = dx_next/dx (nx, nx), B = dx_next/du (nx, 2))`` of one step."""
    jac = rollout_jacobian(model, x, np.asarray(u, dtype=np.float64).reshape(1, 2), dt_s, curvature)
    return jac.states[1], jac.A[0], jac.B[0]


def rollout(model: VehicleModel, x0: np.ndarray, U: np.ndarray, dt_s: float, curvature=None) -> np.ndarray:
    """States (M+1, nx) from ``x0`` (nx,) under controls ``U`` (M, 2), steps of ``dt_s`` [s]
    (``curvature``: see :func:`step`)."""
    x0 = _check(model, x0, "x0")
    U = _check_controls(U)
    nx = model.nx
    X = np.empty((U.shape[0] + 1, nx))
    dummyA = np.empty((U.shape[0], nx, nx))
    dummyB = np.empty((U.shape[0], nx, 2))
    _rollout(x0, U, float(dt_s), _params(model, curvature), X, dummyA, dummyB, False)
    return X


@dataclass(frozen=True, slots=True)
class RolloutJacobian:
    """A rollout and its step Jacobians: states (M+1, nx), A (M, nx, nx), B (M, nx, 2)."""

    states: np.ndarray
    A: np.ndarray
    B: np.ndarray


def rollout_jacobian(model: VehicleModel, x0: np.ndarray, U: np.ndarray, dt_s: float, curvature=None) -> RolloutJacobian:
    """Rollout plus the exact Jacobians of each discrete step (see module docstring)."""
    x0 = _check(model, x0, "x0")
    U = _check_controls(U)
    nx = model.nx
    M = U.shape[0]
    X = np.empty((M + 1, nx))
    A = np.empty((M, nx, nx))
    B = np.empty((M, nx, 2))
    _rollout(x0, U, float(dt_s), _params(model, curvature), X, A, B, True)
    return RolloutJacobian(X, A, B)


def rollout_vjp(model: VehicleModel, x0: np.ndarray, U: np.ndarray, dt_s: float, gX: np.ndarray,
                curvature=None) -> np.ndarray:
    """Gradient (M, 2) w.r.t. ``U`` of ``sum_k gX[k] . x_k`` along the rollout (adjoint method).

    ``gX`` has shape (M+1, nx); row 0 does not matter (the initial state is fixed).
    """
    jac = rollout_jacobian(model, x0, U, dt_s, curvature)
    gX = np.ascontiguousarray(gX, dtype=np.float64)
    if gX.shape != jac.states.shape:
        raise ValueError(f"gX: expected shape {jac.states.shape}, got {gX.shape}")
    gU = np.empty((U.shape[0], 2))
    _vjp(jac.A, jac.B, gX, gU, np.empty(model.nx), np.empty(model.nx))
    return gU
