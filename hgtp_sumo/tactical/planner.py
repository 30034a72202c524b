"""The receding-horizon tactical planner: multi-start game solves, warm start, deadline, fallback.

One :meth:`TacticalPlanner.plan` call is one replan of the AV (the leader): for every configured
initialisation of the leader's plan (``inits``) it solves the two-car game from that start (IBR
or the nested form, :mod:`hgtp_sumo.tactical.solve`) and keeps the solution with the best leader
reward (``keep: last``: the last one's, as the authors' code did). Schemes of several plans
(``lsr``, ``maintain_speed_lsr``) are expanded by :func:`~hgtp_sumo.tactical.inits.expand_inits`.
The follower's start is ``follower_init`` (default: its previous prediction shifted by one step);
a scheme of several plans there solves every (leader start, follower start) pair, leader outer
(the authors' ``NestedMaximizer``). The follower's controls are bounded by
``follower_bounds`` when given (else the vehicle's bounds).
Both solutions are kept as the next replan's warm start; the follower's is keyed by the partner's
vehicle id, so a partner switch never seeds one car's plan with another's.

The problem is a scene (:mod:`hgtp_sumo.scene`): ego + partner + K others. The others' predicted
states enter both cars' rewards (:meth:`TacticalProblem.set_others`); without a partner
(:meth:`TacticalPlanner.plan_scene` of a scene without one, or ``plan(x, None)``) the leader
drives alone: one best response per initialisation with no pair terms and no terminal value, and
the result's follower plan is NaN (there is no phantom car). :meth:`TacticalPlanner.respond` is the
follower's side: a best response to a *known* leader plan (the ``optimizer`` human model), from
each of ``respond_inits``, the best kept.

Every replan has a wall-time ``deadline_s``. When the solver raises, returns a non-finite
objective or plan, or the deadline passes (inside the solve or by the end of it), the result is
the safe fallback of :mod:`hgtp_sumo.tactical.fallback` with ``fallback=True`` and the reason.

A vehicle's own speeds (:meth:`TacticalPlanner.set_speed_limits`, :mod:`hgtp_sumo.tactical.speed_limits`):
its top speed bounds the leader's plan (the solver's acceleration bound and the kept plan's
projection), and each car's goal speed follows the limit of the lane it is in at every replan.
Without them (the default) the goal speeds are the settings' and the speed is unbounded.
:meth:`TacticalPlanner.fence_next` keeps the next replan's plan out of the lanes beyond a lateral
fence (a lane change the safety envelope refused), and :meth:`TacticalPlanner.limit_next_speed`
bounds the speed the next replan's plan reaches after its
first steps (the safety envelope's longitudinal bound for the step it checks: the plan then keeps
the following distance the envelope asks for), by an acceleration ceiling of those steps in the
solve and the same projection of the kept plan.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..config.tactical import TacticalConfig
from ..dynamics import lift_state, rollout
from ..road import Road
from ..types import ReplanInfo
from .fallback import fallback_plan
from .inits import expand_inits, initial_plan
from .problem import FOLLOWER, LEADER, TacticalProblem, TerminalValue
from .terms import RP_ACCEL_HOLD, RP_STEER_REF, RP_W_TERMINAL, lanes_along, route_lookahead_m
from .solve import DeadlineExceeded, GameSolution, best_response, iterated_best_response, nested_best_response
from .lane_end_approach import approach_top_mps
from . import speed_limits
from .speed_limits import TOP_DECEL_MPS2, GoalSpeedRule, accel_cap_mps2, cap_plan_speed
from .steer_bound import REACH_PAD_M, max_curvature_ahead, steer_bound_rad, steer_ref_rad, steer_window_rad


@dataclass(frozen=True)
class PlanResult:
    """Outcome of one replan.

    Plans of both cars: controls (M, 2) ``[steer_rad, accel_mps2]`` and states (M+1, nx) from the
    current states. ``who`` is the planning car (LEADER for :meth:`TacticalPlanner.plan`,
    FOLLOWER for :meth:`TacticalPlanner.respond`); ``objective``/``terms`` are its reward and
    per-term breakdown, ``other_objective``/``other_terms`` the other car's. ``iterations`` and
    ``n_evals`` are totals over all L-BFGS-B calls, ``rounds`` the IBR rounds of the kept
    solution, ``init`` the name of its initialisation, ``wall_s`` the replan's wall time,
    ``influence_s`` the part spent on the influence term.
    """

    who: int
    leader_controls: np.ndarray
    leader_states: np.ndarray
    follower_controls: np.ndarray
    follower_states: np.ndarray
    objective: float
    terms: dict[str, float]
    other_objective: float
    other_terms: dict[str, float]
    iterations: int
    rounds: int
    converged: bool
    wall_s: float
    fallback: bool = False
    reason: str = ""
    init: str = ""
    n_evals: int = 0
    influence_s: float = 0.0
    per_init: dict[str, float] = field(default_factory=dict)
    #: The partner's vehicle id (None: no id given, or no partner -- see ``alone``).
    partner: str | None = None
    #: True: there was no partner; the follower plan and states are NaN.
    alone: bool = False
    #: How many predicted other cars were in the rewards.
    n_others: int = 0

    def replan_info(self) -> ReplanInfo:
        """The diagnostics record of :mod:`hgtp_sumo.types` for the episode log."""
        return ReplanInfo(wall_ms=1e3 * self.wall_s, iterations=self.iterations, converged=self.converged,
                          fallback=self.fallback, reason=self.reason, objective=self.objective,
                          partner=self.partner or "")


class TacticalPlanner:
    """Tactical planner of one car against one other car on ``road`` (see module docstring).

    ``terminal`` (a :class:`TerminalValue`, e.g. ``TerminalValue.from_table(value_table)``) adds
    the strategic terminal term to both cars' rewards, scaled by their ``terminal_scale``.
    ``inject_nan`` is a fault-injection hook for tests and reliability runs: the objective of
    every solve is replaced by NaN, which must end in the fallback.
    """

    def __init__(self, cfg: TacticalConfig, road: Road, terminal: TerminalValue | None = None, warm_up: bool = True):
        self.cfg = cfg
        self.road = road
        self.problem = TacticalProblem.from_config(cfg, road, terminal)
        self.model = self.problem.model
        self.M = cfg.horizon_steps
        self.lane_centers = np.asarray(road.lane_centers_m, dtype=np.float64)
        self._prev_L: np.ndarray | None = None
        self._prev_F: np.ndarray | None = None
        self._prev_F_id: str | None = None  # whose plan _prev_F is (the partner's id)
        self.inject_nan = False
        self._fault = ""
        self._g = (np.zeros((self.M, 2)), np.zeros((self.M, 2)))
        self._bounds = (self.model.control_lo, self.model.control_hi)
        #: Each car's own control bounds (leader, follower), which :meth:`_steer_here` widens.
        self._base_bounds = self.problem.bounds
        #: Each car's own steering reference of its control term [rad], which :meth:`_steer_here` widens.
        self._base_steer_refs = tuple(float(self.problem.rp[who][RP_STEER_REF]) for who in (LEADER, FOLLOWER))
        #: The leader's top speed [m/s] and each car's goal-speed rule (None: the settings' goal).
        self.max_speed_mps = math.inf
        #: This replan's top speed of the leader [m/s]: ``max_speed_mps``, and its goal rule's top
        #: speed at its position (:meth:`GoalSpeedRule.top_mps`).
        self._top_mps = math.inf
        self.goal_rules: tuple[GoalSpeedRule | None, GoalSpeedRule | None] = (None, None)
        #: The next replan's speed limit [m/s] and when it applies [s] (:meth:`limit_next_speed`),
        #: this replan's ``(steps, limit)`` (None: none) and whether the problem holds a ceiling.
        self._next_limit = (math.inf, 0.0)
        self._first_cap: tuple[int, float] | None = None
        self._ceiling_set = False
        #: The next replan's lateral fence ``(lo, hi)`` [m] of the leader (:meth:`fence_next`), and
        #: whether this replan's lanes are fenced; the straight road's lanes, restored after a fence.
        self._next_fence = (-math.inf, math.inf)
        self._fenced = False
        p = self.problem
        self._lanes0 = (p.lane_cs[LEADER], p.gains[LEADER], p.edges[LEADER][:, 0].copy(), p.edges[LEADER][:, 1].copy())
        self._capped_bounds = False  # the leader's bound of this replan holds a top-speed cap
        if warm_up:
            self.warm_up()

    def warm_up(self) -> None:
        """Compile (or load from numba's cache) every kernel a replan uses, outside any deadline,
        so that the first real replan is not a JIT-induced overrun."""
        x = lift_state(self.model, np.array([0.0, self.lane_centers[0], 0.0, 20.0]))
        y = lift_state(self.model, np.array([30.0, self.lane_centers[-1], 0.0, 20.0]))
        Z = np.zeros((self.M, 2))
        sc = self.cfg.solver
        for who in (LEADER, FOLLOWER):
            best_response(self.problem, who, x, y, Z, Z, max_iter=1, backend=sc.backend)
        if sc.influence:
            iterated_best_response(self.problem, x, y, Z, Z, rounds=1, influence=True, max_iter=1, backend=sc.backend)
        self.problem.evaluate(LEADER, x, Z, y, Z)
        if self.problem.others.shape[0] > 0:  # the scene's others and the no-partner game
            self.problem.set_others(np.repeat(rollout(self.model, y, Z, self.cfg.dt_s)[None, :, :4], 1, axis=0))
            self.problem.set_pair(False)
            best_response(self.problem, LEADER, x, x, Z, Z, max_iter=1, backend=sc.backend)
            self.problem.set_pair(True)
            self.problem.set_others(None)
        fallback_plan(self.model, x, self.M, self.cfg.dt_s, self.lane_centers, self.cfg.fallback, self.problem.curvature)
        speed_limits.warm_up_kernels(self.road)  # the goal-speed rules' lane queries along the route
        self.problem.n_evals = 0

    def inject_fault(self, kind: str) -> None:
        """One-shot fault for the next replan: ``"nan"`` (the objective is NaN), ``"raise"`` (the
        solver raises) or ``"overrun"`` (the solver stalls past the deadline). Each must end in
        the fallback with its reason."""
        if kind not in ("nan", "raise", "overrun"):
            raise ValueError(f"kind: expected 'nan', 'raise' or 'overrun', got {kind!r}")
        self._fault = kind

    def _take_fault(self, deadline: float) -> bool:
        """Apply a pending one-shot fault; True when the solve must return NaN."""
        kind, self._fault = self._fault, ""
        if kind == "raise":
            raise RuntimeError("injected solver failure")
        if kind == "overrun":
            time.sleep(max(deadline - time.perf_counter(), 0.0) + 1e-3)
        return kind == "nan" or self.inject_nan

    def set_speed_limits(self, max_speed_mps: float = math.inf, leader_goal: GoalSpeedRule | None = None,
                         follower_goal: GoalSpeedRule | None = None) -> None:
        """The leader's top speed ``max_speed_mps`` [m/s] (a hard bound of its plans) and the
        goal-speed rules of the leader and the follower (None: the settings' fixed goal speed);
        :mod:`hgtp_sumo.tactical.speed_limits`."""
        if not max_speed_mps > 0.0:
            raise ValueError(f"max_speed_mps: expected > 0, got {max_speed_mps!r}")
        self.max_speed_mps = float(max_speed_mps)
        self._top_mps = self.max_speed_mps
        self.goal_rules = (leader_goal, follower_goal)

    def limit_next_speed(self, speed_mps: float, within_s: float) -> None:
        """In the next replan only, the leader's plan is at most ``speed_mps`` [m/s] fast
        ``within_s`` [s] from now (a multiple of ``dt_s``; ``inf``: no limit): its acceleration
        over those first steps is bounded in the solve (``TacticalProblem.set_accel_ceiling``) and
        the kept plan projected onto the limit; the rest of the plan is free (a lane change
        planned behind a slower car may speed up once out of its lane)."""
        if not speed_mps >= 0.0:
            raise ValueError(f"speed_mps: expected >= 0, got {speed_mps!r}")
        if not (math.isfinite(within_s) and within_s > 0.0):
            raise ValueError(f"within_s: expected a finite value > 0, got {within_s!r}")
        self._next_limit = (float(speed_mps), float(within_s))

    def fence_next(self, lo_m: float, hi_m: float) -> None:
        """In the next replan only, the leader's lane and edge terms see no lane outside
        ``[lo_m, hi_m]`` [m] (gain 0) and road edges no wider than it (-inf/inf: no fence on that
        side): the plan keeps out of the lanes beyond, as out of a lane that is not offered
        (:func:`~hgtp_sumo.tactical.terms.lanes_for_car`)."""
        if not lo_m < hi_m:
            raise ValueError(f"fence: expected lo_m < hi_m, got {lo_m!r}, {hi_m!r}")
        self._next_fence = (float(lo_m), float(hi_m))

    def _fence_here(self) -> None:
        """This replan's lateral fence of the leader (:meth:`fence_next`; none without one)."""
        lo, hi = self._next_fence
        self._next_fence = (-math.inf, math.inf)
        prob = self.problem
        if self._fenced and self.road.is_straight:  # its lanes are set once: restore them
            prob.set_lanes(LEADER, *self._lanes0)
        self._fenced = False
        if lo == -math.inf and hi == math.inf:
            return
        C, G, E = prob.lane_cs[LEADER], prob.gains[LEADER], prob.edges[LEADER]
        G = np.where((C < lo) | (C > hi), 0.0, G)
        prob.set_lanes(LEADER, C, G, np.maximum(E[:, 0], lo), np.minimum(E[:, 1], hi))
        self._fenced = True

    def reset(self) -> None:
        """Forget the warm starts (start of an episode)."""
        self._prev_L = None
        self._prev_F = None
        self._prev_F_id = None

    def set_leader_warm_start(self, controls: np.ndarray) -> None:
        """Replace the leader's warm start by ``controls`` (K, 2) ``[steer, accel]`` -- padded with
        the last row or cut to M and clipped to the model's bounds -- e.g. the response plan that
        the safety envelope executed instead of this planner's last plan."""
        U = np.asarray(controls, dtype=np.float64)
        if U.ndim != 2 or U.shape[1] != 2 or U.shape[0] == 0 or not np.isfinite(U.sum()):
            raise ValueError(f"controls: expected a finite (K, 2) array, got shape {U.shape}")
        if U.shape[0] < self.M:
            U = np.vstack([U, np.repeat(U[-1:], self.M - U.shape[0], axis=0)])
        lo, hi = self._bounds
        self._prev_L = np.minimum(np.maximum(U[: self.M], lo), hi)

    @property
    def previous_plans(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        """The warm starts ``(leader (M, 2), follower (M, 2))`` kept from the last replan."""
        return self._prev_L, self._prev_F

    # ---------------------------------------------------------------------------- leader
    def plan_scene(self, scene, shift: int = 1) -> PlanResult:
        """One replan of the leader in a :class:`~hgtp_sumo.scene.model.Scene` (its ``self`` is
        the leader): the game with its partner (or alone without one) and its others'
        predictions in both cars' rewards."""
        return self.plan(scene.self_state, scene.partner_state, shift, partner_id=scene.partner_id,
                         others=scene.predictions)

    def plan(self, x_leader: np.ndarray, x_follower: np.ndarray | None, shift: int = 1, *,
             partner_id: str | None = None, others: np.ndarray | None = None) -> PlanResult:
        """One replan of the leader from states ``[s, d, psi, v]`` (4,) (or the model's nx).

        ``x_follower`` None: no partner, the leader drives alone. ``shift``: steps elapsed since
        the previous replan (for the shifted warm start). ``partner_id`` keys the follower's warm
        start. ``others`` (K, M+1, 4): predicted states of other cars (None: none).
        """
        t0 = time.perf_counter()
        self.problem.set_others(others)
        if x_follower is None:
            return self._plan_alone(x_leader, shift, t0)
        sc = self.cfg.solver
        deadline = t0 + sc.deadline_s
        xL, xF = self._states(x_leader, x_follower)
        self._lanes_here(xL, xF)
        self._fence_here()
        self._speeds_here(xL, xF)
        prev_F = self._prev_F if self._prev_F_id == partner_id else None
        it = ne = 0
        infl = 0.0
        best: GameSolution | None = None
        last: GameSolution | None = None
        best_name = last_name = ""
        per_init: dict[str, float] = {}
        reason = ""
        if not np.isfinite(xF).all():
            reason = "non-finite state of the other car"
        else:
            try:
                poisoned = self._take_fault(deadline)
                f_names = expand_inits((sc.follower_init,))
                UF0s = [initial_plan(f, self.model, self.M, xF, prev_F, shift) for f in f_names]
                pairs = [(lname, j) for lname in expand_inits(sc.inits) for j in range(len(f_names))]
                for lname, j in pairs:
                    # One follower initialisation: the leader's name; several: "leader/follower".
                    name = lname if len(f_names) == 1 else f"{lname}/{f_names[j]}"
                    UL0 = initial_plan(lname, self.model, self.M, xL, self._prev_L, shift)
                    sol = self._solve_game(xL, xF, UL0, UF0s[j], deadline, poisoned)
                    it += sol.iterations
                    ne += sol.n_evals
                    infl += sol.influence_s
                    per_init[name] = sol.leader_value
                    ok = math.isfinite(sol.leader_value) and np.isfinite(sol.leader_controls).all() \
                        and np.isfinite(sol.follower_controls).all()
                    if ok and (best is None or sol.leader_value > best.leader_value):
                        best, best_name = sol, name
                    if ok:
                        last, last_name = sol, name
                if best is None:
                    reason = "non-finite objective or plan from every initialisation"
            except DeadlineExceeded:
                reason = f"deadline of {1e3 * sc.deadline_s:.1f} ms passed during the solve"
            except Exception as exc:  # any solver failure -> the safe fallback, with its reason
                reason = f"solver error: {type(exc).__name__}: {exc}"
        reason = reason or _overrun(t0, sc.deadline_s)
        if reason:
            return self._fallback(LEADER, xL, xF, reason, t0, it, ne, partner_id=partner_id)
        assert best is not None and last is not None
        # keep = "last" (the authors' code): the last initialisation's leader plan is executed, the
        # prediction of the follower stays her response to the best one.
        run, run_name = (last, last_name) if sc.keep == "last" else (best, best_name)
        UL = self._first_capped(xL, self._capped(xL, run.leader_controls))
        self._prev_L, self._prev_F, self._prev_F_id = UL, best.follower_controls, partner_id
        r = self._result(LEADER, xL, xF, UL, best.follower_controls, it, run.rounds,
                         run.converged, t0, init=run_name, n_evals=ne, influence_s=infl, per_init=per_init,
                         partner=partner_id, n_others=self.problem.n_others)
        return self._capped_states(r)

    def _plan_alone(self, x_leader: np.ndarray, shift: int, t0: float) -> PlanResult:
        """No partner: the leader's best response from each initialisation, no pair terms, no
        terminal value (the best reward kept; ``keep: last`` as in :meth:`plan`)."""
        sc = self.cfg.solver
        deadline = t0 + sc.deadline_s
        xL, _ = self._states(x_leader, x_leader)
        self._lanes_here(xL, None)
        self._fence_here()
        self._speeds_here(xL, None)
        Z = np.zeros((self.M, 2))
        self._prev_F, self._prev_F_id = None, None
        it = ne = 0
        best = last = None
        best_name = last_name = ""
        per_init: dict[str, float] = {}
        reason = ""
        prob = self.problem
        prob.set_pair(False)
        try:
            poisoned = self._take_fault(deadline)
            for name in expand_inits(sc.inits):
                UL0 = initial_plan(name, self.model, self.M, xL, self._prev_L, shift)
                br = best_response(prob, LEADER, xL, xL, UL0, Z, max_iter=sc.max_iter, ftol=sc.ftol, gtol=sc.gtol,
                                   deadline=deadline, backend=sc.backend, memory=sc.memory)
                it, ne = it + br.iterations, ne + br.n_evals
                v = math.nan if poisoned else br.value
                per_init[name] = v
                if math.isfinite(v) and np.isfinite(br.controls).all():
                    if best is None or v > best.value:
                        best, best_name = br, name
                    last, last_name = br, name
            if best is None:
                reason = "non-finite objective or plan from every initialisation"
        except DeadlineExceeded:
            reason = f"deadline of {1e3 * sc.deadline_s:.1f} ms passed during the solve"
        except Exception as exc:  # any solver failure -> the safe fallback, with its reason
            reason = f"solver error: {type(exc).__name__}: {exc}"
        finally:
            prob.set_pair(True)
        reason = reason or _overrun(t0, sc.deadline_s)
        if reason:
            r = self._fallback(LEADER, xL, xL, reason, t0, it, ne)
            self._prev_F, self._prev_F_id = None, None
            return replace(r, follower_controls=np.full_like(r.follower_controls, np.nan),
                           follower_states=np.full_like(r.follower_states, np.nan), alone=True, n_others=prob.n_others)
        assert best is not None and last is not None
        run, run_name = (last, last_name) if sc.keep == "last" else (best, best_name)
        UL = np.ascontiguousarray(self._first_capped(xL, self._capped(xL, run.controls)))
        self._prev_L = UL
        g1, g2 = self._g
        prob.set_pair(False)
        try:
            v = prob.reward_grad(LEADER, xL, UL, xL, Z, g1, g2, False)
            terms = prob.terms_dict()
            XL = prob._XL.copy()
        finally:
            prob.set_pair(True)
        return self._capped_states(PlanResult(
            who=LEADER, leader_controls=UL.copy(), leader_states=XL, follower_controls=np.full((self.M, 2), np.nan),
            follower_states=np.full_like(XL, np.nan), objective=float(v), terms=terms, other_objective=math.nan,
            other_terms={}, iterations=it, rounds=1, converged=run.converged, wall_s=time.perf_counter() - t0,
            init=run_name, n_evals=ne, per_init=per_init, alone=True, n_others=prob.n_others,
        ))

    def _solve_game(self, xL, xF, UL0, UF0, deadline, poisoned=False) -> GameSolution:
        sc = self.cfg.solver
        if poisoned:
            return GameSolution(UL0, UF0, math.nan, math.nan, 0, 0, False, 0, 0, 0.0)
        if sc.method == "nested":
            return nested_best_response(self.problem, xL, xF, UL0, UF0, influence=sc.influence,
                                        influence_h=sc.influence_fd_step, max_iter=sc.max_iter,
                                        inner_max_iter=sc.inner_max_iter, ftol=sc.ftol, gtol=sc.gtol, deadline=deadline,
                                        memory=sc.memory,
                                        backend=sc.backend)
        return iterated_best_response(self.problem, xL, xF, UL0, UF0, rounds=sc.ibr_rounds, tol=sc.ibr_tol,
                                      influence=sc.influence, influence_h=sc.influence_fd_step, max_iter=sc.max_iter,
                                      ftol=sc.ftol, gtol=sc.gtol, deadline=deadline, backend=sc.backend,
                                      memory=sc.memory)

    # -------------------------------------------------------------------------- follower
    def respond(self, x_leader: np.ndarray, x_follower: np.ndarray, leader_controls: np.ndarray,
                shift: int = 1, *, others: np.ndarray | None = None) -> PlanResult:
        """Best response of the follower to the leader's known plan ``leader_controls`` (M, 2);
        ``others`` (K, M+1, 4): predicted states of other cars in her reward (None: none)."""
        t0 = time.perf_counter()
        self.problem.set_others(others)
        sc = self.cfg.solver
        deadline = t0 + sc.deadline_s
        xL, xF = self._states(x_follower=x_follower, x_leader=x_leader)
        self._lanes_here(xL, xF)
        self._holding_here(xL, xF)
        UL = np.ascontiguousarray(leader_controls, dtype=np.float64)
        if UL.shape != (self.M, 2):
            raise ValueError(f"leader_controls: expected shape ({self.M}, 2), got {UL.shape}")
        reason = ""
        it = ne = 0
        br = None
        br_name = ""
        if not (np.isfinite(xL).all() and np.isfinite(UL).all()):
            reason = "non-finite state or plan of the other car"
        else:
            try:
                if self._take_fault(deadline):
                    raise ArithmeticError("injected NaN")
                for name in expand_inits(sc.respond_inits):
                    U0 = initial_plan(name, self.model, self.M, xF, self._prev_F, shift)
                    sol = best_response(self.problem, FOLLOWER, xL, xF, U0, UL, max_iter=sc.max_iter, ftol=sc.ftol,
                                        gtol=sc.gtol, deadline=deadline, backend=sc.backend, memory=sc.memory)
                    it, ne = it + sol.iterations, ne + sol.n_evals
                    if (math.isfinite(sol.value) and np.isfinite(sol.controls).all()
                            and (br is None or sol.value > br.value)):
                        br, br_name = sol, name
                if br is None:
                    reason = "non-finite objective or plan"
            except DeadlineExceeded:
                reason = f"deadline of {1e3 * sc.deadline_s:.1f} ms passed during the solve"
            except Exception as exc:  # any solver failure -> the safe fallback, with its reason
                reason = f"solver error: {type(exc).__name__}: {exc}"
        reason = reason or _overrun(t0, sc.deadline_s)
        if reason:
            return self._fallback(FOLLOWER, xF, xL, reason, t0, it, ne, other_controls=UL)
        assert br is not None
        self._prev_F = br.controls
        return self._result(FOLLOWER, xL, xF, UL, br.controls, it, 1, br.converged, t0, init=br_name, n_evals=ne,
                            n_others=self.problem.n_others)

    # ---------------------------------------------------------------------------- helpers
    def _holding_here(self, xL: np.ndarray, xF: np.ndarray | None) -> None:
        """Each car's speed-holding acceleration of this replan [m/s^2] where it has
        ``control_holds_speed``: the model's drag at its speed now, ``drag_per_m * v0^2``."""
        for who, x, car in ((LEADER, xL, self.cfg.leader), (FOLLOWER, xF, self.cfg.follower)):
            if car.control_holds_speed and x is not None and math.isfinite(float(x[3])):
                self.problem.rp[who][RP_ACCEL_HOLD] = self.model.drag_per_m * float(x[3]) ** 2

    def _speeds_here(self, xL: np.ndarray, xF: np.ndarray | None) -> None:
        """This replan's goal speeds (each car's rule at its own position) and the leader's
        acceleration bound under its top speed (:mod:`hgtp_sumo.tactical.speed_limits`)."""
        for who, x in ((LEADER, xL), (FOLLOWER, xF)):
            rule = self.goal_rules[who]
            if rule is not None and x is not None and np.isfinite(x[:4]).all():
                self.problem.set_goal_speed(who, rule.goal_mps(self.road, float(x[0]), float(x[1]), float(x[3])))
        self._holding_here(xL, xF)
        if self.problem.curvature is not None:
            self._steer_here(xL, xF)
        self._top_mps = self.max_speed_mps
        rule = self.goal_rules[LEADER]
        if rule is not None and np.isfinite(xL[:4]).all():
            self._top_mps = min(self.max_speed_mps, rule.top_mps(self.road, float(xL[0]), float(xL[1]), float(xL[3]),
                                                                       self.cfg.dt_s))
        look = self.cfg.leader.route_lookahead_s
        if look > 0.0 and self.road.lane_route_leaves is not None and np.isfinite(xL[:4]).all():
            top = approach_top_mps(self.road, float(xL[0]), float(xL[1]), route_lookahead_m(float(xL[3]), look))
            if math.isfinite(top):  # never below its speed less TOP_DECEL_MPS2 for one step
                self._top_mps = min(self._top_mps, max(top, float(xL[3]) - TOP_DECEL_MPS2 * self.cfg.dt_s))
        if math.isfinite(self._top_mps):
            lo, hi = self.problem.bounds[LEADER] if self.problem.curvature is not None else self._bounds
            m = self.model
            cap = accel_cap_mps2(float(xL[3]), self._top_mps, self.cfg.dt_s, m.drag_per_m, float(lo[1]), float(hi[1]))
            hi_here = hi.copy()
            hi_here[1] = cap
            self.problem.bounds = ((lo, hi_here), self.problem.bounds[FOLLOWER])
            self._capped_bounds = True
        elif self._capped_bounds and self.problem.curvature is None:  # an earlier replan's cap
            self.problem.bounds = (self._bounds, self.problem.bounds[FOLLOWER])
            self._capped_bounds = False
        self._first_steps_here(xL)

    def _first_steps_here(self, xL: np.ndarray) -> None:
        """The leader's acceleration ceiling of this replan from :meth:`limit_next_speed` (none
        without one): over the first ``n = within_s / dt`` steps the acceleration that ends them at
        the speed limit, never below the model's lower bound."""
        lim, within = self._next_limit
        self._next_limit = (math.inf, 0.0)
        self._first_cap = None
        if not (math.isfinite(lim) and np.isfinite(xL[:4]).all()):
            if self._ceiling_set:
                self.problem.set_accel_ceiling(LEADER, None)
                self._ceiling_set = False
            return
        dt = self.cfg.dt_s
        n = min(max(int(round(within / dt)), 1), self.M)
        v0 = float(xL[3])
        lo = float(self.problem.bounds[LEADER][0][1])
        a = (lim - v0) / (n * dt) + self.model.drag_per_m * v0 * v0
        ceil = np.full(self.M, np.inf)
        ceil[:n] = max(a, lo)
        self.problem.set_accel_ceiling(LEADER, ceil)
        self._ceiling_set = True
        self._first_cap = (n, lim)

    def _first_capped(self, xL: np.ndarray, UL: np.ndarray) -> np.ndarray:
        """The leader's plan ``UL`` with its speed after the first ``n`` steps at most this replan's
        limit (:meth:`limit_next_speed`): the solver's ceiling is exact up to the speed-dependent
        drag of the steps, which this removes (itself when nothing is over)."""
        if self._first_cap is None:
            return UL
        n, lim = self._first_cap
        dt = self.cfg.dt_s
        lo = float(self.problem.bounds[LEADER][0][1])
        U = UL
        for _ in range(3):
            v = float(rollout(self.model, xL, U[:n], dt, self.problem.curvature)[n, 3])
            if v <= lim or np.all(U[:n, 1] <= lo):
                break
            U = np.array(U, dtype=np.float64)
            U[:n, 1] = np.maximum(U[:n, 1] - (v - lim) / (n * dt) - 1e-9, lo)
        return U

    def _steer_here(self, xL: np.ndarray, xF: np.ndarray | None) -> None:
        """Each car's steering bound, per-step steering window and control term's steering
        reference for this replan: its own (no window), widened where the road ahead of it turns
        more than that bound can follow (:mod:`hgtp_sumo.tactical.steer_bound`)."""
        ds, kappa = self.problem.curvature
        M_s = self.M * self.cfg.dt_s
        out = []
        for who, (lo, hi), x in zip((LEADER, FOLLOWER), self._base_bounds, (xL, xF)):
            own = float(hi[0])
            ref = self._base_steer_refs[who]
            window = None
            if x is not None and np.isfinite(x[:4]).all():
                k = max_curvature_ahead(ds, kappa, float(x[0]), abs(float(x[3])) * M_s + REACH_PAD_M)
                b = steer_bound_rad(own, self.model.wheelbase_m, k)
                if b > own:
                    window = steer_window_rad(ds, kappa, float(x[0]), float(x[1]), float(x[3]), self.cfg.dt_s, self.M,
                                              float(lo[1]), float(hi[1]), self.model.wheelbase_m, own, b)
                    lo, hi = lo.copy(), hi.copy()
                    lo[0], hi[0] = -b, b
                    ref = steer_ref_rad(ref, own, b)
            self.problem.rp[who][RP_STEER_REF] = ref
            self.problem.set_steer_window(who, window)
            out.append((lo, hi))
        self.problem.bounds = (out[0], out[1])

    def _widened_steer(self, who: int) -> float | None:
        """Car ``who``'s steering bound of this replan [rad] where :meth:`_steer_here` widened it
        above the model's (None: the model's)."""
        b = float(self.problem.bounds[who][1][0])
        return b if b > max(float(self._base_bounds[who][1][0]), self.model.steer_max_rad) else None

    def _capped(self, xL: np.ndarray, UL: np.ndarray) -> np.ndarray:
        """The leader's plan ``UL`` with no step above its top speed (itself when none is)."""
        if not math.isfinite(self._top_mps):
            return UL
        X = rollout(self.model, xL, UL, self.cfg.dt_s, self.problem.curvature)
        U, _ = cap_plan_speed(self.model, xL, UL, X, self.cfg.dt_s, self._top_mps, self.problem.curvature)
        return U

    def _capped_states(self, r: PlanResult) -> PlanResult:
        """``r`` with the leader's planned speeds clamped to its top speed (the round-off of the
        projection; the plan itself is already capped by :meth:`_capped`)."""
        if not math.isfinite(self._top_mps) or not (r.leader_states[:, 3] > self._top_mps).any():
            return r
        X = r.leader_states.copy()
        X[1:, 3] = np.minimum(X[1:, 3], self._top_mps)
        return replace(r, leader_states=X)

    def _lanes_here(self, xL: np.ndarray, xF: np.ndarray | None) -> None:
        """On a road whose lanes change along s: each car's lane and edge terms use the lanes at
        its own predicted s at each step of the plan (:func:`~hgtp_sumo.tactical.terms.lanes_along`),
        the fallback the lanes at the planning car's s. On every road the value table's lateral
        axes are mapped onto the lanes the game is played on (:func:`table_map`); on the straight
        road that is all (its lanes are the same everywhere). The leader's terminal term is off
        while the partner's lane leads off the leader's route within its route look-ahead
        (``Road.route_leaving``): the table would draw it into that lane. ``xF`` None: no
        partner (the leader's lanes only)."""
        road = self.road
        if not (np.isfinite(xL[0]) and (xF is None or np.isfinite(xF[0]))):
            return
        if self.problem.terminal is not None and xF is not None:
            here = road.lanes_at(float(xL[0]))
            dL, dF = float(xL[1]), float(xF[1])
            # both maps: a mixture (the adaptive planner) may hold 3D and 4D tables
            self.problem.set_lateral_map(*table_map(here, dL, dF, 3), table_map(here, dL, dF, 4)[0])
            look = self.cfg.leader.route_lookahead_s
            if look > 0.0 and road.lane_route_leaves is not None:
                # the table's game is for the partner's lane (its left lane, which its value draws
                # the leader into): where that lane leads off the leader's route within its route
                # look-ahead it is not the leader's game, and the lane terms alone lead it out
                k_h = here.lane_of(dF, clamp=True)
                off = road.route_leaving(float(xL[0]), k_h, route_lookahead_m(float(xL[3]), look))
                self.problem.rp[LEADER][RP_W_TERMINAL] = 0.0 if off else self.cfg.leader.terminal_scale
        if road.is_straight:
            return
        cars = ((LEADER, xL, self.cfg.leader),) + (((FOLLOWER, xF, self.cfg.follower),) if xF is not None else ())
        for who, x, car in cars:
            c, g, lo, hi = lanes_along(road, car, float(x[0]), float(x[3]), float(x[1]), self.M, self.cfg.dt_s)
            self.problem.set_lanes(who, c, g, lo, hi)
        # the fallback keeps the ego among the lanes it drives in (its ramp lane while on one)
        self.lane_centers = np.asarray(road.lanes_near(float(xL[0]), float(xL[1])).centers_m, dtype=np.float64)

    def _states(self, x_leader, x_follower) -> tuple[np.ndarray, np.ndarray]:
        xL = lift_state(self.model, np.asarray(x_leader, dtype=np.float64))
        xF = lift_state(self.model, np.asarray(x_follower, dtype=np.float64))
        return xL, xF

    def _result(self, who, xL, xF, UL, UF, it, rounds, converged, t0, **extra) -> PlanResult:
        # Both cars' rewards and breakdowns of the kept plans (inputs are already checked, so the
        # hot entry of the problem is used rather than evaluate()).
        prob = self.problem
        UL = np.ascontiguousarray(UL, dtype=np.float64)
        UF = np.ascontiguousarray(UF, dtype=np.float64)
        g1, g2 = self._g
        vF = prob.reward_grad(FOLLOWER, xL, UL, xF, UF, g1, g2, False)
        tF = prob.terms_dict()
        vL = prob.reward_grad(LEADER, xL, UL, xF, UF, g1, g2, False)
        tL = prob.terms_dict()
        (v_own, t_own), (v_other, t_other) = ((vL, tL), (vF, tF)) if who == LEADER else ((vF, tF), (vL, tL))
        return PlanResult(
            who=who, leader_controls=UL.copy(), leader_states=prob._XL.copy(), follower_controls=UF.copy(),
            follower_states=prob._XF.copy(), objective=float(v_own), terms=t_own,
            other_objective=float(v_other), other_terms=t_other, iterations=it, rounds=rounds,
            converged=converged, wall_s=time.perf_counter() - t0, **extra,
        )

    def _fallback(self, who, x_self, x_other, reason, t0, it, ne, other_controls=None, partner_id=None) -> PlanResult:
        U, X = fallback_plan(self.model, x_self, self.M, self.cfg.dt_s, self.lane_centers, self.cfg.fallback,
                             self.problem.curvature, self._widened_steer(who))
        if other_controls is None:
            other_controls = initial_plan("keep_speed", self.model, self.M, x_other)
        other_controls = np.asarray(other_controls, dtype=np.float64)
        if np.isfinite(x_other).all() and np.isfinite(other_controls).all():
            Xo = rollout(self.model, x_other, other_controls, self.cfg.dt_s, self.problem.curvature)
        else:
            Xo = np.full_like(X, np.nan)
        if who == LEADER:
            UL, XL, UF, XF = U, X, other_controls, Xo
            self._prev_L, self._prev_F, self._prev_F_id = U, None, None
        else:
            UL, XL, UF, XF = other_controls, Xo, U, X
            self._prev_F = U
        return PlanResult(
            who=who, leader_controls=UL, leader_states=XL, follower_controls=UF, follower_states=XF,
            objective=math.nan, terms={}, other_objective=math.nan, other_terms={}, iterations=it, rounds=0,
            converged=False, wall_s=time.perf_counter() - t0, fallback=True, reason=reason, init="fallback",
            n_evals=ne, partner=partner_id if who == LEADER else None,
        )


def game_pair(lanes, d_leader_m: float, d_follower_m: float, dim: int) -> int:
    """Index of the right lane of the pair of adjacent lanes the strategic game is played on.

    The paper's table describes two lanes with the human's lane the left one (3D: she stays in
    it). Rule: the pair is (human's lane - 1, human's lane); in 4D, when the ego is one lane left
    of her, (human's lane, ego's lane). When the human is in the rightmost lane the pair is
    (0, 1) (3D: she is then in the table's right lane, which the 3D game does not describe).
    Cars further apart than adjacent lanes still play on the pair next to the human.
    """
    k_h = lanes.lane_of(d_follower_m, clamp=True)  # the road package's lane rule
    if dim == 4 and lanes.lane_of(d_leader_m, clamp=True) == k_h + 1:
        return min(k_h, max(lanes.n_lanes - 2, 0))
    return min(max(k_h - 1, 0), max(lanes.n_lanes - 2, 0))


def table_map(lanes, d_leader_m: float, d_follower_m: float, dim: int) -> tuple[float, float]:
    """``(off [m], sign)`` with ``d_table = sign (d - off)``: the value table's two lanes (centres
    0 and one lane width, the human's lane the left one) mapped onto the road's lanes at the
    ego's ``s``.

    3D (the human stays in her lane): her lane is the table's left lane and the lane to her right
    its right lane (``sign`` +1). When she is in the rightmost lane and a lane runs on her left,
    the table is mirrored (``sign`` -1): its right lane is the lane on her left, so the game is
    "pass her there, or get into her lane ahead of her" -- what the table describes, on the side
    where it can happen (the table's lane preference then favours her lane over the passing one,
    its left-lane bonus being hers). Without the mirror the ego behind a partner in the right lane
    saw the lane on her left as off the road (route roads), or her in the left lane (the straight
    road, whose map was the road's own lanes): it stayed behind her. One lane only: no mirror.
    4D: the pair of adjacent lanes :func:`game_pair`, ``sign`` +1.
    """
    if dim == 3:
        k = lanes.lane_of(d_follower_m, clamp=True)
        if k == 0 and lanes.n_lanes > 1:
            return lanes.centers_m[0] + lanes.widths_m[0], -1.0
        return lanes.centers_m[k] - lanes.widths_m[k], 1.0
    return lanes.centers_m[game_pair(lanes, d_leader_m, d_follower_m, dim)], 1.0


def terminal_from_table(table) -> TerminalValue:
    """Shorthand for :meth:`TerminalValue.from_table` (a strategic ``ValueTable``)."""
    return TerminalValue.from_table(table)


__all__ = ["PlanResult", "TacticalPlanner", "game_pair", "table_map", "terminal_from_table"]


def _overrun(t0: float, deadline_s: float) -> str:
    """The fallback reason when a solve that started at ``t0`` ran past ``deadline_s``, else ''."""
    wall = time.perf_counter() - t0
    return f"deadline overrun: {1e3 * wall:.1f} ms > {1e3 * deadline_s:.1f} ms" if wall > deadline_s else ""
