"""The two-car tactical problem: both cars' rewards of a pair of plans, with exact gradients.

Notation: leader ``L`` (the AV) and follower ``F`` (its model of the human); plans are control
sequences ``U_L, U_F`` of shape (M, 2), rolled out from ``x0_L, x0_F`` by the bicycle model of
:mod:`hgtp_sumo.dynamics` into states (M+1, nx). The reward of car ``i`` (``who``)::

    R_i(U_L, U_F) = sum_{k=1..M} r_i(x_k^i, x_k^j) + sum_{k=0..M-1} c_i(u_k^i)
                    + [table given] scale_i * V_i(g(x_M^L, x_M^F))

``V_i`` is one strategic table (:class:`TerminalValue`) or a weighted mixture of several, each on
its own strategic-state projection (:class:`MixtureTerminalValue`: the adaptive planner's belief).

(terms in :mod:`hgtp_sumo.tactical.terms`). Its gradients with respect to *both* plans come from
one adjoint pass per car through the step Jacobians (``dynamics._vjp``): exact, so the solvers
use them directly and the influence term differentiates them once more.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..config.tactical import TacticalConfig
from ..dynamics import VehicleModel, _rollout_ws, _vjp, with_curvature
from ..road import Road
from .terms import (
    N_TERMS, RP_EDGE_HI, RP_EDGE_LO, RP_V_GOAL, RP_LAT_OFFSET_3D, RP_LAT_OFFSET_4D, RP_LAT_SIGN_3D, RP_W_TERMINAL, TERM_NAMES, _control_reward, _others_reward,
    _state_reward, _terminal_reward, pack_reward,
)

LEADER, FOLLOWER = 0, 1


@njit(cache=True)
def _work(M, nx):
    """Scratch of :func:`_objective_ws` for horizon M and state size nx, one tuple::

        (XL, XF (M+1, nx) rollouts, AL, BL, AF, BF (M, nx, nx) / (M, nx, 2) step Jacobians,
         gXL, gXF (M+1, nx) state gradients, terms (N_TERMS,),
         f (nx,), Fx (nx, nx), Fu (nx, 2), T (nx, nx), gc (M, 2), lam (nx,), tmp (nx,))
    """
    return (np.empty((M + 1, nx)), np.empty((M + 1, nx)), np.empty((M, nx, nx)), np.empty((M, nx, 2)),
            np.empty((M, nx, nx)), np.empty((M, nx, 2)), np.empty((M + 1, nx)), np.empty((M + 1, nx)),
            np.zeros(N_TERMS), np.empty(nx), np.empty((nx, nx)), np.empty((nx, 2)), np.empty((nx, nx)),
            np.empty((M, 2)), np.empty(nx), np.empty(nx))


def _rows(a) -> np.ndarray:
    """``a`` (n,) or (R, n) as a C-contiguous float64 (R, n) array."""
    a = np.asarray(a, dtype=np.float64)
    return np.ascontiguousarray(a.reshape(1, -1) if a.ndim == 1 else a)


@njit(cache=True)
def _objective_ws(who, x0L, UL, x0F, UF, dyn, car, tv, scene, work, gUL, gUF, want_grad, other_fixed):
    """Reward of car ``who`` (0 leader, 1 follower) for the plans (UL, UF) (M, 2) from x0L, x0F
    (nx,); with ``want_grad``, dR/dUL and dR/dUF into gUL, gUF (M, 2). The bundles:

    - ``dyn = (dt_s, P)``: step [s] and the packed model parameters (:mod:`hgtp_sumo.dynamics`);
    - ``car = (rp (N_RP,), lane_c (R, n), lane_g (R, n), lane_e (R, 2))``: car ``who``'s reward
      parameters and lanes (centres, gains, road edges; one row, or one per step: ``_state_reward``);
    - ``tv = (flat, lo, step, shape)``: car ``who``'s terminal table (empty arrays: none);
    - ``scene = (others (K, M+1, 6), n_others, pair)``: the predicted states of the first
      ``n_others`` other cars (no gradient: they do not depend on the plans) and whether there
      is a partner at all (False: the car drives alone; no pair or terminal terms);
    - ``work``: scratch of :func:`_work`; on return it holds the rollouts XL, XF and the per-term
      values ``terms`` (N_TERMS,).

    ``other_fixed``: the other car's rollout is already in its buffer (its plan did not change
    since the last call) and the gradient with respect to its plan is not needed -- the inner
    loop of a best response."""
    M = UL.shape[0]
    XL, XF, AL, BL, AF, BF, gXL, gXF, terms, f, Fx, Fu, T, gc, lam, tmp = work
    dt, P = dyn
    rp, lane_c, lane_g, lane_e = car
    tv_flat, tv_lo, tv_step, tv_shape = tv
    others, n_others, pair = scene
    if not (other_fixed and who == 1):
        _rollout_ws(x0L, UL, dt, P, XL, AL, BL, want_grad, f, Fx, Fu, T)
    if not (other_fixed and who == 0):
        _rollout_ws(x0F, UF, dt, P, XF, AF, BF, want_grad, f, Fx, Fu, T)
    for t in range(terms.shape[0]):
        terms[t] = 0.0
    gXL[:, :] = 0.0
    gXF[:, :] = 0.0
    total = 0.0
    if who == 0:
        for k in range(1, M + 1):
            total += _state_reward(XL, XF, k, rp, lane_c, lane_g, lane_e, gXL, gXF, terms, pair)
            if n_others > 0:
                total += _others_reward(XL, k, others, n_others, rp, gXL, terms)
    else:
        for k in range(1, M + 1):
            total += _state_reward(XF, XL, k, rp, lane_c, lane_g, lane_e, gXF, gXL, terms, pair)
            if n_others > 0:
                total += _others_reward(XF, k, others, n_others, rp, gXF, terms)
    if pair and tv_flat.shape[0] > 0 and rp[RP_W_TERMINAL] != 0.0:
        total += _terminal_reward(XL, XF, M, rp[RP_W_TERMINAL], tv_flat, tv_lo, tv_step, tv_shape,
                                  gXL, gXF, terms, rp[RP_LAT_OFFSET_3D], rp[RP_LAT_SIGN_3D], rp[RP_LAT_OFFSET_4D])
    gc[:, :] = 0.0
    Uself = UL if who == 0 else UF
    for k in range(M):
        total += _control_reward(Uself, k, rp, gc, terms)
    if want_grad:
        if not (other_fixed and who == 1):
            _vjp(AL, BL, gXL, gUL, lam, tmp)
        if not (other_fixed and who == 0):
            _vjp(AF, BF, gXF, gUF, lam, tmp)
        if who == 0:
            for k in range(M):
                gUL[k, 0] += gc[k, 0]
                gUL[k, 1] += gc[k, 1]
        else:
            for k in range(M):
                gUF[k, 0] += gc[k, 0]
                gUF[k, 1] += gc[k, 1]
    return total


@dataclass(frozen=True)
class TerminalValue:
    """A strategic value table as the kernels read it (duck-compatible with ``ValueTable``).

    ``lo``, ``step`` (dim,) float64, ``shape`` (dim,) int64, ``leader_flat`` / ``follower_flat``
    the C-order flattened values of the AV and of the human, axes 3D ``[x_rel, d_A, v_rel]`` or 4D
    ``[x_rel, d_A, d_H, v_rel]`` (SI, road frame).
    """

    dim: int
    lo: np.ndarray
    step: np.ndarray
    shape: np.ndarray
    leader_flat: np.ndarray
    follower_flat: np.ndarray

    @classmethod
    def from_table(cls, table) -> "TerminalValue":
        """From a :class:`hgtp_sumo.strategic.table.ValueTable` (or anything with its attributes)."""
        tv = cls(
            dim=int(table.dim),
            lo=np.ascontiguousarray(table.lo, dtype=np.float64),
            step=np.ascontiguousarray(table.step, dtype=np.float64),
            shape=np.ascontiguousarray(table.shape, dtype=np.int64),
            leader_flat=np.ascontiguousarray(table.leader_flat, dtype=np.float64),
            follower_flat=np.ascontiguousarray(table.follower_flat, dtype=np.float64),
        )
        n = int(np.prod(tv.shape))
        if tv.dim not in (3, 4) or tv.lo.shape != (tv.dim,) or tv.step.shape != (tv.dim,) or tv.shape.shape != (tv.dim,):
            raise ValueError(f"table: expected dim 3 or 4 with lo/step/shape of that length, got dim {tv.dim}")
        if tv.leader_flat.shape != (n,) or tv.follower_flat.shape != (n,):
            raise ValueError(f"table: value arrays must have prod(shape) = {n} entries")
        return tv

    def kernel_args(self, who: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(flat, lo, step, shape)`` of car ``who``'s values, as the kernels read them."""
        return (self.leader_flat if who == LEADER else self.follower_flat), self.lo, self.step, self.shape

    def value(self, who: int, x_leader: np.ndarray, x_follower: np.ndarray) -> float:
        """``V_who(g(x_L, x_F))`` from two vehicle states ``[s, d, heading, speed, ...]`` (reference
        path for tests and diagnostics; the kernels do the same in the objective)."""
        from ..strategic.interp import interp

        from .terms import strategic_state

        flat = self.leader_flat if who == LEADER else self.follower_flat
        v, _ = interp(flat, self.lo, self.step, self.shape, strategic_state(np.asarray(x_leader), np.asarray(x_follower), self.dim))
        return float(v)


