"""Every tactical reward term's analytic gradient (through the dynamics, with respect to both
plans) against central finite differences, and the terminal value term on analytic tables."""

import numpy as np
import pytest

from hgtp_sumo.config.tactical import CarRewardConfig, TacticalConfig
from hgtp_sumo.tactical.problem import FOLLOWER, LEADER, TacticalProblem
from hgtp_sumo.tactical.terms import TERM_NAMES, strategic_state
from tactical_helpers import linear_table, smooth_table

ZERO = dict(lane=0.0, edge=0.0, speed_per_mps2=0.0, other_car=0.0, behind=0.0, control=0.0, terminal_scale=0.0)
ONLY = {
    "lane": dict(lane=1.0),
    "edge": dict(edge=-50.0),
    "speed": dict(speed_per_mps2=-0.0123),
    "other_car": dict(other_car=-60.0),
    "behind": dict(behind=-3.0),
    "control": dict(control=-0.1),
    "terminal": dict(terminal_scale=5.0),
}


def _problem(road, term, who, table=None, kind="kinematic"):
    car = CarRewardConfig(**{**ZERO, **ONLY[term]})
    cfg = TacticalConfig.preset("paper", vehicle={"kind": kind, "substeps": 1 if kind == "kinematic" else 5})
    cfg = cfg.model_copy(update={"leader" if who == LEADER else "follower": car})
    return TacticalProblem.from_config(cfg, road, table)


def _scene(prob, rng, who=LEADER):
    # Cars close together, the car `who` a little behind, one changing lanes, so that every term
    # has a non-trivial gradient.
    xL = np.zeros(prob.nx)
    xF = np.zeros(prob.nx)
    xL[:4] = [100.0, 1.2, 0.04, 30.0]
    xF[:4] = [104.0, 2.9, -0.02, 27.0]
    if who == FOLLOWER:
        xL[0], xF[0] = xF[0], xL[0] + 1.0
        xL[3], xF[3] = xF[3], xL[3]
    UL = np.column_stack([rng.uniform(-0.06, 0.06, prob.M), rng.uniform(-3.0, 2.0, prob.M)])
    UF = np.column_stack([rng.uniform(-0.06, 0.06, prob.M), rng.uniform(-3.0, 2.0, prob.M)])
    return xL, UL, xF, UF


def _fd(prob, who, xL, UL, xF, UF, wrt, h=1e-6):
    g = np.empty((prob.M, 2))
    for k in range(prob.M):
        for j in range(2):
            E = np.zeros((prob.M, 2))
            E[k, j] = h
            if wrt == "L":
                vp = prob.evaluate(who, xL, UL + E, xF, UF, want_grad=False).value
                vm = prob.evaluate(who, xL, UL - E, xF, UF, want_grad=False).value
            else:
                vp = prob.evaluate(who, xL, UL, xF, UF + E, want_grad=False).value
                vm = prob.evaluate(who, xL, UL, xF, UF - E, want_grad=False).value
            g[k, j] = (vp - vm) / (2 * h)
    return g


@pytest.mark.parametrize("who", [LEADER, FOLLOWER], ids=["leader", "follower"])
@pytest.mark.parametrize("term", list(ONLY))
def test_term_gradient_matches_finite_differences(road, term, who):
    table = smooth_table(3) if term == "terminal" else None
    prob = _problem(road, term, who, table)
    rng = np.random.default_rng(7)
    xL, UL, xF, UF = _scene(prob, rng, who)
    ev = prob.evaluate(who, xL, UL, xF, UF)
    # the named term carries the whole value, and it is not trivially zero
    assert ev.value == pytest.approx(ev.terms[term])
    assert abs(ev.value) > 1e-3
    scale = max(1.0, np.abs(ev.grad_leader).max(), np.abs(ev.grad_follower).max())
    np.testing.assert_allclose(ev.grad_leader, _fd(prob, who, xL, UL, xF, UF, "L"), atol=2e-6 * scale, rtol=1e-5)
    np.testing.assert_allclose(ev.grad_follower, _fd(prob, who, xL, UL, xF, UF, "F"), atol=2e-6 * scale, rtol=1e-5)
    if term in ("lane", "edge", "speed", "control"):  # these do not depend on the other car
        other = ev.grad_follower if who == LEADER else ev.grad_leader
        assert np.all(other == 0.0)


