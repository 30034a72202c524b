"""Batches: expand a sweep into runs, run each in its own process, record every outcome, resume.

Each run executes in a fresh child process (:mod:`.child_run`): libsumo holds one simulation per
process and a broken net or a native crash can kill a process, so isolation is per run. The
parent writes the run's ``config.resolved.yaml`` first; the child loads exactly that file (the
resolved config reproduces the run's hash), runs it with :func:`run.run_scenario` and writes
``result.json`` atomically. The parent classifies every run:

    ok       the episode ran to its end (the scenario may or may not have succeeded)
    failed   the episode or the child raised; the reason is recorded
    crashed  the child died without a result (signal, native crash, SIGKILL); the exit status is recorded
    timeout  the run exceeded ``timeout_s`` and its process group was killed

``--resume`` keeps runs whose ``result.json`` says ok or failed (deterministic outcomes) and runs
the rest again (crashed/timeout may have had external causes, e.g. a killed worker). Each run's
row is appended to ``results.jsonl`` as it finishes (:mod:`.stream`; the driver keeps no run's
result after that, so its memory does not grow with the batch); the final ``results.csv`` (run
order) and ``summary.json`` are made from that table, so an interrupted-then-resumed batch
produces the same table as an uninterrupted one. On Ray (:mod:`.ray_backend`) a run crosses as
data, never as a path (:mod:`.remote`): the task runs it in a folder of its own node and returns
its files, and the driver writes the run folder. Value tables and numba caches are warmed
once, before fan-out, by one short warm-up run per distinct driver combination.
"""

from __future__ import annotations

import csv
import io
import json
import math
import sys
import time
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from ..config.sweep import RunSpec, Sweep
from .child_run import execute_run
from .stream import RowStream, read_rows
from .run_folder import TRAFFIC_FLAT_KEYS, json_float, metrics_from_json, traffic_to_json, write_json_atomic, write_text_atomic

STATUSES = ("ok", "failed", "crashed", "timeout")
_KEEP_ON_RESUME = ("ok", "failed")

#: Columns of ``results.csv``, in order.
#: Traffic columns (metrics/traffic.py; empty for runs without a ``traffic:`` section):
#: ``traffic_vph_per_lane`` is the flows' total rate per entry lane of the road.
TRAFFIC_COLUMNS: tuple[str, ...] = (
    "traffic_vph_per_lane", "traffic_ego_collision_count", "traffic_other_collision_count", "traffic_ego_min_ttc_s",
    "traffic_ego_min_gap_m", "traffic_ego_travel_time_s", "traffic_ego_mean_speed_mps", "traffic_hard_braking_caused",
    "traffic_insertion_backlog_final", "traffic_sumo_mean_time_loss_s",
)
#: Traffic columns added after the table's columns were fixed, written at its end and only when the
#: batch has runs with a ``traffic:`` section, so that two-car tables keep their bytes:
#: ``traffic_hard_braking_via_ego``, the hard-braking events whose chain of braking goes back to
#: the ego (metrics/traffic.py; empty for results written before the attribution existed).
#: Then the ego's scene (metrics/scene.py, :data:`SCENE_COLUMNS`; empty when the ego did not plan,
#: e.g. SUMO's own driver, or for results written before the scene metrics existed).
SCENE_COLUMNS: tuple[str, ...] = (
    "scene_ego_partner_share", "scene_ego_partner_switches", "scene_ego_partner_acquired", "scene_ego_partner_lost",
    "scene_ego_longest_partner_s", "scene_ego_others_mean", "scene_ego_others_max",
)
TRAFFIC_LATE_COLUMNS: tuple[str, ...] = ("traffic_hard_braking_via_ego", *SCENE_COLUMNS)

