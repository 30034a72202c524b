"""Shared fixtures: the repo's net and a scenario builder from plain dicts (validated like YAML)."""

from __future__ import annotations

import copy
import os

# One BLAS thread: scipy's L-BFGS-B calls BLAS on tiny vectors, and OpenBLAS worker threads
# spinning on a loaded 2-core machine made a 0.1 s planner deadline miss (a scipy-backend test).
# Set before numpy is first imported (by the package import below).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from pathlib import Path
from typing import Any, Callable

import pytest

from hgtp_sumo.config.scenario import Scenario, parse_scenario

REPO_ROOT = Path(__file__).resolve().parents[1]
NET_PATH = REPO_ROOT / "sumo_nets" / "highway2.net.xml"


@pytest.fixture(scope="session", autouse=True)
def _hermetic_table_cache(tmp_path_factory):
    """Value tables built by the tests (and by the CLI and batch children they start) go to a
    per-session folder, never into the user's cache."""
    old = os.environ.get("HGTP_SUMO_CACHE")
    os.environ["HGTP_SUMO_CACHE"] = str(tmp_path_factory.mktemp("table-cache"))
    yield
    if old is None:
        os.environ.pop("HGTP_SUMO_CACHE", None)
    else:
        os.environ["HGTP_SUMO_CACHE"] = old


@pytest.fixture
def net_path() -> Path:
    """Absolute path of the repo's two-lane highway net."""
    return NET_PATH


@pytest.fixture
def make_scenario() -> Callable[..., Scenario]:
    """``make_scenario(data, source=...)``: validate ``data`` (plain YAML-like dict, deep-copied)
    as a scenario read from ``source`` (default: a file in ``scenarios/``, so a relative
    ``road.net`` of ``../sumo_nets/...`` resolves; ``road`` defaults to the repo net)."""

    def make(data: dict[str, Any], source: str | Path = REPO_ROOT / "scenarios" / "_test.yaml") -> Scenario:
        data = copy.deepcopy(data)
        data.setdefault("road", {"net": str(NET_PATH)})
        return parse_scenario(data, source)

    return make


# ------------------------------------------------------------------ libsumo / TraCI parity
#: The integration tests that run on both SUMO backends (libsumo and TraCI "pass the
#: same integration tests where a binary is available"): by module, the tests left on libsumo
#: alone and why. Every other test of these modules runs twice, ``[libsumo]`` and ``[traci]``
#: (TraCI: the eclipse-sumo wheel's headless ``sumo`` over a local socket), through the
#: ``sumo_backend`` fixture, which makes TraCI the default backend of ``SumoSession`` and
#: ``run_episode`` (and so of ``run_scenario``) for the test. tests/sim/test_sim_backends.py
#: and tests/attach hold the checks written for both backends explicitly.
BOTH_BACKENDS: dict[str, dict[str, str]] = {
    "tests/sim/test_sim_session.py": {
        "test_one_session_per_process": "libsumo's one-simulation-per-process guard (TraCI sessions are separate processes)",
    },
    "tests/sim/test_sim_loop.py": {},
    "tests/sim/test_sim_routes.py": {},
    "tests/sim/test_sim_vehicle_routes.py": {},
    "tests/sim/test_command_honoured.py": {},
    "tests/sim/test_sim_shadow.py": {
        "test_overlap_side": "a pure function",
        "test_taken_over_ego_is_kept_too": "drives its own libsumo simulation through EgoLink (attach's TraCI path: tests/attach)",
    },
    "tests/reliability/test_faults.py": {
        "test_kill_process_fault_really_kills_the_process": "kills the test's own child process; the backend plays no part",
        "test_net_truncated_after_validation_is_caught_before_libsumo": "checked before any SUMO starts",
        "test_fault_on_unknown_vehicle_is_rejected_up_front": "rejected at load, before any SUMO starts",
        "test_overrun_fault_needs_a_planner": "rejected at load, before any SUMO starts",
    },
    "tests/metrics/test_sumo_outputs.py": {},
    "tests/metrics/test_sideswipe_sumo.py": {},
    "tests/traffic/test_traffic_sim.py": {},
}


def pytest_generate_tests(metafunc):
    path = Path(str(metafunc.definition.path)).resolve()
    try:
        rel = path.relative_to(REPO_ROOT).as_posix()
    except ValueError:
        return
    left_out = BOTH_BACKENDS.get(rel)
    if left_out is None or metafunc.function.__name__ in left_out:
        return
    metafunc.fixturenames.append("sumo_backend")
    metafunc.parametrize("sumo_backend", ["libsumo", "traci"], indirect=True)


@pytest.fixture
def sumo_backend(request, monkeypatch):
    """The SUMO backend of a :data:`BOTH_BACKENDS` test (its name); TraCI is made the default
    of ``SumoSession`` and ``run_episode`` while it runs."""
    name = request.param
    if name != "libsumo":
        from hgtp_sumo.sim import loop, session
        from hgtp_sumo.sim.backend import BackendSpec

        spec = BackendSpec(name)
        monkeypatch.setitem(session.SumoSession.__init__.__kwdefaults__, "backend", spec)
        monkeypatch.setitem(loop.run_episode.__kwdefaults__, "backend", spec)
    return name
