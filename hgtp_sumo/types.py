"""Small frozen value types shared by every layer.

Frame (docs/design.md, 'Road frame'): the *road frame* has ``s`` along the road and ``d`` lateral from the centre
of lane 0 (the rightmost lane), positive to the left. A vehicle's reference point is the centre of
its bounding box; ``heading_rad`` is measured from the road direction, counter-clockwise (toward
+d) positive. All quantities are SI (m, s, m/s, rad).

Vehicle state vectors used by the numeric code have the layout of :data:`STATE_FIELDS`
(``[s, d, heading, speed]``), so ``VehicleState.as_array()`` is what dynamics and planners consume.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from .slot_init import slot_init
from .road.lanes import LaneGrid

#: Column order of a vehicle state vector, shape (4,): s [m], d [m], heading [rad], speed [m/s].
STATE_FIELDS: tuple[str, ...] = ("s_m", "d_m", "heading_rad", "speed_mps")
S, D, HEADING, SPEED = range(4)


@dataclass(frozen=True, slots=True)
class CarFollowing:
    """The car-following model of a SUMO-driven vehicle, as its vType declares it (read once per
    vehicle by the traffic observer, or by the takeover link of ``attach`` / the Controller). ``model``: SUMO's ``carFollowModel`` (``IDM``, ``EIDM``,
    ``Krauss``, ...); accelerations [m/s^2] are magnitudes; ``tau_s`` the desired time headway,
    ``min_gap_m`` the standstill gap, ``desired_speed_mps`` = min(maxSpeed, speedFactor x the speed
    limit), ``delta`` IDM's acceleration exponent."""

    model: str
    accel_mps2: float
    decel_mps2: float
    emergency_decel_mps2: float
    tau_s: float
    min_gap_m: float
    desired_speed_mps: float
    delta: float = 4.0


@slot_init
@dataclass(frozen=True, slots=True)
class VehicleState:
    """Observed state of one vehicle in the road frame (centre of the bounding box).

    ``car_following``: the car's own car-following model when SUMO drives it and the observation
    knows its vType (background traffic), else None; not part of equality (a state is its pose)."""

    s_m: float
    d_m: float
    heading_rad: float
    speed_mps: float
    length_m: float
    width_m: float
    car_following: CarFollowing | None = field(default=None, compare=False)

    def as_array(self) -> np.ndarray:
        """State vector ``[s, d, heading, speed]``, shape (4,), float64."""
        return np.array([self.s_m, self.d_m, self.heading_rad, self.speed_mps])


@slot_init
@dataclass(frozen=True, slots=True)
class Plan:
    """A planned or predicted trajectory of one vehicle.

    ``states`` is time-major, shape (T + 1, 4) with rows ``[s, d, heading, speed]`` at
    ``t0_s + k * dt_s`` for k = 0..T (row 0 is the state the plan starts from); ``controls`` is
    shape (T, 2) with rows ``[steer_rad, accel_mps2]`` (may be empty for non-planning drivers).
    """

    vehicle_id: str
    t0_s: float
    dt_s: float
    states: np.ndarray
    controls: np.ndarray

    def state_at(self, t_s: float) -> np.ndarray:
        """State linearly interpolated at time ``t_s`` (clamped to the plan's span), shape (4,)."""
        k = (t_s - self.t0_s) / self.dt_s
        n = self.states.shape[0] - 1
        if k <= 0.0:
            return self.states[0].copy()
        if k >= n:
            return self.states[n].copy()
        i = int(math.floor(k))
        w = k - i
        return (1.0 - w) * self.states[i] + w * self.states[i + 1]