RESULT_COLUMNS: tuple[str, ...] = (
    "index", "run_name", "scenario", "ego_driver", "human_driver", "seed", "overrides", "status", "reason",
    "success", "collision", "min_gap_m", "min_ttc_s", "final_lead_m", "ego_replan_p95_ms",
    "fallback_count", "n_steps", "shield_interventions", "ego_caused_collisions", "trajectory_hash", "wall_s",
    *TRAFFIC_COLUMNS,
)


@dataclass(frozen=True)
class BatchResult:
    out_dir: Path
    rows: tuple[dict[str, Any], ...]
    summary: dict[str, Any]
    wall_s: float
    ran: int
    skipped: int

    def counts(self) -> dict[str, int]:
        c = {s: 0 for s in STATUSES}
        for r in self.rows:
            c[r["status"]] += 1
        return c


def _row(spec: RunSpec, result: dict[str, Any]) -> dict[str, Any]:
    """The ``results.csv`` row of one run from its ``result.json`` content (status, reason, wall
    time and the metrics, read back typed by :func:`hgtp_sumo.runner.run_folder.metrics_from_json`)."""
    try:
        m = metrics_from_json(result.get("metrics") or {})
    except ValueError as exc:
        # metrics that cannot be read must not pass for a collision-free run: the row is crashed
        m = None
        result = {**result, "status": "crashed",
                  "reason": f"{spec.run_name}/result.json: metrics unreadable ({exc})"[:500]}
    cfg = spec.scenario.config
    row = {
        "index": spec.index,
        "run_name": spec.run_name,
        "scenario": cfg.name,
        "ego_driver": cfg.ego.driver.type,
        "human_driver": cfg.humans[0].driver.type if cfg.humans else ("traffic" if cfg.traffic is not None else ""),
        "seed": spec.seed,
        "overrides": " ".join(spec.overrides),
        "status": result["status"],
        "reason": result.get("reason", ""),
        "trajectory_hash": m.trajectory_hash if m is not None else "",
        "wall_s": result.get("wall_s", math.nan),
    }
    if cfg.traffic is not None:
        row["traffic_vph_per_lane"] = _vph_per_lane(spec.scenario)
        # SUMO's own statistics output (outputs.statistics): mean time loss of the net's trips
        st = m.sumo.statistics if m is not None and m.sumo is not None else None
        row["traffic_sumo_mean_time_loss_s"] = (
            "" if st is None else (st.mean_time_loss_s if math.isfinite(st.mean_time_loss_s) else None))
    cells = _metric_cells(m)
    for key in RESULT_COLUMNS + (TRAFFIC_LATE_COLUMNS if cfg.traffic is not None else ()):
        if key not in row:
            row[key] = cells.get(key, "")
    return row


def _metric_cells(m) -> dict[str, Any]:
    """The table's cells of one run's metrics (values as in ``metrics.json``: NaN -> None, inf ->
    "inf"); a run that measured nothing has none, one that never started only its success."""
    if m is None:
        return {}
    if not m.started:
        return {"success": False, "n_steps": 0}
    j = json_float
    main, ego_rp = m.main_human, m.ego_replan
    cells: dict[str, Any] = {
        "success": bool(m.success), "collision": m.collision, "min_gap_m": j(m.min_gap_m), "min_ttc_s": j(m.min_ttc_s),
        "final_lead_m": j(main.final_lead_m) if main else None,
        "ego_replan_p95_ms": j(ego_rp.p95_ms) if ego_rp else None,
        "fallback_count": int(m.fallback_count), "n_steps": int(m.n_steps),
    }
    if m.safety is not None:
        cells["shield_interventions"] = m.shield_interventions
        cells["ego_caused_collisions"] = m.ego_caused_collisions
    if m.traffic is not None:
        td = traffic_to_json(m.traffic)
        cells.update({f"traffic_{k}": td[k] for k in TRAFFIC_FLAT_KEYS if k in td})
    cells.update(_scene_cells(m))
    return cells


