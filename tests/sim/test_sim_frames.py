"""Frame conversion SUMO (front bumper, navigational degrees) <-> road frame (centre, CCW heading)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.road import Road, load_road
from hgtp_sumo.sim.frames import road_to_sumo, sumo_to_road, wrap_angle


def _rotated_road(theta: float) -> Road:
    return Road(
        net_path=Path("unused"), edge_id="e", length_m=500.0, origin_xy=(12.0, -7.0),
        direction_xy=(math.cos(theta), math.sin(theta)), lane_centers_m=(0.0, 3.5),
        lane_widths_m=(3.5, 3.5), speed_limits_mps=(30.0, 30.0),
    )


def test_road_along_x_front_bumper_and_north_angle(net_path):
    road = load_road(net_path)
    # Centre at s=100 on lane 0 heading along the road: front bumper 2.25 m ahead, angle 90 (east).
    x, y, a = road_to_sumo(road, 100.0, 0.0, 0.0, 4.5)
    assert (x, a) == (102.25, 90.0)
    assert y == pytest.approx(road.origin_xy[1])
    # Heading +0.1 rad (toward the left lane) is clockwise-from-north 90 - 5.73 deg.
    _, _, a = road_to_sumo(road, 100.0, 0.0, 0.1, 4.5)
    assert a == pytest.approx(90.0 - math.degrees(0.1))


@pytest.mark.parametrize("theta", [0.0, 0.7, -2.5, math.pi])
def test_round_trip(theta):
    road = _rotated_road(theta)
    rng = np.random.default_rng(3)
    for _ in range(200):
        s, d, psi, length = rng.uniform(0, 500), rng.uniform(-2, 6), rng.uniform(-0.6, 0.6), rng.uniform(2, 12)
        x, y, a = road_to_sumo(road, s, d, psi, length)
        assert 0.0 <= a < 360.0
        s2, d2, psi2 = sumo_to_road(road, x, y, a, length)
        assert (s2, d2, psi2) == pytest.approx((s, d, psi), abs=1e-9)
        # The front bumper lies half a length ahead of the centre along the vehicle's heading.
        xc, yc = road.to_world(s, d)
        assert math.hypot(x - xc, y - yc) == pytest.approx(0.5 * length)


def test_wrap_angle():
    assert wrap_angle(math.pi) == math.pi
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert wrap_angle(-7.0) == pytest.approx(-7.0 + 2 * math.pi)
