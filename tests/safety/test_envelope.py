"""The envelope's check and response on hand-made states (no SUMO): lane-change gating and abort,
acceleration capping, the replacement never less safe than the planner's command, and bad states.

Road: the real two-lane net (lane centres 0 and 3.7 m, lane line at 1.85 m).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config.safety import SafetyConfig
from hgtp_sumo.road import load_road
from hgtp_sumo.safety.envelope import SafetyEnvelope
from hgtp_sumo.safety.rss import min_gap
from hgtp_sumo.types import Command, Observation, Plan, VehicleState

ROAD = load_road(Path(__file__).resolve().parents[2] / "sumo_nets" / "highway2.net.xml")
DT = 0.1
CFG = SafetyConfig()
L, W = 4.5, 1.8


def _env(cfg: SafetyConfig = CFG) -> SafetyEnvelope:
    e = SafetyEnvelope(cfg, ROAD, DT, L, W)
    e.warm_up()
    return e


def _cmd(ego: VehicleState, accel: float, heading: float | None = None, n: int = 5) -> Command:
    """A planner-like command: constant acceleration, heading held, a plan of n steps."""
    psi = ego.heading_rad if heading is None else heading
    X = np.empty((n + 1, 4))
    X[0] = (ego.s_m, ego.d_m, ego.heading_rad, ego.speed_mps)
    for k in range(n):
        s, d, _, v = X[k]
        v1 = max(v + accel * DT, 0.0)
        X[k + 1] = (s + 0.5 * (v + v1) * DT * math.cos(psi), d + 0.5 * (v + v1) * DT * math.sin(psi), psi, v1)
    U = np.column_stack([np.zeros(n), np.full(n, accel)])
    plan = Plan("ego", 0.0, DT, X, U)
    return Command(*map(float, X[1]), accel, 0.0, plan)


def _obs(ego: VehicleState, **others: VehicleState) -> Observation:
    return Observation(0.0, 0, DT, "ego", {"ego": ego, **others})


def _car(s, d, v, psi=0.0):
    return VehicleState(s, d, psi, v, L, W)


def test_paper_following_gap_is_left_alone():
    # 15 m behind at equal speed (the paper's scenarios): not dangerous, no intervention
    ego = _car(100.0, 3.7, 32.0)
    cmd = _cmd(ego, 1.0)
    dec = _env().decide(_obs(ego, human=_car(115.0 + L, 3.7, 32.0)), "ego", cmd)
    assert dec.info is None and dec.command is cmd


def test_closing_fast_on_a_car_ahead_caps_then_brakes():
    env = _env()
    ego = _car(100.0, 0.0, 35.0)
    # 18 m bumper gap, closing at 5 m/s: accelerating is capped below the command
    dec = env.decide(_obs(ego, lead=_car(100.0 + L + 18.0, 0.0, 30.0)), "ego", _cmd(ego, 2.0))
    assert dec.info is not None and dec.info.accel_mps2 < 2.0 and dec.info.vehicle_id == "lead"
    # 6 m bumper gap, closing at 5 m/s: nothing but emergency braking keeps the RSS distance
    dec = env.decide(_obs(ego, lead=_car(100.0 + L + 6.0, 0.0, 30.0)), "ego", _cmd(ego, 0.0))
    assert dec.info.kind == "brake_emergency" and dec.info.accel_mps2 == pytest.approx(-CFG.ego_emergency_decel_mps2)
    assert dec.command.speed_mps == pytest.approx(35.0 - CFG.ego_emergency_decel_mps2 * DT)


def test_stopped_car_ahead_gets_comfort_braking_first():
    ego = _car(100.0, 0.0, 30.0)
    # 190 m ahead: comfort stopping needs 30*0.2 + 30^2/5 + 1 = 187 m -> fine; 150 m -> brake gently
    far = _env().decide(_obs(ego, obstacle=_car(100.0 + L + 190.0, 0.0, 0.0)), "ego", _cmd(ego, 0.0))
    assert far.info is None
    near = _env().decide(_obs(ego, obstacle=_car(100.0 + L + 150.0, 0.0, 0.0)), "ego", _cmd(ego, 0.0))
    assert near.info.kind == "brake_comfort" and near.info.accel_mps2 == pytest.approx(-CFG.comfort_decel_mps2)


def test_lane_change_gated_by_a_faster_car_behind_in_the_target_lane():
    env = _env()
    ego = _car(100.0, 1.2, 30.0, psi=0.05)  # centre still in lane 0, moving left
    cmd = _cmd(ego, 0.0, heading=0.06)
    # a 36 m/s car 10 m behind in lane 1: entering in front of her is not safe -> abort
    dec = env.decide(_obs(ego, rear=_car(100.0 - L - 10.0, 3.7, 36.0)), "ego", cmd)
    assert dec.info is not None and "abort_lane_change" in dec.info.kind and dec.info.vehicle_id == "rear"
    assert dec.command.heading_rad < ego.heading_rad  # steering back toward lane 0
    assert dec.command.plan.states[-1, 1] < cmd.plan.states[-1, 1]
    # the same car 80 m behind: the lane change may go on
    ok = env.decide(_obs(ego, rear=_car(100.0 - L - 80.0, 3.7, 36.0)), "ego", cmd)
    assert ok.info is None


def test_lane_change_aborted_when_target_lane_car_ahead_is_too_close():
    env = _env()
    ego = _car(100.0, 1.5, 32.0, psi=0.04)
    cmd = _cmd(ego, 1.0, heading=0.05)
    dec = env.decide(_obs(ego, slow=_car(100.0 + L + 8.0, 3.7, 26.0)), "ego", cmd)
    assert "abort_lane_change" in dec.info.kind
    assert dec.command.d_m < cmd.d_m and dec.command.heading_rad < cmd.heading_rad


def test_past_the_lane_line_the_change_is_completed_not_reversed():
    env = _env()
    ego = _car(100.0, 2.3, 32.0, psi=0.04)  # centre already in lane 1
    cmd = _cmd(ego, 0.0, heading=-0.05)  # the planner would swing back into lane 0 ...
    # ... in front of a car in lane 0 that it is alongside: the envelope holds lane 1 instead
    dec = env.decide(_obs(ego, side=_car(101.0, 0.0, 32.0)), "ego", cmd)
    assert "abort_lane_change" in dec.info.kind
    assert dec.command.d_m > cmd.d_m  # heading toward lane 1's centre (3.7 m)


def test_replacement_is_never_less_safe_than_the_command():
    env = _env()
    rng = np.random.default_rng(2024)
    p = CFG
    for _ in range(300):
        ego = _car(100.0, rng.choice([0.0, 3.7]) + rng.uniform(-0.4, 0.4), rng.uniform(5.0, 40.0), rng.uniform(-0.03, 0.03))
        cars = {f"c{i}": _car(100.0 + rng.uniform(-40.0, 80.0), rng.choice([0.0, 3.7]) + rng.uniform(-0.3, 0.3),
                              rng.uniform(0.0, 40.0)) for i in range(4)}
        cars = {k: c for k, c in cars.items() if abs(c.s_m - 100.0) > L + 0.5 or abs(c.d_m - ego.d_m) > W + 0.5}
        cmd = _cmd(ego, rng.uniform(-2.5, 2.5), heading=ego.heading_rad + rng.uniform(-0.03, 0.03))
        dec = env.decide(_obs(ego, **cars), "ego", cmd)
        if dec.info is None:
            continue
        a_cmd, a_exe = cmd.accel_mps2, dec.info.accel_mps2
        assert a_exe <= a_cmd + 1e-9
        v = ego.speed_mps
        for c in cars.values():
            if c.s_m <= ego.s_m:
                continue
            gap = (c.s_m - L / 2) - (ego.s_m + L / 2)
            worst = lambda a: min_gap(gap, v, (a, p.response_time_s, -p.ego_emergency_decel_mps2), c.speed_mps,
                                      (-p.other_max_decel_mps2, 0.0, -p.other_max_decel_mps2))
            assert worst(a_exe) >= worst(a_cmd) - 1e-9


def test_non_finite_state_of_a_car_makes_it_brake_not_crash():
    ego = _car(100.0, 0.0, 30.0)
    dec = _env().decide(_obs(ego, ghost=VehicleState(math.nan, 3.7, 0.0, 30.0, L, W)), "ego", _cmd(ego, 1.0))
    assert dec.info.kind == "unknown_state" and dec.info.vehicle_id == "ghost"
    assert dec.info.accel_mps2 == pytest.approx(-CFG.comfort_decel_mps2)
    assert all(math.isfinite(x) for x in dec.command.as_array())


def test_alone_on_the_road_nothing_happens():
    ego = _car(100.0, 0.0, 30.0)
    cmd = _cmd(ego, 2.5)
    assert _env().decide(_obs(ego), "ego", cmd).command is cmd


def test_response_plan_is_what_the_command_executes():
    env = _env()
    ego = _car(100.0, 0.0, 35.0)
    dec = env.decide(_obs(ego, lead=_car(100.0 + L + 12.0, 0.0, 30.0)), "ego", _cmd(ego, 2.0))
    plan = dec.command.plan
    assert plan.states.shape == (6, 4) and plan.controls.shape == (5, 2)
    np.testing.assert_allclose(plan.states[1], dec.command.as_array())
    # the response holds its acceleration over the plan (speed floored at zero)
    np.testing.assert_allclose(np.diff(plan.states[:, 3]) / DT, dec.info.accel_mps2, atol=1e-9)


def test_the_gates_verdict_on_a_lane_change_asked_before_it_begins():
    env = _env()
    ego = _car(100.0, 0.0, 30.0)  # at the centre of lane 0, not moving toward lane 1 yet
    ask = lambda obs, side=1.0, u=1.0, a=0.0: env.lane_change_refusal(obs, "ego", side, u, a)  # noqa: E731
    # the cars of the gate's own tests: 36 m/s 10 m behind in lane 1, 26 m/s 8 m ahead in it
    assert ask(_obs(ego, rear=_car(100.0 - L - 10.0, 3.7, 36.0))) == "abort_lane_change"
    assert ask(_obs(ego, slow=_car(100.0 + L + 8.0, 3.7, 26.0))) == "abort_lane_change"
    assert ask(_obs(ego, rear=_car(100.0 - L - 80.0, 3.7, 36.0))) == ""
    # what the gate says of the command that begins that change, once it shares the lane
    moving = _car(100.0, 1.2, 30.0, psi=0.05)
    assert "abort_lane_change" in env.decide(_obs(moving, rear=_car(100.0 - L - 10.0, 3.7, 36.0)), "ego",
                                             _cmd(moving, 0.0, heading=0.06)).info.kind
    # no lane on the right of lane 0; a car in the ego's own lane is no lane change's business
    assert ask(_obs(ego, rear=_car(100.0 - L - 10.0, 3.7, 36.0)), side=-1.0) == ""
    assert ask(_obs(ego, lead=_car(100.0 + L + 3.0, 0.0, 20.0))) == ""
    # standing still, a car passing in lane 1 right behind is still seen (3.7 m lanes)
    still = _car(100.0, 0.0, 0.0)
    assert ask(_obs(still, rear=_car(100.0 - L - 3.0, 3.7, 20.0)), u=0.5) == "abort_lane_change"