def _scene_cells(m) -> dict[str, Any]:
    """The ego's :data:`SCENE_COLUMNS` cells (none when the ego did not plan; values as in
    ``metrics.json``'s ``scene`` section). Only traffic tables have these columns."""
    c = m.scene.of(m.ego_id) if m.scene is not None else None
    if c is None:
        return {}
    j = json_float
    return {"scene_ego_partner_share": j(c.partner_share), "scene_ego_partner_switches": c.partner_switches,
            "scene_ego_partner_acquired": c.partner_acquired, "scene_ego_partner_lost": c.partner_lost,
            "scene_ego_longest_partner_s": j(c.longest_partner_s), "scene_ego_others_mean": j(c.others_mean),
            "scene_ego_others_max": c.others_max}


def _vph_per_lane(scenario) -> float:
    """The background flows' rate per entry lane [veh/h/lane] (per-lane flows count once per
    lane; a flow without lanes is spread over the road's lanes at s = 0)."""
    lanes = scenario.road.lanes_at(0.0).n_lanes
    total = sum(f.vehs_per_hour * (len(f.lanes) if f.lanes is not None else 1) for f in scenario.config.traffic.flows)
    return total / lanes


def _prepare(spec: RunSpec, runs_dir: Path) -> Path:
    run_dir = runs_dir / spec.run_name
    run_dir.mkdir(parents=True, exist_ok=True)
    write_text_atomic(run_dir / "config.resolved.yaml", spec.scenario.resolved_yaml())
    return run_dir


def _finished(run_dir: Path) -> dict[str, Any] | None:
    path = run_dir / "result.json"
    if not path.is_file():
        return None
    try:
        result = json.loads(path.read_text())
        metrics_from_json(result.get("metrics") or {})  # kept only if its metrics read back
    except (json.JSONDecodeError, OSError, ValueError, AttributeError):
        return None
    return result if result.get("status") in _KEEP_ON_RESUME else None


def warm_up(sweep: Sweep, out_dir: Path) -> list[str]:
    """Build value tables and fill numba's cache once, before fan-out.

    Runs one 0.3 s episode per distinct (ego driver, human drivers) combination in a child process,
    so that concurrent workers never compile or build a table at the same time. Returns the
    combinations warmed.
    """
    from ..config import parse_scenario

    combos: dict[str, RunSpec] = {}
    for spec in sweep.runs:
        cfg = spec.scenario.config
        key = json.dumps([v.driver.model_dump(mode="json") for v in cfg.vehicles], sort_keys=True)
        combos.setdefault(key, spec)
    warm_root = out_dir / ".warmup"
    for spec in combos.values():
        data = spec.scenario.config.model_dump(mode="json")
        data["simulation"]["duration_s"] = min(0.3, data["simulation"]["duration_s"])
        data["outputs"] = {"plot": False, "fcd": False}
        sc = parse_scenario(data, spec.scenario.source)
        run_dir = warm_root / sc.run_name
        run_dir.mkdir(parents=True, exist_ok=True)
        write_text_atomic(run_dir / "config.resolved.yaml", sc.resolved_yaml())
        execute_run(run_dir, sweep.config.timeout_s, threads=None)
    return list(combos)


def _percentile(values: list[float], q: float) -> float:
    arr = np.array([v for v in values if isinstance(v, (int, float)) and math.isfinite(v)], dtype=float)
    return float(np.percentile(arr, q)) if arr.size else math.nan


