"""Belief over human-model hypotheses from the human's observed motion.

Notation: hypotheses ``m = 1..n``, each a solved strategic table (3D: she keeps her lane; 4D: she
may move laterally) with step ``dt`` (0.5 s), follower actions ``a_j = (w_j, acc_j)`` (lateral rate
[m/s], acceleration [m/s^2]) and the Boltzmann rule ``P_m(a_j | x, a_A)`` of its one-step query
(:meth:`hgtp_sumo.strategic.table.ValueTable.follower_action_probs`). Vehicle states are
``[s, d, heading, speed]``; ``e_0, h_0`` the ego's and the human's at the start of a strategic
step, ``e_1, h_1`` one ``dt`` later.

**Likelihood** of one step (the Boltzmann rule made continuous, INFERENCE_NOTES pitfall 1)::

    x_m   = g_m(e_0, h_0)                         (the table's own projection, 3D or 4D)
    a_A   = nearest leader action to ((d(e_1) - d(e_0)) / dt, (v(e_1) - v(e_0)) / dt)
            (the AV's realised motion, not its plan: what a safety shield or fallback executed)
            (what the AV actually did, columns scaled by their largest |value|)
    d_j   = d(h_0) + k_a w_j + k_0 u_0,   v_j = v(h_0) + k_a acc_j + k_0 alpha_0
    L_m   = sum_j P_m(a_j | x_m, a_A) N(d(h_1); d_j, sigma_d^2) N(v(h_1); v_j, sigma_v^2)

where the human tracks her chosen action with a first-order lag of time constant ``tau``
(``noise.tracking_time_constant_s``): from her current lateral rate ``u_0`` (``v sin(heading)``)
and acceleration ``alpha_0`` (the last control step's speed difference), her rate after ``t`` is
``a + (r_0 - a) exp(-t / tau)``, so over ``dt`` she moves ``k_a a + k_0 r_0`` with
``k_0 = tau (1 - exp(-dt / tau))`` and ``k_a = dt - k_0``. ``tau = 0`` is the table's own model,
the action held for the whole step (``k_a = dt``, ``k_0 = 0``). Without the lag, a smoothly
tracking human's moves look half as large as her actions and her steps after a move look like
moves, which blurs exactly the evidence that separates the 4D from the 3D model.

computed in logs (log-sum-exp). A 3D hypothesis has the single lateral action ``w = 0``, so
``sigma_d`` is also its lane-keeping noise: small lateral motion costs it little, a lane change a
lot. Evidence is one ``dt`` of motion per update (no overlapping 0.1 s windows, pitfall 2).

**Update** (Bayes, then the guards against collapse, pitfall 4)::

    b'  ∝ b L                                   (skipped when the observation is not finite, or
                                                 lies > outlier_sigma from every prediction of
                                                 every hypothesis -- a teleport is not evidence)
    b'' = (1 - epsilon) b' + epsilon / n        (epsilon-mixing: a stubborn transition)
    b   = floor + (1 - n floor) b''             (every hypothesis keeps at least ``floor``)

**MAP with hysteresis** (:class:`MapTracker`): the current hypothesis is kept until another's
belief exceeds its own by ``margin``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..types import D, HEADING, S, SPEED

@dataclass(frozen=True, eq=False)
class HypothesisModel:
    """What the likelihood needs of one hypothesis' table, prepared once (kernel-ready arrays):
    the human's k = 1 values and grid, follower actions (nH, 2) and their control rewards, the
    leader actions scaled by their largest |value| per column, beta, dt, alpha, the position
    update and (3D) the human's fixed lane."""

    dim: int
    vh_flat: np.ndarray
    lo: np.ndarray
    step: np.ndarray
    shape: np.ndarray
    follower_actions: np.ndarray
    follower_control: np.ndarray
    leader_scaled: np.ndarray
    leader_scale: np.ndarray
    beta: float
    dt_s: float
    alpha: float
    trapezoid: bool
    follower_lane_d_m: float

    @classmethod
    def from_table(cls, table) -> "HypothesisModel":
        from ..strategic.game import control_reward

        cfg = table.config
        la = np.asarray(table.leader_actions, dtype=np.float64)
        scale = np.maximum(np.abs(la).max(axis=0), 1e-9)
        fa = np.ascontiguousarray(table.follower_actions, dtype=np.float64)
        la = np.array(la)
        return cls(
            # writable copies: the kernel is compiled (and cached) for one array type only
            dim=int(table.dim), vh_flat=np.array(table.follower_k1_flat, dtype=np.float64),
            lo=np.array(table.lo, dtype=np.float64), step=np.array(table.step, dtype=np.float64),
            shape=np.array(table.shape, dtype=np.int64), follower_actions=np.array(fa),
            follower_control=np.ascontiguousarray(control_reward(cfg, cfg.follower_weights, fa), dtype=np.float64),
            leader_scaled=np.ascontiguousarray(la / scale), leader_scale=scale, beta=float(cfg.beta_value),
            dt_s=float(cfg.dt_s), alpha=float(cfg.alpha_per_s), trapezoid=cfg.position_update == "trapezoid",
            follower_lane_d_m=float(cfg.follower_lane_d_m),
        )

    def leader_action(self, ego0: np.ndarray, ego1: np.ndarray) -> np.ndarray:
        """The leader action ``[lat_rate, accel]`` nearest to what the ego did between ``ego0``
        and ``ego1`` (one ``dt_s`` apart), columns scaled by their largest |value|."""
        q = np.array([(ego1[D] - ego0[D]) / self.dt_s, (ego1[SPEED] - ego0[SPEED]) / self.dt_s]) / self.leader_scale
        i = int(np.argmin(np.sum((self.leader_scaled - q) ** 2, axis=1)))
        return self.leader_scaled[i] * self.leader_scale


