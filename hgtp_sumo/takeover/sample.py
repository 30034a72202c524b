"""``attach CFG --ego-sample N``: N takeovers of one configuration as one batch, one table per net.

The egos are every ``k``-th departing vehicle of the configuration's route files
(:func:`hgtp_sumo.config.sumocfg.sample_egos`). Each takeover runs in a child process of its own
(:func:`hgtp_sumo.sim.isolation.run_isolated`: libsumo holds one simulation per process, and a
crash of one takeover cannot end the batch), ``workers`` at a time; with ``compare`` each also
runs SUMO's own driver for its ego (:mod:`hgtp_sumo.takeover.compare`). With ``backend="ray"``
each takeover is a Ray task that gets the user's files as data and returns its run folder as data
(:mod:`hgtp_sumo.takeover.remote`): the cluster's nodes need no shared disk. Resumable: a takeover
whose run folder already holds its ``metrics.json`` (and ``compare.json`` with ``compare``) is
read, not run again -- the run folder's name is the hash of the files, the settings and the ego.
The rows keep the order of the egos, whatever order the takeovers finish in.

Written into ``out_root``: ``sample-<config>.csv`` (one row per takeover) and
``sample-<config>.json`` (the rows and the summary of the net: takeovers, ``takeovers_ok``,
``stalls``, ``collisions``, ``offroad``, ``left_route``, hard braking caused, the trip-time ratio
against SUMO's own driver, median and max, and ``envelope_rate``: the share of all controlled
steps of the takeovers at which the safety envelope replaced the command).

:func:`run_takeovers` runs the same batch for a given list of egos (``hgtp-sumo bench realworld``).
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
           "min_ttc_s", "sumo_min_ttc_s", "hard_braking_caused", "sumo_hard_braking_caused", "offroad_steps",
           "envelope_steps", "controlled_steps", "run")


def _envelope(run_dir: Path) -> tuple[int | None, int | None]:
    """(steps the envelope replaced the command, controlled steps) of the run's ``metrics.json``."""
    path = Path(run_dir) / "metrics.json"
    if not path.is_file():
        return None, None
    m = json.loads(path.read_text(encoding="utf-8"))
    return m.get("shield_interventions"), m.get("n_steps")


def takeover_row(plan, out_root: str, compare: bool) -> dict[str, Any]:
    """In the takeover's own process: the takeover (and SUMO's own driver for it) into
    ``out_root``; its row. An exception is the row's ``trip`` (``error: ...``), never lost."""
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
        return _row(plan.ego_id, res.run_dir, trip, own)
    except Exception as exc:  # recorded as the takeover's row
        return {"ego": plan.ego_id, "trip": f"error: {type(exc).__name__}: {exc}", "run": ""}


def isolated_row(plan, out_root: Path, compare: bool, timeout_s: float | None) -> dict[str, Any]:
    """:func:`takeover_row` in a child process of its own, at most ``timeout_s`` [s]; a child that
    crashed or ran over is the row's ``trip`` (``error: ...``)."""
    from ..sim.isolation import run_isolated

    done = run_isolated(takeover_row, plan, str(out_root), compare, timeout_s=timeout_s)
    if done.ok:
        return done.value
    return {"ego": plan.ego_id, "trip": f"error: the takeover: {done.fault.reason}", "run": str(Path(out_root) / plan.run_name)}


def _row(ego: str, run_dir: Path, trip: dict[str, Any], own: dict[str, Any] | None) -> dict[str, Any]:
    own = own if own and "error" not in own else {}
    t, s = trip.get("trip_time_s"), own.get("trip_time_s")
    env, steps = _envelope(run_dir)
    return {
        "ego": ego, "trip": trip.get("reason") or "ok", "trip_time_s": t, "sumo_trip_time_s": s,
        "trip_time_ratio": (t / s) if (t and s) else None, "time_loss_s": trip.get("time_loss_s"),
        "sumo_time_loss_s": own.get("time_loss_s"), "min_ttc_s": trip.get("min_ttc_s"),
        "sumo_min_ttc_s": own.get("min_ttc_s"), "hard_braking_caused": trip.get("hard_braking_caused"),
        "sumo_hard_braking_caused": own.get("hard_braking_caused"), "offroad_steps": trip.get("sumo_offroad_steps"),
        "envelope_steps": env, "controlled_steps": steps, "run": str(run_dir), "detail": trip.get("detail") or "",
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
    env = sum(int(r.get("envelope_steps") or 0) for r in rows)
    steps = sum(int(r.get("controlled_steps") or 0) for r in rows)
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
        "envelope_rate": env / steps if steps else None,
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
               timeout_s: float | None = None, workers: int = 1, backend: str = "local",
               ray_address: str | None = None) -> tuple[list[dict[str, Any]], dict[str, Any], Path]:
    """``n`` takeovers of ``sumocfg`` (module docstring); returns the rows, the summary and the
    ``.json`` written. Bad input (the configuration, ``n`` larger than the vehicles that depart)
    raises ``ConfigError`` before any simulation starts."""
    from ..config.sumocfg import load_sumocfg, sample_egos

    cfg = load_sumocfg(sumocfg)
    return run_takeovers(sumocfg, controller, sample_egos(cfg, n), out_root, compare=compare, timeout_s=timeout_s,
                         workers=workers, backend=backend, ray_address=ray_address)


