"""Batches on Ray: one task per run, every run crossing as data (:mod:`.remote`), no shared disk.

The driver puts each distinct input file (a net, a route file) into Ray's object store once and
passes its reference beside every payload that uses it; a task runs its payload in a temporary
folder of its node and returns a :class:`~.remote.RunOutcome`, which the driver writes into the
run folder. At most a few tasks per CPU of the cluster are in flight, so the driver holds a
bounded number of outcomes whatever the batch's size. ``max_retries=0``: a run that crashes its
worker is recorded as crashed, never blindly run again. With ``address`` the driver joins that
cluster (``ray start --head`` elsewhere, any number of ``ray start --address``); without it, a
local Ray with ``workers`` CPUs is started for the batch and stopped after it. A worker process runs
task after task of the batch; what it imports to run one (this module, :mod:`.remote`,
:mod:`.child_run`) leaves the configuration models, numpy and numba to each run's child, which
loads them anyway, so a worker starts its first run without loading them first.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

from .remote import RunOutcome, RunPayload, execute_payload, make_payload, run_inputs, write_outcome

if TYPE_CHECKING:
    from ..config.sweep import RunSpec

#: The batch's job on a local instance: its workers (and so every run's child) at the driver's
#: priority, as the local backend's children are. Ray's default lowers workers to niceness 15,
#: under every other process of the machine, so a local Ray batch gave its CPUs away to any other
#: load. A cluster at an address keeps its own setting.
LOCAL_RUNTIME_ENV = {"env_vars": {"RAY_worker_niceness": "0"}}

#: Tasks in flight per CPU of the cluster (enough to keep every CPU busy while outcomes are written).
INFLIGHT_PER_CPU = 2


def _task(payload: RunPayload, *blobs: bytes) -> RunOutcome:
    """The Ray task: ``blobs`` are the input files' bytes (Ray resolves the references passed)."""
    import ray

    return execute_payload(payload, blobs, node_id=ray.get_runtime_context().get_node_id())


@contextmanager
def ray_instance(workers: int, address: str | None):
    """Ray, initialised for one batch: joined to the cluster at ``address``, or a new local
    instance of ``workers`` CPUs -- ``address="local"``: without an address Ray would join the
    latest cluster a ``ray start`` left on this machine (or ``$RAY_ADDRESS``'s); its tasks run at
    the driver's priority (:data:`LOCAL_RUNTIME_ENV`). Shut down after
    the batch if it was started here (a caller's own ``ray.init`` is kept). Yields the ``ray``
    module; ``ConfigError`` when Ray is not installed."""
    try:
        import ray
    except ImportError:
        from ..config import ConfigError

        raise ConfigError("--backend", "ray", "Ray is not installed: pip install 'hgtp_sumo[ray]'") from None
    started = False
    if not ray.is_initialized():
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
        if address:
            kwargs["address"] = address
        else:
            kwargs.update({"address": "local", "num_cpus": max(workers, 1), "runtime_env": LOCAL_RUNTIME_ENV})
        ray.init(**kwargs)
        started = True
    try:
        yield ray
    finally:
        if started:
            ray.shutdown()


def run_ray(todo: list[tuple[RunSpec, Path]], workers: int, timeout_s: float,
            done: Callable[[RunSpec, dict[str, Any]], None], address: str | None) -> None:
    """Run every ``(spec, run_dir)`` of ``todo`` as a Ray task; ``done(spec, result)`` is called on
    the driver for each, in completion order, after its run folder is written."""
    with ray_instance(workers, address) as ray:
        remote = ray.remote(num_cpus=1, max_retries=0)(_task)
        cpus = int(ray.cluster_resources().get("CPU", workers))
        window = max(INFLIGHT_PER_CPU * max(cpus, workers), 1)
        blobs: dict[Path, Any] = {}  # input file -> its object ref, put once per batch

        def submit(spec: RunSpec):
            refs = []
            for inp in run_inputs(spec):
                if inp.source not in blobs:
                    blobs[inp.source] = ray.put(inp.source.read_bytes())
                refs.append(blobs[inp.source])
            return remote.remote(make_payload(spec, timeout_s), *refs)

        queue = iter(todo)
        pending: dict[Any, tuple[RunSpec, Path]] = {}
        for item in queue:
            pending[submit(item[0])] = item
            if len(pending) >= window:
                break
        try:
            _drain(ray, pending, queue, submit, done)
        except BaseException:
            # an interrupted batch leaves nothing running on the cluster: a waiting task never
            # starts, a running one gets KeyboardInterrupt and kills its run's child (execute_run)
            for ref in pending:
                ray.cancel(ref)
            raise


def _drain(ray, pending, queue, submit, done) -> None:
    """Wait for the tasks in ``pending``, write each outcome and submit the next run of ``queue``."""
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        for ref in ready:
            spec, run_dir = pending.pop(ref)
            try:
                result = write_outcome(ray.get(ref), spec, run_dir)
            except Exception as exc:  # the task itself died (worker lost)
                result = {"status": "crashed", "reason": f"ray task failed: {type(exc).__name__}",
                          "metrics": {}, "wall_s": math.nan}
            del ref
            done(spec, result)
            nxt = next(queue, None)
            if nxt is not None:
                pending[submit(nxt[0])] = nxt
