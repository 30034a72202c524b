"""A simulation job in a child process of its own: whatever happens to that process -- a native
crash inside SUMO, a hang, state libsumo leaks into its process -- ends with it, never with the
caller.

libsumo runs SUMO inside the calling process: a segmentation fault in SUMO kills the caller, and
SUMO's process-wide state outlives a closed simulation (:mod:`hgtp_sumo.sim.leftovers`). A job run
here starts in a fresh ``python -m hgtp_sumo.sim.isolation`` child (the caller's ``sys.path``
and environment; no simulation inherited, as a fork would) and hands back its result, or
a :class:`ChildFault`: killed by a signal (with its number), exited without a result, or over
its time limit (then its whole process group is killed). An exception the job raises is raised
again in the caller, with the child's traceback as a note. Ctrl-C in the caller interrupts the
job as well (SIGINT, then SIGKILL after :data:`_INTERRUPT_GRACE_S`).

:func:`run_child` is the process handling itself, shared with the batch runner
(:mod:`hgtp_sumo.runner.batch`): the child runs in a session of its own, Ctrl-C / SIGTERM are held while
it starts (a signal between the fork and ``Popen`` returning would leave a child nobody kills)
and the child unblocks them first thing; a timeout or an interruption of the caller kills the
child's process group.

Cost: the child's own imports (about 0.3-1 s for the package, plus numba's cached kernels and the
value tables the job loads); nothing else.
"""

from __future__ import annotations

import os
import pickle
import signal
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Generic, TypeVar

T = TypeVar("T")

#: The signals an interrupted caller stops on, held while a child starts (:func:`run_child`).
STOP_SIGNALS = {signal.SIGINT, signal.SIGTERM}


def signal_name(signum: int) -> str:
    """``SIGSEGV`` for 11, ``signal 99`` for a number without a name."""
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


@dataclass(frozen=True)
class ChildExit:
    """How a child process ended: ``returncode`` (negative: killed by that signal), the last
    line of its stderr when it was captured, ``timed_out`` (then its group was killed) and its
    wall time [s]."""

    returncode: int
    stderr_tail: str
    timed_out: bool
    wall_s: float

    @property
    def signal(self) -> int | None:
        """The signal that killed the child, None when it exited."""
        return -self.returncode if self.returncode < 0 else None

    def describe(self) -> str:
        """``killed by signal SIGSEGV`` or ``exited with status N``."""
        sig = self.signal
        return f"killed by signal {signal_name(sig)}" if sig is not None else f"exited with status {self.returncode}"


def kill_group(pid: int) -> None:
    """SIGKILL the process group of ``pid`` (a child started by :func:`run_child`)."""
    try:
        os.killpg(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass  # already gone


def _stop(proc: subprocess.Popen, grace_s: float) -> None:
    """End ``proc``'s process group: SIGINT first when ``grace_s`` > 0 (the child unwinds as
    KeyboardInterrupt and stops what it started itself, e.g. a batch's runs), SIGKILL after
    ``grace_s`` [s] or at once."""
    try:
        if grace_s > 0.0:
            try:
                os.killpg(proc.pid, signal.SIGINT)
                proc.wait(timeout=grace_s)
            except (ProcessLookupError, subprocess.TimeoutExpired):
                pass
    finally:
        kill_group(proc.pid)
        proc.wait()


def run_child(argv: list[str], *, timeout_s: float | None = None, env: dict[str, str] | None = None,
              live: set[int] | None = None, capture_stderr: bool = False, keep_stdout: bool = False,
              interrupt_grace_s: float = 0.0) -> ChildExit:
    """Run ``argv`` (a Python child that unblocks :data:`STOP_SIGNALS` first thing) in a session
    of its own and wait for it, at most ``timeout_s`` [s] (None: no limit; over it, the group is
    killed). Its stdout is discarded unless ``keep_stdout``, its stderr is the caller's unless
    ``capture_stderr``. ``live``, if given, holds the child's pid while it runs (so that an
    interrupted caller waiting in other threads can kill it). The caller's KeyboardInterrupt (or
    any exception) while waiting ends the child's group -- SIGINT and up to
    ``interrupt_grace_s`` [s] to unwind, then SIGKILL -- and propagates."""
    t0 = time.perf_counter()
    proc = None
    err = b""
    # held in the main thread only, where Python handles signals
    held = threading.current_thread() is threading.main_thread()
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS) if held else None
    try:
        proc = subprocess.Popen(argv, stdout=None if keep_stdout else subprocess.DEVNULL,
                                stderr=subprocess.PIPE if capture_stderr else None, env=env, start_new_session=True)
        if live is not None:
            live.add(proc.pid)
        if held:
            held = False
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # a held signal is raised here, in the try
        _, err = proc.communicate(timeout=timeout_s)
        timed_out = False
    except subprocess.TimeoutExpired:
        kill_group(proc.pid)
        _, err = proc.communicate()
        timed_out = True
    except BaseException:
        if proc is not None:
            _stop(proc, interrupt_grace_s)
        raise
    finally:
        if held:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # Popen itself failed
        if live is not None and proc is not None:
            live.discard(proc.pid)
    tail = (err or b"").decode(errors="replace").strip().splitlines()[-1:] or [""]
    return ChildExit(proc.returncode, tail[0], timed_out, time.perf_counter() - t0)


