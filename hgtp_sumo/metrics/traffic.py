"""Traffic metrics of one episode: every car the ego observed, not only the listed pair.

Input: the :class:`~hgtp_sumo.types.EpisodeLog` with its long-format
:class:`~hgtp_sumo.types.TrafficLog` (one row per step and background car within the ego's
observation radius), plus the listed vehicles' rows (ego and humans). All of it is joined into one
table of *rows* ``r``: step ``k_r``, vehicle ``i_r``, centre ``(s, d)``, heading ``psi``, speed
``v``, length ``L``, width ``W``; the notation of :mod:`hgtp_sumo.metrics.episode` (half extents
``h_s = (L|cos psi| + W|sin psi|)/2``, ``h_d = (L|sin psi| + W|cos psi|)/2``).

- *Collisions between any two vehicles* (ours, geometric): the nearby pairs of each step
  (:func:`hgtp_sumo.metrics.pairs.near_pairs`: the rows sorted by s within each step, the pairs
  within ``2 max h_s`` of each other along the road) are tested with the axis-aligned boxes
  (``|s_j - s_i| <= h_s,i + h_s,j`` and ``|d_j - d_i| <= h_d,i + h_d,j``); the exact
  oriented-rectangle test (:func:`hgtp_sumo.geometry.rectangles_overlap`) then runs on the few
  candidates only. Cost O(R log R + R m), ``m`` the rows of a step within that distance of one; no
  loop over pairs of vehicles. SUMO's own reports (the whole net) are
  merged by unordered pair; each collision says who was involved and which source saw it.
  Background cars are only seen by our geometry while they are within the radius.
- *Ego to every car*: each row of another car is joined with the ego's row of the same step;
  bumper gap ``g = |s_j - s_e| - h_s,e - h_s,j`` at lateral overlap, TTC ``g / c`` with the closing
  speed ``c`` of the follower on the leader (as in ``metrics.episode``). Minimum over all cars and
  steps, and the cars that came closest.
- *Ego travel*: distance along the road from the ego's start; travel time to ``distance_m`` (the
  success criterion's, when it is ``distance``), linearly interpolated, and the mean speed over it.
- *Traffic*: the net-wide mean speed (SUMO's per-edge means, vehicle-weighted, sampled every 1 s),
  the background cars' mean speed near the ego, and their *time loss* near the ego
  ``sum_r max(0, 1 - v_r / v_des,r) dt`` (SUMO's definition of timeLoss, over the logged rows).
- *Hard braking caused* (the AV's cost to others): within ``window_s`` (3 s)
  after each ego lane change (the held changes of ``metrics.episode``), every car behind the ego in
  the lane the ego entered whose acceleration (SUMO's) is ``<= -hard_decel_mps2`` (3 m/s^2);
  counted once per (car, lane change), at its first such step. This counts braking the ego did not
  cause too (a car far behind braking for a slow car that changed lanes in front of it), and a
  cut-in once per car of the queue that brakes behind it. So each event is *attributed*:

  - its **leader**: at the event's step, the nearest logged vehicle ahead of the braking car (larger
    ``s`` of the centre) in the car's own lane, by the one lane rule (``lane_of`` at each car's own
    ``(s, d)``), or *changing into* it: a car whose centre is in the next lane and that heads for
    this one (``|psi| > 0.005`` rad, ~0.15 m/s sideways at 30 m/s, toward it). With continuous
    lane changes SUMO moves a lane changer into its target lane when its manoeuvre starts, so the
    followers there answer it from then on, long before its centre crosses. The logged rows of a step
    are the ego, the listed humans and the background cars within the observation radius; a car
    behind the ego has its true leader between itself and the ego, so inside the radius.
    ``leader_gap_m``: the bumper gap to it along the road (``s_l - s_c - h_s,l - h_s,c``). No
    vehicle ahead: leader None.
  - **via_ego**: the leader is the ego, or the leader is itself a car with an event of the *same*
    lane change at an earlier or the same step that is ``via_ego`` (a chain of braking the ego
    started: the follower it cut in front of, the car behind her, ...). Resolved to a fixed point
    over the lane change's events; anything else (a leader that is a listed human or a background
    car that did not brake hard after this lane change, no leader) is not via the ego.

  Limit: braking the ego started before its own centre crossed (the window opens at the held
  change) can reach the window only through cars whose own event is missing, so it is not via
  the ego. (A car still crossing is a leader: without that, a background car's lane change in
  front of a car behind the ego would be put on the ego.)

  ``hard_braking_via_ego`` is the number of events with ``via_ego`` (None for results written
  before the attribution existed, whose events have ``leader``/``via_ego`` None: unknown, not
  False). Cost: per event, the rows of its step only (events are few).
- *Insertion*: SUMO's backlog (vehicles due that could not depart), sampled, and at the end by flow.
- *Models not checked*: ``bg_models_unchecked``, the background cars seen whose car-following model
  the courtesy kernels do not know (W99, ACC, ...), by model (``TrafficLog.unchecked_models``; None
  for logs written before it was recorded).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry import rectangles_overlap
from ..types import D, HEADING, S, SPEED, EpisodeLog
from .pairs import near_pairs

HARD_DECEL_MPS2 = 3.0
HARD_BRAKING_WINDOW_S = 3.0
#: How many of the closest cars to the ego are listed in the results.
CLOSEST_CARS = 5


@dataclass(frozen=True, slots=True)
class TrafficCollision:
    """Two vehicles that collided: ``source`` is ``ours`` (our geometry only), ``sumo`` (SUMO only:
    e.g. background cars outside the radius) or ``both``; times [s] of our first/last overlapping
    step (SUMO's first report where only SUMO saw it)."""

    vehicles: tuple[str, str]
    first_time_s: float
    last_time_s: float
    n_steps: int
    source: str
    ego_involved: bool


@dataclass(frozen=True, slots=True)
class CloseCar:
    """The ego's closest approach to one car: min bumper gap at lateral overlap and min TTC."""

    vehicle_id: str
    min_gap_m: float
    min_ttc_s: float
    min_ttc_time_s: float


@dataclass(frozen=True, slots=True)
class HardBraking:
    """Car ``vehicle_id`` behind the ego braked at ``decel_mps2`` (>0) at ``time_s``, within the
    window after the ego's lane change at ``lane_change_time_s`` into ``lane``. Attribution
    (module docstring): ``leader`` the nearest logged vehicle ahead of it in its lane at that step
    (None: none ahead), ``leader_gap_m`` the bumper gap to it [m], ``via_ego`` whether the braking
    goes back to the ego (its leader is the ego or a car braking via the ego after the same lane
    change). All three None in results written before the attribution existed (unknown)."""

    vehicle_id: str
    time_s: float
    decel_mps2: float
    lane_change_time_s: float
    lane: int
    leader: str | None = None
    leader_gap_m: float | None = None
    via_ego: bool | None = None


@dataclass(frozen=True)
class TrafficMetrics:
    """What :func:`compute_traffic` measures (module docstring); SI units, NaN = undefined,
    inf = never happened."""

    n_background_seen: int
    max_in_range: int
    mean_in_range: float
    collisions: tuple[TrafficCollision, ...]
    ego_min_gap_m: float
    ego_min_gap_vehicle: str | None
    ego_min_ttc_s: float
    ego_min_ttc_vehicle: str | None
    ego_min_ttc_time_s: float
    closest: tuple[CloseCar, ...]
    ego_distance_m: float
    ego_target_distance_m: float
    ego_travel_time_s: float
    ego_mean_speed_mps: float
    net_mean_speed_mps: float
    near_mean_speed_mps: float
    near_time_loss_s: float
    near_time_loss_per_vehicle_s: float
    hard_braking: tuple[HardBraking, ...]
    ego_lane_changes: int
    net_vehicles_max: int
    pending_max: int
    #: cars still waiting to be inserted at the end; None when unknown (SUMO failed before the end)
    pending_final: int | None
    pending_by_flow_final: dict
    departed_by_flow: dict
    cleared_at_insertion: tuple[str, ...]
    #: events of ``hard_braking`` with ``via_ego`` (module docstring); None: results written before
    #: the attribution existed (unknown)
    hard_braking_via_ego: int | None = None
    #: background cars seen whose car-following model the courtesy kernels do not know, by model
    #: (``{"W99": 12}``); None: unknown (a log written before it was recorded)
    bg_models_unchecked: dict | None = None

    @property
    def ego_collisions(self) -> tuple[TrafficCollision, ...]:
        return tuple(c for c in self.collisions if c.ego_involved)

    @property
    def other_collisions(self) -> tuple[TrafficCollision, ...]:
        return tuple(c for c in self.collisions if not c.ego_involved)


# ------------------------------------------------------------------------------ the joined table


@dataclass(frozen=True)
class _Rows:
    """All vehicles' rows of an episode (listed first, then background), each array (R,)."""

    step: np.ndarray
    veh: np.ndarray          # global vehicle index: listed 0..N-1, background N..N+M-1
    s: np.ndarray
    d: np.ndarray
    psi: np.ndarray
    v: np.ndarray
    length: np.ndarray
    width: np.ndarray
    names: tuple[str, ...]


def joined_rows(log: EpisodeLog) -> _Rows:
    """The listed vehicles' present rows and the traffic log's rows as one table."""
    x = np.asarray(log.states, dtype=float)
    pres = np.asarray(log.present, dtype=bool) & np.all(np.isfinite(x), axis=-1)
    k, i = np.nonzero(pres)
    n = len(log.vehicle_ids)
    tr = log.traffic
    lengths_l = np.asarray(log.lengths_m, dtype=float)
    widths_l = np.asarray(log.widths_m, dtype=float)
    parts_step, parts_veh = [k.astype(np.int64)], [i.astype(np.int64)]
    parts_x = [x[k, i]]
    length, width = [lengths_l[i]], [widths_l[i]]
    names = tuple(log.vehicle_ids)
    if tr is not None and tr.step.size:
        parts_step.append(tr.step.astype(np.int64))
        parts_veh.append(tr.vehicle.astype(np.int64) + n)
        parts_x.append(np.asarray(tr.states, dtype=float))
        length.append(np.asarray(tr.lengths_m, dtype=float)[tr.vehicle])
        width.append(np.asarray(tr.widths_m, dtype=float)[tr.vehicle])
    if tr is not None:
        names = names + tuple(tr.ids)
    X = np.concatenate(parts_x) if parts_x else np.zeros((0, 4))
    return _Rows(np.concatenate(parts_step), np.concatenate(parts_veh), X[:, S], X[:, D], X[:, HEADING], X[:, SPEED],
                 np.concatenate(length), np.concatenate(width), names)


def _half_extents(rows: _Rows) -> tuple[np.ndarray, np.ndarray]:
    c, si = np.abs(np.cos(rows.psi)), np.abs(np.sin(rows.psi))
    return 0.5 * (rows.length * c + rows.width * si), 0.5 * (rows.length * si + rows.width * c)


def pair_collisions(rows: _Rows, time_s: np.ndarray) -> dict[tuple[int, int], list[int]]:
    """Our geometric collisions among all rows: ``{(i, j) global indices, i < j: [steps]}``
    (module docstring: the nearby pairs of each step, boxes first, exact test on candidates)."""
    out: dict[tuple[int, int], list[int]] = {}
    if rows.s.size < 2:
        return out
    hs, hd = _half_extents(rows)
    near = near_pairs(rows.step, rows.veh, rows.s, rows.d, hs, hd)
    for ra, rb in zip(near.cand_row_i.tolist(), near.cand_row_j.tolist()):
        fa = (rows.s[ra], rows.d[ra], rows.psi[ra], rows.length[ra], rows.width[ra])
        fb = (rows.s[rb], rows.d[rb], rows.psi[rb], rows.length[rb], rows.width[rb])
        if rectangles_overlap(np.asarray(fa), np.asarray(fb)):
            out.setdefault((int(rows.veh[ra]), int(rows.veh[rb])), []).append(int(rows.step[ra]))
    return out


# ------------------------------------------------------------------------------ compute


def compute_traffic(
    log: EpisodeLog, ego_lane_changes: list[tuple[float, int]], *, target_distance_m: float | None = None,
    lane_of=None, hard_decel_mps2: float = HARD_DECEL_MPS2, window_s: float = HARD_BRAKING_WINDOW_S,
) -> TrafficMetrics:
    """Measure the traffic around the ego (module docstring).

    ``ego_lane_changes``: ``(time_s, to_lane)`` of the ego's held lane changes (from
    :func:`hgtp_sumo.metrics.episode.compute`); ``target_distance_m``: the distance whose travel
    time is reported (None: none); ``lane_of``: ``(s (R,), d (R,)) -> lane (R,)``, the one lane
    rule (``LaneGrid.lane_index``, lanes at each car's s). Pure function of its inputs."""
    tr = log.traffic
    t = np.asarray(log.time_s, dtype=float)
    dt = float(log.dt_s)
    rows = joined_rows(log)
    names = rows.names
    hs, hd = _half_extents(rows)

    # ---- collisions: ours (all rows) and SUMO's (whole net), merged by unordered pair
    ours = pair_collisions(rows, t)
    merged: dict[frozenset, dict] = {}
    for (i, j), steps in ours.items():
        merged[frozenset((names[i], names[j]))] = {"v": (names[i], names[j]), "first": float(t[min(steps)]),
                                                  "last": float(t[max(steps)]), "n": len(set(steps)), "src": {"ours"}}
    for ts, a, b in log.sumo_collisions:
        key = frozenset((a, b))
        e = merged.get(key)
        if e is None:
            merged[key] = {"v": (a, b), "first": float(ts), "last": float(ts), "n": 0, "src": {"sumo"}}
        else:
            e["src"].add("sumo")
    ego = log.ego_id
    collisions = tuple(sorted(
        (TrafficCollision(e["v"], e["first"], e["last"], e["n"], "both" if len(e["src"]) == 2 else next(iter(e["src"])),
                          ego in e["v"]) for e in merged.values()),
        key=lambda c: (c.first_time_s, c.vehicles)))

    # ---- the ego against every other row of the same step
    ego_rows = rows.veh == 0
    e_idx = np.full(t.shape[0], -1, dtype=np.int64)
    e_idx[rows.step[ego_rows]] = np.flatnonzero(ego_rows)
    other = (~ego_rows) & (e_idx[rows.step] >= 0)
    o = np.flatnonzero(other)
    e = e_idx[rows.step[o]]
    ds = rows.s[o] - rows.s[e]
    dd = rows.d[o] - rows.d[e]
    lat = np.abs(dd) < hd[o] + hd[e]
    gap = np.abs(ds) - hs[o] - hs[e]
    v_o = rows.v[o] * np.cos(rows.psi[o])
    v_e = rows.v[e] * np.cos(rows.psi[e])
    closing = np.where(ds >= 0, v_e - v_o, v_o - v_e)
    with np.errstate(divide="ignore", invalid="ignore"):
        ttc = np.where(lat & (gap >= 0) & (closing > 0), gap / closing, np.inf)
    gap_lat = np.where(lat, gap, np.inf)
    for (i, j), steps in ours.items():  # colliding with the ego: TTC 0 at those steps
        if i == 0:
            hit = np.isin(rows.step[o], steps) & (rows.veh[o] == j)
            ttc[hit] = 0.0
    min_gap, min_gap_v, min_ttc, min_ttc_v, min_ttc_t = math.inf, None, math.inf, None, math.nan
    closest: list[CloseCar] = []
    if o.size:
        kg = int(np.argmin(gap_lat))
        if math.isfinite(gap_lat[kg]):
            min_gap, min_gap_v = float(gap_lat[kg]), names[rows.veh[o[kg]]]
        kt = int(np.argmin(ttc))
        if math.isfinite(ttc[kt]):
            min_ttc, min_ttc_v, min_ttc_t = float(ttc[kt]), names[rows.veh[o[kt]]], float(t[rows.step[o[kt]]])
        # per car minima (grouped, vectorised), the closest few by TTC then gap
        veh_o = rows.veh[o]
        uniq, inv = np.unique(veh_o, return_inverse=True)
        g_min = np.full(uniq.size, np.inf)
        np.minimum.at(g_min, inv, gap_lat)
        t_min = np.full(uniq.size, np.inf)
        np.minimum.at(t_min, inv, ttc)
        rank = np.lexsort((g_min, t_min))[:CLOSEST_CARS]
        for r in rank:
            if not (math.isfinite(t_min[r]) or math.isfinite(g_min[r])):
                continue
            sel = np.flatnonzero((inv == r) & (ttc == t_min[r]))
            tt = float(t[rows.step[o[sel[0]]]]) if math.isfinite(t_min[r]) and sel.size else math.nan
            closest.append(CloseCar(names[uniq[r]], float(g_min[r]), float(t_min[r]), tt))

    # ---- ego travel
    es = rows.s[ego_rows]
    et = t[rows.step[ego_rows]]
    covered = es - es[0] if es.size else np.zeros(0)
    dist = float(covered.max()) if covered.size else math.nan
    travel = math.nan
    target = float(target_distance_m) if target_distance_m is not None else math.nan
    if covered.size and math.isfinite(target):
        k = np.flatnonzero(covered >= target)
        if k.size:
            k0 = int(k[0])
            if k0 == 0:
                travel = 0.0
            else:
                w = (target - covered[k0 - 1]) / (covered[k0] - covered[k0 - 1])
                travel = float(et[k0 - 1] + w * (et[k0] - et[k0 - 1]) - et[0])
    if math.isfinite(travel) and travel > 0:
        mean_speed = target / travel
    else:
        mean_speed = dist / float(et[-1] - et[0]) if es.size > 1 and et[-1] > et[0] else math.nan

    # ---- traffic speed and time loss near the ego (background rows only)
    if tr is not None and tr.step.size:
        bv = np.asarray(tr.states, dtype=float)[:, SPEED]
        vdes = np.asarray(tr.desired_speed_mps, dtype=float)[tr.vehicle]
        with np.errstate(divide="ignore", invalid="ignore"):
            loss_frac = np.where(vdes > 0, np.clip(1.0 - bv / vdes, 0.0, None), 0.0)
        near_loss = float(loss_frac.sum() * dt)
        near_speed = float(bv.mean())
        n_seen = len(tr.ids)
        per_step = np.bincount(tr.step, minlength=t.shape[0])[: t.shape[0]]
        max_in, mean_in = int(per_step.max()), float(per_step.mean())
    else:
        near_loss, near_speed, n_seen, max_in, mean_in = 0.0, math.nan, 0, 0, 0.0
    net_speed = float(np.nanmean(tr.net_mean_speed_mps)) if tr is not None and np.isfinite(tr.net_mean_speed_mps).any() else math.nan

    # ---- hard braking of cars behind the ego after its lane changes (background rows: SUMO's accel)
    hard: list[HardBraking] = []
    if tr is not None and tr.step.size and ego_lane_changes and lane_of is not None:
        bstep = tr.step.astype(np.int64)
        bt = t[bstep]
        bs = np.asarray(tr.states, dtype=float)[:, S]
        blane = lane_of(bs, np.asarray(tr.states, dtype=float)[:, D])
        acc = np.asarray(tr.accel_mps2, dtype=float)
        ego_s_at = np.full(t.shape[0], np.nan)
        ego_s_at[rows.step[ego_rows]] = rows.s[ego_rows]
        behind = bs < ego_s_at[bstep]
        leaders = _LeaderFinder(rows, hs, lane_of, len(log.vehicle_ids))
        for tc, lane in ego_lane_changes:
            sel = np.flatnonzero((bt >= tc) & (bt <= tc + window_s) & behind & (blane == lane) & (acc <= -hard_decel_mps2))
            seen: set[int] = set()
            evs: list[tuple[int, int, int | None, float | None]] = []  # (bg vehicle, row, leader global index, gap)
            for r in sel:
                vi = int(tr.vehicle[r])
                if vi in seen:
                    continue
                seen.add(vi)
                evs.append((vi, int(r), *leaders.leader(int(bstep[r]), vi, float(bs[r]), int(blane[r]))))
            via = _via_ego(evs, bstep, len(log.vehicle_ids))
            for (vi, r, li, gap), v_e in zip(evs, via):
                hard.append(HardBraking(tr.ids[vi], float(bt[r]), float(-acc[r]), float(tc), int(lane),
                                        leader=names[li] if li is not None else None, leader_gap_m=gap, via_ego=v_e))

    pend = np.asarray(tr.pending, dtype=int) if tr is not None else np.zeros(0, dtype=int)
    pend_final = dict(tr.pending_by_flow_final) if tr is not None else {}
    return TrafficMetrics(
        n_background_seen=n_seen, max_in_range=max_in, mean_in_range=mean_in, collisions=collisions,
        ego_min_gap_m=min_gap, ego_min_gap_vehicle=min_gap_v, ego_min_ttc_s=min_ttc, ego_min_ttc_vehicle=min_ttc_v,
        ego_min_ttc_time_s=min_ttc_t, closest=tuple(closest), ego_distance_m=dist, ego_target_distance_m=target,
        ego_travel_time_s=travel, ego_mean_speed_mps=mean_speed, net_mean_speed_mps=net_speed,
        near_mean_speed_mps=near_speed, near_time_loss_s=near_loss,
        near_time_loss_per_vehicle_s=near_loss / n_seen if n_seen else math.nan,
        hard_braking=tuple(hard), ego_lane_changes=len(ego_lane_changes),
        net_vehicles_max=int(tr.net_vehicles.max()) if tr is not None and tr.net_vehicles.size else 0,
        pending_max=int(pend.max()) if pend.size else 0,
        pending_final=None if "unknown" in pend_final else int(sum(v for v in pend_final.values() if v > 0)),
        pending_by_flow_final=pend_final,
        departed_by_flow=dict(tr.departed_by_flow) if tr is not None else {},
        cleared_at_insertion=tuple(tr.cleared_at_insertion) if tr is not None else (),
        hard_braking_via_ego=sum(bool(h.via_ego) for h in hard),
        bg_models_unchecked=(dict(tr.unchecked_models) if tr is not None and tr.unchecked_models is not None
                             else None),
    )


class _LeaderFinder:
    """The nearest logged vehicle ahead of a car in its lane, or changing into it, at one step
    (module docstring), on that step's rows of the joined table only; the lanes of a step's rows
    (of the centre, and the one each heads for) are computed once."""

    #: |heading| above which a car heads for the next lane on that side [rad]
    CROSSING_PSI_RAD = 0.005

    def __init__(self, rows: _Rows, hs: np.ndarray, lane_of, n_listed: int):
        self.rows, self.hs, self.lane_of, self.n_listed = rows, hs, lane_of, n_listed
        self.order = np.argsort(rows.step, kind="stable")
        self.sorted_step = rows.step[self.order]
        self._lanes: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def _step(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        got = self._lanes.get(k)
        if got is None:
            lo, hi = np.searchsorted(self.sorted_step, [k, k + 1])
            idx = self.order[lo:hi]
            psi = self.rows.psi[idx]
            lanes = np.asarray(self.lane_of(self.rows.s[idx], self.rows.d[idx]))
            # lane indices grow to the left, as d and psi do
            entering = np.where((np.abs(psi) > self.CROSSING_PSI_RAD) & (lanes >= 0), lanes + np.sign(psi).astype(lanes.dtype), -1)
            got = (idx, lanes, entering)
            self._lanes[k] = got
        return got

    def leader(self, k: int, bg_vehicle: int, s_m: float, lane: int) -> tuple[int | None, float | None]:
        """``(global vehicle index, bumper gap [m])`` of the leader of background car ``bg_vehicle``
        (centre at ``s_m``, in ``lane``) at step ``k``; ``(None, None)`` when no vehicle is ahead."""
        idx, lanes, entering = self._step(k)
        rows = self.rows
        me = self.n_listed + bg_vehicle
        ahead = idx[((lanes == lane) | (entering == lane)) & (rows.s[idx] > s_m) & (rows.veh[idx] != me)]
        if not ahead.size:
            return None, None
        j = int(ahead[np.argmin(rows.s[ahead])])
        mine = idx[rows.veh[idx] == me]
        h_me = float(self.hs[mine[0]]) if mine.size else 0.0
        return int(rows.veh[j]), float(rows.s[j] - s_m - self.hs[j] - h_me)


def _via_ego(evs: list[tuple[int, int, int | None, float | None]], bstep: np.ndarray, n_listed: int) -> list[bool]:
    """``via_ego`` of one lane change's events ``(bg vehicle, row, leader global index, gap)``: the
    leader is the ego (global index 0), or a car with an event of these at an earlier or the same
    step that is via the ego; iterated to a fixed point (a chain of any length, in any order)."""
    via = [li == 0 for _, _, li, _ in evs]
    at = {n_listed + vi: (int(bstep[r]), i) for i, (vi, r, _, _) in enumerate(evs)}
    changed = True
    while changed:
        changed = False
        for i, (_, r, li, _) in enumerate(evs):
            if via[i] or li is None or li not in at:
                continue
            k_l, j = at[li]
            if via[j] and k_l <= int(bstep[r]):
                via[i] = changed = True
    return via
