"""The adaptive planner in closed loop with real SUMO, real tables (the default 8 hypotheses)
and real kernels: the belief concentrates on the right family on seeded runs, and the
belief is visible in the run folder (trajectory.csv columns, metrics.json, the plot)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config import load_scenario
from hgtp_sumo.policies import build_all
from hgtp_sumo.runner.run import run_scenario
from hgtp_sumo.sim.loop import run_episode

REPO = Path(__file__).resolve().parents[2]
IDM = "{type: sumo, car_following_model: IDM, desired_speed_mps: 34.0, lane_changing: false}"
BOLTZMANN_4D = "{type: boltzmann, strategic: {preset: paper_4d}}"


def _families(series: dict, k: slice | int = slice(None)):
    names = [n for n in series if n.startswith("belief_") and n != "belief_map"]
    B = np.column_stack([np.asarray(series[n])[:, 0] for n in names])
    four = np.array([n.startswith("belief_4d") for n in names])
    assert four.any() and (~four).any()
    return B[:, four].sum(axis=1), B[:, ~four].sum(axis=1), B


def test_idm_human_is_explained_by_the_3d_family_and_the_run_folder_shows_the_belief(tmp_path):
    sc = load_scenario(REPO / "scenarios" / "overtaking.yaml",
                       ["ego.driver.type=hierarchical_adaptive", f"humans.0.driver={IDM}"])
    r = run_scenario(sc, tmp_path)
    assert r.ok and not r.metrics.collision
    # trajectory.csv: one column per hypothesis (+ the MAP index), filled on the ego's rows
    with open(r.run_dir / "trajectory.csv") as fh:
        rows = list(csv.DictReader(fh))
    cols = [c for c in rows[0] if c.startswith("belief_") and c != "belief_map"]
    assert len(cols) == 8 and "belief_3d_b1" in cols and "belief_4d_b0.1" in cols
    ego = [row for row in rows if row["vehicle_id"] == "ego" and row["belief_3d_b1"] != "nan"]
    t = np.array([float(row["time_s"]) for row in ego])
    B = np.array([[float(row[c]) for c in cols] for row in ego])
    np.testing.assert_allclose(B.sum(axis=1), 1.0, atol=1e-9)
    three = B[:, [c.startswith("belief_3d") for c in cols]].sum(axis=1)
    # the 3D family holds >= 0.9 of the belief from 5 s after the start (the cars interact from
    # the start: 20 m apart in one lane) to the end
    assert three[t >= 5.0].min() >= 0.9, three[t >= 5.0].min()
    assert three[0] == pytest.approx(0.5)  # the uniform prior over 4 + 4 hypotheses
    m = json.loads((r.run_dir / "metrics.json").read_text())
    assert m["belief_map_final"].startswith("3d_")
    assert sum(v for k, v in m["belief_final"].items() if k.startswith("3d")) >= 0.9
    assert m["belief_map_changes"][0]["time_s"] == 0.0
    assert (r.run_dir / "trajectory.png").stat().st_size > 10_000


def test_idm_human_hard_merge_3d_family_within_5_s():
    sc = load_scenario(REPO / "scenarios" / "hard_merge.yaml",
                       ["ego.driver.type=hierarchical_adaptive", f"humans.0.driver={IDM}", "simulation.duration_s=6.0"])
    log = run_episode(sc, build_all(sc))
    _, three, _ = _families(log.series)
    k5 = int(round(5.0 / log.dt_s))
    assert three[k5] >= 0.9, three[k5]


@pytest.mark.parametrize("scenario", ["overtaking", "hard_merge"])
def test_4d_boltzmann_human_is_explained_by_the_4d_family_once_she_moved(scenario):
    sc = load_scenario(REPO / "scenarios" / f"{scenario}.yaml",
                       ["ego.driver.type=hierarchical_adaptive", f"humans.0.driver={BOLTZMANN_4D}"], seed=0)
    log = run_episode(sc, build_all(sc))
    assert log.status == "ok"
    four, _, B = _families(log.series)
    d = log.states[:, 1, 1]
    moved = np.flatnonzero(np.abs(d - d[0]) > 0.5)   # she left her lane centre by 0.5 m
    assert moved.size, "the seeded 4D human moves laterally in this run"
    k0 = moved[0] + int(round(1.0 / log.dt_s))        # two strategic steps (1 s) of evidence later
    after = four[k0:][np.isfinite(four[k0:])]
    assert after.size > 20 and after.min() >= 0.7, after.min()
    assert np.all(np.isfinite(B[:-1])) and np.all(B[:-1] > 0.0)
