"""``hgtp-sumo bench attach``: the hierarchical 3D ego taken over in a user's configuration with
about 100 background vehicles (the ``attach`` tests' S-bend configuration,
:mod:`hgtp_sumo.bench.traffic_cfg`, at 3000 veh/h of 15 m/s cars: ~110 on the 2 km road),
headless, libsumo.

The ego (route ``s0`` + the three arcs ``c1a``..``c3d``, 985 m; SUMO picks its free lane) departs at 130 s, when the flow
has filled the road (a faster flow saturates it: SUMO then finds no gap to insert the ego); the
controlled phase is timed from the takeover to the handback 20 m before its route's end, with
exactly the calls ``attach`` makes per step (``Controller.step`` + ``simulationStep``).

- ``attach_realtime_factor``: simulated seconds per wall second of the controlled phase after the
  takeover step (target >= 5).
- ``attach_takeover_s``: the takeover step (the ego's road frame built from its route, the
  planner reset, its kernels loaded -- compiled when the numba cache is cold).
- ``attach_step_ms`` / ``attach_step_p95_ms``: wall time per controlled step, mean and p95.
- ``attach_background_vehicles``: vehicles in the simulation during the controlled phase, mean.
- ``attach_observed_vehicles``: cars the controller observed near the ego per step, mean.
- ``attach_ego_replan_p95_ms``: the planner's own replan time, p95.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from . import Figure


def run(args) -> list[Figure]:
    """Measure and return the figures (see the module docstring)."""
    from ..takeover.attach import plan_attach, sumo_options
    from ..config.controller import load_controller
    from ..takeover.controller import Controller
    from ..sim.backend import Backend
    from .traffic_cfg import write_traffic_sumocfg

    with tempfile.TemporaryDirectory(prefix="hgtp_bench_attach_") as tmp:
        cfg = write_traffic_sumocfg(Path(tmp) / "user", vehs_per_hour=3000.0, ego_depart_s=130.0, end_s=400.0,
                                    ego_route="s0 c1a c1b c1c c1d c2a c2b c2c c2d c2e c2f c2g c2h c3a c3b c3c c3d", ego_depart='departLane="free" departSpeed="avg"',
                                    bg_max_speed_mps=15.0)
        plan = plan_attach(cfg, load_controller(None, ["outputs.plot=false"]), ego_id="ego")
        ctl = Controller(plan.controller, ego_id="ego", net=plan.sumocfg.net)
        sumo = Backend()
        sumo.start(sumo_options(plan, Path(tmp) / "run", "ego"), 0.1)
        api = sumo.api
        steps, counts, observed, replans = [], [], [], []
        takeover_s = None
        try:
            while True:
                t0 = time.perf_counter()
                out = ctl.step(api)
                if out.done or api.simulation.getTime() >= plan.sumocfg.end_s:
                    break
                api.simulationStep()
                if out.active and takeover_s is None:  # the takeover: road, planner reset, kernels loaded
                    takeover_s = time.perf_counter() - t0
                elif out.active:
                    steps.append(time.perf_counter() - t0)
                    counts.append(api.vehicle.getIDCount())
                    observed.append(len(out.states) - 1)
                    if out.replan is not None:
                        replans.append(out.replan.wall_ms)
        finally:
            sumo.close()
    if len(steps) < 100:
        raise RuntimeError(f"the ego was controlled for only {len(steps)} steps")
    st = np.asarray(steps)
    return [
        Figure("attach_realtime_factor", 0.1 * len(st) / float(st.sum()), "x"),
        Figure("attach_takeover_s", float(takeover_s), "s"),
        Figure("attach_step_ms", 1e3 * float(st.mean()), "ms"),
        Figure("attach_step_p95_ms", 1e3 * float(np.percentile(st, 95)), "ms"),
        Figure("attach_controlled_steps", len(st), "steps"),
        Figure("attach_background_vehicles", float(np.mean(counts)) - 1.0, "vehicles"),
        Figure("attach_observed_vehicles", float(np.mean(observed)), "vehicles"),
        Figure("attach_ego_replan_p95_ms", float(np.percentile(replans, 95)), "ms"),
    ]
