"""Faults injected during real runs (scenario ``faults``) are handled, recorded, never hidden.

Each case runs the real loop on real SUMO and checks the log's status, reason and events. The
planner-side faults on planning drivers (fallback instead of failure) are tested with the planners.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
from pathlib import Path

import pytest

from hgtp_sumo.config import ConfigError, load_scenario
from hgtp_sumo.policies import build_all
from hgtp_sumo.sim.loop import run_episode

REPO = Path(__file__).resolve().parents[2]
SMOKE = REPO / "scenarios" / "smoke.yaml"


def _episode(*overrides: str):
    sc = load_scenario(SMOKE, list(overrides))
    return run_episode(sc, build_all(sc))


def _kinds(log) -> list[str]:
    return [e.kind for e in log.events]


def test_human_removed_mid_run_fails_the_episode_with_a_reason():
    log = _episode("faults=[{kind: remove_vehicle, at_s: 1.0, vehicle: human}]")
    assert log.status == "failed"
    assert "vanished" in _kinds(log) and "'human' vanished" in log.reason
    assert 1.0 <= log.time_s[-1] <= 1.2  # stopped right there, nothing after it logged


def test_teleport_is_detected_from_the_motion():
    log = _episode("faults=[{kind: teleport, at_s: 2.0, vehicle: human}]")
    assert log.status == "failed" and "teleport" in _kinds(log)
    assert "jumped +60.0 m" in log.reason


def test_sumo_raising_fails_the_episode_and_still_closes():
    log = _episode("faults=[{kind: sumo_error, at_s: 1.5}]")
    assert log.status == "failed" and "sumo_error" in _kinds(log)
    # The next simulation in this process starts normally: the session was cleaned up.
    assert _episode().status == "ok"


def test_nan_from_a_driver_is_rejected_not_sent():
    log = _episode("faults=[{kind: planner_nan, at_s: 1.0, vehicle: human}]")
    assert log.status == "failed" and "invalid_command" in _kinds(log)
    assert "human" in log.reason and "nan" in log.reason.lower()
    # The last logged human state is a real one: NaN never reached SUMO.
    assert log.present[-1, 1] and abs(log.states[-1, 1, 1] - 3.7) < 1e-9


def test_driver_raising_fails_the_episode_with_the_exception():
    log = _episode("faults=[{kind: planner_raise, at_s: 0.5, vehicle: ego}]")
    assert log.status == "failed" and "policy_error" in _kinds(log)
    assert "InjectedFault" in log.reason


def test_overrun_fault_needs_a_planner():
    sc = load_scenario(SMOKE, ["faults=[{kind: planner_overrun, at_s: 0.5, vehicle: human}]"])
    with pytest.raises(ConfigError, match=r"faults\.0\.kind: planner_overrun needs a planning driver"):
        build_all(sc)


def test_fault_on_unknown_vehicle_is_rejected_up_front():
    with pytest.raises(ConfigError, match=r"faults\.0\.vehicle: must name a vehicle"):
        load_scenario(SMOKE, ["faults=[{kind: teleport, at_s: 1.0, vehicle: ghost}]"])


def _kill_child(q):
    q.put(_episode("faults=[{kind: kill_process, at_s: 0.5}]").status)


def test_kill_process_fault_really_kills_the_process():
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=_kill_child, args=(q,))
    p.start()
    p.join(120)
    assert p.exitcode == -signal.SIGKILL
    assert q.empty()


def test_net_truncated_after_validation_is_caught_before_libsumo(tmp_path: Path):
    # The file is valid when the scenario loads, then truncated before the run: the session
    # re-validates and refuses, instead of letting libsumo crash the process.
    net = tmp_path / "h.net.xml"
    text = (REPO / "sumo_nets" / "highway2.net.xml").read_text()
    net.write_text(text)
    sc = load_scenario(SMOKE, [f"road.net={net}"])
    net.write_text(text[: len(text) // 2])
    with pytest.raises(ConfigError, match="not well-formed XML"):
        run_episode(sc, build_all(sc))
