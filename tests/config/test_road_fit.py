"""Planner settings fitted to the road at load (``config/road_fit.py``): value tables for the road's
lane width (3.7 m: the paper's table itself), lane gains for any lane count, goal speeds from the
road's limit, and a route with a one-lane stretch driven without a game (real libsumo)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from hgtp_sumo.config.road_fit import (VehicleSpeed, fit_driver, lane_gains_for, rounded_width_m, route_lane_width_m,
                                       route_speed_limit_mps, scale_strategic)
from hgtp_sumo.config.scenario import parse_scenario
from hgtp_sumo.config.strategic import StrategicConfig
from hgtp_sumo.road import load_road
from hgtp_sumo.strategic.cache import get_or_build
from hgtp_sumo.strategic.solve import solve

REPO = Path(__file__).resolve().parents[2]
NETS = REPO / "sumo_nets"


@pytest.mark.parametrize("preset", ["paper_3d", "paper_4d"])
def test_the_paper_table_is_its_own_fit_at_3_7_m(preset):
    cfg = StrategicConfig.preset(preset)
    for w in (3.7, 3.68, 3.74):  # rounded to 3.7
        assert scale_strategic(cfg, w) is cfg
    assert scale_strategic(cfg, 3.7).content_hash() == StrategicConfig.preset(preset).content_hash()


@pytest.mark.parametrize("preset", ["paper_3d", "paper_4d"])
@pytest.mark.parametrize("width", [3.2, 3.5])
def test_every_lateral_setting_is_scaled_and_nothing_else(preset, width):
    cfg = StrategicConfig.preset(preset)
    got = scale_strategic(cfg, width + 0.02)  # rounded to the 0.1 m step
    k = width / 3.7
    assert got.lane_centres_m == (0.0, width)
    assert got.road_edges_m == pytest.approx((-0.5 * width, 1.5 * width), rel=1e-12)
    assert got.lane_sigma_m == pytest.approx(width / 4.0, rel=1e-12)
    assert got.behind_lateral_half_width_m == pytest.approx(width / 2.0, rel=1e-12)
    assert got.follower_lane_d_m == pytest.approx(width, rel=1e-12)
    assert got.fence_scale_per_m == pytest.approx(math.log(9.0) / (0.3 * width), rel=1e-12)
    assert got.collision_width_m == pytest.approx(cfg.collision_width_m * k, rel=1e-12)
    assert got.control_ref_lat_rate_mps == pytest.approx(cfg.control_ref_lat_rate_mps * k, rel=1e-12)
    assert got.leader_lat_rate_mps == pytest.approx([x * k for x in cfg.leader_lat_rate_mps], rel=1e-12)
    assert got.follower_lat_rate_mps == pytest.approx([x * k for x in cfg.follower_lat_rate_mps], rel=1e-12)
    for ax in ("d_leader_axis", "d_follower_axis"):
        a, b = getattr(cfg, ax), getattr(got, ax)
        assert (a is None) == (b is None)
        if a is not None:
            assert (b.lo, b.hi, b.n) == (pytest.approx(a.lo * k), pytest.approx(a.hi * k), a.n)
    lateral = {"lane_centres_m", "road_edges_m", "lane_sigma_m", "behind_lateral_half_width_m", "follower_lane_d_m",
               "fence_scale_per_m", "collision_width_m", "control_ref_lat_rate_mps", "leader_lat_rate_mps",
               "follower_lat_rate_mps", "d_leader_axis", "d_follower_axis"}
    a, b = cfg.model_dump(), got.model_dump()
    assert {key for key in a if a[key] != b[key]} <= lateral
    assert got.content_hash() != cfg.content_hash()


def _by_hand_3_2() -> StrategicConfig:
    """The paper's 3D settings for 3.2 m lanes written out from the paper's rules (lane sigma a
    quarter lane, fence 0.1 at 0.3 lane widths, a lane change in 1.5 s), not by the scaler."""
    w = 3.2
    m_per_u = w / 0.13  # one lane = 0.13 vis units
    lat = 0.13 / 1.5 * m_per_u
    base = StrategicConfig.preset("paper_3d")
    return StrategicConfig.preset(
        "paper_3d", lane_centres_m=[0.0, w], road_edges_m=[-w / 2, 1.5 * w], lane_sigma_m=w / 4,
        behind_lateral_half_width_m=w / 2, follower_lane_d_m=w, fence_scale_per_m=math.log(9.0) / (0.3 * w),
        collision_width_m=0.03 * m_per_u, control_ref_lat_rate_mps=lat,
        leader_lat_rate_mps=[-lat, -lat / 2, 0.0, lat / 2, lat],
        d_leader_axis={"lo": -w / 2, "hi": 1.5 * w, "n": base.d_leader_axis.n},
    )


def test_a_scaled_table_agrees_with_one_built_from_the_scaled_settings_and_with_the_paper_table(tmp_path):
    paper = StrategicConfig.preset("paper_3d")
    scaled = scale_strategic(paper, 3.2)
    by_hand = _by_hand_3_2()
    t_scaled = get_or_build(scaled, tmp_path)
    t_hand = solve(by_hand)
    t_paper = get_or_build(paper, tmp_path)
    for who in ("leader", "follower"):
        a, b = getattr(t_scaled, f"{who}_flat"), getattr(t_hand, f"{who}_flat")
        assert np.allclose(a, b, rtol=0.0, atol=1e-9 * np.abs(b).max()), who
    # the same node indices are geometrically corresponding states (the lateral axis scaled): the
    # values agree up to the behind term, whose lateral slope stays per metre
    a, b = t_scaled.leader_flat, t_paper.leader_flat
    assert np.abs(a - b).max() < 0.02 * (b.max() - b.min())
    assert np.array_equal(t_scaled.follower_flat, t_scaled.follower_flat)
    assert not np.array_equal(a, b)
    again = get_or_build(paper, tmp_path)  # the 3.7 m fit is the paper's table, cached under its hash
    assert np.array_equal(again.leader_flat, t_paper.leader_flat)


def test_width_rounding_and_route_modes():
    assert rounded_width_m(3.249) == 3.2 and rounded_width_m(3.25) in (3.2, 3.3) and rounded_width_m(3.7) == 3.7
    road = load_road(NETS / "onramp.net.xml", None, route=["merge", "out"])
    assert route_lane_width_m(road) == 3.7
    assert route_speed_limit_mps(road) == 50.0  # the acceleration lane's 30 m/s is never the fastest


def test_lane_gains_rule_reproduces_the_paper_and_the_three_lane_traffic_scenario():
    assert lane_gains_for(1) == (1.0,)
    assert lane_gains_for(2) == (1.0, 4.0)
    data = yaml.safe_load((REPO / "scenarios" / "traffic" / "dense_highway3.yaml").read_text())
    assert lane_gains_for(3) == tuple(data["ego"]["driver"]["tactical"]["leader"]["lane_gains"])
    assert lane_gains_for(4) == (1.0, 4.0, 4.0, 4.0)


def _scenario(ego_driver, net="highway3.net.xml", route=("h3a", "h3b"), ego_start=None, human=None, duration_s=15.0):
    return {
        "name": "fit-test", "simulation": {"duration_s": duration_s, "seed": 1},
        "road": {"net": str(NETS / net), "route": list(route)},
        "ego": {"id": "ego", "start": ego_start or {"s_m": 100.0, "lane": 1, "speed_mps": 30.0}, "driver": ego_driver},
        "humans": [human or {"id": "human", "start": {"s_m": 140.0, "lane": 1, "speed_mps": 30.0},
                             "driver": {"type": "constant"}}],
        "success": {"kind": "no_collision"},
    }


def test_a_scenario_fills_in_what_the_user_left_out_and_keeps_what_was_given():
    sc = parse_scenario(_scenario({"type": "hierarchical_4d"}), NETS / "t.yaml")
    tac = sc.config.ego.driver.tactical
    assert tac.leader.lane_gains == tac.follower.lane_gains == (1.0, 4.0, 4.0)
    assert (tac.leader.goal_speed_mps, tac.follower.goal_speed_mps) == (35.0, 32.0)  # the net's limit is 50 m/s
    assert sc.config.ego.driver.strategic == StrategicConfig.preset("paper_4d")
    given = {"type": "hierarchical_3d", "tactical": {"preset": "paper", "leader": {"lane_gains": [1.0, 1.0, 4.0]}}}
    sc2 = parse_scenario(_scenario(given), NETS / "t.yaml")
    assert sc2.config.ego.driver.tactical.leader.lane_gains == (1.0, 1.0, 4.0)
    assert sc2.config.ego.driver.tactical.follower.lane_gains == (1.0, 4.0, 4.0)
    assert sc2.config_hash != sc.config_hash


def test_goal_speeds_from_the_limit_and_the_vehicle():
    from pydantic import TypeAdapter

    from hgtp_sumo.config.drivers import DriverConfig

    road = load_road(NETS / "highway3.net.xml", None, route=["h3a", "h3b"])
    limit = route_speed_limit_mps(road)
    td = TypeAdapter(DriverConfig)
    drv = fit_driver(td.validate_python({"type": "tactical"}), road, VehicleSpeed(1.1, 40.0))
    assert drv.tactical.leader.goal_speed_mps == min(limit * 1.1, 40.0) == 40.0
    assert drv.tactical.follower.goal_speed_mps == limit
    slow = fit_driver(td.validate_python({"type": "tactical"}), road, VehicleSpeed(0.9, 60.0))
    assert slow.tactical.leader.goal_speed_mps == pytest.approx(0.9 * limit)
    mine = td.validate_python({"type": "tactical", "tactical": {"preset": "paper", "leader": {"goal_speed_mps": 55.0}}})
    assert fit_driver(mine, road, VehicleSpeed(1.0, 40.0)).tactical.leader.goal_speed_mps == 55.0  # the user's word


def test_a_route_with_a_one_lane_stretch_loads_and_plays_no_game_there():
    from hgtp_sumo.policies import build_all
    from hgtp_sumo.metrics.episode import compute
    from hgtp_sumo.sim.loop import run_episode

    data = _scenario({"type": "hierarchical_3d"}, net="onramp.net.xml", route=("ramp", "merge"),
                     ego_start={"s_m": 230.0, "lane": 0, "speed_mps": 25.0},
                     human={"id": "human", "start": {"s_m": 262.0, "lane": 0, "speed_mps": 25.0},
                            "driver": {"type": "constant"}}, duration_s=5.0)
    sc = parse_scenario(data, NETS / "t.yaml")
    assert sc.road.min_lanes == 1 and sc.road.max_lanes == 3
    log = run_episode(sc, build_all(sc))
    assert log.status == "ok", log.reason
    s_ego = log.states[:, 0, 0]
    partner = log.partners()[:, 0]
    one_lane = np.array([sc.road.lanes_at(s).n_lanes == 1 for s in s_ego])
    assert one_lane[:10].all() and (~one_lane).any()  # it starts on the ramp and reaches the merge
    assert (partner[one_lane[: len(partner)]] == "").all()  # no game on the ramp
    assert (partner[~one_lane[: len(partner)]] == "human").any()  # the game is played once there are lanes
    assert not compute(log, sc.config.success).collision


def test_a_takeover_on_sumos_own_3_2_m_ramp_net_starts_with_default_settings(tmp_path):
    """SUMO's ``tools/game`` ramp (3.2 m lanes, 33.33 m/s, a truck of maxSpeed 27.78 m/s on the
    exit route) at a 0.1 s step: the default controller takes the truck over and drives it."""
    import shutil

    import sumo
    import traci

    from hgtp_sumo import Controller
    from hgtp_sumo.sim.backend import BackendSpec, find_binary

    game = tmp_path / "game"
    shutil.copytree(Path(sumo.SUMO_HOME) / "tools" / "game" / "ramp", game / "ramp")
    shutil.copy(Path(sumo.SUMO_HOME) / "tools" / "game" / "input_additional.add.xml", game)
    cfg = game / "ramp.sumocfg"
    cfg.write_text((Path(sumo.SUMO_HOME) / "tools" / "game" / "ramp.sumocfg").read_text()
                   .replace('<step-length value=".2"/>', '<step-length value="0.1"/>'))
    assert 'value="0.1"' in cfg.read_text()
    ctl = Controller.from_config(None, ego_id="offramp.3")
    traci.start([find_binary(BackendSpec("traci")), "-c", str(cfg), "--no-step-log", "true", "--seed", "1"],
                label="roadfit-ramp")
    conn = traci.getConnection("roadfit-ramp")
    try:
        active = 0
        for _ in range(1200):
            out = ctl.step(conn)
            active += out.active
            if out.done:
                break
            conn.simulationStep()
        wish = (conn.vehicle.getSpeedFactor("offramp.3"), conn.vehicle.getMaxSpeed("offramp.3"))
    finally:
        conn.close()
    drv = ctl.config.driver
    assert drv.strategic.lane_centres_m == (0.0, 3.2)
    assert drv.tactical.leader.lane_gains == (1.0, 4.0, 4.0)
    assert drv.tactical.leader.goal_speed_mps == pytest.approx(min(33.33 * wish[0], wish[1]))
    assert active > 100 and not out.failed, out.reason
