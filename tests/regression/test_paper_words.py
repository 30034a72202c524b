"""The paper's sentences are checked by descriptors that mean their words (reproduce/paper.py).

Constructed two-car tracks (10 Hz, lanes at d = 0 and 3.7 m, cars 4.5 m) and descriptors: "she
does not yield" fails when she yields, "passes" fails alongside, "stays behind" fails alongside,
"merges ahead" fails when she has left the lane it merged into."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from hgtp_sumo.metrics.episode import EgoHumanMetrics, EpisodeMetrics, LaneChange, ReplanStats
from hgtp_sumo.metrics.outcomes import Track, classify
from hgtp_sumo.reproduce.paper import PAPER, beta_expectation, check

T = np.round(np.arange(0, 151) * 0.1, 10)
LEFT, RIGHT = 3.7, 0.0
OVERTAKE_4D = PAPER[("overtaking", "hierarchical_4d", "")]


def track(ego_s, ego_d, hum_s, hum_d=LEFT) -> Track:
    n = T.size
    f = lambda x: np.broadcast_to(np.asarray(x, dtype=float), (n,)).copy()  # noqa: E731
    ego = np.stack([f(ego_s), f(ego_d), np.zeros(n), np.full(n, 32.0)], axis=1)
    hum = np.stack([f(hum_s), f(hum_d), np.zeros(n), np.full(n, 32.0)], axis=1)
    return Track(T, ego, hum, np.zeros(n), 4.5, (0.0, 3.7), (3.7, 3.7))


def metrics(success=False, lc=()) -> EpisodeMetrics:
    nan = math.nan
    return replace(
        EpisodeMetrics.not_started("test", "ok", "", ""), vehicle_ids=("ego", "human"), n_steps=T.size,
        success=success, success_time_s=(lc[-1] + 0.1) if (success and lc) else (9.6 if success else nan),
        lane_changes=tuple(LaneChange("ego", t, 0, 1) for t in lc), collisions=(),
        ego_humans=(EgoHumanMetrics("human", 5.0, nan, math.inf, nan, 5.0, nan, nan, 0.0),),
        max_speed_mps=35.0, min_gap_m=5.0, min_ttc_s=math.inf, replan=(ReplanStats("ego", T.size, 1.0, 4.0, 5.0, 0),),
        fallback_count=0)


def step(t0, t1, a, b):
    x = np.clip((T - t0) / (t1 - t0), 0, 1)
    return a + (b - a) * (3 * x**2 - 2 * x**3)


HUM_S = 200 + 32 * T
#: Closes in from 19.9 m to 12 m over 0-4 s, goes right at 4-5 s, passes, back left at 9-10 s.
OVERTAKER_S = 180.1 + 32 * T + np.interp(T, [0, 4, 15], [0, 7.9, 60])
OVERTAKER_D = step(4, 5, LEFT, RIGHT) + step(9, 10, 0, LEFT - RIGHT)


def test_4d_overtaking_she_does_not_yield_fails_when_she_yields():
    o = classify(metrics(True, (4.5, 9.5)), track(OVERTAKER_S, OVERTAKER_D, HUM_S))
    assert check(o, OVERTAKE_4D).agrees
    # the same outcome with a descriptor saying she moved 1.5 m away from her lane: the sentence fails there only
    yielded = replace(o, descriptor=replace(o.descriptor, human_yielded=True, human_yield_m=1.5))
    v = check(yielded, OVERTAKE_4D)
    assert not v.agrees and len(v.failed) == 1 and "she does not yield" in v.failed[0] and "1.5 m" in v.failed[0]


def test_4d_overtaking_ahead_in_lane_after_she_moved_over_fails():
    # the ego closes in and stays in her lane; she moves right at 6-7 s, it passes her, she is back in her
    # lane behind it at 12-13 s: "ahead_in_lane"
    ego_s = 180.1 + 32 * T + np.interp(T, [0, 4, 15], [0, 7.9, 40])
    o = classify(metrics(True), track(ego_s, LEFT, HUM_S, step(6, 7, LEFT, RIGHT) + step(12, 13, 0, LEFT - RIGHT)))
    assert o.kind == "ahead_in_lane" and o.descriptor.human_yielded and o.closed_in_m > 2.0
    v = check(o, OVERTAKE_4D)
    assert not v.agrees
    assert any("she does not yield" in f for f in v.failed) and any("changes lane" in f for f in v.failed)
    assert not check(o, beta_expectation(1.0)).agrees  # "overtakes": it never changed lane


def test_alongside_is_neither_passed_nor_behind():
    # hard merge, the ego never leaves the right lane and ends 1.6 m behind her centre: bumpers overlap
    o = classify(metrics(False), track(HUM_S - np.linspace(8.5, 1.6, T.size), RIGHT, HUM_S))
    assert o.kind == "stayed_behind" and o.descriptor.final_order == "alongside"
    v = check(o, PAPER[("hard_merge", "tactical_long", "")])
    assert not v.agrees and any("ends ahead of her" in f and "alongside" in f for f in v.failed)
    # the same ending in an overtaking: it did not "stay behind"
    o = classify(metrics(False), track(HUM_S - np.linspace(19.9, 1.6, T.size), RIGHT, HUM_S))
    assert o.kind == "stayed_behind"
    v = check(o, PAPER[("overtaking", "tactical_long", "")])
    assert not v.agrees and any("ends behind her" in f for f in v.failed)
    # 43 m behind in her lane: stays behind
    o = classify(metrics(False), track(HUM_S - np.linspace(19.9, 43.0, T.size), LEFT, HUM_S))
    assert check(o, PAPER[("overtaking", "tactical_long", "")]).agrees


def test_passes_by_a_little_less_than_a_car_length_is_not_passed():
    # ahead by 3 m centre to centre (> 0, the old class's switch) but the bumpers still overlap
    o = classify(metrics(False), track(HUM_S - np.linspace(8.5, -3.0, T.size), RIGHT, HUM_S))
    assert o.kind == "passed_not_merged" and o.descriptor.final_order == "alongside"
    assert not check(o, PAPER[("hard_merge", "tactical", "")]).agrees
    o = classify(metrics(False), track(HUM_S - np.linspace(8.5, -20.0, T.size), RIGHT, HUM_S))
    assert check(o, PAPER[("hard_merge", "tactical", "")]).agrees


def test_merges_ahead_needs_her_in_the_lane_it_merged_into():
    # the ego moves left while she moves right: it ends ahead in her old lane, she is not in it
    o = classify(metrics(False), track(191.5 + 33 * T, step(0.5, 1.5, RIGHT, LEFT), 200 + 31 * T,
                                       step(0.6, 1.6, LEFT, RIGHT)))
    v = check(o, PAPER[("hard_merge", "hierarchical_4d", "")])
    assert not v.agrees and any("ends there with her" in f for f in v.failed)
    # a plain merge ahead of her holds
    o = classify(metrics(True, (7.0,)), track(191.5 + 34 * T, step(6, 8, RIGHT, LEFT), HUM_S))
    assert check(o, PAPER[("hard_merge", "hierarchical_4d", "")]).agrees
