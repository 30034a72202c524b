"""The command line as a user meets it: the README's commands, exit codes, one-line errors."""

from __future__ import annotations

import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _cli(*args: str, cwd: Path = REPO, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "hgtp_sumo", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout)


def _readme_commands() -> list[str]:
    text = (REPO / "README.md").read_text()
    block = re.search(r"```bash\n(.*?)```", text, re.S)
    assert block, "README must open with a bash block"
    return [line.strip() for line in block.group(1).splitlines() if line.strip()]


def test_readme_opens_with_install_run_and_test_commands():
    first, second = _readme_commands()[:2]
    ci = (REPO / ".ci" / "run").read_text()
    # the install takes the versions CI tested; the run names a shipped scenario
    assert first.startswith('pip install -c .ci/constraints.txt -e ".[test]" && hgtp-sumo run ')
    assert "-c .ci/constraints.txt" in ci and '-e ".[test]"' in ci
    assert second == "python -m pytest -q -n 2"
    assert second in ci.splitlines(), ".ci/run must run the README's test command"


def test_readme_run_command_works_as_written(tmp_path: Path):
    run_part = _readme_commands()[0].split("&&", 1)[1].strip()
    argv = shlex.split(run_part)
    assert argv[:2] == ["hgtp-sumo", "run"]
    proc = _cli(*argv[1:], "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    (run_dir,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    for name in ("config.resolved.yaml", "trajectory.csv", "metrics.json", "trajectory.png"):
        assert (run_dir / name).stat().st_size > 0, name
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert metrics["status"] == "ok"
    assert "success: " in proc.stdout


def test_bad_input_is_one_line_exit_2_without_traceback(tmp_path: Path):
    bad = tmp_path / "bad.yaml"
    bad.write_text((REPO / "scenarios" / "smoke.yaml").read_text().replace("speed_mps: 32.0", "speed_mps: -32.0"))
    proc = _cli("run", str(bad), "--out", str(tmp_path / "out"))
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.strip().count("\n") == 0
    assert f"{bad}: ego.start.speed_mps:" in proc.stderr
    assert not (tmp_path / "out").exists(), "nothing is written for rejected input"


def test_a_run_whose_simulation_process_dies_is_one_line_exit_1(tmp_path: Path):
    # the kill_process fault SIGKILLs the process the simulation runs in: the run's own child, not the command
    proc = _cli("run", "scenarios/smoke.yaml", "--out", str(tmp_path), "--set", "outputs.plot=false",
                "--set", "faults=[{kind: kill_process, at_s: 0.5}]")
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.strip() == "error: run crashed: its process was killed by signal 9 (SIGKILL)"
    (run_dir,) = list(tmp_path.iterdir())
    assert (run_dir / "config.resolved.yaml").is_file() and not (run_dir / "metrics.json").exists()


def test_validate_reports_each_file(tmp_path: Path):
    proc = _cli("validate", "scenarios/smoke.yaml", str(tmp_path / "missing.yaml"))
    assert proc.returncode == 2
    assert "ok: scenarios/smoke.yaml" in proc.stdout
    assert "missing.yaml: file not found" in proc.stderr


def test_run_then_replot_from_the_run_folder(tmp_path: Path):
    proc = _cli("run", "scenarios/smoke.yaml", "--out", str(tmp_path), "--set", "outputs.plot=false")
    assert proc.returncode == 0, proc.stderr
    (run_dir,) = list(tmp_path.iterdir())
    assert not (run_dir / "trajectory.png").exists()
    proc = _cli("plot", str(run_dir))
    assert proc.returncode == 0, proc.stderr
    assert (run_dir / "trajectory.png").stat().st_size > 0
    assert _cli("plot", str(tmp_path)).returncode == 2


def test_fcd_output_and_replay_config(tmp_path: Path):
    import xml.etree.ElementTree as ET

    proc = _cli("run", "scenarios/smoke.yaml", "--out", str(tmp_path), "--fcd", "--set", "outputs.plot=false")
    assert proc.returncode == 0, proc.stderr
    (run_dir,) = list(tmp_path.iterdir())
    steps = ET.parse(run_dir / "fcd.xml").getroot().findall("timestep")
    assert len(steps) >= 50
    assert {v.get("id") for v in steps[10].findall("vehicle")} == {"ego", "human"}
    # The replay config names the net and the step and is a valid SUMO configuration.
    child = ("import libsumo, sys; libsumo.start(['sumo', '-c', sys.argv[1]]); "
             "print(libsumo.simulation.getDeltaT(), *libsumo.edge.getIDList()); libsumo.close()")
    import sys as _sys
    out = subprocess.run([_sys.executable, "-c", child, str(run_dir / "replay.sumocfg")], capture_output=True, text=True, timeout=60)
    assert out.stdout.split() == ["0.1", "highway"], out.stderr