@slot_init
@dataclass(frozen=True, slots=True)
class ReplanInfo:
    """Diagnostics of one planner decision (one replan), for the episode log."""

    wall_ms: float
    iterations: int
    converged: bool
    fallback: bool = False
    reason: str = ""
    objective: float = math.nan
    #: Named per-step diagnostics of the driver (e.g. the adaptive planner's ``belief_<name>``),
    #: logged as columns of the episode (``EpisodeLog.series``).
    series: Mapping[str, float] | None = None
    #: The vehicle id of the partner the planner played the game with ('' : none, it drove alone,
    #: or the driver has no partner); logged as the ``partner`` column of the episode.
    partner: str = ""
    #: The ids of the other cars (not the partner) in the planner's rewards, nearest first (the
    #: scene's ``other_ids``, at most ``tactical.others.max_cars``); logged as ``others``.
    others: tuple[str, ...] = ()


@slot_init
@dataclass(frozen=True, slots=True)
class ShieldInfo:
    """An intervention of the safety envelope (:mod:`hgtp_sumo.safety`) on one command.

    ``kind``: '+'-joined stages (``cap_accel``, ``brake_comfort``, ``brake_emergency``,
    ``abort_lane_change``, ``unknown_state``); ``vehicle_id``: the car that bound the decision;
    ``planned_accel_mps2``/``accel_mps2``: the planner's and the executed net acceleration [m/s^2].
    """

    kind: str
    reason: str
    vehicle_id: str = ""
    planned_accel_mps2: float = math.nan
    accel_mps2: float = math.nan


@slot_init
@dataclass(frozen=True, slots=True)
class Command:
    """What a driver wants its vehicle to be at the *next* simulation step (t + dt).

    A target pose and speed in the road frame; ``accel_mps2``/``steer_rad`` are the controls the
    driver used to get there (for logging; NaN when not meaningful). ``plan`` is the driver's own
    plan and ``predictions`` its predictions of other vehicles, which later drivers in the same step
    (and the log) may read.
    """

    s_m: float
    d_m: float
    heading_rad: float
    speed_mps: float
    accel_mps2: float = math.nan
    steer_rad: float = math.nan
    plan: Plan | None = None
    predictions: Mapping[str, Plan] = field(default_factory=dict)
    replan: ReplanInfo | None = None
    shield: ShieldInfo | None = None

    def as_array(self) -> np.ndarray:
        """Target state ``[s, d, heading, speed]``, shape (4,)."""
        return np.array([self.s_m, self.d_m, self.heading_rad, self.speed_mps])


@slot_init
@dataclass(frozen=True, slots=True)
class Observation:
    """Everything a driver may see at one decision instant.

    ``vehicles`` holds the current state of every vehicle present; ``commands`` the commands already
    issued at this step by drivers that acted earlier (the ego acts first, so a human model can read
    the ego's plan and its prediction of her from ``commands[ego_id]``).
    """

    time_s: float
    step: int
    dt_s: float
    ego_id: str
    vehicles: Mapping[str, VehicleState]
    commands: Mapping[str, Command] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class Event:
    """Something that happened during an episode: an arrival, a teleport, a vanished vehicle, a
    planner fallback, a SUMO error, ... ``kind`` is a short machine-readable tag."""

    time_s: float
    kind: str
    vehicle_id: str = ""
    detail: str = ""