class MixtureTerminalValue:
    """A weighted sum of strategic tables as one terminal value: for each car ``who``,
    ``V_who(x_L, x_F) = sum_m w_who[m] V_m,who(g_m(x_L, x_F))``, every table on its own
    projection ``g_m`` (3D or 4D, :func:`hgtp_sumo.tactical.terms.strategic_state`).

    The weights live inside the packed kernel arrays (layout in :mod:`hgtp_sumo.tactical.terms`)
    and are set in place with :meth:`set_weights`, so a planner built once sees every new belief
    without rebuilding anything. The adaptive planner uses the belief for the leader (AV) and a
    one-hot weight on the most probable hypothesis for the follower (its tactical model of the
    human). Built from :class:`TerminalValue` parts; ``names`` label them.
    """

    def __init__(self, parts, names=None):
        parts = tuple(parts)
        if not parts:
            raise ValueError("parts: expected at least one table")
        H = len(parts)
        self.parts = parts
        self.names = tuple(names) if names is not None else tuple(f"h{i}" for i in range(H))
        if len(self.names) != H:
            raise ValueError(f"names: expected {H}, got {len(self.names)}")
        shape = [-H]
        lo = [0.0] * H
        step: list[float] = []
        off = 0
        for tv in parts:
            shape += [tv.dim, off, *(int(n) for n in tv.shape)]
            lo += [float(v) for v in tv.lo]
            step += [float(v) for v in tv.step]
            off += int(np.prod(tv.shape))
        self._shape = np.array(shape, dtype=np.int64)
        self._step = np.array(step, dtype=np.float64)
        self._lo = (np.array(lo, dtype=np.float64), np.array(lo, dtype=np.float64))  # per car: own weights
        self._flat = (np.ascontiguousarray(np.concatenate([tv.leader_flat for tv in parts])),
                      np.ascontiguousarray(np.concatenate([tv.follower_flat for tv in parts])))
        uniform = np.full(H, 1.0 / H)
        self.set_weights(uniform, uniform)

    @property
    def n(self) -> int:
        return len(self.parts)

    def weights(self, who: int) -> np.ndarray:
        """A copy of car ``who``'s weights (H,)."""
        return self._lo[who][: self.n].copy()

    def set_weights(self, leader: np.ndarray, follower: np.ndarray) -> None:
        """Set both cars' weights (H,) in place (finite, >= 0; not renormalised)."""
        for who, w in ((LEADER, leader), (FOLLOWER, follower)):
            w = np.asarray(w, dtype=np.float64)
            if w.shape != (self.n,) or not np.isfinite(w).all() or np.any(w < 0.0):
                raise ValueError(f"weights: expected {self.n} finite non-negative values, got {w!r}")
            self._lo[who][: self.n] = w

    def kernel_args(self, who: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The packed ``(flat, lo, step, shape)`` of car ``who`` (the same arrays every call)."""
        return self._flat[who], self._lo[who], self._step, self._shape

    def value(self, who: int, x_leader: np.ndarray, x_follower: np.ndarray) -> float:
        """``sum_m w_m V_m(g_m(x_L, x_F))`` computed table by table in Python (reference path)."""
        w = self._lo[who]
        return float(sum(w[m] * tv.value(who, x_leader, x_follower) for m, tv in enumerate(self.parts)))


_EMPTY_F = np.zeros(0)
_EMPTY_I = np.zeros(0, dtype=np.int64)


@dataclass(frozen=True)
class Evaluation:
    """One evaluation of car ``who``'s reward: ``value``, per-term ``terms`` (name -> value),
    the rollouts ``states_leader``/``states_follower`` (M+1, nx), and gradients (M, 2) of the
    reward with respect to each plan (None when not asked for)."""

    value: float
    terms: dict[str, float]
    states_leader: np.ndarray
    states_follower: np.ndarray
    grad_leader: np.ndarray | None
    grad_follower: np.ndarray | None


class TacticalProblem:
    """The tactical game of one replan: models, rewards, optional terminal value, buffers.

    Built once per planner (``from_config``); :meth:`evaluate` is the checked public entry and
    :meth:`reward_grad` the hot path used by the solvers (no validation, shared buffers).
    """

    def __init__(self, model: VehicleModel, dt_s: float, horizon_steps: int,
                 rp_leader: np.ndarray, rp_follower: np.ndarray, lane_c: np.ndarray,
                 gains_leader: np.ndarray, gains_follower: np.ndarray,
                 terminal: "TerminalValue | MixtureTerminalValue | None", max_others: int = 0):
        self.model = model
        self.params = model.params
        #: ``(ds_m, kappa (n,))`` of a curved road (None: straight); ``params`` then carries it.
        self.curvature = None
        self.dt_s = float(dt_s)
        self.M = int(horizon_steps)
        self.rp = (rp_leader, rp_follower)
        self.lane_c = lane_c
        #: Per car (leader, follower): lane centres and gains (R, n) and road edges (R, 2), one
        #: row for the whole horizon or one per step (``set_lanes`` on route roads).
        self.lane_cs = [_rows(lane_c), _rows(lane_c)]
        self.gains = [_rows(gains_leader), _rows(gains_follower)]
        self.edges = [np.array([[rp[RP_EDGE_LO], rp[RP_EDGE_HI]]]) for rp in self.rp]
        self.terminal = terminal
        if terminal is None:
            self._tv = ((_EMPTY_F, _EMPTY_F, _EMPTY_F, _EMPTY_I),) * 2
        else:
            self._tv = tuple(terminal.kernel_args(who) for who in (LEADER, FOLLOWER))
        nx, M = model.nx, self.M
        self.lo = model.control_lo
        self.hi = model.control_hi
        #: Per car (leader, follower): control bounds ``(lo (2,), hi (2,))`` of its best responses;
        #: both the model's unless :meth:`set_follower_bounds`.
        self.bounds = ((self.lo, self.hi), (self.lo, self.hi))
        #: Per car (leader, follower): a per-step upper bound (M,) [m/s^2] of its acceleration
        #: under ``bounds`` (inf: none; :meth:`set_accel_ceiling`).
        self.accel_ceiling = (np.full(self.M, np.inf), np.full(self.M, np.inf))
        #: Per car (leader, follower): a per-step steering window ``(lo (M,), hi (M,))`` [rad] inside
        #: ``bounds`` (-inf/inf: none; :meth:`set_steer_window`).
        self.steer_window = ((np.full(self.M, -np.inf), np.full(self.M, np.inf)),) * 2
        self._work = _work(M, nx)
        self._XL, self._XF = self._work[0], self._work[1]
        self._terms = self._work[8]
        #: The scene's other cars as the kernels read them: predicted states (K_max, M+1, 6)
        #: ``[s, d, heading, speed, cos(heading), sin(heading)]`` of which the first ``n_others``
        #: are used (:meth:`set_others`).
        self.others = np.zeros((max(int(max_others), 0), M + 1, 6))
        self.n_others = 0
        #: False: no partner -- the planning car drives alone (no pair terms, no terminal value).
        self.pair = True
        self.n_evals = 0

    # kernel bundles (see _objective_ws); tuples of the same arrays, rebuilt when a part changes
    def dyn(self) -> tuple:
        return (self.dt_s, self.params)

    def car(self, who: int) -> tuple:
        return (self.rp[who], self.lane_cs[who], self.gains[who], self.edges[who])

    def scene(self) -> tuple:
        return (self.others, self.n_others, self.pair)

    def set_others(self, predictions: np.ndarray | None) -> None:
        """Use these predicted other cars (n, M+1, >=4) (``None``/empty: none) in both cars'
        rewards; at most ``max_others`` of them (the first ones)."""
        if predictions is None or len(predictions) == 0:
            self.n_others = 0
            return
        P = np.asarray(predictions, dtype=np.float64)
        if P.ndim != 3 or P.shape[1] != self.M + 1 or P.shape[2] < 4:
            raise ValueError(f"predictions: expected shape (n, {self.M + 1}, 4), got {P.shape}")
        n = min(P.shape[0], self.others.shape[0])
        self.others[:n, :, :4] = P[:n, :, :4]
        self.others[:n, :, 4] = np.cos(P[:n, :, 2])
        self.others[:n, :, 5] = np.sin(P[:n, :, 2])
        self.n_others = n

    def set_pair(self, on: bool) -> None:
        """Whether there is a partner (False: the planning car drives alone)."""
        self.pair = bool(on)

    @classmethod
    def from_config(cls, cfg: TacticalConfig, road: Road,
                    terminal: "TerminalValue | MixtureTerminalValue | None" = None) -> "TacticalProblem":
        """The problem of ``cfg`` on ``road``; ``terminal`` adds the strategic term (scale from cfg)."""
        model = VehicleModel(**cfg.vehicle.model_dump())
        rpL, lane_c, gL = pack_reward(cfg.leader, road, cfg.others)
        rpF, _, gF = pack_reward(cfg.follower, road, cfg.others)
        prob = cls(model, cfg.dt_s, cfg.horizon_steps, rpL, rpF, lane_c, gL, gF, terminal, cfg.others.max_cars)
        if cfg.follower_bounds is not None:
            b = cfg.follower_bounds
            prob.set_follower_bounds(np.array([-b.steer_max_rad, b.accel_min_mps2]),
                                     np.array([b.steer_max_rad, b.accel_max_mps2]))
        if not road.is_straight:  # Frenet kinematics with the route's curvature (dynamics.py)
            prob.curvature = (road.line.ds_m, road.line.kappa)
            prob.params = with_curvature(model.params, road.line.ds_m, road.line.kappa)
        return prob

    @property
    def nx(self) -> int:
        return self.model.nx

    def set_lanes(self, who: int, centers: np.ndarray, gains: np.ndarray, edge_lo_m, edge_hi_m) -> None:
        """Use these lanes (right to left) and road edges in car ``who``'s lane and edge terms
        (the lanes at the car's ``s`` on a road whose lanes change): ``centers``, ``gains`` (n,)
        with scalar edges [m] for the whole horizon, or (R, n) with edges (R,) for steps
        ``0 .. R - 1`` (the lanes at each step's predicted ``s``; see ``_state_reward``)."""
        self.lane_cs[who] = _rows(centers)
        self.gains[who] = _rows(gains)
        lo = np.atleast_1d(np.asarray(edge_lo_m, dtype=np.float64))
        hi = np.atleast_1d(np.asarray(edge_hi_m, dtype=np.float64))
        self.edges[who] = np.ascontiguousarray(np.stack([lo, hi], axis=1))
        self.rp[who][RP_EDGE_LO] = lo[0]
        self.rp[who][RP_EDGE_HI] = hi[0]

    def set_goal_speed(self, who: int, goal_speed_mps: float) -> None:
        """Car ``who``'s goal speed [m/s] in its ``speed`` term (the lane's limit where it is,
        :mod:`hgtp_sumo.tactical.speed_limits`)."""
        self.rp[who][RP_V_GOAL] = float(goal_speed_mps)

    def set_accel_ceiling(self, who: int, ceiling: np.ndarray | None) -> None:
        """Bound car ``who``'s acceleration at each step by ``ceiling`` (M,) [m/s^2] as well as
        by its control bounds (inf: no extra bound at that step; None: none at all)."""
        if ceiling is None:
            c = np.full(self.M, np.inf)
        else:
            c = np.ascontiguousarray(ceiling, dtype=np.float64)
            if c.shape != (self.M,) or np.isnan(c).any():
                raise ValueError(f"ceiling: expected {self.M} values (inf: none), got {ceiling!r}")
        self.accel_ceiling = (c, self.accel_ceiling[FOLLOWER]) if who == LEADER else (self.accel_ceiling[LEADER], c)

    def set_steer_window(self, who: int, window: tuple[np.ndarray, np.ndarray] | None) -> None:
        """Bound car ``who``'s steering at each step to ``window = (lo (M,), hi (M,))`` [rad] as well
        as by its control bounds (None: no window)."""
        if window is None:
            w = (np.full(self.M, -np.inf), np.full(self.M, np.inf))
        else:
            w = tuple(np.ascontiguousarray(a, dtype=np.float64) for a in window)
            if any(a.shape != (self.M,) or np.isnan(a).any() for a in w) or np.any(w[0] > w[1]):
                raise ValueError(f"steer window: expected lo <= hi, {self.M} values each, got {window!r}")
        self.steer_window = (w, self.steer_window[FOLLOWER]) if who == LEADER else (self.steer_window[LEADER], w)

    def set_follower_bounds(self, lo: np.ndarray, hi: np.ndarray) -> None:
        """Bound the follower's controls by ``lo``, ``hi`` (2,) ``[steer_rad, accel_mps2]`` instead
        of the model's (``TacticalConfig.follower_bounds``); the leader keeps the model's."""
        lo = np.ascontiguousarray(lo, dtype=np.float64)
        hi = np.ascontiguousarray(hi, dtype=np.float64)
        if lo.shape != (2,) or hi.shape != (2,) or not np.all(lo < hi):
            raise ValueError(f"follower bounds: expected lo < hi, each of shape (2,), got {lo}, {hi}")
        self.bounds = (self.bounds[LEADER], (lo, hi))

    def set_lateral_map(self, off_3d_m: float, sign_3d: float, off_4d_m: float) -> None:
        """Map road ``d`` onto the value tables' lateral axes: ``d_table = sign_3d (d - off_3d_m)``
        for 3D tables (``sign_3d`` -1: mirrored), ``d - off_4d_m`` for 4D ones (each table of a
        mixture by its own; :func:`hgtp_sumo.tactical.planner.table_map`)."""
        for who in (0, 1):
            self.rp[who][RP_LAT_OFFSET_3D] = off_3d_m
            self.rp[who][RP_LAT_SIGN_3D] = sign_3d
            self.rp[who][RP_LAT_OFFSET_4D] = off_4d_m

    def reward_grad(self, who: int, x0L, UL, x0F, UF, gUL, gUF, want_grad: bool = True) -> float:
        """Hot path: reward of ``who``; gradients into gUL, gUF (M, 2). Inputs must be contiguous
        float64 of the right shapes (the solvers guarantee it)."""
        self.n_evals += 1
        return _objective_ws(who, x0L, UL, x0F, UF, (self.dt_s, self.params), self.car(who),
                             self._tv[who], (self.others, self.n_others, self.pair), self._work, gUL, gUF, want_grad, False)

    def evaluate(self, who: int, x0L: np.ndarray, UL: np.ndarray, x0F: np.ndarray, UF: np.ndarray,
                 want_grad: bool = True) -> Evaluation:
        """Reward of car ``who`` (LEADER or FOLLOWER) for plans ``UL``, ``UF`` (M, 2) from states
        ``x0L``, ``x0F`` (nx,), with its per-term breakdown and gradients (see :class:`Evaluation`)."""
        if who not in (LEADER, FOLLOWER):
            raise ValueError(f"who: expected {LEADER} (leader) or {FOLLOWER} (follower), got {who!r}")
        x0L, x0F = (self._state(x, n) for x, n in ((x0L, "x0L"), (x0F, "x0F")))
        UL, UF = (self._plan(U, n) for U, n in ((UL, "UL"), (UF, "UF")))
        gUL = np.zeros((self.M, 2))
        gUF = np.zeros((self.M, 2))
        v = self.reward_grad(who, x0L, UL, x0F, UF, gUL, gUF, want_grad)
        return Evaluation(
            value=float(v), terms=self.terms_dict(), states_leader=self._XL.copy(), states_follower=self._XF.copy(),
            grad_leader=gUL if want_grad else None, grad_follower=gUF if want_grad else None,
        )

    def terms_dict(self) -> dict[str, float]:
        """Per-term values of the last evaluation."""
        return {name: float(self._terms[i]) for i, name in enumerate(TERM_NAMES)}

    def rollout_pair(self, x0L, UL, x0F, UF) -> tuple[np.ndarray, np.ndarray]:
        """Both rollouts (M+1, nx) for the plans."""
        gl = np.zeros((self.M, 2))
        gf = np.zeros((self.M, 2))
        self.reward_grad(LEADER, x0L, UL, x0F, UF, gl, gf, False)
        return self._XL.copy(), self._XF.copy()

    def _state(self, x, name):
        x = np.ascontiguousarray(x, dtype=np.float64)
        if x.shape != (self.nx,):
            raise ValueError(f"{name}: expected shape ({self.nx},), got {x.shape}")
        return x

    def _plan(self, U, name):
        U = np.ascontiguousarray(U, dtype=np.float64)
        if U.shape != (self.M, 2):
            raise ValueError(f"{name}: expected shape ({self.M}, 2), got {U.shape}")
        return U
