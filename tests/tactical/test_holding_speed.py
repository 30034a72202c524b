"""``control_holds_speed``: the control term counts the acceleration beyond what holds the speed
against drag, so a car alone on a free road keeps its goal speed; without it the 0.5 s horizon
settles below the goal (holding the speed costs effort now, the speed it keeps pays later)."""

import numpy as np

from hgtp_sumo.config.tactical import TacticalConfig
from hgtp_sumo.tactical.planner import TacticalPlanner

GOAL_MPS = 30.0


def _speed_after(road, holds: bool, seconds: float = 10.0) -> float:
    cfg = TacticalConfig.preset("paper")
    leader = cfg.leader.model_copy(update={"goal_speed_mps": GOAL_MPS, "control_holds_speed": holds})
    pl = TacticalPlanner(cfg.model_copy(update={"leader": leader}), road)
    x = np.array([50.0, road.lane_centers_m[0], 0.0, GOAL_MPS])
    for _ in range(int(round(seconds / cfg.dt_s))):
        r = pl.plan(x, None)
        assert not r.fallback, r.reason
        x = np.asarray(r.leader_states[1][:4], dtype=float)
    return float(x[3])


def test_a_car_that_holds_its_speed_keeps_its_goal_speed_on_a_free_road(road):
    held, paper = _speed_after(road, True), _speed_after(road, False)
    assert abs(held - GOAL_MPS) < 0.05, held
    assert paper < GOAL_MPS - 0.5, paper  # the paper's cars: a steady deficit


def test_a_vehicle_taken_over_holds_its_speed_and_a_scenario_car_does_not(road):
    from pydantic import TypeAdapter

    from hgtp_sumo.config.drivers import DriverConfig
    from hgtp_sumo.config.road_fit import VehicleSpeed, fit_driver

    td = TypeAdapter(DriverConfig)
    driver = td.validate_python({"type": "tactical"})
    taken = fit_driver(driver, road, VehicleSpeed(1.0, 40.0))
    assert taken.tactical.leader.control_holds_speed and taken.tactical.follower.control_holds_speed
    assert not fit_driver(driver, road).tactical.leader.control_holds_speed  # a scenario's car: the paper's
    mine = td.validate_python({"type": "tactical", "tactical": {"preset": "paper", "leader": {"control_holds_speed": False}}})
    assert not fit_driver(mine, road, VehicleSpeed(1.0, 40.0)).tactical.leader.control_holds_speed  # the user's word