@pytest.mark.parametrize("dim", [3, 4])
def test_terminal_gradient_4d_and_dynamic_model(road, dim):
    prob = _problem(road, "terminal", FOLLOWER, smooth_table(dim), kind="dynamic")
    xL, UL, xF, UF = _scene(prob, np.random.default_rng(3))
    ev = prob.evaluate(FOLLOWER, xL, UL, xF, UF)
    np.testing.assert_allclose(ev.grad_leader, _fd(prob, FOLLOWER, xL, UL, xF, UF, "L"), atol=1e-5, rtol=1e-5)
    np.testing.assert_allclose(ev.grad_follower, _fd(prob, FOLLOWER, xL, UL, xF, UF, "F"), atol=1e-5, rtol=1e-5)


def test_terminal_term_is_scale_times_value_of_strategic_state(road):
    # linear tables: interpolation is exact, so the term equals scale * c . g(x_M)
    cL = [0.5, -2.0, 1.5]
    cF = [-0.25, 0.75, 3.0]
    table = linear_table(3, cL, cF, const=10.0)
    for who, coef in ((LEADER, cL), (FOLLOWER, cF)):
        prob = _problem(road, "terminal", who, table)
        xL, UL, xF, UF = _scene(prob, np.random.default_rng(5))
        ev = prob.evaluate(who, xL, UL, xF, UF)
        g = strategic_state(ev.states_leader[-1], ev.states_follower[-1], 3)
        assert ev.terms["terminal"] == pytest.approx(5.0 * (10.0 + np.dot(coef, g)), rel=1e-12)


def test_paper_preset_breakdown_sums_to_value(road):
    prob = TacticalProblem.from_config(TacticalConfig.preset("paper"), road, smooth_table(3))
    xL, UL, xF, UF = _scene(prob, np.random.default_rng(11))
    ev = prob.evaluate(LEADER, xL, UL, xF, UF)
    assert set(ev.terms) == set(TERM_NAMES)
    assert ev.value == pytest.approx(sum(ev.terms.values()))
    # sign conventions of the paper: penalties are negative, lane keeping positive
    assert ev.terms["lane"] > 0 and ev.terms["other_car"] < 0 and ev.terms["edge"] < 0 and ev.terms["control"] < 0


def test_lane_gains_must_match_the_road(road):
    cfg = TacticalConfig.preset("paper", leader={"lane_gains": [1.0, 4.0, 2.0]})
    with pytest.raises(ValueError, match="lane_gains"):
        TacticalProblem.from_config(cfg, road)


@pytest.mark.parametrize("dim", [3, 4])
def test_table_maps_value_and_gradient(road, dim):
    """``set_lateral_map(off3, -1, off4)``: a 3D table is read at ``d_table = off3 - d`` (mirrored),
    a 4D one at ``d - off4`` (exact on a linear table); the gradients against finite differences,
    for both cars."""
    cL = [0.5, -2.0, 1.5] if dim == 3 else [0.5, -2.0, 0.7, 1.5]
    cF = [-0.25, 0.75, 3.0] if dim == 3 else [-0.25, 0.75, -0.4, 3.0]
    off3, off4 = 4.1, 0.4  # keeps the scene inside the table (d 1.2 <-> 2.9)
    for who, coef in ((LEADER, cL), (FOLLOWER, cF)):
        prob = _problem(road, "terminal", who, linear_table(dim, cL, cF, const=10.0))
        prob.set_lateral_map(off3, -1.0, off4)
        xL, UL, xF, UF = _scene(prob, np.random.default_rng(5))
        ev = prob.evaluate(who, xL, UL, xF, UF)
        g = strategic_state(ev.states_leader[-1], ev.states_follower[-1], dim)
        if dim == 3:
            g[1] = off3 - g[1]
        else:
            g[1], g[2] = g[1] - off4, g[2] - off4
        assert ev.terms["terminal"] == pytest.approx(5.0 * (10.0 + np.dot(coef, g)), rel=1e-12)
    for who in (LEADER, FOLLOWER):
        prob = _problem(road, "terminal", who, smooth_table(dim))
        prob.set_lateral_map(3.7, -1.0, 0.4)
        xL, UL, xF, UF = _scene(prob, np.random.default_rng(3), who)
        ev = prob.evaluate(who, xL, UL, xF, UF)
        np.testing.assert_allclose(ev.grad_leader, _fd(prob, who, xL, UL, xF, UF, "L"), atol=1e-5, rtol=1e-5)
        np.testing.assert_allclose(ev.grad_follower, _fd(prob, who, xL, UL, xF, UF, "F"), atol=1e-5, rtol=1e-5)
