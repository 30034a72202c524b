"""Helpers of the sim tests: a two-car scenario dict with overridable parts."""

from __future__ import annotations

from typing import Any

import pytest


def two_cars(
    ego_start: dict[str, Any] | None = None, ego_driver: dict[str, Any] | None = None,
    human_start: dict[str, Any] | None = None, human_driver: dict[str, Any] | None = None,
    **simulation: Any,
) -> dict[str, Any]:
    """Scenario data: ego (constant, lane 0, 30 m/s at s=100) and one human (scripted, lane 1)."""
    return {
        "name": "simtest",
        "simulation": {"duration_s": 3.0, "seed": 7, **simulation},
        "ego": {"id": "ego", "start": ego_start or {"s_m": 100.0, "lane": 0, "speed_mps": 30.0},
                "driver": ego_driver or {"type": "constant"}},
        "humans": [{"id": "human", "start": human_start or {"s_m": 80.0, "lane": 1, "speed_mps": 24.0},
                    "driver": human_driver or {"type": "scripted"}}],
        "success": {"kind": "no_collision"},
    }


@pytest.fixture
def scenario_data():
    """The :func:`two_cars` builder."""
    return two_cars
