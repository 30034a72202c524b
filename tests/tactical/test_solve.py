"""Best response, IBR, the nested form and the influence term on cases with known answers."""

import numpy as np
import pytest

from hgtp_sumo.config.tactical import TacticalConfig
from hgtp_sumo.dynamics import rollout
from hgtp_sumo.tactical.problem import FOLLOWER, LEADER, TacticalProblem
from hgtp_sumo.tactical.solve import (
    best_response, influence_gradient, iterated_best_response, nested_best_response,
)

ZERO = dict(lane=0.0, edge=0.0, speed_per_mps2=0.0, other_car=0.0, behind=0.0, control=0.0, terminal_scale=0.0)


def _cfg(leader=None, follower=None, **kw):
    over = dict(kw)
    if leader is not None:
        over["leader"] = leader
    if follower is not None:
        over["follower"] = follower
    return TacticalConfig.preset("paper", **over)


@pytest.mark.parametrize("backend", ["numba", "scipy"])
def test_best_response_reaches_the_optimum_of_a_convex_toy(road, backend):
    # Speed and control effort only, no drag: v_k = v0 + dt sum_{i<k} a_i, so the reward is a
    # concave quadratic in the accelerations; its maximiser solves the normal equations below.
    ws, wc, aref, vg, v0, dt, M = -0.5, -0.1, 2.5, 30.5, 30.0, 0.1, 5
    car = dict(ZERO, speed_per_mps2=ws, control=wc, goal_speed_mps=vg, control_ref_accel_mps2=aref)
    cfg = _cfg(leader=car, follower=dict(ZERO), vehicle={"drag_per_m": 0.0})
    prob = TacticalProblem.from_config(cfg, road)
    xL = np.array([50.0, 0.0, 0.0, v0])
    xF = np.array([300.0, 3.7, 0.0, 30.0])
    U0 = np.column_stack([np.full(M, 0.05), np.full(M, -2.0)])
    br = best_response(prob, LEADER, xL, xF, U0, np.zeros((M, 2)), backend=backend, max_iter=200, gtol=1e-10, ftol=1e-15)
    Lm = np.tril(np.full((M, M), dt))  # v_{k+1} - v0 = dt * sum_{i<=k} a_i
    A = -ws * Lm.T @ Lm + (-wc / aref**2) * np.eye(M)
    a_star = np.linalg.solve(A, -ws * Lm.T @ np.full(M, vg - v0))
    assert np.all(np.abs(a_star) < 2.5)  # interior optimum: the bounds are not active
    np.testing.assert_allclose(br.controls[:, 1], a_star, atol=1e-6)
    np.testing.assert_allclose(br.controls[:, 0], 0.0, atol=1e-6)
    assert br.converged


def test_backends_agree_on_the_paper_problem(road):
    # The full problem is not convex (a lane change and staying are separate local optima), so
    # compare on a scene with one optimum: the other car far ahead in the other lane.
    prob = TacticalProblem.from_config(TacticalConfig.preset("paper"), road)
    xL = np.array([100.0, 3.3, 0.01, 30.0])
    xF = np.array([160.0, 0.0, 0.0, 28.0])
    U0 = np.zeros((5, 2))
    a = best_response(prob, LEADER, xL, xF, U0, U0, backend="numba", max_iter=300, gtol=1e-9, ftol=1e-14)
    b = best_response(prob, LEADER, xL, xF, U0, U0, backend="scipy", max_iter=300, gtol=1e-9, ftol=1e-14)
    assert a.value == pytest.approx(b.value, rel=1e-8, abs=1e-8)
    np.testing.assert_allclose(a.controls, b.controls, atol=1e-4)
    assert a.value > prob.evaluate(LEADER, xL, U0, xF, U0).value


def test_numba_best_response_ends_at_a_kkt_point(road):
    prob = TacticalProblem.from_config(TacticalConfig.preset("paper"), road)
    xL = np.array([100.0, 3.7, 0.0, 30.0])
    xF = np.array([112.0, 3.7, 0.0, 28.0])
    U0 = np.zeros((5, 2))
    for init in (U0, np.column_stack([np.full(5, -0.0867), np.zeros(5)])):
        br = best_response(prob, LEADER, xL, xF, init, U0, max_iter=300, gtol=1e-9, ftol=1e-14)
        g = prob.evaluate(LEADER, xL, br.controls, xF, U0).grad_leader
        # free variables: zero gradient; variables at a bound: the gradient points outward
        at_lo = br.controls <= prob.lo + 1e-12
        at_hi = br.controls >= prob.hi - 1e-12
        free = ~(at_lo | at_hi)
        assert np.all(np.abs(g[free]) < 1e-4)
        assert np.all(g[at_lo] <= 1e-6) and np.all(g[at_hi] >= -1e-6)


