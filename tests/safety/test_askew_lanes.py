"""Lanes askew to the road frame: on SUMO's own ramp example (eclipse-sumo wheel,
``tools/game/ramp``), the frame of an on-ramp vehicle's route passes over the 110 m of edge
``gneE7`` from the centre of the acceleration lane to the centre of the lane it continues in, so
the three straight, parallel lanes of that edge run askew to it (their centres fall by 3.2 m over
the edge). A car keeping its lane there has a heading of ``atan(dc/ds)`` in the frame; the safety
envelope's lateral reasoning takes headings relative to each car's own lane, so a car passing in
the lane beside the ego is not taken for one moving toward it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config.safety import SafetyConfig
from hgtp_sumo.road.lanes import SLOPE_HALF_SPAN_M, LaneGrid
from hgtp_sumo.safety.envelope import SafetyEnvelope
from hgtp_sumo.takeover.controller import road_for_route
from hgtp_sumo.types import Command, Observation, Plan, VehicleState

ONRAMP = ["gneE15", "gneE17", "gneE18", "gneE13", "gneE14", "gneE7", "gneE8", "gneE11"]
DT = 0.1
L, W = 5.0, 1.8


@pytest.fixture(scope="module")
def road():
    import sumo as wheel

    return road_for_route(Path(wheel.SUMO_HOME) / "tools" / "game" / "ramp" / "ramp.net.xml", ONRAMP, "passenger")


def test_lane_slope_of_a_hand_built_grid():
    # two lanes whose centres fall by 0.05 m per m; a third lane begins at node 2
    s = np.arange(5.0)
    count = np.array([2, 2, 3, 3, 3])
    C = np.full((5, 3), np.nan)
    C[:, 0], C[:, 1] = -0.05 * s, 3.2 - 0.05 * s
    C[2:, 2] = 6.4
    Wd = np.where(np.isnan(C), np.nan, 3.2)
    g = LaneGrid(1.0, count, C, Wd)
    got = g.lane_slope([1.0, 3.0, 1.0, 2.0, 3.0, 0.0, 4.0, 2.0], [-0.05, 3.05, 3.15, 6.4, 6.4, 0.0, 3.0, -9.0])
    # the lane followed over the whole span each way (this grid is shorter), one-sided at the
    # grid's ends; the new lane has no same lane behind its first node; off the paved road 0
    np.testing.assert_allclose(got, [-0.05, -0.05, -0.05, 0.0, 0.0, -0.05, -0.05, 0.0], atol=1e-12)
    assert (LaneGrid.single([0.0, 3.7], [3.7, 3.7]).lane_slope([10.0, 50.0], [0.0, 3.7]) == 0.0).all()


def test_the_parallel_lanes_of_the_acceleration_lane_edge_share_one_slope(road):
    g = road.lane_grid
    for s in (420.0, 450.0, 480.0):
        lanes = road.lanes_at(s)
        assert lanes.lane_ids[:2] == ("gneE7_0", "gneE7_1")
        c0, c1 = lanes.centers_m[0], lanes.centers_m[1]
        # the centre's own change over the slope's span of the frame (hand computed from the lane table)
        h = SLOPE_HALF_SPAN_M
        want = (road.lanes_at(s + h).centers_m[0] - road.lanes_at(s - h).centers_m[0]) / (2.0 * h)
        got = g.lane_slope([s, s], [c0, c1])
        assert got[0] == pytest.approx(want, abs=1e-9)
        assert got[1] == pytest.approx(got[0], abs=2e-3)  # parallel lanes
        assert got[0] < -0.02  # askew: the frame crosses from lane 0's centre to lane 1's


def _keep_lane(ego: VehicleState, n: int = 5) -> Command:
    """The ego keeping its lane at its speed: its heading along the lane held."""
    X = np.empty((n + 1, 4))
    X[0] = (ego.s_m, ego.d_m, ego.heading_rad, ego.speed_mps)
    for k in range(n):
        s, d, psi, v = X[k]
        X[k + 1] = (s + v * DT * math.cos(psi), d + v * DT * math.sin(psi), psi, v)
    return Command(*map(float, X[1]), 0.0, 0.0, Plan("ego", 0.0, DT, X, np.zeros((n, 2))))


def test_a_car_passing_in_the_lane_beside_an_askew_frame_is_no_cut_in(road):
    env = SafetyEnvelope(SafetyConfig(), road, DT, L, W)
    s = 450.0
    lanes = road.lanes_at(s)
    psi_lane = math.atan((road.lanes_at(s + 1.0).centers_m[0] - road.lanes_at(s - 1.0).centers_m[0]) / 2.0)
    ego = VehicleState(s, lanes.centers_m[0], psi_lane, 12.0, L, W)
    for ds in (-1.0, 0.5, 2.0):  # beside the ego and just past it, 14 m/s faster
        other = VehicleState(s + ds, float(road.lanes_at(s + ds).centers_m[1]), psi_lane, 26.0, L, W)
        obs = Observation(0.0, 0, DT, "ego", {"ego": ego, "other": other})
        dec = env.decide(obs, "ego", _keep_lane(ego))
        assert dec.info is None, (ds, dec.info)
    # the same car turning toward the ego is still a cut-in the lateral rule answers
    other = VehicleState(s + 0.5, float(lanes.centers_m[1]) - 0.6, psi_lane - 0.08, 26.0, L, W)
    dec = env.decide(Observation(0.0, 0, DT, "ego", {"ego": ego, "other": other}), "ego", _keep_lane(ego))
    assert dec.info is not None and dec.info.vehicle_id == "other", dec.info


def test_a_step_in_the_lane_table_where_its_sections_join_is_no_slope():
    # parallel lanes along the frame whose centres step by 5 cm at node 20 (a section join):
    # over the neighbouring nodes that read as a slope of 0.025 (0.7 m/s sideways at 27 m/s)
    s = np.arange(41.0)
    count = np.full(41, 2)
    C = np.empty((41, 2))
    C[:, 0] = np.where(s < 20, 0.0, 0.05)
    C[:, 1] = C[:, 0] + 3.2
    g = LaneGrid(1.0, count, C, np.full((41, 2), 3.2))
    got = g.lane_slope([20.0, 20.0], [0.0, 3.2])
    assert np.abs(got).max() <= 0.05 / (2.0 * SLOPE_HALF_SPAN_M) + 1e-12, got
