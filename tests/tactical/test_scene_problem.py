"""The tactical problem as a scene: ego + partner + K predicted others.

Exact gradients with K > 0 (and without a partner) against central finite differences, the
others' terms against the pair terms they reuse, the no-partner game, and the follower's warm
start keyed by the partner's id."""

import numpy as np
import pytest

from hgtp_sumo.config.tactical import TacticalConfig
from hgtp_sumo.scene.predict import constant_velocity
from hgtp_sumo.tactical.planner import TacticalPlanner
from hgtp_sumo.tactical.problem import FOLLOWER, LEADER, TacticalProblem
from hgtp_sumo.tactical.terms import RP_BEHIND_HW, RP_BEHIND_SLOPE, RP_W_BEHIND
from tactical_helpers import smooth_table
from test_terms import _fd, _scene

# eight others around both cars: ahead, behind, beside, one changing lanes
OTHERS = np.array([
    [106.0, 0.3, 0.0, 25.0], [95.0, 3.5, 0.01, 31.0], [112.0, 3.9, -0.03, 26.0], [99.0, 1.9, 0.05, 29.0],
    [120.0, 0.0, 0.0, 20.0], [88.0, 0.1, 0.0, 33.0], [103.0, 5.0, 0.0, 27.0], [140.0, 3.7, 0.0, 30.0],
])


def _problem(road, table=None, **over):
    cfg = TacticalConfig.preset("paper", **over)
    return TacticalProblem.from_config(cfg, road, table)


@pytest.mark.parametrize("pair", [True, False], ids=["partner", "alone"])
@pytest.mark.parametrize("who", [LEADER, FOLLOWER], ids=["leader", "follower"])
def test_gradients_with_eight_others_match_finite_differences(road, who, pair):
    prob = _problem(road, smooth_table(3))
    prob.set_others(constant_velocity(OTHERS, prob.M, prob.dt_s))
    prob.set_pair(pair)
    assert prob.n_others == 8
    xL, UL, xF, UF = _scene(prob, np.random.default_rng(17), who)
    ev = prob.evaluate(who, xL, UL, xF, UF)
    assert abs(ev.terms["other_car"]) > 1e-3  # the others are felt
    if who == LEADER:  # (the paper's follower has no behind term)
        assert abs(ev.terms["behind"]) > 1e-3
    assert ev.value == pytest.approx(sum(ev.terms.values()))
    scale = max(1.0, np.abs(ev.grad_leader).max(), np.abs(ev.grad_follower).max())
    np.testing.assert_allclose(ev.grad_leader, _fd(prob, who, xL, UL, xF, UF, "L"), atol=2e-6 * scale, rtol=1e-5)
    np.testing.assert_allclose(ev.grad_follower, _fd(prob, who, xL, UL, xF, UF, "F"), atol=2e-6 * scale, rtol=1e-5)
    if not pair:  # alone: nothing of the partner's plan enters the reward
        other = ev.grad_follower if who == LEADER else ev.grad_leader
        assert np.all(other == 0.0) and ev.terms["terminal"] == 0.0


def test_an_other_car_adds_exactly_the_pair_terms_of_a_car_on_that_path(road):
    """A predicted other on the partner's own rollout adds the partner's other-car and behind
    terms once more: the same formulas, no gradient through the prediction (the others' behind
    fade set so far out that it is exactly 1 in float64)."""
    prob = _problem(road, others={"behind_range_m": 500.0})
    xL, UL, xF, UF = _scene(prob, np.random.default_rng(2))
    base = prob.evaluate(LEADER, xL, UL, xF, UF)
    prob.set_others(base.states_follower[None, :, :4])
    both = prob.evaluate(LEADER, xL, UL, xF, UF)
    for term in ("other_car", "behind"):
        assert both.terms[term] == pytest.approx(2.0 * base.terms[term], rel=1e-12)
    for term in ("lane", "edge", "speed", "control"):
        assert both.terms[term] == base.terms[term]
    np.testing.assert_array_equal(both.grad_follower, base.grad_follower)  # the prediction is fixed


