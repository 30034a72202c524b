"""The goal-speed rule's look-ahead over the lower limits ahead (one kernel over the lane nodes)
gives the same floats as its definition written with numpy over the nodes ahead: the lane by the
lane rule at each node, ``min(limit x speed_factor, max_speed)``, ``sqrt(wish^2 + 2 b (s' - s)+)``,
the least of them and the wish here."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from hgtp_sumo.road import load_road
from hgtp_sumo.shipped import NETS
from hgtp_sumo.tactical import speed_limits as SL
from hgtp_sumo.tactical.speed_limits import GoalSpeedRule


def _numpy_ahead(rule, road, s_m, d_m, v_mps, b):
    here = road.lanes_near(s_m, d_m)
    goal = rule.wish_mps(here.speed_limits_mps[max(here.lane_of(d_m, clamp=True), 0)])
    lanes = road.lanes
    reach = min(max(v_mps, 0.0) * SL.LOOKAHEAD_S + v_mps * v_mps / (2.0 * SL.ANTICIPATION_DECEL_MPS2),
                SL._MAX_LOOKAHEAD_M)
    i0, i1 = lanes.node(s_m), lanes.node(s_m + reach)
    if i1 <= i0:
        return goal
    nodes = np.arange(i0 + 1, i1 + 1)
    S = nodes * lanes.ds_m
    idx = lanes.grid().lane_index(S, np.full(S.shape, d_m), clamp=True)
    ok = idx >= 0
    if not np.any(ok):
        return goal
    lim = lanes.speeds[nodes[ok], idx[ok]]
    wish = np.minimum(lim * rule.speed_factor, rule.max_speed_mps)
    bound = np.sqrt(wish * wish + 2.0 * b * np.maximum(S[ok] - s_m, 0.0))
    return float(min(goal, bound.min()))


@pytest.mark.parametrize("road", [
    pytest.param(lambda: load_road(NETS / "onramp.net.xml", route=["in", "merge", "out"]), id="onramp"),
    pytest.param(lambda: load_road(NETS / "curved2.net.xml", from_edge="s0", to_edge="s4"), id="s-bend"),
])
def test_kernel_equals_the_numpy_definition(road):
    base = road()
    assert base.lanes is not None
    rng = np.random.default_rng(5)
    # lower limits here and there along the road, so that the bound binds at some points
    speeds = base.lanes.speeds.copy()
    speeds[rng.random(speeds.shape) < 0.2] *= 0.5
    road = replace(base, lanes=replace(base.lanes, speeds=speeds, _sets={}, _per_node={}))
    rules = (GoalSpeedRule(), GoalSpeedRule(1.07, 33.0), GoalSpeedRule(0.9, math.inf))
    bound_binds = 0
    for _ in range(400):
        s = float(rng.uniform(-10.0, road.length_m + 10.0))
        d = float(rng.uniform(-6.0, 12.0))
        v = float(rng.uniform(0.0, 40.0))
        for rule in rules:
            want = _numpy_ahead(rule, road, s, d, v, SL.ANTICIPATION_DECEL_MPS2)
            assert rule.goal_mps(road, s, d, v) == want
            top = _numpy_ahead(rule, road, s, d, v, SL.TOP_DECEL_MPS2)
            assert rule.top_mps(road, s, d, v, 0.1) == max(top, v - SL.TOP_DECEL_MPS2 * 0.1)
            here = road.lanes_near(s, d)
            bound_binds += want < rule.wish_mps(here.speed_limits_mps[max(here.lane_of(d, clamp=True), 0)])
    assert bound_binds > 0  # the look-ahead bound was exercised, not only the wish here
