"""``hgtp-sumo bench metrics``: measuring and drawing a long takeover in dense traffic.

The episode is the synthetic motorway of :mod:`hgtp_sumo.bench.motorway` at its defaults: 400 s
at 0.1 s steps on five lanes, ~500 cars running in the band around the ego, ~900 seen within
150 m of it (lane changes, ramps, cars entering and leaving the range), as a takeover logs it
(every car seen a listed vehicle: :func:`~hgtp_sumo.bench.motorway.listed_log`) and as a
``traffic:`` scenario logs it (the ego listed, the rest a TrafficLog:
:func:`~hgtp_sumo.bench.motorway.traffic_log`). Built first (not timed), after a warm-up on a short
episode (numba kernels loaded, matplotlib's fonts):

- ``metrics_s``: :func:`hgtp_sumo.metrics.episode.compute` on the takeover's log, the call a
  run makes once (target <= 1.5 s);
- ``plots_s``: the run's pictures from its log and metrics, as a run on a route road writes them
  (:func:`~hgtp_sumo.metrics.plots.plot_run`: ``trajectory.png``, and
  :func:`~hgtp_sumo.metrics.plots.plot_xy`: ``trajectory_xy.png``; target <= 2 s);
- ``traffic_metrics_s`` / ``traffic_plots_s``: the same for the scenario's log (with the traffic
  metrics and ``traffic.png``);
- the sizes: ``cars_seen``, ``steps``, ``samples`` (present (vehicle, step) pairs of the takeover's
  log), ``cars_running_mean``, ``cars_in_range_mean``; ``trajectory_png_width_px`` /
  ``_height_px`` and ``xy_png_width_px`` / ``_height_px``: the takeover's pictures' sizes.

On a machine shared with other work the wall figures grow with the load; the ``_cpu_s`` figures
(this process's CPU time) do not, and are printed beside them.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from . import Figure


def _timed(fn, *args):
    """``fn(*args)``, its wall and CPU time [s]."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn(*args)
    return out, time.perf_counter() - t0, time.process_time() - c0


def _pictures(log, metrics, road, out: Path) -> list[Path]:
    from ..metrics.plots import plot_run, plot_xy

    return plot_run(log, out, metrics=metrics) + [plot_xy(log, road, out / "trajectory_xy.png", metrics=metrics)]


def run(args) -> list[Figure]:
    """Measure and return the figures (see the module docstring)."""
    from PIL import Image

    from ..config.scenario import SuccessConfig
    from ..metrics.episode import compute
    from .motorway import MotorwaySpec, listed_log, simulate, traffic_log

    success = SuccessConfig(kind="no_collision")
    with tempfile.TemporaryDirectory(prefix="hgtp_bench_metrics_") as tmp:
        out = Path(tmp)
        warm = simulate(MotorwaySpec(duration_s=5.0, band_m=300.0))
        for log in (listed_log(warm), traffic_log(warm)):
            _pictures(log, compute(log, success), warm.road, out / "warm")
        motion = simulate(MotorwaySpec())
        figures: list[Figure] = []
        for prefix, log in (("", listed_log(motion)), ("traffic_", traffic_log(motion))):
            m, wall, cpu = _timed(compute, log, success)
            paths, p_wall, p_cpu = _timed(_pictures, log, m, motion.road, out / (prefix or "takeover"))
            figures += [Figure(f"{prefix}metrics_s", wall, "s"), Figure(f"{prefix}metrics_cpu_s", cpu, "s"),
                        Figure(f"{prefix}plots_s", p_wall, "s"), Figure(f"{prefix}plots_cpu_s", p_cpu, "s")]
            if not prefix:
                sizes = {p.name: Image.open(p).size for p in paths}
                n_samples = int(np.count_nonzero(log.present))
    in_range = np.bincount(motion.step, minlength=motion.time_s.size)
    (w, h), (wx, hx) = sizes["trajectory.png"], sizes["trajectory_xy.png"]
    return figures + [
        Figure("cars_seen", motion.cars_seen, "cars"),
        Figure("steps", int(motion.time_s.size), "steps"),
        Figure("samples", n_samples, "samples"),
        Figure("cars_running_mean", float(np.mean(motion.running)), "cars"),
        Figure("cars_in_range_mean", float(np.mean(in_range)), "cars"),
        Figure("trajectory_png_width_px", w, "px"), Figure("trajectory_png_height_px", h, "px"),
        Figure("xy_png_width_px", wx, "px"), Figure("xy_png_height_px", hx, "px"),
    ]
