"""The rows of a batch's ``results.csv`` as the batch tests compare them (shared by its test modules)."""

from __future__ import annotations

import csv
from pathlib import Path


def results_table(out: Path) -> list[dict]:
    """The rows of ``out/results.csv`` without their wall time (which differs run to run)."""
    with open(out / "results.csv") as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        r.pop("wall_s")
    return rows
