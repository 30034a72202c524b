"""Planner settings fitted to the road they drive on: the one place where a driver's settings meet
the road's lane width, lane count and speed limit, applied once when a scenario is loaded
(:func:`hgtp_sumo.config.scenario.parse_scenario`) or a vehicle is taken over (the road of its own
route, :class:`hgtp_sumo.Controller`). Nothing here runs per step.

**Lane width -> the strategic tables.** The paper's games are played on two 3.7 m lanes. A table
for lanes of width ``w`` is the same game in a frame stretched laterally by ``k = w / w0`` (``w0``
the table's own lane width, ``lane_centres_m[1] - lane_centres_m[0]``): every lateral length is
multiplied by ``k`` -- ``lane_centres_m``, ``road_edges_m``, ``lane_sigma_m``,
``behind_lateral_half_width_m``, ``follower_lane_d_m``, ``collision_width_m``, the lateral grid
axes ``d_leader_axis`` / ``d_follower_axis`` (``lo``, ``hi``; the node count stays), the lateral
actions ``leader_lat_rate_mps`` / ``follower_lat_rate_mps`` (a lane change still takes the same
time) and the control term's ``control_ref_lat_rate_mps`` -- and the fence's
``fence_scale_per_m`` (a slope per metre) is divided by ``k``. Longitudinal quantities, speeds,
accelerations, weights and ``beta`` are unchanged. The one term that is not an exact image is
``behind``: its slope ``behind_slope_per_m`` is shared by its longitudinal and lateral
sigmoids and stays (so its lateral edge is as sharp in metres on every width). Every other term,
the dynamics and the grid are the 3.7 m game's in lane-width units, so a scaled table's values
equal the paper table's at geometrically corresponding states up to the ``behind`` term.
``w`` is rounded to :data:`WIDTH_STEP_M` (0.1 m) first, and a table whose lane width already is
``w`` is returned as it is (the paper's 3.7 m table keeps its content hash, hence its cached
values). The goal speeds of the tables enter only as their difference (the speed term's relative
speed), which stays the paper's: tables are keyed by the lane width alone.

Where the lane width changes along the route, the table is built for the route's most common
width (:func:`route_lane_width_m`, by length).

**Lane count -> the tactical lane gains** (:func:`lane_gains_for`): the rightmost lane has gain
1 and every lane left of it the paper's passing-lane gain 4 -- the paper's ``[1, 4]`` on two
lanes, ``[1, 4, 4]`` on three (the three-lane traffic scenario's); one lane: ``[1]``. Applied to
every tactical car (``leader``, ``follower``) whose ``lane_gains`` the user did not give, with
one entry per lane of the road's widest cross-section.

**A vehicle taken over holds its speed** (:func:`fit_driver`, ``vehicle`` given): both tactical
cars' control terms count the acceleration beyond the one that holds their speed against drag
(``control_holds_speed``), where the user did not say otherwise. Without it the 0.5 s horizon
settles 3-4 % below the goal speed (30.2 m/s for a goal of 31.6 m/s, 20.5 for 21.1), and that
deficit is most of the time a takeover loses against SUMO's driver on a free motorway. A
scenario's cars keep the paper's control term.

**Speed limit -> the tactical goal speeds** (:func:`fit_driver`), where the user did not give them:

- a vehicle taken over from the user's simulation (``vehicle`` given): its own desired speed as
  SUMO computes it, the lane's limit times its ``speedFactor``, capped by its vType's
  ``maxSpeed`` (the ego, ``leader``); the model of the other car (``follower``) the limit itself
  (SUMO's default ``speedFactor`` has mean 1);
- a scenario (``vehicle`` None): the settings' goal speeds (the presets': the paper's 35 / 32 m/s),
  capped by the limit (the shipped nets' limits are higher, so the paper's scenarios keep them).

The limit is the route's most common speed limit by length (:func:`route_speed_limit_mps`, the
fastest lane at each cross-section). For a vehicle taken over, that is only the goal the planner
starts from: at every replan each car's goal speed follows the limit of the lane it is in, where it
is (:func:`hgtp_sumo.tactical.speed_limits.goal_speed_rules`), and the vehicle's
``maxSpeed`` is a hard bound of the ego's plans.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..road import Road
from .strategic import StrategicConfig

#: Lane widths are rounded to this step [m] before a table is built (the tables are keyed by it).
WIDTH_STEP_M = 0.1
_STEPS_PER_M = 10  # 1 / WIDTH_STEP_M, exact
#: The paper's lane gains: the right lane 1, a lane left of it (a passing lane) 4.
RIGHT_LANE_GAIN = 1.0
PASSING_LANE_GAIN = 4.0
#: Upper bound of a tactical goal speed (the field's own bound, ``CarRewardConfig.goal_speed_mps``).
GOAL_SPEED_MAX_MPS = 70.0


@dataclass(frozen=True, slots=True)
class VehicleSpeed:
    """What SUMO knows of a vehicle's own speed wish: ``speed_factor`` (its ``speedFactor``, the
    multiple of the lane's limit it wants to drive) and ``max_speed_mps`` (its vType's ``maxSpeed``)."""

    speed_factor: float
    max_speed_mps: float


def rounded_width_m(width_m: float) -> float:
    """``width_m`` rounded to :data:`WIDTH_STEP_M` (an exact decimal: 3.2, not 3.2000000000000003)."""
    return round(float(width_m) * _STEPS_PER_M) / _STEPS_PER_M


def _mode(values: list[float]) -> float:
    """The most common value (ties: the largest)."""
    counts = Counter(values)
    top = max(counts.values())
    return max(v for v, c in counts.items() if c == top)


def route_lane_width_m(road: Road) -> float:
    """The road's most common lane width [m], rounded (:func:`rounded_width_m`): on a route, every
    lane at every cross-section (equally spaced along ``s``) counts once."""
    if road.lanes is None:
        return _mode([rounded_width_m(w) for w in road.lane_widths_m])
    w = road.lanes.widths[np.isfinite(road.lanes.widths)]
    return _mode([rounded_width_m(x) for x in w])


def route_speed_limit_mps(road: Road) -> float:
    """The road's most common speed limit [m/s]: at each cross-section (equally spaced along
    ``s``) the fastest lane's limit, then the most common of those."""
    if road.lanes is None:
        return float(max(road.speed_limits_mps))
    sp = np.where(np.isfinite(road.lanes.speeds), road.lanes.speeds, -np.inf).max(axis=1)
    return _mode([float(v) for v in sp[np.isfinite(sp)]])


