"""One prepared run folder, run in a child process of its own: the process-per-run isolation of
every batch, local or on Ray.

libsumo holds one simulation per process and a broken net or a native crash can kill a process,
so each run executes in a fresh ``python -m hgtp_sumo.runner.child_run RUN_DIR``. The caller has
written the run's ``config.resolved.yaml``; the child loads exactly that file (the resolved config
reproduces the run's hash), runs it with :func:`.run.run_scenario` and writes ``result.json``
atomically. :func:`execute_run` classifies the run (``ok``, ``failed``, ``crashed``, ``timeout``:
:mod:`.batch`); the child's process handling is :func:`hgtp_sumo.sim.isolation.run_child`.

The caller's side imports nothing of the package beyond that process handling, so that a process
that only hands runs to children (a Ray worker, :mod:`.ray_backend`) is up without loading the
configuration models, numpy or numba: the child loads them itself.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import time
from pathlib import Path
from typing import Any


# ------------------------------------------------------------------------------ child side
def _child_main(run_dir: Path) -> int:
    """Run the scenario in ``run_dir/config.resolved.yaml``; write ``result.json``. Exit 0."""
    import traceback

    from ..config import load_scenario
    from .run import run_scenario
    from .run_folder import metrics_to_json, write_json_atomic

    t0 = time.perf_counter()
    result: dict[str, Any]
    try:
        scenario = load_scenario(run_dir / "config.resolved.yaml")
        res = run_scenario(scenario, run_dir.parent)
        if res.run_dir.resolve() != run_dir.resolve():
            raise RuntimeError(f"resolved config names another run ({res.run_name})")
        result = {"status": "ok" if res.ok else "failed", "reason": res.reason, "metrics": metrics_to_json(res.metrics)}
    except Exception as exc:  # recorded, never lost: this is the child's whole job
        result = {
            "status": "failed",
            "reason": f"{type(exc).__name__}: {exc}".splitlines()[0][:500],
            "traceback": traceback.format_exc(),
            "metrics": {},
        }
    result["wall_s"] = time.perf_counter() - t0
    write_json_atomic(run_dir / "result.json", result)
    return 0


# ----------------------------------------------------------------------------- caller side
def _child_env(threads: int | None) -> dict[str, str]:
    env = dict(os.environ)
    if threads is not None:
        # The parallelism of a batch is across runs: one thread per numba kernel in each child.
        env.setdefault("NUMBA_NUM_THREADS", str(threads))
        env.setdefault("OMP_NUM_THREADS", str(threads))
    env.setdefault("MPLBACKEND", "Agg")
    return env


def execute_run(
    run_dir: Path | str, timeout_s: float, threads: int | None = 1, live: set[int] | None = None,
) -> dict[str, Any]:
    """Run one prepared run folder in a child process and return its classified result.

    ``threads`` caps numba/OpenMP threads in the child (None: the machine default). ``live``, if
    given, holds the child's pid while it runs, so that an interrupted batch can kill it. The
    child's process handling (its own session, signals held while it starts, its group killed on
    a timeout or an interruption) is :func:`hgtp_sumo.sim.isolation.run_child`."""
    from ..sim.isolation import run_child

    run_dir = Path(run_dir)
    (run_dir / "result.json").unlink(missing_ok=True)
    done = run_child([sys.executable, "-m", "hgtp_sumo.runner.child_run", str(run_dir)], timeout_s=timeout_s,
                     env=_child_env(threads), live=live, capture_stderr=True)
    if done.timed_out:
        return {"status": "timeout", "reason": f"exceeded timeout_s={timeout_s:g}", "metrics": {}, "wall_s": done.wall_s}
    result_file = run_dir / "result.json"
    if result_file.is_file():
        try:
            return json.loads(result_file.read_text())
        except json.JSONDecodeError:
            pass
    return {"status": "crashed", "reason": f"{done.describe()} {done.stderr_tail}".strip()[:500], "metrics": {},
            "wall_s": done.wall_s}


if __name__ == "__main__":  # the child entry point: python -m hgtp_sumo.runner.child_run RUN_DIR
    from ..sim.isolation import STOP_SIGNALS

    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)  # held by the parent while it started us
    if len(sys.argv) != 2:
        sys.exit("usage: python -m hgtp_sumo.runner.child_run RUN_DIR")
    raise SystemExit(_child_main(Path(sys.argv[1])))