def test_the_others_behind_term_fades_with_distance_the_partners_does_not(road):
    """Behind an other car in its lane: about the full weight 10 m behind it, half at
    ``behind_range_m`` (30 m), nothing 100 m behind; the partner's behind term is the paper's at
    any distance."""
    prob = _problem(road)
    xL, UL, xF, UF = _scene(prob, np.random.default_rng(2))
    rp = prob.rp[LEADER]
    w, b, h = rp[RP_W_BEHIND], rp[RP_BEHIND_SLOPE], rp[RP_BEHIND_HW]

    def sig(z):
        return 1.0 / (1.0 + np.exp(-z))

    def expected(gap_m):  # in the lane (dd = 0), gap_m behind, the fade at 30 m with 0.2/m
        return sig(b * h) ** 2 * sig(b * gap_m) * sig(0.2 * (30.0 - gap_m))

    def behind_of_other(gap_m):
        ev0 = prob.evaluate(LEADER, xL, UL, xF, UF)
        car = ev0.states_leader[:, :4].copy()
        car[:, 0] += gap_m  # the same lane, gap_m ahead of the ego all along the horizon
        prob.set_others(car[None])
        ev = prob.evaluate(LEADER, xL, UL, xF, UF)
        prob.set_others(None)
        return (ev.terms["behind"] - ev0.terms["behind"]) / (w * prob.M)

    near, half, far = behind_of_other(10.0), behind_of_other(30.0), behind_of_other(100.0)
    assert near == pytest.approx(expected(10.0), rel=1e-9) and near > 0.97
    assert half == pytest.approx(expected(30.0), rel=1e-9) and half == pytest.approx(0.5, rel=1e-2)
    assert far == pytest.approx(expected(100.0), rel=1e-9) and abs(far) < 1e-5
    # the partner 100 m ahead in the ego's lane: the paper's saturated term, full weight
    xF2 = np.array(xL, dtype=float)
    xF2[0] += 100.0
    ev = prob.evaluate(LEADER, xL, UL, xF2, np.zeros_like(UF))
    assert ev.terms["behind"] == pytest.approx(w * prob.M, rel=1e-2)


def test_no_others_is_bit_identical_to_the_pair(road):
    prob = _problem(road, smooth_table(3))
    xL, UL, xF, UF = _scene(prob, np.random.default_rng(4))
    a = prob.evaluate(LEADER, xL, UL, xF, UF)
    prob.set_others(constant_velocity(OTHERS, prob.M, prob.dt_s))
    prob.set_others(np.zeros((0, prob.M + 1, 4)))
    b = prob.evaluate(LEADER, xL, UL, xF, UF)
    assert a.value == b.value and a.terms == b.terms
    np.testing.assert_array_equal(a.grad_leader, b.grad_leader)
    np.testing.assert_array_equal(a.grad_follower, b.grad_follower)


def test_alone_the_plan_has_no_phantom_car_and_feels_the_others(road):
    pl = TacticalPlanner(TacticalConfig.preset("paper"), road, smooth_table(3))
    x = np.array([100.0, 0.0, 0.0, 30.0])
    free = pl.plan(x, None)
    assert free.alone and not free.fallback and np.all(np.isnan(free.follower_states))
    assert free.terms["terminal"] == 0.0 and free.terms["other_car"] == 0.0 and free.replan_info().partner == ""
    # a slow car 12 m ahead in the lane: the plan brakes or leaves the lane compared with free road
    slow = constant_velocity(np.array([[112.0, 0.0, 0.0, 22.0]]), pl.M, pl.cfg.dt_s)
    pl.reset()
    r = pl.plan(x, None, others=slow)
    assert r.alone and r.n_others == 1 and r.terms["other_car"] < 0.0
    gap_free = 112.0 + 22.0 * 0.5 - free.leader_states[-1, 0]
    gap = 112.0 + 22.0 * 0.5 - r.leader_states[-1, 0]
    moved = abs(r.leader_states[-1, 1] - free.leader_states[-1, 1])
    assert gap > gap_free + 0.05 or moved > 0.05


def test_the_follower_warm_start_is_keyed_by_the_partner_id(road):
    cfg = TacticalConfig.preset("paper")
    xL = np.array([100.0, 0.0, 0.0, 30.0])
    xA = np.array([115.0, 3.7, 0.0, 28.0])
    xB = np.array([92.0, 3.7, 0.0, 33.0])
    a = TacticalPlanner(cfg, road, smooth_table(3))
    ra = a.plan(xL, xA, partner_id="A")
    assert a.previous_plans[1] is not None
    # the partner switches to B: the follower starts from B's own keep-speed plan, exactly as a
    # planner that never saw A (given the same leader warm start)
    rb = a.plan(xL + [3.0, 0, 0, 0], xB + [3.3, 0, 0, 0], partner_id="B")
    fresh = TacticalPlanner(cfg, road, smooth_table(3))
    fresh.set_leader_warm_start(ra.leader_controls)
    rf = fresh.plan(xL + [3.0, 0, 0, 0], xB + [3.3, 0, 0, 0], partner_id="B")
    np.testing.assert_array_equal(rb.leader_controls, rf.leader_controls)
    np.testing.assert_array_equal(rb.follower_controls, rf.follower_controls)
    assert rb.partner == "B" and rb.replan_info().partner == "B"
    # ... whereas with the same partner id A's plan is the warm start (a different solve path)
    same = TacticalPlanner(cfg, road, smooth_table(3))
    same.plan(xL, xA, partner_id="A")
    rs = same.plan(xL + [3.0, 0, 0, 0], xB + [3.3, 0, 0, 0], partner_id="A")
    assert not np.array_equal(rs.follower_controls, rf.follower_controls)
