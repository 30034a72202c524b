"""A vehicle's own speeds in the tactical planner: its maxSpeed a hard bound of the ego's plans and
commands, the goal speed the limit of the lane where the car is (x speedFactor, capped)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config.tactical import TacticalConfig
from hgtp_sumo.dynamics import VehicleModel, rollout
from hgtp_sumo.tactical.speed_limits import ANTICIPATION_DECEL_MPS2, GoalSpeedRule, accel_cap_mps2, cap_plan_speed

RAMP_ROUTE = ["gneE2", "offramp", "gneE4", "gneE16", "gneE18", "gneE9"]


def _ramp_dir(tmp_path: Path) -> Path:
    import sumo

    game = tmp_path / "game"
    src = Path(sumo.SUMO_HOME) / "tools" / "game"
    shutil.copytree(src / "ramp", game / "ramp")
    shutil.copy(src / "input_additional.add.xml", game)
    cfg = game / "ramp.sumocfg"
    cfg.write_text((src / "ramp.sumocfg").read_text().replace('<step-length value=".2"/>', '<step-length value="0.1"/>'))
    assert 'value="0.1"' in cfg.read_text()
    return game


def test_a_plan_is_projected_under_the_top_speed_and_left_alone_below_it():
    model = VehicleModel(**TacticalConfig.preset("paper").vehicle.model_dump())
    x0 = np.array([0.0, 0.0, 0.0, 27.0])
    U = np.column_stack([np.zeros(5), np.full(5, 2.5)])
    X = rollout(model, x0, U, 0.1)
    assert X[-1, 3] > 27.78
    Uc, Xc = cap_plan_speed(model, x0, U, X, 0.1, 27.78)
    assert np.all(Xc[:, 3] <= 27.78) and Xc[-1, 3] == pytest.approx(27.78, abs=1e-9)
    assert np.allclose(rollout(model, x0, Uc, 0.1)[:, :4], Xc[:, :4], atol=1e-9)  # a plan of the model
    assert Uc[0, 1] == U[0, 1]  # the first step stays under the cap as it was
    same = cap_plan_speed(model, x0, U, X, 0.1, 40.0)
    assert same[0] is U and same[1] is X
    # at the top speed the solver may only hold it (the drag), never less than its braking bound
    assert accel_cap_mps2(27.78, 27.78, 0.1, model.drag_per_m, -5.0, 2.5) == pytest.approx(model.drag_per_m * 27.78**2)
    assert accel_cap_mps2(20.0, 27.78, 0.1, model.drag_per_m, -5.0, 2.5) == 2.5
    assert accel_cap_mps2(35.0, 27.78, 0.1, model.drag_per_m, -5.0, 2.5) > -5.0


def test_the_goal_speed_is_the_limit_where_the_car_is_and_anticipates_a_slower_ramp(tmp_path):
    from hgtp_sumo.takeover.controller import road_for_route

    road = road_for_route(_ramp_dir(tmp_path) / "ramp" / "ramp.net.xml", RAMP_ROUTE)
    rule = GoalSpeedRule(0.9, 27.78)
    lim = np.array([road.lanes_at(s).speed_limits_mps[0] for s in np.arange(0.0, road.length_m, 1.0)])
    ramp_s = float(np.argmax(lim < 20.0))  # where the 13.89 m/s exit ramp begins
    assert 300.0 < ramp_s < 600.0
    far = rule.goal_mps(road, 10.0, 0.0, 27.0)
    assert far == pytest.approx(min(33.33 * 0.9, 27.78))  # the motorway: speedFactor x limit, capped
    on_ramp = rule.goal_mps(road, ramp_s + 40.0, 0.0, 14.0)
    assert on_ramp == pytest.approx(13.89 * 0.9)
    before = rule.goal_mps(road, ramp_s - 60.0, 0.0, 27.0)  # braking ahead of the ramp
    b = ANTICIPATION_DECEL_MPS2
    assert 13.89 * 0.9 < before < 27.78 and before == pytest.approx(np.sqrt((13.89 * 0.9) ** 2 + 2 * b * 60.0), abs=1.5)


def test_a_truck_taken_over_on_sumos_ramp_never_exceeds_its_max_speed_and_slows_to_the_ramp_limit(tmp_path):
    """SUMO's ``tools/game`` ramp at 0.1 s: the exit-route truck (vType maxSpeed 27.78 m/s on a
    33.33 m/s motorway) driven by the default controller: no step above its maxSpeed, and on the
    13.89 m/s exit ramp its speed settles at 13.89 x its speedFactor."""
    import traci

    from hgtp_sumo import Controller
    from hgtp_sumo.sim.backend import BackendSpec, find_binary

    cfg = _ramp_dir(tmp_path) / "ramp.sumocfg"
    ctl = Controller.from_config(None, ego_id="offramp.3")
    traci.start([find_binary(BackendSpec("traci")), "-c", str(cfg), "--no-step-log", "true", "--seed", "1"],
                label="speed-limits-ramp")
    conn = traci.getConnection("speed-limits-ramp")
    speeds, lanes = [], []
    sf = vmax = None
    try:
        for _ in range(1500):
            if sf is None and "offramp.3" in conn.vehicle.getIDList():  # before the takeover:
                conn.vehicle.setType("offramp.3", "truck")  # the exit-route vehicle is a truck
                sf, vmax = conn.vehicle.getSpeedFactor("offramp.3"), conn.vehicle.getMaxSpeed("offramp.3")
            out = ctl.step(conn)
            if out.done:
                break
            conn.simulationStep()
            if out.active:
                speeds.append(conn.vehicle.getSpeed("offramp.3"))
                lanes.append(conn.vehicle.getLaneID("offramp.3"))
    finally:
        conn.close()
    v = np.array(speeds)
    assert len(v) > 200 and not out.failed, out.reason
    assert vmax == pytest.approx(27.78) and 33.33 * sf > vmax  # its wish on the motorway is above its maxSpeed
    assert v.max() <= vmax + 1e-6
    assert v.max() > 25.0  # it drives at motorway speed there (the traffic ahead holds it near 25.5 m/s)
    ramp = np.array([lane.startswith("gneE18") for lane in lanes])  # the last edge of the 13.89 m/s ramp
    assert ramp.sum() > 50
    v_ramp = v[ramp]
    goal = 13.89 * sf
    assert np.all(v_ramp < goal + 1.0)
    assert np.median(v_ramp) == pytest.approx(goal, abs=2.0)  # 11.4 against 13.0: the merging on-ramp traffic there


def test_the_top_speed_brings_the_car_onto_a_slower_ramp_at_its_limit(tmp_path):
    from hgtp_sumo.takeover.controller import road_for_route
    from hgtp_sumo.tactical.speed_limits import TOP_DECEL_MPS2

    road = road_for_route(_ramp_dir(tmp_path) / "ramp" / "ramp.net.xml", RAMP_ROUTE)
    rule = GoalSpeedRule(1.0, 40.0)
    lim = np.array([road.lanes_at(s).speed_limits_mps[0] for s in np.arange(0.0, road.length_m, 1.0)])
    ramp_s = float(np.argmax(lim < 20.0))
    assert rule.top_mps(road, 10.0, 0.0, 30.0, 0.1) == pytest.approx(33.33)  # the motorway's limit
    # 100 m before the ramp: the speed from which braking at TOP_DECEL_MPS2 arrives at 13.89 m/s
    before = rule.top_mps(road, ramp_s - 100.0, 0.0, 20.0, 0.1)
    assert before == pytest.approx(np.sqrt(13.89 ** 2 + 2 * TOP_DECEL_MPS2 * 100.0), abs=0.5)
    # a car above it brakes toward it at TOP_DECEL_MPS2, not at once
    assert rule.top_mps(road, ramp_s + 40.0, 0.0, 25.0, 0.1) == pytest.approx(25.0 - TOP_DECEL_MPS2 * 0.1)
    assert rule.top_mps(road, ramp_s + 40.0, 0.0, 13.0, 0.1) == pytest.approx(13.89)
