"""AV planners and model-driven humans as policies, in closed loop with real libsumo.

The headline check of the issue: on ``sumo_nets/highway2.net.xml`` the ``hierarchical_3d`` ego
passes a slower scripted human (28 m/s) without collision.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config.base import ConfigError
from hgtp_sumo.config.scenario import parse_scenario
from hgtp_sumo.geometry import rectangles_overlap
from hgtp_sumo.policies import build_all
from hgtp_sumo.policies.humans import BoltzmannHuman, FollowerHuman, OptimizerHuman
from hgtp_sumo.policies.planners import PlannerPolicy
from hgtp_sumo.sim.loop import run_episode
from hgtp_sumo.types import Observation, VehicleState

NET = Path(__file__).resolve().parents[2] / "sumo_nets" / "highway2.net.xml"
S, D, PSI, V = range(4)


def _data(ego_driver, human_driver=None, duration_s=15.0, faults=(), human_start=None):
    return {
        "name": "planner-test",
        "simulation": {"duration_s": duration_s, "seed": 3},
        "road": {"net": str(NET)},
        "ego": {"id": "ego", "start": {"s_m": 100.0, "lane": 1, "speed_mps": 30.0}, "driver": ego_driver},
        "humans": [{"id": "human", "start": human_start or {"s_m": 125.0, "lane": 1, "speed_mps": 28.0},
                    "driver": human_driver or {"type": "scripted", "speed_mps": 28.0}}],
        "success": {"kind": "ahead_in_lane", "other": "human"},
        "faults": list(faults),
    }


def _run(data):
    sc = parse_scenario(data, NET.parent / "test.yaml")
    pols = build_all(sc)
    return sc, pols, run_episode(sc, pols)


def _no_overlap(log):
    e, h = log.states[:, 0], log.states[:, 1]
    L, W = log.lengths_m, log.widths_m
    return not any(
        rectangles_overlap((e[k, S], e[k, D], e[k, PSI], L[0], W[0]), (h[k, S], h[k, D], h[k, PSI], L[1], W[1]))
        for k in range(len(log.time_s))
    )


def test_hierarchical_3d_passes_a_slower_scripted_human_without_collision():
    sc, pols, log = _run(_data({"type": "hierarchical_3d"}))
    assert log.status == "ok", log.reason
    assert log.time_s[-1] == pytest.approx(15.0)
    assert log.sumo_collisions == () and _no_overlap(log)
    e, h = log.states[-1, 0], log.states[-1, 1]
    # ahead: the ego's rear is past the human's front, and it went round her (changed lanes)
    assert e[S] - 0.5 * log.lengths_m[0] > h[S] + 0.5 * log.lengths_m[1]
    assert log.states[:, 0, D].min() < 1.85  # into the right lane to pass
    assert np.all(log.states[:, 0, D] > sc.road.edge_lo_m + 0.5 * log.widths_m[0])
    assert np.all(log.states[:, 0, D] < sc.road.edge_hi_m - 0.5 * log.widths_m[0])
    assert not log.fallback[:, 0].any()
    assert np.isfinite(log.replan_ms[:-1, 0]).all()
    # controls the planner reported stay inside the vehicle's bounds
    steer, acc = log.steer_rad[:-1, 0], log.accel_mps2[:-1, 0]
    assert np.all(np.abs(steer) <= 0.0867 + 1e-12) and np.all((acc >= -5.0 - 1e-12) & (acc <= 2.5 + 1e-12))


@pytest.mark.parametrize("planner", ["tactical", "hierarchical_4d"])
def test_other_planners_run_and_do_not_collide(planner):
    _, _, log = _run(_data({"type": planner}, duration_s=6.0))
    assert log.status == "ok", log.reason
    assert log.sumo_collisions == () and _no_overlap(log)
    assert not log.fallback[:, 0].any()


def _raw(data):
    """The planner without the safety envelope (these tests look at the planner itself)."""
    return {**data, "safety": {"enabled": False}}


def test_planner_commands_carry_plan_prediction_and_replan_info():
    sc = parse_scenario(_raw(_data({"type": "tactical_long"})), NET.parent / "t.yaml")
    pol = build_all(sc)["ego"]
    assert isinstance(pol, PlannerPolicy) and pol.tactical.horizon_steps == 20
    pol.reset(sc.road, 0.1, 0)
    obs = Observation(0.0, 0, 0.1, "ego", {
        "ego": VehicleState(100.0, 3.7, 0.0, 30.0, 4.5, 1.8), "human": VehicleState(115.0, 3.7, 0.0, 28.0, 4.5, 1.8)})
    cmd = pol.act(obs)
    assert cmd.plan.states.shape == (21, 4) and cmd.plan.controls.shape == (20, 2)
    assert set(cmd.predictions) == {"human"} and cmd.predictions["human"].states.shape == (21, 4)
    np.testing.assert_allclose(cmd.predictions["human"].states[0], [115.0, 3.7, 0.0, 28.0])
    assert cmd.replan is not None and cmd.replan.wall_ms > 0 and not cmd.replan.fallback
    np.testing.assert_allclose(cmd.as_array(), cmd.plan.states[1])
    assert pol.last.init in ("left", "straight", "right")


def test_follower_and_optimizer_humans_read_the_egos_command():
    sc = parse_scenario(_raw(_data({"type": "hierarchical_3d"})), NET.parent / "t.yaml")
    ego = build_all(sc)["ego"]
    ego.reset(sc.road, 0.1, 0)
    vs = {"ego": VehicleState(100.0, 3.7, 0.0, 30.0, 4.5, 1.8), "human": VehicleState(112.0, 3.7, 0.0, 28.0, 4.5, 1.8)}
    cmds = {}
    obs = Observation(0.0, 0, 0.1, "ego", vs, cmds)
    cmds["ego"] = ego.act(obs)
    follower = FollowerHuman("human")
    follower.reset(sc.road, 0.1, 0)
    f = follower.act(obs)
    np.testing.assert_allclose(f.as_array(), cmds["ego"].predictions["human"].states[1])
    opt = OptimizerHuman("human", ego.tactical)
    opt.reset(sc.road, 0.1, 0)
    o = opt.act(obs)
    r = opt.last
    # she best-responded to the AV's actual plan (not to a guess), and did better than keeping speed
    np.testing.assert_allclose(r.leader_controls, cmds["ego"].plan.controls[:5])
    np.testing.assert_allclose(o.as_array(), r.follower_states[1])
    assert not r.fallback and o.replan is not None
    # without an ego plan both fall back to sane driving
    bare = Observation(0.0, 0, 0.1, "ego", vs, {})
    assert follower.act(bare).d_m == 3.7
    assert np.isfinite(opt.act(bare).as_array()).all()


def test_boltzmann_human_is_seeded_and_samples_every_period():
    data = _data({"type": "hierarchical_3d"}, {"type": "boltzmann"}, duration_s=4.0)
    runs = []
    for seed in (5, 5, 6):
        data["simulation"]["seed"] = seed
        sc, pols, log = _run(data)
        assert log.status == "ok", log.reason
        human = pols["human"]
        assert isinstance(human, BoltzmannHuman)
        times = [t for t, _ in human.actions]
        assert np.allclose(np.diff(times), 0.5)  # one decision per 0.5 s
        assert np.all(log.states[:, 1, D] >= sc.road.lane_centers_m[0] - 1e-9)
        assert np.all(log.states[:, 1, D] <= sc.road.lane_centers_m[-1] + 1e-9)
        runs.append((log.trajectory_hash(), tuple(i for _, i in human.actions)))
    assert runs[0] == runs[1]  # same seed, same trajectory
    assert runs[0][1] != runs[2][1]  # another seed samples other actions


def test_injected_planner_faults_end_in_logged_fallbacks():
    faults = [{"kind": "planner_nan", "at_s": 0.5, "vehicle": "ego"},
              {"kind": "planner_overrun", "at_s": 1.0, "vehicle": "ego"},
              {"kind": "planner_raise", "at_s": 1.5, "vehicle": "ego"}]
    _, _, log = _run(_data({"type": "hierarchical_3d"}, duration_s=2.5, faults=faults))
    assert log.status == "ok", log.reason
    rows = np.flatnonzero(log.fallback[:, 0])
    np.testing.assert_allclose(log.time_s[rows], [0.5, 1.0, 1.5])
    reasons = [ev.detail for ev in log.events if ev.kind == "fallback"]
    assert "non-finite" in reasons[0] and "deadline" in reasons[1] and "injected solver failure" in reasons[2]
    assert _no_overlap(log)


def test_planner_config_errors_name_the_key():
    with pytest.raises(ConfigError, match="ego.driver.strategic"):
        parse_scenario(_data({"type": "hierarchical_4d", "strategic": {"preset": "paper_3d"}}), NET.parent / "t.yaml")
    with pytest.raises(ConfigError, match="ego.driver.tactical.solver.ibr_rounds"):
        parse_scenario(_data({"type": "tactical", "tactical": {"preset": "paper", "solver": {"ibr_rounds": 0}}}),
                       NET.parent / "t.yaml")


def test_boltzmann_human_keeps_between_the_outer_lanes_at_her_s():
    # on the on-ramp road (in -> merge -> out) the rightmost lane centre is d = 0 on 'in' and the
    # acceleration lane's d = -3.7 on 'merge': her lateral clamp follows the lanes at her own s
    from hgtp_sumo.config.strategic import StrategicConfig
    from hgtp_sumo.road import load_road
    from hgtp_sumo.strategic.solve import solve

    table = solve(StrategicConfig.preset("paper_3d", x_rel_axis={"n": 7}, d_leader_axis={"n": 5},
                                         v_rel_axis={"n": 4}, horizon_steps=3))
    road = load_road(Path(__file__).resolve().parents[2] / "sumo_nets" / "onramp.net.xml", route=["in", "merge", "out"])
    for s, d_lo in ((400.0, 0.0), (700.0, -3.7)):
        h = BoltzmannHuman("human", table, period_s=100.0, accel_tau_s=0.3, lateral_tau_s=0.1)
        h.reset(road, 0.1, 0)
        h._next_t = 1e9  # no sampling: drive her to the right at 3 m/s
        h._w = -3.0
        d = d_lo + 0.2
        for k in range(10):
            cmd = h.act(Observation(0.1 * k, k, 0.1, "ego", {"human": VehicleState(s, d, 0.0, 30.0, 4.5, 1.8)}, {}))
            d = cmd.d_m
        assert d == pytest.approx(road.lanes_at(s).centers_m[0])
        assert d == pytest.approx(d_lo, abs=0.02)
