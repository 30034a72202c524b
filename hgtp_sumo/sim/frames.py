"""Conversion between SUMO's vehicle frame and the road frame.

SUMO reports a vehicle by its *front bumper* position ``(x, y)`` [m] and a *navigational* angle
``a`` [deg], clockwise from north (+y), so that driving toward +x is ``a = 90``. The road frame
(docs/design.md, 'Road frame') uses the centre of the bounding box ``(s, d)`` and a heading ``psi`` [rad] measured
counter-clockwise from the road direction. With the road heading ``theta`` (CCW from +x) and the
vehicle length ``L``:

    phi = radians(90 - a)                      (world heading, CCW from +x)
    psi = wrap(phi - theta)
    (x_c, y_c) = (x, y) - L/2 * (cos phi, sin phi)      (front bumper -> centre)
    (s, d) = road.to_road(x_c, y_c)

and the inverse for commands. ``wrap`` maps to (-pi, pi]. Pure Python (no SUMO), so it can be
tested and reused without libsumo.
"""

from __future__ import annotations

import math

from ..road import Road

_TWO_PI = 2.0 * math.pi


def wrap_angle(a_rad: float) -> float:
    """Angle wrapped to (-pi, pi] [rad]."""
    if -math.pi < a_rad <= math.pi:
        return a_rad
    a = math.fmod(a_rad + math.pi, _TWO_PI)
    if a <= 0.0:
        a += _TWO_PI
    return a - math.pi


def sumo_to_road(road: Road, x_m: float, y_m: float, angle_deg: float, length_m: float) -> tuple[float, float, float]:
    """SUMO front bumper ``(x, y)`` [m] and navigational angle [deg] -> road-frame centre
    ``(s, d)`` [m] and heading [rad] of a vehicle of length ``length_m``."""
    phi = math.radians(90.0 - angle_deg)
    half = 0.5 * length_m
    xc = x_m - half * math.cos(phi)
    yc = y_m - half * math.sin(phi)
    s, d = road.to_road(xc, yc)
    return s, d, wrap_angle(phi - road.heading_rad)


def road_to_sumo(road: Road, s_m: float, d_m: float, heading_rad: float, length_m: float) -> tuple[float, float, float]:
    """Road-frame centre ``(s, d)`` [m] and heading [rad] -> SUMO front bumper ``(x, y)`` [m] and
    navigational angle [deg] in [0, 360)."""
    phi = road.heading_rad + heading_rad
    xc, yc = road.to_world(s_m, d_m)
    half = 0.5 * length_m
    angle = math.fmod(90.0 - math.degrees(phi), 360.0)
    if angle < 0.0:
        angle += 360.0
    return xc + half * math.cos(phi), yc + half * math.sin(phi), angle
