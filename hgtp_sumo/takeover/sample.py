"""``attach CFG --ego-sample N``: N takeovers of one configuration as one batch, one table per net.

The egos are every ``k``-th departing vehicle of the configuration's route files
(:func:`hgtp_sumo.config.sumocfg.sample_egos`). Each takeover runs in its own ``spawn`` child
process, one after the other (libsumo holds one simulation per process, and a crash of one
takeover cannot end the batch); with ``compare`` each also runs SUMO's own driver for its ego
(:mod:`hgtp_sumo.takeover.compare`). Resumable: a takeover whose run folder already holds its
``metrics.json`` (and ``compare.json`` with ``compare``) is read, not run again -- the run folder's
name is the hash of the files, the settings and the ego.

Written into ``out_root``: ``sample-<config>.csv`` (one row per takeover) and
``sample-<config>.json`` (the rows and the summary of the net: takeovers, ``takeovers_ok``,
``stalls``, ``collisions``, ``offroad``, ``left_route``, hard braking caused, the trip-time ratio
against SUMO's own driver, median and max).
"""

from __future__ import annotations

import csv
import io
import json
import math
import statistics
from pathlib import Path
from typing import Any

from ..runner.run_folder import write_text_atomic

COLUMNS = ("ego", "trip", "trip_time_s", "sumo_trip_time_s", "trip_time_ratio", "time_loss_s", "sumo_time_loss_s",
           "min_ttc_s", "sumo_min_ttc_s", "hard_braking_caused", "sumo_hard_braking_caused", "offroad_steps", "run")


def _one(plan, out_root: str, compare: bool, result_path: str) -> None:
    """In the child: one takeover (and SUMO's own driver for it), its row written to ``result_path``."""
    try:
        from .attach import attach_run
        from .compare import sumo_driver_trip, write_compare

        res = attach_run(plan, Path(out_root))
        trip = res.metrics.extra.get("trip") or {"reason": "not_taken_over", "detail": res.reason}
        own = None
        if compare and res.metrics.extra.get("ego_id"):
            own = sumo_driver_trip(plan, res.run_dir, res.metrics.extra["ego_id"])
            if "error" not in own:
                write_compare(res.run_dir, trip, own)
        out = _row(plan.ego_id, res.run_dir, trip, own)
    except Exception as exc:  # recorded as the takeover's row
        out = {"ego": plan.ego_id, "trip": f"error: {type(exc).__name__}: {exc}", "run": ""}
    Path(result_path).write_text(json.dumps(out), encoding="utf-8")


def _row(ego: str, run_dir: Path, trip: dict[str, Any], own: dict[str, Any] | None) -> dict[str, Any]:
    own = own if own and "error" not in own else {}
    t, s = trip.get("trip_time_s"), own.get("trip_time_s")
    return {
        "ego": ego, "trip": trip.get("reason") or "ok", "trip_time_s": t, "sumo_trip_time_s": s,
        "trip_time_ratio": (t / s) if (t and s) else None, "time_loss_s": trip.get("time_loss_s"),
        "sumo_time_loss_s": own.get("time_loss_s"), "min_ttc_s": trip.get("min_ttc_s"),
        "sumo_min_ttc_s": own.get("min_ttc_s"), "hard_braking_caused": trip.get("hard_braking_caused"),
        "sumo_hard_braking_caused": own.get("hard_braking_caused"), "offroad_steps": trip.get("sumo_offroad_steps"),
        "run": str(run_dir), "detail": trip.get("detail") or "",
    }


