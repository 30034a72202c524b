"""The speeds a planned car may and wants to drive at, from the road and the vehicle, per replan.

**Top speed (hard).** A vehicle taken over from a SUMO simulation may never be commanded above its
vType's ``maxSpeed`` ``v_max`` (SUMO's own drivers never exceed it, and SUMO warns when a moved
vehicle does). The leader's plan respects it in two places:

- the solver's box bound of the leader's acceleration at this replan is
  ``min(accel_max, (v_max - v_0) / dt + alpha v_0^2)`` (:func:`accel_cap_mps2`; ``alpha`` the
  model's drag), never below ``accel_min``: a car at its top speed may only hold it;
- the kept plan is then projected (:func:`cap_plan_speed`): step by step, an acceleration that
  would take the speed above ``v_max`` is lowered so the step ends at ``v_max`` (exact for the
  one-step Euler kinematic model: ``v_{k+1} = v_k + dt (a_k - alpha v_k^2)`` is affine in
  ``a_k``; the dynamic model is corrected by the same slope and its speed clamped), the states
  rolled out again. A plan that never exceeds ``v_max`` is returned unchanged (the same arrays).

**Goal speed (soft, the tactical ``speed`` term).** For a taken-over vehicle the goal speed of a
car follows the limit of the lane it is in, where it is (:class:`GoalSpeedRule`): the limit of
the lane at ``(s, d)`` (the road's lane rule, clamped to the nearest lane) times the car's
``speedFactor``, capped by its ``maxSpeed`` -- SUMO's own desired speed. A lower limit ahead is
anticipated as SUMO's drivers do (they arrive at a slower lane at its limit): the goal at ``s``
is at most ``sqrt(g(s')^2 + 2 b (s' - s))`` for every ``s'`` up to :data:`LOOKAHEAD_S` of travel
ahead, ``g(s')`` the goal there and ``b`` = :data:`ANTICIPATION_DECEL_MPS2`. The strategic
tables depend on the goal speeds only through their difference and stay as built.

**Top speed at the position (hard, a taken-over ego).** The speed term alone follows a lower limit
ahead with a lag of seconds: a car leaving a 33 m/s motorway by a 13.9 m/s ramp that turns with
0.04 1/m would enter it near motorway speed. So the leader's top speed at each replan is also at
most :meth:`GoalSpeedRule.top_mps`: the same profile with :data:`TOP_DECEL_MPS2` (its wish here,
and ``sqrt(g(s')^2 + 2 b (s' - s))`` for the limits ahead) -- SUMO's own drivers never drive
above their desired speed and arrive at a slower lane at its limit. A car already above it brakes
toward it at ``TOP_DECEL_MPS2`` (its top speed is never below its speed less that for one
step), not at once. Used as the top speed above (both places).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from ..config.road_fit import GOAL_SPEED_MAX_MPS, VehicleSpeed, given_by_user
from ..dynamics import VehicleModel, rollout
from ..road import Road
from ..road.lanes import _lane_rule

#: Deceleration [m/s^2] of the goal-speed profile before a lower limit ahead. SUMO's drivers keep
#: their speed until they must brake at their own deceleration (4.5 m/s^2 for SUMO's default car)
#: to arrive at the slower lane's limit; a gentler profile starts braking seconds earlier and
#: loses that time on every exit (1 m/s^2: 0.8 s of the OSM-like net's 40 s trip onto its 22 m/s exit).
ANTICIPATION_DECEL_MPS2 = 3.0
#: Deceleration [m/s^2] of the top-speed profile before a lower limit ahead (hard: the car arrives
#: at a slower lane at its wish, as SUMO's drivers do, braking at most this much; the speed term
#: follows the goal profile with a lag, which this margin over it absorbs).
TOP_DECEL_MPS2 = 4.0
#: How far ahead lower limits are looked for, in travel time at the current speed [s] (plus
#: the distance to brake from the current speed to zero at ``ANTICIPATION_DECEL_MPS2``, capped).
LOOKAHEAD_S = 5.0
_MAX_LOOKAHEAD_M = 600.0


def accel_cap_mps2(v0_mps: float, v_max_mps: float, dt_s: float, drag_per_m: float, accel_min_mps2: float,
                   accel_max_mps2: float) -> float:
    """The leader's acceleration upper bound at a replan from speed ``v0_mps`` (module docstring)."""
    cap = (v_max_mps - v0_mps) / dt_s + drag_per_m * v0_mps * v0_mps
    return float(min(accel_max_mps2, max(cap, accel_min_mps2 + 1e-6)))


def cap_plan_speed(model: VehicleModel, x0: np.ndarray, U: np.ndarray, X: np.ndarray, dt_s: float,
                   v_max_mps: float, curvature=None) -> tuple[np.ndarray, np.ndarray]:
    """Controls (M, 2) and states (M+1, nx) of the plan ``U``, ``X`` from ``x0`` with no state
    faster than ``v_max_mps`` (module docstring); ``U``, ``X`` themselves when none is."""
    if not (X[1:, 3] > v_max_mps).any():
        return U, X
    U = np.array(U, dtype=np.float64)
    X = np.array(X, dtype=np.float64)
    lo = float(model.control_lo[1])
    for k in range(U.shape[0]):
        for _ in range(3):
            nxt = rollout(model, X[k], U[k:k + 1], dt_s, curvature)[1]
            over = nxt[3] - v_max_mps
            if over <= 0.0 or U[k, 1] <= lo:
                break
            U[k, 1] = max(U[k, 1] - over / dt_s, lo)
        X[k + 1] = nxt
        if nxt[3] > v_max_mps and U[k, 1] > lo:  # round-off of the correction (dynamic model)
            X[k + 1, 3] = v_max_mps
    return U, X


