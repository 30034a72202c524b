"""A synthetic motorway episode: the size and motion of a long takeover in dense traffic.

What the metrics benchmark (:mod:`hgtp_sumo.bench.metrics`) and the metrics tests measure on,
built without SUMO so that it is cheap, deterministic and of any size. A simple traffic model
runs in a band of ``band_m`` around the ego (the band moves with it; cars are inserted at its ends
and removed beyond them):

- ``n_lanes`` straight lanes of ``lane_width_m`` (lane 0 rightmost, centres ``d = j w``) on a gently
  curving reference line (a real :class:`~hgtp_sumo.road.Road`, for the x-y picture);
- longitudinal: the intelligent driver model (IDM: ``a = a_max (1 - (v/v0)^4 - (s*/g)^2)``,
  ``s* = s0 + v T + v (v - v_l) / (2 sqrt(a_max b))``) on the leader in the car's target lane;
  cars (4.5 x 1.8 m, ``v0`` 27-42 m/s) and trucks (12-16.5 x 2.55 m, 22-25 m/s, lanes 0-1 only);
- lane changes: a car not already changing considers one at a rate of once per ``lc_every_s``; it
  changes to the left when its IDM acceleration there is 0.4 m/s^2 better, to the right when it is
  no more than 0.2 m/s^2 worse (keep right) or its exit is near, when the new follower need not brake
  harder than 2.5 m/s^2; its centre then moves at up to 1.1 m/s sideways (heading
  ``atan(d' / v)``), a manoeuvre of about 3.5 s;
- ramps every ``ramp_every_m``: cars join the right lane there (where the gap allows) and cars whose
  exit it is leave the road from the right lane; so cars also enter and leave the observation
  range in the middle of it;
- the ego is car 0, an ordinary car of the model whose desired speed swings slowly between 24 and
  38 m/s (so the traffic passes it both ways).

A car is *seen* at a step when its centre is within ``observe_radius_m`` of the ego's centre (road
frame). :func:`simulate` returns the motion in long format (:class:`Motion`); :func:`listed_log`
makes the :class:`~hgtp_sumo.types.EpisodeLog` a takeover writes (every car seen is a listed
vehicle, first-sight order, the ego with a partner, others and a few envelope steps) and
:func:`traffic_log` the one a ``traffic:`` scenario writes (the ego listed, the cars seen as a
:class:`~hgtp_sumo.types.TrafficLog`). Same ``MotorwaySpec`` (incl. ``seed``), same motion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..road import Road
from ..types import EpisodeLog, TrafficLog

_BIG = 1.0e6  # lane key stride for the (lane, s) sort [m]; larger than any s


@dataclass(frozen=True)
class MotorwaySpec:
    """The synthetic episode's parameters (module docstring); SI units."""

    duration_s: float = 400.0
    dt_s: float = 0.1
    n_lanes: int = 5
    lane_width_m: float = 3.5
    #: the traffic's speed in each lane (right to left) caps the desired speeds there: a busy
    #: motorway whose right lanes queue while the left lanes flow
    lane_speeds_mps: tuple[float, ...] = (8.0, 14.0, 22.0, 30.0, 38.0)
    band_m: float = 1500.0
    observe_radius_m: float = 150.0
    truck_share: float = 0.15
    headway_s: tuple[float, float] = (0.6, 1.4)
    lc_every_s: float = 6.0
    ramp_every_m: float = 2000.0
    ramp_rate_vps: float = 0.35
    exit_share: float = 0.35
    seed: int = 0


@dataclass(frozen=True)
class Motion:
    """Every car's motion while it was seen, long format, step-major: rows ``(step (R,), car (R,),
    states (R, 4) [s, d, heading, speed], accel_mps2 (R,))``; per car ``ids``, ``vtypes``,
    ``lengths_m``, ``widths_m``, ``desired_speed_mps`` (M,), car 0 the ego (seen at every step);
    ``time_s`` (T,), ``running`` (T,) cars in the band per step; ``road`` the road they drove on."""

    spec: MotorwaySpec
    time_s: np.ndarray
    step: np.ndarray
    car: np.ndarray
    states: np.ndarray
    accel_mps2: np.ndarray
    ids: tuple[str, ...]
    vtypes: tuple[str, ...]
    lengths_m: np.ndarray
    widths_m: np.ndarray
    desired_speed_mps: np.ndarray
    running: np.ndarray
    road: Road

    @property
    def cars_seen(self) -> int:
        return len(self.ids)


