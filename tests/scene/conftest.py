"""Shared fixtures of the scene tests: the repo's real two-lane and three-lane nets."""

from pathlib import Path

import pytest

from hgtp_sumo.road import load_road

NETS = Path(__file__).resolve().parents[2] / "sumo_nets"


@pytest.fixture(scope="session")
def road():
    return load_road(NETS / "highway2.net.xml")
