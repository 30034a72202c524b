"""Lane changes, the success predicate, absent vehicles, kinematics, planner timing, JSON form."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from metrics_logs import build_log, straight

from hgtp_sumo.config.scenario import SuccessConfig
from hgtp_sumo.metrics import compute, lane_index
from hgtp_sumo.runner.run_folder import metrics_to_json

N_T = 150  # 15 s at 10 Hz
T = np.arange(N_T) * 0.1


def _cosine_lane_change(t0: float, d0: float, d1: float, dur: float = 2.0) -> np.ndarray:
    """d(t) moving smoothly from d0 to d1 over [t0, t0 + dur]: crosses the midpoint at t0 + dur/2."""
    u = np.clip((T - t0) / dur, 0.0, 1.0)
    return d0 + (d1 - d0) * 0.5 * (1.0 - np.cos(np.pi * u))


def _merge_log(ego_s0: float = 110.0, merge_t0: float = 2.05, **kw):
    """Ego in lane 0 at 32 m/s merges into lane 1 (crossing d = 1.85 m at merge_t0 + 1 s); the
    human drives at 32 m/s in lane 1 from s = 100 m."""
    ego = straight(N_T, ego_s0, 0.0, 32.0)
    ego[:, 1] = _cosine_lane_change(merge_t0, 0.0, 3.7)
    hum = straight(N_T, 100.0, 3.7, 32.0)
    return build_log(np.stack([ego, hum], 1), **kw)


def test_lane_index_boundaries():
    lanes = lane_index(np.array([-3.0, -0.5, 1.84, 1.85, 1.86, 3.7, 9.0, np.nan]), (0.0, 3.7), (3.7, 3.7))
    assert lanes.tolist() == [0, 0, 0, 1, 1, 1, 1, -1]


def test_lane_change_time_is_the_boundary_crossing():
    m = compute(_merge_log(), SuccessConfig())
    assert len(m.lane_changes) == 1
    lc = m.lane_changes[0]
    assert (lc.vehicle_id, lc.from_lane, lc.to_lane) == ("ego", 0, 1)
    # The cosine profile crosses the midpoint 1.85 m exactly at 2.05 + 1.0 s.
    assert lc.time_s == pytest.approx(3.05, abs=1e-3)
    assert m.lane_change_times_s("ego") == (lc.time_s,)
    assert m.final_lanes == (1, 1)


def test_lane_change_to_the_right_by_a_human():
    ego = straight(N_T, 0.0, 0.0, 30.0)
    hum = straight(N_T, 60.0, 3.7, 30.0)
    hum[:, 1] = _cosine_lane_change(5.05, 3.7, 0.0)
    m = compute(build_log(np.stack([ego, hum], 1)), SuccessConfig(kind="no_collision"))
    assert [(lc.vehicle_id, lc.from_lane, lc.to_lane) for lc in m.lane_changes] == [("h1", 1, 0)]
    assert m.lane_changes[0].time_s == pytest.approx(6.05, abs=1e-3)


def test_straddling_the_line_is_not_a_lane_change_but_committing_is():
    # The ego weaves +-0.15 m around the boundary (period 0.6 s, many crossings) for 3 s, then
    # goes back to lane 0.
    d = np.zeros(N_T)
    weave = (T >= 2.0) & (T < 5.0)
    d[weave] = 1.85 + 0.15 * np.sin(2 * np.pi * (T[weave] - 2.0) / 0.6 + 0.3)
    ego = straight(N_T, 0.0, 0.0, 30.0)
    ego[:, 1] = d
    hum = straight(N_T, 60.0, 3.7, 30.0)
    m = compute(build_log(np.stack([ego, hum], 1)), SuccessConfig(kind="no_collision"))
    assert np.sum(np.diff((d >= 1.85).astype(int)) != 0) >= 8  # the raw lane flips many times
    assert m.lane_changes == ()

    # Same weave, but afterwards it settles in lane 1: exactly one change, at the last upward
    # crossing of the boundary before it stays (found independently from the sampled d).
    d2 = d.copy()
    d2[T >= 5.0] = 3.7
    ego[:, 1] = d2
    m2 = compute(build_log(np.stack([ego, hum], 1)), SuccessConfig(kind="no_collision"))
    assert len(m2.lane_changes) == 1
    k = int(np.flatnonzero((d2[1:] >= 1.85) & (d2[:-1] < 1.85))[-1])
    w = (1.85 - d2[k]) / (d2[k + 1] - d2[k])
    assert m2.lane_changes[0].time_s == pytest.approx(T[k] + w * 0.1, abs=1e-9)
    assert (m2.lane_changes[0].from_lane, m2.lane_changes[0].to_lane) == (0, 1)


def test_success_merge_ahead_and_its_time():
    m = compute(_merge_log(), SuccessConfig())
    assert m.success and m.success_reason == ""
    assert m.success_other == "h1" and m.success_lane == 1
    # Ahead all along (lead 10 - 4.5 = 5.5 m); in lane 1 from the first sample after the crossing.
    assert m.success_time_s == pytest.approx(3.1)
    assert m.ego_humans[0].final_lead_m == pytest.approx(5.5)
    assert m.final_lead_m == pytest.approx(5.5) and metrics_to_json(m)["final_lead_m"] == pytest.approx(5.5)


def test_success_false_with_reasons():
    behind = compute(_merge_log(ego_s0=90.0), SuccessConfig())
    assert not behind.success and "ego not ahead of 'h1'" in behind.success_reason
    assert math.isnan(behind.success_time_s)

    lead_short = compute(_merge_log(), SuccessConfig(min_lead_m=6.0))
    assert not lead_short.success and "5.50 m < 6.00 m" in lead_short.success_reason

    wrong_lane = compute(_merge_log(), SuccessConfig(lane=0))
    assert not wrong_lane.success and "ego ends in lane 1, not lane 0" in wrong_lane.success_reason

    failed = compute(_merge_log(status="failed", reason="sumo error"), SuccessConfig())
    assert not failed.success and "episode failed: sumo error" in failed.success_reason

    no_merge = _merge_log(merge_t0=100.0)  # never changes lane
    m = compute(no_merge, SuccessConfig())
    assert not m.success and "not lane 1" in m.success_reason and m.lane_changes == ()


def test_success_other_selects_the_human_and_unknown_other_is_an_error():
    ego = straight(N_T, 110.0, 3.7, 32.0)
    h1 = straight(N_T, 100.0, 3.7, 32.0)  # ego ahead of h1 in its lane
    h2 = straight(N_T, 130.0, 0.0, 32.0)  # h2 ahead of the ego in lane 0
    log = build_log(np.stack([ego, h1, h2], 1))
    assert compute(log, SuccessConfig()).success  # default other = first human
    m2 = compute(log, SuccessConfig(other="h2"))
    assert not m2.success and "not lane 0" in m2.success_reason and "not ahead of 'h2'" in m2.success_reason
    assert m2.final_rel_s_m == pytest.approx(-20.0) and metrics_to_json(m2)["final_rel_s_m"] == pytest.approx(-20.0)
    with pytest.raises(ValueError, match="success.other 'h9'"):
        compute(log, SuccessConfig(other="h9"))


def test_absent_vehicles_are_ignored_where_absent():
    # The human is only present from 2.0 s to 6.0 s; it sits on top of the ego before and after
    # (NaN-ed by build_log, so it must not count), and beside it while present.
    ego = straight(N_T, 100.0, 0.0, 30.0)
    hum = straight(N_T, 100.0, 0.0, 30.0)
    present = np.ones((N_T, 2), dtype=bool)
    present[:, 1] = (T >= 2.0 - 1e-9) & (T <= 6.0 + 1e-9)
    hum[present[:, 1], 1] = 3.7
    m = compute(build_log(np.stack([ego, hum], 1), present=present), SuccessConfig())
    assert not m.collision
    assert m.ego_humans[0].min_clearance_m == pytest.approx(3.7 - 1.8)
    assert m.ego_humans[0].final_rel_s_m == pytest.approx(0.0)  # at its last present step
    assert not m.success and "'h1' not present at the end" in m.success_reason
    assert m.final_lanes == (0, 1)

    # Now the ego vanishes for 1 s in the middle of a constant-acceleration run: the finite
    # differences must not bridge the hole (which would be a spurious jerk).
    ego2 = straight(N_T, 0.0, 0.0, 30.0)
    ego2[:, 3] = 20.0 + 2.0 * T
    pres2 = np.ones((N_T, 2), dtype=bool)
    pres2[50:60, 0] = False
    m2 = compute(build_log(np.stack([ego2, straight(N_T, 500.0, 3.7, 30.0)], 1), present=pres2),
                 SuccessConfig(kind="no_collision"))
    assert m2.max_abs_jerk_mps3 == pytest.approx(0.0, abs=1e-6)
    assert m2.max_speed_mps == pytest.approx(20.0 + 2.0 * T[-1])


def test_jerk_of_constant_acceleration_is_zero_and_of_a_step_is_known():
    ego = straight(N_T, 0.0, 0.0, 20.0)
    ego[:, 0] = 20.0 * T + T**2
    ego[:, 3] = 20.0 + 2.0 * T
    hum = straight(N_T, 900.0, 3.7, 20.0)
    m = compute(build_log(np.stack([ego, hum], 1)), SuccessConfig(kind="no_collision"))
    assert m.max_abs_accel_mps2 == pytest.approx(2.0, abs=1e-9)
    assert m.max_abs_jerk_mps3 == pytest.approx(0.0, abs=1e-6)
    assert m.max_speed_mps == pytest.approx(20.0 + 2.0 * 14.9) and m.min_speed_mps == pytest.approx(20.0)

    # Acceleration steps from 0 to -3 m/s^2 between two intervals: jerk = 3 / 0.1 s = 30 m/s^3.
    v = np.where(T <= 5.0 + 1e-9, 30.0, 30.0 - 3.0 * (T - 5.0))
    ego[:, 3] = v
    m2 = compute(build_log(np.stack([ego, hum], 1)), SuccessConfig(kind="no_collision"))
    assert m2.max_abs_accel_mps2 == pytest.approx(3.0, abs=1e-9)
    assert m2.max_abs_jerk_mps3 == pytest.approx(30.0, rel=1e-6)


def test_replan_percentiles_and_fallbacks():
    ego, hum = straight(100, 0.0, 0.0, 30.0), straight(100, 300.0, 3.7, 30.0)
    rp = np.full((100, 2), np.nan)
    rp[:, 0] = np.arange(1, 101, dtype=float)[::-1]  # 100 values 1..100 ms (order irrelevant)
    rp[::10, 0] = np.nan  # NaNs are skipped: 90 values remain
    fb = np.zeros((100, 2), dtype=bool)
    fb[[3, 7, 11], 0] = True
    m = compute(build_log(np.stack([ego, hum], 1), replan_ms=rp, fallback=fb), SuccessConfig(kind="no_collision"))
    assert len(m.replan) == 1  # the human is not a planner
    r = m.replan[0]
    vals = rp[np.isfinite(rp[:, 0]), 0]
    assert r.vehicle_id == "ego" and r.n_replans == 90
    assert r.max_ms == 99.0  # 100 was dropped (row 0 is NaN)
    # Linear-interpolation percentiles of the 90 remaining values, computed by hand: sorted
    # values v_(k), p = 0.5 -> position 44.5, p = 0.95 -> position 84.55.
    srt = np.sort(vals)
    assert r.p50_ms == pytest.approx(srt[44] + 0.5 * (srt[45] - srt[44]))
    assert r.p95_ms == pytest.approx(srt[84] + 0.55 * (srt[85] - srt[84]))
    assert r.fallback_count == 3 and m.fallback_count == 3
    d = metrics_to_json(m)
    assert d["ego_replan_p95_ms"] == pytest.approx(r.p95_ms) and d["replan"]["ego"]["n_replans"] == 90


def test_to_dict_is_strict_json_with_unit_names():
    m = compute(_merge_log(), SuccessConfig())
    d = metrics_to_json(m)
    text = json.dumps(d, allow_nan=False)  # no NaN/inf leaks
    back = json.loads(text)
    for key in ("success", "success_reason", "success_time_s", "collision", "min_gap_m", "min_ttc_s",
                "final_lead_m", "final_rel_s_m", "max_speed_mps", "max_abs_accel_mps2", "max_abs_jerk_mps3",
                "ego_lane_change_times_s", "sumo_collisions", "status", "reason", "fallback_count"):
        assert key in back, key
    assert back["min_ttc_s"] == "inf"  # equal speeds, never closing
    assert back["first_collision_time_s"] is None
    assert back["ego_lane_change_times_s"] == [pytest.approx(3.05, abs=1e-3)]
    assert back["lane_changes"][0] == {"vehicle": "ego", "time_s": pytest.approx(3.05, abs=1e-3), "from_lane": 0, "to_lane": 1}


def test_malformed_log_is_rejected_naming_the_field():
    log = _merge_log()
    bad = build_log(np.stack([straight(N_T, 0, 0, 1), straight(N_T, 50, 0, 1)], 1))
    object.__setattr__(bad, "present", np.ones((N_T, 3), dtype=bool))
    with pytest.raises(ValueError, match=r"EpisodeLog.present must have shape \(150, 2\)"):
        compute(bad, SuccessConfig())
    with pytest.raises(ValueError, match="lane_hold_s"):
        compute(log, SuccessConfig(), lane_hold_s=-1.0)
