"""Solvers of the tactical game: best response, iterated best response, nested form, influence.

Notation: leader ``L`` (AV), follower ``F`` (human model), plans ``U`` (M, 2), rewards ``R_L``,
``R_F`` of :class:`~hgtp_sumo.tactical.problem.TacticalProblem` (maximised; scipy minimises
``-R``). Control bounds are box constraints (L-BFGS-B), never penalties.

- **Best response** of car i to the other's fixed plan: ``U_i* = argmax R_i(U_i, U_j)`` with the
  exact adjoint gradient, by the numba projected L-BFGS (:mod:`hgtp_sumo.tactical.lbfgs`, default:
  one compiled call per solve) or by scipy's L-BFGS-B (``backend="scipy"``; here ~0.6 ms of
  scipy overhead per iteration, far over the replan budget).
- **Iterated best response** (IBR): per round the follower best-responds to the leader's plan,
  then the leader to the follower's; converged when neither plan moved by more than ``tol``
  (max abs over controls) in a round (from round 2 on, a follower that did not move while the
  leader's last best response had converged ends the game without re-solving the leader).
- **Nested** (the authors' form): ``max_{U_L} R_L(U_L, U_F*(U_L))`` with the follower's best
  response re-solved (warm-started, at most ``inner_max_iter`` iterations) inside every
  evaluation of the leader's objective.
- **Influence term** (Sadigh et al. 2016): the gradient through the follower's response,
  ``dR_L/dU_L = dR_L/dU_L|_direct + (dU_F*/dU_L)^T dR_L/dU_F`` with, by the implicit function
  theorem at the follower's optimum, ``dU_F*/dU_L = -(d2R_F/dU_F2)^-1 d2R_F/dU_F dU_L``. The two
  Hessian blocks are central finite differences of the *analytic* gradient (step ``h``; error
  O(h^2) plus round-off ~eps |g| / h). Follower controls at a bound are held fixed (their rows of
  the Jacobian are 0). In IBR the leader's step then maximises the first-order surrogate
  ``R_L(U_L, U_F + J (U_L - U_L^0))``; in the nested form the Jacobian is re-formed at every
  inner optimum.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import minimize

from .flatten import box_bounds, to_plan, to_vector
from .lbfgs import _best_response as _lbfgs_best_response
from .lbfgs import _response_jacobian as _lbfgs_response_jacobian
from .problem import FOLLOWER, LEADER, TacticalProblem

RewardFn = Callable[[np.ndarray], tuple[float, np.ndarray]]


class DeadlineExceeded(RuntimeError):
    """Raised inside a solve when the replan's wall-time deadline has passed."""


@dataclass(frozen=True)
class BestResponse:
    """Result of one best response: ``controls`` (M, 2), the reward ``value`` reached, L-BFGS-B
    ``iterations`` and objective evaluations ``n_evals``, ``converged`` (scipy's success flag) and
    scipy's ``message``."""

    controls: np.ndarray
    value: float
    iterations: int
    n_evals: int
    converged: bool
    message: str


@dataclass(frozen=True)
class GameSolution:
    """Plans of both cars after IBR or the nested solve.

    ``rounds``: IBR rounds in which some plan still moved by more than the tolerance (a game that
    is solved by its first round has ``rounds == 1``); ``rounds_run``: rounds executed;
    ``converged``: a round left both plans unchanged (nested: the outer solve converged);
    ``iterations``/``n_evals``: totals over every L-BFGS-B call; ``influence_s``: wall time spent
    forming response Jacobians.
    """

    leader_controls: np.ndarray
    follower_controls: np.ndarray
    leader_value: float
    follower_value: float
    rounds: int
    rounds_run: int
    converged: bool
    iterations: int
    n_evals: int
    influence_s: float


@dataclass(frozen=True)
class InfluenceGradient:
    """``total = direct + J^T dR_L/dU_F`` (each (M, 2)); ``jacobian`` J = dU_F*/dU_L (2M, 2M) in
    the flat order of :mod:`hgtp_sumo.tactical.flatten`; ``wall_s`` its cost."""

    total: np.ndarray
    direct: np.ndarray
    jacobian: np.ndarray
    wall_s: float


