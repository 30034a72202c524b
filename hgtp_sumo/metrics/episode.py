"""Metrics of one episode, computed from the log by our own geometry (never trusted from SUMO).

Notation (road frame, docs/design.md 'Road frame'): vehicle ``i`` at step ``t`` has centre ``(s, d)`` [m], heading
``psi`` [rad] from the road direction (CCW), speed ``v`` [m/s], length ``L`` and width ``W`` [m].
Its footprint is the oriented rectangle ``[s, d, psi, L, W]``; the half extents of that
rectangle's axis-aligned box along the road axes are

    h_s = (L |cos psi| + W |sin psi|) / 2          (along s)
    h_d = (L |sin psi| + W |cos psi|) / 2          (along d)

For a pair ``(i, j)`` with ``j`` the one further along the road (``s_j >= s_i``):

- *collision*: the oriented rectangles intersect (separating-axis test,
  :func:`hgtp_sumo.geometry.rectangles_overlap`; touching counts). An axis-aligned-box test,
  which is a necessary condition, runs vectorised first so the exact test only sees candidates.
- *clearance*: the Euclidean distance between the two rectangles (0 when they collide), the exact
  distance between disjoint convex polygons = min over vertex-to-edge distances both ways.
- *lateral overlap*: ``|d_i - d_j| < h_d,i + h_d,j`` (strict: cars exactly side by side with no
  lateral overlap are not "in the same lane").
- *bumper gap*: ``g = (s_j - h_s,j) - (s_i + h_s,i)``, the follower's front to the leader's rear.
- *time to collision*: ``TTC = g / c`` with closing speed ``c = v_i cos psi_i - v_j cos psi_j``,
  at steps with lateral overlap, ``g >= 0`` and ``c > 0``; 0 at steps where they collide; inf when
  never defined.
- *lead* of the ego over a human: ``(s_ego - h_s,ego) - (s_h + h_s,h)``, the ego's rear bumper
  ahead of the human's front bumper (the quantity of ``SuccessConfig.min_lead_m``).

Lane of a vehicle: the road package's lane rule (:func:`hgtp_sumo.road.lanes.lane_rule`) applied
to its centre ``d`` with the lanes present at its own ``s`` (``EpisodeLog.lanes()``; boundaries
halfway between adjacent lane borders; off-road centres map to the outermost lane there). Where
lanes are added or dropped the index of a lane changes along ``s`` (lane 0 is the rightmost lane
present); a *lane change* is therefore a crossing of a lane border, found by comparing consecutive
positions in one cross-section (the later sample's), so renumbering alone never counts. It happens
at the time the centre crosses the border (linear interpolation between samples) into a lane that
is then *held*: the vehicle stays in it for at least ``lane_hold_s``, or until the end of its
record ending in the inner half of the lane. Shorter visits (a car straddling the line) are not
changes. *Off-road*: the footprint's lateral extent leaves the road edges at the car's ``s`` and
is not inside a lane of a vehicle's approach there (``EpisodeLog.approach_grid``, an on-ramp).

Ego kinematics are *finite differences of the logged states* over the logged times, not the
drivers' reported controls: ``a_k = (v_{k+1} - v_k) / (t_{k+1} - t_k)`` at the interval midpoints
and ``jerk = diff(a) / diff(t_mid)``; likewise the lateral acceleration from ``d``. Differences
are only taken between consecutive steps at which the ego is present.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..config.scenario import SuccessConfig
from ..geometry import rectangles_overlap
from ..road.lanes import LaneGrid
from ..types import D, HEADING, S, SPEED, EpisodeLog
from .pairs import footprint_distances, near_pairs
from .safety import SafetyMetrics, compute_safety
from .scene import SceneMetrics, compute_scene
from .sumo_outputs import SumoSummary
from .traffic import TrafficMetrics

# --------------------------------------------------------------------------------- results


@dataclass(frozen=True, slots=True)
class Collision:
    """Footprints of ``vehicles`` (ids, log order) intersected at ``n_steps`` logged steps,
    first at ``first_time_s`` and last at ``last_time_s`` [s]."""

    vehicles: tuple[str, str]
    first_time_s: float
    last_time_s: float
    n_steps: int


@dataclass(frozen=True, slots=True)
class SumoCollision:
    """One collision as SUMO reported it (``simulation.getCollisions``), recorded for comparison."""

    time_s: float
    collider: str
    victim: str


@dataclass(frozen=True, slots=True)
class LaneChange:
    """``vehicle_id`` crossed from ``from_lane`` into ``to_lane`` at ``time_s`` [s] and held it."""

    vehicle_id: str
    time_s: float
    from_lane: int
    to_lane: int


@dataclass(frozen=True, slots=True)
class EgoHumanMetrics:
    """Relation of the ego to one human over the episode (distances [m], times [s]).

    ``min_gap_m``: smallest bumper gap at steps where their lateral extents overlap (inf if they
    never shared a lateral band); ``min_ttc_s``: smallest TTC (inf if never closing while
    laterally overlapping); ``min_clearance_m``: smallest distance between the footprints;
    ``final_rel_s_m``: ``s_ego - s_human`` and ``final_lead_m``: the ego's rear bumper ahead of the
    human's front bumper, at the last step both were present (NaN if never together).
    """

    human_id: str
    min_gap_m: float
    min_gap_time_s: float
    min_ttc_s: float
    min_ttc_time_s: float
    min_clearance_m: float
    min_clearance_time_s: float
    final_rel_s_m: float
    final_lead_m: float


@dataclass(frozen=True, slots=True)
class ReplanStats:
    """Decision wall times of one planning vehicle [ms] (NaN steps ignored) and its fallbacks."""

    vehicle_id: str
    n_replans: int
    p50_ms: float
    p95_ms: float
    max_ms: float
    fallback_count: int


@dataclass(frozen=True)
class BeliefChange:
    """The ego's MAP hypothesis became ``hypothesis`` at ``time_s`` [s]."""

    time_s: float
    hypothesis: str


