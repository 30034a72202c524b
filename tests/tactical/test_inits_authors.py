"""The authors' initialisation schemes (``INIT_PLAN_SCHEME``) as options of our tactical planner:
each produces the initial plan their ``NestedMaximizer.get_init_plan_*`` produces, schemes of
several plans expand in their order, the planner and the optimizer human's response solve from
each, and the defaults are unchanged."""

import numpy as np
import pytest

from hgtp_sumo.config import ConfigError
from hgtp_sumo.config.tactical import TacticalConfig
from hgtp_sumo.dynamics import VehicleModel
from hgtp_sumo.tactical.inits import SCHEMES, expand_inits, initial_plan
from hgtp_sumo.tactical.planner import TacticalPlanner

X0 = np.array([0.0, 0.0, 0.0, 30.0])
#: A previous plan (M = 5) with distinct steering and acceleration on every step.
PREV = np.array([[0.01, 1.0], [0.02, -1.0], [-0.03, 2.0], [0.04, -2.0], [0.05, 0.5]])


@pytest.fixture
def model():
    return VehicleModel()


def test_prev_opt_is_the_previous_plan_not_advanced_with_a_zero_last_control(model):
    U = initial_plan("prev_opt", model, 5, X0, PREV)
    np.testing.assert_array_equal(U[:4], PREV[:4])  # their plan[:-1]: u_0 .. u_{M-2}, not shifted
    np.testing.assert_array_equal(U[4], [0.0, 0.0])  # + default_control
    np.testing.assert_array_equal(initial_plan("prev_opt", model, 5, X0, None), np.zeros((5, 2)))


def test_previous_is_the_previous_plan_unchanged(model):
    np.testing.assert_array_equal(initial_plan("previous", model, 5, X0, PREV), PREV)
    np.testing.assert_array_equal(initial_plan("previous", model, 5, X0, None), np.zeros((5, 2)))


def test_prev_steer_schemes_keep_the_previous_steering_and_set_the_acceleration(model):
    keep = model.drag_per_m * 30.0**2  # their FRICTION * v^2 (in SI: alpha v^2)
    ms = initial_plan("maintain_speed_prev_steer", model, 5, X0, PREV)
    np.testing.assert_array_equal(ms[:4, 0], PREV[:4, 0])
    assert ms[4, 0] == 0.0
    np.testing.assert_allclose(ms[:, 1], keep)
    mx = initial_plan("max_speed_prev_steer", model, 5, X0, PREV)
    np.testing.assert_array_equal(mx[:4, 0], PREV[:4, 0])
    assert mx[4, 0] == 0.0
    np.testing.assert_array_equal(mx[:, 1], model.accel_max_mps2)
    # Before the first plan their steering is zero.
    np.testing.assert_array_equal(initial_plan("max_speed_prev_steer", model, 5, X0, None)[:, 0], 0.0)


def test_previous_plans_are_clipped_into_the_bounds(model):
    wild = PREV * 100.0
    U = initial_plan("prev_opt", model, 5, X0, wild)
    assert np.all(U >= model.control_lo) and np.all(U <= model.control_hi)


def test_lsr_schemes_expand_in_the_authors_order(model):
    assert expand_inits(["lsr"]) == ("right", "straight", "left")  # CAR_CONTROL_BOUNDS[0][0] (< 0) first
    assert expand_inits(["maintain_speed_lsr"]) == ("keep_speed_right", "keep_speed", "keep_speed_left")
    assert expand_inits(["shifted", "lsr", "left"]) == ("shifted", "right", "straight", "left")
    plans = [initial_plan(n, model, 5, X0) for n in SCHEMES["maintain_speed_lsr"]]
    np.testing.assert_array_equal([p[0, 0] for p in plans], [-model.steer_max_rad, 0.0, model.steer_max_rad])
    for p in plans:
        np.testing.assert_allclose(p[:, 1], model.drag_per_m * 900.0)
    for p in (initial_plan(n, model, 5, X0) for n in SCHEMES["lsr"]):
        np.testing.assert_array_equal(p[:, 1], 0.0)


