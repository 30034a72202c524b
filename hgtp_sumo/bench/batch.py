"""``hgtp-sumo bench batch``: batch throughput with 1 and 2 workers on a fixed small sweep.

The sweep is ``scenarios/sweeps/bench.yaml`` (8 runs of the 15 s hierarchical overtaking). Value tables and numba
caches are warmed before timing, so the figures are steady-state throughput of process-per-run
execution: runs per minute with 1 and 2 workers and their ratio (target >= 1.6 on 2 cores).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from . import Figure
from ..shipped import SCENARIOS

SWEEP = SCENARIOS / "sweeps" / "bench.yaml"


def run(args) -> list[Figure]:
    from ..runner.batch import run_batch, warm_up
    from ..config.sweep import load_sweep

    sweep = load_sweep(SWEEP)
    n = len(sweep.runs)
    with tempfile.TemporaryDirectory() as tmp:
        warm_up(sweep, Path(tmp) / "warm")
        rates = {}
        for workers in (1, 2):
            res = run_batch(sweep, Path(tmp) / f"w{workers}", workers=workers, progress=False, warm=False)
            if res.counts()["ok"] != n:
                raise RuntimeError(f"bench sweep had non-ok runs: {res.counts()}")
            rates[workers] = n / res.wall_s * 60.0
    return [
        Figure("runs_per_min_1w", rates[1], "runs/min"),
        Figure("runs_per_min_2w", rates[2], "runs/min"),
        Figure("scaling_2w", rates[2] / rates[1], "x"),
        Figure("bench_runs", float(n), "runs"),
    ]
