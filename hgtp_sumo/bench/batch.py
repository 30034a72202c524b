"""``hgtp-sumo bench batch``: batch throughput with 1 and 2 workers, locally and on Ray, and the
driver's memory over a batch of many short runs.

The throughput sweep is ``scenarios/sweeps/bench.yaml`` (8 runs of the 15 s hierarchical
overtaking). Value tables and numba caches are warmed before timing, so the figures are
steady-state throughput of process-per-run execution: runs per minute with 1 and 2 workers and
their ratio (target >= 1.6 on 2 cores), locally and on Ray (``ray_scaling_2_workers``, target
>= 1.9). The Ray figures are the batch's throughput on a running Ray, as on a cluster joined with
``--ray-address``: a local instance of 1 or 2 CPUs is started, and its worker processes are up,
before the batch is timed. Starting that instance (``ray.init`` of the 2-CPU instance until both
workers have answered a no-op task) and stopping it are reported on their own (``ray_start_s``,
``ray_stop_s``): a batch run with ``--backend ray`` and no address pays both once, whatever its
size. Each worker process is kept for the whole batch (its imports are paid once per worker, within
the timed batch), while every run still starts a child process of its own, as locally. The
many-runs figure
(:mod:`.many_runs`) runs ``--runs`` (default 1000) runs of the smoke scenario, 0.5 s each, and
reports the driver's peak resident memory (target <= 300 MB for 1,000 runs) and its growth
while the runs run (after the first tenth had finished, per 1,000 runs). The peak also holds the
imports and the expanded sweep, loaded before the first run (about 0.04 MB per run of the smoke
scenario).
"""

from __future__ import annotations

import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from . import Figure
from ..shipped import SCENARIOS

SWEEP = SCENARIOS / "sweeps" / "bench.yaml"
MANY_RUNS = 1000


@dataclass(frozen=True)
class RayRate:
    """One timed Ray batch: ``runs_per_min`` of the batch on the running instance, the instance's
    ``start_s`` (``ray.init`` until every worker answered) and ``stop_s`` (``ray.shutdown``) [s]."""

    runs_per_min: float
    start_s: float
    stop_s: float


def _workers_up(ray, workers: int) -> None:
    """Return once ``workers`` distinct worker processes of ``ray`` have each run a task: one task
    per CPU, each holding its CPU until all have started, so no two share a worker."""

    @ray.remote(num_cpus=1)
    def hold(t_until: float) -> int:
        time.sleep(max(t_until - time.time(), 0.0))
        return os.getpid()

    while True:
        pids = ray.get([hold.remote(time.time() + 0.2) for _ in range(workers)])
        if len(set(pids)) == workers:
            return


def _ray_rate(sweep, out_dir: Path, workers: int) -> RayRate:
    """``sweep`` run as one batch on a local Ray instance of ``workers`` CPUs started beforehand."""
    from ..runner.batch import run_batch
    from ..runner.ray_backend import ray_instance

    t0 = time.perf_counter()
    with ray_instance(workers, None) as ray:
        _workers_up(ray, workers)
        start_s = time.perf_counter() - t0
        res = run_batch(sweep, out_dir, workers=workers, backend="ray", progress=False, warm=False)
        if res.counts()["ok"] != len(sweep.runs):
            raise RuntimeError(f"bench sweep had non-ok runs on ray: {res.counts()}")
        t1 = time.perf_counter()
    return RayRate(len(sweep.runs) / res.wall_s * 60.0, start_s, time.perf_counter() - t1)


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
        for workers in (1, 2):
            res = run_batch(sweep, Path(tmp) / f"local{workers}", workers=workers, backend="local",
                            progress=False, warm=False)
            if res.counts()["ok"] != n:
                raise RuntimeError(f"bench sweep had non-ok runs on local: {res.counts()}")
            rates["local", workers] = n / res.wall_s * 60.0
        ray_runs = {workers: _ray_rate(sweep, Path(tmp) / f"ray{workers}", workers) for workers in (1, 2)}
        rates.update({("ray", w): r.runs_per_min for w, r in ray_runs.items()})
        many = measure(int(getattr(args, "runs", None) or MANY_RUNS), Path(tmp) / "many")
    figures += [
        Figure("runs_per_min_1w", rates["local", 1], "runs/min"),
        Figure("runs_per_min_2w", rates["local", 2], "runs/min"),
        Figure("scaling_2w", rates["local", 2] / rates["local", 1], "x"),
        Figure("ray_runs_per_min_1w", rates["ray", 1], "runs/min"),
        Figure("ray_runs_per_min_2w", rates["ray", 2], "runs/min"),
        Figure("ray_scaling_2_workers", rates["ray", 2] / rates["ray", 1], "x"),
        Figure("ray_start_s", ray_runs[2].start_s, "s"),
        Figure("ray_stop_s", ray_runs[2].stop_s, "s"),
        Figure("bench_runs", float(n), "runs"),
        Figure("many_runs", float(many.runs), "runs"),
        Figure("many_runs_ok", float(many.ok), "runs"),
        Figure("many_runs_wall_s", many.wall_s, "s"),
        Figure("driver_rss_peak_mb", many.rss_peak_mb, "MB"),
        Figure("driver_rss_growth_mb_per_1000_runs", 1000.0 * many.growth_mb_per_run(), "MB"),
    ]
    return figures
