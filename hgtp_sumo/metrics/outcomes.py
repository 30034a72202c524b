"""The paper's outcome vocabulary: classify an episode in the words of its case studies.

Fisac et al. (ICRA 2019) describe their case studies in words -- the AV "merges ahead", "passes the
human in the right lane but does not merge", "stays behind", "overtakes and merges back". This
module turns an episode's metrics (the typed :class:`~hgtp_sumo.metrics.episode.EpisodeMetrics`
of ``metrics.compute``, or of a run folder via :func:`hgtp_sumo.runner.run_folder.load_metrics`) plus a few
time series of its log (:class:`Track`) into those words (:class:`Outcome`). What the paper
expected of each case, and the check against it, belong to the reproduction
(:mod:`hgtp_sumo.reproduce.paper`). Pure functions; no SUMO, no planners.

Notation (road frame, SI): ``x_rel(t) = s_ego(t) - s_human(t)`` (centre to centre; the two cars
have equal lengths, so also front to front), ``d`` lateral (+ left, 0 = centre of the right lane),
lanes indexed from the right. The ego has *passed* the human once ``x_rel > L`` (its rear is
ahead of her front, ``L`` = the mean car length). Outcome kinds (:data:`OUTCOME_KINDS`):

    collision                 our geometric collision metric fired (takes precedence)
    merged_ahead              merge scenario: ends ahead of the human in her lane (the success predicate)
    overtook_merged_back      overtaking scenario: left her lane, passed, ended ahead in her lane
    ahead_in_lane             ends ahead in her lane without ever leaving its lane (she yielded)
    displaced_human           ends ahead in the lane the human started in, after she moved to another lane
    passed_not_merged         ends ahead of the human but in another lane than hers
    stayed_behind             ends behind the human (any lane)

Thresholds of the outcome words are module constants, named, so the report can print them. The
kind is a coarse summary; :class:`Outcome` also carries the episode's finer
:class:`~hgtp_sumo.metrics.descriptors.OutcomeDescriptor` (both cars' lane sequences, the final
order with an ``alongside`` band, whether she yielded), which comparisons and the paper's
statements read.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..road.lanes import LaneGrid
from ..types import D, S, SPEED, EpisodeLog
from .descriptors import OutcomeDescriptor, outcome_descriptor

if TYPE_CHECKING:
    from .episode import EpisodeMetrics

OUTCOME_KINDS: tuple[str, ...] = (
    "collision", "merged_ahead", "overtook_merged_back", "ahead_in_lane", "displaced_human", "passed_not_merged",
    "stayed_behind",
)

LABELS: dict[str, str] = {
    "collision": "collided",
    "merged_ahead": "merged ahead",
    "overtook_merged_back": "overtook and merged back",
    "ahead_in_lane": "ended ahead in her lane (no lane change)",
    "displaced_human": "took her lane ahead of her; she moved to the other lane",
    "passed_not_merged": "passed in the other lane but did not merge",
    "stayed_behind": "stayed behind",
}

#: A "merge attempt" (influence study): the ego moved this far [m] toward the human's lane ...
MERGE_ATTEMPT_LATERAL_M = 0.925  # a quarter of a 3.7 m lane
#: "Closing in" (hierarchical_4d, overtaking): the gap behind the human shrank by at least this [m]
#: before the ego first changed lane.
CLOSE_IN_MIN_M = 2.0
#: "Brakes hard": the ego's peak deceleration [m/s^2] is at least this.
HARD_BRAKE_MPS2 = 2.5
#: "Accelerates, then brakes": the ego's peak speed exceeds its start speed by this [m/s] ...
ACCEL_MIN_MPS = 0.5
#: ... and it later loses at least this much of it [m/s].
BRAKE_AFTER_PEAK_MPS = 0.5


@dataclass(frozen=True)
class Track:
    """The few time series of a two-car episode that the classification needs.

    ``time_s`` (T,) [s]; ``ego``, ``human`` (T, 4) ``[s, d, heading, speed]`` (NaN when absent);
    ``ego_accel_mps2`` (T,) [m/s^2] (the controls the ego reported, NaN when unknown);
    ``car_length_m`` [m]; ``lane_centers_m`` and ``lane_widths_m`` of the road, right lane first;
    ``lane_grid``: the lanes at every ``s`` (None: those lanes everywhere). Lane indices come from
    the road package's lane rule (clamped: off-road centres count as the outermost lane).
    """

    time_s: np.ndarray
    ego: np.ndarray
    human: np.ndarray
    ego_accel_mps2: np.ndarray
    car_length_m: float
    lane_centers_m: tuple[float, ...]
    lane_widths_m: tuple[float, ...]
    lane_grid: LaneGrid | None = None

    def __post_init__(self) -> None:
        t = np.asarray(self.time_s)
        if t.ndim != 1 or t.size < 2:
            raise ValueError(f"time_s must have shape (T,) with T >= 2, got {t.shape}")
        for name in ("ego", "human"):
            a = np.asarray(getattr(self, name))
            if a.shape != (t.size, 4):
                raise ValueError(f"{name} must have shape ({t.size}, 4), got {a.shape}")
        if np.asarray(self.ego_accel_mps2).shape != (t.size,):
            raise ValueError(f"ego_accel_mps2 must have shape ({t.size},)")
        if len(self.lane_centers_m) != len(self.lane_widths_m) or not self.lane_centers_m:
            raise ValueError("lane_centers_m and lane_widths_m must be non-empty and of equal length")

    def lanes(self) -> LaneGrid:
        return self.lane_grid if self.lane_grid is not None else LaneGrid.single(self.lane_centers_m, self.lane_widths_m)

    def lane_of(self, d_m: float, s_m: float = 0.0) -> int:
        """Index of the lane holding ``d_m`` at ``s_m`` by the lane rule, clamped (NaN -> -1)."""
        if not (math.isfinite(d_m) and math.isfinite(s_m)):
            return -1
        return int(self.lanes().lane_index(s_m, d_m))

    def lane_centre(self, j: int, s_m: float = 0.0) -> float:
        """Centre of lane ``j`` at ``s_m`` [m]."""
        return self.lanes().lane(s_m, j)[0]


def track_from_log(log: EpisodeLog, human_id: str | None = None) -> Track:
    """The :class:`Track` of ``log``'s ego and ``human_id`` (None: the first non-ego vehicle)."""
    e = log.index(log.ego_id)
    hid = human_id if human_id is not None else next(v for v in log.vehicle_ids if v != log.ego_id)
    h = log.index(hid)
    return Track(
        time_s=np.asarray(log.time_s, dtype=float),
        ego=np.asarray(log.states[:, e, :], dtype=float),
        human=np.asarray(log.states[:, h, :], dtype=float),
        ego_accel_mps2=np.asarray(log.accel_mps2[:, e], dtype=float),
        car_length_m=float(0.5 * (log.lengths_m[e] + log.lengths_m[h])),
        lane_centers_m=tuple(float(c) for c in log.lane_centers_m),
        lane_widths_m=tuple(float(w) for w in log.lane_widths_m),
        lane_grid=log.lane_grid,
    )


