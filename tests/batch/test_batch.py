"""Batches with real child processes and real SUMO: statuses, determinism across workers and
backends, atomic per-run results, resume after interruption, and a SIGKILLed worker."""

from __future__ import annotations

import json
import os
import shutil
import signal
import threading
import time
from pathlib import Path

import pytest
import yaml

from batch_results import results_table
from hgtp_sumo.runner.batch import run_batch
from hgtp_sumo.config.sweep import load_sweep

REPO = Path(__file__).resolve().parents[2]
SMOKE = REPO / "scenarios" / "smoke.yaml"


def _sweep(tmp_path: Path, name: str = "b", **extra) -> Path:
    data = {"name": name, "scenarios": [str(SMOKE)], "seeds": {"count": 3},
            "perturb": {"humans.0.start.s_m": {"uniform": [-3.0, 3.0]}}, **extra}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.fixture(scope="module")
def one_worker(tmp_path_factory) -> tuple[Path, Path]:
    tmp = tmp_path_factory.mktemp("w1")
    sweep = _sweep(tmp)
    out = tmp / "out"
    res = run_batch(load_sweep(sweep), out, workers=1, progress=False)
    assert res.counts()["ok"] == 3
    return sweep, out


def test_every_run_has_its_folder_and_atomic_result(one_worker):
    _, out = one_worker
    rows = results_table(out)
    assert [r["status"] for r in rows] == ["ok"] * 3
    for r in rows:
        run_dir = out / "runs" / r["run_name"]
        result = json.loads((run_dir / "result.json").read_text())
        assert result["status"] == "ok"
        assert (run_dir / "trajectory.csv").stat().st_size > 0
        assert result["metrics"]["trajectory_hash"] == r["trajectory_hash"]
    assert not list(out.rglob("*.tmp")), "no temporary files are left behind"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["constant vs scripted"]["runs"] == 3


def test_two_workers_give_identical_trajectories(one_worker, tmp_path: Path):
    sweep, out1 = one_worker
    out2 = tmp_path / "out2"
    run_batch(load_sweep(sweep), out2, workers=2, progress=False)
    assert results_table(out2) == results_table(out1)
    assert len({r["trajectory_hash"] for r in results_table(out2)}) == 3  # the perturbations differ


def test_ray_backend_gives_identical_trajectories(one_worker, tmp_path: Path):
    sweep, out1 = one_worker
    out3 = tmp_path / "out3"
    run_batch(load_sweep(sweep), out3, workers=2, backend="ray", progress=False)
    assert results_table(out3) == results_table(out1)


def test_resume_reruns_only_unfinished_runs_and_matches(one_worker, tmp_path: Path):
    sweep, out1 = one_worker
    out = shutil.copytree(out1, tmp_path / "out")  # a finished batch, as the module's batch left it
    rows = results_table(out)
    (out / "runs" / rows[0]["run_name"] / "result.json").unlink()          # never finished
    crashed = out / "runs" / rows[1]["run_name"] / "result.json"
    crashed.write_text(json.dumps({"status": "crashed", "reason": "killed", "metrics": {}}))
    kept = (out / "runs" / rows[2]["run_name"] / "result.json").read_text()
    res = run_batch(load_sweep(sweep), out, workers=1, resume=True, progress=False, warm=False)
    assert (res.ran, res.skipped) == (2, 1)
    assert (out / "runs" / rows[2]["run_name"] / "result.json").read_text() == kept
    assert results_table(out) == results_table(out1)


def test_resume_reruns_a_result_whose_metrics_do_not_read_back(one_worker, tmp_path: Path):
    """A result.json that says ok but whose metrics lost a key (hand-edited, or written by other
    code) is run again on resume -- it must not enter the table as a collision-free run."""
    sweep, out1 = one_worker
    out = shutil.copytree(out1, tmp_path / "out")  # a finished batch, as the module's batch left it
    rows = results_table(out)
    broken = out / "runs" / rows[0]["run_name"] / "result.json"
    result = json.loads(broken.read_text())
    del result["metrics"]["n_steps"]
    broken.write_text(json.dumps(result))
    res = run_batch(load_sweep(sweep), out, workers=1, resume=True, progress=False, warm=False)
    assert (res.ran, res.skipped) == (1, 2)
    assert "n_steps" in json.loads(broken.read_text())["metrics"]
    assert results_table(out) == results_table(out1)


