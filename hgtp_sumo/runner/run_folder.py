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

from ..road.lanes import LaneGrid
from ..types import EpisodeLog, Event, TrafficLog

#: Columns of ``trajectory.csv``, in order.
CSV_COLUMNS: tuple[str, ...] = (
    "time_s", "vehicle_id", "s_m", "d_m", "heading_rad", "speed_mps",
    "accel_mps2", "steer_rad", "replan_ms", "fallback", "shield", "partner", "others",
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
    belief, on the ego's rows; ``nan`` elsewhere). ``partner``: the car a planner played the game
    with; ``others``: the other cars in its rewards, ids separated by spaces, nearest first."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    extra = list(log.series)
    w.writerow(CSV_COLUMNS + tuple(extra))
    shield = log.interventions()
    partner = log.partners()
    others = log.other_ids()
    for t, time in enumerate(log.time_s):
        for i, vid in enumerate(log.vehicle_ids):
            if not log.present[t, i]:
                continue
            s, d, psi, v = log.states[t, i]
            w.writerow([
                f"{time:.3f}", vid, repr(float(s)), repr(float(d)), repr(float(psi)), repr(float(v)),
                repr(float(log.accel_mps2[t, i])), repr(float(log.steer_rad[t, i])),
                repr(float(log.replan_ms[t, i])), int(bool(log.fallback[t, i])), str(shield[t, i]), str(partner[t, i]),
                " ".join(str(v) for v in others[t, i] if v),
                *(repr(float(log.series[name][t, i])) for name in extra),
            ])
    return buf.getvalue()


_ARRAY_FIELDS = ("lengths_m", "widths_m", "time_s", "states", "present", "accel_mps2", "steer_rad", "replan_ms", "fallback",
                 "shield", "partner", "others")


#: Columns of ``traffic.csv`` (long format: one row per step and background car within the ego's
#: observation radius; the listed vehicles are in ``trajectory.csv``).
TRAFFIC_CSV_COLUMNS: tuple[str, ...] = (
    "time_s", "vehicle_id", "vtype", "s_m", "d_m", "heading_rad", "speed_mps", "accel_mps2", "length_m", "width_m",
)
_TRAFFIC_ARRAYS = ("lengths_m", "widths_m", "desired_speed_mps", "step", "vehicle", "states", "accel_mps2",
                   "sample_time_s", "net_vehicles", "pending", "net_mean_speed_mps")
_TRAFFIC_META = ("radius_m", "warmup_s", "cleared_at_insertion", "departed_by_flow", "pending_by_flow_final",
                 "observe_wall_s", "observe_calls", "observe_cpu_s", "unchecked_models")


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
    string arrays) and ``meta["traffic"]``; the planners' other cars (``others``, when recorded) as
    a (T, N, K) string array."""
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
    if log.others is not None:
        extra["others"] = np.asarray(log.others, dtype=str)
    buf = io.BytesIO()
    np.savez_compressed(buf, meta=np.array(json.dumps(meta, default=_json_default)),
                        **{name: getattr(log, name) for name in _ARRAY_FIELDS if name not in ("shield", "partner", "others")},
                        shield=np.asarray(log.interventions(), dtype=str),
                        partner=np.asarray(log.partners(), dtype=str),
                        **{f"series_{i}": log.series[name] for i, name in enumerate(log.series)}, **grid, **extra)
    write_bytes_atomic(path, buf.getvalue())


def load_episode(path: Path) -> EpisodeLog:
    """Inverse of :func:`save_episode`."""
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        # archives written before the safety envelope (the scene; its others in the log) existed
        # have no shield (partner; others) array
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
                # archives written before the count was recorded: unknown, not none
                unchecked_models=(None if tmeta.get("unchecked_models") is None
                                  else {str(k): int(v) for k, v in tmeta["unchecked_models"].items()}),
            )
    meta["vehicle_ids"] = tuple(meta["vehicle_ids"])
    meta["lane_centers_m"] = tuple(meta["lane_centers_m"])
    meta["lane_widths_m"] = tuple(meta["lane_widths_m"])
    meta["events"] = tuple(Event(**e) for e in meta["events"])
    meta["sumo_collisions"] = tuple((float(t), a, b) for t, a, b in meta["sumo_collisions"])
    return EpisodeLog(**meta, **arrays)


# ------------------------------------------------------------------------------ metrics.json
# The one place where :class:`~hgtp_sumo.metrics.episode.EpisodeMetrics` becomes JSON and back.
# The keys, their order and their spelling are those of every typed metrics.json
# (NaN -> null, +-inf -> "inf"/"-inf"); old run folders read back unchanged, and
# ``metrics_to_json(metrics_from_json(d)) == d`` for them (tests/data/metrics/).

#: Flat copies of the traffic figures at the top level of metrics.json (for tables).
TRAFFIC_FLAT_KEYS: tuple[str, ...] = (
    "ego_collision_count", "other_collision_count", "ego_min_ttc_s", "ego_min_gap_m", "ego_travel_time_s",
    "ego_mean_speed_mps", "hard_braking_caused", "hard_braking_via_ego", "insertion_backlog_final",
)
_BELIEF_KEYS = ("belief_hypotheses", "belief_final", "belief_map_final", "belief_map_changes")


def json_float(x: float) -> float | str | None:
    """A float as a JSON-ready value: NaN -> None, +-inf -> "inf"/"-inf"."""
    x = float(x)
    if math.isnan(x):
        return None
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x


def _fl(v: Any) -> float:
    """Inverse of :func:`json_float` (None -> NaN, "inf"/"-inf" -> +-inf)."""
    if v is None:
        return math.nan
    return float(v)


def metrics_to_json(m) -> dict[str, Any]:
    """``metrics.json``'s content for :class:`~hgtp_sumo.metrics.episode.EpisodeMetrics` ``m``:
    plain JSON-ready values with unit-suffixed names.

    The ``final_lead_m``/``final_rel_s_m`` and ``min_gap_m`` headline values refer to the success
    criterion's human (the first human for ``no_collision``); per-human values are under
    ``humans``; ``max_*`` kinematics are the ego's. After the episode's figures come ``wall_s``,
    ``trajectory_hash``, the entry point's ``extra`` keys and SUMO's ``sumo`` section (each only
    when set). An episode that never started (``not m.started``) has only its identification,
    status and ``success_reason``."""
    j = json_float
    if not m.started:
        out: dict[str, Any] = {"scenario_name": m.scenario_name}
        if m.config_hash is not None:
            out["config_hash"] = m.config_hash
        if m.seed is not None:
            out["seed"] = int(m.seed)
        out.update({"status": m.status, "reason": m.reason, "n_steps": 0, "success": False,
                    "success_reason": m.success_reason})
        return _run_keys(m, out)
    ego = m.vehicle_ids[0]
    main = m.main_human
    out = {
        "scenario_name": m.scenario_name,
        "config_hash": m.config_hash,
        "seed": int(m.seed),
        "status": m.status,
        "reason": m.reason,
        "vehicle_ids": list(m.vehicle_ids),
        "n_steps": int(m.n_steps),
        "duration_s": j(m.duration_s),
        "success": bool(m.success),
        "success_kind": m.success_kind,
        "success_other": m.success_other,
        "success_lane": m.success_lane,
        "success_reason": m.success_reason,
        "success_time_s": j(m.success_time_s),
        "collision": m.collision,
        "collision_count": len(m.collisions),
        "first_collision_time_s": j(m.first_collision_time_s),
        "collisions": [
            {"vehicles": list(c.vehicles), "first_time_s": j(c.first_time_s),
             "last_time_s": j(c.last_time_s), "n_steps": int(c.n_steps)}
            for c in m.collisions
        ],
        "sumo_collision_count": len(m.sumo_collisions),
        "sumo_collisions": [
            {"time_s": j(c.time_s), "collider": c.collider, "victim": c.victim} for c in m.sumo_collisions
        ],
        "sumo_missed_pairs": [list(p) for p in m.sumo_missed_pairs],
        "sumo_only_pairs": [list(p) for p in m.sumo_only_pairs],
        "min_gap_m": j(m.min_gap_m),
        "min_ttc_s": j(m.min_ttc_s),
        "min_ttc_vehicles": list(m.min_ttc_vehicles) if m.min_ttc_vehicles else None,
        "min_ttc_time_s": j(m.min_ttc_time_s),
        "final_rel_s_m": j(main.final_rel_s_m) if main else None,
        "final_lead_m": j(main.final_lead_m) if main else None,
        "humans": {
            h.human_id: {
                "min_gap_m": j(h.min_gap_m), "min_gap_time_s": j(h.min_gap_time_s),
                "min_ttc_s": j(h.min_ttc_s), "min_ttc_time_s": j(h.min_ttc_time_s),
                "min_clearance_m": j(h.min_clearance_m), "min_clearance_time_s": j(h.min_clearance_time_s),
                "final_rel_s_m": j(h.final_rel_s_m), "final_lead_m": j(h.final_lead_m),
            }
            for h in m.ego_humans
        },
        "lane_changes": [
            {"vehicle": lc.vehicle_id, "time_s": j(lc.time_s), "from_lane": lc.from_lane, "to_lane": lc.to_lane}
            for lc in m.lane_changes
        ],
        "ego_lane_change_times_s": [j(t) for t in m.lane_change_times_s(ego)],
        "final_lanes": dict(zip(m.vehicle_ids, (int(x) for x in m.final_lanes))),
        "offroad_steps": dict(zip(m.vehicle_ids, (int(x) for x in m.offroad_steps))),
        "max_speed_mps": j(m.max_speed_mps),
        "min_speed_mps": j(m.min_speed_mps),
        "max_abs_accel_mps2": j(m.max_abs_accel_mps2),
        "max_abs_jerk_mps3": j(m.max_abs_jerk_mps3),
        "max_abs_lat_accel_mps2": j(m.max_abs_lat_accel_mps2),
        "kinematics_source": "finite differences of the logged ego states",
        "replan": {
            r.vehicle_id: {"n_replans": r.n_replans, "p50_ms": j(r.p50_ms), "p95_ms": j(r.p95_ms),
                           "max_ms": j(r.max_ms), "fallback_count": r.fallback_count}
            for r in m.replan
        },
        "fallback_count": int(m.fallback_count),
    }
    ego_rp = m.ego_replan
    out["ego_replan_p50_ms"] = j(ego_rp.p50_ms) if ego_rp else None
    out["ego_replan_p95_ms"] = j(ego_rp.p95_ms) if ego_rp else None
    out["ego_replan_max_ms"] = j(ego_rp.max_ms) if ego_rp else None
    if m.safety is not None:
        sd = _safety_to_json(m.safety)
        out["safety"] = sd
        out["shield_interventions"] = sd["intervention_steps"]
        out["ego_caused_collisions"] = sd["ego_caused_collisions"]
    if m.belief is not None:
        b = m.belief
        out.update({"belief_hypotheses": list(b.hypotheses), "belief_final": dict(b.final),
                    "belief_map_final": b.map_final,
                    "belief_map_changes": [{"time_s": c.time_s, "hypothesis": c.hypothesis} for c in b.map_changes]})
    if m.scene is not None:
        out["scene"] = scene_to_json(m.scene)
    if m.traffic is not None:
        td = traffic_to_json(m.traffic)
        out["traffic"] = td
        for key in TRAFFIC_FLAT_KEYS:
            if key in td:  # hard_braking_via_ego: not in files written before the attribution
                out[f"traffic_{key}"] = td[key]
    return _run_keys(m, out)


def _run_keys(m, out: dict[str, Any]) -> dict[str, Any]:
    if not math.isnan(m.wall_s):
        out["wall_s"] = m.wall_s
    if m.trajectory_hash:
        out["trajectory_hash"] = m.trajectory_hash
    out.update(m.extra)
    if m.sumo is not None:
        out["sumo"] = sumo_to_json(m.sumo)
    return out


def _fin(x: float | None) -> float | None:
    """SUMO's figures in JSON: a finite float, else None (SUMO's files say NA)."""
    return None if x is None or not math.isfinite(x) else float(x)


def sumo_to_json(su) -> dict[str, Any]:
    """The ``sumo`` object of ``metrics.json`` (:class:`~hgtp_sumo.metrics.sumo_outputs.SumoSummary`):
    ``files``, ``missing``, then the sections of the files SUMO wrote, in the order of their
    kinds (``ssm``, ``statistics``, ``trips`` + ``ego_trip``), then ``vs_ours``."""
    out: dict[str, Any] = {"files": list(su.files), "missing": list(su.missing)}
    if su.ssm is not None:
        c = su.ssm
        out["ssm"] = {"conflicts": c.conflicts, "foes": list(c.foes), "min_ttc_s": _fin(c.min_ttc_s),
                      "min_ttc_foe": c.min_ttc_foe, "min_ttc_time_s": _fin(c.min_ttc_time_s),
                      "max_drac_mps2": _fin(c.max_drac_mps2), "min_pet_s": _fin(c.min_pet_s)}
    if su.statistics is not None:
        st = su.statistics
        out["statistics"] = {
            "collisions": st.collisions, "emergency_stops": st.emergency_stops,
            "emergency_braking": st.emergency_braking, "teleports": st.teleports,
            "vehicles_loaded": st.loaded, "vehicles_inserted": st.inserted, "vehicles_waiting": st.waiting,
            "mean_time_loss_s": _fin(st.mean_time_loss_s), "mean_depart_delay_s": _fin(st.mean_depart_delay_s),
            "total_depart_delay_s": _fin(st.total_depart_delay_s),
        }
    if su.trips is not None:
        tt, e = su.trips, su.ego_trip
        out["trips"] = {"count": tt.count, "finished": tt.finished, "total_depart_delay_s": tt.total_depart_delay_s,
                        "max_depart_delay_s": _fin(tt.max_depart_delay_s)}
        out["ego_trip"] = None if e is None else {
            "depart_s": _fin(e.depart_s), "arrival_s": _fin(e.arrival_s), "duration_s": _fin(e.duration_s),
            "route_length_m": _fin(e.route_length_m), "time_loss_s": _fin(e.time_loss_s),
            "depart_delay_s": _fin(e.depart_delay_s),
        }
    if su.vs_ours is not None:
        v = su.vs_ours
        out["vs_ours"] = {name: {"ours": pair[0], "sumo": pair[1]} for name, pair in
                          (("ego_collision", v.ego_collision), ("collisions", v.collisions),
                           ("ego_min_ttc_s", v.ego_min_ttc_s))}
        out["vs_ours"]["differ"] = list(v.differ)
    return out


def sumo_from_json(d: dict[str, Any]):
    """Inverse of :func:`sumo_to_json`."""
    from ..metrics.sumo_outputs import EgoTrip, OursBesideSumo, SsmSummary, SumoStatistics, SumoSummary, TripTotals

    parts: dict[str, Any] = {}
    if "ssm" in d:
        c = d["ssm"]
        parts["ssm"] = SsmSummary(int(c["conflicts"]), tuple(c["foes"]), _fl(c["min_ttc_s"]), c["min_ttc_foe"],
                                  _fl(c["min_ttc_time_s"]), _fl(c["max_drac_mps2"]), _fl(c["min_pet_s"]))
    if "statistics" in d:
        st = d["statistics"]
        parts["statistics"] = SumoStatistics(
            int(st["collisions"]), int(st["emergency_stops"]), int(st["emergency_braking"]), int(st["teleports"]),
            int(st["vehicles_loaded"]), int(st["vehicles_inserted"]), int(st["vehicles_waiting"]),
            _fl(st["mean_time_loss_s"]), _fl(st["mean_depart_delay_s"]), _fl(st["total_depart_delay_s"]))
    if "trips" in d:
        tt, e = d["trips"], d["ego_trip"]
        parts["trips"] = TripTotals(int(tt["count"]), int(tt["finished"]), tt["total_depart_delay_s"],
                                    _fl(tt["max_depart_delay_s"]))
        parts["ego_trip"] = None if e is None else EgoTrip(
            _fl(e["depart_s"]), _fl(e["arrival_s"]), _fl(e["duration_s"]), _fl(e["route_length_m"]),
            _fl(e["time_loss_s"]), _fl(e["depart_delay_s"]))
    if "vs_ours" in d:
        v = d["vs_ours"]
        parts["vs_ours"] = OursBesideSumo(
            (v["ego_collision"]["ours"], v["ego_collision"]["sumo"]), (v["collisions"]["ours"], v["collisions"]["sumo"]),
            (v["ego_min_ttc_s"]["ours"], v["ego_min_ttc_s"]["sumo"]), tuple(v["differ"]))
    return SumoSummary(files=tuple(d["files"]), missing=tuple(d["missing"]), **parts)


def _safety_to_json(sm) -> dict[str, Any]:
    """The ``safety`` object of ``metrics.json`` (:class:`~hgtp_sumo.metrics.safety.SafetyMetrics`)."""
    return {
        "enabled": bool(sm.enabled),
        "intervention_steps": int(sm.intervention_steps),
        "intervention_rate": None if math.isnan(sm.intervention_rate) else float(sm.intervention_rate),
        "by_stage": dict(sm.by_stage),
        "first_intervention_time_s": sm.onsets[0][0] if sm.onsets else None,
        "onsets": [{"time_s": float(t), "kind": k} for t, k in sm.onsets],
        "collision_causes": [{"vehicles": list(c.vehicles), "time_s": float(c.time_s), "cause": c.cause}
                             for c in sm.causes],
        "ego_caused_collisions": int(sm.ego_caused_collisions),
    }


def traffic_to_json(tm) -> dict[str, Any]:
    """The ``traffic`` object of ``metrics.json`` (:class:`~hgtp_sumo.metrics.traffic.TrafficMetrics`)."""
    j = json_float
    return {
        "n_background_seen": tm.n_background_seen,
        "max_in_range": tm.max_in_range,
        "mean_in_range": j(tm.mean_in_range),
        "collision_count": len(tm.collisions),
        "ego_collision_count": len(tm.ego_collisions),
        "other_collision_count": len(tm.other_collisions),
        "collisions": [
            {"vehicles": list(c.vehicles), "first_time_s": j(c.first_time_s), "last_time_s": j(c.last_time_s),
             "n_steps": c.n_steps, "source": c.source, "ego_involved": c.ego_involved}
            for c in tm.collisions
        ],
        "ego_min_gap_m": j(tm.ego_min_gap_m),
        "ego_min_gap_vehicle": tm.ego_min_gap_vehicle,
        "ego_min_ttc_s": j(tm.ego_min_ttc_s),
        "ego_min_ttc_vehicle": tm.ego_min_ttc_vehicle,
        "ego_min_ttc_time_s": j(tm.ego_min_ttc_time_s),
        "closest": [
            {"vehicle": c.vehicle_id, "min_gap_m": j(c.min_gap_m), "min_ttc_s": j(c.min_ttc_s),
             "min_ttc_time_s": j(c.min_ttc_time_s)} for c in tm.closest
        ],
        "ego_distance_m": j(tm.ego_distance_m),
        "ego_target_distance_m": j(tm.ego_target_distance_m),
        "ego_travel_time_s": j(tm.ego_travel_time_s),
        "ego_mean_speed_mps": j(tm.ego_mean_speed_mps),
        "net_mean_speed_mps": j(tm.net_mean_speed_mps),
        "near_mean_speed_mps": j(tm.near_mean_speed_mps),
        "near_time_loss_s": j(tm.near_time_loss_s),
        "near_time_loss_per_vehicle_s": j(tm.near_time_loss_per_vehicle_s),
        "hard_braking_caused": len(tm.hard_braking),
        # the attribution (metrics/traffic.py) is written only where it is known: files written
        # before it existed read back with None and write back the same bytes
        **({} if tm.hard_braking_via_ego is None else {"hard_braking_via_ego": tm.hard_braking_via_ego}),
        "hard_braking": [_hard_braking_to_json(h) for h in tm.hard_braking],
        "ego_lane_changes": tm.ego_lane_changes,
        "net_vehicles_max": tm.net_vehicles_max,
        "insertion_backlog_max": tm.pending_max,
        "insertion_backlog_final": tm.pending_final,
        "insertion_backlog_by_flow_final": dict(tm.pending_by_flow_final),
        "departed_by_flow": dict(tm.departed_by_flow),
        "cleared_at_insertion": list(tm.cleared_at_insertion),
        **({} if tm.bg_models_unchecked is None else {"bg_models_unchecked": dict(tm.bg_models_unchecked)}),
    }


def _hard_braking_to_json(h) -> dict[str, Any]:
    out = {"vehicle": h.vehicle_id, "time_s": json_float(h.time_s), "decel_mps2": json_float(h.decel_mps2),
           "lane_change_time_s": json_float(h.lane_change_time_s), "lane": h.lane}
    if h.via_ego is not None:
        out.update({"leader": h.leader, "leader_gap_m": None if h.leader_gap_m is None else json_float(h.leader_gap_m),
                    "via_ego": bool(h.via_ego)})
    return out


#: Keys metrics_to_json derives or writes itself; any other top-level key read from a file is an
#: entry point's ``extra`` key (kept, in order).
_DERIVED = frozenset({
    "collision", "collision_count", "first_collision_time_s", "sumo_collision_count", "final_rel_s_m", "final_lead_m",
    "ego_lane_change_times_s", "kinematics_source", "ego_replan_p50_ms", "ego_replan_p95_ms", "ego_replan_max_ms",
    "shield_interventions", "ego_caused_collisions", *(f"traffic_{k}" for k in TRAFFIC_FLAT_KEYS),
})
_EPISODE_KEYS = frozenset({
    "scenario_name", "config_hash", "seed", "status", "reason", "vehicle_ids", "n_steps", "duration_s", "success",
    "success_kind", "success_other", "success_lane", "success_reason", "success_time_s", "collisions", "sumo_collisions",
    "sumo_missed_pairs", "sumo_only_pairs", "min_gap_m", "min_ttc_s", "min_ttc_vehicles", "min_ttc_time_s", "humans",
    "lane_changes", "final_lanes", "offroad_steps", "max_speed_mps", "min_speed_mps", "max_abs_accel_mps2",
    "max_abs_jerk_mps3", "max_abs_lat_accel_mps2", "replan", "fallback_count", "safety", "traffic", "scene",
    "wall_s", "trajectory_hash", "sumo", *_BELIEF_KEYS,
})


def metrics_from_json(d: dict[str, Any]):
    """The :class:`~hgtp_sumo.metrics.episode.EpisodeMetrics` of a ``metrics.json`` content
    (inverse of :func:`metrics_to_json`); None for an empty dict (a run that recorded none, e.g.
    a batch child that failed before measuring). Raises ``ValueError`` naming the key when the
    content is not metrics.json's."""
    from ..metrics.episode import (
        BeliefChange, BeliefSummary, Collision, EgoHumanMetrics, EpisodeMetrics, LaneChange, ReplanStats, SumoCollision,
    )

    if not d:
        return None
    try:
        extra = {k: v for k, v in d.items() if k not in _EPISODE_KEYS and k not in _DERIVED}
        run = {"trajectory_hash": d.get("trajectory_hash", ""), "wall_s": _fl(d.get("wall_s")),
               "sumo": sumo_from_json(d["sumo"]) if d.get("sumo") is not None else None, "extra": extra}
        if int(d["n_steps"]) == 0:
            from dataclasses import replace

            m = EpisodeMetrics.not_started(d["scenario_name"], d["status"], d.get("reason", ""),
                                           d.get("success_reason", ""), config_hash=d.get("config_hash"), seed=d.get("seed"))
            return replace(m, **run)
        ids = tuple(d["vehicle_ids"])
        belief = None
        if "belief_hypotheses" in d:
            belief = BeliefSummary(tuple(d["belief_hypotheses"]), {k: float(v) for k, v in d["belief_final"].items()},
                                   d["belief_map_final"],
                                   tuple(BeliefChange(float(c["time_s"]), c["hypothesis"]) for c in d["belief_map_changes"]))
        return EpisodeMetrics(
            scenario_name=d["scenario_name"], config_hash=d["config_hash"], seed=int(d["seed"]), status=d["status"],
            reason=d["reason"], vehicle_ids=ids, n_steps=int(d["n_steps"]), duration_s=_fl(d["duration_s"]),
            success=bool(d["success"]), success_kind=d["success_kind"], success_other=d["success_other"],
            success_lane=d["success_lane"], success_reason=d["success_reason"], success_time_s=_fl(d["success_time_s"]),
            collisions=tuple(Collision(tuple(c["vehicles"]), _fl(c["first_time_s"]), _fl(c["last_time_s"]), int(c["n_steps"]))
                             for c in d["collisions"]),
            sumo_collisions=tuple(SumoCollision(_fl(c["time_s"]), c["collider"], c["victim"]) for c in d["sumo_collisions"]),
            sumo_missed_pairs=tuple(tuple(p) for p in d["sumo_missed_pairs"]),
            sumo_only_pairs=tuple(tuple(p) for p in d["sumo_only_pairs"]),
            ego_humans=tuple(EgoHumanMetrics(hid, _fl(h["min_gap_m"]), _fl(h["min_gap_time_s"]), _fl(h["min_ttc_s"]),
                                             _fl(h["min_ttc_time_s"]), _fl(h["min_clearance_m"]),
                                             _fl(h["min_clearance_time_s"]), _fl(h["final_rel_s_m"]), _fl(h["final_lead_m"]))
                             for hid, h in d["humans"].items()),
            min_gap_m=_fl(d["min_gap_m"]), min_ttc_s=_fl(d["min_ttc_s"]),
            min_ttc_vehicles=tuple(d["min_ttc_vehicles"]) if d["min_ttc_vehicles"] else None,
            min_ttc_time_s=_fl(d["min_ttc_time_s"]),
            lane_changes=tuple(LaneChange(lc["vehicle"], _fl(lc["time_s"]), int(lc["from_lane"]), int(lc["to_lane"]))
                               for lc in d["lane_changes"]),
            final_lanes=tuple(int(d["final_lanes"][v]) for v in ids),
            offroad_steps=tuple(int(d["offroad_steps"][v]) for v in ids),
            max_speed_mps=_fl(d["max_speed_mps"]), min_speed_mps=_fl(d["min_speed_mps"]),
            max_abs_accel_mps2=_fl(d["max_abs_accel_mps2"]), max_abs_jerk_mps3=_fl(d["max_abs_jerk_mps3"]),
            max_abs_lat_accel_mps2=_fl(d["max_abs_lat_accel_mps2"]),
            replan=tuple(ReplanStats(v, int(r["n_replans"]), _fl(r["p50_ms"]), _fl(r["p95_ms"]), _fl(r["max_ms"]),
                                     int(r["fallback_count"])) for v, r in d["replan"].items()),
            fallback_count=int(d["fallback_count"]),
            safety=_safety_from_json(d["safety"], int(d["n_steps"])) if d.get("safety") is not None else None,
            belief=belief,
            scene=scene_from_json(d["scene"]) if d.get("scene") is not None else None,
            traffic=traffic_from_json(d["traffic"]) if d.get("traffic") is not None else None,
            **run,
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"not the content of a metrics.json: {type(exc).__name__}: {exc}") from exc