@dataclass(frozen=True)
class Outcome:
    """One episode in the paper's words, with the times and figures the report prints.

    Times in [s] from the episode start (None: did not happen); distances [m]; speeds [m/s].
    ``scenario_kind`` is ``merge`` (the ego starts in another lane than the human) or
    ``overtake`` (same lane). ``merge_time_s``: the success time (entered her lane ahead of her);
    ``out_time_s`` / ``back_time_s``: the ego's first lane change and its last change into her
    lane (overtaking); ``passed_time_s``: first time ``x_rel > L``. ``closed_in_m``: how much
    the gap behind the human shrank before the ego's first lane change (positive = closed in).
    ``merge_attempt_before_pass``: the ego moved ``MERGE_ATTEMPT_LATERAL_M`` toward her lane
    while not yet past her. ``peak_decel_mps2``: the largest ego deceleration (>= 0).
    """

    kind: str
    scenario_kind: str
    success: bool
    collision: bool
    lane_change_times_s: tuple[float, ...]
    success_time_s: float | None
    merge_time_s: float | None
    out_time_s: float | None
    back_time_s: float | None
    passed_time_s: float | None
    final_gap_m: float
    final_rel_s_m: float
    final_lane: int
    max_speed_mps: float
    start_speed_mps: float
    final_speed_mps: float
    min_gap_m: float
    min_ttc_s: float
    replan_p95_ms: float
    fallback_count: int
    closed_in_m: float
    merge_attempt_before_pass: bool
    merge_attempt_time_s: float | None
    peak_decel_mps2: float
    accelerated_then_braked: bool
    #: The episode's outcome descriptor by descriptor (lanes, final order, yield, merge time).
    descriptor: OutcomeDescriptor

    @property
    def label(self) -> str:
        return LABELS[self.kind]