def test_a_row_whose_metrics_do_not_read_is_crashed_with_its_reason(one_worker):
    from hgtp_sumo.runner.batch import _row

    sweep, out = one_worker
    spec = load_sweep(sweep).runs[0]
    result = json.loads((out / "runs" / spec.run_name / "result.json").read_text())
    del result["metrics"]["n_steps"]
    row = _row(spec, result)
    assert row["status"] == "crashed"
    assert "metrics unreadable" in row["reason"] and "n_steps" in row["reason"]


def test_timeout_is_recorded_and_the_batch_goes_on(tmp_path: Path):
    # 0.05 s cannot even start Python + libsumo: every run times out, none hangs the batch.
    sweep = _sweep(tmp_path, "t", timeout_s=0.05)
    res = run_batch(load_sweep(sweep), tmp_path / "out", workers=2, progress=False, warm=False)
    assert res.counts()["timeout"] == 3
    assert all("timeout_s=0.05" in r["reason"] for r in res.rows)


def _children(run_dir: str) -> list[int]:
    pids = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            cmd = (proc / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if b"hgtp_sumo.runner.child_run" in cmd and run_dir.encode() in cmd:
            pids.append(int(proc.name))
    return pids


def test_sigkilled_worker_is_recorded_then_resume_completes(tmp_path: Path):
    sweep_path = _sweep(tmp_path, "k", seeds={"count": 2}, plots=True)  # plots make runs last seconds
    sweep = load_sweep(sweep_path)
    out = tmp_path / "out"
    victim = str(out / "runs" / sweep.runs[0].run_name)
    killed: list[int] = []

    def killer() -> None:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not killed:
            for pid in _children(victim):
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
            time.sleep(0.01)

    th = threading.Thread(target=killer)
    th.start()
    res = run_batch(sweep, out, workers=1, progress=False, warm=False)
    th.join()
    assert killed, "the victim run was never seen running"
    by_name = {r["run_name"]: r for r in res.rows}
    assert by_name[sweep.runs[0].run_name]["status"] == "crashed"
    assert "SIGKILL" in by_name[sweep.runs[0].run_name]["reason"]
    assert by_name[sweep.runs[1].run_name]["status"] == "ok"   # the batch went on
    again = run_batch(sweep, out, workers=1, resume=True, progress=False, warm=False)
    assert (again.ran, again.skipped) == (1, 1)
    assert again.counts()["ok"] == 2


def test_a_run_that_kills_its_process_is_crashed_and_the_rest_run(tmp_path: Path):
    sweep = _sweep(tmp_path, "f", seeds={"count": 1},
                   grid={"faults": [[{"kind": "kill_process", "at_s": 0.5}], [{"kind": "sumo_error", "at_s": 0.5}], []]})
    res = run_batch(load_sweep(sweep), tmp_path / "out", workers=2, progress=False, warm=False)
    assert [r["status"] for r in res.rows] == ["crashed", "failed", "ok"]
    assert "SIGKILL" in res.rows[0]["reason"]
    assert "SUMO raised" in res.rows[1]["reason"]


def test_interrupted_batch_kills_its_runs_and_resume_matches(one_worker, tmp_path: Path):
    import subprocess
    import sys

    sweep, out1 = one_worker
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "hgtp_sumo", "batch", str(sweep), "--workers", "1", "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not list(out.glob("runs/*/result.json")):
        time.sleep(0.02)
    proc.send_signal(signal.SIGTERM)   # what a CI time limit sends
    assert proc.wait(60) != 0
    time.sleep(0.2)
    assert _children(str(out)) == [], "an interrupted batch leaves no run behind"
    done = list(out.glob("runs/*/result.json"))
    assert 1 <= len(done) < 3
    res = run_batch(load_sweep(sweep), out, workers=2, resume=True, progress=False)
    assert res.skipped == len(done) and res.ran == 3 - len(done)
    assert results_table(out) == results_table(out1)
