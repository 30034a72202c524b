"""Background traffic around the ego: observation at a cost independent of the net, and its record.

The ego holds one SUMO *context subscription* (``vehicle.subscribeContext`` for position, angle,
speed and acceleration of every vehicle within ``radius + margin`` of the ego's front bumper,
docs/sumo.md, 'Traffic around the ego'), so one call per step returns only the cars near the ego, whatever the number of
vehicles in the net. Those are converted to the road frame (centre of the vehicle, the same
equations as :meth:`SumoSession.read`) and kept when ``|s - s_ego| <= radius`` (the radius is
along the road, not the 2-D distance SUMO filters with; the margin makes SUMO's circle contain
the road-frame window on the repo's curves).

Bookkeeping per step, all O(cars in range):

- *enter / leave*: a car is logged while it is in range; leaving is classified as ``arrived``
  (SUMO's arrival list: it left the net), ``vanished`` (no longer in the net without arriving:
  removed) or out of range (nothing recorded beyond the log rows);
- *teleports* of background cars (SUMO's teleport list, or a displacement no driving can produce
  in one step): recorded as events, the car is observed where it is now; the episode goes on;
- length, width, vType and car-following model (:class:`~hgtp_sumo.types.CarFollowing`: SUMO's
  getters, the model's name from the vType map of ``sim/vtypes.py``) of each background car are
  read once, at first sight. A car whose model the courtesy kernels do not know (W99, ACC, ...) is
  counted by model (``TrafficLog.unchecked_models``, the metrics' ``bg_models_unchecked``) and
  said by one ``bg_model_unchecked`` event per vType, at its first car (not one per car: a long
  dense run would hold thousands).

Net-wide figures that cost O(route edges), not O(vehicles), are sampled every ``sample_every``
steps: vehicles in the net, SUMO's insertion backlog (vehicles due to depart that could not yet:
``simulation.getPendingVehicles``), the vehicle-weighted mean speed over the route's edges.

:class:`TrafficRecorder` accumulates the long-format rows (one row per step and background car in
range) that become :class:`~hgtp_sumo.types.TrafficLog`.
"""

from __future__ import annotations

import math
import time
from collections import Counter

import numpy as np
import traci.constants as tc

from ..types import CarFollowing, TrafficLog
from .errors import SUMO_ERRORS
from .frames import wrap_angle

_VARS = (tc.VAR_POSITION, tc.VAR_ANGLE, tc.VAR_SPEED, tc.VAR_ACCELERATION)
_POS, _ANG, _SPD, _ACC = _VARS
#: SUMO's circle is around the ego's front bumper and the other cars' front bumpers; this margin
#: [m] covers half a truck (6 m) plus half the ego (2.3 m) plus the chord-vs-arc difference (1.6 m at 150 m on a 300 m radius).
SUBSCRIPTION_MARGIN_M = 15.0
_JUMP_FACTOR = 1.5
_JUMP_SLACK_M = 3.0


def flow_of(vehicle_id: str) -> str:
    """The flow (or route-file vehicle) a SUMO vehicle id belongs to: ``main_l0.12`` -> ``main_l0``."""
    head, sep, tail = vehicle_id.rpartition(".")
    return head if sep and tail.isdigit() else vehicle_id


class TrafficRecorder:
    """Long-format record of the background cars in range (rows appended per step)."""

    def __init__(self) -> None:
        self.ids: list[str] = []
        self.index: dict[str, int] = {}
        self.vtypes: list[str] = []
        self.lengths: list[float] = []
        self.widths: list[float] = []
        self.desired: list[float] = []
        self.halves: list[float] = []
        #: (step, vehicle index, s, d, heading, speed, accel) per observed car and step
        self.rows: list[tuple[int, int, float, float, float, float, float]] = []
        self.samples: list[tuple[float, int, int, float]] = []

    def new_vehicle(self, vid: str, vtype: str, length: float, width: float, desired: float) -> int:
        j = len(self.ids)
        self.ids.append(vid)
        self.index[vid] = j
        self.vtypes.append(vtype)
        self.lengths.append(length)
        self.widths.append(width)
        self.desired.append(desired)
        self.halves.append(0.5 * length)
        return j

    def build(self, *, radius_m: float, warmup_s: float, n_rows: int, cleared: tuple[str, ...],
              departed: Counter, pending_final: Counter, observe_wall_s: float = math.nan, observe_calls: int = 0,
              observe_cpu_s: float = math.nan, unchecked_models: Counter | None = None) -> TrafficLog:
        """The :class:`TrafficLog`, keeping only rows of the first ``n_rows`` episode steps."""
        all_rows = np.asarray(self.rows, dtype=float).reshape(-1, 7)
        step = all_rows[:, 0].astype(np.int32)
        keep = step < n_rows
        rows = all_rows[keep, 2:]
        smp = np.asarray(self.samples, dtype=float).reshape(-1, 4)
        # only the cars that have rows (a car is read at first sight inside SUMO's circle, which
        # is wider than the road-frame window), renumbered in first-sight order
        veh = all_rows[keep, 1].astype(np.int64)
        used = np.unique(veh)
        remap = np.full(len(self.ids), -1, dtype=np.int32)
        remap[used] = np.arange(used.size, dtype=np.int32)
        pick = used.tolist()
        return TrafficLog(
            ids=tuple(self.ids[j] for j in pick), vtypes=tuple(self.vtypes[j] for j in pick),
            lengths_m=np.asarray(self.lengths, dtype=float)[used], widths_m=np.asarray(self.widths, dtype=float)[used],
            desired_speed_mps=np.asarray(self.desired, dtype=float)[used],
            step=step[keep], vehicle=remap[veh],
            states=rows[:, :4].copy(), accel_mps2=rows[:, 4].copy(),
            sample_time_s=smp[:, 0].copy(), net_vehicles=smp[:, 1].astype(np.int32),
            pending=smp[:, 2].astype(np.int32), net_mean_speed_mps=smp[:, 3].copy(),
            radius_m=float(radius_m), warmup_s=float(warmup_s), cleared_at_insertion=tuple(cleared),
            departed_by_flow=dict(sorted(departed.items())), pending_by_flow_final=dict(sorted(pending_final.items())),
            observe_wall_s=float(observe_wall_s), observe_calls=int(observe_calls), observe_cpu_s=float(observe_cpu_s),
            unchecked_models=None if unchecked_models is None else dict(sorted(unchecked_models.items())),
        )


