"""The tactical lane and edge terms on a road whose lanes change (the real on-ramp net, no SUMO):
an ending lane the car has left is not offered; the lanes are taken at each step's predicted
``s``; the kernel's per-step rows have exact gradients and reduce to one cross-section."""

from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config.tactical import CarRewardConfig, TacticalConfig
from hgtp_sumo.road import load_road
from hgtp_sumo.tactical.problem import LEADER, TacticalProblem
from hgtp_sumo.tactical.terms import lanes_along, lanes_for_car

NET = Path(__file__).resolve().parents[2] / "sumo_nets" / "onramp.net.xml"
CAR = CarRewardConfig(lane_gains=[1.0, 4.0, 1.0])
# merge_0 (d = -3.7 m, the acceleration lane) ends at s = 896 m; merge_1 (d = 0) and merge_2 go on


@pytest.fixture(scope="module")
def ramp_road():
    return load_road(NET, route=["in", "merge", "out"])


def test_an_ending_lane_the_car_has_left_is_outside_its_road_edges(ramp_road):
    # 120 m before the end at 30 m/s: 4 s, within lane_entry_lookahead_s (5 s), beyond the 3 s
    c, g, lo, hi = lanes_for_car(ramp_road, CAR, 776.0, 30.0, 0.0)  # in merge_1
    np.testing.assert_allclose(c, [0.0, 3.7], atol=1e-9)
    assert lo == pytest.approx(-1.85) and hi == pytest.approx(5.55)
    np.testing.assert_allclose(g, [4.0, 1.0])
    for d in (-3.7, -5.0):  # in it, or beside the road on its right (joining it): still offered
        c, g, lo, hi = lanes_for_car(ramp_road, CAR, 776.0, 30.0, d)
        np.testing.assert_allclose(c, [-3.7, 0.0, 3.7], atol=1e-9)
        assert lo == pytest.approx(-5.55)
        np.testing.assert_allclose(g, [1.0, 4.0, 1.0])  # it continues beyond 3 s: its gain holds
    # within lane_end_lookahead_s (3 s) of its end it is offered to nobody, the car in it included
    for d in (-3.7, 0.0):
        c, g, lo, hi = lanes_for_car(ramp_road, CAR, 836.0, 30.0, d)
        np.testing.assert_allclose(c, [0.0, 3.7], atol=1e-9)
        assert lo == pytest.approx(-1.85)
    # further back (beyond 5 s of travel) the car in merge_1 may still go there
    c, _, lo, _ = lanes_for_car(ramp_road, CAR, 700.0, 30.0, 0.0)
    assert len(c) == 3 and lo == pytest.approx(-5.55)
    off = CarRewardConfig(lane_gains=[1.0, 4.0, 1.0], lane_entry_lookahead_s=0.0)
    assert len(lanes_for_car(ramp_road, off, 776.0, 30.0, 0.0)[0]) == 3


def test_lanes_at_each_predicted_s_where_the_layout_changes_within_the_horizon(ramp_road):
    # in in_0 at 30 m/s, 8 m before the acceleration lane begins (s = 601.7 m): it appears
    # within the 0.5 s horizon
    s0, v, M, dt = 594.0, 30.0, 5, 0.1
    C, G, lo, hi = lanes_along(ramp_road, CAR, s0, v, 0.0, M, dt)
    assert C.shape[0] == M + 1
    for k in range(M + 1):
        c, g, l, h = lanes_for_car(ramp_road, CAR, s0 + v * k * dt, v, 0.0)
        n = len(c)
        np.testing.assert_array_equal(C[k, :n], c)
        np.testing.assert_array_equal(G[k, :n], g)
        assert np.all(G[k, n:] == 0.0)
        assert (lo[k], hi[k]) == (l, h)
    assert lo[0] == pytest.approx(-1.85) and lo[-1] == pytest.approx(-5.55)  # the lane has begun
    # where nothing changes within the horizon: one cross-section, that of the first step (on the
    # S-bend too, whose projected lane centres wander by up to 5.4 cm along s)
    C, G, lo, hi = lanes_along(ramp_road, CAR, 700.0, v, 0.0, M, dt)
    assert C.shape[0] == 1
    bend = load_road(NET.with_name("curved2.net.xml"), from_edge="s0", to_edge="s4")
    two = CarRewardConfig(lane_gains=[1.0, 4.0])
    for s in np.arange(100.0, 1700.0, 7.3):
        C, G, lo, hi = lanes_along(bend, two, s, v, 1.0, M, dt)
        c, g, l, h = lanes_for_car(bend, two, s, v, 1.0)
        assert C.shape[0] == 1 and np.array_equal(C[0], c) and (lo[0], hi[0]) == (l, h), s