def _safety_from_json(sd: dict[str, Any], n_steps: int):
    from ..metrics.safety import CollisionCause, SafetyMetrics

    steps, rate = int(sd["intervention_steps"]), sd["intervention_rate"]
    # the ego's decision count is not in the file; it is steps / rate where that is defined (the
    # rate is written from it, so the file reads back unchanged), else any positive count
    decisions = 0 if rate is None else (int(round(steps / rate)) if rate > 0 else max(n_steps - 1, 1))
    return SafetyMetrics(
        enabled=bool(sd["enabled"]), n_steps=decisions, intervention_steps=steps, by_stage=dict(sd["by_stage"]),
        onsets=tuple((float(o["time_s"]), o["kind"]) for o in sd["onsets"]),
        causes=tuple(CollisionCause(tuple(c["vehicles"]), float(c["time_s"]), c["cause"]) for c in sd["collision_causes"]),
    )


def traffic_from_json(td: dict[str, Any]):
    """Inverse of :func:`traffic_to_json`."""
    from ..metrics.traffic import CloseCar, HardBraking, TrafficCollision, TrafficMetrics

    return TrafficMetrics(
        n_background_seen=int(td["n_background_seen"]), max_in_range=int(td["max_in_range"]),
        mean_in_range=_fl(td["mean_in_range"]),
        collisions=tuple(TrafficCollision(tuple(c["vehicles"]), _fl(c["first_time_s"]), _fl(c["last_time_s"]),
                                          int(c["n_steps"]), c["source"], bool(c["ego_involved"])) for c in td["collisions"]),
        ego_min_gap_m=_fl(td["ego_min_gap_m"]), ego_min_gap_vehicle=td["ego_min_gap_vehicle"],
        ego_min_ttc_s=_fl(td["ego_min_ttc_s"]), ego_min_ttc_vehicle=td["ego_min_ttc_vehicle"],
        ego_min_ttc_time_s=_fl(td["ego_min_ttc_time_s"]),
        closest=tuple(CloseCar(c["vehicle"], _fl(c["min_gap_m"]), _fl(c["min_ttc_s"]), _fl(c["min_ttc_time_s"]))
                      for c in td["closest"]),
        ego_distance_m=_fl(td["ego_distance_m"]), ego_target_distance_m=_fl(td["ego_target_distance_m"]),
        ego_travel_time_s=_fl(td["ego_travel_time_s"]), ego_mean_speed_mps=_fl(td["ego_mean_speed_mps"]),
        net_mean_speed_mps=_fl(td["net_mean_speed_mps"]), near_mean_speed_mps=_fl(td["near_mean_speed_mps"]),
        near_time_loss_s=_fl(td["near_time_loss_s"]), near_time_loss_per_vehicle_s=_fl(td["near_time_loss_per_vehicle_s"]),
        hard_braking=tuple(HardBraking(h["vehicle"], _fl(h["time_s"]), _fl(h["decel_mps2"]), _fl(h["lane_change_time_s"]),
                                       int(h["lane"]), leader=h.get("leader"),
                                       leader_gap_m=None if h.get("leader_gap_m") is None else _fl(h["leader_gap_m"]),
                                       via_ego=None if h.get("via_ego") is None else bool(h["via_ego"]))
                           for h in td["hard_braking"]),
        hard_braking_via_ego=None if td.get("hard_braking_via_ego") is None else int(td["hard_braking_via_ego"]),
        bg_models_unchecked=None if td.get("bg_models_unchecked") is None else dict(td["bg_models_unchecked"]),
        ego_lane_changes=int(td["ego_lane_changes"]), net_vehicles_max=int(td["net_vehicles_max"]),
        pending_max=int(td["insertion_backlog_max"]), pending_final=td["insertion_backlog_final"],
        pending_by_flow_final=dict(td["insertion_backlog_by_flow_final"]), departed_by_flow=dict(td["departed_by_flow"]),
        cleared_at_insertion=tuple(td["cleared_at_insertion"]),
    )