@dataclass(frozen=True)
class StepLikelihood:
    """Per hypothesis: ``log_lik`` (n,) the log-likelihood of one step and ``min_sigma`` (n,) the
    distance, in standard deviations, of the observation from its nearest prediction with
    non-zero probability."""

    log_lik: np.ndarray
    min_sigma: np.ndarray


def lag_gains(dt_s: float, tau_s: float) -> tuple[float, float]:
    """``(k_a, k_0)`` of a first-order lag (module docstring): the weights of the new action and
    of the current rate in the motion over ``dt_s``."""
    if tau_s <= 0.0:
        return float(dt_s), 0.0
    k0 = tau_s * (1.0 - math.exp(-dt_s / tau_s))
    return float(dt_s - k0), float(k0)


def step_likelihood(models, ego0: np.ndarray, human0: np.ndarray, ego1: np.ndarray, human1: np.ndarray,
                    sigma_d_m: float, sigma_v_mps: float, tau_s: float = 0.0,
                    rates0: tuple[float, float] = (0.0, 0.0)) -> StepLikelihood:
    """The likelihood of the human's motion ``human0 -> human1`` (states ``[s, d, heading,
    speed]`` (4,), one strategic step apart, the ego's ``ego0 -> ego1`` beside them) under each
    :class:`HypothesisModel` of ``models`` (module docstring; the kernel is
    :func:`hgtp_sumo.inference.kernels._step_loglik`). ``tau_s``: her tracking lag, ``rates0``:
    her lateral rate [m/s] and acceleration [m/s^2] at ``human0``. Non-finite inputs give NaN
    entries."""
    from ..config.strategic import TIE_TOL
    from .kernels import _step_loglik

    n = len(models)
    ll = np.full(n, np.nan)
    ms = np.full(n, np.nan)
    e0, h0, e1, h1 = (np.asarray(a, dtype=np.float64) for a in (ego0, human0, ego1, human1))
    if not all(np.all(np.isfinite(a)) for a in (e0, h0, e1, h1)) or not all(math.isfinite(r) for r in rates0):
        return StepLikelihood(ll, ms)
    if not (sigma_d_m > 0.0 and sigma_v_mps > 0.0):
        raise ValueError(f"noise: expected positive sigmas, got {sigma_d_m}, {sigma_v_mps}")
    out = np.empty(2)
    s4 = np.array([e0[S] - h0[S], e0[D], h0[D], e0[SPEED] - h0[SPEED]])
    d0, v0, d1, v1 = float(h0[D]), float(h0[SPEED]), float(h1[D]), float(h1[SPEED])
    sd, sv = float(sigma_d_m), float(sigma_v_mps)
    for m, mod in enumerate(models):
        s4[2] = d0 if mod.dim == 4 else mod.follower_lane_d_m
        dt = mod.dt_s
        k_a, k_0 = lag_gains(dt, tau_s)
        _step_loglik(mod.vh_flat, mod.lo, mod.step, mod.shape, s4, mod.leader_scaled, mod.leader_scale,
                     float((e1[D] - e0[D]) / dt), float((e1[SPEED] - e0[SPEED]) / dt), mod.follower_actions,
                     mod.follower_control, mod.beta, TIE_TOL, dt, mod.alpha, mod.trapezoid,
                     d0 + k_0 * float(rates0[0]), v0 + k_0 * float(rates0[1]), k_a, d1, v1, sd, sv, out)
        ll[m] = out[0]
        ms[m] = out[1]
    return StepLikelihood(ll, ms)


@dataclass(frozen=True)
class UpdateInfo:
    """What one :meth:`Belief.update` did: ``applied`` or skipped with ``reason``."""

    applied: bool
    reason: str = ""


