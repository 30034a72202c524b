"""Validation of driver commands before they reach SUMO.

SUMO accepts garbage silently (docs/sumo.md, 'Garbage accepted silently'): ``moveToXY`` with NaN parks the vehicle at
(-2^30, -2^30), a pose far off the road is accepted, ``setSpeed(nan | inf | negative)`` is ignored.
So every command is checked here first: a :class:`~hgtp_sumo.types.Command` targets the state at
t + dt, and is accepted only if

    all of s, d, heading, speed are finite,
    0 <= speed <= max_speed_mps,
    s_lo <= s <= road length,                edge_lo - lateral_margin <= d <= edge_hi + lateral_margin,
    |heading| <= max_heading_rad,
    |(s, d) - (s0, d0)| <= max_speed_mps * dt + step_slack_m,   s - s0 >= -backward_tol_m,
    |speed - speed0| <= max_accel_mps2 * dt + speed_slack_mps

where ``(s0, d0, speed0)`` is the vehicle's observed state at t and ``s_lo`` is 0, or minus half
the vehicle's length for a car SUMO departed with its front bumper at its route's start (its
centre is then behind the route's first edge: ``departPos="free"``, ``"base"`` and others). The bounds catch broken or
diverged drivers, not uncomfortable driving (metrics judge that); they are deliberately generous.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..road import Road
from ..types import Command


class InvalidCommandError(ValueError):
    """A driver returned a command that must not be sent to SUMO; the message says why."""

    def __init__(self, vehicle_id: str, time_s: float, why: str):
        self.vehicle_id = vehicle_id
        self.time_s = time_s
        self.why = why
        super().__init__(f"invalid command for vehicle '{vehicle_id}' at t={time_s:.2f} s: {why}")


@dataclass(frozen=True, slots=True)
class CommandLimits:
    """Plausibility bounds of one command (SI units). Defaults are far beyond sane driving."""

    max_speed_mps: float = 80.0
    max_heading_rad: float = 1.0
    lateral_margin_m: float = 1.0
    step_slack_m: float = 1.0
    backward_tol_m: float = 0.5
    max_accel_mps2: float = 30.0
    speed_slack_mps: float = 0.5


DEFAULT_LIMITS = CommandLimits()


class CommandChecker:
    """:func:`command_problem` with the road and step bounds precomputed (the per-step path)."""

    __slots__ = ("road", "dt_s", "limits", "_s_lo", "_s_hi", "_d_lo", "_d_hi", "_psi", "_v", "_back", "_reach2", "_dv")

    def __init__(self, road: Road, dt_s: float, limits: CommandLimits = DEFAULT_LIMITS, approach=None,
                 s_lo_m: float = 0.0):
        """``approach``: the lanes of a vehicle's approach in the road frame (a
        :class:`~hgtp_sumo.road.lanes.LaneTable`, e.g. an on-ramp), which widen its lateral bounds;
        ``s_lo_m``: the lowest centre ``s`` accepted [m] (module docstring)."""
        if not (math.isfinite(s_lo_m) and s_lo_m <= 0.0):
            raise ValueError(f"s_lo_m: expected a finite number <= 0, got {s_lo_m!r}")
        self.road, self.dt_s, self.limits = road, float(dt_s), limits
        self._s_lo = float(s_lo_m)
        self._s_hi = road.length_m
        self._d_lo, self._d_hi = lateral_bounds(road, limits, approach)
        self._psi = limits.max_heading_rad
        self._v = limits.max_speed_mps
        self._back = -limits.backward_tol_m
        self._reach2 = (limits.max_speed_mps * dt_s + limits.step_slack_m) ** 2
        self._dv = limits.max_accel_mps2 * dt_s + limits.speed_slack_mps

    def problem(self, cmd: Command, s0_m: float, d0_m: float, speed0_mps: float) -> str | None:
        """Why ``cmd`` is not acceptable from ``(s0, d0, speed0)``, or None (see module docstring)."""
        s, d, psi, v = cmd.s_m, cmd.d_m, cmd.heading_rad, cmd.speed_mps
        try:
            # One test for the common case: a NaN or inf anywhere makes the sum non-finite.
            fast = math.isfinite(s + d + psi + v)
        except TypeError:
            fast = False
        if fast:
            ds, dd = s - s0_m, d - d0_m
            dv = v - speed0_mps
            if (0.0 <= v <= self._v and self._s_lo <= s <= self._s_hi and self._d_lo <= d <= self._d_hi
                    and -self._psi <= psi <= self._psi and ds >= self._back
                    and ds * ds + dd * dd <= self._reach2 and -self._dv <= dv <= self._dv):
                return None
        return _explain(cmd, s0_m, d0_m, speed0_mps, self.road, self.dt_s, self.limits, (self._d_lo, self._d_hi),
                        self._s_lo)


def lateral_bounds(road: Road, limits: CommandLimits, approach=None) -> tuple[float, float]:
    """``(lo, hi)`` [m]: the route-wide road edges (and those of ``approach``) with the margin."""
    lo, hi = road.edge_lo_m, road.edge_hi_m
    if approach is not None:
        a_lo, a_hi = approach.edges_lo_hi()
        ok = approach.count > 0
        if ok.any():
            lo, hi = min(lo, float(a_lo[ok].min())), max(hi, float(a_hi[ok].max()))
    return lo - limits.lateral_margin_m, hi + limits.lateral_margin_m


def command_problem(
    cmd: Command, s0_m: float, d0_m: float, speed0_mps: float, road: Road, dt_s: float,
    limits: CommandLimits = DEFAULT_LIMITS,
) -> str | None:
    """Why ``cmd`` (the target state at t + dt) is not acceptable from the observed state
    ``(s0, d0, speed0)`` at t, or None when it is. Scalars in SI units; see the module docstring."""
    return CommandChecker(road, dt_s, limits).problem(cmd, s0_m, d0_m, speed0_mps)


def _explain(
    cmd: Command, s0_m: float, d0_m: float, speed0_mps: float, road: Road, dt_s: float, limits: CommandLimits,
    bounds: tuple[float, float] | None = None, s_lo_m: float = 0.0,
) -> str | None:
    s, d, psi, v = cmd.s_m, cmd.d_m, cmd.heading_rad, cmd.speed_mps
    for name, val in (("s_m", s), ("d_m", d), ("heading_rad", psi), ("speed_mps", v)):
        if isinstance(val, bool) or not isinstance(val, (float, int)) or not math.isfinite(val):
            return f"{name}={val!r} is not a finite number"
    if not 0.0 <= v <= limits.max_speed_mps:
        return f"speed_mps={v:.6g} outside [0, {limits.max_speed_mps:g}]"
    if not s_lo_m <= s <= road.length_m:
        return f"s_m={s:.6g} off the road ({s_lo_m:.6g}..{road.length_m:.6g} m)"
    lo, hi = bounds if bounds is not None else lateral_bounds(road, limits)
    if not lo <= d <= hi:
        return f"d_m={d:.6g} off the road ([{lo:.3g}, {hi:.3g}] m incl. margin)"
    if abs(psi) > limits.max_heading_rad:
        return f"|heading_rad|={abs(psi):.6g} > {limits.max_heading_rad:g}"
    ds, dd = s - s0_m, d - d0_m
    if ds < -limits.backward_tol_m:
        return f"moves backward by {-ds:.6g} m in one step"
    reach = limits.max_speed_mps * dt_s + limits.step_slack_m
    if math.hypot(ds, dd) > reach:
        return f"jumps {math.hypot(ds, dd):.6g} m in one step (max {reach:.6g} m)"
    dv = limits.max_accel_mps2 * dt_s + limits.speed_slack_mps
    if abs(v - speed0_mps) > dv:
        return f"speed jumps by {v - speed0_mps:+.6g} m/s in one step (max {dv:.6g} m/s)"
    return None


#: SUMO reports an externally moved car exactly where it was commanded (``moveToXY`` keepRoute 2 +
#: ``setSpeed``, sim/session.py); beyond these it did not honour the command (e.g. it froze a car
#: at a lane's dead end, 38.8 -> 0 m/s in one step), and a log must not carry that as driving.
HONOUR_POS_M = 0.5
HONOUR_SPEED_MPS = 0.5


def not_honoured(vehicle_id: str, t_s: float, s_m: float, d_m: float, speed_mps: float, cmd: Command) -> str | None:
    """Why the observed state ``(s, d, speed)`` [m, m, m/s] at ``t_s`` is not the one ``cmd`` asked
    for at the previous step (|ds| + |dd| > :data:`HONOUR_POS_M` or |dv| > :data:`HONOUR_SPEED_MPS`),
    or None when SUMO honoured it."""
    if abs(s_m - cmd.s_m) + abs(d_m - cmd.d_m) <= HONOUR_POS_M and abs(speed_mps - cmd.speed_mps) <= HONOUR_SPEED_MPS:
        return None
    return (f"SUMO did not put '{vehicle_id}' where it was commanded at t={t_s:.2f} s: s {s_m - cmd.s_m:+.2f} m, "
            f"d {d_m - cmd.d_m:+.2f} m, speed {speed_mps - cmd.speed_mps:+.2f} m/s off "
            f"(speed {cmd.speed_mps:.1f} -> {speed_mps:.1f} m/s)")