# ------------------------------------------------------------------------- best response
def maximise(fun: RewardFn, U0: np.ndarray, lo: np.ndarray, hi: np.ndarray, *, max_iter: int = 30,
             ftol: float = 1e-9, gtol: float = 1e-6, deadline: float | None = None,
             accel_ceiling: np.ndarray | None = None,
             steer_window: tuple[np.ndarray, np.ndarray] | None = None) -> BestResponse:
    """Maximise ``fun(U) -> (reward, dreward/dU)`` over plans (M, 2) within bounds lo, hi (2,)
    (and the per-step acceleration ceiling (M,) and steering window ``(lo (M,), hi (M,))`` when given).

    ``deadline``: absolute ``time.perf_counter()`` value; past it :class:`DeadlineExceeded` is
    raised from inside the solve.
    """
    M = U0.shape[0]
    bounds = box_bounds(M, lo, hi, accel_ceiling, steer_window)
    n_evals = 0

    def f(z: np.ndarray) -> tuple[float, np.ndarray]:
        nonlocal n_evals
        if deadline is not None and time.perf_counter() > deadline:
            raise DeadlineExceeded("deadline passed during a best response")
        n_evals += 1
        r, g = fun(to_plan(z, M))
        return -r, -to_vector(g)

    z0 = np.clip(to_vector(U0), bounds[:, 0], bounds[:, 1])
    res = minimize(f, z0, jac=True, method="L-BFGS-B", bounds=bounds,
                   options={"maxiter": max_iter, "ftol": ftol, "gtol": gtol})
    return BestResponse(
        controls=to_plan(np.clip(res.x, bounds[:, 0], bounds[:, 1]), M).copy(),
        value=float(-res.fun), iterations=int(res.nit), n_evals=n_evals,
        converged=bool(res.success), message=str(res.message),
    )


def reward_fn(problem: TacticalProblem, who: int, x0L: np.ndarray, x0F: np.ndarray, U_other: np.ndarray) -> RewardFn:
    """``U_who -> (R_who, dR_who/dU_who)`` with the other car's plan fixed to ``U_other``."""
    M = problem.M
    gL = np.zeros((M, 2))
    gF = np.zeros((M, 2))
    U_other = np.ascontiguousarray(U_other, dtype=np.float64)
    if who == LEADER:
        def fun(U: np.ndarray) -> tuple[float, np.ndarray]:
            return problem.reward_grad(LEADER, x0L, U, x0F, U_other, gL, gF), gL
    else:
        def fun(U: np.ndarray) -> tuple[float, np.ndarray]:
            return problem.reward_grad(FOLLOWER, x0L, U_other, x0F, U, gL, gF), gF
    return fun


def best_response(problem: TacticalProblem, who: int, x0L: np.ndarray, x0F: np.ndarray, U_init: np.ndarray,
                  U_other: np.ndarray, *, max_iter: int = 30, ftol: float = 1e-9, gtol: float = 1e-6,
                  deadline: float | None = None, backend: str = "numba", memory: int = 8,
                  response: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None) -> BestResponse:
    """Best response of car ``who`` (LEADER/FOLLOWER) to the other's plan ``U_other`` (M, 2),
    from ``U_init`` (M, 2); states x0L, x0F (nx,).

    ``backend``: ``"numba"`` (the projected L-BFGS of :mod:`hgtp_sumo.tactical.lbfgs`, one kernel
    call, ``gtol`` on the scaled projected gradient) or ``"scipy"`` (L-BFGS-B). ``response``
    ``(J, UL_ref, UF_ref)`` (leader only): the follower's plan follows the first-order response
    ``UF_ref + J (U_L - UL_ref)`` and the gradient includes the influence term.
    ``deadline`` (absolute ``time.perf_counter()``): checked before the solve (and, for scipy, at
    every evaluation); past it :class:`DeadlineExceeded` is raised.
    """
    if deadline is not None and time.perf_counter() > deadline:
        raise DeadlineExceeded("deadline passed before a best response")
    M = problem.M
    U_init = np.ascontiguousarray(U_init, dtype=np.float64)
    U_other = np.ascontiguousarray(U_other, dtype=np.float64)
    if response is not None and who != LEADER:
        raise ValueError("response: only the leader's best response can anticipate the follower")
    if backend == "numba":
        if response is None:
            J, UL_ref, UF_ref = _EMPTY_J, _EMPTY_U, _EMPTY_U
        else:
            J, UL_ref, UF_ref = (np.ascontiguousarray(a, dtype=np.float64) for a in response)
        U_out = np.empty((M, 2))
        info = np.empty(4)
        _lbfgs_best_response(who, x0L, x0F, U_init, U_other, (J, UL_ref, UF_ref), problem.dyn(), problem.car(who),
                             problem._tv[who], problem.scene(), (*problem.bounds[who], problem.accel_ceiling[who], *problem.steer_window[who]),
                             (int(max_iter), int(memory), float(ftol), float(gtol)), U_out, info)
        problem.n_evals += int(info[2])
        return BestResponse(controls=U_out, value=float(info[0]), iterations=int(info[1]), n_evals=int(info[2]),
                            converged=bool(info[3] > 0.5), message="")
    if backend != "scipy":
        raise ValueError(f"backend: expected 'numba' or 'scipy', got {backend!r}")
    if response is None:
        fun = reward_fn(problem, who, x0L, x0F, U_other)
    else:
        fun = _surrogate(problem, x0L, x0F, response[1], response[2], response[0])
    lo, hi = problem.bounds[who]
    return maximise(fun, U_init, lo, hi, max_iter=max_iter, ftol=ftol, gtol=gtol, deadline=deadline,
                    accel_ceiling=problem.accel_ceiling[who], steer_window=problem.steer_window[who])


