"""The end of the ego's lane as a stopped obstacle (safety/lane_end.py).

- where lanes end: the on-ramp's acceleration lane at SUMO's end of merge_0, no lane anywhere on
  the nets whose lanes run to the route's end (there the envelope is unchanged);
- the bound: kept for the response time and followed by emergency braking, the acceleration stops
  the ego exactly at the gap; the envelope stops the ego MERGE_ROOM_M short of the end unless it
  merges, never lets it pass the end, and lets it go from standing when its plan merges (at
  rest: when its plan steers toward the lane that runs on);
- closed loop: the dense on-ramp start where the tactical ego, racing for a gap, drove past the end
  of the acceleration lane (off SUMO's net) and then into the car beside it now slows to wait
  short of the end and merges when a gap comes, with no collision.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config.safety import SafetyConfig
from hgtp_sumo.road import load_road
from hgtp_sumo.safety.envelope import SafetyEnvelope
from hgtp_sumo.safety.lane_end import MERGE_ROOM_M, LaneEnds, max_accel_to_stop
from hgtp_sumo.types import Command, Observation, Plan, VehicleState

REPO = Path(__file__).resolve().parents[2]
NETS = REPO / "sumo_nets"
ONRAMP = load_road(NETS / "onramp.net.xml", route=["in", "merge", "out"])
DT = 0.1
L, W = 4.5, 1.8


def test_lane_ends_where_sumo_ends_the_acceleration_lane_and_nowhere_else():
    ends = LaneEnds(ONRAMP)
    merge_0 = ONRAMP.lane_shapes["merge_0"]
    assert ends.any
    assert ends.end_s(700.0, -3.7) == pytest.approx(merge_0[-1, 0], abs=1.0)  # the lane's last point
    assert math.isinf(ends.end_s(700.0, 0.0)) and math.isinf(ends.end_s(300.0, -3.7))  # through lane; off the road
    for net, kw in (("highway2.net.xml", {}), ("curved2.net.xml", {"from_edge": "s0", "to_edge": "s4"}),
                    ("highway3.net.xml", {"route": ["h3a", "h3b"]})):
        assert not LaneEnds(load_road(NETS / net, **kw)).any, net


def test_max_accel_to_stop_stops_exactly_at_the_gap():
    rho, b = 0.2, 8.0
    for gap, v in ((93.0, 37.0), (40.0, 20.0), (5.0, 8.0), (0.5, 0.0)):
        a = max_accel_to_stop(gap, v, rho, b)
        u = max(v + a * rho, 0.0)
        travelled = rho * (v + u) / 2.0 + u * u / (2.0 * b)
        assert travelled == pytest.approx(gap, rel=1e-9)
    assert max_accel_to_stop(80.0, 37.0, rho, b) == -math.inf  # 85.6 m to stop at 8 m/s^2
    assert max_accel_to_stop(0.0, 0.0, rho, b) == 0.0


def _decide(s: float, v: float, a_cmd: float, plan_d: float | None = None):
    """The envelope's decision for an ego in the acceleration lane (d = -3.7) commanding ``a_cmd``;
    ``plan_d``: the lateral position its plan ends at (a merge toward the through lane), else none."""
    env = SafetyEnvelope(SafetyConfig(), ONRAMP, DT, L, W)
    env.warm_up()
    ego = VehicleState(s, -3.7, 0.0, v, L, W)
    v1 = v + a_cmd * DT
    plan = None
    if plan_d is not None:
        X = np.array([[s, -3.7, 0.0, v], [s + v1 * DT, -3.7, 0.0, v1], [s + 2 * v1 * DT, plan_d, 0.05, v1]])
        plan = Plan("ego", 0.0, DT, X, np.zeros((2, 2)))
    cmd = Command(s + 0.5 * (v + v1) * DT, -3.7, 0.0, v1, a_cmd, 0.0, plan)
    return env.decide(Observation(0.0, 0, DT, "ego", {"ego": ego}), "ego", cmd)


def test_envelope_waits_short_of_the_lane_end_and_never_passes_it():
    s_end = LaneEnds(ONRAMP).end_s(700.0, -3.7)
    min_gap = SafetyConfig().min_gap_m
    assert _decide(s_end - 200.0, 30.0, 1.0).info is None  # far: accelerate freely
    wait = _decide(s_end - 95.0, 30.0, 1.0)  # it must stop MERGE_ROOM_M short: 56 m at 8 m/s^2 + 6 m
    assert wait.info is not None and "end of its lane" in wait.info.reason and wait.command.speed_mps < 30.0
    # standing at the waiting point: it stays, unless its plan merges toward the through lane
    at = s_end - 0.5 * L - min_gap - MERGE_ROOM_M
    assert _decide(at, 0.0, 1.0).command.speed_mps <= 1e-9
    assert _decide(at, 0.0, 1.0, plan_d=-3.5).info is None
    # at the very end even a merge may not pass it
    end = s_end - 0.5 * L - min_gap
    assert _decide(end, 0.0, 1.0, plan_d=-3.5).command.speed_mps <= 0.5 * DT + 1e-9


def test_a_standing_ego_whose_plan_steers_toward_the_through_lane_may_go():
    # at rest the bicycle cannot move sideways within the plan's horizon, and its heading (here
    # toward the road's edge, as it stopped) says nothing of where it wants to go: the side its
    # plan steers to does
    s_end = LaneEnds(ONRAMP).end_s(700.0, -3.7)
    at = s_end - 0.5 * L - SafetyConfig().min_gap_m - MERGE_ROOM_M
    env = SafetyEnvelope(SafetyConfig(), ONRAMP, DT, L, W)
    env.warm_up()
    ego = VehicleState(at, -3.7, -0.04, 0.0, L, W)

    def speed(steer: float) -> float:
        v = np.array([0.0, 0.25, 0.5])
        X = np.array([[at, -3.7, -0.04, 0.0], [at + 0.01, -3.7, -0.04, v[1]], [at + 0.04, -3.7, -0.04, v[2]]])
        U = np.array([[steer, 2.5], [steer, 2.5]])
        cmd = Command(at, -3.7, -0.04, 0.25, 2.5, steer, Plan("ego", 0.0, DT, X, U))
        return env.decide(Observation(0.0, 0, DT, "ego", {"ego": ego}), "ego", cmd).command.speed_mps

    assert speed(0.08) == pytest.approx(0.25)  # it steers left, toward the through lane: it goes
    assert speed(-0.08) <= 1e-9 and speed(0.0) <= 1e-9  # toward the edge, or straight on: it waits


def test_dense_onramp_tactical_ego_waits_short_of_the_lane_end_and_merges(tmp_path):
    from hgtp_sumo.config.scenario import load_scenario
    from hgtp_sumo.runner.run import run_scenario

    gains = "{leader: {lane_gains: [1.0, 4.0, 1.0]}, follower: {lane_gains: [1.0, 4.0, 1.0]}}"
    sc = load_scenario(REPO / "scenarios" / "traffic" / "dense_onramp.yaml",
                       [f"ego.driver={{type: tactical, tactical: {gains}}}", "traffic.flows.0.vehs_per_hour=1800",
                        "ego.start.pos_m=8.1527", "ego.start.speed_mps=25.8912", "simulation.duration_s=15.0",
                        "outputs.plot=false", "outputs.tripinfo=false", "outputs.statistics=false"], seed=4001)
    r = run_scenario(sc, tmp_path)
    m = r.metrics
    assert m.status == "ok", m.reason
    assert not m.traffic.ego_collisions and "traffic_collisions_with_ego: 0" in r.summary()
    z = np.load(r.run_dir / "episode.npz", allow_pickle=True)
    X = z["states"][:, 0]
    s_end = LaneEnds(sc.road).end_s(700.0, -3.7)
    in_acc = X[:, 1] < -1.85  # the centre in the acceleration lane
    assert in_acc.any() and (X[in_acc, 0] + 0.5 * L < s_end).all()  # never past its end
    assert X[-1, 1] > -1.85  # merged: it slowed to wait short of the end and found a gap


def test_a_standing_ego_is_advised_the_stop_its_lanes_end_asks_for():
    env = SafetyEnvelope(SafetyConfig(), ONRAMP, DT, L, W)
    env.warm_up()
    s_end = LaneEnds(ONRAMP).end_s(700.0, -3.7)
    at = s_end - 0.5 * L - SafetyConfig().min_gap_m - MERGE_ROOM_M - 0.05  # 5 cm short of the waiting point
    ego = VehicleState(at, -3.7, 0.0, 0.0, L, W)
    obs = Observation(0.0, 0, DT, "ego", {"ego": ego})
    advised = env.safe_speed_mps(obs, "ego", 2.5)
    assert 0.0 < advised < 2.5 * DT
    # a command at the advised speed goes through; the planner's wish to creep on at 2.5 m/s^2 is capped
    cmd = Command(at + 0.5 * advised * DT, -3.7, 0.0, advised, advised / DT, 0.0, None)
    assert env.decide(obs, "ego", cmd).info is None
    assert _decide(at, 0.0, 2.5).info is not None
    # far from the end, and while it moves, the advice leaves the lane's end to the check
    assert env.safe_speed_mps(Observation(0.0, 0, DT, "ego", {"ego": VehicleState(at - 300.0, -3.7, 0.0, 0.0, L, W)}),
                              "ego", 2.5) == float("inf")
    assert env.safe_speed_mps(Observation(0.0, 0, DT, "ego", {"ego": VehicleState(at - 40.0, -3.7, 0.0, 20.0, L, W)}),
                              "ego", 2.5) == float("inf")
