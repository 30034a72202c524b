"""The replan wrapper: commands inside the bounds, result diagnostics, warm start, determinism,
and the safe fallback on an injected NaN, a NaN value table and a deadline overrun."""

import math

import numpy as np
import pytest

from hgtp_sumo.config.tactical import TacticalConfig
from hgtp_sumo.dynamics import D, SPEED, VehicleModel
from hgtp_sumo.tactical.fallback import fallback_plan
from hgtp_sumo.tactical.inits import initial_plan, shift_plan
from hgtp_sumo.tactical.planner import TacticalPlanner
from hgtp_sumo.tactical.problem import FOLLOWER, LEADER, TerminalValue
from hgtp_sumo.tactical.terms import TERM_NAMES
from tactical_helpers import smooth_table

XL = np.array([100.0, 3.7, 0.0, 30.0])
XF = np.array([118.0, 3.7, 0.0, 28.0])


def _inside(U, model):
    return np.all(U >= model.control_lo - 1e-12) and np.all(U <= model.control_hi + 1e-12)


@pytest.mark.parametrize("preset,inits", [("paper", None), ("paper_long", None),
                                          ("paper", ["shifted", "left", "right", "keep_speed_left", "keep_speed_right"])])
def test_plans_stay_inside_the_bounds_and_report_diagnostics(road, preset, inits):
    over = {} if inits is None else {"solver": {"inits": inits}}
    cfg = TacticalConfig.preset(preset, **over)
    pl = TacticalPlanner(cfg, road, smooth_table(3))
    rng = np.random.default_rng(0)
    for _ in range(4):
        xL = XL + rng.normal(scale=[2.0, 1.0, 0.03, 2.0])
        xF = XF + rng.normal(scale=[3.0, 1.0, 0.03, 2.0])
        r = pl.plan(xL, xF)
        assert not r.fallback, r.reason
        assert r.who == LEADER
        assert r.leader_controls.shape == (cfg.horizon_steps, 2)
        assert r.leader_states.shape == (cfg.horizon_steps + 1, 4)
        assert _inside(r.leader_controls, pl.model) and _inside(r.follower_controls, pl.model)
        np.testing.assert_allclose(r.leader_states[0], xL)
        assert set(r.terms) == set(TERM_NAMES) and r.objective == pytest.approx(sum(r.terms.values()))
        assert r.iterations > 0 and r.wall_s > 0.0 and r.init in cfg.solver.inits
        # the kept solution is the best of the initialisations
        assert r.per_init[r.init] == max(r.per_init.values())
        info = r.replan_info()
        assert info.wall_ms == pytest.approx(1e3 * r.wall_s) and not info.fallback


def test_replans_are_deterministic_and_warm_started(road):
    cfg = TacticalConfig.preset("paper")
    a, b = TacticalPlanner(cfg, road, smooth_table(3)), TacticalPlanner(cfg, road, smooth_table(3))
    ra = [a.plan(XL, XF), a.plan(XL + [3.0, 0, 0, 0], XF + [2.8, 0, 0, 0])]
    rb = [b.plan(XL, XF), b.plan(XL + [3.0, 0, 0, 0], XF + [2.8, 0, 0, 0])]
    for x, y in zip(ra, rb):
        assert np.array_equal(x.leader_controls, y.leader_controls)
        assert np.array_equal(x.follower_controls, y.follower_controls)
    # the second replan started from the first plan shifted by one step
    assert a.previous_plans[0] is not None
    b.reset()
    assert b.previous_plans == (None, None)
    np.testing.assert_array_equal(shift_plan(ra[0].leader_controls)[:-1], ra[0].leader_controls[1:])


def test_follower_respond_is_a_best_response_to_the_known_plan(road):
    cfg = TacticalConfig.preset("paper")
    pl = TacticalPlanner(cfg, road)
    UL = np.column_stack([np.full(5, -0.02), np.full(5, 1.0)])
    r = pl.respond(XL, XF, UL)
    assert r.who == FOLLOWER and not r.fallback
    np.testing.assert_array_equal(r.leader_controls, UL)
    ev0 = pl.problem.evaluate(FOLLOWER, XL, UL, XF, np.zeros((5, 2)))
    assert r.objective >= ev0.value
    assert r.objective == pytest.approx(sum(r.terms.values()))


def test_fallback_fires_on_an_injected_nan(road):
    pl = TacticalPlanner(TacticalConfig.preset("paper"), road)
    pl.inject_nan = True
    r = pl.plan(XL, XF)
    assert r.fallback and "non-finite" in r.reason
    assert math.isnan(r.objective) and r.replan_info().fallback
    r2 = pl.respond(XL, XF, np.zeros((5, 2)))
    assert r2.fallback and "NaN" in r2.reason