_EMPTY_J = np.zeros((0, 0))
_EMPTY_U = np.zeros((0, 2))


# ------------------------------------------------------------------------------ influence
def response_jacobian(problem: TacticalProblem, x0L: np.ndarray, x0F: np.ndarray, UL: np.ndarray, UF: np.ndarray,
                      h: float = 1e-6) -> np.ndarray:
    """``J = dU_F*/dU_L`` (2M, 2M) at a follower optimum ``UF`` (module docstring); one compiled
    call (:func:`hgtp_sumo.tactical.lbfgs._response_jacobian`, 4 * 2M gradient evaluations)."""
    n = 2 * problem.M
    J = np.empty((n, n))
    _lbfgs_response_jacobian(np.ascontiguousarray(x0L, dtype=np.float64), np.ascontiguousarray(x0F, dtype=np.float64),
                             np.ascontiguousarray(UL, dtype=np.float64), np.ascontiguousarray(UF, dtype=np.float64),
                             problem.dyn(), problem.car(FOLLOWER), problem._tv[FOLLOWER], problem.scene(),
                             problem.bounds[FOLLOWER], float(h), J)
    problem.n_evals += 4 * n
    return J


def influence_gradient(problem: TacticalProblem, x0L: np.ndarray, x0F: np.ndarray, UL: np.ndarray, UF: np.ndarray,
                       h: float = 1e-6) -> InfluenceGradient:
    """The leader's gradient through the follower's best response at (UL, UF*), see module docstring."""
    t0 = time.perf_counter()
    M = problem.M
    UL = np.ascontiguousarray(UL, dtype=np.float64)
    UF = np.ascontiguousarray(UF, dtype=np.float64)
    gL = np.zeros((M, 2))
    gF = np.zeros((M, 2))
    problem.reward_grad(LEADER, x0L, UL, x0F, UF, gL, gF)
    direct, g_other = gL.copy(), gF.copy()
    J = response_jacobian(problem, x0L, x0F, UL, UF, h)
    total = direct + to_plan(J.T @ to_vector(g_other), M)
    return InfluenceGradient(total=total, direct=direct, jacobian=J, wall_s=time.perf_counter() - t0)


# ------------------------------------------------------------------------------ the game
def iterated_best_response(problem: TacticalProblem, x0L: np.ndarray, x0F: np.ndarray, UL0: np.ndarray,
                           UF0: np.ndarray, *, rounds: int = 3, tol: float = 1e-3, influence: bool = False,
                           influence_h: float = 1e-6, max_iter: int = 30, ftol: float = 1e-9, gtol: float = 1e-6,
                           deadline: float | None = None, backend: str = "numba", memory: int = 8) -> GameSolution:
    """IBR between the leader's plan and the follower's (module docstring); starts from UL0, UF0.
    ``memory``: the numba L-BFGS's number of stored (s, y) pairs."""
    kw = dict(max_iter=max_iter, ftol=ftol, gtol=gtol, deadline=deadline, backend=backend, memory=memory)
    UL = np.array(UL0, dtype=np.float64)
    UF = np.array(UF0, dtype=np.float64)
    it = ne = 0
    moved = 0
    converged = False
    infl_s = 0.0
    vL = vF = np.nan
    r = 0
    dL = np.inf
    leader_converged = False
    for r in range(1, rounds + 1):
        brF = best_response(problem, FOLLOWER, x0L, x0F, UF, UL, **kw)
        dF = float(np.max(np.abs(brF.controls - UF)))
        UF = brF.controls
        vF = brF.value
        it += brF.iterations
        ne += brF.n_evals
        if r > 1 and dF < tol and leader_converged and not influence:
            # The leader's plan is already its (converged) best response to a follower plan
            # that did not move: the game is solved without re-solving the leader.
            dL = 0.0
            converged = True
            break
        if influence:
            t0 = time.perf_counter()
            J = response_jacobian(problem, x0L, x0F, UL, UF, influence_h)
            infl_s += time.perf_counter() - t0
            brL = best_response(problem, LEADER, x0L, x0F, UL, UF, response=(J, UL.copy(), UF.copy()), **kw)
        else:
            brL = best_response(problem, LEADER, x0L, x0F, UL, UF, **kw)
        dL = float(np.max(np.abs(brL.controls - UL)))
        UL = brL.controls
        vL = brL.value
        leader_converged = brL.converged
        it += brL.iterations
        ne += brL.n_evals
        if dL < tol and dF < tol:
            converged = True
            break
        moved += 1
    if dL >= tol:
        # Keep the prediction a best response to the plan that is returned.
        brF = best_response(problem, FOLLOWER, x0L, x0F, UF, UL, **kw)
        UF = brF.controls
        vF = brF.value
        it += brF.iterations
        ne += brF.n_evals
    if influence:
        vL = _leader_value(problem, x0L, x0F, UL, UF)
    return GameSolution(UL, UF, float(vL), float(vF), moved if converged else r, r, converged, it, ne, infl_s)


