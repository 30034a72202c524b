"""``hgtp-sumo bench traffic``: the planner and the simulation in dense traffic.

One episode of ``scenarios/traffic/dense_highway.yaml`` (1500 veh/h/lane, 20 % trucks, the ego
covers 2 km) with the ``hierarchical_3d`` ego, after one short warm-up episode (imports, numba
cache, value table):

- ``replan_p95_ms``: the ego's decision wall time (planner + safety envelope), p95 over the steps
  with at least 8 background cars within the observation radius (``replan_p95_all_ms``: over all
  steps; ``cars_in_range_mean``: how many cars the ego observed per step). Target <= 3 ms.
- ``observe_us_per_step``: wall time of the ego's observation of the traffic per step (context
  subscription read, road-frame conversion and filter, bookkeeping; ``sim/traffic.py``), in an
  episode with ``traffic.warmup_s`` long enough and flows dense enough that the net holds many
  vehicles (``net_vehicles_mean``, reported beside it; the observation cost does not grow with it).
  Target <= 200 us with >= 150 vehicles in the net.
- ``realtime_factor``: simulated episode time / wall time of the whole episode (SUMO start, the
  warm-up of the traffic, insertion, every step, close; not the file writing). Target >= 10.

On a machine shared with other work the wall figures grow with the load; the ``_cpu_`` figures
(this thread's / this process's CPU time, ``time.thread_time`` / ``time.process_time``) do not,
and are printed beside them.
"""

from __future__ import annotations

import time

import numpy as np

from . import Figure
from ..shipped import SCENARIOS

_SCENARIO = SCENARIOS / "traffic" / "dense_highway.yaml"
#: A denser variant for the observation figure: slower cars fill the 3 km road with more vehicles.
_DENSE_NET = ["traffic.flows.0.vehs_per_hour=2400.0", "traffic.arrival=regular", "traffic.warmup_s=240.0",
              "traffic.car.desired_speed_mps=20.0", "traffic.truck.desired_speed_mps=16.0", "traffic.truck_share=0.3",
              "simulation.duration_s=30.0", "ego.start.speed_mps=15.0", "ego.driver.type=sumo",
              "ego.driver.desired_speed_mps=20.0"]


def _episode(overrides: list[str]):
    from ..config import load_scenario
    from ..policies import build_all
    from ..sim.loop import run_episode

    sc = load_scenario(_SCENARIO, overrides)
    policies = build_all(sc)
    t0, c0 = time.perf_counter(), time.process_time()
    log = run_episode(sc, policies)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    if log.status != "ok":
        raise RuntimeError(f"benchmark episode failed: {log.reason}")
    return log, wall, cpu


def run(args) -> list[Figure]:
    """Measure and return the figures (see the module docstring)."""
    _episode(["simulation.duration_s=1.0", "traffic.warmup_s=10.0"])  # warm-up: imports, caches, table
    log, wall, cpu = _episode([])
    tr = log.traffic
    n_rows = log.time_s.shape[0]
    in_range = np.bincount(tr.step, minlength=n_rows)[:n_rows]
    replan = np.asarray(log.replan_ms, dtype=float)[:, 0]
    busy = np.isfinite(replan) & (in_range >= 8)
    allr = replan[np.isfinite(replan)]
    sim_s = float(log.time_s[-1])
    dense, _, _ = _episode(_DENSE_NET)
    dt = dense.traffic
    per = lambda tl, x: x / max(tl.observe_calls, 1) * 1e6  # noqa: E731
    return [
        Figure("replan_p95_ms", float(np.percentile(replan[busy], 95)) if busy.any() else float("nan"), "ms"),
        Figure("replan_p95_all_ms", float(np.percentile(allr, 95)) if allr.size else float("nan"), "ms"),
        Figure("replan_steps_8_cars", int(busy.sum()), "steps"),
        Figure("cars_in_range_mean", float(in_range.mean()), "cars"),
        Figure("observe_us_per_step", per(dt, dt.observe_wall_s), "us"),
        Figure("observe_cpu_us_per_step", per(dt, dt.observe_cpu_s), "us"),
        Figure("observe_net_vehicles_mean", float(np.mean(dt.net_vehicles)), "vehicles"),
        Figure("observe_cars_in_range_mean", float(np.bincount(dt.step).mean()), "cars"),
        Figure("observe_us_per_step_dense_scenario", per(tr, tr.observe_wall_s), "us"),
        Figure("observe_cpu_us_per_step_dense_scenario", per(tr, tr.observe_cpu_s), "us"),
        Figure("dense_scenario_net_vehicles_mean", float(np.mean(tr.net_vehicles)), "vehicles"),
        Figure("realtime_factor", sim_s / wall, "x"),
        Figure("realtime_factor_cpu", sim_s / cpu, "x"),
        Figure("episode_sim_s", sim_s, "s"),
        Figure("episode_wall_s", wall, "s"),
    ]