@dataclass(frozen=True, slots=True)
class GoalSpeedRule:
    """A car's goal speed from the limit of the lane it is in (module docstring): the limit times
    ``speed_factor``, capped by ``max_speed_mps``."""

    speed_factor: float = 1.0
    max_speed_mps: float = math.inf

    def wish_mps(self, limit_mps: float) -> float:
        """The goal speed on a lane of limit ``limit_mps``."""
        return min(limit_mps * self.speed_factor, self.max_speed_mps)

    def goal_mps(self, road: Road, s_m: float, d_m: float, v_mps: float) -> float:
        """The goal speed of a car at ``(s_m, d_m)`` driving at ``v_mps`` on ``road``."""
        return self._ahead_mps(road, s_m, d_m, v_mps, ANTICIPATION_DECEL_MPS2)

    def top_mps(self, road: Road, s_m: float, d_m: float, v_mps: float, step_s: float) -> float:
        """The top speed [m/s] of a car at ``(s_m, d_m)`` driving at ``v_mps`` on ``road``, for a
        replan of step ``step_s`` [s] (module docstring, 'Top speed at the position'): the wish
        here and the arrival at each lower limit ahead braking at :data:`TOP_DECEL_MPS2`, never
        below ``v_mps`` less :data:`TOP_DECEL_MPS2` for one step."""
        top = self._ahead_mps(road, s_m, d_m, v_mps, TOP_DECEL_MPS2)
        return max(top, v_mps - TOP_DECEL_MPS2 * step_s)

    def _ahead_mps(self, road: Road, s_m: float, d_m: float, v_mps: float, b: float) -> float:
        """The wish at ``(s_m, d_m)``, at most ``sqrt(g(s')^2 + 2 b (s' - s))`` for the lower
        limits ahead (module docstring)."""
        here = road.lanes_near(s_m, d_m)
        goal = self.wish_mps(here.speed_limits_mps[max(here.lane_of(d_m, clamp=True), 0)])
        lanes = road.lanes
        if lanes is None:  # one cross-section: the same limits everywhere
            return goal
        b0 = ANTICIPATION_DECEL_MPS2
        reach = min(max(v_mps, 0.0) * LOOKAHEAD_S + v_mps * v_mps / (2.0 * b0), _MAX_LOOKAHEAD_M)
        i0, i1 = lanes.node(s_m), lanes.node(s_m + reach)
        if i1 <= i0:
            return goal
        found, least = _least_bound_ahead(i0, i1, float(lanes.ds_m), float(d_m), lanes.count, lanes.centers,
                                          lanes.widths, lanes.speeds, float(self.speed_factor),
                                          float(self.max_speed_mps), float(b), float(s_m))
        if not found:
            return goal
        return float(min(goal, least))


@njit(cache=True)
def _least_bound_ahead(i0, i1, ds, d, count, C, W, speeds, speed_factor, max_speed, b, s_m):
    """Over the lane nodes ``i0 < i <= i1`` (at ``s_i = i ds`` [m]): the least
    ``sqrt(wish_i^2 + 2 b max(s_i - s_m, 0))`` [m/s] with ``wish_i = min(limit * speed_factor,
    max_speed)`` of the lane holding ``d`` [m] there by the lane rule (clamped; ``count`` (n,),
    ``C``, ``W``, ``speeds`` (n, K) the lane table). Returns ``(found, least)``: found False when
    no node has a lane; least NaN when a term is NaN (as numpy's ``min``, ``minimum``, ``maximum``
    propagate it)."""
    n = count.shape[0]
    two_b = 2.0 * b
    found = False
    least = math.inf
    for i in range(i0 + 1, i1 + 1):
        s = float(i) * ds
        node = int(math.floor(s / ds + 0.5))
        node = min(max(node, 0), n - 1)
        j = _lane_rule(d, C[node], W[node], count[node], True)
        if j < 0:
            continue
        found = True
        w = speeds[i, j] * speed_factor
        if w != w or max_speed != max_speed:
            wish = math.nan
        elif max_speed < w:
            wish = max_speed
        else:
            wish = w
        gap = s - s_m
        if not (gap != gap or gap > 0.0):
            gap = 0.0
        bound = math.sqrt(wish * wish + two_b * gap)
        if least == least and (bound != bound or bound < least):
            least = bound
    return found, least


def warm_up_kernels(road: Road) -> None:
    """Compile (or load) the goal-speed rules' kernel for ``road``'s lane table, outside any
    deadline (no lane table: nothing to compile)."""
    lanes = road.lanes
    if lanes is not None:
        _least_bound_ahead(0, 0, float(lanes.ds_m), 0.0, lanes.count, lanes.centers, lanes.widths, lanes.speeds,
                           1.0, 1.0, 1.0, 0.0)


def goal_speed_rules(driver: Any, vehicle: VehicleSpeed) -> tuple[GoalSpeedRule | None, GoalSpeedRule | None]:
    """The per-replan goal-speed rules ``(leader, follower)`` of a vehicle taken over
    (:class:`GoalSpeedRule`): the ego's limit x its
    ``speedFactor`` capped by its ``maxSpeed``, the other car's the limit itself; None for a car
    whose ``goal_speed_mps`` the user gave (it stays fixed)."""
    leader = None if given_by_user(driver, "tactical.leader.goal_speed_mps") else \
        GoalSpeedRule(vehicle.speed_factor, min(vehicle.max_speed_mps, GOAL_SPEED_MAX_MPS))
    follower = None if given_by_user(driver, "tactical.follower.goal_speed_mps") else GoalSpeedRule(1.0, GOAL_SPEED_MAX_MPS)
    return leader, follower
