"""Collisions, clearance, gaps and TTC on logs whose answers are known by construction."""

from __future__ import annotations

import math

import numpy as np
import pytest
from metrics_logs import build_log, straight

from hgtp_sumo.config.scenario import SuccessConfig
from hgtp_sumo.metrics import compute

NOCOL = SuccessConfig(kind="no_collision")


def test_side_by_side_lateral_squeeze_collides_at_first_overlap():
    # Ego in lane 0; the human at the same s drifts right at 0.45 m/s from the lane-1 centre.
    # Widths 1.8 m: footprints touch when the centre distance reaches 1.8 m, i.e. at
    # t* = (3.7 - 1.8) / 0.45 = 4.222 s, so the first logged step with overlap is t = 4.3 s.
    n_t = 60
    t = np.arange(n_t) * 0.1
    ego = straight(n_t, 100.0, 0.0, 30.0)
    hum = straight(n_t, 100.0, 3.7, 30.0)
    hum[:, 1] = 3.7 - 0.45 * t
    m = compute(build_log(np.stack([ego, hum], 1)), NOCOL)
    assert m.collision and len(m.collisions) == 1
    c = m.collisions[0]
    assert c.vehicles == ("ego", "h1")
    assert c.first_time_s == pytest.approx(4.3)
    assert c.last_time_s == pytest.approx(5.9)
    assert c.n_steps == n_t - 43
    assert not m.success and "collision ego-h1 at t=4.30 s" in m.success_reason
    # SUMO reported nothing: the cross-check flags the pair SUMO missed.
    assert m.sumo_missed_pairs == (("ego", "h1"),) and m.sumo_only_pairs == ()
    # Colliding while laterally overlapping: TTC is 0 and clearance 0.
    assert m.min_ttc_s == 0.0 and m.ego_humans[0].min_clearance_m == 0.0


def test_sideswipe_with_heading_detected_but_not_when_parallel():
    # The human cuts in with heading -0.1 rad (towards the ego). Its front-right corner sits at
    # d_h + (L/2) sin(psi) - (W/2) cos(psi); the ego's left side is at d = W/2 = 0.9 m, and the corner
    # lies within the ego's s-extent because both centres share s. So the footprints overlap exactly
    # when that corner is below 0.9 m, although the centre distance stays > W (= 1.8 m).
    n_t = 40
    t = np.arange(n_t) * 0.1
    psi = -0.1
    ego = straight(n_t, 50.0, 0.0, 30.0)
    hum = straight(n_t, 50.0, 2.3, 30.0, heading=psi)
    hum[:, 1] = 2.3 - 0.1 * t  # 2.3 m -> 1.91 m: never closer than 1.8 m centre to centre
    corner_d = hum[:, 1] + 2.25 * math.sin(psi) - 0.9 * math.cos(psi)
    expect_first = t[np.argmax(corner_d < 0.9)]
    assert 0.0 < expect_first < t[-1]
    m = compute(build_log(np.stack([ego, hum], 1)), NOCOL)
    assert m.collision
    assert m.collisions[0].first_time_s == pytest.approx(expect_first)
    assert m.collisions[0].n_steps == int(np.sum(corner_d < 0.9))

    parallel = hum.copy()
    parallel[:, 2] = 0.0
    m0 = compute(build_log(np.stack([ego, parallel], 1)), NOCOL)
    assert not m0.collision
    # Parallel at centre distance 1.91 m: clearance is the 0.11 m lateral gap at the end.
    assert m0.ego_humans[0].min_clearance_m == pytest.approx(1.91 - 1.8, abs=1e-9)


def test_rotated_near_miss_whose_bounding_boxes_overlap_is_not_a_collision():
    # The human (heading -0.1 rad, centre 4.55 m ahead and 1.95 m left of the ego) has its
    # axis-aligned box overlapping the ego's (h_s sum 4.579 m > 4.55 m, h_d sum 2.02 m > 1.95 m),
    # but its right-hand edge runs from its rear-right corner (s_e + 2.22, d = 1.28 m) forwards and
    # down, so along the ego's length it stays above the ego's left side (d = 0.9 m): no contact.
    n_t = 5
    ego = straight(n_t, 50.0, 0.0, 20.0)
    hum = straight(n_t, 54.55, 1.95, 20.0, heading=-0.1)
    m = compute(build_log(np.stack([ego, hum], 1)), NOCOL)
    assert not m.collision
    # Nearest points: the rear-right corner of the human and the ego's front-left corner
    # (s_e + 2.25, 0.9) -> distance to the segment, computed here from the corner coordinates.
    c, si = math.cos(-0.1), math.sin(-0.1)
    rr = np.array([54.55 - 2.25 * c + 0.9 * si, 1.95 - 2.25 * si - 0.9 * c])
    fr = np.array([54.55 + 2.25 * c + 0.9 * si, 1.95 + 2.25 * si - 0.9 * c])
    p = np.array([52.25, 0.9])
    u = np.clip(np.dot(p - rr, fr - rr) / np.dot(fr - rr, fr - rr), 0, 1)
    expect = min(np.linalg.norm(p - (rr + u * (fr - rr))), rr[1] - 0.9)
    assert m.ego_humans[0].min_clearance_m == pytest.approx(expect, abs=1e-9)
    assert m.ego_humans[0].min_clearance_m > 0.3