def test_ibr_on_a_decoupled_game_converges_in_one_round(road):
    # Without the other-car and behind terms neither reward depends on the other car's plan.
    car = dict(ZERO, lane=1.0, speed_per_mps2=-0.0123, control=-0.1, edge=-50.0)
    cfg = _cfg(leader=dict(car, goal_speed_mps=35.0), follower=dict(car, goal_speed_mps=32.0))
    prob = TacticalProblem.from_config(cfg, road)
    xL = np.array([100.0, 2.0, 0.03, 30.0])
    xF = np.array([110.0, 3.0, -0.02, 31.0])
    Z = np.zeros((5, 2))
    sol = iterated_best_response(prob, xL, xF, Z, Z, rounds=5, tol=1e-6, gtol=1e-9, ftol=1e-14, max_iter=200)
    assert sol.converged and sol.rounds == 1 and sol.rounds_run == 2
    alone_L = best_response(prob, LEADER, xL, xF, Z, Z, gtol=1e-9, ftol=1e-14, max_iter=200)
    alone_F = best_response(prob, FOLLOWER, xL, xF, Z, Z, gtol=1e-9, ftol=1e-14, max_iter=200)
    np.testing.assert_allclose(sol.leader_controls, alone_L.controls, atol=1e-6)
    np.testing.assert_allclose(sol.follower_controls, alone_F.controls, atol=1e-6)


def _coupled_case(road, M=3):
    # The follower (right lane, at her goal speed) feels the leader drifting toward her lane.
    cfg = _cfg(horizon_steps=M, follower={"goal_speed_mps": 31.9})
    prob = TacticalProblem.from_config(cfg, road)
    xL = np.array([96.0, 2.4, -0.02, 31.0])
    xF = np.array([100.0, 0.0, 0.0, 31.9])
    UL = np.column_stack([np.linspace(-0.02, 0.01, M), np.linspace(0.5, -0.5, M)])
    return prob, xL, xF, UL


def _solve_follower(prob, xL, xF, UL, UF0):
    """The follower's exact best response: L-BFGS, then Newton steps on her analytic gradient
    (Hessian by central differences of it) until the gradient is at round-off level."""
    U = best_response(prob, FOLLOWER, xL, xF, UF0, UL, max_iter=2000, gtol=1e-12, ftol=1e-16).controls
    M = prob.M

    def grad(Uf):
        return prob.evaluate(FOLLOWER, xL, UL, xF, Uf).grad_follower.ravel()

    for _ in range(4):
        g = grad(U)
        H = np.empty((2 * M, 2 * M))
        for j in range(2 * M):
            e = np.zeros(2 * M)
            e[j] = 1e-5
            H[:, j] = (grad(U + e.reshape(M, 2)) - grad(U - e.reshape(M, 2))) / 2e-5
        U = U - np.linalg.solve(0.5 * (H + H.T), g).reshape(M, 2)
    assert np.abs(grad(U)).max() < 1e-9
    return U


def test_influence_gradient_equals_finite_differences_through_the_resolved_response(road):
    prob, xL, xF, UL = _coupled_case(road)
    M = prob.M
    UF = _solve_follower(prob, xL, xF, UL, np.zeros((M, 2)))
    assert np.all(np.abs(UF) < 0.9 * prob.hi)  # interior: the implicit function theorem applies
    ig = influence_gradient(prob, xL, xF, UL, UF)

    def through(ULx):
        UFx = _solve_follower(prob, xL, xF, ULx, UF)
        return prob.evaluate(LEADER, xL, ULx, xF, UFx, want_grad=False).value

    h = 1e-4
    fd = np.empty((M, 2))
    for k in range(M):
        for j in range(2):
            E = np.zeros((M, 2))
            E[k, j] = h * (prob.hi[j])
            fd[k, j] = (through(UL + E) - through(UL - E)) / (2 * E[k, j])
    # the influence part is not negligible here, and the total matches the re-solved response
    assert np.abs(ig.total - ig.direct).max() > 1e-3 * np.abs(ig.total).max()
    np.testing.assert_allclose(ig.total, fd, rtol=2e-4, atol=2e-5 * np.abs(fd).max())
    assert not np.allclose(ig.direct, fd, rtol=2e-4, atol=2e-5 * np.abs(fd).max())
    assert ig.wall_s > 0.0


def test_ibr_with_influence_and_nested_form_return_consistent_plans(road):
    prob, xL, xF, UL = _coupled_case(road, M=5)
    Z = np.zeros((5, 2))
    for sol in (
        iterated_best_response(prob, xL, xF, UL, Z, rounds=4, influence=True),
        nested_best_response(prob, xL, xF, UL, Z, influence=False),
        nested_best_response(prob, xL, xF, UL, Z, influence=True, max_iter=10),
    ):
        for U in (sol.leader_controls, sol.follower_controls):
            assert np.all(U >= prob.lo - 1e-12) and np.all(U <= prob.hi + 1e-12)
        # the returned prediction is (nearly) the follower's best response to the returned plan
        again = best_response(prob, FOLLOWER, xL, xF, sol.follower_controls, sol.leader_controls, max_iter=200)
        assert again.value - sol.follower_value < 1e-3
        assert np.isfinite(sol.leader_value)
    assert sol.influence_s > 0.0


def test_best_response_rejects_unknown_backend(road):
    prob = TacticalProblem.from_config(TacticalConfig.preset("paper"), road)
    Z = np.zeros((5, 2))
    with pytest.raises(ValueError, match="backend"):
        best_response(prob, LEADER, np.array([0, 0, 0, 30.0]), np.array([50, 0, 0, 30.0]), Z, Z, backend="adam")
    X = rollout(prob.model, np.array([0, 0, 0, 30.0]), Z, 0.1)
    assert X.shape == (6, 4)
