"""``batch --resume`` never keeps a run made with other settings: when a driver preset changes,
the run's hash (and folder) changes and it runs again."""

from __future__ import annotations

from pathlib import Path

import yaml

from hgtp_sumo.runner.batch import run_batch
from hgtp_sumo.config import tactical as tactical_cfg
from hgtp_sumo.config.sweep import load_sweep

REPO = Path(__file__).resolve().parents[2]


def test_resume_reruns_when_a_preset_changes(tmp_path: Path, monkeypatch):
    sweep = tmp_path / "s.yaml"
    sweep.write_text(yaml.safe_dump({
        "name": "presets", "scenarios": [str(REPO / "scenarios" / "smoke.yaml")],
        "grid": {"ego.driver": [{"type": "tactical"}], "simulation.duration_s": [0.5]},
        "seeds": {"count": 1},
    }))
    out = tmp_path / "out"
    first = run_batch(load_sweep(sweep), out, workers=1, progress=False, warm=False)
    assert first.counts()["ok"] == 1
    same = run_batch(load_sweep(sweep), out, workers=1, resume=True, progress=False, warm=False)
    assert (same.ran, same.skipped) == (0, 1)

    paper = tactical_cfg.PRESETS["paper"]

    def changed():
        d = paper()
        d["leader"] = dict(d["leader"], goal_speed_mps=30.0)
        return d

    monkeypatch.setitem(tactical_cfg.PRESETS, "paper", changed)
    again = run_batch(load_sweep(sweep), out, workers=1, resume=True, progress=False, warm=False)
    assert (again.ran, again.skipped) == (1, 0)
    assert again.rows[0]["run_name"] != first.rows[0]["run_name"]
    resolved = yaml.safe_load((out / "runs" / again.rows[0]["run_name"] / "config.resolved.yaml").read_text())
    assert resolved["ego"]["driver"]["tactical"]["leader"]["goal_speed_mps"] == 30.0
