"""Builders of EpisodeLogs (imported by the test modules beside it) from plain numpy arrays for the metrics tests (pure data, no SUMO)."""

from __future__ import annotations

import numpy as np

from hgtp_sumo.types import EpisodeLog

#: The repo net's geometry (sumo_nets/highway2.net.xml): lane 0 centre d = 0, lane 1 d = 3.7 m.
LANES = (0.0, 3.7)
LANE_W = (3.7, 3.7)


def build_log(
    states: np.ndarray,
    *,
    dt_s: float = 0.1,
    ids: tuple[str, ...] | None = None,
    lengths: tuple[float, ...] | None = None,
    widths: tuple[float, ...] | None = None,
    present: np.ndarray | None = None,
    replan_ms: np.ndarray | None = None,
    fallback: np.ndarray | None = None,
    sumo_collisions: tuple = (),
    status: str = "ok",
    reason: str = "",
) -> EpisodeLog:
    """An EpisodeLog of ``states`` (T, N, 4); rows of absent vehicles (``present`` False) set to NaN."""
    states = np.array(states, dtype=float)
    n_t, n = states.shape[:2]
    ids = ids or ("ego",) + tuple(f"h{i}" for i in range(1, n))
    present = np.ones((n_t, n), dtype=bool) if present is None else np.asarray(present, dtype=bool)
    states[~present] = np.nan
    nan = np.full((n_t, n), np.nan)
    return EpisodeLog(
        scenario_name="unit", config_hash="0" * 12, seed=0, dt_s=dt_s, ego_id=ids[0], vehicle_ids=ids,
        lengths_m=np.array(lengths or (4.5,) * n, dtype=float),
        widths_m=np.array(widths or (1.8,) * n, dtype=float),
        lane_centers_m=LANES, lane_widths_m=LANE_W,
        time_s=np.arange(n_t) * dt_s, states=states, present=present,
        accel_mps2=nan.copy(), steer_rad=nan.copy(),
        replan_ms=nan.copy() if replan_ms is None else np.asarray(replan_ms, dtype=float),
        fallback=np.zeros((n_t, n), dtype=bool) if fallback is None else np.asarray(fallback, dtype=bool),
        sumo_collisions=tuple(sumo_collisions), status=status, reason=reason,
    )


def straight(n_t: int, s0: float, d: float, v: float, dt_s: float = 0.1, heading: float = 0.0) -> np.ndarray:
    """(T, 4) states of a car at constant speed ``v`` along s, lateral position ``d``."""
    t = np.arange(n_t) * dt_s
    return np.column_stack([s0 + v * t, np.full(n_t, d), np.full(n_t, heading), np.full(n_t, v)])

