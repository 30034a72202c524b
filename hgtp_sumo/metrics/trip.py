"""A takeover judged like a trip: did the vehicle get to its handback point, and how.

Input: the run's :class:`~hgtp_sumo.types.EpisodeLog` (ego first; every car it observed), its
:class:`~hgtp_sumo.metrics.episode.EpisodeMetrics`, the ego's road (for the world heading), the
ego's ``<tripinfo>`` (:class:`~hgtp_sumo.metrics.sumo_outputs.EgoTrip`) and how the run ended.

*Success*: the ego reached its handback point (its route's end less the controller's
``end_margin_m``; or SUMO reports it arrived) with no collision. Otherwise the first reason that
holds of, in this order:

- ``collision``: our geometry saw the ego's footprint intersect another's;
- the run's own fault (``left_route``: SUMO's route or edge of the ego is off the road it is
  driven on; ``vanished``, ``teleport``, ``command_not_honoured``, ``controller_error``,
  ``sumo_error``, ``never_departed``), as the run recorded it;
- ``offroad``: the ego's footprint off the road for at least :data:`OFFROAD_LIMIT_S` in all (a
  graze of the edge is counted, not failed) -- off SUMO's own road when the run recorded it
  (``sumo_offroad``, :mod:`hgtp_sumo.sim.road_check`: every lane of the edge SUMO maps it onto),
  else off our road frame's edges (``EpisodeMetrics.offroad_steps``). Our frame holds one lane
  chain of the route; an OSM edge's further lanes are road all the same, so SUMO's map judges;
- ``stalled``: slower than :data:`STALL_SPEED_MPS` for :data:`STALL_TIME_S` in a row while its lane
  is free for :data:`STALL_FREE_M` ahead (no logged car whose footprint overlaps the ego's
  laterally has its rear bumper within that distance of the ego's front: not a queue), or the
  simulation ended before the ego reached its handback point.

Figures of the trip:

- ``trip_time_s``: SUMO's ``duration`` of the ego's trip (depart to arrival; SUMO drives it on
  from the handback), NaN when SUMO has none or the trip did not finish;
  ``time_loss_s``: SUMO's ``timeLoss`` (time lost against its desired speed);
- ``offroad_steps`` (our frame's), ``sumo_offroad_steps`` (SUMO's map; None when not recorded),
  ``lane_changes`` (held changes, :mod:`hgtp_sumo.metrics.episode`),
  ``min_ttc_s`` (the ego's smallest TTC to any logged car);
- ``hard_braking_caused``: within :data:`~hgtp_sumo.metrics.traffic.HARD_BRAKING_WINDOW_S` after
  each ego lane change, the cars behind the ego whose footprint overlaps the ego's laterally and
  whose deceleration (finite difference of their logged speed) reaches
  :data:`~hgtp_sumo.metrics.traffic.HARD_DECEL_MPS2`; once per (car, lane change) -- the traffic
  metrics' definition on the cars the ego observed;
- ``max_abs_lat_accel_mps2`` and ``max_abs_lat_jerk_mps3``: the ego's lateral acceleration in the
  world, ``a_lat = v dphi/dt`` with ``phi = theta(s) + psi`` its world heading (the road frame's
  heading at its ``s`` plus its heading relative to the road) -- on an arc of radius ``R`` at speed
  ``v``, ``v^2 / R`` -- and its finite-difference rate. The second difference of ``d`` is not a
  lateral acceleration on a curved road; on an arc it reads 0. The first logged pose (the
  takeover step) is left out: it is SUMO's, on its lane's polyline, whose heading differs from the
  smooth road frame's by the polyline's kink (0.07 rad on the S-bend's first edge: 18 m/s^2 at
  25 m/s over one 0.1 s step), a jump of the reported heading, not a motion.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..types import D, HEADING, S, SPEED, EpisodeLog
from .traffic import HARD_BRAKING_WINDOW_S, HARD_DECEL_MPS2

STALL_SPEED_MPS = 1.0
STALL_TIME_S = 10.0
STALL_FREE_M = 50.0
OFFROAD_LIMIT_S = 1.0
#: The reasons a trip fails with besides the run's own faults.
REASONS = ("collision", "left_route", "offroad", "stalled")


@dataclass(frozen=True, slots=True)
class TripMetrics:
    """One takeover as a trip (module docstring). Times [s], speeds [m/s]; NaN where unknown.
    ``reason`` is '' on success, else a tag (module docstring), ``detail`` its sentence;
    ``stalled_at_s``: episode time the stall began (NaN: none)."""

    success: bool
    reason: str
    detail: str
    reached_handback: bool
    trip_time_s: float
    time_loss_s: float
    offroad_steps: int
    sumo_offroad_steps: int | None
    lane_changes: int
    hard_braking_caused: int
    min_ttc_s: float
    stalled_at_s: float
    max_abs_lat_accel_mps2: float
    max_abs_lat_jerk_mps3: float

    def to_json(self) -> dict:
        """Plain data for ``metrics.json`` (NaN and inf as None)."""
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in asdict(self).items()}


def world_heading_rad(road, s_m: np.ndarray, psi_rad: np.ndarray) -> np.ndarray:
    """The world heading ``theta(s) + psi`` [rad] (CCW from +x) of cars at ``s_m`` with heading
    ``psi_rad`` relative to ``road`` (same shapes; NaN stays NaN)."""
    s = np.asarray(s_m, dtype=float)
    psi = np.asarray(psi_rad, dtype=float)
    if road is None:
        return psi.copy()
    if road.line is None:
        return road.heading_rad + psi
    th = np.full(s.shape, np.nan)
    ok = np.isfinite(s)
    th[ok] = road.line.heading_at(np.clip(s[ok], 0.0, road.line.length_m))
    return th + psi


def lateral_accel(time_s: np.ndarray, speed_mps: np.ndarray, heading_rad: np.ndarray,
                  valid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(t_mid [s], a_lat [m/s^2])`` of one car at the midpoints of its sample intervals (n - 1,):
    ``a_lat = v_mid (phi_{k+1} - phi_k) / dt`` from its world heading ``phi`` (unwrapped here) and
    speed; NaN where either sample of an interval is invalid."""
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(speed_mps, dtype=float)
    phi = np.asarray(heading_rad, dtype=float)
    ok = np.asarray(valid, dtype=bool) & np.isfinite(v) & np.isfinite(phi)
    out = np.full(max(t.size - 1, 0), np.nan)
    k = np.flatnonzero(ok)
    if k.size >= 2:
        un = np.full(t.size, np.nan)
        un[k] = np.unwrap(phi[k])
        with np.errstate(invalid="ignore"):
            a = 0.5 * (v[1:] + v[:-1]) * np.diff(un) / np.diff(t)
        out = np.where(ok[1:] & ok[:-1], a, np.nan)
    return 0.5 * (t[1:] + t[:-1]), out


