"""Metrics take lanes at each car's ``s`` (real on-ramp net, no SUMO): lane indices renumbered at
an added / ended lane are not lane changes, a border crossing is; off-road is measured against the
road edges where the car is; the success lane is the other's lane seen at the ego's ``s``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config.scenario import SuccessConfig
from hgtp_sumo.metrics import compute
from hgtp_sumo.metrics.outcomes import classify, track_from_log
from hgtp_sumo.road import load_road

from metrics_logs import build_log

NET = Path(__file__).resolve().parents[2] / "sumo_nets" / "onramp.net.xml"


@pytest.fixture(scope="module")
def road():
    # in (2 lanes) -> merge (3: an acceleration lane added on the right, ending at s ~ 896 m) -> out (2)
    return load_road(NET, route=["in", "merge", "out"])


def _log(road, states, ids):
    from dataclasses import replace

    log = build_log(states, ids=ids)
    return replace(log, lane_centers_m=road.lane_centers_m, lane_widths_m=road.lane_widths_m, lane_grid=road.lane_grid)


def _car(n, s0, v, d):
    t = np.arange(n) * 0.1
    d = np.broadcast_to(np.asarray(d, dtype=float), (n,))
    return np.column_stack([s0 + v * t, d, np.zeros(n), np.full(n, v)])


def test_renumbering_at_an_added_lane_is_not_a_lane_change_a_crossing_is(road):
    n = 150  # 15 s at 30 m/s: s 540 -> 987 m, through 'in', 'merge' and onto 'out'
    ego = _car(n, 540.0, 30.0, 0.0)  # the through lane: in_0 -> merge_1 -> out_0, never moves
    t = np.arange(n) * 0.1
    # the human starts in the acceleration lane (d = -3.7) at s = 620 m and moves over at t = 4 s
    d_h = np.where(t < 4.0, -3.7, np.where(t < 6.0, -3.7 + 3.7 * (t - 4.0) / 2.0, 0.0))
    hum = _car(n, 620.0, 25.0, d_h)
    m = compute(_log(road, np.stack([ego, hum], axis=1), ("ego", "human")), SuccessConfig(kind="no_collision"))
    assert [lc.vehicle_id for lc in m.lane_changes] == ["human"]
    lc = m.lane_changes[0]
    assert (lc.from_lane, lc.to_lane) == (0, 1)  # on 'merge': acceleration lane 0 -> through lane 1
    assert 4.9 < lc.time_s < 5.1  # the border at d = -1.85 is crossed halfway through the move
    assert m.final_lanes == (0, 0)  # both on 'out', where the through lane is lane 0 again
    assert m.offroad_steps == (0, 0)
    # with one global cross-section (the route's first, 'in') the ego would never change lanes
    # either, but the human would start "off the road" and its crossing would be misplaced


def test_off_road_is_measured_where_the_car_is(road):
    n = 120
    ego = _car(n, 800.0, 25.0, 0.0)
    hum = _car(n, 780.0, 25.0, -3.7)  # stays in the acceleration lane past its end (s ~ 896 m)
    m = compute(_log(road, np.stack([ego, hum], axis=1), ("ego", "human")), SuccessConfig(kind="no_collision"))
    s_h = hum[:, 0]
    end_of_lane = road.lane_grid.edges(s_h)[0] > -3.7  # steps where that lane is gone
    assert m.offroad_steps[0] == 0
    assert 0 < m.offroad_steps[1] <= int(end_of_lane.sum()) + 2
    assert m.offroad_steps[1] >= int(end_of_lane.sum()) - 2


def test_success_lane_is_the_others_lane_seen_at_the_egos_s(road):
    n = 60
    ego = _car(n, 905.0, 30.0, 0.0)  # on 'out': lane 0
    hum = _car(n, 850.0, 30.0, 0.0)  # behind on 'merge': the same lane, there numbered 1
    log = _log(road, np.stack([ego, hum], axis=1), ("ego", "human"))
    m = compute(log, SuccessConfig(kind="ahead_in_lane"))
    assert m.success, m.success_reason
    assert m.success_lane == 0
    out = classify(m, track_from_log(log))
    assert out.scenario_kind == "overtake"  # one lane, compared in the ego's cross-section


def test_the_lane_rule_is_one_function_for_road_metrics_and_outcomes(road):
    # road LaneSet.lane_of, the metrics' LaneGrid and the outcome Track give one answer
    from hgtp_sumo.metrics.episode import lane_index

    rng = np.random.default_rng(3)
    s = rng.uniform(0.0, road.length_m, 400)
    d = rng.uniform(-6.0, 2.5, 400)
    grid = road.lane_grid
    got = grid.lane_index(s, d, clamp=False)
    want = np.array([road.lanes_at(float(a)).lane_of(float(b)) for a, b in zip(s, d)])
    assert np.array_equal(got, want)
    clamped = grid.lane_index(s, d)
    assert np.all(clamped >= 0)
    assert np.array_equal(clamped[want >= 0], want[want >= 0])
    c, w = (0.0, 3.7), (3.7, 3.7)
    dd = np.linspace(-3.0, 7.0, 101)
    assert np.array_equal(lane_index(dd, c, w), np.where(dd < 1.85, 0, 1))
