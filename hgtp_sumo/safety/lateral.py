"""Lateral safe distance and the lateral restriction of RSS's proper response.

Notation (SI units, decelerations positive). Two cars side by side (in adjacent lanes, or one
cutting in), ``u`` the lateral velocity of a car *toward the other* (negative: moving away).

**RSS lateral safe distance** (Shalev-Shwartz, Shammah, Shashua 2017, Definition 4; ad-rss-lib's
``calculateSafeLateralDistance``): each car keeps moving toward the other with up to
``a_acc`` of lateral acceleration for its response time ``rho`` and then brakes laterally at
least ``b`` until its lateral velocity is zero; the distance each covers toward the other is::

    D(u, rho, a_acc, b) = u rho + a_acc rho^2 / 2 + [u_rho]_+^2 / (2 b),  u_rho = u + rho a_acc

(a car still moving away after its response time is counted as stopping there, as ad-rss-lib
does: the distance it would open while braking that motion is not relied on)

and the lateral distance between the two footprints is safe iff it is at least::

    d_lat_min = mu + [ D(u_1, rho_1, a_1, b_1) + D(u_2, rho_2, a_2, b_2) ]_+

with ``mu`` the lateral fluctuation margin (a car's lateral position wanders by that much while
it drives straight).

**Dangerous situation** (RSS Definition 6): a lateral distance *and* a longitudinal distance that
are both unsafe. Then no command may reduce the lateral distance: the ego's lateral velocity
toward the other car after one step ``dt`` is bounded by (:func:`_toward_bound`)::

    u_1 <= max(u_0 - b dt, 0)

(ad-rss-lib's lateral ``BrakeMin`` response: a car moving toward the other brakes laterally at
least ``b``; once its lateral velocity toward the other is zero, it holds it or moves away). The
envelope applies the bound as a restriction on the command's heading, beside its longitudinal
response (:mod:`hgtp_sumo.safety.envelope`).

Kernels are ``@njit`` scalar functions; :func:`rss_lateral_safe_distance` is their validated
public wrapper.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, nogil=True)
def _lateral_offset(u, rho, a_acc, b):
    """Distance [m] a car moving toward the other at ``u`` covers toward it: ``a_acc`` for ``rho``
    s, then lateral braking at ``b`` to a lateral standstill (negative when it moves away; a car
    moving away after ``rho`` is counted as stopping there)."""
    u_rho = u + rho * a_acc
    d = u * rho + 0.5 * a_acc * rho * rho
    if u_rho > 0.0:
        d += u_rho * u_rho / (2.0 * b)
    return d


@njit(cache=True, nogil=True)
def _lateral_safe_distance(u_1, rho_1, a_1, b_1, u_2, rho_2, a_2, b_2, mu):
    """RSS lateral safe distance [m] of two cars moving toward each other at ``u_1``, ``u_2``."""
    d = _lateral_offset(u_1, rho_1, a_1, b_1) + _lateral_offset(u_2, rho_2, a_2, b_2)
    return mu + (d if d > 0.0 else 0.0)


@njit(cache=True, nogil=True)
def _toward_bound(u_0, b, dt):
    """Largest lateral velocity [m/s] toward a car the ego may have after a step of ``dt`` s in a
    dangerous situation, from ``u_0`` now: lateral braking at ``b`` while it moves toward it,
    zero once it does not (moving away is always allowed)."""
    u = u_0 - b * dt
    return u if u > 0.0 else 0.0


def rss_lateral_safe_distance(u_1_mps: float, u_2_mps: float, response_time_1_s: float, response_time_2_s: float,
                              accel_max_mps2: float, brake_min_1_mps2: float, brake_min_2_mps2: float,
                              fluctuation_margin_m: float) -> float:
    """RSS minimum safe lateral distance [m] between two footprints (see the module docstring).

    ``u_1_mps``, ``u_2_mps``: each car's lateral velocity *toward the other* (negative: away);
    response times [s] >= 0; ``accel_max_mps2`` >= 0 the lateral acceleration toward the other
    during the response (both cars); lateral decelerations [m/s^2] > 0; margin [m] >= 0.
    """
    for name, val in (("u_1_mps", u_1_mps), ("u_2_mps", u_2_mps)):
        if not math.isfinite(val):
            raise ValueError(f"{name}: expected a finite value, got {val!r}")
    for name, val in (("response_time_1_s", response_time_1_s), ("response_time_2_s", response_time_2_s),
                      ("accel_max_mps2", accel_max_mps2), ("fluctuation_margin_m", fluctuation_margin_m)):
        if not (math.isfinite(val) and val >= 0.0):
            raise ValueError(f"{name}: expected a finite value >= 0, got {val!r}")
    for name, val in (("brake_min_1_mps2", brake_min_1_mps2), ("brake_min_2_mps2", brake_min_2_mps2)):
        if not (math.isfinite(val) and val > 0.0):
            raise ValueError(f"{name}: expected a finite value > 0, got {val!r}")
    return float(_lateral_safe_distance(float(u_1_mps), float(response_time_1_s), float(accel_max_mps2),
                                        float(brake_min_1_mps2), float(u_2_mps), float(response_time_2_s),
                                        float(accel_max_mps2), float(brake_min_2_mps2), float(fluctuation_margin_m)))
