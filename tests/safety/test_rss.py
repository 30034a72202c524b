"""RSS safe distances against hand-computed cases and against Intel's ad-rss library.

The closed form (Shalev-Shwartz et al. 2017, Def. 1) and the exact minimum gap of
:mod:`hgtp_sumo.safety.rss` must agree where the closed form is exact (rear brakes no harder than
the front), and the exact one must find the mid-manoeuvre minimum where it is not.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from hgtp_sumo.safety.rss import min_gap, rss_safe_distance


def test_equal_speeds_hand_computed():
    # 32 m/s both, rho 0.2 s, +2.5 m/s^2 during it, both brake 8 m/s^2:
    # 32*0.2 + 0.5*2.5*0.04 + 32.5^2/16 - 32^2/16 = 6.4 + 0.05 + 2.015625
    assert rss_safe_distance(32.0, 32.0, 0.2, 2.5, 8.0, 8.0) == pytest.approx(8.465625, abs=1e-12)


def test_response_time_only_when_nobody_accelerates():
    # with zero acceleration in the response and equal braking, d = v rho exactly
    for v in (10.0, 25.0, 40.0):
        for rho in (0.1, 0.5, 1.0):
            assert rss_safe_distance(v, v, rho, 0.0, 6.0, 6.0) == pytest.approx(v * rho, abs=1e-12)


def test_stationary_obstacle_is_the_stopping_distance():
    # v_f = 0: d = v rho + a rho^2/2 + (v + a rho)^2 / (2 b)
    v, rho, a, b = 30.0, 0.2, 2.5, 8.0
    want = v * rho + 0.5 * a * rho**2 + (v + a * rho) ** 2 / (2 * b)
    assert rss_safe_distance(v, 0.0, rho, a, b, 8.0) == pytest.approx(want, abs=1e-12) == pytest.approx(64.190625)


def test_both_braking_front_faster_needs_no_distance():
    # a faster front car that brakes no harder: the closed form is clamped at 0
    assert rss_safe_distance(20.0, 30.0, 0.2, 2.5, 8.0, 8.0) == 0.0


def test_exact_min_gap_equals_the_closed_form_where_it_is_exact():
    rng = np.random.default_rng(5)
    for _ in range(200):
        vr, vf = rng.uniform(0.0, 45.0, 2)
        rho, a = rng.uniform(0.05, 1.5), rng.uniform(-3.0, 3.0)
        b_f = rng.uniform(4.0, 10.0)
        b_r = rng.uniform(2.0, b_f)  # rear brakes no harder than the front
        d = rss_safe_distance(vr, vf, rho, a, b_r, b_f)
        if d <= 0.0:
            continue
        # at the RSS distance the cars just touch when everybody has stopped; 1 m more leaves 1 m
        assert min_gap(d, vr, (a, rho, -b_r), vf, (-b_f, 0.0, -b_f)) == pytest.approx(0.0, abs=1e-7)
        assert min_gap(d + 1.0, vr, (a, rho, -b_r), vf, (-b_f, 0.0, -b_f)) == pytest.approx(1.0, abs=1e-7)
        assert min_gap(d - 0.5, vr, (a, rho, -b_r), vf, (-b_f, 0.0, -b_f)) < 0.0


def test_exact_min_gap_finds_the_minimum_before_standstill():
    # rear 32 m/s braking 8 at once, front 30 m/s braking 4: speeds equal at t = 0.5 s, when the
    # rear has covered 32*0.5 - 4*0.25 = 15 m and the front 30*0.5 - 2*0.25 = 14.5 m; afterwards
    # the rear is slower. The closed form (comparing stopping points) sees no danger at all.
    assert rss_safe_distance(32.0, 30.0, 0.0, 0.0, 8.0, 4.0) == 0.0
    assert min_gap(2.0, 32.0, (0.0, 0.0, -8.0), 30.0, (-4.0, 0.0, -4.0)) == pytest.approx(1.5, abs=1e-12)


def test_min_gap_of_a_front_car_keeping_its_speed():
    # rear 30 m/s, 0.2 s at 0 then 2.5 m/s^2 braking, front at a steady 25 m/s: closing 5 m/s
    # for 0.2 s (1 m), then 5^2 / (2 * 2.5) = 5 m more
    assert min_gap(10.0, 30.0, (0.0, 0.2, -2.5), 25.0, (0.0, 0.0, 0.0)) == pytest.approx(4.0, abs=1e-12)


def test_rear_car_that_never_stops_is_never_safe():
    assert min_gap(100.0, 30.0, (0.0, 0.0, 0.0), 20.0, (-5.0, 0.0, -5.0)) == -math.inf


@pytest.mark.parametrize("bad", [math.nan, -1.0, math.inf])
def test_wrappers_reject_bad_input(bad):
    with pytest.raises(ValueError):
        rss_safe_distance(bad, 10.0, 0.2, 0.0, 8.0, 8.0)
    with pytest.raises(ValueError):
        min_gap(10.0, bad, (0.0, 0.2, -8.0), 10.0, (-8.0, 0.0, -8.0))


def _adrss_distance(v_rear, v_front, rho_rear, a_rear, b_rear, b_front):
    """The same distance from Intel's ad-rss-lib (its C++ implementation, through its binding)."""
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    import ad_rss as rss
    from ad_rss import physics as P

    def obj(v, rho, amax, bmin, bmax):
        o = rss.rss.core.RelativeObjectState()
        o.object_type = rss.rss.world.ObjectType.OtherVehicle
        d = o.dynamics
        d.response_time = P.Duration(rho)
        d.alpha_lon.accel_max = P.Acceleration(amax)
        d.alpha_lon.brake_max = P.Acceleration(-bmax)
        d.alpha_lon.brake_min = P.Acceleration(-bmin)
        d.alpha_lon.brake_min_correct = P.Acceleration(-bmin)
        d.max_speed_on_acceleration = P.Speed(100.0)
        d.min_longitudinal_safety_distance = P.Distance(0.0)
        d.alpha_lat.accel_max = P.Acceleration(0.2)
        d.alpha_lat.brake_min = P.Acceleration(-0.8)
        d.lateral_fluctuation_margin = P.Distance(0.0)
        u = d.unstructured_settings
        u.drive_away_max_angle = P.Angle(1.0)
        u.pedestrian_turning_radius = P.Distance(2.0)
        u.vehicle_min_radius = P.Distance(3.5)
        u.vehicle_trajectory_calculation_step = P.Duration(0.2)
        u.vehicle_yaw_rate_change = P.AngularAcceleration(0.3)
        for name in dir(u):
            if name.endswith("_steps"):
                setattr(u, name, 1)
        us = o.unstructured_object_state
        us.yaw, us.yaw_rate, us.steering_angle = P.Angle(0.0), P.AngularVelocity(0.0), P.Angle(0.0)
        us.center_point = P.Distance2D()
        us.center_point.x, us.center_point.y = P.Distance(0.0), P.Distance(0.0)
        us.dimension.length, us.dimension.width = P.Distance(4.5), P.Distance(1.8)
        us.speed_range.minimum, us.speed_range.maximum = P.Speed(v), P.Speed(v)
        s = o.structured_object_state
        s.velocity.speed_lon_min, s.velocity.speed_lon_max = P.Speed(v), P.Speed(v)
        s.velocity.speed_lat_min, s.velocity.speed_lat_max = P.Speed(0.0), P.Speed(0.0)
        s.distance_to_enter_intersection, s.distance_to_leave_intersection = P.Distance(1000.0), P.Distance(1000.0)
        return o

    out = P.Distance(0.0)
    ok = rss.rss.structured.calculateSafeLongitudinalDistanceSameDirection(
        obj(v_front, 1.0, 2.0, 4.0, b_front), obj(v_rear, rho_rear, a_rear, b_rear, 8.0), out)
    assert ok
    return float(str(out))


def test_distance_agrees_with_intel_ad_rss():
    rng = np.random.default_rng(11)
    for _ in range(40):
        vr, vf = rng.uniform(0.0, 45.0, 2)
        rho, a = rng.uniform(0.05, 1.5), rng.uniform(0.0, 3.0)
        b_f = rng.uniform(4.0, 10.0)
        b_r = rng.uniform(2.0, b_f)
        ours = rss_safe_distance(vr, vf, rho, a, b_r, b_f)
        theirs = _adrss_distance(vr, vf, rho, a, b_r, b_f)
        assert ours == pytest.approx(theirs, rel=1e-4, abs=1e-4), (vr, vf, rho, a, b_r, b_f)
