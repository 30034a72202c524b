"""A vehicle's heading on a curved road frame is measured from the chord to its front's point of
the lane (hgtp_sumo.sim.body_pose): on an arc, heading 0 puts the front bumper on the lane line at
the centre's offset, where the tangent at the centre puts it about kappa (L/2)^2 / 2 outside."""

from __future__ import annotations

import math

import numpy as np

from hgtp_sumo.road.frame import ReferenceLine
from hgtp_sumo.sim.body_pose import chord_heading_rad


def _line(kappa: float, length_m: float = 60.0, ds_m: float = 0.1) -> ReferenceLine:
    """Straight for 40 m along +x, then an arc of curvature ``kappa`` turning left."""
    s = np.arange(0.0, length_m + ds_m / 2, ds_m)
    s0 = 40.0
    th = np.where(s < s0, 0.0, (s - s0) * kappa)
    if kappa == 0.0:
        x, y = s.copy(), np.zeros_like(s)
    else:
        r = 1.0 / kappa
        x = np.where(s < s0, s, s0 + r * np.sin(th))
        y = np.where(s < s0, 0.0, r * (1.0 - np.cos(th)))
    return ReferenceLine(ds_m, x, y, th, np.where(s < s0, 0.0, kappa))


def _front(line: ReferenceLine, s: float, d: float, psi: float, half: float) -> tuple[float, float]:
    xc, yc, chi = chord_heading_rad(line, s, d, half)
    return xc + half * math.cos(chi + psi), yc + half * math.sin(chi + psi)


def test_a_truck_in_a_tight_corner_has_its_front_on_the_lane_line():
    kappa, half = 1.0 / 6.4, 6.0  # a 12 m truck in a junction corner of 6.4 m radius
    line = _line(kappa)
    for d in (0.0, 1.6, -1.6):
        s = 48.0  # the centre and the front on the arc (less than half a turn of it)
        fx, fy = _front(line, s, d, 0.0, half)
        sf, df, _ = line.frame1(fx, fy, s + half)
        assert abs(df - d) < 0.02, (d, df)
        # measured from the tangent at the centre, the front would be ~kappa half^2 / 2 outside
        xc, yc, th = line.xy1(s, d)
        sf2, df2, _ = line.frame1(xc + half * math.cos(th), yc + half * math.sin(th), s + half)
        assert df2 < d - 1.5, (d, df2)
    # entering the corner: centre on the straight, front on the arc
    fx, fy = _front(line, 37.0, 0.0, 0.0, half)
    assert abs(line.frame1(fx, fy, 43.0)[1]) < 0.02


def test_the_chord_is_the_tangent_on_a_straight_and_the_map_inverts_exactly():
    line = _line(0.0)
    x, y, chi = chord_heading_rad(line, 50.0, 1.2, 2.5)
    assert abs(chi) < 1e-12 and math.isclose(x, 50.0) and math.isclose(y, 1.2)
    # on the curve: front and heading back to (s, d, psi), as EgoLink's observation does
    line = _line(0.184, 55.0)
    half = 2.5
    for s, d, psi in ((38.0, 0.3, 0.05), (45.0, -1.0, -0.1), (48.0, 0.0, 0.0)):
        fx, fy = _front(line, s, d, psi, half)
        xc, yc, chi = chord_heading_rad(line, s, d, half)
        phi = chi + psi
        s2, d2, _ = line.frame1(fx - half * math.cos(phi), fy - half * math.sin(phi), s)
        psi2 = phi - chord_heading_rad(line, s2, d2, half)[2]
        assert abs(s2 - s) < 1e-6 and abs(d2 - d) < 1e-6 and abs(psi2 - psi) < 1e-6


def test_on_a_gentle_curve_the_heading_is_the_tangents():
    # the paper's curves (0.0036 1/m): exactly the tangent, as the scenario session measures it
    line = _line(0.0036)
    x, y, chi = chord_heading_rad(line, 50.0, 1.0, 6.0)
    assert (x, y, chi) == line.xy1(50.0, 1.0)
