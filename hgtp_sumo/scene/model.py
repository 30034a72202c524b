"""The scene type and how an observation becomes one.

A :class:`Scene` is what one planning car sees at one decision instant (road frame, SI): its own
state, the *partner* it plays the tactical game with (or none: it drives alone), and up to K
*other* cars -- the nearest ones, by road-frame distance ``hypot(s - s_self, d - d_self)``, within
a range -- each with a prediction over the planning horizon (:mod:`hgtp_sumo.scene.predict`).
The planners (``policies/planners.py``), the ``optimizer`` human (``policies/humans.py``) and the
tactical planner (``tactical/planner.py``) share it; its ids and arrays are plain data a metric or
a plot can read.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..types import Observation, Plan
from . import predict

_EMPTY4 = np.zeros((0, 4))
_EMPTY = np.zeros(0)


@dataclass(frozen=True)
class Scene:
    """What one planning car sees (module docstring).

    ``self_state`` (4,) ``[s, d, heading, speed]``; ``partner_state`` (4,) or None (no partner);
    ``other_ids`` (K,) nearest first, ``others`` (K, 4) their states, ``other_lengths_m`` /
    ``other_widths_m`` (K,), ``predictions`` (K, M+1, 4) their predicted states at
    ``time_s + k dt_s``.
    """

    time_s: float
    dt_s: float
    self_id: str
    self_state: np.ndarray
    partner_id: str | None
    partner_state: np.ndarray | None
    other_ids: tuple[str, ...]
    others: np.ndarray
    other_lengths_m: np.ndarray
    other_widths_m: np.ndarray
    predictions: np.ndarray

    @property
    def n_others(self) -> int:
        return len(self.other_ids)

    @property
    def has_partner(self) -> bool:
        return self.partner_id is not None

    def prediction(self, vehicle_id: str) -> Plan:
        """The prediction of other car ``vehicle_id`` as a :class:`~hgtp_sumo.types.Plan`."""
        i = self.other_ids.index(vehicle_id)
        return Plan(vehicle_id, self.time_s, self.dt_s, self.predictions[i].copy(), np.zeros((0, 2)))


def _state(st) -> np.ndarray:
    return np.array([st.s_m, st.d_m, st.heading_rad, st.speed_mps])


def nearest_others(obs: Observation, self_id: str, exclude: tuple[str, ...], max_cars: int, range_m: float) -> list[str]:
    """Ids of the ``max_cars`` vehicles of ``obs`` nearest to ``self_id`` (road-frame distance,
    ties by id) within ``range_m``, not in ``exclude``, with finite states; nearest first."""
    if max_cars <= 0:
        return []
    me = obs.vehicles[self_id]
    s0, d0 = me.s_m, me.d_m
    cand: list[tuple[float, str]] = []
    for vid, st in obs.vehicles.items():
        ds = st.s_m - s0
        if not -range_m <= ds <= range_m or vid == self_id or vid in exclude:  # (NaN fails the test too)
            continue
        dist = math.hypot(ds, st.d_m - d0)
        if dist <= range_m and math.isfinite(dist + st.heading_rad + st.speed_mps):
            cand.append((dist, vid))
    cand.sort()
    return [vid for _, vid in cand[:max_cars]]


def build_scene(obs: Observation, self_id: str, partner_id: str | None, others_cfg, horizon_steps: int, dt_s: float,
                half_lane_m: float = 1.85) -> Scene:
    """The scene of ``self_id`` in ``obs`` with partner ``partner_id`` (None: none): the nearest
    others of an :class:`~hgtp_sumo.config.tactical.OthersConfig` and their predictions over
    ``horizon_steps`` steps of ``dt_s`` (``half_lane_m``: the lateral distance within which the
    IDM prediction treats two cars as in one lane)."""
    me = obs.vehicles[self_id]
    x_self = _state(me)
    partner = obs.vehicles.get(partner_id) if partner_id is not None else None
    if partner is None:
        partner_id = None
    x_partner = _state(partner) if partner is not None else None
    ids = nearest_others(obs, self_id, (partner_id,) if partner_id else (), int(others_cfg.max_cars),
                         float(others_cfg.range_m))
    M = int(horizon_steps)
    if not ids:
        return Scene(obs.time_s, dt_s, self_id, x_self, partner_id, x_partner, (), _EMPTY4, _EMPTY, _EMPTY,
                     np.zeros((0, M + 1, 4)))
    sts = [obs.vehicles[v] for v in ids]
    X = np.array([[st.s_m, st.d_m, st.heading_rad, st.speed_mps] for st in sts])
    L = np.array([st.length_m for st in sts])
    W = np.array([st.width_m for st in sts])
    if others_cfg.prediction == "idm":
        ctx = [me] + ([partner] if partner is not None else [])
        P = predict.idm(X, L, M, dt_s, others_cfg.idm, half_lane_m,
                        np.array([[c.s_m, c.d_m, c.heading_rad, c.speed_mps] for c in ctx]),
                        np.array([c.length_m for c in ctx]))
    else:
        P = predict.constant_velocity(X, M, dt_s)
    return Scene(obs.time_s, dt_s, self_id, x_self, partner_id, x_partner, tuple(ids), X, L, W, P)