def nested_best_response(problem: TacticalProblem, x0L: np.ndarray, x0F: np.ndarray, UL0: np.ndarray,
                         UF0: np.ndarray, *, influence: bool = False, influence_h: float = 1e-6, max_iter: int = 30,
                         inner_max_iter: int = 20, ftol: float = 1e-9, gtol: float = 1e-6,
                         deadline: float | None = None, backend: str = "numba", memory: int = 8) -> GameSolution:
    """The authors' nested form: the follower's best response inside every leader evaluation.

    The outer maximisation is scipy L-BFGS-B (its objective is not a kernel); the inner best
    responses use ``backend``."""
    M = problem.M
    gL = np.zeros((M, 2))
    gF = np.zeros((M, 2))
    inner = {"UF": np.array(UF0, dtype=np.float64), "it": 0, "ne": 0, "infl": 0.0}

    def fun(U: np.ndarray) -> tuple[float, np.ndarray]:
        br = best_response(problem, FOLLOWER, x0L, x0F, inner["UF"], U, max_iter=inner_max_iter,
                           ftol=ftol, gtol=gtol, deadline=deadline, backend=backend, memory=memory)
        inner["UF"] = br.controls
        inner["it"] += br.iterations
        inner["ne"] += br.n_evals
        val = problem.reward_grad(LEADER, x0L, U, x0F, br.controls, gL, gF)
        g = gL.copy()
        if influence:
            t0 = time.perf_counter()
            J = response_jacobian(problem, x0L, x0F, U, br.controls, influence_h)
            g += to_plan(J.T @ to_vector(gF), M)
            inner["infl"] += time.perf_counter() - t0
        return val, g

    brL = maximise(fun, np.asarray(UL0, dtype=np.float64), *problem.bounds[LEADER], max_iter=max_iter,
                   ftol=ftol, gtol=gtol, deadline=deadline, accel_ceiling=problem.accel_ceiling[LEADER],
                   steer_window=problem.steer_window[LEADER])
    brF = best_response(problem, FOLLOWER, x0L, x0F, inner["UF"], brL.controls, max_iter=inner_max_iter,
                        ftol=ftol, gtol=gtol, deadline=deadline, backend=backend)
    vL = _leader_value(problem, x0L, x0F, brL.controls, brF.controls)
    return GameSolution(brL.controls, brF.controls, vL, brF.value, 1, 1, brL.converged,
                        brL.iterations + inner["it"] + brF.iterations, brL.n_evals + inner["ne"] + brF.n_evals,
                        inner["infl"])


def _surrogate(problem: TacticalProblem, x0L, x0F, UL_ref: np.ndarray, UF_ref: np.ndarray, J: np.ndarray) -> RewardFn:
    """Leader reward with the follower's first-order response ``UF_ref + J (U - UL_ref)``."""
    M = problem.M
    gL = np.zeros((M, 2))
    gF = np.zeros((M, 2))
    zL_ref = to_vector(UL_ref)
    zF_ref = to_vector(UF_ref)

    def fun(U: np.ndarray) -> tuple[float, np.ndarray]:
        UF = to_plan(zF_ref + J @ (to_vector(U) - zL_ref), M)
        val = problem.reward_grad(LEADER, x0L, U, x0F, UF, gL, gF)
        return val, gL + to_plan(J.T @ to_vector(gF), M)

    return fun


def _leader_value(problem: TacticalProblem, x0L, x0F, UL, UF) -> float:
    M = problem.M
    return float(problem.reward_grad(LEADER, x0L, np.ascontiguousarray(UL), x0F, np.ascontiguousarray(UF),
                                     np.zeros((M, 2)), np.zeros((M, 2)), False))
