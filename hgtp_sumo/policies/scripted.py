"""Scripted, externally driven driver: a speed and lane schedule tracked smoothly.

Speed: the target speed ``v*(t)`` (``speed_mps``, then each profile point's from its ``t_s`` on) is
tracked with bounded acceleration,

    v(t + dt) = v(t) + clip(v*(t) - v(t), -a_max dt, +a_max dt).

Lateral motion: whenever the target lane changes (at the start if ``lane`` differs from the
start position, or at a profile point), a quintic ``d(tau) = sum_i c_i tau^i`` over the lane change
duration ``T`` joins the current lateral state ``(d0, d0', d0'')`` to the new lane centre at rest
``(d1, 0, 0)``:

    c0 = d0,  c1 = d0',  c2 = d0''/2,
    h = d1 - d0 - d0' T - d0'' T^2/2,   e = -d0' - d0'' T,   f = -d0'',
    c3 = (10 h - 4 e T + f T^2/2) / T^3,
    c4 = (-15 h + 7 e T - f T^2) / T^4,
    c5 = (6 h - 3 e T + f T^2/2) / T^5

(from rest, D = d1 - d0: c3 = 10 D/T^3, c4 = -15 D/T^4, c5 = 6 D/T^5; peak |d'| = 1.875 |D|/T,
peak |d''| = 5.77 |D|/T^2).

After ``T`` the vehicle holds ``d1`` exactly. The speed ``v`` is the vehicle's speed along its
path: ``s' = sqrt(v^2 - d'^2)``, heading ``psi = atan2(d', s')``; ``s`` advances by the trapezoid
rule of ``s'``.

Other cars (every vehicle but the ego; ``avoid``, :mod:`hgtp_sumo.policies.avoid`): the speed step
is capped by IDM's interaction term toward the car ahead in its lane (and in the target lane
during a lane change), and a lane change whose target lane is occupied beside it is postponed
until the gap opens (then it starts from the state at that time). With only the ego around the
script is followed exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..config.drivers import AvoidConfig, ScriptedDriver
from ..config.scenario import Scenario, VehicleConfig
from ..road import Road
from ..types import Command, Observation
from .avoid import accel_cap, lane_blocked

# Shared empty predictions; Command's fields are passed positionally on the per-step path
# (about 1 us cheaper per command than keywords + default_factory).
_NONE = MappingProxyType({})


@dataclass(frozen=True, slots=True)
class _Lateral:
    """d(t) = c0 + c1 tau + ... + c5 tau^5 for tau = t - t0 in [0, T]; d1 afterwards."""

    t0: float
    duration: float
    c: tuple[float, float, float, float, float, float]
    d1: float

    def at(self, t: float) -> tuple[float, float, float]:
        """``(d, d', d'')`` at time ``t`` [m, m/s, m/s^2]."""
        tau = t - self.t0
        if tau >= self.duration:
            return self.d1, 0.0, 0.0
        tau = max(tau, 0.0)
        c0, c1, c2, c3, c4, c5 = self.c
        d = c0 + tau * (c1 + tau * (c2 + tau * (c3 + tau * (c4 + tau * c5))))
        v = c1 + tau * (2 * c2 + tau * (3 * c3 + tau * (4 * c4 + tau * 5 * c5)))
        a = 2 * c2 + tau * (6 * c3 + tau * (12 * c4 + tau * 20 * c5))
        return d, v, a


def _quintic(t0: float, duration: float, d0: float, v0: float, a0: float, d1: float) -> _Lateral:
    """Quintic from ``(d0, v0, a0)`` at ``t0`` to ``(d1, 0, 0)`` at ``t0 + duration``."""
    T = duration
    h = d1 - d0 - v0 * T - 0.5 * a0 * T * T
    # Closed form of [T^3 T^4 T^5; 3T^2 4T^3 5T^4; 6T 12T^2 20T^3] [c3 c4 c5] = [h, e, f].
    dv = -v0 - a0 * T
    da = -a0
    c3 = (10 * h - 4 * dv * T + 0.5 * da * T * T) / T**3
    c4 = (-15 * h + 7 * dv * T - da * T * T) / T**4
    c5 = (6 * h - 3 * dv * T + 0.5 * da * T * T) / T**5
    return _Lateral(t0, T, (d0, v0, 0.5 * a0, c3, c4, c5), d1)


class ScriptedPolicy:
    """Externally driven scripted vehicle; see the module docstring for the equations.

    ``schedule`` is a tuple of ``(t_s, speed_mps, lane | None)`` in increasing time; entry 0 at
    ``t_s = 0`` is the constant-speed/lane part of the config.
    """

    driven_by_sumo = False

    def __init__(
        self, vehicle_id: str, *, start_d_m: float, start_speed_mps: float, start_heading_rad: float,
        schedule: tuple[tuple[float, float, int | None], ...], max_accel_mps2: float, lane_change_duration_s: float,
        start_s_m: float = 0.0,
        avoid: AvoidConfig | None = None,
    ):
        self.vehicle_id = vehicle_id
        self.start_s_m = float(start_s_m)
        self.start_d_m = float(start_d_m)
        self.start_speed_mps = float(start_speed_mps)
        self.start_heading_rad = float(start_heading_rad)
        self.schedule = tuple(schedule)
        self.max_accel_mps2 = float(max_accel_mps2)
        self.lane_change_duration_s = float(lane_change_duration_s)
        self.avoid = avoid or AvoidConfig(enabled=False)
        self._road: Road | None = None
        self._dt = 0.0

    @classmethod
    def from_config(cls, vehicle: VehicleConfig, scenario: Scenario) -> "ScriptedPolicy":
        drv = vehicle.driver
        if not isinstance(drv, ScriptedDriver):
            raise TypeError(f"vehicle '{vehicle.id}': expected a scripted driver, got {type(drv).__name__}")
        v0 = vehicle.start.speed_mps
        schedule = [(0.0, drv.speed_mps if drv.speed_mps is not None else v0, drv.lane)]
        for p in drv.profile:
            if p.t_s == 0.0:  # a profile point at 0 replaces the constant part
                schedule[0] = (0.0, p.speed_mps, p.lane if p.lane is not None else drv.lane)
            else:
                schedule.append((p.t_s, p.speed_mps, p.lane))
        return cls(
            vehicle.id, start_d_m=scenario.start_d(vehicle), start_speed_mps=v0,
            start_heading_rad=scenario.start_heading(vehicle), schedule=tuple(schedule),
            max_accel_mps2=drv.max_accel_mps2, lane_change_duration_s=drv.lane_change_duration_s,
            start_s_m=scenario.start_s(vehicle), avoid=drv.avoid,
        )

    def reset(self, road: Road, dt_s: float, seed: int) -> None:
        self._road = road
        self._dt = float(dt_s)
        self._v = self.start_speed_mps
        self._next = 0  # index of the next schedule entry to apply
        self._target_v = self.start_speed_mps
        lane = road.lane_of(self.start_d_m, self.start_s_m)
        self._lane = lane
        self._pending: int | None = None  # a lane change postponed for another car beside
        self._half_lane = 0.5 * float(np.mean(road.lane_widths_m))
        d0 = self.start_d_m
        vd0 = self.start_speed_mps * math.sin(self.start_heading_rad)
        # Hold the start position (``lane`` None keeps it even off-centre); a schedule entry
        # naming a lane starts a manoeuvre in _apply_schedule. An initial heading is brought
        # back to 0 by a quintic that keeps d0 at rest at its end.
        self._lat = _quintic(0.0, self.lane_change_duration_s, d0, vd0, 0.0, d0) if vd0 != 0.0 else _Lateral(0.0, 0.0, (d0, 0, 0, 0, 0, 0), d0)

    def _apply_schedule(self, t: float, obs: Observation) -> None:
        """Start the schedule entries due at ``t``; a lane index names a lane among those present
        at the car's ``s`` (the leftmost when fewer are present there)."""
        while self._next < len(self.schedule) and self.schedule[self._next][0] <= t + 1e-9:
            _, v, lane = self.schedule[self._next]
            self._next += 1
            self._target_v = v
            if lane is None:
                continue
            if lane != self._lane or self._lat.d1 != self._lane_centre(lane, obs):
                self._pending = None
                self._start_lane_change(t, lane, obs)

    def _lane_centre(self, lane: int, obs: Observation) -> float:
        """Centre [m] of lane index ``lane`` among the lanes at the car's ``s`` (the leftmost when
        fewer are present there)."""
        road = self._road
        centres = road.lane_centers_m if road.is_straight else road.lanes_at(obs.vehicles[self.vehicle_id].s_m).centers_m
        return centres[min(lane, len(centres) - 1)]

    def _start_lane_change(self, t: float, lane: int, obs: Observation) -> None:
        """Start the quintic to ``lane`` now, or postpone it while another car is beside there."""
        target = self._lane_centre(lane, obs)
        if (self.avoid.enabled and len(obs.vehicles) > 2
                and lane_blocked(obs, self.vehicle_id, target, self._half_lane, self.avoid) is not None):
            self._pending = lane
            return
        self._pending = None
        self._lane = lane
        d, vd, ad = self._lat.at(t)
        self._lat = _quintic(t, self.lane_change_duration_s, d, vd, ad, target)

    def executed(self, cmd: Command) -> None:
        """Hook of the safety envelope: ``cmd`` replaced this driver's last command; the speed
        profile continues from the executed speed (the lateral script goes on unchanged)."""
        self._v = float(cmd.speed_mps)

    def act(self, obs: Observation) -> Command:
        """Target pose and speed at ``obs.time_s + dt``."""
        if self._road is None:
            raise RuntimeError("reset() must be called before act()")
        t, dt = obs.time_s, self._dt
        if self._next < len(self.schedule) and self.schedule[self._next][0] <= t + 1e-9:
            self._apply_schedule(t, obs)
        elif self._pending is not None:
            self._start_lane_change(t, self._pending, obs)
        s = obs.vehicles[self.vehicle_id].s_m
        v = self._v
        dv = self._target_v - v
        if dv != 0.0:
            step = self.max_accel_mps2 * dt
            v1 = v + min(max(dv, -step), step)
        else:
            v1 = v
        lat = self._lat
        if self.avoid.enabled and len(obs.vehicles) > 2:
            me = obs.vehicles[self.vehicle_id]
            cap = accel_cap(obs, self.vehicle_id, me.d_m, self._half_lane, self.avoid)
            if t < lat.t0 + lat.duration:
                cap = min(cap, accel_cap(obs, self.vehicle_id, lat.d1, self._half_lane, self.avoid))
            if v + cap * dt < v1:
                v1 = max(v + cap * dt, 0.0)
        self._v = v1
        if t >= lat.t0 + lat.duration:  # laterally at rest: straight ahead (the common case)
            return Command(s + 0.5 * dt * (v + v1), lat.d1, 0.0, v1, (v1 - v) / dt, math.nan, None, _NONE, None)
        _, vd0, _ = lat.at(t)
        d1, vd1, _ = lat.at(t + dt)
        sd0 = math.sqrt(max(v * v - vd0 * vd0, 0.0))
        sd1 = math.sqrt(max(v1 * v1 - vd1 * vd1, 0.0))
        return Command(
            s + 0.5 * dt * (sd0 + sd1), d1, math.atan2(vd1, sd1), math.hypot(sd1, vd1),
            (v1 - v) / dt, math.nan, None, _NONE, None,
        )
