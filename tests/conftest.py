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
