"""Longitudinal safe distances: the RSS closed form and the exact minimum gap of two braking cars.

Notation (one lane, SI units, decelerations positive). A *rear* car at speed ``v_r`` follows a
*front* car at speed ``v_f`` with bumper gap ``g`` (front's rear bumper minus rear's front bumper).

**RSS safe distance** (Shalev-Shwartz, Shammah, Shashua 2017, Definition 1): the rear car keeps
accelerating at up to ``a_acc`` for its response time ``rho`` and then brakes at least ``b_r``;
the front car brakes at most ``b_f``::

    d_min = [ v_r rho + a_acc rho^2 / 2 + (v_r + rho a_acc)^2 / (2 b_r) - v_f^2 / (2 b_f) ]_+

It compares the two stopping points, which is exact as a no-collision criterion when the rear
car brakes no harder than the front (``b_r <= b_f``): the gap then shrinks until both stand.

**Exact minimum gap** (:func:`min_gap`): each car follows a two-phase profile -- acceleration
``a1`` for ``t1`` seconds, then ``a2`` -- with its speed clamped at zero (no reversing). The gap
``g(t) = g0 + x_f(t) - x_r(t)`` is piecewise quadratic between the breakpoints (phase switches and
stops); its minimum over ``t >= 0`` is at a breakpoint or where the two speeds are equal inside a
piece, so it is found exactly from at most nine candidate times. This covers the cases the closed
form does not (the rear car braking harder than the front, a front car that keeps accelerating)
and is what the envelope uses; the tests show it equals the closed form where that one is exact,
and cross-check both against Intel's ``ad-rss`` library.

Kernels are ``@njit`` scalar functions (no allocation); :func:`rss_safe_distance` and
:func:`min_gap` are their validated public wrappers.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, nogil=True)
def _rss_distance(v_r, v_f, rho, a_acc, b_r, b_f):
    vr = v_r + rho * a_acc
    d = v_r * rho + 0.5 * a_acc * rho * rho + vr * vr / (2.0 * b_r) - v_f * v_f / (2.0 * b_f)
    return d if d > 0.0 else 0.0


@njit(cache=True, nogil=True)
def _state_at(t, v0, a1, t1, a2):
    """Position and speed at time ``t`` of the profile (a1 for t1 s, then a2), speed >= 0."""
    # phase 1
    tp = t if t < t1 else t1
    if a1 < 0.0 and v0 + a1 * tp < 0.0:
        ts = -v0 / a1  # stops inside phase 1 and stays stopped
        return v0 * ts + 0.5 * a1 * ts * ts, 0.0
    x = v0 * tp + 0.5 * a1 * tp * tp
    v = v0 + a1 * tp
    if t <= t1:
        return x, v
    tq = t - t1
    if a2 < 0.0 and v + a2 * tq < 0.0:
        ts = -v / a2
        return x + v * ts + 0.5 * a2 * ts * ts, 0.0
    return x + v * tq + 0.5 * a2 * tq * tq, v + a2 * tq


@njit(cache=True, nogil=True)
def _accel_at(t, v0, a1, t1, a2):
    """Acceleration on the open piece just after ``t`` (0 once stopped)."""
    _, v = _state_at(t, v0, a1, t1, a2)
    a = a1 if t < t1 else a2
    if v <= 0.0 and a <= 0.0:
        return 0.0
    return a


@njit(cache=True, nogil=True)
def _stop_time(v0, a1, t1, a2):
    """When the profile comes to rest (inf if it never does)."""
    if a1 < 0.0 and v0 + a1 * t1 <= 0.0:
        return -v0 / a1
    v1 = v0 + a1 * t1
    if v1 <= 0.0:
        return t1
    if a2 < 0.0:
        return t1 + v1 / (-a2)
    return math.inf


@njit(cache=True, nogil=True)
def _min_gap(g0, vr, ar1, tr1, ar2, vf, af1, tf1, af2):
    """Exact min over t >= 0 of g0 + x_f(t) - x_r(t) (see the module docstring); -inf if the rear
    car never stops while the front one does."""
    sr = _stop_time(vr, ar1, tr1, ar2)
    sf = _stop_time(vf, af1, tf1, af2)
    if sr == math.inf:
        return -math.inf  # a rear car that never stops is never provably safe
    # the five breakpoints in increasing order (a compare-exchange network: no allocation)
    b0, b1, b2, b3, b4 = 0.0, tr1, sr, tf1, sf
    b0, b1 = min(b0, b1), max(b0, b1)
    b3, b4 = min(b3, b4), max(b3, b4)
    b2, b4 = min(b2, b4), max(b2, b4)
    b2, b3 = min(b2, b3), max(b2, b3)
    b1, b4 = min(b1, b4), max(b1, b4)
    b0, b3 = min(b0, b3), max(b0, b3)
    b0, b2 = min(b0, b2), max(b0, b2)
    b1, b3 = min(b1, b3), max(b1, b3)
    b1, b2 = min(b1, b2), max(b1, b2)
    bp = (b0, b1, b2, b3, b4)
    t_end = sr  # after the rear car stops the gap can only grow
    best = g0
    prev = 0.0
    for i in range(5):
        t = bp[i]
        if t > t_end:
            t = t_end
        if t < prev:
            continue
        if t > prev:
            # inside the piece (prev, t) both accelerations are constant: the gap has its vertex
            # where the speeds are equal
            _, v_r = _state_at(prev, vr, ar1, tr1, ar2)
            _, v_f = _state_at(prev, vf, af1, tf1, af2)
            da = _accel_at(prev, vr, ar1, tr1, ar2) - _accel_at(prev, vf, af1, tf1, af2)
            if da != 0.0:
                tv = prev + (v_f - v_r) / da
                if prev < tv < t:
                    xr2, _ = _state_at(tv, vr, ar1, tr1, ar2)
                    xf2, _ = _state_at(tv, vf, af1, tf1, af2)
                    g = g0 + xf2 - xr2
                    if g < best:
                        best = g
        xr, _ = _state_at(t, vr, ar1, tr1, ar2)
        xf, _ = _state_at(t, vf, af1, tf1, af2)
        g = g0 + xf - xr
        if g < best:
            best = g
        prev = t
        if t >= t_end:
            break
    return best


def rss_safe_distance(v_rear_mps: float, v_front_mps: float, response_time_s: float, rear_accel_mps2: float,
                      rear_min_decel_mps2: float, front_max_decel_mps2: float) -> float:
    """RSS minimum safe longitudinal distance [m] (closed form; see the module docstring).

    Speeds [m/s] >= 0, ``response_time_s`` >= 0, ``rear_accel_mps2`` the rear car's acceleration
    during the response (may be negative), decelerations [m/s^2] > 0 (magnitudes).
    """
    for name, val in (("v_rear_mps", v_rear_mps), ("v_front_mps", v_front_mps), ("response_time_s", response_time_s)):
        if not (math.isfinite(val) and val >= 0.0):
            raise ValueError(f"{name}: expected a finite value >= 0, got {val!r}")
    for name, val in (("rear_min_decel_mps2", rear_min_decel_mps2), ("front_max_decel_mps2", front_max_decel_mps2)):
        if not (math.isfinite(val) and val > 0.0):
            raise ValueError(f"{name}: expected a finite value > 0, got {val!r}")
    if not math.isfinite(rear_accel_mps2):
        raise ValueError(f"rear_accel_mps2: expected a finite value, got {rear_accel_mps2!r}")
    return float(_rss_distance(float(v_rear_mps), float(v_front_mps), float(response_time_s), float(rear_accel_mps2),
                               float(rear_min_decel_mps2), float(front_max_decel_mps2)))


def min_gap(gap_m: float, v_rear_mps: float, rear_profile: tuple[float, float, float],
            v_front_mps: float, front_profile: tuple[float, float, float]) -> float:
    """Exact minimum bumper gap [m] over all future time of two cars in one lane.

    Each profile is ``(a1_mps2, t1_s, a2_mps2)``: acceleration ``a1`` for ``t1`` seconds, then
    ``a2`` until the car stops (speeds never go negative). E.g. an RSS rear car is
    ``(a_acc, rho, -b_r)`` and a front car braking at once ``(-b_f, 0, -b_f)``. Negative results
    mean the cars would collide (the depth of the overlap); ``-inf`` when the rear car never stops
    while closing.
    """
    vals = (gap_m, v_rear_mps, v_front_mps, *rear_profile, *front_profile)
    if not all(math.isfinite(x) for x in vals):
        raise ValueError(f"min_gap: every argument must be finite, got {vals}")
    if v_rear_mps < 0 or v_front_mps < 0 or rear_profile[1] < 0 or front_profile[1] < 0:
        raise ValueError("min_gap: speeds and phase durations must be >= 0")
    ar1, tr1, ar2 = (float(x) for x in rear_profile)
    af1, tf1, af2 = (float(x) for x in front_profile)
    return float(_min_gap(float(gap_m), float(v_rear_mps), ar1, tr1, ar2, float(v_front_mps), af1, tf1, af2))