def lane_gains_for(n_lanes: int) -> tuple[float, ...]:
    """Lane gains of an ``n_lanes``-lane road, right first (module docstring)."""
    if n_lanes < 1:
        raise ValueError(f"n_lanes: expected at least 1, got {n_lanes}")
    return (RIGHT_LANE_GAIN,) + (PASSING_LANE_GAIN,) * (n_lanes - 1)


#: StrategicConfig fields that are lateral lengths (scaled by k) and the lateral grid axes.
_LATERAL_LENGTHS = ("lane_sigma_m", "behind_lateral_half_width_m", "follower_lane_d_m", "collision_width_m",
                    "control_ref_lat_rate_mps")
_LATERAL_SEQS = ("lane_centres_m", "road_edges_m", "leader_lat_rate_mps", "follower_lat_rate_mps")
_LATERAL_AXES = ("d_leader_axis", "d_follower_axis")


def table_lane_width_m(cfg: StrategicConfig) -> float:
    """The lane width a table's game is played on [m] (its two lane centres' distance)."""
    c = cfg.lane_centres_m
    if len(c) < 2:
        raise ValueError("lane_centres_m: a table for a lane width needs two lane centres")
    return float(c[1] - c[0])


def scale_strategic(cfg: StrategicConfig, width_m: float) -> StrategicConfig:
    """``cfg``'s game on lanes of ``width_m`` (rounded, :func:`rounded_width_m`), scaled
    geometrically (module docstring); ``cfg`` itself when its lanes already have that width."""
    w = rounded_width_m(width_m)
    w0 = table_lane_width_m(cfg)
    if abs(w0 - w) < 1e-9:
        return cfg
    k = w / w0
    data = cfg.model_dump()
    for key in _LATERAL_LENGTHS:
        data[key] = data[key] * k
    for key in _LATERAL_SEQS:
        data[key] = [x * k for x in data[key]]
    for key in _LATERAL_AXES:
        if data[key] is not None:
            data[key] = dict(data[key], lo=data[key]["lo"] * k, hi=data[key]["hi"] * k)
    data["fence_scale_per_m"] = data["fence_scale_per_m"] / k
    return StrategicConfig.model_validate(data)