def _resumed(plan, out_root: Path, compare: bool) -> dict[str, Any] | None:
    run_dir = out_root / plan.run_name
    m, c = run_dir / "metrics.json", run_dir / "compare.json"
    if not m.is_file() or (compare and not c.is_file()):
        return None
    metrics = json.loads(m.read_text(encoding="utf-8"))
    trip = metrics.get("trip") or {"reason": "not_taken_over", "detail": metrics.get("reason")}
    own = json.loads(c.read_text(encoding="utf-8"))["sumo_driver"] if compare else None
    return _row(plan.ego_id, run_dir, trip, own)


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The net's figures over its takeovers (module docstring)."""
    ratios = [r["trip_time_ratio"] for r in rows if isinstance(r.get("trip_time_ratio"), (int, float))]
    return {
        "takeovers": len(rows),
        "not_taken_over": sum(r["trip"] == "not_taken_over" for r in rows),
        "takeovers_ok": sum(r["trip"] == "ok" for r in rows),
        "stalls": sum(r["trip"] == "stalled" for r in rows),
        "collisions": sum(r["trip"] == "collision" for r in rows),
        "offroad": sum(r["trip"] == "offroad" for r in rows),
        "left_route": sum(r["trip"] == "left_route" for r in rows),
        "hard_braking_caused": sum(int(r.get("hard_braking_caused") or 0) for r in rows),
        "trip_time_ratio_vs_sumo_median": statistics.median(ratios) if ratios else None,
        "trip_time_ratio_vs_sumo_max": max(ratios) if ratios else None,
    }


def _fmt(v: Any) -> str:
    if v is None:
        return "n/a"
    if isinstance(v, float):
        return f"{v:.3g}" if math.isfinite(v) else str(v)
    return str(v)


def table_lines(rows: list[dict[str, Any]], summary: dict[str, Any], net: str) -> list[str]:
    """The net's table (one line per takeover) and its summary as ``name: value`` lines."""
    cols = COLUMNS[:-1]
    lines = [f"net: {net}", "  ".join(f"{c:>14s}" for c in cols)]
    lines += ["  ".join(f"{_fmt(r.get(c)):>14s}" for c in cols) for r in rows]
    lines += [f"{k}: {_fmt(v)}" for k, v in summary.items()]
    return lines


def run_sample(sumocfg: str | Path, controller, n: int, out_root: str | Path, *, compare: bool = False,
               timeout_s: float | None = None) -> tuple[list[dict[str, Any]], dict[str, Any], Path]:
    """``n`` takeovers of ``sumocfg`` (module docstring); returns the rows, the summary and the
    ``.json`` written. Bad input (the configuration, ``n`` larger than the vehicles that depart)
    raises ``ConfigError`` before any simulation starts."""
    import multiprocessing as mp

    from ..config.sumocfg import load_sumocfg, sample_egos
    from .attach import plan_attach

    out = Path(out_root).resolve()
    cfg = load_sumocfg(sumocfg)
    egos = sample_egos(cfg, n)
    plans = [plan_attach(sumocfg, controller, ego_id=e) for e in egos]
    out.mkdir(parents=True, exist_ok=True)
    rows: list[dict[str, Any]] = []
    ctx = mp.get_context("spawn")
    for plan in plans:
        row = _resumed(plan, out, compare)
        if row is None:
            result = out / f".sample-{plan.run_name}.json"
            result.unlink(missing_ok=True)
            proc = ctx.Process(target=_one, args=(plan, str(out), compare, str(result)))
            proc.start()
            proc.join(timeout_s)
            if proc.is_alive():
                proc.kill()
                proc.join()
            if result.is_file():
                row = json.loads(result.read_text(encoding="utf-8"))
                result.unlink()
            else:
                row = {"ego": plan.ego_id, "trip": f"error: the takeover's process ended with exit code {proc.exitcode}",
                       "run": str(out / plan.run_name)}
        rows.append(row)
    summary = summarise(rows)
    stem = cfg.path.stem
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(COLUMNS), extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({c: ("" if r.get(c) is None else r.get(c)) for c in COLUMNS})
    write_text_atomic(out / f"sample-{stem}.csv", buf.getvalue())
    path = out / f"sample-{stem}.json"
    write_text_atomic(path, json.dumps({"sumocfg": str(cfg.path), "net": str(cfg.net), "egos": egos, "rows": rows,
                                        "summary": summary}, indent=2) + "\n")
    return rows, summary, path
