"""Shared fixtures: one paper-size solve per session (3D and 4D), small game configs."""

from __future__ import annotations

import pytest

from hgtp_sumo.config.strategic import StrategicConfig


@pytest.fixture(scope="session")
def paper_3d_table():
    from hgtp_sumo.strategic.solve import solve

    return solve(StrategicConfig.preset("paper_3d"))


@pytest.fixture(scope="session")
def paper_4d_table():
    from hgtp_sumo.strategic.solve import solve

    return solve(StrategicConfig.preset("paper_4d"))


@pytest.fixture
def small_3d():
    """Factory: ``small_3d(**overrides)`` -> config (see :func:`make_small_3d`)."""
    return make_small_3d


@pytest.fixture
def small_4d():
    """Factory: ``small_4d(**overrides)`` -> config (see :func:`make_small_4d`)."""
    return make_small_4d


def make_small_3d(**over) -> StrategicConfig:
    """The paper's 3D game on a coarse grid (fast for the pure-Python reference)."""
    base = dict(x_rel_axis={"n": 7}, d_leader_axis={"n": 5}, v_rel_axis={"n": 4}, horizon_steps=3)
    base.update(over)
    return StrategicConfig.preset("paper_3d", **base)


def make_small_4d(**over) -> StrategicConfig:
    """The paper's 4D game on a coarse grid with 3 values per control (9 x 9 actions)."""
    w = 2.4666666666666668
    a = 2.4989230769230770
    base = dict(x_rel_axis={"n": 6}, d_leader_axis={"n": 4}, d_follower_axis={"n": 3}, v_rel_axis={"n": 5},
                horizon_steps=3, leader_lat_rate_mps=[-w, 0.0, w], leader_accel_mps2=[-a, 0.0, a],
                follower_lat_rate_mps=[-w, 0.0, w], follower_accel_mps2=[-a, 0.0, a])
    base.update(over)
    return StrategicConfig.preset("paper_4d", **base)