def motorway_road(spec: MotorwaySpec, length_m: float) -> Road:
    """The straight-laned, gently curving road of ``spec`` (a route road: reference line + lane
    table, ``n_lanes`` everywhere), ``length_m`` long."""
    from ..road.frame import build_reference_line
    from ..road.lanes import LaneTable

    t = np.arange(0.0, length_m + 20.0, 20.0)
    line = build_reference_line(np.column_stack([t, 250.0 * np.sin(t / 1800.0) + 80.0 * np.sin(t / 570.0)]))
    n, k = line.x.shape[0], spec.n_lanes
    w = spec.lane_width_m
    centers = np.tile(np.arange(k) * w, (n, 1))
    widths = np.full((n, k), w)
    speeds = np.full((n, k), 36.1)
    refs = np.tile(np.arange(k, dtype=np.int64), (n, 1))
    lane_ids = tuple(f"mw_{j}" for j in range(k))
    table = LaneTable(line.ds_m, np.full(n, k, dtype=np.int64), centers, widths, speeds, refs, lane_ids,
                      ("mw",) * k, tuple(range(k)))
    th0 = float(line.theta[0])
    return Road(net_path=Path("synthetic-motorway"), edge_id="mw", length_m=float(line.length_m),
                origin_xy=(float(line.x[0]), float(line.y[0])), direction_xy=(math.cos(th0), math.sin(th0)),
                lane_centers_m=tuple(float(c) for c in centers[0]), lane_widths_m=(w,) * k,
                speed_limits_mps=(36.1,) * k, route_edges=("mw",), line=line, lanes=table, edge_starts_m=(0.0,))


class _Traffic:
    """The cars in the band (parallel arrays, one entry per car alive)."""

    def __init__(self, spec: MotorwaySpec, rng: np.random.Generator):
        self.spec, self.rng = spec, rng
        self.n_made = 0
        self.car = np.zeros(0, dtype=np.int64)   # global car number
        self.s = np.zeros(0)
        self.d = np.zeros(0)
        self.v = np.zeros(0)
        self.a = np.zeros(0)
        self.tgt = np.zeros(0, dtype=np.int64)   # target lane
        self.exit_s = np.zeros(0)                # where the car leaves the road (inf: never)
        self.psi = np.zeros(0)
        # per global car
        self.kind: list[str] = []
        self.length: list[float] = []
        self.width: list[float] = []
        self.v0: list[float] = []
        self.headway: list[float] = []
        self.amax: list[float] = []

    def new_cars(self, s: np.ndarray, lane: np.ndarray, v: np.ndarray | None, exit_s: np.ndarray, truck: np.ndarray,
                 v0: np.ndarray | None = None) -> None:
        rng, spec = self.rng, self.spec
        m = s.size
        if m == 0:
            return
        if v0 is None:
            v0 = np.where(truck, rng.uniform(22.0, 25.0, m), rng.uniform(27.0, 42.0, m))
        length = np.where(truck, rng.uniform(12.0, 16.5, m), 4.5)
        width = np.where(truck, 2.55, 1.8)
        for k in range(m):
            self.kind.append("truck" if truck[k] else "car")
            self.length.append(float(length[k]))
            self.width.append(float(width[k]))
            self.v0.append(float(v0[k]))
            self.headway.append(float(rng.uniform(*spec.headway_s)) * (1.3 if truck[k] else 1.0))
            self.amax.append(0.8 if truck[k] else 1.6)
        ids = np.arange(self.n_made, self.n_made + m)
        self.n_made += m
        self.car = np.concatenate([self.car, ids])
        self.s = np.concatenate([self.s, s])
        self.d = np.concatenate([self.d, lane * spec.lane_width_m])
        self.v = np.concatenate([self.v, v0 * 0.97 if v is None else v])
        self.a = np.concatenate([self.a, np.zeros(m)])
        self.tgt = np.concatenate([self.tgt, lane.astype(np.int64)])
        self.exit_s = np.concatenate([self.exit_s, exit_s])
        self.psi = np.concatenate([self.psi, np.zeros(m)])

    def keep(self, mask: np.ndarray) -> None:
        for name in ("car", "s", "d", "v", "a", "tgt", "exit_s", "psi"):
            setattr(self, name, getattr(self, name)[mask])


