"""``hgtp-sumo bench batch``: batch throughput with 1 and 2 workers, locally and on Ray, and the
driver's memory over a batch of many short runs.

The throughput sweep is ``scenarios/sweeps/bench.yaml`` (8 runs of the 15 s hierarchical
overtaking). Value tables and numba caches are warmed before timing, so the figures are
steady-state throughput of process-per-run execution: runs per minute with 1 and 2 workers and
their ratio (target >= 1.6 on 2 cores), locally and on a local Ray started for the batch with 1
and 2 CPUs (``ray_scaling_2_workers``, target >= 1.9). The many-runs figure
(:mod:`.many_runs`) runs ``--runs`` (default 1000) runs of the smoke scenario, 0.5 s each, and
reports the driver's peak resident memory (target <= 300 MB for 1,000 runs) and its growth
while the runs run (after the first tenth had finished, per 1,000 runs). The peak also holds the
imports and the expanded sweep, loaded before the first run (about 0.04 MB per run of the smoke
scenario).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from . import Figure
from ..shipped import SCENARIOS

SWEEP = SCENARIOS / "sweeps" / "bench.yaml"
MANY_RUNS = 1000


def run(args) -> list[Figure]:
    from ..runner.batch import run_batch, warm_up
    from ..config.sweep import load_sweep
    from .many_runs import measure

    sweep = load_sweep(SWEEP)
    n = len(sweep.runs)
    figures: list[Figure] = []
    with tempfile.TemporaryDirectory() as tmp:
        warm_up(sweep, Path(tmp) / "warm")
        rates: dict[tuple[str, int], float] = {}
        for backend in ("local", "ray"):
            for workers in (1, 2):
                res = run_batch(sweep, Path(tmp) / f"{backend}{workers}", workers=workers, backend=backend,
                                progress=False, warm=False)
                if res.counts()["ok"] != n:
                    raise RuntimeError(f"bench sweep had non-ok runs on {backend}: {res.counts()}")
                rates[backend, workers] = n / res.wall_s * 60.0
        many = measure(int(getattr(args, "runs", None) or MANY_RUNS), Path(tmp) / "many")
    figures += [
        Figure("runs_per_min_1w", rates["local", 1], "runs/min"),
        Figure("runs_per_min_2w", rates["local", 2], "runs/min"),
        Figure("scaling_2w", rates["local", 2] / rates["local", 1], "x"),
        Figure("ray_runs_per_min_1w", rates["ray", 1], "runs/min"),
        Figure("ray_runs_per_min_2w", rates["ray", 2], "runs/min"),
        Figure("ray_scaling_2_workers", rates["ray", 2] / rates["ray", 1], "x"),
        Figure("bench_runs", float(n), "runs"),
        Figure("many_runs", float(many.runs), "runs"),
        Figure("many_runs_ok", float(many.ok), "runs"),
        Figure("many_runs_wall_s", many.wall_s, "s"),
        Figure("driver_rss_peak_mb", many.rss_peak_mb, "MB"),
        Figure("driver_rss_growth_mb_per_1000_runs", 1000.0 * many.growth_mb_per_run(), "MB"),
    ]
    return figures
