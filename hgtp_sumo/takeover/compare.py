"""``attach --compare``: the same vehicle's trip with SUMO's own driver, beside the takeover's.

The untouched simulation runs in a child process (libsumo holds one simulation per process;
``spawn``, so it inherits no simulation): the user's configuration with attach's safety options and
a tripinfo output, the user's own outputs redirected into ``<run folder>/sumo_driver/``. Nothing
is commanded. From the vehicle's departure to the same handback point as the takeover's (its
route's end less ``end_margin_m``) it and the cars near it are observed exactly as the takeover
observes them (:class:`~hgtp_sumo.sim.ego_link.EgoLink`, without taking it over), and the same
figures are computed from that log (:func:`hgtp_sumo.metrics.trip.judge_trip`): trip time and time
loss from SUMO's tripinfo, min TTC, hard braking caused, lane changes, off-road steps. The two
trips are printed side by side and written to ``compare.json`` in the run folder.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

from ..runner.run_folder import write_text_atomic

#: The figures set side by side (keys of :class:`~hgtp_sumo.metrics.trip.TripMetrics`).
COMPARED = ("trip_time_s", "time_loss_s", "min_ttc_s", "hard_braking_caused", "lane_changes", "sumo_offroad_steps",
            "max_abs_lat_accel_mps2")
SUMO_DIR = "sumo_driver"


def _sumo_driver_trip(plan, run_dir: str, ego_id: str) -> dict[str, Any]:
    """In the child process: run the untouched simulation and judge the ego's trip (module docstring)."""
    from dataclasses import replace

    import numpy as np

    from ..config.scenario import SuccessConfig
    from ..metrics import compute
    from ..metrics.trip import judge_trip
    from ..runner.run import sumo_metrics
    from ..sim.backend import LIBSUMO, Backend
    from ..sim.ego_link import EgoLink
    from ..sim.road_check import SumoRoadCheck
    from .attach import _log, sumo_options
    from .controller import road_for_route

    out_dir = Path(run_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    outputs = plan.controller.outputs.model_copy(update={"tripinfo": True, "statistics": False, "ssm": False,
                                                         "fcd": False})
    own = replace(plan, controller=plan.controller.model_copy(update={"outputs": outputs}))
    sumo = Backend(LIBSUMO)
    end_s = plan.sumocfg.end_s
    margin = plan.controller.end_margin_m
    ids: list[str] = []
    dims: dict[str, tuple[float, float]] = {}
    rows: list[dict[str, tuple[float, float, float, float]]] = []
    link = road = None
    reached = False
    sumo_off: list[bool] = []
    sumo.start(sumo_options(own, out_dir, ego_id), plan.sumocfg.step_s)
    try:
        api = sumo.api
        sim = api.simulation
        while float(sim.getTime()) < end_s - 1e-9 and sim.getMinExpectedNumber() > 0:
            if link is None and ego_id in api.vehicle.getIDList():
                road = road_for_route(plan.sumocfg.net, list(api.vehicle.getRoute(ego_id)))
                link = EgoLink(api, ego_id, road, plan.controller.observe_radius_m)
                check = SumoRoadCheck(api)
            if link is not None and not reached:
                if ego_id not in api.vehicle.getIDList():
                    break
                states = link.observe()
                ego = states[ego_id]
                rows.append({vid: (st.s_m, st.d_m, st.heading_rad, st.speed_mps) for vid, st in states.items()})
                sumo_off.append(check.off_road(ego_id, 0.5 * link.width_m))
                for vid, st in states.items():
                    if vid not in dims:
                        dims[vid] = (st.length_m, st.width_m)
                        ids.append(vid)
                if ego.s_m + 0.5 * ego.length_m >= road.length_m - margin:
                    reached = True
            api.simulationStep()
            if link is not None and ego_id in sim.getArrivedIDList():
                reached = reached or bool(rows)
                break
        while reached and float(sim.getTime()) < end_s - 1e-9 and sim.getMinExpectedNumber() > 0 \
                and ego_id in api.vehicle.getIDList():
            api.simulationStep()  # on to its arrival, for its tripinfo
    finally:
        sumo.close()
    if not rows:
        return {"error": f"'{ego_id}' never departed in the untouched simulation"}
    n = len(rows)
    ego_ctrl = [(math.nan, math.nan, math.nan, False, "", "", ())] * n
    ctl = SimpleNamespace(road=road, ego_id=ego_id)
    log = _log(plan, ctl, ids, dims, rows, ego_ctrl, {}, [], [], "ok", "")
    log = replace(log, safety_enabled=False)
    metrics = compute(log, SuccessConfig(kind="no_collision"))
    summary = sumo_metrics(outputs, out_dir, ego_id, metrics)
    trip = judge_trip(log, metrics, road=road, ego_trip=summary.ego_trip, reached_handback=reached,
                      sumo_offroad=np.array(sumo_off))
    return trip.to_json()


def _child(plan, run_dir: str, ego_id: str, result_path: str) -> None:
    try:
        out = _sumo_driver_trip(plan, run_dir, ego_id)
    except Exception as exc:  # recorded, not raised: the takeover's own results stand
        out = {"error": f"{type(exc).__name__}: {exc}"}
    Path(result_path).write_text(json.dumps(out), encoding="utf-8")


def sumo_driver_trip(plan, run_dir: Path, ego_id: str, *, timeout_s: float | None = None) -> dict[str, Any]:
    """The ego's trip with SUMO's own driver (module docstring), run in a ``spawn`` child; a dict
    of :class:`~hgtp_sumo.metrics.trip.TripMetrics` fields, or ``{"error": why}``."""
    import multiprocessing as mp

    folder = Path(run_dir) / SUMO_DIR
    folder.mkdir(parents=True, exist_ok=True)
    result = folder / "trip.json"
    result.unlink(missing_ok=True)
    proc = mp.get_context("spawn").Process(target=_child, args=(plan, str(folder), ego_id, str(result)))
    proc.start()
    proc.join(timeout_s)
    if proc.is_alive():
        proc.kill()
        proc.join()
        return {"error": f"the untouched simulation did not end within {timeout_s:g} s"}
    if not result.is_file():
        return {"error": f"the untouched simulation's process ended with exit code {proc.exitcode}"}
    return json.loads(result.read_text(encoding="utf-8"))


def compare_table(takeover: dict[str, Any], sumo: dict[str, Any]) -> list[str]:
    """The two trips side by side, one line per figure (``name: takeover | SUMO's driver``)."""
    def fmt(v) -> str:
        if v is None:
            return "n/a"
        return f"{v:.3g}" if isinstance(v, float) else str(v)

    lines = [f"{'':24s}{'takeover':>12s}{'sumo_driver':>14s}",
             f"{'trip':24s}{(takeover.get('reason') or 'ok'):>12s}{(sumo.get('reason') or 'ok'):>14s}"]
    for key in COMPARED:
        lines.append(f"{key:24s}{fmt(takeover.get(key)):>12s}{fmt(sumo.get(key)):>14s}")
    t, s = takeover.get("trip_time_s"), sumo.get("trip_time_s")
    if t and s:
        lines.append(f"{'trip_time_ratio':24s}{t / s:>12.3f}")
    return lines


def write_compare(run_dir: Path, takeover: dict[str, Any], sumo: dict[str, Any]) -> Path:
    """``compare.json`` in the run folder: both trips and the ratio of their trip times."""
    t, s = takeover.get("trip_time_s"), sumo.get("trip_time_s")
    ratio = t / s if (t and s and math.isfinite(t) and math.isfinite(s)) else None
    path = Path(run_dir) / "compare.json"
    write_text_atomic(path, json.dumps({"takeover": takeover, "sumo_driver": sumo, "trip_time_ratio": ratio},
                                       indent=2) + "\n")
    return path
