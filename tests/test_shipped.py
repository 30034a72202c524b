"""The shipped scenarios and sweeps by name: listed by `hgtp-sumo scenarios`, run and checked by
name from any folder, a name that is neither a path nor shipped refused in one line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from hgtp_sumo.shipped import NETS, SCENARIOS, UnknownScenario, catalogue, resolve

ROOT = Path(__file__).resolve().parents[1]


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "hgtp_sumo", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=300)


def test_the_shipped_folders_are_the_repository_folders():
    assert SCENARIOS.resolve() == (ROOT / "scenarios").resolve()
    assert NETS.resolve() == (ROOT / "sumo_nets").resolve()


def test_the_catalogue_names_every_scenario_and_sweep_with_a_description():
    items = {s.name: s for s in catalogue()}
    assert len(items) == len(list((ROOT / "scenarios").rglob("*.yaml")))
    assert items["overtaking"].kind == "scenario" and items["sweeps/robustness"].kind == "sweep"
    assert all(s.description for s in items.values()), [n for n, s in items.items() if not s.description]
    assert all(len(s.description) <= 100 for s in items.values())


def test_names_resolve_and_an_existing_path_wins(tmp_path):
    assert resolve("overtaking") == SCENARIOS / "overtaking.yaml"
    assert resolve("cut_in") == SCENARIOS / "safety" / "cut_in.yaml"  # a unique last part
    assert resolve("robustness", "sweep") == SCENARIOS / "sweeps" / "robustness.yaml"
    mine = tmp_path / "overtaking"
    mine.write_text("name: mine\n")
    assert resolve(str(mine)) == mine
    with pytest.raises(UnknownScenario, match="closest: overtaking"):
        resolve("overtakin")
    with pytest.raises(UnknownScenario, match="no shipped sweep"):
        resolve("overtaking", "sweep")


def test_scenarios_command_lists_them_from_an_empty_folder(tmp_path):
    out = _cli("scenarios", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "  overtaking " in out.stdout and "  sweeps/robustness " in out.stdout
    assert "Ego 19.9 m behind the human" in out.stdout


def test_an_unknown_name_is_one_line_with_the_closest_names_rc_2(tmp_path):
    out = _cli("run", "overtakng", cwd=tmp_path)
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and "closest: overtaking" in out.stderr
    assert not (tmp_path / "out").exists()


def test_validate_takes_scenarios_and_sweeps_by_name_and_path(tmp_path):
    out = _cli("validate", "overtaking", "sweeps/bench", str(ROOT / "scenarios" / "sweeps" / "yield.yaml"), cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "ok: overtaking (overtaking-" in out.stdout
    assert "ok: sweeps/bench (sweep bench-" in out.stdout and "8 runs" in out.stdout
    bad = tmp_path / "bad_sweep.yaml"
    bad.write_text("name: bad\nscenarios: [nowhere.yaml]\n")
    out = _cli("validate", str(bad), cwd=tmp_path)
    assert out.returncode == 2 and "nowhere.yaml" in out.stderr


def test_batch_dry_run_lists_the_runs_and_runs_nothing(tmp_path):
    out = _cli("batch", "bench", "--dry-run", "--out", str(tmp_path / "b"), cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    rows = [line for line in out.stdout.splitlines() if "overtaking-" in line]
    assert len(rows) == 8 and len({r.split()[1] for r in rows}) == 8  # eight distinct runs
    assert "dry run: nothing ran" in out.stdout and not (tmp_path / "b").exists()
