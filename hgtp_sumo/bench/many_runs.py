"""The driver's memory over a batch of many very short runs (``hgtp-sumo bench batch``).

A sweep of ``n`` runs of the smoke scenario, 0.5 s each (the human's start perturbed by seed, so
that every run is its own), runs with 2 local workers in a fresh process
(``python -m hgtp_sumo.bench.many_runs N OUT``), which samples its own resident memory while the
batch runs and prints one JSON object: the peak (``VmHWM``), the memory once a tenth of the
runs had finished and at the end, the runs and the wall time. The memory is the driver's only:
every run is a child process of its own.
"""

from __future__ import annotations

import json
import os
import sys
import threading
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import yaml

from ..shipped import SCENARIOS


@dataclass(frozen=True)
class ManyRuns:
    """The driver's memory over one batch of ``runs`` runs: ``rss_peak_mb`` (the process's peak
    resident memory, imports included), ``rss_tenth_mb`` (once a tenth of the runs had finished), ``rss_end_mb``
    (after the last) [MB]; ``wall_s`` the batch's wall time [s]; ``ok`` the runs that ended ok."""

    runs: int
    ok: int
    rss_peak_mb: float
    rss_tenth_mb: float
    rss_end_mb: float
    wall_s: float

    def growth_mb_per_run(self) -> float:
        """Growth of resident memory per run after the first tenth [MB/run] (0 when it shrank)."""
        return max(self.rss_end_mb - self.rss_tenth_mb, 0.0) / max(0.9 * self.runs, 1.0)


def _rss_mb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


def _peak_rss_mb() -> float:
    """This process's peak resident memory [MB]: ``VmHWM``, the high-water mark of its own memory
    map (``ru_maxrss`` would also hold the parent's memory at the fork that started this process)."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024 / 1e6
    raise RuntimeError("/proc/self/status has no VmHWM")


def measure_in_process(n: int, out: Path) -> ManyRuns:
    from ..config.sweep import load_sweep
    from ..runner.batch import run_batch
    from ..runner.stream import STREAM_FILE

    out.mkdir(parents=True, exist_ok=True)
    scen = yaml.safe_load((SCENARIOS / "smoke.yaml").read_text())
    scen["simulation"]["duration_s"] = 0.5
    scen["road"]["net"] = str((SCENARIOS / scen["road"]["net"]).resolve())
    (out / "smoke_short.yaml").write_text(yaml.safe_dump(scen))
    sweep_file = out / "many.yaml"
    sweep_file.write_text(yaml.safe_dump({
        "name": "many_runs", "scenarios": ["smoke_short.yaml"], "seeds": {"count": n},
        "perturb": {"humans.0.start.s_m": {"uniform": [-3.0, 3.0]}}}))
    stop = threading.Event()
    tenth: list[float] = []

    def sample() -> None:
        stream = out / "batch" / STREAM_FILE
        while not stop.wait(0.25):
            if not tenth and stream.is_file() and sum(1 for _ in open(stream)) >= max(n // 10, 1):
                tenth.append(_rss_mb())

    t = threading.Thread(target=sample, daemon=True)
    t0 = time.perf_counter()
    t.start()
    res = run_batch(load_sweep(sweep_file), out / "batch", workers=2, progress=False)
    wall = time.perf_counter() - t0
    stop.set()
    t.join()
    end = _rss_mb()
    peak = _peak_rss_mb()
    return ManyRuns(runs=len(res.rows), ok=res.counts()["ok"], rss_peak_mb=peak,
                    rss_tenth_mb=tenth[0] if tenth else end, rss_end_mb=end, wall_s=wall)


def measure(n: int, out: Path) -> ManyRuns:
    """:func:`measure_in_process` in a fresh interpreter, so that the peak is this batch's alone."""
    import subprocess

    r = subprocess.run([sys.executable, "-m", "hgtp_sumo.bench.many_runs", str(n), str(out)],
                       capture_output=True, text=True, check=False)
    if r.returncode != 0:
        raise RuntimeError(f"many-runs batch failed: {r.stderr.strip()[-500:]}")
    return ManyRuns(**json.loads(r.stdout.strip().splitlines()[-1]))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: python -m hgtp_sumo.bench.many_runs N OUT")
    print(json.dumps(asdict(measure_in_process(int(sys.argv[1]), Path(sys.argv[2])))))