@pytest.mark.parametrize("lateral", [True, False])
def test_near_miss_point_one_metre_is_not_a_collision(lateral):
    n_t = 30
    if lateral:  # side by side, 0.1 m between the flanks
        ego, hum = straight(n_t, 80.0, 0.0, 25.0), straight(n_t, 80.0, 1.9, 25.0)
    else:  # same lane, 0.1 m bumper to bumper, same speed
        ego, hum = straight(n_t, 80.0, 0.0, 25.0), straight(n_t, 84.6, 0.0, 25.0)
    m = compute(build_log(np.stack([ego, hum], 1)), NOCOL)
    assert not m.collision and m.success and m.success_reason == ""
    h = m.ego_humans[0]
    assert h.min_clearance_m == pytest.approx(0.1, abs=1e-9)
    if lateral:
        assert h.min_gap_m == math.inf and m.min_ttc_s == math.inf  # never in the same lateral band
    else:
        assert h.min_gap_m == pytest.approx(0.1, abs=1e-9)
        assert m.min_ttc_s == math.inf  # equal speeds: never closing


def test_clearance_between_diagonal_boxes_is_corner_distance():
    # Axis-aligned boxes offset by (10, 3): nearest points are corners, (10-4.5, 3-1.8) apart.
    n_t = 3
    ego, hum = straight(n_t, 10.0, 0.0, 0.0), straight(n_t, 20.0, 3.0, 0.0)
    m = compute(build_log(np.stack([ego, hum], 1)), NOCOL)
    assert m.ego_humans[0].min_clearance_m == pytest.approx(math.hypot(5.5, 1.2), abs=1e-9)


def test_constant_speed_approach_min_gap_and_ttc_closed_form():
    # Ego (L 4 m) at 30 m/s behind a human (L 5 m) at 25 m/s in the same lane, centres 40 m apart.
    # gap(t) = 40 - (4 + 5)/2 - 5 t, closing speed 5 m/s, TTC(t) = gap(t) / 5; both fall
    # monotonically, so their minima are at the last step t_end = 4.9 s.
    n_t = 50
    ego, hum = straight(n_t, 0.0, 0.0, 30.0), straight(n_t, 40.0, 0.0, 25.0)
    m = compute(build_log(np.stack([ego, hum], 1), lengths=(4.0, 5.0)), NOCOL)
    t_end = 4.9
    gap_end = 40.0 - 4.5 - 5.0 * t_end
    h = m.ego_humans[0]
    assert not m.collision
    assert h.min_gap_m == pytest.approx(gap_end) and m.min_gap_m == pytest.approx(gap_end)
    assert h.min_gap_time_s == pytest.approx(t_end)
    assert m.min_ttc_s == pytest.approx(gap_end / 5.0)
    assert m.min_ttc_vehicles == ("ego", "h1") and m.min_ttc_time_s == pytest.approx(t_end)
    assert h.final_rel_s_m == pytest.approx(-(40.0 - 5.0 * t_end))
    assert h.final_lead_m == pytest.approx(-(40.0 - 5.0 * t_end) - 4.5)


def test_ttc_uses_the_leader_regardless_of_order_and_pairs_between_humans():
    # Human h1 ahead and slower than h2 behind it in lane 1; the ego is alone in lane 0.
    # Only h2 -> h1 closes: gap 30 - 4.5 = 25.5 m at 4 m/s closing -> TTC 6.375 s at t = 0.
    n_t = 2
    ego = straight(n_t, 0.0, 0.0, 20.0, dt_s=1e-3)
    h1 = straight(n_t, 60.0, 3.7, 20.0, dt_s=1e-3)
    h2 = straight(n_t, 30.0, 3.7, 24.0, dt_s=1e-3)
    m = compute(build_log(np.stack([ego, h1, h2], 1), dt_s=1e-3), NOCOL)
    assert m.min_ttc_vehicles == ("h1", "h2")
    assert m.min_ttc_s == pytest.approx((30.0 - 4.5 - 4.0 * 1e-3) / 4.0)
    assert m.min_gap_m == math.inf  # the ego shares no lateral band with either human


def test_sumo_cross_check_pairs():
    n_t = 5
    ego, hum = straight(n_t, 0.0, 0.0, 20.0), straight(n_t, 40.0, 0.0, 20.0)
    log = build_log(np.stack([ego, hum], 1), sumo_collisions=((0.3, "h1", "ego"),))
    m = compute(log, NOCOL)
    assert not m.collision  # 35.5 m apart: SUMO's report is not ours
    assert m.sumo_only_pairs == (("ego", "h1"),) and m.sumo_missed_pairs == ()
    assert m.sumo_collisions[0].collider == "h1" and m.sumo_collisions[0].time_s == 0.3
    # The SUMO report alone does not fail the no-collision predicate (ours decides).
    assert m.success
