"""SUMO must put an externally moved car where it was commanded; when it does not, the episode
fails with the reason instead of logging SUMO's pose as driving (sim/loop.py, ``command_not_honoured``).

The case is a real one, found by a perturbed sweep of ``onramp_from_ramp`` (seed 0):
the hierarchical ego moved back into the ending acceleration lane, and at the lane's dead end SUMO
reported it at 0 m/s although it was commanded to keep ~38.8 m/s. The planner no longer enters
an ending lane it has left (``lane_entry_lookahead_s``), so the test drives a constant-speed car
along the acceleration lane into its dead end: the same SUMO behaviour, with no planner involved.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hgtp_sumo.config import load_scenario, parse_scenario
from hgtp_sumo.policies import build_all
from hgtp_sumo.sim.loop import run_episode

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
NETS = SCENARIOS.parent / "sumo_nets"


def test_a_pose_sumo_did_not_honour_fails_the_episode():
    # merge_0 (the acceleration lane, centre d = -3.7 m) ends 294 m into 'merge' with no successor.
    # A car 1 m left of its centre there (as the sweep's ego was) is frozen at the dead end, speed 0;
    # at the centre SUMO instead lets it leave the net (lane "", honoured: no fault)
    data = {
        "name": "dead_end", "simulation": {"duration_s": 6.0, "seed": 0},
        "road": {"net": str(NETS / "onramp.net.xml"), "route": ["merge", "out"]},
        "safety": {"enabled": False},
        "ego": {"id": "ego", "start": {"s_m": 230.0, "d_m": -2.7, "speed_mps": 30.0},
                "driver": {"type": "constant"}},
        "humans": [{"id": "human", "start": {"edge": "merge", "lane": 2, "pos_m": 200.0, "speed_mps": 30.0},
                    "driver": {"type": "constant"}}],
        "success": {"kind": "no_collision"},
    }
    sc = parse_scenario(data, NETS / "dead_end_test.yaml")
    log = run_episode(sc, build_all(sc))
    assert log.status == "failed", log.reason
    ev = [e for e in log.events if e.kind == "command_not_honoured"]
    assert len(ev) == 1 and ev[0].vehicle_id == "ego", log.events
    assert "speed" in log.reason and "0.0 m/s" in log.reason
    assert ev[0].time_s < 3.0  # at the dead end (64 m away at 30 m/s), not later
    # the rows logged before the fault are honest driving: the ego was moving at its speed
    speeds = log.states[:, 0, 3]
    speeds = speeds[np.isfinite(speeds)]
    assert np.allclose(speeds, 30.0)


def test_honoured_commands_pass_on_every_shipped_road():
    # the curved, ramp and three-lane roads: the check never fires on ordinary driving
    for name in ("curved_overtaking", "onramp_merge", "highway3_merge"):
        sc = load_scenario(SCENARIOS / f"{name}.yaml", ["simulation.duration_s=4.0"])
        log = run_episode(sc, build_all(sc))
        assert log.status == "ok", (name, log.reason)