class TrafficObserver:
    """The ego's view of the background traffic (module docstring). Built by the session after
    the listed vehicles are inserted; ``observe`` once per step, after the listed vehicles were read."""

    def __init__(self, session, ego_id: str, radius_m: float, *, sample_every: int = 10):
        self.sess = session
        self.ego_id = ego_id
        self.radius_m = float(radius_m)
        self.listed = frozenset(session.vehicle_ids)
        self.rec = TrafficRecorder()
        self.sample_every = int(sample_every)
        self._last: dict[str, tuple[float, float, float, float]] = {}  # in range at the previous step
        self._hint: dict[str, float] = {}
        self._dt = session.dt_s
        self._line = session._line
        self._ox, self._oy = session._ox, session._oy
        self._tx, self._ty = session._tx, session._ty
        self._theta = session._theta
        self._limit = float(session.road.speed_limits_mps[0])
        self.events: list[tuple[float, str, str, str]] = []  # (time, kind, vehicle, detail), drained by the loop
        self.departed: Counter = Counter()
        self.wall_s = 0.0
        self.cpu_s = 0.0  # this thread's CPU time: a figure a loaded machine does not inflate
        self.calls = 0
        self.max_in_range = 0
        self._edges = tuple(session.road.edges)
        from .vtypes import car_following_models, car_following_of

        self._cf_models = car_following_models(session.scenario)
        self._cf_of = car_following_of
        self._cf: list[CarFollowing | None] = []  # per recorder index
        #: background cars seen whose model the courtesy kernels do not know, by model (not checked)
        self.unchecked_models: Counter = Counter()
        self._unchecked_vtypes: set[str] = set()  # vTypes already said (one bg_model_unchecked event each)
        self._t_first_sight = 0.0
        # the session's backend (libsumo or TraCI: the same API, sim/backend.py)
        api = session._sumo.api
        self._vehicle, self._simulation, self._edge = api.vehicle, api.simulation, api.edge
        self._errors = SUMO_ERRORS
        self._results = session._sumo.raw("vehicle", "getContextSubscriptionResults")
        self._vehicle.subscribeContext(ego_id, tc.CMD_GET_VEHICLE_VARIABLE, self.radius_m + SUBSCRIPTION_MARGIN_M, list(_VARS))

    # ------------------------------------------------------------------ per step
    def observe(self, step: int, ego_s_m: float, arrived: frozenset[str] | tuple = (), teleported: tuple = ()) -> list:
        """Background cars within the radius at this step: a list of
        ``(id, s, d, heading, speed, length, width, car_following)`` (road frame, centre; m, rad,
        m/s; :class:`~hgtp_sumo.types.CarFollowing` or None for a vType of unknown model). Also
        appends their log rows and records enter/leave/teleport bookkeeping (module docstring).
        ``arrived``/``teleported``: SUMO's lists from the step that led here."""
        t0 = time.perf_counter()
        c0 = time.thread_time()
        t = step * self._dt
        self._t_first_sight = t
        res = self._results(self.ego_id)
        rec = self.rec
        index = rec.index
        halves, lengths, widths = rec.halves, rec.lengths, rec.widths
        cfs = self._cf
        rows_append = rec.rows.append
        listed = self.listed
        last = self._last
        now: dict[str, tuple[float, float, float, float]] = {}
        out = []
        out_append = out.append
        radius = self.radius_m
        s_lo, s_hi = ego_s_m - radius, ego_s_m + radius
        line = self._line
        hint = self._hint
        jump = _JUMP_FACTOR * self._dt
        ox, oy, tx, ty, theta = self._ox, self._oy, self._tx, self._ty, self._theta
        cos, sin, radians = math.cos, math.sin, math.radians
        for vid, r in res.items():
            if vid in listed:
                continue
            j = index.get(vid)
            if j is None:
                j = self._first_sight(vid)
            half = halves[j]
            x, y = r[_POS]
            phi = radians(90.0 - r[_ANG])
            xc = x - half * cos(phi)
            yc = y - half * sin(phi)
            if line is None:
                dx, dy = xc - ox, yc - oy
                s = dx * tx + dy * ty
                if s < s_lo or s > s_hi:
                    continue
                d = -dx * ty + dy * tx
                psi = phi - theta
            else:
                s, d, th = line.frame1(xc, yc, hint.get(vid, ego_s_m))
                hint[vid] = s
                if s < s_lo or s > s_hi:
                    continue
                psi = phi - th
            if not -math.pi < psi <= math.pi:
                psi = wrap_angle(psi)
            v = r[_SPD]
            prev = last.get(vid)
            if prev is not None and abs(s - prev[0]) + abs(d - prev[1]) > max(prev[3], v) * jump + _JUMP_SLACK_M:
                self.events.append((t, "bg_teleport", vid, f"background car '{vid}' jumped {s - prev[0]:+.1f} m along and "
                                    f"{d - prev[1]:+.1f} m across the road in one step (a teleport); observed where it is now"))
            now[vid] = (s, d, psi, v)
            rows_append((step, j, s, d, psi, v, r[_ACC]))
            out_append((vid, s, d, psi, v, lengths[j], widths[j], cfs[j]))
        for vid in teleported:
            if vid not in self.listed:
                self.events.append((t, "bg_teleport", vid, f"SUMO teleported background car '{vid}'"))
        if len(now) != len(last) or any(vid not in now for vid in last):
            for vid, prev in last.items():
                if vid in now:
                    continue
                if vid in arrived:
                    self.events.append((t, "bg_arrived", vid, f"background car '{vid}' left the net (arrived) while in range"))
                elif abs(prev[0] - ego_s_m) < radius - 2.0 * SUBSCRIPTION_MARGIN_M / 3.0 and not self._in_net(vid):
                    self.events.append((t, "bg_vanished", vid, f"background car '{vid}' left the simulation while in range "
                                        "(removed; it did not arrive)"))
        self._last = now
        if len(now) > self.max_in_range:
            self.max_in_range = len(now)
        if step % self.sample_every == 0:
            self._sample(t)
        self.cpu_s += time.thread_time() - c0
        self.wall_s += time.perf_counter() - t0
        self.calls += 1
        return out

    def note_departed(self, departed: tuple[str, ...]) -> None:
        for vid in departed:
            if vid not in self.listed:
                self.departed[flow_of(vid)] += 1

    def pending_by_flow(self) -> Counter:
        """SUMO's insertion backlog now, by flow."""
        return Counter(flow_of(v) for v in self._simulation.getPendingVehicles())

    # ------------------------------------------------------------------ helpers
    def _first_sight(self, vid: str) -> int:
        veh = self._vehicle
        vtype = veh.getTypeID(vid)
        desired = min(veh.getMaxSpeed(vid), veh.getSpeedFactor(vid) * self._limit)
        j = self.rec.new_vehicle(vid, vtype, float(veh.getLength(vid)), float(veh.getWidth(vid)), float(desired))
        cf, model = self._cf_of(veh, vid, self._cf_models, self._limit)
        if cf is None and model is not None:
            # a model the courtesy kernels do not know (W99, ACC, CACC, ...): counted per model (the
            # traffic metrics' bg_models_unchecked) and said once per vType, at its first car
            self.unchecked_models[model] += 1
            if vtype not in self._unchecked_vtypes:
                self._unchecked_vtypes.add(vtype)
                self.events.append((self._t_first_sight, "bg_model_unchecked", vid,
                                    f"background cars of vType '{vtype}' (first: '{vid}') follow SUMO's {model} model, "
                                    f"which the courtesy criterion does not know: lane changes in front of them are "
                                    f"checked by RSS only (said once per vType; the cars are counted by model in the "
                                    f"traffic metrics, bg_models_unchecked)"))
        while len(self._cf) <= j:
            self._cf.append(None)
        self._cf[j] = cf
        return j

    def _in_net(self, vid: str) -> bool:
        try:
            self._vehicle.getRoadID(vid)
            return True
        except self._errors:
            return False

    def _sample(self, t: float) -> None:
        n_veh = self._vehicle.getIDCount()
        pending = len(self._simulation.getPendingVehicles())
        num = den = 0.0
        edge = self._edge
        for e in self._edges:
            n = edge.getLastStepVehicleNumber(e)
            if n:
                num += n * edge.getLastStepMeanSpeed(e)
                den += n
        self.rec.samples.append((t, n_veh, pending, num / den if den else math.nan))