def summarise(rows: Iterable[dict[str, Any]]) -> dict[str, Any]:
    """Per (ego driver × human driver, × density with traffic): runs, status counts, success rate,
    collisions (runs with one; and those the ego caused), min-TTC percentiles (finite values
    only), the worst replan p95 and the safety envelope's activity (runs in which it intervened,
    intervention steps in all). In groups with background traffic ``collisions`` and
    ``min_ttc_s_p5``/``_p50`` are the traffic figures (``headline_source: traffic``, see
    :func:`_traffic_summary`), since the listed pairs alone miss every background car."""
    groups: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        vph = r.get("traffic_vph_per_lane")
        at = f" @ {vph:g} veh/h/lane" if isinstance(vph, (int, float)) and not isinstance(vph, bool) else ""
        groups[f"{r['ego_driver']} vs {r['human_driver']}{at}"].append(r)
    out: dict[str, Any] = {}
    for key in sorted(groups):
        g = groups[key]
        done = [r for r in g if r["status"] == "ok"]
        ttc = [r["min_ttc_s"] for r in done if isinstance(r["min_ttc_s"], (int, float))]
        p95 = [r["ego_replan_p95_ms"] for r in done if isinstance(r["ego_replan_p95_ms"], (int, float))]
        out[key] = {
            "runs": len(g),
            **{s: sum(r["status"] == s for r in g) for s in STATUSES},
            "success_rate": (sum(bool(r["success"]) for r in done) / len(done)) if done else math.nan,
            "collisions": sum(bool(r["collision"]) for r in done),
            "min_ttc_s_p5": _percentile(ttc, 5),
            "min_ttc_s_p50": _percentile(ttc, 50),
            "replan_p95_ms_max": max([v for v in p95 if math.isfinite(v)], default=math.nan),
            "ego_caused_collisions": sum(_int(r.get("ego_caused_collisions")) for r in done),
            "runs_with_interventions": sum(_int(r.get("shield_interventions")) > 0 for r in done),
            "intervention_steps": sum(_int(r.get("shield_interventions")) for r in done),
            # share of the ego's decisions (steps minus the final observation) the envelope replaced
            "intervention_rate": _ratio(sum(_int(r.get("shield_interventions")) for r in done),
                                        sum(max(_int(r.get("n_steps")) - 1, 0) for r in done)),
        }
        if any(r.get("traffic_vph_per_lane") not in ("", None) for r in g):
            t = _traffic_summary(done)
            out[key].update(t)
            # With background traffic the listed-pair figures say nothing (there is often no listed
            # human at all): the headline collisions and min-TTC percentiles are the traffic ones --
            # runs with a collision between any two vehicles (ours or SUMO's), the ego's min TTC to
            # every car -- and ``headline_source`` says so. Two-car groups are unchanged.
            out[key]["collisions"] = sum(bool(r["collision"]) or _int(r.get("traffic_ego_collision_count")) > 0
                                         or _int(r.get("traffic_other_collision_count")) > 0 for r in done)
            out[key]["min_ttc_s_p5"] = t["traffic_ego_min_ttc_s_p5"]
            out[key]["min_ttc_s_p50"] = t["traffic_ego_min_ttc_s_p50"]
            out[key]["headline_source"] = "traffic"
            out[key].update(_scene_summary(done))
    return out


def _num(x: Any) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return math.nan if x != "inf" else math.inf
    return float(x)


def _traffic_summary(done: list[dict[str, Any]]) -> dict[str, Any]:
    """Traffic aggregates of a group's ok runs: collisions the ego was part of and others
    (attributed per run in its metrics.json), travel time over the target distance (runs that
    reached it), the ego's min TTC to any car (percentiles over runs; runs without a finite TTC
    count as +inf), hard-braking events caused, SUMO's insertion backlog."""
    travel = [_num(r.get("traffic_ego_travel_time_s")) for r in done]
    reached = [x for x in travel if math.isfinite(x)]
    ttc = np.array([_num(r.get("traffic_ego_min_ttc_s")) for r in done], dtype=float)
    ttc = ttc[~np.isnan(ttc)]
    return {
        "traffic_ego_collisions": sum(_int(r.get("traffic_ego_collision_count")) for r in done),
        "traffic_runs_with_ego_collision": sum(_int(r.get("traffic_ego_collision_count")) > 0 for r in done),
        "traffic_other_collisions": sum(_int(r.get("traffic_other_collision_count")) for r in done),
        "traffic_reached": len(reached),
        "traffic_travel_time_s_mean": float(np.mean(reached)) if reached else math.nan,
        "traffic_travel_time_s_p50": _percentile(reached, 50),
        # "lower": an order statistic, never an interpolation with a run's +inf (no TTC at all)
        "traffic_ego_min_ttc_s_p5": float(np.percentile(ttc, 5, method="lower")) if ttc.size else math.nan,
        "traffic_ego_min_ttc_s_p50": float(np.percentile(ttc, 50, method="lower")) if ttc.size else math.nan,
        "traffic_hard_braking_caused": sum(_int(r.get("traffic_hard_braking_caused")) for r in done),
        # of them, those whose chain of braking goes back to the ego; None when a run's results
        # predate the attribution (unknown there, so unknown in sum)
        "traffic_hard_braking_via_ego": (
            sum(_int(r.get("traffic_hard_braking_via_ego")) for r in done)
            if all(_is_count(r.get("traffic_hard_braking_via_ego")) for r in done) else None),
        "traffic_insertion_backlog_final_max": max((_int(r.get("traffic_insertion_backlog_final")) for r in done), default=0),
        "traffic_sumo_mean_time_loss_s_mean": _mean_finite(r.get("traffic_sumo_mean_time_loss_s") for r in done),
    }


