"""``hgtp-sumo bench strategic``: compile time and solve speed of the strategic DP.

Figures:

- ``compile_cold_s``: in a fresh Python process with an empty ``NUMBA_CACHE_DIR``, the wall time of
  the first tiny 3D solve plus the first value/gradient query (numba compiles the backup kernel
  and the interpolation). Target <= 15 s.
- ``compile_cold_cpu_s``: the CPU time of the same (less disturbed by other processes on a shared
  machine than the wall time).
- ``compile_warm_s``: the same in a fresh process with the normal (warm) numba cache: loading the
  cached machine code. Target ~ 0.
- ``solve_3d_paper_s``: median warm wall time of the backward pass of the ``paper_3d`` preset
  (101 x 17 x 43 states, 25 x 5 actions, K = 10). Target <= 0.15 s.
- ``solve_4d_paper_s``: the same for ``paper_4d`` (75 x 12 x 12 x 21, 25 x 25). Target <= 3 s
  (stretch 1.5 s).
- ``solve_3d_paper_cpu_s``, ``solve_4d_paper_cpu_s``: the process CPU time (both threads) of the
  same backward passes; on a busy shared machine ``cpu / threads`` is what the wall time would be
  on an idle one, roughly.
- ``evals_per_s_3d``, ``evals_per_s_4d``: states x leader actions x follower actions x K / time.
- ``load_avg_1min``: the machine's load average when the benchmark ended (the machine is shared).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time

from . import Figure

_CHILD = r"""
import time
t0 = time.perf_counter()
import numpy as np
from hgtp_sumo.config.strategic import StrategicConfig
from hgtp_sumo.strategic.solve import solve
cfg = StrategicConfig.preset("paper_3d", x_rel_axis={"n": 5}, d_leader_axis={"n": 3}, v_rel_axis={"n": 3},
                             horizon_steps=1)
t1 = time.perf_counter()
c1 = time.process_time()
table = solve(cfg)
table.value_grad(np.zeros(3))
t2 = time.perf_counter()
c2 = time.process_time()
print(f"{t2 - t1:.6f} {c2 - c1:.6f}")
"""


def _child_compile_s(cache_dir: str | None) -> tuple[float, float]:
    """(wall, cpu) seconds of the first solve + look-up in a fresh process."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    out = subprocess.run([sys.executable, "-c", _CHILD], env=env, capture_output=True, text=True, timeout=600)
    if out.returncode != 0:
        raise RuntimeError(f"compile benchmark child failed: {out.stderr.strip()[-400:]}")
    wall, cpu = out.stdout.strip().splitlines()[-1].split()
    return float(wall), float(cpu)


def _solve_times(preset: str, repeats: int) -> tuple[float, float, float]:
    from ..config.strategic import StrategicConfig
    from ..strategic.solve import solve

    cfg = StrategicConfig.preset(preset)
    solve(cfg)  # warm-up: compile or load the kernels, touch the memory
    walls, cpus, evals = [], [], 0
    for _ in range(repeats):
        diag = solve(cfg).diagnostics
        walls.append(diag.wall_s)
        cpus.append(diag.cpu_s)
        evals = diag.evals
    wall = statistics.median(walls)
    return wall, evals / wall, statistics.median(cpus)


def run(args) -> list[Figure]:
    """Measure and return the figures listed in the module docstring."""
    with tempfile.TemporaryDirectory(prefix="hgtp_numba_cold_") as cold:
        cold_s, cold_cpu_s = _child_compile_s(cold)
    t3, e3, c3 = _solve_times("paper_3d", 7)  # also fills the normal numba cache if it was empty
    t4, e4, c4 = _solve_times("paper_4d", 3)
    warm_s = _child_compile_s(None)[0]
    figs = [
        Figure("compile_cold_s", cold_s, "s"),
        Figure("compile_cold_cpu_s", cold_cpu_s, "s"),
        Figure("compile_warm_s", warm_s, "s"),
        Figure("solve_3d_paper_s", t3, "s"),
        Figure("solve_4d_paper_s", t4, "s"),
        Figure("solve_3d_paper_cpu_s", c3, "s"),
        Figure("solve_4d_paper_cpu_s", c4, "s"),
        Figure("evals_per_s_3d", float(e3), "1/s"),
        Figure("evals_per_s_4d", float(e4), "1/s"),
        Figure("load_avg_1min", os.getloadavg()[0], ""),
    ]
    return figs


if __name__ == "__main__":  # pragma: no cover
    t = time.perf_counter()
    for f in run(None):
        print(f.line())
    print(f"total {time.perf_counter() - t:.1f} s")
