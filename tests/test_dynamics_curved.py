"""Bicycle models on a curved road (Frenet kinematics): exact Jacobians and adjoint gradients
against finite differences, against an independent integration in x-y, and the straight-road
code path unchanged (curvature 0 is not even looked at)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgtp_sumo.dynamics import VehicleModel, lift_state, rollout, rollout_jacobian, rollout_vjp, step, step_jacobian
from hgtp_sumo.road.frame import ReferenceLine

MODELS = [VehicleModel(), VehicleModel(kind="dynamic", substeps=5)]
# an S-shaped curvature profile: 0 -> +1/300 -> -1/300 over 600 m, sampled every metre
_S = np.arange(601.0)
KAPPA = (np.clip(_S / 100.0, 0, 1) - 2 * np.clip((_S - 250.0) / 100.0, 0, 1)) / 300.0
CURV = (1.0, KAPPA)


def _state(model, rng):
    x = lift_state(model, np.array([180.0, 1.0, 0.05, 28.0]))  # on the ramp of kappa
    x[:4] += rng.normal(scale=[5.0, 1.5, 0.03, 2.0])
    if model.nx == 6:
        x[4:] = rng.normal(scale=[0.3, 0.05])
    return x


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.kind)
def test_curved_step_jacobian_matches_finite_differences(model):
    rng = np.random.default_rng(5)
    for _ in range(6):
        x = _state(model, rng)
        x[0] += 0.37  # away from a node of the curvature grid (its slope jumps there)
        u = np.array([rng.uniform(-0.08, 0.08), rng.uniform(-4.0, 2.0)])
        xn, A, B = step_jacobian(model, x, u, 0.1, CURV)
        assert np.array_equal(xn, step(model, x, u, 0.1, CURV))
        h = 1e-6
        A_fd = np.column_stack([(step(model, x + h * e, u, 0.1, CURV) - step(model, x - h * e, u, 0.1, CURV)) / (2 * h)
                                for e in np.eye(model.nx)])
        B_fd = np.column_stack([(step(model, x, u + h * e, 0.1, CURV) - step(model, x, u - h * e, 0.1, CURV)) / (2 * h)
                                for e in np.eye(2)])
        np.testing.assert_allclose(A, A_fd, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(B, B_fd, rtol=1e-6, atol=1e-7)
        # the curvature matters: the same step on a straight road differs
        assert not np.allclose(xn, step(model, x, u, 0.1))


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.kind)
def test_curved_adjoint_gradient_matches_finite_differences(model):
    rng = np.random.default_rng(6)
    x0 = _state(model, rng)
    U = np.column_stack([rng.uniform(-0.05, 0.05, 5), rng.uniform(-3.0, 2.0, 5)])
    gX = rng.normal(size=(6, model.nx))
    g = rollout_vjp(model, x0, U, 0.1, gX, CURV)
    f = lambda UU: float(np.sum(gX[1:] * rollout(model, x0, UU, 0.1, CURV)[1:]))  # noqa: E731
    h = 1e-6
    g_fd = np.zeros_like(U)
    for i in range(5):
        for j in range(2):
            E = np.zeros_like(U)
            E[i, j] = h
            g_fd[i, j] = (f(U + E) - f(U - E)) / (2 * h)
    np.testing.assert_allclose(g, g_fd, rtol=1e-5, atol=1e-6)


def _arc_line(R=300.0, length=700.0) -> ReferenceLine:
    s = np.arange(0.0, length + 1.0)
    th = s / R
    return ReferenceLine(1.0, R * np.sin(th), R * (1 - np.cos(th)), th, np.full(s.shape, 1.0 / R))


def test_kinematic_frenet_model_agrees_with_an_xy_integration_on_an_arc():
    # the same steering and acceleration, integrated (a) in the road frame of a 300 m arc and
    # mapped to x-y, (b) in x-y directly (RK4, 1 ms); the paths agree within 2 cm over 4 s
    line = _arc_line()
    model = VehicleModel(substeps=100)
    t = np.arange(40) * 0.1
    U = np.column_stack([0.01 * np.sin(t), 0.5 * np.cos(t)])
    x0 = np.array([20.0, 1.5, 0.02, 30.0])
    X = rollout(model, x0, U, 0.1, (1.0, line.kappa))
    px, py = line.to_xy(X[:, 0], X[:, 1])
    th = line.heading_at(X[:, 0]) + X[:, 2]
    xw0, yw0 = line.to_xy(x0[0], x0[1])
    z = np.array([xw0[0], yw0[0], line.heading_at(x0[0]) + x0[2], x0[3]])
    L, alpha = model.wheelbase_m, model.drag_per_m

    def f(z, u):
        return np.array([z[3] * math.cos(z[2]), z[3] * math.sin(z[2]), z[3] * math.tan(u[0]) / L, u[1] - alpha * z[3] ** 2])

    path = [z.copy()]
    for k in range(40):
        for _ in range(100):
            h = 1e-3
            k1 = f(z, U[k])
            k2 = f(z + 0.5 * h * k1, U[k])
            k3 = f(z + 0.5 * h * k2, U[k])
            k4 = f(z + h * k3, U[k])
            z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        path.append(z.copy())
    path = np.array(path)
    assert np.max(np.hypot(px - path[:, 0], py - path[:, 1])) < 0.02
    assert np.max(np.abs(np.asarray(th) - path[:, 2])) < 1e-3
    assert X[-1, 0] - x0[0] > 100.0


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.kind)
def test_zero_curvature_grid_gives_the_straight_result(model):
    # a curvature grid of zeros runs the curved kernels and must agree with the straight ones
    rng = np.random.default_rng(2)
    x0 = _state(model, rng)
    U = np.column_stack([rng.uniform(-0.05, 0.05, 5), rng.uniform(-3.0, 2.0, 5)])
    flat = (1.0, np.zeros(601))
    a, b = rollout_jacobian(model, x0, U, 0.1), rollout_jacobian(model, x0, U, 0.1, flat)
    np.testing.assert_allclose(a.states, b.states, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.A, b.A, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.B, b.B, rtol=0, atol=1e-12)