#: Keys of each planning car's object in metrics.json's ``scene`` section, in order
#: (:class:`~hgtp_sumo.metrics.scene.PartnerStats`'s fields after ``vehicle_id``).
SCENE_KEYS: tuple[str, ...] = (
    "n_decisions", "partner_share", "partner_switches", "partner_acquired", "partner_lost", "longest_partner_s",
    "longest_partner", "n_partners", "others_mean", "others_max",
)


def scene_to_json(sm) -> dict[str, Any]:
    """The ``scene`` object of ``metrics.json`` (:class:`~hgtp_sumo.metrics.scene.SceneMetrics`):
    ``{vehicle_id: {key: value}}`` per planning car, keys :data:`SCENE_KEYS`. Written only when the
    metrics have one, so files written before it existed read back and write back unchanged."""
    j = json_float
    return {c.vehicle_id: {"n_decisions": c.n_decisions, "partner_share": j(c.partner_share),
                           "partner_switches": c.partner_switches, "partner_acquired": c.partner_acquired,
                           "partner_lost": c.partner_lost, "longest_partner_s": j(c.longest_partner_s),
                           "longest_partner": c.longest_partner, "n_partners": c.n_partners,
                           "others_mean": j(c.others_mean), "others_max": c.others_max}
            for c in sm.cars}


