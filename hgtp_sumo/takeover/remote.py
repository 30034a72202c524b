"""A takeover as data, for a worker that does not see the driver's disk (a Ray cluster's node).

    driver ─► TakeoverPayload (the ego, the controller settings, the run's name, the user's files
              named by their paths relative to their common folder) + the files' bytes
    task   ─► writes the files into a temporary folder of its own (the same layout, so the
              configuration's relative references hold), plans the takeover there -- its run name
              must be the driver's: the name hashes the files' contents, never their paths -- runs
              it (and SUMO's own driver for it) in a child process of its own and returns
    driver ◄─ TakeoverOutcome (the takeover's row, every file of its run folder as bytes, the node
              and host it ran on); the driver writes the run folder, ``metrics.json`` last, so an
              interrupted sweep resumes as after a local one.

The files sent are those the configuration names (``.sumocfg``, net, route and additional files);
a file that one of those names in turn (an ``<include>``) is not sent, and SUMO on the worker says
it is missing (the takeover's row records it). Nothing here knows Ray:
:func:`hgtp_sumo.takeover.sample.run_takeovers` schedules these.
"""

from __future__ import annotations

import os
import socket
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..runner.run_folder import write_bytes_atomic


@dataclass(frozen=True)
class TakeoverPayload:
    """What a task receives for one takeover: ``files`` are the user's files by path relative to
    their common folder (their bytes travel beside, in the same order), ``sumocfg`` the
    configuration's; ``controller`` the settings (a :class:`~hgtp_sumo.config.controller.ControllerConfig`);
    ``timeout_s`` the takeover's wall-clock limit [s] (None: none)."""

    run_name: str
    ego_id: str
    controller: Any
    sumocfg: str
    files: tuple[str, ...]
    compare: bool
    timeout_s: float | None


@dataclass(frozen=True)
class TakeoverOutcome:
    """What a task returns: the takeover's ``row`` (:data:`hgtp_sumo.takeover.sample.COLUMNS`,
    its ``run`` still the task's folder), ``files`` (every file of its run folder, by path relative
    to it, as bytes) and where it ran (``node_id``: the cluster's node, "" outside one; ``host``)."""

    run_name: str
    row: dict[str, Any]
    files: dict[str, bytes]
    node_id: str
    host: str


def payload_files(plan) -> tuple[Path, list[Path]]:
    """The common folder of the files ``plan``'s configuration names, and those files (absolute)."""
    c = plan.sumocfg
    files = list(dict.fromkeys(Path(p).resolve() for p in (c.path, c.net, *c.route_files, *c.additional_files)))
    root = Path(os.path.commonpath([str(p.parent) for p in files]))
    return root, files


def make_payload(plan, compare: bool, timeout_s: float | None) -> tuple[TakeoverPayload, list[Path]]:
    """The payload of ``plan`` and the driver's files whose bytes go beside it (in its order)."""
    root, files = payload_files(plan)
    rel = tuple(str(p.relative_to(root)) for p in files)
    return (TakeoverPayload(plan.run_name, plan.ego_id, plan.controller, str(Path(plan.sumocfg.path).resolve().relative_to(root)),
                            rel, compare, timeout_s), files)


def execute_payload(payload: TakeoverPayload, blobs: tuple[bytes, ...], *, node_id: str = "") -> TakeoverOutcome:
    """On the worker: rebuild the user's files, run the takeover (module docstring), return its outcome."""
    from .attach import plan_attach
    from .sample import isolated_row

    with tempfile.TemporaryDirectory(prefix="hgtp_takeover_") as tmp:
        root = Path(tmp) / "in"
        for rel, data in zip(payload.files, blobs, strict=True):
            (root / rel).parent.mkdir(parents=True, exist_ok=True)
            (root / rel).write_bytes(data)
        out = Path(tmp) / "out"
        files: dict[str, bytes] = {}
        try:
            plan = plan_attach(root / payload.sumocfg, payload.controller, ego_id=payload.ego_id)
        except Exception as exc:  # the relocated configuration does not load: the row says why
            row = {"ego": payload.ego_id, "trip": f"error: {type(exc).__name__}: {exc}", "run": ""}
        else:
            if plan.run_name != payload.run_name:
                row = {"ego": payload.ego_id, "trip": f"error: the worker's copy of the files names the run "
                       f"'{plan.run_name}', the driver's '{payload.run_name}'", "run": ""}
            else:
                row = isolated_row(plan, out, payload.compare, payload.timeout_s)
                run_dir = out / plan.run_name
                if run_dir.is_dir():
                    files = {str(p.relative_to(run_dir)): p.read_bytes() for p in sorted(run_dir.rglob("*")) if p.is_file()}
    return TakeoverOutcome(payload.run_name, row, files, node_id, socket.gethostname())


def write_outcome(outcome: TakeoverOutcome, out_root: Path) -> dict[str, Any]:
    """On the driver: write the run folder of ``outcome`` under ``out_root`` (``metrics.json``
    last) and return its row, naming that folder."""
    run_dir = Path(out_root) / outcome.run_name
    last = [k for k in outcome.files if k == "metrics.json"]
    for rel in [k for k in outcome.files if k != "metrics.json"] + last:
        write_bytes_atomic(run_dir / rel, outcome.files[rel])
    row = dict(outcome.row)
    if outcome.files:
        row["run"] = str(run_dir)
    row["node_id"], row["host"] = outcome.node_id, outcome.host
    return row
