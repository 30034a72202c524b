"""The steering bound of a replan on a turning road: the vehicle's own wherever it can follow the
road with half of itself to spare, else the road's need plus that headroom."""

from __future__ import annotations

import math

import numpy as np

from hgtp_sumo.tactical.steer_bound import CRAWL_FULL_MPS, CRAWL_MIN_SHARE, max_curvature_ahead, steer_bound_rad, steer_ref_rad, steer_window_rad

PAPER_STEER_RAD = 0.0867


def test_the_paper_bound_stands_on_the_paper_curve_and_on_a_straight():
    assert steer_bound_rad(PAPER_STEER_RAD, 3.0, 0.0) == PAPER_STEER_RAD
    # the curved scenarios' road turns with at most 0.0036 1/m: atan(3 * 0.0036) = 0.0108 rad
    assert steer_bound_rad(PAPER_STEER_RAD, 3.0, 0.0036) == PAPER_STEER_RAD


def test_a_ramp_loop_gets_the_steering_it_needs_plus_the_headroom():
    # 0.044 1/m on a 3 m wheelbase needs atan(0.132) = 0.1312 rad; the paper's 0.0867 follows 0.029 1/m
    b = steer_bound_rad(PAPER_STEER_RAD, 3.0, -0.044)
    assert math.isclose(b, math.atan(3.0 * 0.044) + 0.5 * PAPER_STEER_RAD)
    assert math.tan(b - 0.5 * PAPER_STEER_RAD) / 3.0 >= 0.044 - 1e-12


def test_the_curvature_ahead_is_the_largest_within_the_reach():
    kappa = np.zeros(200)
    kappa[120:130] = -0.044  # a loop from s = 120 m to 130 m (samples every 1 m)
    assert max_curvature_ahead(1.0, kappa, 0.0, 100.0) == 0.0
    assert math.isclose(max_curvature_ahead(1.0, kappa, 50.0, 75.0), 0.044)
    assert max_curvature_ahead(1.0, kappa, 131.0, 50.0) == 0.0
    assert max_curvature_ahead(1.0, kappa, 500.0, 50.0) == 0.0  # past the road: its last sample


def test_the_steering_reference_widens_with_the_bound_only_where_the_bound_is_widened():
    # the paper's road: the bound is the car's own, and so is the control term's reference
    assert steer_ref_rad(PAPER_STEER_RAD, PAPER_STEER_RAD, steer_bound_rad(PAPER_STEER_RAD, 3.0, 0.0036)) == PAPER_STEER_RAD
    # a ramp corner of 0.13 1/m: following it takes atan(0.39) = 0.372 rad, 4.3 paper references;
    # with the reference widened in the bound's ratio it costs what 0.0867 rad costs on the paper's road
    b = steer_bound_rad(PAPER_STEER_RAD, 3.0, 0.13)
    ref = steer_ref_rad(PAPER_STEER_RAD, PAPER_STEER_RAD, b)
    assert math.isclose(ref, PAPER_STEER_RAD * b / PAPER_STEER_RAD)
    assert (math.atan(0.39) / ref) ** 2 < 1.0 < (math.atan(0.39) / PAPER_STEER_RAD) ** 2


def test_each_step_steers_around_what_the_corner_needs_where_it_is():
    # a right-hand corner of 0.15 1/m from s = 20 m to 30 m, straight before and after (samples every 1 m)
    kappa = np.zeros(100)
    kappa[20:31] = -0.15
    bound = steer_bound_rad(PAPER_STEER_RAD, 3.0, 0.15)
    need = math.atan(3.0 * -0.15)
    # at 10 m/s from s = 0 m: every step on the straight, the car's own bound
    lo, hi = steer_window_rad(1.0, kappa, 0.0, 0.0, 10.0, 0.1, 5, -5.0, 2.5, 3.0, PAPER_STEER_RAD, bound)
    assert np.allclose(lo, -PAPER_STEER_RAD) and np.allclose(hi, PAPER_STEER_RAD)
    # from s = 22 m: every step in the corner, its need give or take the car's own bound, never
    # the car's bound against the corner (the replan's box alone allows +bound)
    lo, hi = steer_window_rad(1.0, kappa, 22.0, 0.0, 10.0, 0.1, 5, -5.0, 2.5, 3.0, PAPER_STEER_RAD, bound)
    assert np.allclose(lo, max(need - PAPER_STEER_RAD, -bound)) and np.allclose(hi, need + PAPER_STEER_RAD)
    assert hi.max() < 0.0 < bound
    # from s = 17 m: the steps still on the straight keep their own bound, those in the corner follow it
    lo, hi = steer_window_rad(1.0, kappa, 17.0, 0.0, 10.0, 0.1, 5, -5.0, 2.5, 3.0, PAPER_STEER_RAD, bound)
    assert hi[0] == PAPER_STEER_RAD and hi[-1] < 0.0
    assert np.all(lo <= hi) and np.all(lo >= -bound) and np.all(hi <= bound)
    # standing still: one s for every step, so one window; toward the corner's outside (less steer
    # than it needs: above the need of this right-hand corner) only the crawl's share of the bound
    lo, hi = steer_window_rad(1.0, kappa, 25.0, 0.0, 0.0, 0.1, 5, -5.0, 0.0, 3.0, PAPER_STEER_RAD, bound)
    assert np.all(lo == lo[0]) and np.all(hi == hi[0])
    assert math.isclose(hi[0], need + CRAWL_MIN_SHARE * PAPER_STEER_RAD)
    assert math.isclose(lo[0], max(need - PAPER_STEER_RAD, -bound))


def test_a_crawl_through_a_corner_keeps_little_steer_toward_its_outside():
    # a left-hand corner of 0.157 1/m (a 6.4 m radius): at 1 m/s a fifth of the car's bound below
    # what the corner needs, the whole bound above it; from CRAWL_FULL_MPS on the whole bound both ways
    kappa = np.full(100, 0.157)
    bound = steer_bound_rad(PAPER_STEER_RAD, 3.0, 0.157)
    need = math.atan(3.0 * 0.157)
    lo, hi = steer_window_rad(1.0, kappa, 50.0, 0.0, 1.0, 0.1, 5, -5.0, 2.5, 3.0, PAPER_STEER_RAD, bound)
    assert np.allclose(lo, need - PAPER_STEER_RAD / CRAWL_FULL_MPS)
    assert np.allclose(hi, min(need + PAPER_STEER_RAD, bound))
    lo, hi = steer_window_rad(1.0, kappa, 50.0, 0.0, CRAWL_FULL_MPS, 0.1, 5, -5.0, 2.5, 3.0, PAPER_STEER_RAD, bound)
    assert np.allclose(lo, need - PAPER_STEER_RAD)
    # on the straight both sides are the car's own at any speed
    lo, hi = steer_window_rad(1.0, np.zeros(100), 50.0, 0.0, 1.0, 0.1, 5, -5.0, 2.5, 3.0, PAPER_STEER_RAD, bound)
    assert np.allclose(lo, -PAPER_STEER_RAD) and np.allclose(hi, PAPER_STEER_RAD)
