"""``hgtp-sumo bench attach_osm``: the controller's own cost per step and the whole ``attach``
against SUMO alone, on an OSM motorway net with several hundred cars running.

The configuration is SUMO's own ``tools/game/A10KW.sumocfg`` from the eclipse-sumo wheel (an
OSM extract of the A10 around Berlin with its own demand), copied with ``step-length`` 0.1 s and
``end`` at :data:`END_S` (the net holds about 400 cars from 240 s on and about 540 at 420 s).
The ego is ``veh306`` (departs at 306 s on a 2.9 km route of motorway edges that the road
loader accepts), driven by :data:`DRIVER`: the tactical planner with the safety envelope (lane gains for
four lanes, :data:`OVERRIDES`). The
hierarchical drivers' value tables are built for 3.7 m lanes and refuse this net's 3.2 m lanes,
so the hierarchical ego does not start here yet.

- ``osm_running_vehicles``: vehicles in the simulation during the controlled phase, mean.
- ``own_us_per_step`` (``_p95``): per controlled step, the wall time of ``Controller.step``
  minus the time inside the SUMO calls it makes (each timed by the wrapper around the
  backend's API, :mod:`hgtp_sumo.sim.call_timer`); SUMO's own step is not in it. p50 (target
  <= 1.0 ms, with the hierarchical ego).
- ``sumo_calls_us_per_step``: the SUMO calls of ``Controller.step``, p50 per step.
- ``sumo_alone_wall_s``: SUMO alone on the same configuration and options (libsumo, start, every
  step to the end, close).
- ``attach_wall_s``: the whole ``attach`` of the ego (``takeover.attach.attach_run``: the run,
  its metrics, the run folder; plots off), and ``attach_wall_ratio_vs_sumo`` their ratio
  (target <= 4).
"""

from __future__ import annotations

import re
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from . import Figure

#: The simulated end [s] of the copied configuration.
END_S = 420.0
EGO = "veh306"
DRIVER = "tactical"
#: The tactical planner's lane gains for the route's four lanes at its widest (right first; the
#: defaults are for two lanes).
OVERRIDES = ("driver.tactical.leader.lane_gains=[1.0, 4.0, 4.0, 4.0]",
             "driver.tactical.follower.lane_gains=[1.0, 4.0, 4.0, 4.0]")


def _config(folder: Path) -> Path:
    """A copy of the wheel's A10KW configuration in ``folder`` with 0.1 s steps ending at :data:`END_S`."""
    import sumo as wheel  # the eclipse-sumo wheel

    game = Path(wheel.SUMO_HOME) / "tools" / "game"
    shutil.copytree(game / "A10KW", folder / "A10KW")
    shutil.copy(game / "input_additional.add.xml", folder / "input_additional.add.xml")
    text = (game / "A10KW.sumocfg").read_text(encoding="utf-8")
    text = re.sub(r'<step-length value="[^"]*"/>', '<step-length value="0.1"/>', text)
    text = re.sub(r'<end value="[^"]*"/>', f'<end value="{END_S:g}"/>', text)
    text = re.sub(r'<verbose value="[^"]*"/>', '<verbose value="false"/>', text)
    text = re.sub(r'<duration-log.statistics value="[^"]*"/>', "", text)
    path = folder / "A10KW.sumocfg"
    path.write_text(text, encoding="utf-8")
    return path


def run(args) -> list[Figure]:
    """Measure and return the figures (see the module docstring)."""
    from ..config.controller import load_controller
    from ..sim.backend import Backend, BackendSpec
    from ..sim.call_timer import CallTimer
    from ..takeover.attach import attach_run, plan_attach, sumo_options
    from ..takeover.controller import Controller

    with tempfile.TemporaryDirectory(prefix="hgtp_bench_osm_") as tmp:
        cfg = _config(Path(tmp))
        plan = plan_attach(cfg, load_controller(None, ["outputs.plot=false", *OVERRIDES], driver=DRIVER), ego_id=EGO)

        # SUMO alone, the same configuration and options
        sumo = Backend()
        t0 = time.perf_counter()
        sumo.start(sumo_options(plan, Path(tmp) / "alone", EGO), 0.1)
        try:
            api = sumo.api
            while api.simulation.getTime() < plan.sumocfg.end_s - 1e-9:
                api.simulationStep()
        finally:
            sumo.close()
        alone_s = time.perf_counter() - t0

        # the controlled steps, SUMO's calls timed
        timer = CallTimer()
        ctl = Controller(plan.controller, ego_id=EGO, net=plan.sumocfg.net)
        sumo = Backend(BackendSpec("libsumo", timer=timer))
        sumo.start(sumo_options(plan, Path(tmp) / "timed", EGO), 0.1)
        own, inside, running = [], [], []
        taken = False
        try:
            api = sumo.api
            while True:
                timer.reset()
                t0 = time.perf_counter()
                out = ctl.step(api)
                wall = time.perf_counter() - t0
                if out.done or api.simulation.getTime() >= plan.sumocfg.end_s - 1e-9:
                    break
                if out.active and taken:  # the takeover step (road, planner reset) is not a step's cost
                    own.append(wall - timer.total_s)
                    inside.append(timer.total_s)
                    running.append(api.vehicle.getIDCount())
                taken = taken or out.active
                api.simulationStep()
        finally:
            sumo.close()
        if len(own) < 100:
            raise RuntimeError(f"the ego was controlled for only {len(own)} steps")

        t0 = time.perf_counter()
        res = attach_run(plan, Path(tmp) / "attach")
        attach_s = time.perf_counter() - t0
        if res.status != "ok":
            raise RuntimeError(f"attach did not run to its end: {res.status} {res.reason}")
    own_a, in_a = np.asarray(own), np.asarray(inside)
    return [
        Figure("osm_running_vehicles", float(np.mean(running)), "vehicles"),
        Figure("osm_controlled_steps", len(own), "steps"),
        Figure("own_us_per_step", 1e6 * float(np.percentile(own_a, 50)), "us"),
        Figure("own_us_per_step_p95", 1e6 * float(np.percentile(own_a, 95)), "us"),
        Figure("sumo_calls_us_per_step", 1e6 * float(np.percentile(in_a, 50)), "us"),
        Figure("sumo_alone_wall_s", alone_s, "s"),
        Figure("attach_wall_s", attach_s, "s"),
        Figure("attach_wall_ratio_vs_sumo", attach_s / alone_s, "x"),
    ]
