"""Our frame on SUMO's internal junction lanes (real on-ramp net, real libsumo).

``curved2``'s junction lanes are 0.28 m long, so a car spends at most one step on one. The on-ramp
net's lane drop (node ``c``, ``merge`` -> ``out``) has 8 m junction lanes: a car at 20 m/s is on
one for three or four steps. There, for an externally moved car and a SUMO IDM car, at every step
SUMO reports a junction lane:
- SUMO's centre (front bumper minus half a length along its heading) is our ``to_xy(s, d)``
  within 1 cm;
- our lane table at the front names the same junction lane, and SUMO's position along it is ours
  (``LaneTable.lane_pos``) within 5 cm;
- ``s`` increases.
"""

from __future__ import annotations

import math
from pathlib import Path

import libsumo
import numpy as np

from hgtp_sumo.config.scenario import parse_scenario
from hgtp_sumo.policies.registry import build_all
from hgtp_sumo.sim import SumoSession
from hgtp_sumo.types import Observation

NETS = Path(__file__).resolve().parents[2] / "sumo_nets"


def test_sumo_junction_lanes_agree_with_our_frame():
    data = {
        "name": "junction_lanes", "simulation": {"duration_s": 6.0, "seed": 1},
        "road": {"net": str(NETS / "onramp.net.xml"), "route": ["in", "merge", "out"]},
        "safety": {"enabled": False},
        # lane 1 at s = 860 m is merge_1, which continues through the 8 m junction lane into out_0
        "ego": {"id": "ego", "start": {"s_m": 860.0, "lane": 1, "speed_mps": 20.0}, "driver": {"type": "constant"}},
        "humans": [{"id": "idm", "start": {"s_m": 835.0, "lane": 2, "speed_mps": 20.0},
                    "driver": {"type": "sumo", "car_following_model": "IDM", "desired_speed_mps": 20.0,
                               "lane_changing": False}}],
        "success": {"kind": "no_collision"},
    }
    sc = parse_scenario(data, NETS / "junction_lanes_test.yaml")
    road = sc.road
    pols = build_all(sc)
    on_junction = {"ego": 0, "idm": 0}
    last_s = {"ego": -math.inf, "idm": -math.inf}
    worst_xy = worst_pos = 0.0
    with SumoSession(sc) as sim:
        for pol in pols.values():
            pol.reset(road, sim.dt_s, 1)
        for k in range(50):
            states = {vid: sim.state(vid) for vid in sim.vehicle_ids}
            for vid, st in states.items():
                assert st.s_m > last_s[vid]
                last_s[vid] = st.s_m
                lane_id = libsumo.vehicle.getLaneID(vid)
                if not lane_id.startswith(":"):
                    continue
                on_junction[vid] += 1
                x, y = libsumo.vehicle.getPosition(vid)
                phi = math.radians(90.0 - libsumo.vehicle.getAngle(vid))
                half = 0.5 * st.length_m
                ox, oy = road.to_xy(st.s_m, st.d_m)
                worst_xy = max(worst_xy, math.hypot(x - half * math.cos(phi) - ox[0], y - half * math.sin(phi) - oy[0]))
                front_s = st.s_m + half * math.cos(st.heading_rad)
                front_d = st.d_m + half * math.sin(st.heading_rad)
                assert road.sumo_lane(front_s, front_d)[2] == lane_id, (k, vid, lane_id)
                pos = road.lanes.lane_pos(lane_id, front_s, front_d)
                worst_pos = max(worst_pos, abs(libsumo.vehicle.getLanePosition(vid) - pos))
            obs = Observation(k * sim.dt_s, k, sim.dt_s, "ego", states, {})
            sim.apply("ego", pols["ego"].act(obs))
            sim.step()
    print("junction steps", on_junction, "worst x-y [m]", worst_xy, "worst lane position [m]", worst_pos)
    assert on_junction["ego"] >= 3 and on_junction["idm"] >= 3  # 8 m at 2 m per step
    assert worst_xy < 0.01
    assert worst_pos < 0.05
