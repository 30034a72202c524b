"""A job in a child process of its own: its result comes back; a child killed by a signal, one
that exits without a result or one over its time limit is a recorded fault (never a hang, never
a result); an exception it raises is raised again in the caller with the child's traceback."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hgtp_sumo.sim.isolation import ChildCrashed, ChildError, run_isolated


def _add(a, b=0):
    return {"sum": a + b, "pid": os.getpid()}


def _segfault():
    os.kill(os.getpid(), signal.SIGSEGV)
    time.sleep(5)  # never reached: the signal's default action ends the process


def _exit_without_result():
    os._exit(3)


def _sleep(seconds):
    time.sleep(seconds)
    return "woke up"


def _raise_value_error():
    raise ValueError("bad value 42")


class _TwoArgError(Exception):
    def __init__(self, a, b):
        super().__init__(f"{a} and {b}")


def _raise_unpicklable():
    raise _TwoArgError(1, 2)


def _sleep_until_interrupted(marker):
    Path(marker).write_text("started")
    try:
        time.sleep(60)
    except KeyboardInterrupt:
        Path(marker).write_text("unwound")
        raise


_CALLER = """
import signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a terminal, whatever started this test
sys.path.insert(0, sys.argv[1])
from test_isolation import _sleep_until_interrupted
from hgtp_sumo.sim.isolation import run_isolated
try:
    run_isolated(_sleep_until_interrupted, sys.argv[2])
except KeyboardInterrupt:
    print("interrupted", flush=True)
"""


def test_the_jobs_result_comes_back_from_another_process():
    out = run_isolated(_add, 2, b=3)
    assert out.ok and out.fault is None
    assert out.value["sum"] == 5 and out.value["pid"] != os.getpid()
    assert out.unwrap() == out.value


def test_a_child_killed_by_a_signal_is_a_fault_with_the_signal_number():
    out = run_isolated(_segfault)
    assert not out.ok and out.value is None
    assert out.fault.kind == "signal" and out.fault.signal == signal.SIGSEGV and out.fault.exit_code is None
    assert "killed by signal 11 (SIGSEGV)" in out.fault.reason
    with pytest.raises(ChildCrashed, match="SIGSEGV") as info:
        out.unwrap()
    assert info.value.fault is out.fault


def test_a_child_exiting_without_a_result_is_a_fault_with_its_status():
    out = run_isolated(_exit_without_result)
    assert out.fault.kind == "exit" and out.fault.exit_code == 3 and out.fault.signal is None
    assert "exited with status 3" in out.fault.reason


def test_a_child_over_its_time_limit_is_killed_and_recorded():
    t0 = time.perf_counter()
    out = run_isolated(_sleep, 60.0, timeout_s=1.0)
    assert time.perf_counter() - t0 < 30.0
    assert out.fault.kind == "timeout" and out.value is None
    assert run_isolated(_sleep, 0.0, timeout_s=60.0).value == "woke up"


def test_an_exception_of_the_job_is_raised_in_the_caller_with_the_childs_traceback():
    with pytest.raises(ValueError, match="bad value 42") as info:
        run_isolated(_raise_value_error)
    note = "\n".join(info.value.__notes__)
    assert "isolated child process" in note and "_raise_value_error" in note


def test_an_exception_that_does_not_pickle_is_named_in_a_child_error():
    with pytest.raises(ChildError, match="_TwoArgError: 1 and 2") as info:
        run_isolated(_raise_unpicklable)
    assert "_raise_unpicklable" in "\n".join(info.value.__notes__)


def test_ctrl_c_in_the_caller_interrupts_the_job_too(tmp_path):
    marker = tmp_path / "marker"
    caller = subprocess.Popen([sys.executable, "-c", _CALLER, str(Path(__file__).parent), str(marker)],
                              stdout=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60.0
        while not (marker.is_file() and marker.read_text() == "started"):
            assert time.monotonic() < deadline and caller.poll() is None, "the job never started"
            time.sleep(0.05)
        caller.send_signal(signal.SIGINT)
        out, _ = caller.communicate(timeout=30)
    finally:
        if caller.poll() is None:
            caller.kill()
    assert out.strip() == "interrupted"
    assert marker.read_text() == "unwound"  # the job got SIGINT and unwound before it was killed
