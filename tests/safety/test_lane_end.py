"""The end of the ego's lane as a stopped obstacle (safety/lane_end.py).

- where lanes end: the on-ramp's acceleration lane at SUMO's end of merge_0, no lane anywhere on
  the nets whose lanes run to the route's end (there the envelope is unchanged);
- the bound: kept for the response time and followed by emergency braking, the acceleration stops
  the ego exactly at the gap; the envelope brakes for the lane end only when it must;
- closed loop: the dense on-ramp start where the tactical ego, racing for a gap, drove past the end
  of the acceleration lane (off SUMO's net) and then into the car beside it now stops short of the
  end, inside its lane, with no collision (it finds no gap there: a stopped ego does not merge).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config.safety import SafetyConfig
from hgtp_sumo.road import load_road
from hgtp_sumo.safety.envelope import SafetyEnvelope
from hgtp_sumo.safety.lane_end import LaneEnds, max_accel_to_stop
from hgtp_sumo.types import Command, Observation, VehicleState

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


def _decide(s: float, v: float, a_cmd: float):
    env = SafetyEnvelope(SafetyConfig(), ONRAMP, DT, L, W)
    env.warm_up()
    ego = VehicleState(s, -3.7, 0.0, v, L, W)
    v1 = v + a_cmd * DT
    cmd = Command(s + 0.5 * (v + v1) * DT, -3.7, 0.0, v1)
    return env.decide(Observation(0.0, 0, DT, "ego", {"ego": ego}), "ego", cmd)


def test_envelope_brakes_for_the_lane_end_only_when_it_must():
    s_end = LaneEnds(ONRAMP).end_s(700.0, -3.7)
    assert _decide(s_end - 200.0, 30.0, 1.0).info is None  # far: accelerate freely
    dec = _decide(s_end - 60.0, 30.0, 1.0)  # 56 m to stop at 8 m/s^2 after 0.2 s
    assert dec.info is not None and dec.info.kind == "brake_emergency" and "end of its lane" in dec.info.reason
    assert dec.command.speed_mps < 30.0
    stopped = _decide(s_end - 0.5 * L - 1.5, 0.0, 0.5)  # standing at the end: it may not creep past min_gap
    assert stopped.command.speed_mps <= 0.5 * DT + 1e-9


def test_dense_onramp_tactical_ego_stops_short_of_the_lane_end_inside_its_lane(tmp_path):
    from hgtp_sumo.config.scenario import load_scenario
    from hgtp_sumo.run import run_scenario

    gains = "{leader: {lane_gains: [1.0, 4.0, 1.0]}, follower: {lane_gains: [1.0, 4.0, 1.0]}}"
    sc = load_scenario(REPO / "scenarios" / "traffic" / "dense_onramp.yaml",
                       [f"ego.driver={{type: tactical, tactical: {gains}}}", "traffic.flows.0.vehs_per_hour=1800",
                        "ego.start.pos_m=8.1527", "ego.start.speed_mps=25.8912", "simulation.duration_s=20.0",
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
    # no gap came in 1800 veh/h/lane: it stopped short of the end, its whole body in its lane
    # (before the steer-back it stopped 0.6 m across the line and the passing cars hit it)
    stopped = X[:, 3] < 0.05
    assert stopped.any() and (X[stopped, 1] + 0.5 * W < -1.85).all()