def _scene_summary(done: list[dict[str, Any]]) -> dict[str, Any]:
    """The ego's partner choice over a traffic group's ok runs (the :data:`SCENE_COLUMNS` cells;
    runs without them, e.g. SUMO's ego, are left out): mean share of decisions with a partner,
    partner switches in all and at most in one run, the most others in any scene; None (NaN for
    the share) when no run of the group has them."""
    have = [r for r in done if r.get("scene_ego_partner_switches") not in ("", None)]
    if not have:  # not measured (SUMO's ego): unknown, not 0
        return {"scene_ego_runs": 0, "scene_ego_partner_share_mean": math.nan, "scene_ego_partner_switches": None,
                "scene_ego_partner_switches_max": None, "scene_ego_others_max": None}
    return {
        "scene_ego_runs": len(have),
        "scene_ego_partner_share_mean": _mean_finite(r.get("scene_ego_partner_share") for r in have),
        "scene_ego_partner_switches": sum(_int(r.get("scene_ego_partner_switches")) for r in have),
        "scene_ego_partner_switches_max": max(_int(r.get("scene_ego_partner_switches")) for r in have),
        "scene_ego_others_max": max(_int(r.get("scene_ego_others_max")) for r in have),
    }


def _mean_finite(values) -> float:
    xs = [_num(v) for v in values]
    xs = [x for x in xs if math.isfinite(x)]
    return float(np.mean(xs)) if xs else math.nan


def _is_count(x: Any) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _int(x: Any) -> int:
    """A count from a results row ('' or None when the run did not record it)."""
    return int(x) if isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) else 0


def _ratio(a: int, b: int) -> float:
    return a / b if b else math.nan


def table_columns(rows: Iterable[dict[str, Any]]) -> tuple[str, ...]:
    """The columns of ``results.csv`` for ``rows``: :data:`RESULT_COLUMNS`, then
    :data:`TRAFFIC_LATE_COLUMNS` when a row is of a run with background traffic."""
    traffic = any(r.get("traffic_vph_per_lane") not in ("", None) for r in rows)
    return RESULT_COLUMNS + (TRAFFIC_LATE_COLUMNS if traffic else ())


def _csv_text(rows: list[dict[str, Any]]) -> str:
    buf = io.StringIO()
    cols = table_columns(rows)
    w = csv.DictWriter(buf, fieldnames=cols, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in cols})
    return buf.getvalue()


