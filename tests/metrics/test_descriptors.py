"""Outcome descriptors (hgtp_sumo.metrics.descriptors) on constructed two-car tracks.

Two cars at 10 Hz on a straight two-lane road (lane 0 centred at d = 0, lane 1 at 3.7 m, 3.7 m
wide, cars 4.5 m long), built so the right answer is obvious from the construction."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

from hgtp_sumo.metrics.descriptors import LANE_HOLD_S, YIELD_LATERAL_M, OutcomeDescriptor, outcome_descriptor
from hgtp_sumo.metrics.episode import compute
from hgtp_sumo.metrics.outcomes import Track

T = np.round(np.arange(0, 151) * 0.1, 10)
LEFT, RIGHT = 3.7, 0.0
L = 4.5


def track(ego_s, ego_d, hum_s, hum_d=LEFT) -> Track:
    n = T.size
    f = lambda x: np.broadcast_to(np.asarray(x, dtype=float), (n,)).copy()  # noqa: E731
    ego = np.stack([f(ego_s), f(ego_d), np.zeros(n), np.full(n, 32.0)], axis=1)
    hum = np.stack([f(hum_s), f(hum_d), np.zeros(n), np.full(n, 32.0)], axis=1)
    return Track(T, ego, hum, np.zeros(n), L, (0.0, 3.7), (3.7, 3.7))


def step(t0, t1, a, b):
    """Smooth move from a to b between t0 and t1 [s]."""
    x = np.clip((T - t0) / (t1 - t0), 0, 1)
    return a + (b - a) * (3 * x**2 - 2 * x**3)


HUM_S = 200 + 32 * T
#: The metrics' default hold, read at import (this folder's fixtures wrap ``compute`` per test).
COMPUTE_HOLD_S = inspect.signature(compute).parameters["lane_hold_s"].default


def test_held_lane_change_counts_with_its_crossing_time():
    # right -> left between 4 and 6 s (centre crosses the border at d = 1.85 m at t = 5.0 s), held to the end
    d = outcome_descriptor(track(191.5 + 34 * T, step(4, 6, RIGHT, LEFT), HUM_S))
    assert d.ego_lanes == (0, 1) and d.ego_change_times_s == pytest.approx((5.0,), abs=0.051)
    assert d.human_lanes == (1,) and d.human_change_times_s == ()
    assert d.target_lane == 1 and d.final_order == "ahead" and d.merge_time_s == pytest.approx(5.0, abs=0.051)


def test_a_visit_shorter_than_the_hold_is_no_lane_change():
    # into the left lane at 4.5 s and back out at 5.2 s: 0.7 s < the 1 s hold
    d_ego = step(4, 5, RIGHT, LEFT) + step(5.0, 5.4, 0.0, RIGHT - LEFT)
    d = outcome_descriptor(track(191.5 + 32 * T, d_ego, HUM_S))
    assert d.ego_lanes == (0,) and d.ego_change_times_s == ()
    # the same excursion held 1.5 s in the left lane: out and back, both counted
    d_ego = step(4, 5, RIGHT, LEFT) + step(5.5, 6.5, 0.0, RIGHT - LEFT)
    d = outcome_descriptor(track(191.5 + 32 * T, d_ego, HUM_S))
    assert d.ego_lanes == (0, 1, 0) and len(d.ego_change_times_s) == 2
    assert d.ego_change_times_s[1] - d.ego_change_times_s[0] == pytest.approx(1.5, abs=0.06)
    assert d.merge_time_s is None  # it ends in the right lane


def test_the_hold_is_the_metrics_one():
    assert COMPUTE_HOLD_S == LANE_HOLD_S


@pytest.mark.parametrize("x_rel_end, order", [
    (L + 0.01, "ahead"), (L, "ahead"),  # rear bumper at her front bumper: ahead (the success lead of 0 m)
    (L - 0.01, "alongside"), (0.0, "alongside"), (-2.4, "alongside"), (-L + 0.01, "alongside"),
    (-L, "behind"), (-43.0, "behind"),
])
def test_final_order_band(x_rel_end, order):
    ego_s = HUM_S + np.linspace(-8.5, x_rel_end, T.size)
    d = outcome_descriptor(track(ego_s, RIGHT, HUM_S))
    assert d.final_order == order and d.final_rel_s_m == pytest.approx(x_rel_end, abs=1e-9)
    assert d.band_m == L


@pytest.mark.parametrize("drift_m, yielded", [(0.45, False), (YIELD_LATERAL_M - 0.01, False),
                                              (YIELD_LATERAL_M + 0.01, True), (3.7, True)])
def test_yield_threshold(drift_m, yielded):
    # she drifts toward the right lane and back (or, for 3.7 m, changes lane)
    hum_d = LEFT - drift_m * np.sin(np.pi * np.clip((T - 2) / 6, 0, 1))
    d = outcome_descriptor(track(191.5 + 32 * T, RIGHT, HUM_S, hum_d))
    assert d.human_yield_m == pytest.approx(drift_m, abs=1e-3)
    assert d.human_yielded is yielded
    assert d.human_lanes == ((1, 0, 1) if drift_m > 1.85 else (1,))


def test_yield_is_measured_from_her_start_lane_whichever_way_she_moves():
    # she starts in the right lane and moves 1.2 m to the left (toward the other lane): yielded
    d = outcome_descriptor(track(191.5 + 32 * T, LEFT, HUM_S, step(2, 4, RIGHT, 1.2)))
    assert d.target_lane == 0 and d.human_yield_m == pytest.approx(1.2) and d.human_yielded


def test_she_moves_over_and_the_ego_keeps_its_lane():
    # overtaking start: both in the left lane, she moves right at 9 s, the faster ego ends ahead in its lane
    d = outcome_descriptor(track(180 + 34 * T, LEFT, HUM_S, step(8.5, 9.5, LEFT, RIGHT)))
    assert d.ego_lanes == (1,) and d.human_lanes == (1, 0) and d.human_yielded
    assert d.final_order == "ahead" and d.merge_time_s is None  # never changed lane: no merge
    assert "she yielded" in d.text() and "ego 1;" in d.text()


def test_absent_samples_and_bad_descriptors():
    tr = track(191.5 + 34 * T, step(4, 6, RIGHT, LEFT), HUM_S)
    tr.human[:20] = np.nan  # she appears at 2 s
    d = outcome_descriptor(tr)
    assert d.human_lanes == (1,) and d.ego_lanes == (0, 1)
    tr.human[:] = np.nan
    with pytest.raises(ValueError, match="never both present"):
        outcome_descriptor(tr)
    with pytest.raises(ValueError, match="final_order"):
        OutcomeDescriptor((0,), (), (1,), (), "beside", 0.0, L, 1, 0.0, False, None)
    with pytest.raises(ValueError, match="one entry more"):
        OutcomeDescriptor((0, 1), (), (1,), (), "ahead", 9.0, L, 1, 0.0, False, None)