def _run_local(plans: list, out: Path, compare: bool, timeout_s: float | None, workers: int) -> list[dict[str, Any]]:
    """The rows of ``plans``, ``workers`` takeovers at a time, each in a process of its own."""
    from concurrent.futures import ThreadPoolExecutor

    if workers <= 1 or len(plans) <= 1:
        return [isolated_row(p, out, compare, timeout_s) for p in plans]
    with ThreadPoolExecutor(max_workers=workers) as pool:  # the threads only wait for the processes
        return list(pool.map(lambda p: isolated_row(p, out, compare, timeout_s), plans))


def _ray_task(payload, *blobs: bytes):
    """The Ray task of one takeover (Ray resolves the file references passed)."""
    import ray

    from .remote import execute_payload

    return execute_payload(payload, blobs, node_id=ray.get_runtime_context().get_node_id())


def _run_ray(plans: list, out: Path, compare: bool, timeout_s: float | None, workers: int,
             address: str | None) -> list[dict[str, Any]]:
    """The rows of ``plans`` as Ray tasks (module docstring); each run folder is written on the driver."""
    from ..runner.ray_backend import ray_instance
    from .remote import make_payload, write_outcome

    with ray_instance(workers, address) as ray:
        remote = ray.remote(num_cpus=1, max_retries=0)(_ray_task)
        blobs: dict[Path, Any] = {}  # each user file put once for the whole sweep
        refs = []
        for plan in plans:
            payload, files = make_payload(plan, compare, timeout_s)
            for f in files:
                if f not in blobs:
                    blobs[f] = ray.put(f.read_bytes())
            refs.append(remote.remote(payload, *(blobs[f] for f in files)))
        rows = []
        try:
            for plan, ref in zip(plans, refs):
                try:
                    rows.append(write_outcome(ray.get(ref), out))
                except (ray.exceptions.RayError, OSError) as exc:  # the task died (its node lost, ...)
                    rows.append({"ego": plan.ego_id, "trip": f"error: the Ray task: {type(exc).__name__}: {exc}",
                                 "run": str(out / plan.run_name)})
        except BaseException:  # interrupted: nothing is left running on the cluster
            for ref in refs:
                ray.cancel(ref)
            raise
        return rows


def run_takeovers(sumocfg: str | Path, controller, egos: list[str], out_root: str | Path, *, compare: bool = False,
                  timeout_s: float | None = None, workers: int = 1, backend: str = "local",
                  ray_address: str | None = None) -> tuple[list[dict[str, Any]], dict[str, Any], Path]:
    """The takeovers of ``egos`` of ``sumocfg`` as one batch (module docstring): ``workers`` at a
    time, on this machine (``backend="local"``) or as Ray tasks (``"ray"``, on the cluster at
    ``ray_address``, default a local Ray instance); returns the rows, the summary and the
    ``.json`` written."""
    from ..config.sumocfg import load_sumocfg
    from .attach import plan_attach

    if backend not in ("local", "ray"):
        raise ValueError(f"backend: expected 'local' or 'ray', got {backend!r}")
    out = Path(out_root).resolve()
    cfg = load_sumocfg(sumocfg)
    plans = [plan_attach(sumocfg, controller, ego_id=e) for e in egos]
    out.mkdir(parents=True, exist_ok=True)
    resumed = {p.run_name: _resumed(p, out, compare) for p in plans}
    todo = [p for p in plans if resumed[p.run_name] is None]
    if backend == "ray" and todo:
        done = _run_ray(todo, out, compare, timeout_s, workers, ray_address)
    else:
        done = _run_local(todo, out, compare, timeout_s, workers)
    new = {p.run_name: row for p, row in zip(todo, done)}
    rows: list[dict[str, Any]] = [resumed[p.run_name] or new[p.run_name] for p in plans]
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
