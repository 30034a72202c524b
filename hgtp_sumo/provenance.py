"""Where a figure comes from: the date, the code's commit and the machine, written beside every
benchmark figure and generated report so that a number in the docs can be traced and re-made."""

from __future__ import annotations

import os
import platform
import subprocess
from datetime import datetime, timezone
from pathlib import Path


def source_commit() -> str:
    """The short commit of the checkout this package runs from (``+dirty`` with uncommitted
    changes), or ``"unknown"`` for an installed package or without git."""
    here = Path(__file__).resolve().parent
    try:
        top = subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=here, capture_output=True, text=True,
                             timeout=5)
        if top.returncode != 0 or not (Path(top.stdout.strip()) / "hgtp_sumo").resolve() == here:
            return "unknown"
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True, text=True,
                                timeout=5).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return (commit + ("+dirty" if dirty else "")) if commit else "unknown"


def provenance() -> dict[str, str | int | float]:
    """``{date (UTC, ISO 8601), commit, python, machine, cpus, load_1min}``."""
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return {"date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"), "commit": source_commit(),
            "python": platform.python_version(), "machine": f"{platform.system()} {platform.machine()}",
            "cpus": os.cpu_count() or 0, "load_1min": round(load, 2)}
