"""``hgtp-sumo bench tactical``: replan cost and real-time factor of each AV planner.

One 15 s overtaking episode per planner on the repo net through the real co-simulation loop:
ego at 30 m/s in the left lane 25 m behind a scripted human at a constant 28 m/s in the same
lane. The planner's value tables are cached (built before timing) and its kernels warm (each
planner runs a 1 s episode first). The episode is repeated 3 times and the figures come from the
repeat with the lowest p95 (the least disturbed one on a shared machine, as ``timeit`` takes the
best). Figures per planner ``P``:

- ``P_replan_p50_ms``, ``P_replan_p95_ms``, ``P_replan_max_ms``: wall time of the ego's replans
  (the planner's own ``ReplanInfo.wall_ms``: multi-start IBR solves + result assembly);
- ``P_realtime_factor``: 15 s of simulated time / wall time of ``run_episode`` (SUMO start,
  all steps, close; policy construction and table loading excluded);
- ``P_fallbacks``: replans that ended in the safe fallback (0 expected).

Targets (2 cores): hierarchical p95 <= 10 ms (stretch 1 ms), tactical_long p95 <= 100 ms, a
hierarchical episode >= 10x faster than real time.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from . import Figure

_NET = Path(__file__).resolve().parents[2] / "sumo_nets" / "highway2.net.xml"
PLANNERS = ("tactical", "tactical_long", "hierarchical_3d", "hierarchical_4d")


def scenario_data(planner: str, duration_s: float = 15.0) -> dict:
    """The benchmark's overtaking scenario (plain YAML-like data) for ``planner``."""
    return {
        "name": f"bench-tactical-{planner}",
        "simulation": {"duration_s": duration_s, "seed": 0},
        "road": {"net": str(_NET)},
        "ego": {"id": "ego", "start": {"s_m": 100.0, "lane": 1, "speed_mps": 30.0}, "driver": {"type": planner}},
        "humans": [{"id": "human", "start": {"s_m": 125.0, "lane": 1, "speed_mps": 28.0},
                    "driver": {"type": "scripted", "speed_mps": 28.0}}],
        "success": {"kind": "ahead_in_lane", "other": "human"},
    }


def _episode(planner: str, duration_s: float):
    from ..config.scenario import parse_scenario
    from ..policies import build_all
    from ..sim.loop import run_episode

    scenario = parse_scenario(scenario_data(planner, duration_s), _NET.parent / "bench.yaml")
    policies = build_all(scenario)  # loads (or once builds) the value tables
    t0 = time.perf_counter()
    log = run_episode(scenario, policies)
    wall = time.perf_counter() - t0
    if log.status != "ok":
        raise RuntimeError(f"benchmark episode of {planner} failed: {log.reason}")
    return log, wall


def run(args) -> list[Figure]:
    """Measure and return the figures (see the module docstring)."""
    repeats = int(getattr(args, "repeats", None) or 3)
    figures: list[Figure] = []
    for planner in PLANNERS:
        _episode(planner, 1.0)  # warm-up: table cache, numba cache, imports
        runs = []
        for _ in range(repeats):
            log, wall = _episode(planner, 15.0)
            ms = log.replan_ms[:, 0]
            ms = ms[np.isfinite(ms)]
            runs.append((float(np.percentile(ms, 95)), ms, log, wall))
        _, ms, log, wall = min(runs, key=lambda r: r[0])  # the least disturbed repeat
        figures += [
            Figure(f"{planner}_replan_p50_ms", float(np.percentile(ms, 50)), "ms"),
            Figure(f"{planner}_replan_p95_ms", float(np.percentile(ms, 95)), "ms"),
            Figure(f"{planner}_replan_max_ms", float(ms.max()), "ms"),
            Figure(f"{planner}_realtime_factor", float((log.time_s[-1] - log.time_s[0]) / wall), "x"),
            Figure(f"{planner}_fallbacks", float(log.fallback[:, 0].sum()), "replans"),
        ]
    return figures