class Belief:
    """A belief over ``n`` hypotheses with the update of the module docstring."""

    def __init__(self, prior, epsilon: float = 0.01, floor: float = 1e-4, outlier_sigma: float = 8.0):
        prior = np.asarray(prior, dtype=np.float64)
        if prior.ndim != 1 or prior.size == 0 or not np.all(np.isfinite(prior)) or np.any(prior < 0) or not prior.sum() > 0:
            raise ValueError(f"prior: expected non-negative finite weights with a positive sum, got {prior!r}")
        n = prior.size
        if not 0.0 <= epsilon < 1.0 or not 0.0 <= floor or n * floor >= 1.0:
            raise ValueError(f"epsilon must be in [0, 1) and n * floor in [0, 1) (got {epsilon}, {floor}, n={n})")
        self.prior = prior / prior.sum()
        self.epsilon = float(epsilon)
        self.floor = float(floor)
        self.outlier_sigma = float(outlier_sigma)
        self.b = self._guard(self.prior.copy())
        self.n_updates = 0
        self.n_skipped = 0

    @property
    def n(self) -> int:
        return self.prior.size

    def reset(self) -> None:
        """Back to the (guarded) prior, counters cleared: a new human."""
        self.b = self._guard(self.prior.copy())
        self.n_updates = self.n_skipped = 0

    def _guard(self, b: np.ndarray) -> np.ndarray:
        n = b.size
        b = (1.0 - self.epsilon) * b + self.epsilon / n
        b = self.floor + (1.0 - n * self.floor) * b
        return b / b.sum()  # removes rounding only: the sum is already 1

    def update(self, lik: StepLikelihood) -> UpdateInfo:
        """One Bayes step with the guards; never produces NaN (bad evidence is skipped)."""
        ll = np.asarray(lik.log_lik, dtype=np.float64)
        if ll.shape != (self.n,):
            raise ValueError(f"log_lik: expected shape ({self.n},), got {ll.shape}")
        if not np.all(np.isfinite(ll)):
            self.n_skipped += 1
            return UpdateInfo(False, "non-finite likelihood (missing or invalid observation)")
        ms = np.asarray(lik.min_sigma, dtype=np.float64)
        if np.all(ms > self.outlier_sigma):
            self.n_skipped += 1
            return UpdateInfo(False, f"observation more than {self.outlier_sigma:g} sigma from every prediction")
        logp = np.log(self.b) + ll
        logp -= logp.max()
        post = np.exp(logp)
        self.b = self._guard(post / post.sum())
        self.n_updates += 1
        return UpdateInfo(True)


class MapTracker:
    """The most probable hypothesis with hysteresis: switch from the current index ``i`` to
    ``j = argmax b`` only when ``b[j] > b[i] + margin``."""

    def __init__(self, belief: np.ndarray, margin: float = 0.1):
        self.margin = float(margin)
        self.index = int(np.argmax(belief))
        self.switches = 0

    def update(self, belief: np.ndarray) -> int:
        j = int(np.argmax(belief))
        if j != self.index and belief[j] > belief[self.index] + self.margin:
            self.index = j
            self.switches += 1
        return self.index


class HumanTracker:
    """One human's belief and MAP, fed every control step with the ego's and her states; updates
    once per strategic step ``dt_s`` from the states one ``dt_s`` apart (earlier snapshots that
    are not exactly one step old, e.g. after she was out of sight, restart the window)."""

    def __init__(self, models, belief: Belief, margin: float, sigma_d_m: float, sigma_v_mps: float,
                 tau_s: float = 0.0):
        self.models = tuple(models)
        self.tau_s = float(tau_s)
        self._prev: tuple[float, np.ndarray] | None = None
        self.dt_s = float(self.models[0].dt_s)
        self.belief = belief
        self.map = MapTracker(belief.b, margin)
        self.sigma_d_m = float(sigma_d_m)
        self.sigma_v_mps = float(sigma_v_mps)
        self._snap: tuple[float, np.ndarray, np.ndarray, tuple[float, float]] | None = None
        self.last: UpdateInfo | None = None

    def observe(self, t_s: float, ego: np.ndarray, human: np.ndarray) -> UpdateInfo | None:
        """Feed the states at ``t_s``; returns the update's info when one happened."""
        human = np.array(human, dtype=np.float64)
        prev, self._prev = self._prev, (t_s, human)
        snap = self._snap
        if snap is not None and snap[0] - 1e-9 <= t_s < snap[0] + self.dt_s - 1e-6:
            return None
        # her rates now (lateral from the heading; acceleration from the last control step)
        accel = 0.0
        if prev is not None and 1e-6 < t_s - prev[0] < 1.0:
            accel = (human[SPEED] - prev[1][SPEED]) / (t_s - prev[0])
        rates = (float(human[SPEED] * math.sin(human[HEADING])), float(accel))
        self._snap = (t_s, np.array(ego, dtype=np.float64), human, rates)
        if snap is None or abs(t_s - snap[0] - self.dt_s) > 1e-6:  # first look, or a gap: no evidence
            return None
        lik = step_likelihood(self.models, snap[1], snap[2], ego, human, self.sigma_d_m, self.sigma_v_mps,
                              self.tau_s, snap[3])
        self.last = self.belief.update(lik)
        self.map.update(self.belief.b)
        return self.last