# ------------------------------------------------------------------------------ jobs
@dataclass(frozen=True)
class ChildFault:
    """Why an isolated job gave no result.

    ``kind``: ``signal`` (the child was killed by signal number ``signal``: a native crash, an
    out-of-memory kill, ...), ``exit`` (it exited with ``exit_code`` before handing back a result)
    or ``timeout`` (over the caller's limit; killed). ``wall_s``: the child's wall time [s]."""

    kind: str
    signal: int | None
    exit_code: int | None
    wall_s: float

    @property
    def reason(self) -> str:
        """One line: what happened to the child."""
        if self.kind == "timeout":
            return f"its process exceeded the time limit after {self.wall_s:.1f} s and was killed"
        if self.kind == "signal":
            return f"its process was killed by signal {self.signal} ({signal_name(self.signal)})"
        return f"its process exited with status {self.exit_code} before handing back a result"


class ChildCrashed(RuntimeError):
    """:meth:`Isolated.unwrap` of a job whose process gave no result (:attr:`fault`)."""

    def __init__(self, fault: ChildFault):
        self.fault = fault
        super().__init__(fault.reason)


class ChildError(RuntimeError):
    """The job raised an exception that could not be handed back as itself (it does not pickle);
    the message names its type and text, the note holds the child's traceback."""


@dataclass(frozen=True)
class Isolated(Generic[T]):
    """The outcome of :func:`run_isolated`: the job's ``value``, or the ``fault`` of its process
    (``value`` None). ``wall_s``: the child's wall time, imports included [s]."""

    value: T | None
    fault: ChildFault | None
    wall_s: float

    @property
    def ok(self) -> bool:
        return self.fault is None

    def unwrap(self) -> T:
        """The value; :class:`ChildCrashed` with the fault when there is none."""
        if self.fault is not None:
            raise ChildCrashed(self.fault)
        return self.value  # type: ignore[return-value]


#: Seconds an interrupted job gets to unwind (and stop the processes it started) before SIGKILL.
_INTERRUPT_GRACE_S = 10.0


def run_isolated(job: Callable[..., T], *args: Any, timeout_s: float | None = None, **kwargs: Any) -> Isolated[T]:
    """Run ``job(*args, **kwargs)`` in a child process of its own (module docstring) and return
    its :class:`Isolated` outcome. ``job`` must be importable by name in the child (a module-level
    function) and its arguments and result must pickle. An exception ``job`` raises is raised
    here (or :class:`ChildError` when it does not pickle), with the child's traceback as a note."""
    with tempfile.TemporaryDirectory(prefix="hgtp_sumo_job_") as tmp:
        job_file, out_file = Path(tmp) / "job.pkl", Path(tmp) / "result.pkl"
        job_file.write_bytes(pickle.dumps((job, args, kwargs), protocol=pickle.HIGHEST_PROTOCOL))
        env = dict(os.environ)
        # the caller's import path (a test module, a worktree on PYTHONPATH), as the child's own
        env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if isinstance(p, str) and p)
        done = run_child([sys.executable, "-m", "hgtp_sumo.sim.isolation", str(job_file), str(out_file)],
                         timeout_s=timeout_s, env=env, keep_stdout=True, interrupt_grace_s=_INTERRUPT_GRACE_S)
        if done.timed_out:
            return Isolated(None, ChildFault("timeout", done.signal, None, done.wall_s), done.wall_s)
        if done.returncode != 0 or not out_file.is_file():
            kind = "signal" if done.signal is not None else "exit"
            return Isolated(None, ChildFault(kind, done.signal, None if kind == "signal" else done.returncode, done.wall_s),
                            done.wall_s)
        status, payload, child_tb = pickle.loads(out_file.read_bytes())
    if status == "ok":
        return Isolated(payload, None, done.wall_s)
    exc = payload if isinstance(payload, BaseException) else ChildError(str(payload))
    exc.add_note(f"raised in the isolated child process:\n{child_tb}")
    raise exc


def _child_main(job_file: Path, out_file: Path) -> None:
    """Run the pickled job; write ``(status, value or exception, traceback)`` atomically; exit
    at once (no interpreter teardown: SUMO's static destructors must not decide the outcome of a
    job that has finished)."""
    try:
        job, args, kwargs = pickle.loads(job_file.read_bytes())
        out: tuple = ("ok", job(*args, **kwargs), "")
    except BaseException as exc:  # handed back, never lost: this is the child's whole job
        out = ("raised", exc, traceback.format_exc())
    try:
        data = pickle.dumps(out, protocol=pickle.HIGHEST_PROTOCOL)
        pickle.loads(data)  # an exception whose __init__ takes other arguments than its args fails here
    except Exception as exc:  # an unpicklable result or exception: say what it was
        what = f"{type(out[1]).__name__}: {out[1]}" if out[0] == "raised" else f"the job's result ({type(out[1]).__name__})"
        data = pickle.dumps(("raised", f"{what} (not handed back as itself: {type(exc).__name__}: {exc})",
                             out[2] or traceback.format_exc()))
    tmp = out_file.with_suffix(".part")
    tmp.write_bytes(data)
    os.replace(tmp, out_file)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


if __name__ == "__main__":  # the child: python -m hgtp_sumo.sim.isolation JOB_FILE RESULT_FILE
    # the parent sends SIGINT only when it is interrupted itself: unwind then, even if the parent
    # was started with SIGINT ignored (a background job of a script), which the child inherits
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)  # held by the parent while it started us
    if len(sys.argv) != 3:
        sys.exit("usage: python -m hgtp_sumo.sim.isolation JOB_FILE RESULT_FILE")
    _child_main(Path(sys.argv[1]), Path(sys.argv[2]))