def _progress(total: int, enabled: bool) -> Callable[[dict[str, Any]], None]:
    if enabled and sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=total, unit="run", dynamic_ncols=True)

        def tick(row: dict[str, Any]) -> None:
            bar.update(1)
            bar.set_postfix_str(f"{row['run_name']}: {row['status']}")
            if bar.n >= bar.total:
                bar.close()

        return tick
    state = {"n": 0, "t0": time.perf_counter()}

    def line(row: dict[str, Any]) -> None:
        state["n"] += 1
        el = time.perf_counter() - state["t0"]
        eta = el / state["n"] * (total - state["n"])
        if enabled:
            print(f"[{state['n']}/{total}] {row['run_name']}: {row['status']} "
                  f"({row['wall_s']:.1f} s; eta {eta:.0f} s)", file=sys.stderr, flush=True)

    return line


def run_batch(
    sweep: Sweep,
    out_dir: Path,
    *,
    workers: int = 1,
    backend: str = "local",
    resume: bool = False,
    ray_address: str | None = None,
    progress: bool = True,
    warm: bool = True,
) -> BatchResult:
    """Run every run of ``sweep`` into ``out_dir/runs/<run>/`` and write ``results.csv`` and
    ``summary.json``. ``workers`` child processes at a time (local) or Ray tasks (``backend="ray"``)."""
    if workers < 1:
        raise ValueError("workers must be >= 1")
    if backend not in ("local", "ray"):
        raise ValueError(f"backend must be 'local' or 'ray', got {backend!r}")
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    runs_dir = out_dir / "runs"
    out_dir.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out_dir / "sweep.resolved.yaml", _sweep_listing(sweep))

    todo: list[tuple[RunSpec, Path]] = []
    skipped = 0
    with RowStream(out_dir) as stream:
        # Rows are streamed as runs finish (results.jsonl); no run's result is kept after its row.
        for spec in sweep.runs:
            run_dir = _prepare(spec, runs_dir)
            done = _finished(run_dir) if resume else None
            if done is not None:
                stream.add(_row(spec, done))
                skipped += 1
            else:
                todo.append((spec, run_dir))

        if todo and warm:
            warm_up(Sweep(sweep.config, sweep.source, tuple(s for s, _ in todo), sweep.sweep_hash), out_dir)

        tick = _progress(len(todo), progress)

        def finished(spec: RunSpec, result: dict[str, Any]) -> None:
            row = _row(spec, result)
            stream.add(row)
            tick(row)

        timeout = sweep.config.timeout_s
        if backend == "local":
            _run_local(todo, workers, timeout, finished)
        else:
            from .ray_backend import run_ray

            run_ray(todo, workers, timeout, finished, ray_address)

    rows = read_rows(stream.path, [spec.index for spec in sweep.runs])
    summary = summarise(rows)
    write_text_atomic(out_dir / "results.csv", _csv_text(rows))
    write_json_atomic(out_dir / "summary.json", summary)
    return BatchResult(out_dir=out_dir, rows=tuple(rows), summary=summary,
                       wall_s=time.perf_counter() - t0, ran=len(todo), skipped=skipped)


def _sweep_listing(sweep: Sweep) -> str:
    import yaml

    data = {
        "sweep": sweep.config.model_dump(mode="json"),
        "sweep_hash": sweep.sweep_hash,
        "runs": [{"index": r.index, "run_name": r.run_name, "scenario": str(r.scenario_file),
                  "overrides": list(r.overrides)} for r in sweep.runs],
    }
    return f"# resolved from {sweep.source}\n" + yaml.safe_dump(data, sort_keys=False)


def _run_local(todo, workers, timeout, finished) -> None:
    from concurrent.futures import ThreadPoolExecutor, as_completed

    from ..sim.isolation import kill_group

    # Threads only wait on child processes; the work happens in the children, which run in
    # sessions of their own (a timeout kills the whole group), so an interrupted batch must kill
    # them itself.
    live: set[int] = set()
    pool = ThreadPoolExecutor(max_workers=workers)
    try:
        futures = {pool.submit(execute_run, run_dir, timeout, 1, live): spec for spec, run_dir in todo}
        for fut in as_completed(futures):
            spec = futures.pop(fut)
            finished(spec, fut.result())
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        for pid in list(live):
            kill_group(pid)
        raise
    pool.shutdown(wait=True)
