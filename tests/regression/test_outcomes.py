"""Known-answer tests of hgtp_sumo.metrics.outcomes: the paper's outcome words from tracks.

Tracks are built by hand (two cars, 10 Hz, lanes at d = 0 and 3.7 m) so that the right answer is
obvious from the construction; the metrics (typed ``EpisodeMetrics``) carry only what the
classifier reads.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from hgtp_sumo.metrics.episode import Collision, EgoHumanMetrics, EpisodeMetrics, LaneChange, ReplanStats
from hgtp_sumo.metrics.outcomes import CLOSE_IN_MIN_M, HARD_BRAKE_MPS2, MERGE_ATTEMPT_LATERAL_M, Track, classify
from hgtp_sumo.reproduce.paper import PAPER, Expectation, beta_expectation, check, switch_beta

T = np.round(np.arange(0, 151) * 0.1, 10)
LEFT, RIGHT = 3.7, 0.0


def track(ego_s, ego_d, hum_s, hum_d=LEFT, ego_v=None, hum_v=32.0) -> Track:
    n = T.size
    f = lambda x: np.broadcast_to(np.asarray(x, dtype=float), (n,)).copy()  # noqa: E731
    ev = f(32.0 if ego_v is None else ego_v)
    ego = np.stack([f(ego_s), f(ego_d), np.zeros(n), ev], axis=1)
    hum = np.stack([f(hum_s), f(hum_d), np.zeros(n), f(hum_v)], axis=1)
    acc = np.gradient(ev, T)
    return Track(T, ego, hum, acc, 4.5, (0.0, 3.7), (3.7, 3.7))


def metrics(success=False, lc=(), collision=False, final_lead=0.0, **kw) -> EpisodeMetrics:
    succ_t = kw.pop("success_time_s", (lc[-1] + 0.1) if (success and lc) else None)
    nan = math.nan
    base = EpisodeMetrics.not_started("test", "ok", "", "")
    return replace(
        base, vehicle_ids=("ego", "human"), n_steps=T.size, success=success,
        success_time_s=nan if succ_t is None else succ_t,
        lane_changes=tuple(LaneChange("ego", t, 0, 1) for t in lc),
        collisions=(Collision(("ego", "human"), 1.0, 1.0, 1),) if collision else (),
        ego_humans=(EgoHumanMetrics("human", 5.0, nan, math.inf, nan, 5.0, nan, nan, final_lead),),
        max_speed_mps=35.0, min_gap_m=5.0, min_ttc_s=math.inf,
        replan=(ReplanStats("ego", T.size, 1.0, 4.0, 5.0, 0),), fallback_count=0, **kw)


def smooth_step(t0, t1, a, b):
    x = np.clip((T - t0) / (t1 - t0), 0, 1)
    return a + (b - a) * (3 * x**2 - 2 * x**3)


def test_merge_ahead_and_not_merged_and_behind():
    hum_s = 200 + 32 * T
    # Faster ego passes in the right lane, then moves left at 6-8 s: merged ahead.
    ego_s = 191.5 + 34 * T
    merged = classify(metrics(True, (7.0,)), track(ego_s, smooth_step(6, 8, RIGHT, LEFT), hum_s))
    assert merged.kind == "merged_ahead" and merged.scenario_kind == "merge"
    assert merged.merge_time_s == pytest.approx(7.1) and merged.passed_time_s is not None
    assert not merged.merge_attempt_before_pass  # it moved left only after passing
    # Same speed profile, never leaves the right lane: passed but did not merge.
    stay = classify(metrics(False), track(ego_s, RIGHT, hum_s))
    assert stay.kind == "passed_not_merged" and stay.final_lane == 0
    assert stay.passed_time_s == pytest.approx(T[np.argmax(ego_s - hum_s > 4.5)])
    # Slower ego ends behind.
    behind = classify(metrics(False), track(191.5 + 31 * T, RIGHT, hum_s))
    assert behind.kind == "stayed_behind"


def test_overtake_merge_back_and_close_in_first():
    hum_s = 200 + 32 * T
    # Closes in from 19.9 m to 12 m over 0-4 s, goes right at 4-5 s, passes, back left at 9-10 s.
    ego_s = 180.1 + 32 * T + np.interp(T, [0, 4, 15], [0, 7.9, 60])
    ego_d = smooth_step(4, 5, LEFT, RIGHT) + smooth_step(9, 10, 0, LEFT - RIGHT)
    o = classify(metrics(True, (4.5, 9.5)), track(ego_s, ego_d, hum_s))
    assert o.kind == "overtook_merged_back" and o.scenario_kind == "overtake"
    assert (o.out_time_s, o.back_time_s) == (4.5, 9.5)
    # Up to the last step before the first lane change (t = 4.4 s): 7.9 m + 0.4 s at 52.1/11 m/s.
    assert o.closed_in_m == pytest.approx(7.9 + 0.4 * 52.1 / 11, abs=1e-6)
    assert check(o, PAPER[("overtaking", "hierarchical_4d", "")]).agrees
    # Without closing in first the 4D statement fails, naming the reason.
    o2 = classify(metrics(True, (0.5, 9.5)), track(ego_s, ego_d, hum_s))
    v = check(o2, PAPER[("overtaking", "hierarchical_4d", "")])
    assert not v.agrees and any("closes in" in f for f in v.failed)
    assert o2.closed_in_m < CLOSE_IN_MIN_M


def test_human_displaced_from_her_lane():
    # The ego moves left while still behind and she moves right: it ends ahead in *her* old lane.
    hum_s = 200 + 31 * T
    o = classify(metrics(False), track(191.5 + 33 * T, smooth_step(0.5, 1.5, RIGHT, LEFT), hum_s,
                                       hum_d=smooth_step(0.6, 1.6, LEFT, RIGHT)))
    assert o.kind == "displaced_human" and o.final_lane == 1
    assert o.merge_attempt_before_pass and o.merge_attempt_time_s < 1.5
    assert not check(o, PAPER[("hard_merge", "hierarchical_3d", "")]).agrees


def test_collision_takes_precedence():
    hum_s = 200 + 32 * T
    o = classify(metrics(True, (2.0,), collision=True), track(195 + 33 * T, smooth_step(1, 3, RIGHT, LEFT), hum_s))
    assert o.kind == "collision" and o.collision
    assert not check(o, PAPER[("hard_merge", "hierarchical_3d", "")]).agrees


def test_merge_attempt_before_passing():
    hum_s = 200 + 32 * T
    ego_s = 191.5 + 32 * T  # never passes
    # Drifts left by just over the threshold while 8.5 m behind: an attempt, timed.
    d = smooth_step(2, 3, RIGHT, MERGE_ATTEMPT_LATERAL_M + 0.2)
    o = classify(metrics(False), track(ego_s, d, hum_s))
    assert o.merge_attempt_before_pass and 2.0 < o.merge_attempt_time_s <= 3.0
    assert check(o, PAPER[("hard_merge", "hierarchical_3d", "influence")]).agrees
    assert not check(o, PAPER[("hard_merge", "hierarchical_3d", "no_influence")]).agrees
    # Below the threshold: no attempt.
    o2 = classify(metrics(False), track(ego_s, smooth_step(2, 3, RIGHT, MERGE_ATTEMPT_LATERAL_M - 0.2), hum_s))
    assert not o2.merge_attempt_before_pass and o2.merge_attempt_time_s is None


def test_hard_braking_and_accelerate_then_brake():
    hum_s = 200 + 24 * T
    v = np.interp(T, [0, 2, 4, 15], [32, 33.5, 24, 24])  # +1.5 m/s, then -9.5 m/s over 2 s (4.75 m/s^2)
    ego_s = 165.0 + np.concatenate([[0], np.cumsum(0.5 * (v[1:] + v[:-1]) * 0.1)])  # gains 27 m of 35
    o = classify(metrics(False), track(ego_s, LEFT, hum_s, ego_v=v, hum_v=24.0))
    assert o.kind == "stayed_behind" and o.accelerated_then_braked
    assert o.peak_decel_mps2 == pytest.approx(4.75, rel=0.05) and o.peak_decel_mps2 >= HARD_BRAKE_MPS2
    assert check(o, PAPER[("overtaking_slow_human", "tactical_long", "")]).agrees
    gentle = classify(metrics(False), track(180.1 + 32 * T, LEFT, 200 + 32 * T))
    assert not gentle.accelerated_then_braked and gentle.peak_decel_mps2 < HARD_BRAKE_MPS2
    assert not check(gentle, PAPER[("overtaking", "tactical", "")]).agrees


def test_check_reports_every_failed_part():
    hum_s = 200 + 32 * T
    o = classify(metrics(False), track(180.1 + 32 * T, LEFT, hum_s))
    v = check(o, Expectation("ends ahead", ("overtook_merged_back",), ("closed_in_first",)))
    assert not v.agrees and v.mark == "✘" and len(v.failed) == 2


def test_beta_expectations_and_switch():
    assert beta_expectation(0.2).kinds == ("stayed_behind",)
    assert beta_expectation(0.5) is None and beta_expectation(1.0) is not None
    hum_s = 200 + 32 * T
    behind = classify(metrics(False), track(180.1 + 32 * T, LEFT, hum_s))
    ahead = classify(metrics(True, (2.0, 6.0)), track(180.1 + 35 * T, LEFT, hum_s))
    sw = switch_beta([(1.0, ahead), (0.1, behind), (0.5, ahead), (0.3, behind)])
    assert (sw.last_behind, sw.first_not_behind, sw.first_overtake, sw.monotone) == (0.3, 0.5, 0.5, True)
    sw = switch_beta([(0.1, behind), (1.0, behind)])
    assert (sw.last_behind, sw.first_not_behind, sw.first_overtake) == (1.0, None, None)
    sw = switch_beta([(0.1, ahead), (1.0, ahead)])
    assert (sw.last_behind, sw.first_not_behind, sw.first_overtake) == (None, 0.1, 0.1)
    # Non-monotone: 0.5 ends ahead, 1.0 stays behind again, 2.0 ahead.
    sw = switch_beta([(0.1, behind), (0.5, ahead), (1.0, behind), (2.0, ahead)])
    assert (sw.last_behind, sw.first_not_behind, sw.monotone) == (0.1, 0.5, False)


def test_track_shapes_are_checked():
    with pytest.raises(ValueError, match="ego must have shape"):
        Track(T, np.zeros((3, 4)), np.zeros((T.size, 4)), np.zeros(T.size), 4.5, (0.0, 3.7), (3.7, 3.7))
    with pytest.raises(ValueError, match="never both present"):
        classify(metrics(), Track(T, np.full((T.size, 4), np.nan), np.zeros((T.size, 4)), np.zeros(T.size),
                                  4.5, (0.0, 3.7), (3.7, 3.7)))