@dataclass(frozen=True)
class TrafficLog:
    """The background cars the ego observed (``traffic:`` scenarios), in *long format*: one row
    per (step, background car within the observation radius), because the set of cars varies.

    Per car (``M`` cars, first-sight order): ``ids`` (SUMO ids), ``vtypes``, ``lengths_m``,
    ``widths_m``, ``desired_speed_mps`` (SUMO's ``min(maxSpeed, speedFactor * limit)``), each (M,).
    Per row (``R`` rows, step-major): ``step`` (R,) int32, the row of ``EpisodeLog.time_s``;
    ``vehicle`` (R,) int32, the index into ``ids``; ``states`` (R, 4) ``[s, d, heading, speed]``
    (road frame, centre of the car; m, m, rad, m/s); ``accel_mps2`` (R,) as SUMO reports it.
    Net-wide samples (``S`` of them, every 1 s of episode time): ``sample_time_s``,
    ``net_vehicles`` (vehicles in the net), ``pending`` (SUMO's insertion backlog: vehicles due that
    could not depart yet), ``net_mean_speed_mps`` (vehicle-weighted over the route's edges).
    ``departed_by_flow`` / ``pending_by_flow_final``: departures during the episode and the backlog
    at its end, by flow id; ``cleared_at_insertion``: background cars removed to make room for the
    listed vehicles after the warm-up of ``warmup_s``; ``radius_m``: the observation radius;
    ``observe_wall_s``/``observe_cpu_s``/``observe_calls``: what observing cost (wall and thread CPU
    time, not part of the trajectory); ``unchecked_models``: the background cars seen whose
    car-following model the courtesy kernels do not know, by model (``{"W99": 12}``; None: not
    recorded, archives written before it was).
    """

    ids: tuple[str, ...]
    vtypes: tuple[str, ...]
    lengths_m: np.ndarray
    widths_m: np.ndarray
    desired_speed_mps: np.ndarray
    step: np.ndarray
    vehicle: np.ndarray
    states: np.ndarray
    accel_mps2: np.ndarray
    sample_time_s: np.ndarray
    net_vehicles: np.ndarray
    pending: np.ndarray
    net_mean_speed_mps: np.ndarray
    radius_m: float
    warmup_s: float
    cleared_at_insertion: tuple[str, ...] = ()
    departed_by_flow: Mapping[str, int] = field(default_factory=dict)
    pending_by_flow_final: Mapping[str, int] = field(default_factory=dict)
    #: Wall time of the observation (subscription read, frame conversion, bookkeeping) over the
    #: episode [s] and the number of steps observed: the cost per step, for benchmarks.
    observe_wall_s: float = math.nan
    observe_calls: int = 0
    observe_cpu_s: float = math.nan
    unchecked_models: Mapping[str, int] | None = None