def _problem():
    zero = dict(speed_per_mps2=0.0, other_car=0.0, behind=0.0, control=0.0, terminal_scale=0.0)
    car = CarRewardConfig(lane=1.0, edge=-50.0, lane_gains=[1.0, 4.0, 1.0], **zero)
    cfg = TacticalConfig.preset("paper", vehicle={"kind": "kinematic", "substeps": 1})
    cfg = cfg.model_copy(update={"leader": car, "follower": car})
    road = load_road(NET, route=["in", "merge", "out"])
    return TacticalProblem.from_config(cfg, road, None)


def test_per_step_rows_have_exact_gradients_and_one_row_is_the_same_float_sum():
    prob = _problem()
    rng = np.random.default_rng(3)
    xL = np.zeros(prob.nx)
    xF = np.zeros(prob.nx)
    xL[:4] = [890.0, -2.6, 0.03, 30.0]
    xF[:4] = [870.0, 3.7, 0.0, 28.0]
    UL = np.column_stack([rng.uniform(-0.06, 0.06, prob.M), rng.uniform(-3.0, 2.0, prob.M)])
    UF = np.zeros((prob.M, 2))
    # one cross-section repeated on every row = that cross-section once, bit for bit
    c1, g1 = np.array([-3.7, 0.0, 3.7]), np.array([0.0, 4.0, 1.0])
    prob.set_lanes(LEADER, c1, g1, -5.55, 5.55)
    one = prob.evaluate(LEADER, xL, UL, xF, UF)
    R = prob.M + 1
    prob.set_lanes(LEADER, np.tile(c1, (R, 1)), np.tile(g1, (R, 1)), np.full(R, -5.55), np.full(R, 5.55))
    rows = prob.evaluate(LEADER, xL, UL, xF, UF)
    assert rows.value == one.value and np.array_equal(rows.grad_leader, one.grad_leader)
    # rows that differ (a lane ends mid-horizon, padded): analytic gradient = finite differences
    C = np.tile(c1, (R, 1))
    G = np.tile(g1, (R, 1))
    lo, hi = np.full(R, -5.55), np.full(R, 5.55)
    C[3:] = [0.0, 3.7, 0.0]
    G[3:] = [4.0, 1.0, 0.0]
    lo[3:] = -1.85
    prob.set_lanes(LEADER, C, G, lo, hi)
    ev = prob.evaluate(LEADER, xL, UL, xF, UF)
    assert ev.value != one.value
    h = 1e-6
    fd = np.empty((prob.M, 2))
    for k in range(prob.M):
        for j in range(2):
            E = np.zeros((prob.M, 2))
            E[k, j] = h
            fd[k, j] = (prob.evaluate(LEADER, xL, UL + E, xF, UF, want_grad=False).value
                        - prob.evaluate(LEADER, xL, UL - E, xF, UF, want_grad=False).value) / (2 * h)
    scale = max(1.0, np.abs(ev.grad_leader).max())
    np.testing.assert_allclose(ev.grad_leader, fd, atol=2e-6 * scale, rtol=1e-5)
