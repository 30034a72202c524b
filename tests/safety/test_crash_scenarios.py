"""Scenarios that try to make the ego crash, in closed loop on real SUMO with the real planners.

Every scenario of ``scenarios/safety/`` with every ego planner behind the envelope (the default):
no collision at all, the episode runs to its end. Without the envelope, two of them do crash
(the 4D game follows the lead into a revealed stopped car, and expects the IDM human to yield):
that is what makes them tests of the envelope rather than of the planners. (The raw 3D ego sees the stopped car through its
scene, and its 3D table is mirrored when the partner is in the right lane
(``tactical.planner.table_map``), so it sees the lane on her left: it neither rear-ends the lead in
``stopped_car`` nor the cutter in ``cut_in`` -- ``cut_in`` crashes no raw planner, and stays a test
of the envelope's interventions.)
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import pytest

from hgtp_sumo.config import load_scenario
from hgtp_sumo.metrics import compute
from hgtp_sumo.policies import build_all
from hgtp_sumo.runner.run import run_scenario
from hgtp_sumo.sim.loop import run_episode

SAFETY = Path(__file__).resolve().parents[2] / "scenarios" / "safety"
SCENARIOS = ("lead_brakes", "cut_in", "block_lane_change", "stopped_car", "idm_no_yield")
PLANNERS = ("hierarchical_3d", "hierarchical_4d", "tactical", "tactical_long")


def _run(name: str, *overrides: str):
    sc = load_scenario(SAFETY / f"{name}.yaml", list(overrides))
    log = run_episode(sc, build_all(sc))
    return log, compute(log, sc.config.success)


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("name", SCENARIOS)
def test_no_planner_crashes_behind_the_envelope(name, planner):
    log, m = _run(name, f"ego.driver.type={planner}")
    assert log.status == "ok", log.reason
    assert log.safety_enabled and m.safety.enabled
    assert not m.collision, f"{name}/{planner}: collisions {m.collisions}, causes {m.safety.causes}"
    assert m.safety.ego_caused_collisions == 0


@pytest.mark.parametrize("name,planner,other,cause", [
    ("stopped_car", "hierarchical_4d", "lead", "ego_rear_end"),
    ("idm_no_yield", "hierarchical_4d", "human", "ego_rear_end"),  # the envelope's raw case: the 4D ego rear-ends the IDM human
])
def test_without_the_envelope_these_starts_crash(name, planner, other, cause):
    log, m = _run(name, f"ego.driver.type={planner}", "safety.enabled=false")
    assert not log.safety_enabled and m.safety.intervention_steps == 0
    ego_caused = [c for c in m.safety.causes if c.ego_caused]
    assert ego_caused and any(other in c.vehicles for c in ego_caused), m.safety.causes
    assert any(c.cause == cause for c in ego_caused)


def test_interventions_are_recorded_in_the_run_folder(tmp_path):
    sc = load_scenario(SAFETY / "cut_in.yaml", ["outputs.plot=false"])
    res = run_scenario(sc, tmp_path)
    assert res.ok and not res.metrics.collision
    safety = json.loads((res.run_dir / "metrics.json").read_text())["safety"]
    assert safety["enabled"] and safety["intervention_steps"] > 0 and safety["ego_caused_collisions"] == 0
    assert safety["first_intervention_time_s"] == safety["onsets"][0]["time_s"]
    rows = list(csv.DictReader(io.StringIO((res.run_dir / "trajectory.csv").read_text())))
    ego_shield = [r["shield"] for r in rows if r["vehicle_id"] == "ego" and r["shield"]]
    assert len(ego_shield) == safety["intervention_steps"]
    assert sum(safety["by_stage"].values()) >= len(ego_shield)
    assert all(r["shield"] == "" for r in rows if r["vehicle_id"] != "ego")
    # each onset is also an event of the log
    from hgtp_sumo.runner.run_folder import load_episode

    log = load_episode(res.run_dir / "episode.npz")
    assert [e.time_s for e in log.events if e.kind == "shield"][0] == pytest.approx(safety["onsets"][0]["time_s"])
    assert (log.interventions()[:, 0] != "").sum() == safety["intervention_steps"]