# ---------------------------------------------------------------------------------- drivers
def given_by_user(driver: Any, path: str) -> bool:
    """True when the user wrote ``path`` (dotted, below the driver) in the driver's settings."""
    return path in getattr(driver, "given_keys", frozenset())


def _fit_car(driver: Any, who: str, car: Any, n_lanes: int, limit_mps: float, vehicle: VehicleSpeed | None) -> Any:
    update: dict[str, Any] = {}
    if not given_by_user(driver, f"tactical.{who}.lane_gains"):
        gains = lane_gains_for(n_lanes)
        if tuple(car.lane_gains) != gains:
            update["lane_gains"] = gains
    if not given_by_user(driver, f"tactical.{who}.goal_speed_mps"):
        if vehicle is None:
            goal = min(car.goal_speed_mps, limit_mps)
        elif who == "leader":
            goal = min(limit_mps * vehicle.speed_factor, vehicle.max_speed_mps)
        else:
            goal = limit_mps
        goal = float(min(max(goal, 0.0), GOAL_SPEED_MAX_MPS))
        if goal != car.goal_speed_mps:
            update["goal_speed_mps"] = goal
    if vehicle is not None and not car.control_holds_speed and not given_by_user(driver, f"tactical.{who}.control_holds_speed"):
        update["control_holds_speed"] = True
    return car.model_copy(update=update) if update else car


def fit_driver(driver: Any, road: Road, vehicle: VehicleSpeed | None = None) -> Any:
    """``driver`` (a driver model of :mod:`hgtp_sumo.config.drivers`) fitted to ``road``: its
    strategic tables scaled to the road's lane width, its tactical lane gains and goal speeds from
    the road's lanes and limit (and ``vehicle``'s speed wish, for a vehicle taken over), each only
    where the user did not give it (module docstring). Returns ``driver`` itself when nothing
    changes."""
    width = route_lane_width_m(road)
    update: dict[str, Any] = {}
    strat = getattr(driver, "strategic", None)
    if isinstance(strat, StrategicConfig):
        scaled = scale_strategic(strat, width)
        if scaled is not strat:
            update["strategic"] = scaled
    adaptive = getattr(driver, "adaptive", None)
    if adaptive is not None:
        hyps = tuple(h.model_copy(update={"strategic": scale_strategic(h.strategic, width)}) for h in adaptive.hypotheses)
        if any(a.strategic is not b.strategic for a, b in zip(hyps, adaptive.hypotheses)):
            update["adaptive"] = adaptive.model_copy(update={"hypotheses": hyps})
    tac = getattr(driver, "tactical", None)
    if tac is not None:
        limit = route_speed_limit_mps(road)
        cars = {who: _fit_car(driver, who, getattr(tac, who), road.max_lanes, limit, vehicle)
                for who in ("leader", "follower")}
        if any(cars[w] is not getattr(tac, w) for w in cars):
            update["tactical"] = tac.model_copy(update=cars)
    return driver.model_copy(update=update) if update else driver