@dataclass(frozen=True)
class BeliefSummary:
    """The adaptive planner's belief over human-model hypotheses (:func:`belief_summary`):
    ``hypotheses`` (names, in the series' order), ``final`` (name -> belief at the last step that
    has one), ``map_final`` and ``map_changes`` (one entry per change of the MAP hypothesis, the
    first at the first step with a belief)."""

    hypotheses: tuple[str, ...]
    final: dict[str, float]
    map_final: str
    map_changes: tuple[BeliefChange, ...]


@dataclass(frozen=True)
class EpisodeMetrics:
    """Everything :func:`compute` measures about one episode. Per-vehicle tuples follow
    ``vehicle_ids`` (ego first). ``metrics.json`` is its JSON form, written and read in one place:
    :func:`hgtp_sumo.runner.run_folder.metrics_to_json` / :func:`hgtp_sumo.runner.run_folder.metrics_from_json`."""

    scenario_name: str
    config_hash: str
    seed: int
    status: str
    reason: str
    vehicle_ids: tuple[str, ...]
    n_steps: int
    duration_s: float
    # success predicate
    success: bool
    success_kind: str
    success_other: str | None
    success_lane: int | None
    success_reason: str
    success_time_s: float
    # collisions (ours) and SUMO's cross-check
    collisions: tuple[Collision, ...]
    sumo_collisions: tuple[SumoCollision, ...]
    sumo_missed_pairs: tuple[tuple[str, str], ...]
    sumo_only_pairs: tuple[tuple[str, str], ...]
    # distances
    ego_humans: tuple[EgoHumanMetrics, ...]
    min_gap_m: float
    min_ttc_s: float
    min_ttc_vehicles: tuple[str, str] | None
    min_ttc_time_s: float
    # lanes
    lane_changes: tuple[LaneChange, ...]
    final_lanes: tuple[int, ...]
    offroad_steps: tuple[int, ...]
    # ego kinematics (finite differences of the logged states)
    max_speed_mps: float
    min_speed_mps: float
    max_abs_accel_mps2: float
    max_abs_jerk_mps3: float
    max_abs_lat_accel_mps2: float
    # planners
    replan: tuple[ReplanStats, ...]
    fallback_count: int
    # the safety envelope and who caused each collision (metrics/safety.py)
    safety: SafetyMetrics | None = None
    # the adaptive planner's belief (None when the ego reports none), see belief_summary
    belief: BeliefSummary | None = None
    # background traffic around the ego (metrics/traffic.py); None without a traffic: section
    traffic: TrafficMetrics | None = None
    # each planning car's scene: its partner choice and its others (metrics/scene.py); None when
    # no vehicle planned or the log has no partner column
    scene: SceneMetrics | None = None

    # run-level figures: the trajectory's hash (compute), the run's wall time [s] (run / attach),
    # SUMO's own outputs read back (metrics/sumo_outputs.py, None when no SUMO output was asked
    # for) and keys an entry point adds (attach: ego_id, takeover_time_s,
    # backend), in their order
    trajectory_hash: str = ""
    wall_s: float = math.nan
    sumo: SumoSummary | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def not_started(cls, scenario_name: str, status: str, reason: str, success_reason: str, *,
                    config_hash: str | None = None, seed: int | None = None) -> "EpisodeMetrics":
        """The metrics of an episode that failed before its first observation (``n_steps == 0``;
        nothing was measured; ``metrics.json`` then holds only the identification, the status and
        ``success_reason``). ``config_hash``/``seed`` None: not known to the caller (attach)."""
        nan = math.nan
        return cls(
            scenario_name=scenario_name, config_hash=config_hash, seed=seed, status=status, reason=reason,
            vehicle_ids=(), n_steps=0, duration_s=nan, success=False, success_kind="", success_other=None,
            success_lane=None, success_reason=success_reason, success_time_s=nan, collisions=(), sumo_collisions=(),
            sumo_missed_pairs=(), sumo_only_pairs=(), ego_humans=(), min_gap_m=math.inf, min_ttc_s=math.inf,
            min_ttc_vehicles=None, min_ttc_time_s=nan, lane_changes=(), final_lanes=(), offroad_steps=(),
            max_speed_mps=nan, min_speed_mps=nan, max_abs_accel_mps2=nan, max_abs_jerk_mps3=nan,
            max_abs_lat_accel_mps2=nan, replan=(), fallback_count=0,
        )

    @property
    def started(self) -> bool:
        """False for :meth:`not_started` metrics (no step was observed)."""
        return self.n_steps > 0

    @property
    def collision(self) -> bool:
        """True when any two footprints intersected at any step (our geometry)."""
        return bool(self.collisions)

    @property
    def first_collision_time_s(self) -> float:
        return min((c.first_time_s for c in self.collisions), default=math.nan)

    def lane_change_times_s(self, vehicle_id: str) -> tuple[float, ...]:
        """Times [s] of the lane changes of ``vehicle_id``, in order."""
        return tuple(lc.time_s for lc in self.lane_changes if lc.vehicle_id == vehicle_id)

    @property
    def ego_id(self) -> str | None:
        return self.vehicle_ids[0] if self.vehicle_ids else None

    @property
    def ego_lane_change_times_s(self) -> tuple[float, ...]:
        """Times [s] of the ego's lane changes, in order."""
        return self.lane_change_times_s(self.ego_id) if self.vehicle_ids else ()

    @property
    def main_human(self) -> EgoHumanMetrics | None:
        """The success criterion's human (the first human for ``no_collision``), None without one."""
        want = self.success_other
        for h in self.ego_humans:
            if want is None or h.human_id == want:
                return h
        return None

    @property
    def final_lead_m(self) -> float:
        """The ego's rear bumper ahead of the main human's front bumper at the last step both were
        present [m] (NaN without a main human)."""
        h = self.main_human
        return h.final_lead_m if h is not None else math.nan

    @property
    def final_rel_s_m(self) -> float:
        """``s_ego - s_human`` of the main human at the last common step [m] (NaN without one)."""
        h = self.main_human
        return h.final_rel_s_m if h is not None else math.nan

    @property
    def ego_replan(self) -> ReplanStats | None:
        """The ego's decision times (None when the ego is not a planner)."""
        return next((r for r in self.replan if r.vehicle_id == self.ego_id), None)

    @property
    def ego_replan_p95_ms(self) -> float:
        r = self.ego_replan
        return r.p95_ms if r is not None else math.nan

    @property
    def shield_interventions(self) -> int | None:
        """Ego steps whose command the safety envelope replaced (None: not measured)."""
        return self.safety.intervention_steps if self.safety is not None else None

    @property
    def ego_caused_collisions(self) -> int | None:
        return self.safety.ego_caused_collisions if self.safety is not None else None


