"""A run as data: what a task on another machine receives and what it sends back.

A worker of a cluster does not see the driver's disk, so a remote run crosses as values only:

    driver ─► RunPayload (resolved scenario YAML text with its input files named, never located;
              overrides and seed for the record) + the input files' bytes (the SUMO net, route files)
    task   ─► writes them into a folder of its own (a temporary folder on its machine), runs the run
              there in a child process exactly as the local backend does (:func:`.child_run.execute_run`)
              and returns
    driver ◄─ RunOutcome (the run's classified result, every file of its run folder as bytes, the
              node and host it ran on); the driver writes the run folder (atomically, ``result.json``
              last, so an interrupted batch resumes as after a local run)

The run's name is its config hash, which covers the net's and route files' *contents* (not their
paths), so the task's run of the relocated configuration has the driver's run name; the child
checks that it does. Nothing here knows Ray: :mod:`.ray_backend` schedules these. The task's side
(:func:`execute_payload`) imports only the child's process handling: the configuration models,
numpy and numba are loaded by each run's child, never by the process that hands runs out.
"""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

if TYPE_CHECKING:
    from ..config.sweep import RunSpec

#: Files of a run folder that the driver writes itself rather than take from the task: the
#: resolved config (the driver's, naming its own paths), the result (returned as data) and SUMO's
#: replay configuration (it names the net's path on the machine that ran the run).
DRIVER_FILES = frozenset({"config.resolved.yaml", "result.json", "replay.sumocfg"})


@dataclass(frozen=True)
class RunInput:
    """One input file of a run: the config key that names it (``road.net``,
    ``traffic.route_files.<i>``), its file name (no folder) and where it is on the driver
    (``source``, read by the driver only; never sent)."""

    key: str
    name: str
    source: Path = field(compare=False, repr=False)


@dataclass(frozen=True)
class RunPayload:
    """What a task receives for one run: ``config_yaml`` is the run's resolved scenario with every
    input file replaced by its name (no folder), ``inputs`` lists them (keys and names; their bytes
    travel beside the payload, in the same order), ``timeout_s`` the run's wall-clock limit [s].
    ``overrides`` and ``seed`` say how the sweep derived the run (already applied in the YAML)."""

    index: int
    run_name: str
    config_yaml: str
    inputs: tuple[tuple[str, str], ...]
    overrides: tuple[str, ...]
    seed: int
    timeout_s: float


@dataclass(frozen=True)
class RunOutcome:
    """What a task returns for one run: the classified ``result`` (what ``result.json`` holds,
    :func:`.child_run.execute_run`), ``files`` (every file of the run folder but :data:`DRIVER_FILES`,
    by path relative to it, as bytes), and where it ran (``node_id``: the cluster's node id, ""
    outside a cluster; ``host``; ``pid`` of the task's process)."""

    index: int
    run_name: str
    result: dict[str, Any]
    files: dict[str, bytes]
    node_id: str
    host: str
    pid: int


def run_inputs(spec: RunSpec) -> tuple[RunInput, ...]:
    """The input files of ``spec``'s run: the net, then the traffic's route files in order."""
    cfg = spec.scenario.config
    out = [RunInput("road.net", Path(cfg.road.net).name, Path(cfg.road.net))]
    if cfg.traffic is not None:
        out += [RunInput(f"traffic.route_files.{i}", Path(p).name, Path(p)) for i, p in enumerate(cfg.traffic.route_files)]
    return tuple(out)


def make_payload(spec: RunSpec, timeout_s: float) -> RunPayload:
    """The payload of ``spec``'s run: its resolved config as YAML text with the input files named
    by file name only (the header naming the source file is left out), so that no path of the
    driver's machine is in it."""
    data = yaml.safe_load(spec.scenario.resolved_yaml())
    inputs = run_inputs(spec)
    for inp in inputs:
        _set(data, inp.key, inp.name)
    return RunPayload(index=spec.index, run_name=spec.run_name, config_yaml=yaml.safe_dump(data, sort_keys=False),
                      inputs=tuple((i.key, i.name) for i in inputs), overrides=tuple(spec.overrides), seed=spec.seed,
                      timeout_s=float(timeout_s))


def _set(data: dict, dotted: str, value: str) -> None:
    *parents, last = dotted.split(".")
    node: Any = data
    for part in parents:
        node = node[int(part)] if isinstance(node, list) else node[part]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


def execute_payload(payload: RunPayload, blobs: tuple[bytes, ...], *, node_id: str = "", threads: int | None = 1) -> RunOutcome:
    """Run ``payload`` (its input files' bytes ``blobs``, in ``payload.inputs`` order) in a fresh
    temporary folder of this machine and return the :class:`RunOutcome`; the folder is removed.
    ``node_id`` is recorded as given (the scheduler knows it)."""
    import os
    import socket

    from .child_run import execute_run

    if len(blobs) != len(payload.inputs):
        raise ValueError(f"{payload.run_name}: {len(payload.inputs)} input files named, {len(blobs)} sent")
    root = Path(tempfile.mkdtemp(prefix="hgtp-run-"))
    try:
        data = yaml.safe_load(payload.config_yaml)
        for i, ((key, name), blob) in enumerate(zip(payload.inputs, blobs)):
            local = root / "inputs" / str(i) / name
            local.parent.mkdir(parents=True)
            local.write_bytes(blob)
            _set(data, key, str(local))
        run_dir = root / payload.run_name
        run_dir.mkdir()
        (run_dir / "config.resolved.yaml").write_text(
            f"# run {payload.run_name}, inputs in {root / 'inputs'}\n" + yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
        result = execute_run(run_dir, payload.timeout_s, threads)
        files = {p.relative_to(run_dir).as_posix(): p.read_bytes() for p in sorted(run_dir.rglob("*"))
                 if p.is_file() and p.relative_to(run_dir).as_posix() not in DRIVER_FILES}
    finally:
        shutil.rmtree(root, ignore_errors=True)
    result = {**result, "node_id": node_id, "host": socket.gethostname()}
    return RunOutcome(index=payload.index, run_name=payload.run_name, result=result, files=files, node_id=node_id,
                      host=result["host"], pid=os.getpid())


def write_outcome(outcome: RunOutcome, spec: RunSpec, run_dir: Path) -> dict[str, Any]:
    """Write ``outcome``'s files into the driver's ``run_dir`` (each atomically; SUMO's replay
    configuration remade for the driver's net; ``result.json`` last) and return its result."""
    from .run import replay_config
    from .run_folder import write_bytes_atomic, write_json_atomic

    for rel, blob in outcome.files.items():
        write_bytes_atomic(run_dir / rel, blob)
    if spec.scenario.config.outputs.fcd and (run_dir / "fcd.xml").is_file():
        write_bytes_atomic(run_dir / "replay.sumocfg", replay_config(spec.scenario).encode("utf-8"))
    write_json_atomic(run_dir / "result.json", outcome.result)
    return outcome.result
