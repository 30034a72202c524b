"""The belief-weighted terminal value: a packed mixture of 3D and 4D tables, each on
its own strategic-state projection, against a table-by-table re-derivation, with its gradient
against finite differences; a one-table mixture is the table itself."""

import numpy as np
import pytest

from hgtp_sumo.tactical.problem import FOLLOWER, LEADER, MixtureTerminalValue
from tactical_helpers import smooth_table
from test_terms import _fd, _problem, _scene


def _mixture():
    a, b = smooth_table(3), smooth_table(4)
    # a third part: the 4D table with its values negated and shifted (so parts truly differ)
    c = type(b)(4, b.lo, b.step, b.shape, -0.5 * b.leader_flat + 2.0, 3.0 * b.follower_flat - 1.0)
    return MixtureTerminalValue([a, b, c], names=["3d", "4d", "4d_neg"])


@pytest.mark.parametrize("who", [LEADER, FOLLOWER], ids=["leader", "follower"])
def test_mixture_value_is_the_weighted_sum_of_its_tables(road, who):
    mix = _mixture()
    wL, wF = np.array([0.2, 0.5, 0.3]), np.array([0.0, 1.0, 0.0])
    mix.set_weights(wL, wF)
    prob = _problem(road, "terminal", who, mix)
    xL, UL, xF, UF = _scene(prob, np.random.default_rng(11), who)
    ev = prob.evaluate(who, xL, UL, xF, UF)
    w = wL if who == LEADER else wF
    direct = sum(w[m] * tv.value(who, ev.states_leader[-1], ev.states_follower[-1]) for m, tv in enumerate(mix.parts))
    assert ev.terms["terminal"] == pytest.approx(5.0 * direct, rel=1e-12, abs=1e-12)
    assert ev.terms["terminal"] == pytest.approx(5.0 * mix.value(who, ev.states_leader[-1], ev.states_follower[-1]), rel=1e-12)
    assert abs(ev.terms["terminal"]) > 1e-2


@pytest.mark.parametrize("who", [LEADER, FOLLOWER], ids=["leader", "follower"])
def test_mixture_gradient_matches_finite_differences(road, who):
    mix = _mixture()
    mix.set_weights(np.array([0.25, 0.45, 0.3]), np.array([0.6, 0.1, 0.3]))
    prob = _problem(road, "terminal", who, mix)
    xL, UL, xF, UF = _scene(prob, np.random.default_rng(4), who)
    ev = prob.evaluate(who, xL, UL, xF, UF)
    scale = max(1.0, np.abs(ev.grad_leader).max(), np.abs(ev.grad_follower).max())
    np.testing.assert_allclose(ev.grad_leader, _fd(prob, who, xL, UL, xF, UF, "L"), atol=2e-6 * scale, rtol=1e-5)
    np.testing.assert_allclose(ev.grad_follower, _fd(prob, who, xL, UL, xF, UF, "F"), atol=2e-6 * scale, rtol=1e-5)
    # the 4D parts feel the follower's lateral position, so its gradient is not zero
    assert np.abs(ev.grad_follower).max() > 1e-4


def test_weights_are_seen_in_place_and_one_hot_equals_the_single_table(road):
    mix = _mixture()
    single = _problem(road, "terminal", LEADER, mix.parts[1])
    prob = _problem(road, "terminal", LEADER, mix)
    xL, UL, xF, UF = _scene(prob, np.random.default_rng(2))
    mix.set_weights(np.array([0.0, 1.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    a = prob.evaluate(LEADER, xL, UL, xF, UF)
    b = single.evaluate(LEADER, xL, UL, xF, UF)
    assert a.value == b.value  # bit-identical: weight 1 times the same interpolation
    np.testing.assert_array_equal(a.grad_leader, b.grad_leader)
    mix.set_weights(np.array([1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]))  # same problem object
    c = prob.evaluate(LEADER, xL, UL, xF, UF)
    assert c.value != a.value
    with pytest.raises(ValueError):
        mix.set_weights(np.array([np.nan, 0.5, 0.5]), np.array([1.0, 0.0, 0.0]))


def _mapped(tv, who, xL, xF, off3, sgn3, off4):
    """A table's value at the mapped strategic state (the kernels' lateral map, re-derived)."""
    xL, xF = xL.copy(), xF.copy()
    off, sgn = (off3, sgn3) if tv.dim == 3 else (off4, 1.0)
    xL[1], xF[1] = sgn * (xL[1] - off), sgn * (xF[1] - off)
    return tv.value(who, xL, xF)


@pytest.mark.parametrize("who", [LEADER, FOLLOWER], ids=["leader", "follower"])
def test_each_table_of_a_mixture_has_its_own_dimensions_lateral_map(road, who):
    """The adaptive planner's mixture: its 3D table read through the 3D map (here mirrored), its
    4D tables through the 4D one (tactical/planner.table_map gives both)."""
    mix = _mixture()
    mix.set_weights(np.array([0.25, 0.45, 0.3]), np.array([0.6, 0.1, 0.3]))
    prob = _problem(road, "terminal", who, mix)
    off3, sgn3, off4 = 4.1, -1.0, 0.4  # the scene's d (1.2, 2.9) stays inside both tables
    prob.set_lateral_map(off3, sgn3, off4)
    xL, UL, xF, UF = _scene(prob, np.random.default_rng(4), who)
    ev = prob.evaluate(who, xL, UL, xF, UF)
    w = mix.weights(who)
    direct = sum(w[m] * _mapped(tv, who, ev.states_leader[-1], ev.states_follower[-1], off3, sgn3, off4)
                 for m, tv in enumerate(mix.parts))
    assert ev.terms["terminal"] == pytest.approx(5.0 * direct, rel=1e-12, abs=1e-12)
    unmapped = sum(w[m] * tv.value(who, ev.states_leader[-1], ev.states_follower[-1]) for m, tv in enumerate(mix.parts))
    assert abs(direct - unmapped) > 1e-3  # the maps matter here
    scale = max(1.0, np.abs(ev.grad_leader).max(), np.abs(ev.grad_follower).max())
    np.testing.assert_allclose(ev.grad_leader, _fd(prob, who, xL, UL, xF, UF, "L"), atol=2e-6 * scale, rtol=1e-5)
    np.testing.assert_allclose(ev.grad_follower, _fd(prob, who, xL, UL, xF, UF, "F"), atol=2e-6 * scale, rtol=1e-5)