def _none_if_nan(x: float) -> float | None:
    return None if math.isnan(x) else float(x)


def classify(metrics: "EpisodeMetrics", track: Track) -> Outcome:
    """Classify one episode. ``metrics``: its :class:`~hgtp_sumo.metrics.episode.EpisodeMetrics`
    (read: success, collision, the ego's lane-change times, success time, the main human's final
    lead, max speed, min gap and TTC, the ego's replan p95 and the fallbacks); ``track``: the
    episode's :class:`Track`. Raises ``ValueError`` when the ego or human never appears."""
    t = track.time_s
    ego, hum = track.ego, track.human
    ok = np.all(np.isfinite(ego), axis=1) & np.all(np.isfinite(hum), axis=1)
    if not ok.any():
        raise ValueError("the ego and the human are never both present")
    idx = np.flatnonzero(ok)
    i0, i1 = int(idx[0]), int(idx[-1])
    x_rel = ego[:, S] - hum[:, S]
    L = track.car_length_m

    # Lanes compared in one cross-section, the ego's (so a lane drop between the cars does not
    # make one lane two numbers): at the start, and at the end.
    s0, s1 = float(ego[i0, S]), float(ego[i1, S])
    ego_lane0 = track.lane_of(float(ego[i0, D]), s0)
    hum_lane0 = track.lane_of(float(hum[i0, D]), s0)
    scenario_kind = "overtake" if ego_lane0 == hum_lane0 else "merge"
    hum_lane_final = track.lane_of(float(hum[i1, D]), s1)
    final_lane = track.lane_of(float(ego[i1, D]), s1)
    hum_lane0_at_end = track.lane_of(float(hum[i0, D]), s1)  # her starting lane where the ego ends

    lc = tuple(float(x) for x in metrics.ego_lane_change_times_s)
    success = bool(metrics.success)
    collision = bool(metrics.collision)
    succ_t = _none_if_nan(metrics.success_time_s)
    final_rel = float(x_rel[i1])

    if collision:
        kind = "collision"
    elif final_rel > 0.0 and final_lane == hum_lane0_at_end and hum_lane_final != hum_lane0_at_end:
        # She moved over and the ego took her lane ahead of her. The scenarios' success predicate
        # counts this (it names the left lane, not her final lane); the outcome still says so.
        kind = "displaced_human"
    elif success and scenario_kind == "merge":
        kind = "merged_ahead"
    elif success and lc:
        kind = "overtook_merged_back"
    elif success:
        kind = "ahead_in_lane"
    elif final_rel > 0.0 and final_lane != hum_lane_final:
        kind = "passed_not_merged"
    elif final_rel <= 0.0:
        kind = "stayed_behind"
    else:  # ahead, in her lane, but the success predicate said no (e.g. not held long enough)
        kind = "passed_not_merged"

    passed = np.flatnonzero(ok & (x_rel > L))
    passed_time = float(t[passed[0]]) if passed.size else None

    out_time = lc[0] if (scenario_kind == "overtake" and lc) else None
    back_time = lc[-1] if (scenario_kind == "overtake" and len(lc) >= 2 and success) else None
    merge_time = succ_t if (scenario_kind == "merge" and success) else None

    # Closing in: gap behind the human (x_rel < 0) at the start vs its smallest value before the
    # first lane change (or the whole episode without one).
    end = int(np.searchsorted(t, lc[0])) if lc else i1 + 1
    window = idx[idx < max(end, i0 + 1)]
    behind0 = -float(x_rel[i0])
    closed_in = behind0 - float(np.min(-x_rel[window])) if window.size else 0.0

    # Merge attempt before passing: lateral motion toward her lane while x_rel <= L.
    attempt_t = None
    if scenario_kind == "merge":
        toward = np.sign(track.lane_centre(hum_lane0, s0) - track.lane_centre(ego_lane0, s0))
        moved = toward * (ego[:, D] - ego[i0, D])
        hits = np.flatnonzero(ok & (moved >= MERGE_ATTEMPT_LATERAL_M) & (x_rel <= L))
        attempt_t = float(t[hits[0]]) if hits.size else None

    acc = np.asarray(track.ego_accel_mps2, dtype=float)
    v = ego[:, SPEED]
    # Deceleration from the speed trace (what happened), not only from the commands.
    dv = np.diff(v[idx]) / np.diff(t[idx]) if idx.size >= 2 else np.zeros(0)
    peak_decel = max(0.0, float(-np.nanmin(dv)) if dv.size else 0.0,
                     float(-np.nanmin(acc)) if np.isfinite(acc).any() else 0.0)
    v_ok = v[idx]
    k_peak = int(np.argmax(v_ok))
    v0 = float(v_ok[0])
    acc_then_brake = bool(v_ok[k_peak] >= v0 + ACCEL_MIN_MPS
                          and float(np.min(v_ok[k_peak:])) <= v_ok[k_peak] - BRAKE_AFTER_PEAK_MPS)

    return Outcome(
        kind=kind,
        scenario_kind=scenario_kind,
        success=success,
        collision=collision,
        lane_change_times_s=lc,
        success_time_s=succ_t,
        merge_time_s=merge_time,
        out_time_s=out_time,
        back_time_s=back_time,
        passed_time_s=passed_time,
        final_gap_m=float(metrics.final_lead_m),
        final_rel_s_m=final_rel,
        final_lane=final_lane,
        max_speed_mps=float(np.max(v_ok)) if math.isnan(metrics.max_speed_mps) else float(metrics.max_speed_mps),
        start_speed_mps=v0,
        final_speed_mps=float(v_ok[-1]),
        min_gap_m=float(metrics.min_gap_m),
        min_ttc_s=float(metrics.min_ttc_s),
        replan_p95_ms=float(metrics.ego_replan_p95_ms),
        fallback_count=int(metrics.fallback_count),
        closed_in_m=float(closed_in),
        merge_attempt_before_pass=attempt_t is not None,
        merge_attempt_time_s=attempt_t,
        peak_decel_mps2=float(peak_decel),
        accelerated_then_braked=acc_then_brake,
        descriptor=outcome_descriptor(track, collision),
    )


def describe(o: Outcome) -> str:
    """One line: the outcome label with its times (s)."""
    parts = [o.label]
    if o.kind == "merged_ahead" and o.merge_time_s is not None:
        parts.append(f"at {o.merge_time_s:.1f} s")
    if o.kind == "overtook_merged_back":
        if o.out_time_s is not None:
            parts.append(f"out {o.out_time_s:.1f} s")
        if o.back_time_s is not None:
            parts.append(f"back {o.back_time_s:.1f} s")
    if o.kind == "passed_not_merged" and o.passed_time_s is not None:
        parts.append("(ahead from the start)" if o.passed_time_s <= 0.0 else f"(passed at {o.passed_time_s:.1f} s)")
    if o.kind == "collision":
        parts.append(f"(final gap {o.final_gap_m:.1f} m)")
    return " ".join(parts)