def test_fallback_fires_on_a_nan_value_table(road):
    t = smooth_table(3)
    bad = TerminalValue(t.dim, t.lo, t.step, t.shape, np.full_like(t.leader_flat, np.nan), t.follower_flat)
    pl = TacticalPlanner(TacticalConfig.preset("paper"), road, bad)
    r = pl.plan(XL, XF)
    assert r.fallback and "non-finite" in r.reason
    assert np.all(np.isfinite(r.leader_controls)) and _inside(r.leader_controls, pl.model)


def test_fallback_fires_on_a_deadline_overrun(road):
    cfg = TacticalConfig.preset("paper", solver={"deadline_s": 1e-6, "inits": ["shifted", "left", "right"]})
    pl = TacticalPlanner(cfg, road, smooth_table(3))
    r = pl.plan(XL, XF)
    assert r.fallback and "deadline" in r.reason
    assert r.wall_s < 0.05  # it stopped early instead of finishing all initialisations


def test_fallback_plan_keeps_the_lane_and_brakes_gently(road):
    cfg = TacticalConfig.preset("paper")
    model = VehicleModel(**cfg.vehicle.model_dump())
    x0 = np.array([100.0, 4.4, 0.03, 30.0])  # left of the left lane centre, heading further left
    U, X = fallback_plan(model, x0, 20, 0.1, np.array(road.lane_centers_m), cfg.fallback)
    assert _inside(U, model)
    assert np.all(U[:, 1] >= -cfg.fallback.decel_mps2 - 1e-12) and np.all(U[:, 1] < 0)
    assert np.all(np.diff(X[:, SPEED]) < 0)
    assert abs(X[-1, D] - 3.7) < abs(x0[D] - 3.7)  # back toward the lane centre
    assert np.all(X[:, D] < 5.55 - 0.9)  # never near the road edge


def test_initial_plans(road):
    model = VehicleModel()
    x0 = np.array([0.0, 0.0, 0.0, 30.0])
    assert np.all(initial_plan("left", model, 5, x0)[:, 0] == model.steer_max_rad)
    assert np.all(initial_plan("right", model, 5, x0)[:, 0] == -model.steer_max_rad)
    ks = initial_plan("keep_speed", model, 5, x0)
    assert ks[0, 1] == pytest.approx(model.drag_per_m * 900.0)
    prev = np.arange(10.0).reshape(5, 2) * 0.01
    sh = initial_plan("shifted", model, 5, x0, prev)
    np.testing.assert_allclose(sh[:4], prev[1:])
    np.testing.assert_allclose(sh[4], prev[4])
    np.testing.assert_array_equal(initial_plan("shifted", model, 5, x0, None), ks)
    with pytest.raises(ValueError, match="init"):
        initial_plan("zigzag", model, 5, x0)


@pytest.mark.parametrize("over", [
    {"vehicle": {"kind": "dynamic", "substeps": 5}},
    {"solver": {"influence": True}},
    {"solver": {"method": "nested", "deadline_s": 2.0}},
    {"solver": {"method": "nested", "influence": True, "deadline_s": 5.0, "max_iter": 5}},
    {"solver": {"backend": "scipy", "deadline_s": 2.0}},
], ids=["dynamic_model", "ibr_influence", "nested", "nested_influence", "scipy"])
def test_solver_options_plan_without_fallback(road, over):
    cfg = TacticalConfig.preset("paper", **over)
    pl = TacticalPlanner(cfg, road, smooth_table(3))
    r = pl.plan(XL, XF)
    assert not r.fallback, r.reason
    assert r.leader_states.shape[1] == pl.model.nx
    assert _inside(r.leader_controls, pl.model) and _inside(r.follower_controls, pl.model)
    if cfg.solver.influence:
        assert r.influence_s > 0.0
    else:
        assert r.influence_s == 0.0
    # a second replan warm-starts from the first and also succeeds
    r2 = pl.plan(r.leader_states[1], r.follower_states[1])
    assert not r2.fallback, r2.reason


def test_solver_memory_setting_is_read(road):
    """``solver.memory`` reaches the L-BFGS (a setting the solver reads)."""
    x = np.array([100.0, 0.2, 0.01, 30.0])
    y = np.array([112.0, 3.5, -0.01, 28.0])
    iters = {}
    for mem in (1, 8):
        cfg = TacticalConfig.preset("paper", solver={"memory": mem, "max_iter": 60, "ibr_rounds": 5})
        r = TacticalPlanner(cfg, road, smooth_table(3)).plan(x, y)
        assert not r.fallback
        iters[mem] = (r.iterations, r.n_evals, r.objective)
    assert iters[1] != iters[8]