def _idm(v, v0, gap, dv, T, amax, b=2.0, s0=2.0):
    """IDM acceleration [m/s^2] of cars at speed ``v`` behind a leader ``gap`` [m] ahead closing at
    ``dv = v - v_leader`` (``gap`` inf: free road)."""
    star = s0 + np.maximum(v * T + v * dv / (2.0 * np.sqrt(amax * b)), 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        inter = np.where(np.isfinite(gap), (star / np.maximum(gap, 0.1)) ** 2, 0.0)
    return amax * (1.0 - (v / v0) ** 4 - inter)


class _Lanes:
    """Who is in which lane at one step: each car in the lane of its centre and, while it changes,
    also in its target lane; sorted by (lane, s) for leader / follower look-ups."""

    def __init__(self, tr: _Traffic, lane_c: np.ndarray):
        n = tr.s.size
        changing = np.flatnonzero(tr.tgt != lane_c)
        ent_car = np.concatenate([np.arange(n), changing])
        ent_lane = np.concatenate([lane_c, tr.tgt[changing]])
        key = ent_lane * _BIG + tr.s[ent_car]
        order = np.argsort(key, kind="stable")
        self.key, self.car, self.lane = key[order], ent_car[order], ent_lane[order]

    def leader(self, lane: np.ndarray, s: np.ndarray, me: np.ndarray) -> np.ndarray:
        """Local index of the nearest car ahead of ``s`` in ``lane`` other than ``me`` (-1: none)."""
        pos = np.searchsorted(self.key, lane * _BIG + s, side="right")
        out = np.full(s.size, -1, dtype=np.int64)
        for _ in range(2):  # skip the car itself (it may sit at the same key)
            ok = pos < self.key.size
            p = np.minimum(pos, self.key.size - 1)
            same = ok & (self.lane[p] == lane)
            hit = same & (self.car[p] != me) & (out < 0)
            out[hit] = self.car[p[hit]]
            pos = np.where(same & (self.car[p] == me), pos + 1, self.key.size)
        return out

    def follower(self, lane: np.ndarray, s: np.ndarray, me: np.ndarray) -> np.ndarray:
        """Local index of the nearest car behind ``s`` in ``lane`` other than ``me`` (-1: none)."""
        pos = np.searchsorted(self.key, lane * _BIG + s, side="left") - 1
        out = np.full(s.size, -1, dtype=np.int64)
        for _ in range(2):
            ok = pos >= 0
            p = np.maximum(pos, 0)
            same = ok & (self.lane[p] == lane)
            hit = same & (self.car[p] != me) & (out < 0)
            out[hit] = self.car[p[hit]]
            pos = np.where(same & (self.car[p] == me), pos - 1, -1)
        return out


def simulate(spec: MotorwaySpec = MotorwaySpec()) -> Motion:
    """Run the traffic model of ``spec`` (module docstring) and return the :class:`Motion`."""
    rng = np.random.default_rng(spec.seed)
    dt, L, w = spec.dt_s, spec.n_lanes, spec.lane_width_m
    n_t = round(spec.duration_s / dt) + 1
    s_start = spec.band_m + 50.0
    tr = _Traffic(spec, rng)
    # the ego: car 0, lane 1, desired speed swinging between 24 and 38 m/s
    tr.new_cars(np.array([s_start]), np.array([L - 2]), np.array([31.0]), np.array([np.inf]),
                np.array([False]), v0=np.array([31.0]))
    # fill the band at the equilibrium spacing of each lane
    for lane in range(L):
        pos = s_start - spec.band_m
        v_lane = spec.lane_speeds_mps[lane]
        while pos < s_start + spec.band_m:
            truck = lane < 2 and rng.random() < spec.truck_share * (2.0 if lane == 0 else 1.0)
            pos += _spacing(rng, spec, v_lane, truck)
            if abs(pos - s_start) < 25.0 and lane == L - 2:
                continue
            v0 = _desired(rng, spec, np.array([lane]), np.array([truck]))
            tr.new_cars(np.array([pos]), np.array([lane]), np.minimum(v0, v_lane), _exits(rng, spec, np.array([pos])),
                        np.array([truck]), v0=v0)
    rec_step, rec_car, rec_x, rec_a = [], [], [], []
    running = np.zeros(n_t, dtype=np.int64)
    r2 = spec.observe_radius_m ** 2
    for k in range(n_t):
        t = k * dt
        tr.v0[0] = 31.0 + 7.0 * math.sin(2.0 * math.pi * t / 150.0)
        # observe
        e = 0  # the ego is always at local index 0 (never removed, always first)
        seen = (tr.s - tr.s[e]) ** 2 + (tr.d - tr.d[e]) ** 2 <= r2
        idx = np.flatnonzero(seen)
        rec_step.append(np.full(idx.size, k, dtype=np.int64))
        rec_car.append(tr.car[idx])
        rec_x.append(np.column_stack([tr.s[idx], tr.d[idx], tr.psi[idx], tr.v[idx]]))
        rec_a.append(tr.a[idx])
        running[k] = tr.s.size
        if k == n_t - 1:
            break
        _step(tr, spec, rng)
        # ramps: leave at the exit (right lane), join at a ramp inside the band
        gone = (tr.s >= tr.exit_s) & (np.rint(tr.d / w) == 0)
        tr.exit_s[tr.s > tr.exit_s + 100.0] = np.inf  # missed its exit: drives on
        lo, hi = tr.s[0] - spec.band_m, tr.s[0] + spec.band_m
        gone |= (tr.s < lo) | (tr.s > hi)
        gone[0] = False
        tr.keep(~gone)
        _insert(tr, spec, rng, lo, hi)
    step = np.concatenate(rec_step)
    car = np.concatenate(rec_car)
    # renumber the cars seen in first-sight order (the ego first)
    first = {}
    for c in car:
        if c not in first:
            first[c] = len(first)
    uniq = np.fromiter(first.keys(), dtype=np.int64, count=len(first))
    remap = np.full(tr.n_made, -1, dtype=np.int64)
    remap[uniq] = np.arange(uniq.size)
    road = motorway_road(spec, float(np.concatenate(rec_x)[:, 0].max()) + spec.band_m + 100.0)
    kinds = [tr.kind[c] for c in uniq]
    return Motion(
        spec=spec, time_s=np.arange(n_t) * dt, step=step, car=remap[car], states=np.concatenate(rec_x),
        accel_mps2=np.concatenate(rec_a), ids=tuple("ego" if c == 0 else f"{kinds[i]}.{c}" for i, c in enumerate(uniq)),
        vtypes=tuple(kinds), lengths_m=np.array([tr.length[c] for c in uniq]),
        widths_m=np.array([tr.width[c] for c in uniq]), desired_speed_mps=np.array([tr.v0[c] for c in uniq]),
        running=running, road=road,
    )


def _desired(rng, spec: MotorwaySpec, lane: np.ndarray, truck: np.ndarray) -> np.ndarray:
    """Desired speeds [m/s] of new cars in ``lane``: about that lane's speed (a car drives in the
    lane that suits it), trucks 22-25 m/s."""
    cap = np.asarray(spec.lane_speeds_mps, dtype=float)[lane]
    return np.where(truck, np.minimum(rng.uniform(22.0, 25.0, lane.size), cap + 3.0),
                    cap + rng.uniform(-1.5, 3.0, lane.size))


def _spacing(rng, spec: MotorwaySpec, v_mps: float, truck: bool) -> float:
    """Centre spacing [m] of a car inserted behind / ahead of another at ``v_mps``."""
    return (14.0 if truck else 6.5) + rng.uniform(*spec.headway_s) * 1.15 * v_mps


def _exits(rng, spec: MotorwaySpec, s: np.ndarray) -> np.ndarray:
    """Exit positions of new cars at ``s``: a ramp 1-4 ramps on, for ``exit_share`` of them."""
    nxt = (np.floor(s / spec.ramp_every_m) + rng.integers(1, 5, s.size)) * spec.ramp_every_m
    return np.where(rng.random(s.size) < spec.exit_share, nxt, np.inf)


def _step(tr: _Traffic, spec: MotorwaySpec, rng) -> None:
    """One step of the model: IDM on the target lane's leader, lane-change decisions, lateral motion."""
    dt, L, w = spec.dt_s, spec.n_lanes, spec.lane_width_m
    n = tr.s.size
    me = np.arange(n)
    c = tr.car
    length = np.array(tr.length)[c]
    v0_car = np.array(tr.v0)[c]
    caps = np.asarray(spec.lane_speeds_mps, dtype=float)
    v0 = np.minimum(v0_car, caps[tr.tgt])
    v0[0] = v0_car[0]  # the ego drives at its own speed in every lane
    T = np.array(tr.headway)[c]
    amax = np.array(tr.amax)[c]
    truck = length > 7.0
    lane_c = np.clip(np.rint(tr.d / w).astype(np.int64), 0, L - 1)
    lanes = _Lanes(tr, lane_c)

    def accel_behind(lead, s_me, v_me, len_me, who, v0_who):
        gap = np.where(lead >= 0, tr.s[lead] - s_me - 0.5 * (length[lead] + len_me), np.inf)
        dv = np.where(lead >= 0, v_me - tr.v[lead], 0.0)
        return _idm(v_me, v0_who, gap, dv, T[who], amax[who]), gap

    lead = lanes.leader(tr.tgt, tr.s, me)
    acc, _ = accel_behind(lead, tr.s, tr.v, length, me, v0)
    # lane changes: settled cars, at a rate of one consideration per lc_every_s
    settled = (tr.tgt == lane_c) & (np.abs(tr.d - tr.tgt * w) < 0.15)
    cand = np.flatnonzero(settled & (rng.random(n) < dt / spec.lc_every_s))
    if cand.size:
        near_exit = np.isfinite(tr.exit_s[cand]) & (tr.exit_s[cand] - tr.s[cand] < 1200.0)
        best = np.full(cand.size, -1, dtype=np.int64)
        for side in (1, -1):
            new = lane_c[cand] + side
            ok = (new >= 0) & (new < L) & ~(truck[cand] & (new > 1))
            newc = np.clip(new, 0, L - 1)
            if side == 1:  # left: not when the exit is near, and only into a lane that suits the car
                ok &= ~near_exit & ((cand == 0) | (v0_car[cand] >= caps[newc] - 4.0))
            ld = lanes.leader(newc, tr.s[cand], cand)
            fl = lanes.follower(newc, tr.s[cand], cand)
            v0_new = np.where(cand == 0, v0_car[cand], np.minimum(v0_car[cand], caps[newc]))
            a_new, g_front = accel_behind(ld, tr.s[cand], tr.v[cand], length[cand], cand, v0_new)
            g_back = np.where(fl >= 0, tr.s[cand] - tr.s[np.maximum(fl, 0)] - 0.5 * (length[cand] + length[np.maximum(fl, 0)]),
                              np.inf)
            f = np.maximum(fl, 0)
            with np.errstate(invalid="ignore"):
                a_f = np.where(fl >= 0, _idm(tr.v[f], v0[f], g_back, tr.v[f] - tr.v[cand], T[f], amax[f]), 0.0)
            safe = (g_front > 3.0) & (g_back > 3.0) & (a_f > np.where(cand == 0, -4.0, -2.5))  # the ego pushes in
            gain = a_new - acc[cand]
            want = gain > 0.4 if side == 1 else (gain > -0.2) | near_exit
            pick = ok & safe & want & (best < 0)
            best[pick] = new[pick]
        go = best >= 0
        tr.tgt[cand[go]] = best[go]
    # lateral motion toward the target lane's centre
    err = tr.tgt * w - tr.d
    d_dot = np.clip(0.9 * err, -1.1, 1.1)
    d_dot[np.abs(err) < 1e-3] = 0.0
    tr.a = np.clip(acc, -8.0, None)
    v_new = np.maximum(tr.v + tr.a * dt, 0.0)
    tr.a = (v_new - tr.v) / dt
    tr.s = tr.s + 0.5 * (tr.v + v_new) * dt
    tr.v = v_new
    tr.d = tr.d + d_dot * dt
    tr.psi = np.arctan2(d_dot, np.maximum(tr.v, 1.0))


def _insert(tr: _Traffic, spec: MotorwaySpec, rng, lo: float, hi: float) -> None:
    """Cars enter at both ends of the band (where the lane has room) and at the ramps inside it."""
    L, w = spec.n_lanes, spec.lane_width_m
    lane_c = np.clip(np.rint(tr.d / w).astype(np.int64), 0, L - 1)
    new_s, new_lane, new_v, truck = [], [], [], []
    for lane in range(L):
        here = lane_c == lane
        s_l = tr.s[here]
        is_truck = lane < 2 and rng.random() < spec.truck_share * (2.0 if lane == 0 else 1.0)
        v_lane = spec.lane_speeds_mps[lane]
        need = _spacing(rng, spec, v_lane, is_truck)
        if not s_l.size or s_l.min() - lo > need:
            v_b = float(tr.v[here][np.argmin(s_l)]) if s_l.size else v_lane
            new_s.append(lo + 1.0), new_lane.append(lane), new_v.append(v_b), truck.append(is_truck)
        elif s_l.max() < hi - need:
            v_f = float(tr.v[here][np.argmax(s_l)])
            new_s.append(hi - 1.0), new_lane.append(lane), new_v.append(v_f), truck.append(is_truck)
    # on-ramps: a car joins the right lane at a ramp inside the band, when there is a gap
    r0 = math.ceil(lo / spec.ramp_every_m) * spec.ramp_every_m
    for ramp in np.arange(r0, hi, spec.ramp_every_m):
        if rng.random() >= spec.ramp_rate_vps * spec.dt_s:
            continue
        s_l = tr.s[lane_c == 0]
        if s_l.size and np.min(np.abs(s_l - ramp)) < 30.0:
            continue
        is_truck = rng.random() < spec.truck_share
        new_s.append(float(ramp)), new_lane.append(0), new_v.append(24.0 if is_truck else 27.0), truck.append(is_truck)
    if new_s:
        s = np.array(new_s)
        truck_a = np.array(truck)
        v0 = _desired(rng, spec, np.array(new_lane), truck_a)
        tr.new_cars(s, np.array(new_lane), np.minimum(np.array(new_v), v0), _exits(rng, spec, s), truck_a, v0=v0)


# ------------------------------------------------------------------------------ logs


def _scene_columns(m: Motion, n_t: int) -> tuple[np.ndarray, np.ndarray, list[list[str]]]:
    """The ego's decisions over the motion: replan wall times (T,) [ms] (NaN at the last row), its
    partner (T,) (the nearest car within 40 m in a lane next to its own, '' if none) and its others
    (the three nearest other cars within 60 m, nearest first)."""
    rng = np.random.default_rng(m.spec.seed + 1)
    replan = rng.uniform(1.5, 4.5, n_t)
    replan[-1] = np.nan
    partner = [""] * n_t
    others: list[list[str]] = [[] for _ in range(n_t)]
    w = m.spec.lane_width_m
    bounds = np.searchsorted(m.step, np.arange(n_t + 1))
    for k in range(n_t):
        rows = np.arange(bounds[k], bounds[k + 1])
        cars = m.car[rows]
        x = m.states[rows]
        ego = rows[cars == 0]
        if not ego.size:
            continue
        xe = m.states[ego[0]]
        o = cars != 0
        dist = np.hypot(x[o, 0] - xe[0], x[o, 1] - xe[1])
        lane_off = np.abs(np.rint(x[o, 1] / w) - np.rint(xe[1] / w))
        cand = np.flatnonzero((lane_off == 1) & (np.abs(x[o, 0] - xe[0]) < 40.0))
        pid = ""
        if cand.size:
            pid = m.ids[int(cars[o][cand[np.argmin(dist[cand])]])]
        partner[k] = pid if k < n_t - 1 else ""
        order = np.argsort(dist, kind="stable")
        near = [m.ids[int(cars[o][j])] for j in order if dist[j] < 60.0 and m.ids[int(cars[o][j])] != pid][:3]
        others[k] = near if k < n_t - 1 else []
    return replan, np.array(partner), others


def listed_log(m: Motion) -> EpisodeLog:
    """The :class:`~hgtp_sumo.types.EpisodeLog` of a takeover (module docstring): every car seen a
    listed vehicle (dense (T, N) arrays, NaN where not seen), the ego planning at every step but
    the last with a partner and others, and the envelope braking in a few short spells."""
    n_t, n = m.time_s.size, m.cars_seen
    states = np.full((n_t, n, 4), np.nan)
    states[m.step, m.car] = m.states
    present = np.zeros((n_t, n), dtype=bool)
    present[m.step, m.car] = True
    accel = np.full((n_t, n), np.nan)
    accel[m.step, m.car] = m.accel_mps2
    replan_ego, partner_ego, others_ego = _scene_columns(m, n_t)
    replan = np.full((n_t, n), np.nan)
    replan[:, 0] = replan_ego
    width = max((len(v) for v in m.ids), default=1)
    partner = np.full((n_t, n), "", dtype=f"<U{width}")
    partner[:, 0] = partner_ego
    k_max = max((len(o) for o in others_ego), default=0)
    others = None
    if k_max:
        others = np.full((n_t, n, k_max), "", dtype=f"<U{width}")
        for k, o in enumerate(others_ego):
            others[k, 0, :len(o)] = o
    shield = np.full((n_t, n), "", dtype="<U16")
    rng = np.random.default_rng(m.spec.seed + 2)
    for k0 in rng.integers(0, max(n_t - 20, 1), 6):
        shield[k0:k0 + rng.integers(3, 15), 0] = "brake"
    grid = m.road.lane_grid
    return EpisodeLog(
        scenario_name="synthetic-motorway", config_hash=f"{m.spec.seed:012d}", seed=m.spec.seed, dt_s=m.spec.dt_s,
        ego_id="ego", vehicle_ids=m.ids, lengths_m=m.lengths_m.copy(), widths_m=m.widths_m.copy(),
        lane_centers_m=m.road.lane_centers_m, lane_widths_m=m.road.lane_widths_m, time_s=m.time_s.copy(),
        states=states, present=present, accel_mps2=accel, steer_rad=np.full((n_t, n), np.nan), replan_ms=replan,
        fallback=np.zeros((n_t, n), dtype=bool), shield=shield, safety_enabled=True, lane_grid=grid,
        partner=partner, others=others,
    )


def traffic_log(m: Motion) -> EpisodeLog:
    """The :class:`~hgtp_sumo.types.EpisodeLog` of a ``traffic:`` scenario over the same motion:
    the ego the one listed vehicle, every other car seen a row of the
    :class:`~hgtp_sumo.types.TrafficLog` (module docstring)."""
    n_t = m.time_s.size
    ego = m.car == 0
    states = np.full((n_t, 1, 4), np.nan)
    states[m.step[ego], 0] = m.states[ego]
    present = np.zeros((n_t, 1), dtype=bool)
    present[m.step[ego], 0] = True
    accel = np.full((n_t, 1), np.nan)
    accel[m.step[ego], 0] = m.accel_mps2[ego]
    replan_ego, partner_ego, others_ego = _scene_columns(m, n_t)
    bg = ~ego
    k_max = max((len(o) for o in others_ego), default=0)
    width = max((len(v) for v in m.ids), default=1)
    others = None
    if k_max:
        others = np.full((n_t, 1, k_max), "", dtype=f"<U{width}")
        for k, o in enumerate(others_ego):
            others[k, 0, :len(o)] = o
    samples = np.arange(0, n_t, max(round(1.0 / m.spec.dt_s), 1))
    traffic = TrafficLog(
        ids=m.ids[1:], vtypes=m.vtypes[1:], lengths_m=m.lengths_m[1:].copy(), widths_m=m.widths_m[1:].copy(),
        desired_speed_mps=m.desired_speed_mps[1:].copy(), step=m.step[bg].astype(np.int32),
        vehicle=(m.car[bg] - 1).astype(np.int32), states=m.states[bg].copy(), accel_mps2=m.accel_mps2[bg].copy(),
        sample_time_s=m.time_s[samples].copy(), net_vehicles=m.running[samples].copy(),
        pending=np.zeros(samples.size, dtype=np.int64), net_mean_speed_mps=np.full(samples.size, 30.0),
        radius_m=m.spec.observe_radius_m, warmup_s=0.0,
    )
    return EpisodeLog(
        scenario_name="synthetic-motorway", config_hash=f"{m.spec.seed:012d}", seed=m.spec.seed, dt_s=m.spec.dt_s,
        ego_id="ego", vehicle_ids=("ego",), lengths_m=m.lengths_m[:1].copy(), widths_m=m.widths_m[:1].copy(),
        lane_centers_m=m.road.lane_centers_m, lane_widths_m=m.road.lane_widths_m, time_s=m.time_s.copy(),
        states=states, present=present, accel_mps2=accel, steer_rad=np.full((n_t, 1), np.nan),
        replan_ms=replan_ego[:, None].copy(), fallback=np.zeros((n_t, 1), dtype=bool),
        shield=np.full((n_t, 1), "", dtype="<U16"), safety_enabled=True, lane_grid=m.road.lane_grid,
        partner=partner_ego[:, None].astype(f"<U{width}"), others=others, traffic=traffic,
    )
