"""The logged scene: what a planning car saw, rebuilt from an :class:`~hgtp_sumo.types.EpisodeLog`.

A *planning car* is a vehicle whose driver built a :class:`~hgtp_sumo.scene.model.Scene` and
reported a decision (``ReplanInfo``) at a step: the AV planners and the ``optimizer`` human. Its
decision steps are the rows where ``EpisodeLog.replan_ms`` is finite (the log's final row, the
last observation, has none). At a decision step ``k`` the log keeps the scene's ids: ``partner``
(T, N) ('' : it drove alone) and ``others`` (T, N, K), nearest first. The states are those of the
observation of step ``k``: a listed vehicle's row of ``EpisodeLog.states``, a background car's row
of the traffic log (``TrafficLog``: the observation's background cars are exactly its rows).

- :func:`logged_scene` -- one :class:`Scene` at one step (self, partner and others with their
  states, lengths and widths). **Predictions are not logged.** By default the scene has an empty
  horizon: ``predictions`` (K, 1, 4) holds the others' states at step ``k`` only (M = 0), which is
  all the log knows. With ``horizon_steps > 0`` the predictions are the *constant-velocity*
  predictions of :func:`hgtp_sumo.scene.predict.constant_velocity` recomputed from those states;
  they equal the planner's only if its ``tactical.others.prediction`` was ``constant_velocity``
  with that horizon and ``dt_s`` (the log does not record either).
- :func:`scene_track` -- the whole episode of one planning car as arrays, without building a
  Python object per step (:class:`SceneTrack`: decision steps, partner id and number of others
  per step).
- :func:`partner_states` / :func:`others_states` -- where the partner / the others were at each
  decision step (long format, vectorised lookups), what the plots draw.

An id the log lists but whose state is not in that step's rows (not expected: the scene is built
from the observation the log records) gets a NaN state. Logs written before the partner was
logged (no ``partner`` column) have no partner at any step; logs without an ``others`` column (a
run with no others anywhere, or an archive written before they were logged) have K = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..types import EpisodeLog
from . import predict
from .model import Scene


@dataclass(frozen=True)
class SceneTrack:
    """The logged scenes of planning car ``vehicle_id`` over an episode, one entry per decision
    step (module docstring): ``steps`` (P,) int rows of the log, ``time_s`` (P,) [s], ``partner``
    (P,) str ('' : alone), ``n_others`` (P,) int, ``others`` (P, K) str ('' after the last), and
    ``hold_s`` (P,) [s] how long each decision held: ``time_s[k+1] - time_s[k]`` (the log's
    ``dt_s`` at the last row)."""

    vehicle_id: str
    steps: np.ndarray
    time_s: np.ndarray
    partner: np.ndarray
    n_others: np.ndarray
    others: np.ndarray
    hold_s: np.ndarray

    @property
    def n_decisions(self) -> int:
        return int(self.steps.size)

    @property
    def has_partner(self) -> np.ndarray:
        """(P,) bool: the decision had a partner."""
        return self.partner != ""


def planning_cars(log: EpisodeLog) -> tuple[str, ...]:
    """Ids of the vehicles with at least one decision step (finite ``replan_ms``), log order."""
    r = np.isfinite(np.asarray(log.replan_ms, dtype=float))
    if r.ndim != 2:
        return ()
    return tuple(v for i, v in enumerate(log.vehicle_ids) if r[:, i].any())


def decision_steps(log: EpisodeLog, vehicle_id: str) -> np.ndarray:
    """(P,) int: the rows where ``vehicle_id`` reported a decision."""
    return np.flatnonzero(np.isfinite(np.asarray(log.replan_ms, dtype=float)[:, log.index(vehicle_id)]))


def scene_track(log: EpisodeLog, vehicle_id: str) -> SceneTrack:
    """The :class:`SceneTrack` of ``vehicle_id`` (vectorised over the log's columns)."""
    i = log.index(vehicle_id)
    steps = decision_steps(log, vehicle_id)
    t = np.asarray(log.time_s, dtype=float)
    nxt = np.append(t[1:], t[-1] + float(log.dt_s)) if t.size else t
    others = log.other_ids()[steps, i]
    return SceneTrack(
        vehicle_id=vehicle_id, steps=steps, time_s=t[steps], partner=np.asarray(log.partners()[steps, i], dtype=str),
        n_others=np.sum(others != "", axis=1).astype(int),
        others=others, hold_s=(nxt - t)[steps],
    )


class StateIndex:
    """Vectorised lookup of the logged state of any vehicle (listed or background) at any step."""

    def __init__(self, log: EpisodeLog):
        self.log = log
        self._listed = {v: i for i, v in enumerate(log.vehicle_ids)}
        tr = log.traffic
        self._bg = {v: j for j, v in enumerate(tr.ids)} if tr is not None else {}
        if tr is not None and tr.step.size:
            n_bg = max(len(tr.ids), 1)
            keys = np.asarray(tr.step, dtype=np.int64) * n_bg + np.asarray(tr.vehicle, dtype=np.int64)
            self._order = np.argsort(keys, kind="stable")
            self._keys = keys[self._order]
            self._n_bg = n_bg
        else:
            self._order = self._keys = np.zeros(0, dtype=np.int64)
            self._n_bg = 1

    def lookup(self, steps: np.ndarray, ids) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """States (R, 4) ``[s, d, heading, speed]``, lengths (R,) and widths (R,) [m] of vehicles
        ``ids`` (R,) at rows ``steps`` (R,); NaN where the vehicle has no state at that row."""
        steps = np.asarray(steps, dtype=np.int64).reshape(-1)
        ids = np.asarray(ids, dtype=str).reshape(-1)
        R = steps.size
        X = np.full((R, 4), np.nan)
        L = np.full(R, np.nan)
        W = np.full(R, np.nan)
        if R == 0:
            return X, L, W
        uniq, inv = np.unique(ids, return_inverse=True)
        # per unique id: listed column (or -1), background index (or -1)
        li = np.array([self._listed.get(str(u), -1) for u in uniq], dtype=np.int64)[inv]
        bi = np.array([self._bg.get(str(u), -1) for u in uniq], dtype=np.int64)[inv]
        log = self.log
        sel = li >= 0
        if sel.any():
            X[sel] = np.asarray(log.states, dtype=float)[steps[sel], li[sel]]
            L[sel] = np.asarray(log.lengths_m, dtype=float)[li[sel]]
            W[sel] = np.asarray(log.widths_m, dtype=float)[li[sel]]
        sel = (li < 0) & (bi >= 0)
        if sel.any() and self._keys.size:
            tr = log.traffic
            want = steps[sel] * self._n_bg + bi[sel]
            pos = np.minimum(np.searchsorted(self._keys, want), self._keys.size - 1)
            hit = self._keys[pos] == want
            rows = self._order[pos[hit]]
            idx = np.flatnonzero(sel)[hit]
            X[idx] = tr.states[rows, :4]
            L[idx] = np.asarray(tr.lengths_m, dtype=float)[bi[idx]]
            W[idx] = np.asarray(tr.widths_m, dtype=float)[bi[idx]]
        return X, L, W


def partner_states(log: EpisodeLog, vehicle_id: str, index: StateIndex | None = None
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where ``vehicle_id``'s partner was at each decision step with one: ``steps`` (P,) int,
    ``ids`` (P,) str and ``states`` (P, 4) (NaN where the partner has no logged state)."""
    tk = scene_track(log, vehicle_id)
    m = tk.has_partner
    steps, ids = tk.steps[m], tk.partner[m]
    X, _, _ = (index or StateIndex(log)).lookup(steps, ids)
    return steps, ids, X


def others_states(log: EpisodeLog, vehicle_id: str, index: StateIndex | None = None
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The others of ``vehicle_id``'s scenes in long format, one row per (decision step, other
    car): ``steps`` (R,) int, ``ids`` (R,) str and ``states`` (R, 4)."""
    tk = scene_track(log, vehicle_id)
    if tk.others.shape[1] == 0:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=str), np.zeros((0, 4))
    r, c = np.nonzero(tk.others != "")
    steps, ids = tk.steps[r], tk.others[r, c]
    X, _, _ = (index or StateIndex(log)).lookup(steps, ids)
    return steps, ids, X


def logged_scene(log: EpisodeLog, step: int, vehicle_id: str, *, horizon_steps: int = 0, dt_s: float | None = None,
                 index: StateIndex | None = None) -> Scene:
    """The :class:`Scene` ``vehicle_id`` planned in at row ``step`` (module docstring).

    ``horizon_steps`` 0 (default): no prediction is made up -- ``predictions`` (K, 1, 4) are the
    others' states at ``step``; > 0: constant-velocity predictions over that many steps of
    ``dt_s`` [s] (default ``log.dt_s``). ``Scene.dt_s`` is ``dt_s`` (``log.dt_s`` when None).
    Raises ``ValueError`` when the car made no decision at ``step``."""
    i = log.index(vehicle_id)
    k = int(step)
    if not (0 <= k < len(log.time_s)) or not np.isfinite(log.replan_ms[k, i]):
        raise ValueError(f"'{vehicle_id}' made no decision at row {step} of the log (no scene there)")
    dt = float(log.dt_s if dt_s is None else dt_s)
    idx = index or StateIndex(log)
    pid = str(log.partners()[k, i]) or None
    other_ids = log.others_at(k, vehicle_id)
    ids = [vehicle_id] + ([pid] if pid else []) + list(other_ids)
    X, L, W = idx.lookup(np.full(len(ids), k), ids)
    n0 = 2 if pid else 1
    Xo = X[n0:]
    M = int(horizon_steps)
    if M > 0:
        P = predict.constant_velocity(Xo, M, dt) if len(other_ids) else np.zeros((0, M + 1, 4))
    else:
        P = Xo[:, None, :].copy()
    return Scene(
        time_s=float(log.time_s[k]), dt_s=dt, self_id=vehicle_id, self_state=X[0].copy(), partner_id=pid,
        partner_state=X[1].copy() if pid else None, other_ids=tuple(other_ids),
        others=Xo.copy() if len(other_ids) else np.zeros((0, 4)), other_lengths_m=L[n0:].copy(),
        other_widths_m=W[n0:].copy(), predictions=P,
    )
