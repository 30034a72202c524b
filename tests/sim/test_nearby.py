"""The frame kernel of the cars near a taken-over ego (sim/nearby.py) gives, car by car, the same
floats and the same on-road verdict as the scalar path: front bumper -> centre, the road frame
(``ReferenceLine.frame1`` or the straight frame), then ``Road.lanes_at`` for the paved edges."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgtp_sumo.road import load_road
from hgtp_sumo.shipped import NETS
from hgtp_sumo.sim.nearby import NO_LANES, OFF_EDGES, OFF_ENDS, ON_ROAD, FrontsToFrame

_MARGIN_M = 1.0


def _per_car(road, x, y, angle, half, hint):
    """The scalar path, one car: ``(s, d, psi, code)``."""
    phi = math.radians(90.0 - angle)
    xc, yc = x - half * math.cos(phi), y - half * math.sin(phi)
    if road.line is not None:
        s, d, th = road.line.frame1(xc, yc, hint)
        psi = phi - th
    else:
        (ox, oy), (tx, ty) = road.origin_xy, road.direction_xy
        dx, dy = xc - ox, yc - oy
        s, d = dx * tx + dy * ty, -dx * ty + dy * tx
        psi = phi - road.heading_rad
    if not 0.0 <= s <= road.length_m:
        return s, d, psi, OFF_ENDS
    here = road.lanes_at(s)
    if here.n_lanes == 0:
        return s, d, psi, NO_LANES
    on = here.edge_lo_m - _MARGIN_M <= d <= here.edge_hi_m + _MARGIN_M
    return s, d, psi, ON_ROAD if on else OFF_EDGES


@pytest.mark.parametrize("road", [
    pytest.param(lambda: load_road(NETS / "highway2.net.xml"), id="straight"),
    pytest.param(lambda: load_road(NETS / "curved2.net.xml", from_edge="s0", to_edge="s4"), id="s-bend"),
    pytest.param(lambda: load_road(NETS / "onramp.net.xml", route=["in", "merge", "out"]), id="lane-table"),
])
def test_kernel_equals_the_per_car_path(road):
    road = road()
    rng = np.random.default_rng(3)
    n = 600
    s = rng.uniform(-30.0, road.length_m + 30.0, n)
    d = rng.uniform(-9.0, 15.0, n)
    x, y = road.to_xy(s, d)
    angle = rng.uniform(0.0, 360.0, n)
    half = rng.uniform(1.0, 9.0, n)
    hint = s + rng.uniform(-4.0, 4.0, n)
    rows = [(float(x[k]), float(y[k]), float(angle[k]), float(half[k]), float(hint[k])) for k in range(n)]
    fronts = FrontsToFrame(road, _MARGIN_M)
    for chunk in (rows[:1], rows[:7], rows):  # the output buffers grow past their first size
        flat = [v for r in chunk for v in r]
        got, codes = fronts(flat)
        want = [_per_car(road, *r) for r in chunk]
        assert [tuple(g) + (c,) for g, c in zip(got, codes)] == want
    codes = set(fronts([v for r in rows for v in r])[1])
    assert {ON_ROAD, OFF_ENDS, OFF_EDGES} <= codes  # every verdict was exercised
