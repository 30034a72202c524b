"""Bicycle models: analytic step Jacobians and the adjoint gradient against finite differences,
and physical sanity (straight driving, drag equilibrium, kinematic limit of the dynamic model)."""


import numpy as np
import pytest

from hgtp_sumo.dynamics import (
    ACCEL, HEADING, SPEED, STEER, VehicleModel, lift_state, rollout, rollout_jacobian, rollout_vjp,
    step, step_jacobian,
)

MODELS = [VehicleModel(), VehicleModel(kind="dynamic", substeps=5)]


def _state(model, rng):
    x = np.array([10.0, 1.0, 0.05, 28.0])
    x = lift_state(model, x)
    x[:4] += rng.normal(scale=[1.0, 0.5, 0.03, 2.0])
    if model.nx == 6:
        x[4:] = rng.normal(scale=[0.3, 0.05])
    return x


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.kind)
def test_step_jacobian_matches_finite_differences(model):
    rng = np.random.default_rng(0)
    for _ in range(5):
        x = _state(model, rng)
        u = np.array([rng.uniform(-0.08, 0.08), rng.uniform(-4.0, 2.0)])
        xn, A, B = step_jacobian(model, x, u, 0.1)
        assert np.allclose(xn, step(model, x, u, 0.1))
        h = 1e-6
        A_fd = np.empty_like(A)
        for j in range(model.nx):
            e = np.zeros(model.nx)
            e[j] = h
            A_fd[:, j] = (step(model, x + e, u, 0.1) - step(model, x - e, u, 0.1)) / (2 * h)
        B_fd = np.empty_like(B)
        for j in range(2):
            e = np.zeros(2)
            e[j] = h
            B_fd[:, j] = (step(model, x, u + e, 0.1) - step(model, x, u - e, 0.1)) / (2 * h)
        np.testing.assert_allclose(A, A_fd, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(B, B_fd, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.kind)
def test_adjoint_gradient_matches_finite_differences(model):
    rng = np.random.default_rng(1)
    x0 = _state(model, rng)
    U = np.column_stack([rng.uniform(-0.05, 0.05, 6), rng.uniform(-3.0, 2.0, 6)])
    W = rng.normal(size=(7, model.nx))

    def cost(U_):
        return float(np.sum(W * rollout(model, x0, U_, 0.1)))

    g = rollout_vjp(model, x0, U, 0.1, W)
    g_fd = np.empty_like(U)
    h = 1e-6
    for k in range(U.shape[0]):
        for j in range(2):
            E = np.zeros_like(U)
            E[k, j] = h
            g_fd[k, j] = (cost(U + E) - cost(U - E)) / (2 * h)
    np.testing.assert_allclose(g, g_fd, rtol=1e-6, atol=1e-6)


def test_kinematic_straight_and_drag():
    m = VehicleModel()
    x0 = np.array([0.0, 3.7, 0.0, 30.0])
    # zero controls: straight line, speed decays by the drag alpha v^2 per second (Euler)
    X = rollout(m, x0, np.zeros((1, 2)), 0.1)
    assert X[1, 0] == pytest.approx(3.0)
    assert X[1, 1] == pytest.approx(3.7)
    assert X[1, SPEED] == pytest.approx(30.0 - 0.1 * m.drag_per_m * 900.0)
    # accelerating by alpha v^2 holds the speed exactly
    U = np.tile([0.0, m.drag_per_m * 900.0], (5, 1))
    assert np.allclose(rollout(m, x0, U, 0.1)[:, SPEED], 30.0)
    # positive steering turns left (+d, +psi)
    X = rollout(m, x0, np.tile([0.05, 0.0], (5, 1)), 0.1)
    assert X[-1, HEADING] > 0 and X[-1, 1] > 3.7


def test_dynamic_model_approaches_kinematic_yaw_rate_for_small_steer():
    kin = VehicleModel()
    dyn = VehicleModel(kind="dynamic", substeps=20, cornering_front_n_per_rad=1e6, cornering_rear_n_per_rad=1e6)
    x0 = np.array([0.0, 0.0, 0.0, 25.0])
    U = np.tile([0.01, 0.0], (20, 1))
    Xd = rollout(dyn, lift_state(dyn, x0), U, 0.1)
    Xk = rollout(kin, x0, U, 0.1)
    # stiff tyres -> little slip -> steady yaw rate v delta / (L + K_us v^2), K_us = m/L (l_r/C_f - l_f/C_r)
    k_us = dyn.mass_kg / 3.0 * ((3.0 - dyn.front_axle_m) / 1e6 - dyn.front_axle_m / 1e6)
    v = Xd[-1, SPEED]  # drag slows the car a little over the 2 s
    assert Xd[-1, 5] == pytest.approx(v * 0.01 / (3.0 + k_us * v**2), rel=0.01)
    assert Xd[-1, HEADING] == pytest.approx(Xk[-1, HEADING], rel=0.05)


def test_bad_shapes_are_rejected():
    m = VehicleModel()
    with pytest.raises(ValueError, match="x0"):
        rollout(m, np.zeros(6), np.zeros((3, 2)), 0.1)
    with pytest.raises(ValueError, match="U"):
        rollout(m, np.zeros(4), np.zeros((3, 3)), 0.1)
    with pytest.raises(ValueError, match="kind"):
        VehicleModel(kind="unicycle")
    assert STEER == 0 and ACCEL == 1
    jac = rollout_jacobian(m, np.array([0.0, 0.0, 0.0, 20.0]), np.zeros((3, 2)), 0.1)
    assert jac.A.shape == (3, 4, 4) and jac.B.shape == (3, 4, 2)
