"""The benchmarks' SUMO call timer: a timed session runs the same episode and counts its calls."""

from __future__ import annotations

from hgtp_sumo.bench.sim import _NET, _data
from hgtp_sumo.config.scenario import parse_scenario
from hgtp_sumo.policies import build_all
from hgtp_sumo.sim.backend import BackendSpec
from hgtp_sumo.sim.call_timer import CallTimer, wrapper_overhead_s
from hgtp_sumo.sim.loop import run_episode


def _log(curved: bool, backend=None):
    scenario = parse_scenario(_data(2.0, curved), _NET.parent / "bench.yaml")
    return run_episode(scenario, build_all(scenario), **({} if backend is None else {"backend": backend}))


def test_a_timed_session_runs_the_same_episode_and_times_every_step():
    for curved in (False, True):
        timer = CallTimer()
        timed, plain = _log(curved, BackendSpec("libsumo", timer=timer)), _log(curved)
        assert timed.status == plain.status == "ok"
        assert timed.trajectory_hash() == plain.trajectory_hash()
        steps = len(plain.time_s)
        assert timer.calls >= 2 * steps  # at least one read per car and step, and SUMO's step
        assert 0.0 < timer.total_s
    assert BackendSpec("libsumo", timer=CallTimer()) == BackendSpec("libsumo")  # a timer is no setting


def test_a_timed_function_returns_and_raises_as_the_function_does():
    timer = CallTimer()
    assert timer.wrap(divmod)(7, 2) == (3, 1)
    try:
        timer.wrap(divmod)(1, 0)
    except ZeroDivisionError:
        pass
    else:
        raise AssertionError("the exception was swallowed")
    assert timer.calls == 2
    assert 0.0 <= wrapper_overhead_s(10_000) < 1e-4


def test_the_proxy_times_the_domains_functions_and_passes_exceptions_through():
    import libsumo

    timer = CallTimer()
    api = timer.proxy(libsumo)
    assert api.TraCIException is libsumo.TraCIException
    assert api.vehicle.getIDCount is api.vehicle.getIDCount  # wrapped once
    assert api.vehicle.getIDCount is not libsumo.vehicle.getIDCount


def test_a_per_step_timer_marks_every_sumo_step_of_the_episode():
    timer = CallTimer(per_step=True)
    log = _log(False, BackendSpec("libsumo", timer=timer))
    marks = timer.steps
    # insertion's step, then one per row after the first (the last row ends the episode)
    assert len(marks) == len(log.time_s)
    clocks, totals, calls = zip(*marks)
    assert list(clocks) == sorted(clocks) and list(totals) == sorted(totals)
    assert calls[-1] <= timer.calls and all(b - a >= 1 for a, b in zip(calls, calls[1:]))
    # each step's SUMO time lies within the step
    assert all(s1 - s0 <= t1 - t0 for (t0, s0, _), (t1, s1, _) in zip(marks, marks[1:]))
    timer.reset()
    assert timer.steps == [] and CallTimer().steps is None
