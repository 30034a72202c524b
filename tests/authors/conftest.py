"""Shared fixtures of the authors'-runs tests: the repo's real two-lane net."""

from pathlib import Path

import pytest

from hgtp_sumo.road import load_road

NET = Path(__file__).resolve().parents[2] / "sumo_nets" / "highway2.net.xml"


@pytest.fixture(scope="session")
def road():
    return load_road(NET)