def scene_from_json(d: dict[str, Any]):
    """Inverse of :func:`scene_to_json`."""
    from ..metrics.scene import PartnerStats, SceneMetrics

    return SceneMetrics(tuple(
        PartnerStats(vid, int(c["n_decisions"]), _fl(c["partner_share"]), int(c["partner_switches"]),
                     int(c["partner_acquired"]), int(c["partner_lost"]), _fl(c["longest_partner_s"]),
                     c["longest_partner"], int(c["n_partners"]), _fl(c["others_mean"]), int(c["others_max"]))
        for vid, c in d.items()))


def save_metrics(m, path: Path) -> None:
    """Write ``metrics.json`` of :class:`~hgtp_sumo.metrics.episode.EpisodeMetrics` ``m`` atomically."""
    write_json_atomic(path, metrics_to_json(m))


def load_metrics(path: Path):
    """The :class:`~hgtp_sumo.metrics.episode.EpisodeMetrics` of a run folder's ``metrics.json``
    (files of earlier versions included); raises ``ValueError`` naming the file when it is not one."""
    path = Path(path)
    try:
        m = metrics_from_json(json.loads(path.read_text()))
    except (json.JSONDecodeError, ValueError) as exc:
        raise ValueError(f"{path}: {exc}") from exc
    if m is None:
        raise ValueError(f"{path}: empty metrics")
    return m