def lateral_kinematics(time_s: np.ndarray, speed_mps: np.ndarray, heading_rad: np.ndarray,
                       valid: np.ndarray) -> tuple[float, float]:
    """``(max |a_lat| [m/s^2], max |jerk_lat| [m/s^3])`` of one car from its samples (n,)
    (:func:`lateral_accel`; the jerk is its difference quotient between adjacent intervals);
    NaN when there is none."""
    tm, a = lateral_accel(time_s, speed_mps, heading_rad, valid)
    with np.errstate(invalid="ignore"):
        j = np.diff(a) / np.diff(tm) if a.size > 1 else np.zeros(0)
    amax = float(np.nanmax(np.abs(a))) if np.isfinite(a).any() else math.nan
    jmax = float(np.nanmax(np.abs(j))) if np.isfinite(j).any() else math.nan
    return amax, jmax


def _half_d(log: EpisodeLog) -> np.ndarray:
    """Half lateral extents ``h_d`` (n_t, n) of the logged footprints [m]."""
    psi = log.states[:, :, HEADING]
    return 0.5 * (log.lengths_m[None, :] * np.abs(np.sin(psi)) + log.widths_m[None, :] * np.abs(np.cos(psi)))


def _half_s(log: EpisodeLog) -> np.ndarray:
    psi = log.states[:, :, HEADING]
    return 0.5 * (log.lengths_m[None, :] * np.abs(np.cos(psi)) + log.widths_m[None, :] * np.abs(np.sin(psi)))


def free_ahead_m(log: EpisodeLog) -> np.ndarray:
    """Per step (n_t,): the bumper gap [m] from the ego's front to the nearest logged car ahead
    whose footprint overlaps the ego's laterally (inf: none; NaN where the ego is absent)."""
    x = log.states
    pres = np.asarray(log.present, dtype=bool)
    hd, hs = _half_d(log), _half_s(log)
    with np.errstate(invalid="ignore"):
        lat = np.abs(x[:, 1:, D] - x[:, :1, D]) < hd[:, 1:] + hd[:, :1]
        gap = (x[:, 1:, S] - hs[:, 1:]) - (x[:, :1, S] + hs[:, :1])
        ahead = pres[:, 1:] & lat & (x[:, 1:, S] > x[:, :1, S])
    gap = np.where(ahead, gap, np.inf)
    out = gap.min(axis=1) if gap.shape[1] else np.full(x.shape[0], np.inf)
    return np.where(pres[:, 0], out, np.nan)


