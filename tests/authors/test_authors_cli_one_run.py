"""``hgtp-sumo reproduce --authors-runs --ids ID`` on one real run (SUMO, their settings), and the
committed report (docs/reproduction_authors.md) has the structure the generator writes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from hgtp_sumo.reproduce.report import TALLY_PREFIX, TITLE, parse_tally, structure

REPO = Path(__file__).resolve().parents[2]
DOC = REPO / "docs" / "reproduction_authors.md"
#: The authors' 3D hard merge against their simulated human (prev_opt, one game per replan).
RUN = "all_case_studies/3d_strat_val_prev_opt_no_hessian_hard_merging_vs_simple_optimizer_car"


def _cli(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "hgtp_sumo", *args], cwd=REPO, capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture(scope="module")
def one(tmp_path_factory):
    out = tmp_path_factory.mktemp("authors-one")
    report = out / "doc" / "reproduction_authors.md"
    # its folder name alone names the run
    p = _cli("reproduce", "--authors-runs", "--ids", RUN.split("/", 1)[1], "--out", str(out / "run"), "--report",
             str(report), "--workers", "1")
    return p, out / "run", report


def test_one_run_through_the_cli(one):
    p, out, report = one
    assert p.returncode == 0, p.stderr
    assert "agreement with the authors' runs: 1 of 1 (trivial baseline 1 of 1)" in p.stdout
    rows = json.loads((out / "authors_runs.json").read_text())
    assert [r["id"] for r in rows] == [RUN] and rows[0]["status"] == "ok" and rows[0]["agrees"]
    theirs, ours = rows[0]["theirs"]["descriptor"], rows[0]["ours"]["descriptor"]
    assert theirs["ego_lanes"] == ours["ego_lanes"] == [0, 1] and ours["final_order"] == "ahead"
    assert abs(theirs["ego_change_times_s"][0] - ours["ego_change_times_s"][0]) <= 1.0
    assert rows[0]["traj_ego"]["rms_m"] > 0 and rows[0]["traj_ego"]["parting_time_s"] is not None
    text = report.read_text()
    assert text == (out / "report.md").read_text()
    assert text.splitlines()[:3] == [TITLE, "", f"{TALLY_PREFIX}**1 of 1** (trivial baseline **1 of 1**)"]
    assert "--ids 3d_strat_val_prev_opt_no_hessian_hard_merging_vs_simple_optimizer_car" in text
    assert "cores, load average" in text and "on commit `" in text


def test_the_committed_report_has_the_generated_structure(one):
    _, _, report = one
    committed = DOC.read_text()
    assert structure(committed) == structure(report.read_text())
    tally = parse_tally("\n".join(committed.splitlines()[:3]))  # in its first lines
    assert tally is not None and tally[2] == 112, "the committed report covers all 112 runs"
    agree, base, total = tally
    assert 0 <= base <= total and 0 <= agree <= total
    assert "**with uncommitted changes**" not in committed  # it ran on a commit
    assert "hgtp-sumo reproduce --authors-runs" in committed and "cores, load average" in committed


def test_bad_names_fail_in_one_line_before_any_simulation(tmp_path):
    p = _cli("reproduce", "--authors-runs", "--ids", f"{RUN},3d_strat_val_prev_opt_no_hessian_hard_merging",
             "--out", str(tmp_path / "x"), timeout=60)
    assert p.returncode == 2 and p.stderr.count("\n") == 1, p.stderr
    assert p.stderr.startswith("error: --ids: no authors' run") and "close: " in p.stderr and RUN in p.stderr
    p = _cli("reproduce", "--authors-runs", "--config", "hierarchical_3d/prev-opt", "--out", str(tmp_path / "x"),
             timeout=60)
    assert p.returncode == 2 and "close: hierarchical_3d/prev_opt" in p.stderr
    assert not (tmp_path / "x").exists()
    p = _cli("reproduce", "--ids", RUN, timeout=60)
    assert p.returncode == 2 and "--ids needs --authors-runs" in p.stderr
