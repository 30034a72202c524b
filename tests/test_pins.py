"""The pins CI installs (.ci/constraints.txt) against pyproject.toml: the checker CI runs first
passes on the repository's files and names the package when a pin is missing or out of range."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHECK = ROOT / ".ci" / "check_pins.py"
PINS = ROOT / ".ci" / "constraints.txt"


def _check(constraints: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(CHECK), str(ROOT / "pyproject.toml"), str(constraints)],
                          capture_output=True, text=True, timeout=60)


def test_the_repository_pins_match_pyproject():
    out = _check(PINS)
    assert out.returncode == 0, out.stdout + out.stderr


def test_sumo_data_is_pinned_to_libsumo():
    pins = dict(line.split("==") for line in PINS.read_text().splitlines() if "==" in line and not line.startswith("#"))
    assert pins["sumo-data"] == pins["libsumo"] == pins["sumolib"] == pins["traci"] == pins["eclipse-sumo"]


def test_a_missing_pin_fails_with_one_line_naming_the_package(tmp_path):
    bad = tmp_path / "constraints.txt"
    bad.write_text("".join(line + "\n" for line in PINS.read_text().splitlines() if not line.startswith("numba==")))
    out = _check(bad)
    assert out.returncode == 1
    assert out.stdout.count("\n") == 1 and "numba" in out.stdout and "no pin" in out.stdout


def test_a_pin_outside_the_declared_range_fails_naming_the_package(tmp_path):
    bad = tmp_path / "constraints.txt"
    bad.write_text(PINS.read_text().replace("libsumo==1.28.0", "libsumo==1.27.0"))
    out = _check(bad)
    assert out.returncode == 1
    assert out.stdout.count("\n") == 1 and "libsumo==1.27.0 is outside" in out.stdout