@dataclass(frozen=True)
class EpisodeLog:
    """Columnar record of one episode; what ``sim.loop.run_episode`` returns and metrics consume.

    Row ``t`` of every per-step array is the state observed at ``time_s[t]`` (row 0: the initial
    state) and the command issued then. ``N`` vehicles, ego first (index 0), in ``vehicle_ids``
    order. Arrays:

    - ``time_s`` (T,) [s]
    - ``states`` (T, N, 4) ``[s, d, heading, speed]`` (road frame, centre of the vehicle); NaN where
      the vehicle was not present
    - ``present`` (T, N) bool
    - ``accel_mps2``, ``steer_rad`` (T, N): the controls each driver reported (NaN when unknown)
    - ``replan_ms`` (T, N): wall time of the driver's decision (NaN for non-planning drivers)
    - ``fallback`` (T, N) bool: the driver's safe fallback was used at that step
    - ``shield`` (T, N) str: the safety envelope's intervention on that vehicle's command at that
      step (:attr:`ShieldInfo.kind`; '' when it let the command through or is not active);
      ``safety_enabled`` says whether the envelope was on for the ego
    - ``partner`` (T, N) str: the vehicle id of the partner a planning driver played the game with
      at that step (:attr:`ReplanInfo.partner`; '' when it drove alone or has no partner)
    - ``others`` (T, N, K) str: the ids of the other cars in a planning driver's rewards at that
      step (:attr:`ReplanInfo.others`), nearest first, '' after the last; K is the most any driver
      had at any step; None when no driver had any (:meth:`other_ids` reads it either way)
    - ``lengths_m``, ``widths_m`` (N,)
    - ``series``: named per-step driver diagnostics (``ReplanInfo.series``), each (T, N), NaN
      where a driver did not report it (e.g. ``belief_4d_b1`` of the adaptive planner)

    ``lane_grid``: the lanes present at each ``s`` (:class:`~hgtp_sumo.road.lanes.LaneGrid`).
    ``traffic``: the background cars within the ego's observation radius (:class:`TrafficLog`,
    long format), None without a ``traffic:`` section; the listed vehicles are never in it.

    ``sumo_collisions`` holds SUMO's own collision reports ``(time_s, collider, victim)`` as a
    cross-check of our geometric metric; ``events`` everything else notable. ``status`` is ``"ok"``
    when the episode ran to its end (or a planned early end), ``"failed"`` with ``reason`` otherwise.
    """

    scenario_name: str
    config_hash: str
    seed: int
    dt_s: float
    ego_id: str
    vehicle_ids: tuple[str, ...]
    lengths_m: np.ndarray
    widths_m: np.ndarray
    lane_centers_m: tuple[float, ...]
    lane_widths_m: tuple[float, ...]
    time_s: np.ndarray
    states: np.ndarray
    present: np.ndarray
    accel_mps2: np.ndarray
    steer_rad: np.ndarray
    replan_ms: np.ndarray
    fallback: np.ndarray
    events: tuple[Event, ...] = ()
    sumo_collisions: tuple[tuple[float, str, str], ...] = ()
    status: str = "ok"
    reason: str = ""
    series: Mapping[str, np.ndarray] = field(default_factory=dict)
    shield: np.ndarray | None = None
    safety_enabled: bool = False
    #: The lanes at every ``s`` of the road (None: ``lane_centers_m``/``lane_widths_m`` everywhere,
    #: as in logs of the straight road and archives written before routes existed).
    lane_grid: LaneGrid | None = None
    #: Lanes of the vehicles' approaches (on-ramps beside the road) in the road frame, or None.
    approach_grid: LaneGrid | None = None
    partner: np.ndarray | None = None
    others: np.ndarray | None = None

    def lanes(self) -> LaneGrid:
        """The road's lanes as functions of ``s`` (what metrics take lane indices from)."""
        if self.lane_grid is not None:
            return self.lane_grid
        return LaneGrid.single(self.lane_centers_m, self.lane_widths_m)
    #: The background cars near the ego (``traffic:`` scenarios); None without traffic.
    traffic: TrafficLog | None = None

    def interventions(self) -> np.ndarray:
        """``shield`` as a (T, N) str array ('' everywhere when it was not recorded)."""
        if self.shield is None:
            return np.full(np.shape(self.present), "", dtype="<U1")
        return self.shield

    def partners(self) -> np.ndarray:
        """``partner`` as a (T, N) str array ('' everywhere when it was not recorded)."""
        if self.partner is None:
            return np.full(np.shape(self.present), "", dtype="<U1")
        return self.partner

    def other_ids(self) -> np.ndarray:
        """``others`` as a (T, N, K) str array (K = 0 when it was not recorded)."""
        if self.others is None:
            return np.full(np.shape(self.present) + (0,), "", dtype="<U1")
        return self.others

    def others_at(self, step: int, vehicle_id: str) -> tuple[str, ...]:
        """The other cars in ``vehicle_id``'s rewards at row ``step``, nearest first."""
        row = self.other_ids()[step, self.index(vehicle_id)]
        return tuple(str(v) for v in row if v)

    def index(self, vehicle_id: str) -> int:
        """Column of ``vehicle_id`` in the per-vehicle arrays."""
        return self.vehicle_ids.index(vehicle_id)

    def trajectory_hash(self) -> str:
        """SHA-256 (16 hex) of the time, state and presence arrays: equal iff the trajectories are
        bit-identical (NaNs compare equal here)."""
        import hashlib

        h = hashlib.sha256()
        for arr in (self.time_s, self.states, self.present):
            h.update(np.ascontiguousarray(arr))  # the buffer itself: no copy of the bytes
        h.update("|".join(self.vehicle_ids).encode())
        return h.hexdigest()[:16]