def test_config_accepts_the_schemes_and_keeps_its_defaults():
    d = TacticalConfig.preset("paper")
    assert tuple(d.solver.inits) == ("shifted",) and d.solver.follower_init == "shifted"
    assert tuple(d.solver.respond_inits) == ("shifted",)
    c = TacticalConfig.preset("paper", solver={"inits": ["maintain_speed_lsr"], "follower_init": "prev_opt",
                                               "respond_inits": ["previous"]})
    assert tuple(c.solver.inits) == ("maintain_speed_lsr",)
    assert d.follower_bounds is None
    with pytest.raises(ConfigError, match="follower_bounds.steer_max_rad"):
        TacticalConfig.from_mapping({"follower_bounds": {"steer_max_rad": -0.1, "accel_min_mps2": -2.5,
                                                         "accel_max_mps2": 2.5}})


def test_a_follower_scheme_solves_every_pair_leader_outer(road):
    """``follower_init: lsr`` with ``inits: [lsr]``: 3 x 3 games (their NestedMaximizer), the
    best of all nine kept; ``keep: last`` executes the (left, left) one."""
    xl, xf = np.array([100.0, 0.0, 0.0, 30.0]), np.array([110.0, 3.7, 0.0, 30.0])
    cfg = TacticalConfig.preset("paper", solver={"inits": ["lsr"], "follower_init": "lsr", "deadline_s": 10.0})
    r = TacticalPlanner(cfg, road).plan(xl, xf)
    order = [f"{a}/{b}" for a in ("right", "straight", "left") for b in ("right", "straight", "left")]
    assert not r.fallback and list(r.per_init) == order
    assert r.per_init[r.init] == max(r.per_init.values())
    last = TacticalPlanner(TacticalConfig.preset("paper", solver=dict(cfg.solver.model_dump(), keep="last")),
                           road).plan(xl, xf)
    assert last.init == "left/left"


def test_follower_bounds_bound_the_follower_only(road):
    """A follower that wants to speed up (20 m/s, goal 32) is held at its own acceleration bound,
    while the leader keeps the vehicle's; without ``follower_bounds`` both have the vehicle's."""
    xl, xf = np.array([100.0, 0.0, 0.0, 20.0]), np.array([60.0, 3.7, 0.0, 20.0])
    fb = {"steer_max_rad": 0.104, "accel_min_mps2": -2.5, "accel_max_mps2": 0.5}
    cfg = TacticalConfig.preset("paper", follower_bounds=fb, solver={"deadline_s": 10.0})
    r = TacticalPlanner(cfg, road).plan(xl, xf)
    assert not r.fallback
    assert np.max(r.follower_controls[:, 1]) == pytest.approx(0.5)
    assert np.max(r.leader_controls[:, 1]) > 1.0
    free = TacticalPlanner(TacticalConfig.preset("paper", solver={"deadline_s": 10.0}), road).plan(xl, xf)
    assert np.max(free.follower_controls[:, 1]) > 1.0
    resp = TacticalPlanner(cfg, road).respond(xl, xf, r.leader_controls)
    assert np.max(resp.follower_controls[:, 1]) <= 0.5 + 1e-12


def test_planner_solves_from_each_plan_of_a_scheme(road):
    cfg = TacticalConfig.preset("paper", solver={"inits": ["lsr"], "follower_init": "prev_opt",
                                                 "respond_inits": ["previous", "maintain_speed_lsr"]})
    p = TacticalPlanner(cfg, road)
    xl, xf = np.array([100.0, 0.0, 0.0, 30.0]), np.array([110.0, 3.7, 0.0, 30.0])
    r = p.plan(xl, xf)
    assert not r.fallback and set(r.per_init) == {"right", "straight", "left"}
    assert r.per_init[r.init] == max(r.per_init.values())
    q = TacticalPlanner(cfg, road)
    resp = q.respond(xl, xf, r.leader_controls)
    assert not resp.fallback and resp.init in ("previous", "keep_speed_right", "keep_speed", "keep_speed_left")


def test_keep_last_executes_the_last_initialisation_with_the_prediction_of_the_best(road):
    xl, xf = np.array([100.0, 0.0, 0.0, 30.0]), np.array([110.0, 3.7, 0.0, 30.0])

    def plan(**solver):
        cfg = TacticalConfig.preset("paper", solver=dict(solver, deadline_s=10.0))
        return TacticalPlanner(cfg, road).plan(xl, xf)

    best, last, left = plan(inits=["lsr"]), plan(inits=["lsr"], keep="last"), plan(inits=["left"])
    assert last.init == "left"  # lsr = right, straight, left: left is tried last
    np.testing.assert_array_equal(last.leader_controls, left.leader_controls)
    np.testing.assert_array_equal(last.follower_controls, best.follower_controls)
    assert TacticalConfig.preset("paper").solver.keep == "best"