def lane_free_ahead_m(ego, others) -> float:
    """The bumper gap [m] from ``ego``'s front to the nearest of ``others`` ahead of it whose
    footprint overlaps its own laterally (inf: none); the states are road-frame
    :class:`~hgtp_sumo.types.VehicleState` -- :func:`free_ahead_m` for one step."""
    def half(st):
        c, s_ = abs(math.cos(st.heading_rad)), abs(math.sin(st.heading_rad))
        return 0.5 * (st.length_m * c + st.width_m * s_), 0.5 * (st.length_m * s_ + st.width_m * c)

    hs_e, hd_e = half(ego)
    best = math.inf
    for st in others:
        if st.s_m <= ego.s_m:
            continue
        hs, hd = half(st)
        if abs(st.d_m - ego.d_m) < hd + hd_e:
            best = min(best, (st.s_m - hs) - (ego.s_m + hs_e))
    return best


class StallWatch:
    """The stall rule of the module docstring, step by step (a :class:`~hgtp_sumo.takeover.controller.Controller`
    in the user's own loop): :meth:`update` with each observation; ``stalled_at_s`` the episode time
    the stall began (NaN until one lasted :data:`STALL_TIME_S`)."""

    def __init__(self):
        self._since = math.nan
        self.stalled_at_s = math.nan

    def update(self, t_s: float, ego, others) -> bool:
        """Feed one step (``t_s`` [s], the ego's and the other cars' states); True once stalled."""
        if math.isfinite(self.stalled_at_s):
            return True
        if ego.speed_mps < STALL_SPEED_MPS and lane_free_ahead_m(ego, others) > STALL_FREE_M:
            if not math.isfinite(self._since):
                self._since = t_s
            if t_s - self._since >= STALL_TIME_S - 1e-9:
                self.stalled_at_s = self._since
                return True
        else:
            self._since = math.nan
        return False


def stall_start_s(log: EpisodeLog) -> float:
    """Episode time [s] at which the ego began a stall (module docstring), NaN if it never did."""
    t = np.asarray(log.time_s, dtype=float)
    with np.errstate(invalid="ignore"):
        cond = np.asarray(log.present[:, 0], dtype=bool) & (log.states[:, 0, SPEED] < STALL_SPEED_MPS) \
            & (free_ahead_m(log) > STALL_FREE_M)
    start = None
    for k in range(t.size):
        if not cond[k]:
            start = None
            continue
        if start is None:
            start = k
        if t[k] - t[start] >= STALL_TIME_S - 1e-9:
            return float(t[start])
    return math.nan


def ego_min_ttc_s(log: EpisodeLog) -> float:
    """The ego's smallest time to collision [s] with any logged car (the definition of
    :mod:`hgtp_sumo.metrics.episode`: bumper gap over closing speed at lateral overlap; 0 while
    the footprints' boxes touch; inf when never closing)."""
    x = log.states
    if x.shape[1] < 2:
        return math.inf
    pres = np.asarray(log.present, dtype=bool)
    hd, hs = _half_d(log), _half_s(log)
    with np.errstate(invalid="ignore", divide="ignore"):
        vs = x[:, :, SPEED] * np.cos(x[:, :, HEADING])
        ds = x[:, 1:, S] - x[:, :1, S]
        lat = np.abs(x[:, 1:, D] - x[:, :1, D]) < hd[:, 1:] + hd[:, :1]
        gap = np.abs(ds) - hs[:, 1:] - hs[:, :1]
        closing = np.where(ds >= 0, vs[:, :1] - vs[:, 1:], vs[:, 1:] - vs[:, :1])
        ttc = np.where(lat & (gap >= 0) & (closing > 0), gap / closing, np.inf)
        ttc = np.where(lat & (gap < 0), 0.0, ttc)
    ttc = np.where(pres[:, 1:] & pres[:, :1], ttc, np.inf)
    return float(ttc.min()) if ttc.size else math.inf


