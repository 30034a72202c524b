"""Ctrl-C on a real batch process: at any moment (while it imports, in the warm-up, while runs go)
it ends with exit status 130 and the one line 'interrupted' -- no traceback -- and leaves no child
run behind. SIGINT is sent to the batch's whole process group, as a terminal's Ctrl-C is."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _sweep(tmp: Path) -> Path:
    sweep = tmp / "sigint.yaml"
    sweep.write_text(
        "name: sigint\n"
        f"scenarios: [{ROOT / 'scenarios' / 'hard_merge.yaml'}]\n"
        "grid:\n  ego.driver: [{type: hierarchical_3d}]\n  simulation.duration_s: [4.0]\n"
        "seeds: {start: 0, count: 6}\ntimeout_s: 300\n"
    )
    return sweep


def _alive_with(marker: str) -> list[int]:
    pids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                cmd = (d / "cmdline").read_bytes().decode(errors="replace")
            except OSError:
                continue
            if marker in cmd and int(d.name) != os.getpid():
                pids.append(int(d.name))
    return pids


def _maps(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return ""


def _wait_for(cond, timeout_s: float) -> None:
    t0 = time.monotonic()
    while not cond():
        if time.monotonic() - t0 > timeout_s:
            raise AssertionError("the batch never reached the phase to interrupt")
        time.sleep(0.05)


@pytest.mark.parametrize("phase", ["imports", "warmup", "runs"])
def test_ctrl_c_ends_a_batch_cleanly(tmp_path, phase):
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.Popen(
        [sys.executable, "-m", "hgtp_sumo", "batch", str(_sweep(tmp_path)), "--workers", "1", "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, start_new_session=True,
    )
    try:
        if phase == "imports":
            # inside hgtp_sumo's own imports (numba's extension loaded), not the interpreter's start-up
            _wait_for(lambda: "numba" in _maps(proc.pid), 60)
        elif phase == "warmup":
            _wait_for(lambda: (out / ".warmup").is_dir() and _alive_with(str(out / ".warmup")), 120)
        else:
            _wait_for(lambda: any(out.glob("runs/*/result.json")), 240)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "Exception ignored" not in err, err
    assert err.strip().splitlines()[-1] == "interrupted"
    time.sleep(0.5)
    assert _alive_with(str(out)) == [], "a child run outlived the interrupted batch"
    if phase == "runs":
        assert len(list(out.glob("runs/*/result.json"))) < 6  # it did stop early
