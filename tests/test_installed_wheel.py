"""The package as a user installs it: the wheel built from this checkout, installed non-editable
into a fresh virtual environment, its commands run from an empty folder (so nothing can be found
through the checkout). The dependencies come from the test environment (a path entry), so the
test needs no download beyond the build backend."""

from __future__ import annotations

import json
import os
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> dict:
    """``{"bin": venv bin folder, "env": environment, "cwd": an empty folder}``."""
    tmp = tmp_path_factory.mktemp("wheel")
    # pip sees no package of a PYTHONPATH entry: a checkout there (this one, say) is not installed
    clean = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(tmp / "dist"),
                            str(ROOT)], capture_output=True, text=True, timeout=300, env=clean)
    assert build.returncode == 0, build.stdout + build.stderr
    (wheel,) = (tmp / "dist").glob("hgtp_sumo-*.whl")
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    purelib = Path(subprocess.run([str(venv / "bin" / "python"), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                                  capture_output=True, text=True, check=True).stdout.strip())
    # the test environment's packages after the venv's own (a plain path entry: its .pth files,
    # such as an editable install of this checkout, are not run)
    deps = [sysconfig.get_path("purelib"), sysconfig.get_path("platlib"), *site.getsitepackages()]
    (purelib / "test_env_deps.pth").write_text("\n".join(dict.fromkeys(deps)) + "\n")
    inst = subprocess.run([sys.executable, "-m", "pip", "--python", str(venv / "bin" / "python"), "install",
                           "--no-deps", "--no-index", "--quiet", str(wheel)], capture_output=True, text=True, timeout=300,
                          env=clean)
    assert inst.returncode == 0, inst.stdout + inst.stderr
    env = dict(clean)
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    cwd = tmp / "empty"
    cwd.mkdir()
    return {"bin": venv / "bin", "env": env, "cwd": cwd}


def _run(installed: dict, *args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([str(installed["bin"] / "hgtp-sumo"), *args], cwd=installed["cwd"], env=installed["env"],
                          capture_output=True, text=True, timeout=timeout)


def test_the_installed_package_is_not_the_checkout(installed):
    out = subprocess.run([str(installed["bin"] / "python"), "-c", "import hgtp_sumo, hgtp_sumo.shipped as s; "
                          "print(hgtp_sumo.__file__); print(s.SCENARIOS.resolve())"],
                         cwd=installed["cwd"], env=installed["env"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    pkg, scenarios = out.stdout.split()
    assert not Path(pkg).resolve().is_relative_to(ROOT) and not Path(scenarios).is_relative_to(ROOT)
    assert not Path(scenarios).is_symlink() and (Path(scenarios) / "overtaking.yaml").is_file()


def test_scenarios_lists_the_shipped_files(installed):
    out = _run(installed, "scenarios")
    assert out.returncode == 0, out.stderr
    assert "overtaking" in out.stdout and "sweeps/robustness" in out.stdout


def test_run_a_shipped_scenario_by_name(installed):
    out = _run(installed, "run", "overtaking", "--set", "simulation.duration_s=1.0", "--out", "runs")
    assert out.returncode == 0, out.stdout + out.stderr
    (run_dir,) = (installed["cwd"] / "runs").glob("overtaking-*")
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert metrics["status"] == "ok" and metrics["n_steps"] == 11  # t = 0 s and ten 0.1 s steps


def test_validate_and_dry_run_a_shipped_sweep(installed):
    out = _run(installed, "validate", "sweeps/robustness")
    assert out.returncode == 0, out.stderr
    out = _run(installed, "batch", "sweeps/bench", "--dry-run")
    assert out.returncode == 0 and "8 runs" in out.stdout, out.stderr


def test_bench_sim_finds_its_nets(installed):
    out = _run(installed, "bench", "sim", "--repeats", "1", "--json", "bench.json")
    assert out.returncode == 0, out.stdout + out.stderr
    figures = json.loads((installed["cwd"] / "bench.json").read_text())
    assert figures and all(isinstance(v, dict) or isinstance(v, (int, float)) for v in figures.values())
    assert "sim_step_overhead_us:" in out.stdout


def test_reproduce_a_case_of_the_paper(installed):
    out = _run(installed, "reproduce", "--cases", "matrix/overtaking/hierarchical_3d/optimizer", "--workers", "1",
               "--out", "rep")
    assert out.returncode == 0, out.stdout + out.stderr
    report = (installed["cwd"] / "rep" / "report.md").read_text()
    assert "overtaking" in report and "hierarchical_3d" in report
