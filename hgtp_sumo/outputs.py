"""Run-folder files: atomic writes, the trajectory CSV, and the lossless episode archive.

A run folder holds ``config.resolved.yaml``, ``trajectory.csv`` (one row per step and vehicle,
unit-suffixed columns), ``metrics.json``, ``trajectory.png`` and ``episode.npz`` (the complete
:class:`~hgtp_sumo.types.EpisodeLog`, so plots can be remade from a run folder). Every file is
written to a temporary file in the same folder and renamed into place, so an interrupted run never
leaves a truncated file and never corrupts one written before.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
from dataclasses import asdict, fields
from pathlib import Path
from typing import Any

import numpy as np

from .road.lanes import LaneGrid
from .types import EpisodeLog, Event, TrafficLog

#: Columns of ``trajectory.csv``, in order.
CSV_COLUMNS: tuple[str, ...] = (
    "time_s", "vehicle_id", "s_m", "d_m", "heading_rad", "speed_mps",
    "accel_mps2", "steer_rad", "replan_ms", "fallback", "shield", "partner",
)


def write_bytes_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file in the same folder + rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text_atomic(path: Path, text: str) -> None:
    write_bytes_atomic(path, text.encode("utf-8"))


def _json_default(obj: Any) -> Any:
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _finite_or_none(obj: Any) -> Any:
    """JSON has no NaN/inf: write them as null / "inf" strings so files stay standard JSON."""
    if isinstance(obj, float):
        if math.isnan(obj):
            return None
        if math.isinf(obj):
            return "inf" if obj > 0 else "-inf"
        return obj
    if isinstance(obj, dict):
        return {k: _finite_or_none(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite_or_none(v) for v in obj]
    return obj


def write_json_atomic(path: Path, data: Any) -> None:
    """Standard JSON (NaN -> null, inf -> "inf"), indented, written atomically."""
    text = json.dumps(_finite_or_none(json.loads(json.dumps(data, default=_json_default))), indent=2)
    write_text_atomic(path, text + "\n")


def trajectory_csv(log: EpisodeLog) -> str:
    """The episode as CSV text: one row per (step, present vehicle), columns :data:`CSV_COLUMNS`
    and then one per named series of the log (e.g. ``belief_4d_b1``: the adaptive planner's
    belief, on the ego's rows; ``nan`` elsewhere)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    extra = list(log.series)
    w.writerow(CSV_COLUMNS + tuple(extra))
    shield = log.interventions()
    partner = log.partners()
    for t, time in enumerate(log.time_s):
        for i, vid in enumerate(log.vehicle_ids):
            if not log.present[t, i]:
                continue
            s, d, psi, v = log.states[t, i]
            w.writerow([
                f"{time:.3f}", vid, repr(float(s)), repr(float(d)), repr(float(psi)), repr(float(v)),
                repr(float(log.accel_mps2[t, i])), repr(float(log.steer_rad[t, i])),
                repr(float(log.replan_ms[t, i])), int(bool(log.fallback[t, i])), str(shield[t, i]), str(partner[t, i]),
                *(repr(float(log.series[name][t, i])) for name in extra),
            ])
    return buf.getvalue()


_ARRAY_FIELDS = ("lengths_m", "widths_m", "time_s", "states", "present", "accel_mps2", "steer_rad", "replan_ms", "fallback",
                 "shield", "partner")


#: Columns of ``traffic.csv`` (long format: one row per step and background car within the ego's
#: observation radius; the listed vehicles are in ``trajectory.csv``).
TRAFFIC_CSV_COLUMNS: tuple[str, ...] = (
    "time_s", "vehicle_id", "vtype", "s_m", "d_m", "heading_rad", "speed_mps", "accel_mps2", "length_m", "width_m",
)
_TRAFFIC_ARRAYS = ("lengths_m", "widths_m", "desired_speed_mps", "step", "vehicle", "states", "accel_mps2",
                   "sample_time_s", "net_vehicles", "pending", "net_mean_speed_mps")
_TRAFFIC_META = ("radius_m", "warmup_s", "cleared_at_insertion", "departed_by_flow", "pending_by_flow_final",
                 "observe_wall_s", "observe_calls", "observe_cpu_s")


def traffic_csv(log: EpisodeLog) -> str:
    """The background cars near the ego as CSV text, columns :data:`TRAFFIC_CSV_COLUMNS`, in step
    order (empty but for the header when the log has no traffic)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(TRAFFIC_CSV_COLUMNS)
    tr = log.traffic
    if tr is None:
        return buf.getvalue()
    t = np.asarray(log.time_s)[tr.step]
    ids, vtypes = tr.ids, tr.vtypes
    for r in range(tr.step.shape[0]):
        j = int(tr.vehicle[r])
        s, d, psi, v = tr.states[r]
        w.writerow([f"{t[r]:.3f}", ids[j], vtypes[j], repr(float(s)), repr(float(d)), repr(float(psi)), repr(float(v)),
                    repr(float(tr.accel_mps2[r])), repr(float(tr.lengths_m[j])), repr(float(tr.widths_m[j]))])
    return buf.getvalue()


def save_episode(log: EpisodeLog, path: Path) -> None:
    """Archive the complete log as ``.npz`` (arrays + JSON metadata), atomically. The background
    traffic (if any) goes into ``traffic_<field>`` arrays (``traffic_ids``/``traffic_vtypes`` as
    string arrays) and ``meta["traffic"]``."""
    meta = {f.name: getattr(log, f.name) for f in fields(log) if f.name not in _ARRAY_FIELDS + ("series", "lane_grid", "traffic")}
    meta["events"] = [asdict(e) for e in log.events]
    meta["sumo_collisions"] = [list(c) for c in log.sumo_collisions]
    meta["series"] = list(log.series)
    meta.pop("approach_grid", None)
    grid = {}
    for name in ("lane_grid", "approach_grid"):
        g = getattr(log, name)
        if g is not None:
            meta[f"{name}_ds_m"] = float(g.ds_m)
            grid.update({f"{name}_count": g.count, f"{name}_centers_m": g.centers_m, f"{name}_widths_m": g.widths_m})
    extra: dict[str, np.ndarray] = {}
    tr = log.traffic
    if tr is not None:
        meta["traffic"] = {k: getattr(tr, k) for k in _TRAFFIC_META}
        extra = {f"traffic_{k}": np.asarray(getattr(tr, k)) for k in _TRAFFIC_ARRAYS}
        extra["traffic_ids"] = np.asarray(tr.ids, dtype=str)
        extra["traffic_vtypes"] = np.asarray(tr.vtypes, dtype=str)
    buf = io.BytesIO()
    np.savez_compressed(buf, meta=np.array(json.dumps(meta, default=_json_default)),
                        **{name: getattr(log, name) for name in _ARRAY_FIELDS if name not in ("shield", "partner")},
                        shield=np.asarray(log.interventions(), dtype=str),
                        partner=np.asarray(log.partners(), dtype=str),
                        **{f"series_{i}": log.series[name] for i, name in enumerate(log.series)}, **grid, **extra)
    write_bytes_atomic(path, buf.getvalue())


def load_episode(path: Path) -> EpisodeLog:
    """Inverse of :func:`save_episode`."""
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        # archives written before the safety envelope (the scene) existed have no shield (partner) column
        arrays = {name: z[name] for name in _ARRAY_FIELDS if name in z.files}
        names = meta.pop("series", [])
        arrays["series"] = {name: z[f"series_{i}"] for i, name in enumerate(names)}
        for name in ("lane_grid", "approach_grid"):
            ds = meta.pop(f"{name}_ds_m", None)
            if ds is not None:  # archives of the straight road before routes existed have none
                arrays[name] = LaneGrid(float(ds), z[f"{name}_count"], z[f"{name}_centers_m"], z[f"{name}_widths_m"])
        tmeta = meta.pop("traffic", None)
        if tmeta is not None:
            arrays["traffic"] = TrafficLog(
                ids=tuple(str(x) for x in z["traffic_ids"]), vtypes=tuple(str(x) for x in z["traffic_vtypes"]),
                **{k: z[f"traffic_{k}"] for k in _TRAFFIC_ARRAYS},
                radius_m=float(tmeta["radius_m"]), warmup_s=float(tmeta["warmup_s"]),
                cleared_at_insertion=tuple(tmeta["cleared_at_insertion"]),
                departed_by_flow=dict(tmeta["departed_by_flow"]), pending_by_flow_final=dict(tmeta["pending_by_flow_final"]),
                observe_wall_s=float(tmeta.get("observe_wall_s") if tmeta.get("observe_wall_s") is not None else math.nan),
                observe_calls=int(tmeta.get("observe_calls", 0)),
                observe_cpu_s=float(tmeta.get("observe_cpu_s") if tmeta.get("observe_cpu_s") is not None else math.nan),
            )
    meta["vehicle_ids"] = tuple(meta["vehicle_ids"])
    meta["lane_centers_m"] = tuple(meta["lane_centers_m"])
    meta["lane_widths_m"] = tuple(meta["lane_widths_m"])
    meta["events"] = tuple(Event(**e) for e in meta["events"])
    meta["sumo_collisions"] = tuple((float(t), a, b) for t, a, b in meta["sumo_collisions"])
    return EpisodeLog(**meta, **arrays)