# --------------------------------------------------------------------------------- geometry


def _extents(states: np.ndarray, lengths: np.ndarray, widths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Half extents (h_s, h_d) of each footprint's axis-aligned box, shapes (T, N) [m]."""
    c = np.abs(np.cos(states[..., HEADING]))
    si = np.abs(np.sin(states[..., HEADING]))
    return 0.5 * (lengths * c + widths * si), 0.5 * (lengths * si + widths * c)


def lane_index(d_m: np.ndarray, lane_centers_m: tuple[float, ...], lane_widths_m: tuple[float, ...]) -> np.ndarray:
    """Lane containing each lateral position ``d_m`` (any shape) [m] with one cross-section of
    lanes -> int array, same shape: the road package's lane rule, clamped (centres off the paved
    road map to the outermost lane; use the road edges to detect off-road). NaN maps to -1."""
    d = np.asarray(d_m, dtype=float)
    return LaneGrid.single(lane_centers_m, lane_widths_m).lane_index(np.zeros(d.shape), d)


def held_lane_changes(
    vid: str, t: np.ndarray, s: np.ndarray, d: np.ndarray, lanes: np.ndarray, grid: LaneGrid, hold_s: float,
) -> list[LaneChange]:
    """Held lane changes of one vehicle from its valid samples ``t``, ``s``, ``d`` and ``lanes``
    (its lane index at each sample), each shape (K,), by the rule of :func:`compute`."""
    if t.shape[0] < 2:
        return []
    prev_here = grid.lane_index(s[1:], d[:-1])  # the previous position's lane in the next cross-section
    cont = lanes - np.concatenate(([0], np.cumsum(prev_here - lanes[:-1])))
    return _held_changes(vid, t, s, d, lanes, prev_here, cont, grid, hold_s)


def _held_changes(
    vid: str, t: np.ndarray, s: np.ndarray, d: np.ndarray, lanes: np.ndarray, prev_here: np.ndarray, cont: np.ndarray,
    grid: LaneGrid, hold_s: float,
) -> list[LaneChange]:
    """Held lane changes of one vehicle from its valid samples (t, s, d, lane), each shape (K,),
    K >= 2; ``prev_here`` (K-1,): each previous sample's lane in the next sample's cross-section;
    ``cont`` (K,): the lanes numbered as the first sample's cross-section does (the index minus the
    renumbering met along ``s``), so it changes only where the car crosses a border."""
    k = t.shape[0]
    starts = np.concatenate(([0], np.flatnonzero(np.diff(cont)) + 1))
    ends = np.concatenate((starts[1:], [k]))  # exclusive
    out: list[LaneChange] = []
    committed = int(cont[0])
    eps = 1e-9
    for a, b in zip(starts[1:], ends[1:]):
        lane_c = int(cont[a])
        last = b == k
        # Time in the lane: from entering (sample a) to leaving (sample b) or the end of the record.
        duration = (t[b] if not last else t[k - 1]) - t[a]
        held = duration >= hold_s - eps
        if not held and last:
            c_end, w_end = grid.lane(s[k - 1], int(lanes[k - 1]))
            held = abs(d[k - 1] - c_end) <= 0.25 * w_end
        if not held or lane_c == committed:
            if held:
                committed = lane_c
            continue
        lane = int(lanes[a])
        prev = int(prev_here[a - 1])
        # The border crossed last on the way from prev to lane (the one adjacent to the new lane),
        # in the cross-section at sample a.
        bnd = grid.border(s[a], lane - 1 if lane > prev else lane)
        d0, d1 = d[a - 1], d[a]
        w = (bnd - d0) / (d1 - d0) if d1 != d0 else 1.0
        tc = float(t[a - 1] + min(max(w, 0.0), 1.0) * (t[a] - t[a - 1]))
        out.append(LaneChange(vid, tc, committed + int(lanes[a] - cont[a]), lane))
        committed = lane_c
    return out


# --------------------------------------------------------------------------------- compute


def _validate(log: EpisodeLog) -> tuple[int, int]:
    t = np.asarray(log.time_s)
    if t.ndim != 1 or t.shape[0] < 1:
        raise ValueError(f"EpisodeLog.time_s must have shape (T,) with T >= 1, got {t.shape}")
    n_t = t.shape[0]
    n = len(log.vehicle_ids)
    if n < 1:
        raise ValueError("EpisodeLog.vehicle_ids must name at least the ego")
    expect = {
        "states": (n_t, n, 4), "present": (n_t, n), "accel_mps2": (n_t, n), "steer_rad": (n_t, n),
        "replan_ms": (n_t, n), "fallback": (n_t, n), "lengths_m": (n,), "widths_m": (n,),
    }
    for name, shape in expect.items():
        got = np.shape(getattr(log, name))
        if got != shape:
            raise ValueError(f"EpisodeLog.{name} must have shape {shape}, got {got}")
    if n_t > 1 and not np.all(np.diff(t) > 0):
        raise ValueError("EpisodeLog.time_s must be strictly increasing")
    if len(log.lane_centers_m) < 1 or len(log.lane_centers_m) != len(log.lane_widths_m):
        raise ValueError("EpisodeLog.lane_centers_m and lane_widths_m must be non-empty and of equal length")
    if log.vehicle_ids[0] != log.ego_id:
        raise ValueError(f"EpisodeLog.vehicle_ids[0] must be the ego '{log.ego_id}', got '{log.vehicle_ids[0]}'")
    return n_t, n


def _finite_diff(t: np.ndarray, x: np.ndarray, valid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First and second finite differences of ``x(t)`` over consecutive valid samples.

    Returns (dx/dt at interval midpoints, d2x/dt2 at the interior midpoints of those); entries
    spanning an invalid sample are NaN. Shapes (T-1,), (T-2,) (empty if too short)."""
    xv = np.where(valid, x, np.nan)
    dt = np.diff(t)
    rate = np.diff(xv) / dt
    tm = 0.5 * (t[1:] + t[:-1])
    rate2 = np.diff(rate) / np.diff(tm) if rate.shape[0] >= 2 else np.zeros(0)
    return rate, rate2


def _nanmax_abs(x: np.ndarray) -> float:
    x = np.abs(x[np.isfinite(x)])
    return float(x.max()) if x.size else math.nan


def compute(log: EpisodeLog, success: SuccessConfig, *, lane_hold_s: float = 1.0) -> EpisodeMetrics:
    """Measure one episode.

    ``log``: the :class:`~hgtp_sumo.types.EpisodeLog` (T steps, N vehicles, ego at index 0; absent
    vehicles have NaN state rows). ``success``: the scenario's criterion. ``lane_hold_s`` [s]: how
    long a vehicle must stay in a new lane for the crossing to count as a lane change (see the
    module docstring). Pure function of its inputs; raises ``ValueError`` on a malformed log or a
    ``success.other`` that is not in the log.

    Cost: linear in the present samples (vehicle, step) -- all work is on them, in long format; the
    pairs of vehicles are the nearby pairs of each step (:mod:`hgtp_sumo.metrics.pairs`), never all
    pairs; the ego is measured against every vehicle at every step both are present.
    """
    n_t, n = _validate(log)
    if not (lane_hold_s >= 0.0 and math.isfinite(lane_hold_s)):
        raise ValueError(f"lane_hold_s must be a finite number >= 0, got {lane_hold_s}")
    t = np.asarray(log.time_s, dtype=float)
    x = np.asarray(log.states, dtype=float)
    lengths = np.asarray(log.lengths_m, dtype=float)
    widths = np.asarray(log.widths_m, dtype=float)
    ids = tuple(log.vehicle_ids)
    rows, valid = _present_rows(x, np.asarray(log.present, dtype=bool), lengths, widths)
    grid = log.lanes()

    # ---- pairs: collisions (exact test on the nearby box candidates) and the smallest TTC
    near = near_pairs(rows.step, rows.veh, rows.s, rows.d, rows.hs, rows.hd, rows.u)
    hits: dict[tuple[int, int], list[int]] = {}
    for ri, rj in zip(near.cand_row_i.tolist(), near.cand_row_j.tolist()):
        if rectangles_overlap(rows.footprint(ri), rows.footprint(rj)):
            hits.setdefault((int(rows.veh[ri]), int(rows.veh[rj])), []).append(int(rows.step[ri]))
    collisions = []
    for (i, j), ks in hits.items():
        ks = sorted(set(ks))
        collisions.append(Collision((ids[i], ids[j]), float(t[ks[0]]), float(t[ks[-1]]), len(ks)))
    collisions.sort(key=lambda c: (c.first_time_s, c.vehicles))
    best = (near.ttc_s, near.ttc_i, near.ttc_j, near.ttc_step)
    for (i, j), ks in hits.items():  # colliding steps have TTC 0
        best = min(best, (0.0, i, j, min(ks)))
    min_ttc = float(best[0])
    min_ttc_pair = (ids[best[1]], ids[best[2]]) if math.isfinite(min_ttc) else None
    min_ttc_time = float(t[best[3]]) if math.isfinite(min_ttc) else math.nan

    # ---- the ego against every human: gaps, TTC, clearance, final relation
    ego_h = _ego_humans(rows, t, ids, hits)
    min_gap = min((h.min_gap_m for h in ego_h), default=math.inf)

    # ---- SUMO's own reports, compared by unordered pair
    sumo = tuple(SumoCollision(float(a), str(b), str(c)) for a, b, c in log.sumo_collisions)
    ours_pairs = {frozenset(c.vehicles) for c in collisions}
    sumo_pairs = {frozenset((c.collider, c.victim)) for c in sumo}
    order = {v: k for k, v in enumerate(ids)}

    def _sorted_pairs(pairs: set) -> tuple[tuple[str, str], ...]:
        out = [tuple(sorted(p, key=lambda v: (order.get(v, n), v))) for p in pairs]
        return tuple(sorted(out, key=lambda p: (order.get(p[0], n), order.get(p[1], n), p)))

    # ---- lanes, lane changes, off-road (per row; a Python loop only over vehicles that cross a border)
    lane_changes, final_lanes, offroad = _lanes(rows, t, ids, grid, log.approach_grid, lane_hold_s)
    lane_changes.sort(key=lambda lc: (lc.time_s, order[lc.vehicle_id]))

    # ---- ego kinematics from the logged states
    ev = valid[:, 0]
    spd = np.where(ev, x[:, 0, SPEED], np.nan)
    acc, jerk = _finite_diff(t, x[:, 0, SPEED], ev)
    _, lat_acc = _finite_diff(t, x[:, 0, D], ev)
    max_speed = float(np.nanmax(spd)) if ev.any() else math.nan
    min_speed = float(np.nanmin(spd)) if ev.any() else math.nan

    # ---- planners
    replan_ms = np.asarray(log.replan_ms, dtype=float)
    fallback = np.asarray(log.fallback, dtype=bool)
    finite = np.isfinite(replan_ms)
    replan: list[ReplanStats] = []
    for i in np.flatnonzero(finite.any(axis=0)):
        r = replan_ms[finite[:, i], i]
        replan.append(ReplanStats(ids[i], int(r.size), float(np.percentile(r, 50)), float(np.percentile(r, 95)),
                                  float(r.max()), int(fallback[:, i].sum())))

    # ---- background traffic (metrics/traffic.py): every car the ego observed
    traffic = None
    if log.traffic is not None:
        from .traffic import compute_traffic

        ego_lc = [(lc.time_s, lc.to_lane) for lc in lane_changes if lc.vehicle_id == ids[0]]
        traffic = compute_traffic(
            log, ego_lc, target_distance_m=success.distance_m if success.kind == "distance" else None,
            lane_of=grid.lane_index,
        )

    # ---- success predicate
    def lanes_of(i: int) -> np.ndarray:
        return np.where(valid[:, i], grid.lane_index(x[:, i, S], x[:, i, D]), -1)

    def lead_of(j: int) -> np.ndarray:
        hs0, _ = _extents(x[:, 0], lengths[0], widths[0])
        hsj, _ = _extents(x[:, j], lengths[j], widths[j])
        return np.where(valid[:, 0] & valid[:, j], (x[:, 0, S] - hs0) - (x[:, j, S] + hsj), np.nan)

    ok, why, other_id, lane_target, t_succ = _success(log, success, t, valid, lanes_of, lead_of, collisions, ids, grid, x,
                                                      traffic)

    return EpisodeMetrics(
        scenario_name=log.scenario_name, config_hash=log.config_hash, seed=int(log.seed),
        status=log.status, reason=log.reason, vehicle_ids=ids, n_steps=n_t,
        duration_s=float(t[-1] - t[0]),
        success=ok, success_kind=success.kind, success_other=other_id, success_lane=lane_target,
        success_reason=why, success_time_s=t_succ,
        collisions=tuple(collisions), sumo_collisions=sumo,
        sumo_missed_pairs=_sorted_pairs(ours_pairs - sumo_pairs),
        sumo_only_pairs=_sorted_pairs(sumo_pairs - ours_pairs),
        ego_humans=tuple(ego_h), min_gap_m=float(min_gap), min_ttc_s=min_ttc,
        min_ttc_vehicles=min_ttc_pair, min_ttc_time_s=min_ttc_time,
        lane_changes=tuple(lane_changes), final_lanes=tuple(final_lanes), offroad_steps=tuple(offroad),
        max_speed_mps=max_speed, min_speed_mps=min_speed,
        max_abs_accel_mps2=_nanmax_abs(acc), max_abs_jerk_mps3=_nanmax_abs(jerk),
        max_abs_lat_accel_mps2=_nanmax_abs(lat_acc),
        replan=tuple(replan), fallback_count=int(fallback.sum()),
        safety=compute_safety(log, collisions),
        belief=belief_summary(log),
        traffic=traffic,
        scene=compute_scene(log),
        trajectory_hash=log.trajectory_hash(),
    )


@dataclass(frozen=True)
class _Rows:
    """The present samples of the listed vehicles in long format, one row per (vehicle, step),
    vehicle-major and in time order within a vehicle; each array (R,): ``veh``, ``step`` (int),
    centre ``s``, ``d`` [m], heading ``psi`` [rad], speed ``v`` [m/s], ``length``, ``width`` [m], the
    half extents ``hs``, ``hd`` [m] and the speed along the road ``u = v cos psi`` [m/s];
    ``starts`` (N+1,): where each vehicle's rows begin."""

    veh: np.ndarray
    step: np.ndarray
    s: np.ndarray
    d: np.ndarray
    psi: np.ndarray
    v: np.ndarray
    length: np.ndarray
    width: np.ndarray
    hs: np.ndarray
    hd: np.ndarray
    u: np.ndarray
    starts: np.ndarray

    def footprint(self, r: int) -> np.ndarray:
        """``[s, d, psi, L, W]`` of row ``r``."""
        return np.array([self.s[r], self.d[r], self.psi[r], self.length[r], self.width[r]])


def _present_rows(x: np.ndarray, present: np.ndarray, lengths: np.ndarray, widths: np.ndarray) -> tuple[_Rows, np.ndarray]:
    """The :class:`_Rows` of the valid samples (present, all four state values finite) and the
    (T, N) bool mask of them."""
    veh, step = np.nonzero(present.T)
    X = x[step, veh]
    fin = np.all(np.isfinite(X), axis=1)
    if not fin.all():
        veh, step, X = veh[fin], step[fin], X[fin]
    valid = np.zeros(present.shape, dtype=bool)
    valid[step, veh] = True
    L, W = lengths[veh], widths[veh]
    hs, hd = _extents(X, L, W)
    psi = X[:, HEADING]
    starts = np.searchsorted(veh, np.arange(present.shape[1] + 1))
    rows = _Rows(veh.astype(np.int64), step.astype(np.int64), X[:, S], X[:, D], psi, X[:, SPEED], L, W, hs, hd,
                 X[:, SPEED] * np.cos(psi), starts)
    return rows, valid


def _group_min(vals: np.ndarray, starts: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Minimum of each contiguous non-empty group of ``vals`` (groups begin at ``starts``, sizes
    ``counts``) and the index of its first occurrence."""
    gmin = np.minimum.reduceat(vals, starts)
    grp = np.repeat(np.arange(starts.size), counts)
    at = np.flatnonzero(vals == gmin[grp])
    return gmin, at[np.searchsorted(grp[at], np.arange(starts.size))]


def _ego_humans(rows: _Rows, t: np.ndarray, ids: tuple[str, ...], hits: dict) -> list[EgoHumanMetrics]:
    """:class:`EgoHumanMetrics` of the ego against every other listed vehicle, over the steps both
    are present (module docstring), vectorised over those (step, vehicle) rows."""
    n = len(ids)
    n_t = t.shape[0]
    e_row = np.full(n_t, -1, dtype=np.int64)
    e_row[rows.step[rows.starts[0]:rows.starts[1]]] = np.arange(rows.starts[0], rows.starts[1])
    o = np.flatnonzero((rows.veh > 0) & (e_row[rows.step] >= 0))
    e = e_row[rows.step[o]]
    ds = rows.s[o] - rows.s[e]
    dd = rows.d[o] - rows.d[e]
    lat = np.abs(dd) < rows.hd[e] + rows.hd[o]
    gap = np.abs(ds) - rows.hs[e] - rows.hs[o]
    closing = np.where(ds >= 0, rows.u[e] - rows.u[o], rows.u[o] - rows.u[e])
    with np.errstate(invalid="ignore", divide="ignore"):
        ttc = np.where(lat & (gap >= 0) & (closing > 0), gap / closing, np.inf)
    hit = np.zeros(o.size, dtype=bool)
    veh_o, step_o = rows.veh[o], rows.step[o]
    for (i, j), ks in hits.items():
        if i == 0:
            hit |= (veh_o == j) & np.isin(step_o, ks)
    ttc[hit] = 0.0
    gap_lat = np.where(lat, gap, np.inf)
    clear = footprint_distances(e, o, rows.s, rows.d, rows.psi, rows.length, rows.width)
    clear[hit] = 0.0
    lead = (rows.s[e] - rows.hs[e]) - (rows.s[o] + rows.hs[o])
    # per human: o is grouped by vehicle and in time order within it
    uniq, g_start, g_count = np.unique(veh_o, return_index=True, return_counts=True)
    out: dict[int, EgoHumanMetrics] = {}
    if o.size:
        g_gap, k_gap = _group_min(gap_lat, g_start, g_count)
        g_ttc, k_ttc = _group_min(ttc, g_start, g_count)
        g_clr, k_clr = _group_min(clear, g_start, g_count)
        last = g_start + g_count - 1
        for q, j in enumerate(uniq.tolist()):
            out[j] = EgoHumanMetrics(
                human_id=ids[j],
                min_gap_m=float(g_gap[q]),
                min_gap_time_s=float(t[step_o[k_gap[q]]]) if math.isfinite(g_gap[q]) else math.nan,
                min_ttc_s=float(g_ttc[q]),
                min_ttc_time_s=float(t[step_o[k_ttc[q]]]) if math.isfinite(g_ttc[q]) else math.nan,
                min_clearance_m=float(g_clr[q]),
                min_clearance_time_s=float(t[step_o[k_clr[q]]]) if math.isfinite(g_clr[q]) else math.nan,
                final_rel_s_m=float(ds[last[q]] * -1.0),
                final_lead_m=float(lead[last[q]]),
            )
    inf, nan = math.inf, math.nan
    return [out.get(j) or EgoHumanMetrics(ids[j], inf, nan, inf, nan, inf, nan, nan, nan) for j in range(1, n)]


def _lanes(rows: _Rows, t: np.ndarray, ids: tuple[str, ...], grid: LaneGrid, approach: LaneGrid | None,
           hold_s: float) -> tuple[list[LaneChange], list[int], list[int]]:
    """Lane changes (unsorted), final lane and off-road steps of every vehicle (module docstring)."""
    n = len(ids)
    lanes = grid.lane_index(rows.s, rows.d)
    R = lanes.size
    # the previous sample's lane in the next sample's cross-section (within one vehicle's rows)
    same = np.zeros(R, dtype=bool)
    same[1:] = rows.veh[1:] == rows.veh[:-1]
    prev_here = np.zeros(R, dtype=np.int64)  # row r: the lane of sample r - 1 seen at sample r
    if R > 1:
        prev_here[1:] = grid.lane_index(rows.s[1:], rows.d[:-1])
    step_ren = np.where(same, prev_here - np.concatenate(([0], lanes[:-1])), 0)
    cum = np.cumsum(step_ren)
    first = rows.starts[:-1]
    nonempty = rows.starts[1:] > first
    base = np.zeros(n, dtype=np.int64)
    base[nonempty] = cum[first[nonempty]]
    cont = lanes - (cum - base[rows.veh])  # lanes numbered as each vehicle's first cross-section does
    moved = np.zeros(R, dtype=bool)
    moved[1:] = same[1:] & (cont[1:] != cont[:-1])
    changes: list[LaneChange] = []
    for i in np.unique(rows.veh[moved]).tolist():
        a, b = int(rows.starts[i]), int(rows.starts[i + 1])
        changes += _held_changes(ids[i], t[rows.step[a:b]], rows.s[a:b], rows.d[a:b], lanes[a:b], prev_here[a + 1:b],
                                 cont[a:b], grid, hold_s)
    final_lanes = [int(lanes[rows.starts[i + 1] - 1]) if nonempty[i] else -1 for i in range(n)]
    edge_lo, edge_hi = grid.edges(rows.s)
    off = (rows.d - rows.hd < edge_lo - 1e-9) | (rows.d + rows.hd > edge_hi + 1e-9)
    if approach is not None and off.any():  # inside an on-ramp's lane is on the road
        k = np.flatnonzero(off)
        off[k] = ~approach.contains(rows.s[k], rows.d[k] - rows.hd[k], rows.d[k] + rows.hd[k])
    offroad = np.bincount(rows.veh[off], minlength=n)
    return changes, final_lanes, [int(c) for c in offroad]


BELIEF_PREFIX = "belief_"


def belief_summary(log: EpisodeLog) -> BeliefSummary | None:
    """The ego's belief over human-model hypotheses (the adaptive planner's ``belief_<name>``
    series, and ``belief_map``, the index of the hypothesis it planned with) as a
    :class:`BeliefSummary` (in ``metrics.json``: ``belief_hypotheses``, ``belief_final``,
    ``belief_map_final``, ``belief_map_changes``). None when the ego logged no belief."""
    names = [k[len(BELIEF_PREFIX):] for k in log.series if k.startswith(BELIEF_PREFIX) and k != "belief_map"]
    if not names:
        return None
    B = np.column_stack([np.asarray(log.series[BELIEF_PREFIX + n])[:, 0] for n in names])
    rows = np.flatnonzero(np.all(np.isfinite(B), axis=1))
    if rows.size == 0:
        return None
    mp = np.asarray(log.series["belief_map"])[:, 0] if "belief_map" in log.series else np.argmax(B, axis=1).astype(float)
    changes: list[BeliefChange] = []
    last = None
    for k in rows:
        i = int(mp[k])
        if i != last:
            changes.append(BeliefChange(float(log.time_s[k]), names[i]))
            last = i
    final = B[rows[-1]]
    return BeliefSummary(tuple(names), {n: float(v) for n, v in zip(names, final)}, names[int(mp[rows[-1]])],
                         tuple(changes))


def _success(
    log: EpisodeLog, success: SuccessConfig, t: np.ndarray, valid: np.ndarray, lanes_of: Callable[[int], np.ndarray],
    lead_of: Callable[[int], np.ndarray], collisions: list[Collision], ids: tuple[str, ...], grid: LaneGrid, x: np.ndarray,
    traffic=None,
) -> tuple[bool, str, str | None, int | None, float]:
    """The scenario's predicate: (holds, reason if not, other id, target lane, time from which it
    holds until the end [s] or NaN).

    Lanes are taken at the ego's ``s``: ``success.lane`` is an index in the cross-section where the
    ego is; without it the target is the lane the other car ends in, seen at the ego's ``s`` (its
    final ``d`` in the ego's cross-section), so that cars at different ``s`` across a lane drop
    compare one lane, not two numbers. ``lanes_of(i)`` / ``lead_of(j)``: vehicle ``i``'s lane at
    each step (-1 absent) and the ego's lead over human ``j`` at each step (NaN unless both are
    present), (T,) each."""
    reasons: list[str] = []
    if success.kind == "distance":
        # the ego covered distance_m; only collisions the ego is part of fail it (traffic's
        # collisions among background cars are recorded in the traffic metrics)
        if log.status != "ok":
            reasons.append(f"episode {log.status}" + (f": {log.reason}" if log.reason else ""))
        ego_hits = [c.vehicles for c in collisions if ids[0] in c.vehicles]
        if traffic is not None:
            ego_hits += [c.vehicles for c in traffic.ego_collisions]
        if ego_hits:
            reasons.append(f"collision {ego_hits[0][0]}-{ego_hits[0][1]}")
        ev = valid[:, 0]
        s_e = log.states[ev, 0, S]
        covered = s_e - s_e[0] if s_e.size else np.zeros(0)
        reached = np.flatnonzero(covered >= success.distance_m)
        if not reached.size:
            reasons.append(f"ego covered {float(covered.max()) if covered.size else 0.0:.1f} m < {success.distance_m:g} m")
        ok = not reasons
        t_succ = float(t[ev][reached[0]]) if ok else math.nan
        return ok, "; ".join(reasons), None, None, t_succ
    if log.status != "ok":
        reasons.append(f"episode {log.status}" + (f": {log.reason}" if log.reason else ""))
    if collisions:
        c = collisions[0]
        reasons.append(f"collision {c.vehicles[0]}-{c.vehicles[1]} at t={c.first_time_s:.2f} s")
    if success.kind == "no_collision":
        ok = not reasons
        return ok, "" if ok else "; ".join(reasons), None, None, float(t[0]) if ok else math.nan

    if len(ids) < 2:
        raise ValueError("success kind 'ahead_in_lane' needs a human in the log")
    other_id = success.other if success.other is not None else ids[1]
    if other_id not in ids[1:]:
        raise ValueError(f"success.other '{other_id}' is not a human in the log ({', '.join(ids[1:])})")
    j = ids.index(other_id)
    end = t.shape[0] - 1
    if success.lane is not None:
        target = np.full(t.shape[0], success.lane, dtype=np.int64)
    else:
        kv = np.flatnonzero(valid[:, j])
        d_final = float(x[kv[-1], j, D]) if kv.size else math.nan
        target = np.where(valid[:, 0], grid.lane_index(x[:, 0, S], np.full(t.shape[0], d_final)), -1)
        if not kv.size:
            target = None
    lanes = np.column_stack([lanes_of(0), lanes_of(j)])  # the ego's and the other's
    lane_target = None if target is None else (int(target[end]) if valid[end, 0] else
                                               int(lanes[np.flatnonzero(valid[:, j])[-1], 1]))
    lead = lead_of(j)
    if not valid[end, 0]:
        reasons.append(f"ego '{ids[0]}' not present at the end")
    if not valid[end, j]:
        reasons.append(f"'{other_id}' not present at the end")
    if valid[end, 0] and valid[end, j]:
        if lane_target is not None and lanes[end, 0] != lane_target:
            reasons.append(f"ego ends in lane {int(lanes[end, 0])}, not lane {lane_target}")
        if not lead[end] >= success.min_lead_m:
            reasons.append(
                f"ego not ahead of '{other_id}': rear-to-front lead {lead[end]:.2f} m < {success.min_lead_m:.2f} m"
            )
    ok = not reasons
    t_succ = math.nan
    if ok:
        with np.errstate(invalid="ignore"):
            pred = valid[:, 0] & valid[:, j] & (lanes[:, 0] == target) & (lead >= success.min_lead_m)
        suffix = np.logical_and.accumulate(pred[::-1])[::-1]
        t_succ = float(t[int(np.argmax(suffix))])
    return ok, "; ".join(reasons), other_id, lane_target, t_succ