def hard_braking_caused(log: EpisodeLog, ego_lane_change_times_s) -> int:
    """Hard braking the ego's lane changes caused (module docstring): (car, lane change) pairs."""
    t = np.asarray(log.time_s, dtype=float)
    x = log.states
    pres = np.asarray(log.present, dtype=bool)
    n = x.shape[1]
    if n < 2 or not len(ego_lane_change_times_s):
        return 0
    # deceleration of every car at the later sample of each consecutive pair of present steps
    with np.errstate(invalid="ignore"):
        acc = np.full(x.shape[:2], np.nan)
        both = pres[1:] & pres[:-1]
        acc[1:] = np.where(both, np.diff(x[:, :, SPEED], axis=0) / np.diff(t)[:, None], np.nan)
        hd = _half_d(log)
        lat = np.abs(x[:, :, D] - x[:, :1, D]) < hd + hd[:, :1]
        behind = pres & pres[:, :1] & lat & (x[:, :, S] < x[:, :1, S])
        hard = behind & (acc <= -HARD_DECEL_MPS2)
    count = 0
    for t_lc in ego_lane_change_times_s:
        win = (t >= t_lc) & (t <= t_lc + HARD_BRAKING_WINDOW_S)
        count += int(hard[win, 1:].any(axis=0).sum())
    return count


def judge_trip(log: EpisodeLog, metrics, *, road=None, ego_trip=None, reached_handback: bool,
               fault: str = "", sumo_offroad=None) -> TripMetrics:
    """The trip of the ego of ``log`` (module docstring). ``metrics``: its EpisodeMetrics;
    ``ego_trip``: its EgoTrip or None; ``reached_handback``: the run ended at the ego's handback
    point or arrival; ``fault``: the run's fault tag ('' when none); ``sumo_offroad``: per logged
    step, the ego off SUMO's road (bool, (n_t,)), or None when not recorded."""
    ego = log.vehicle_ids[0]
    t = np.asarray(log.time_s, dtype=float)
    dt = float(log.dt_s)
    ev = np.asarray(log.present[:, 0], dtype=bool) if t.size else np.zeros(0, dtype=bool)
    lcs = [lc.time_s for lc in metrics.lane_changes if lc.vehicle_id == ego]
    off = int(metrics.offroad_steps[0]) if metrics.offroad_steps else 0
    sumo_off = None if sumo_offroad is None else int(np.count_nonzero(sumo_offroad))
    judged_off = off if sumo_off is None else sumo_off
    hits = [c for c in metrics.collisions if ego in c.vehicles]
    stall = stall_start_s(log) if t.size else math.nan
    if t.size:
        phi = world_heading_rad(road, log.states[:, 0, S], log.states[:, 0, HEADING])
        driven = ev.copy()
        driven[np.argmax(ev)] = False  # the takeover's pose is SUMO's (module docstring)
        a_lat, j_lat = lateral_kinematics(t, log.states[:, 0, SPEED], phi, driven)
    else:
        a_lat = j_lat = math.nan
    reason, detail = "", ""
    if hits:
        c = hits[0]
        reason, detail = "collision", f"collision {c.vehicles[0]}-{c.vehicles[1]} at t={c.first_time_s:.2f} s"
    elif fault:
        reason, detail = fault, log.reason or fault
    elif judged_off * dt >= OFFROAD_LIMIT_S - 1e-9:
        reason, detail = "offroad", (f"'{ego}' off {'SUMO' if sumo_off is not None else 'the'}'s road for {judged_off} "
                                     f"steps ({judged_off * dt:.1f} s, at least {OFFROAD_LIMIT_S:g} s fails)")
    elif math.isfinite(stall):
        reason, detail = "stalled", (f"'{ego}' below {STALL_SPEED_MPS:g} m/s for {STALL_TIME_S:g} s from t={stall:.1f} s "
                                     f"with its lane free for {STALL_FREE_M:g} m ahead")
    elif not reached_handback:
        last = float(log.states[np.flatnonzero(ev)[-1], 0, S]) if ev.any() else math.nan
        reason, detail = "stalled", (f"'{ego}' never reached its handback point before the simulation's end "
                                     f"(at s={last:.1f} m of its road)")
    trip = ego_trip
    finished = trip is not None and math.isfinite(trip.arrival_s) and trip.arrival_s >= 0.0
    return TripMetrics(
        success=not reason, reason=reason, detail=detail, reached_handback=bool(reached_handback),
        trip_time_s=float(trip.duration_s) if finished else math.nan,
        time_loss_s=float(trip.time_loss_s) if trip is not None else math.nan,
        offroad_steps=off, sumo_offroad_steps=sumo_off, lane_changes=len(lcs), hard_braking_caused=hard_braking_caused(log, lcs),
        min_ttc_s=ego_min_ttc_s(log) if t.size else math.inf, stalled_at_s=stall,
        max_abs_lat_accel_mps2=a_lat, max_abs_lat_jerk_mps3=j_lat,
    )
