"""SUMO must put an externally moved car where it was commanded; when it does not, the episode
fails with the reason instead of logging SUMO's pose as driving (sim/loop.py, ``command_not_honoured``).

The case is a real one, found by a perturbed sweep of ``onramp_from_ramp`` (seed 0): the
hierarchical ego merges behind a faster human, moves back into the ending acceleration lane to pass
on the right, and at the lane's dead end SUMO reports it at 0 m/s although it was commanded to
keep ~38.8 m/s (before the check the log carried the freeze as a normal state). If a planner change
makes this start drive differently, the test says so and a new start must be found.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hgtp_sumo.config import load_scenario
from hgtp_sumo.policies import build_all
from hgtp_sumo.sim.loop import run_episode

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
_DEAD_END_START = ["simulation.seed=0", "ego.start.pos_m=255.20727212994547", "ego.start.speed_mps=28.520835823044536",
                   "humans.0.start.speed_mps=33.95308652192071"]


def test_a_pose_sumo_did_not_honour_fails_the_episode():
    sc = load_scenario(SCENARIOS / "onramp_from_ramp.yaml", _DEAD_END_START)
    log = run_episode(sc, build_all(sc))
    assert log.status == "failed", log.reason
    ev = [e for e in log.events if e.kind == "command_not_honoured"]
    assert len(ev) == 1 and ev[0].vehicle_id == "ego", log.events
    assert "speed" in log.reason and "0.0 m/s" in log.reason
    # the rows logged before the fault are honest driving: the ego was moving fast
    speeds = log.states[: log.states.shape[0], 0, 3]
    speeds = speeds[np.isfinite(speeds)]
    assert speeds[-1] > 30.0 and np.all(speeds > 20.0)


def test_honoured_commands_pass_on_every_shipped_road():
    # the curved, ramp and three-lane roads: the check never fires on ordinary driving
    for name in ("curved_overtaking", "onramp_merge", "highway3_merge"):
        sc = load_scenario(SCENARIOS / f"{name}.yaml", ["simulation.duration_s=4.0"])
        log = run_episode(sc, build_all(sc))
        assert log.status == "ok", (name, log.reason)
