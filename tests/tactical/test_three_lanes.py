"""The strategic game on a three-lane road (real net sumo_nets/highway3.net.xml): the 4D table's
lateral axes are mapped onto the pair of adjacent lanes the game is played on (``game_pair``),
checked through the planner's own replan for the cars in lanes 1 and 2 (both orders), further
apart (lanes 0 and 2), and in one lane; the 3D mapping puts the human's lane on the table's left."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config.tactical import TacticalConfig
from hgtp_sumo.road import load_road
from hgtp_sumo.tactical.planner import TacticalPlanner, game_pair
from hgtp_sumo.tactical.terms import RP_LAT_OFFSET_3D, RP_LAT_OFFSET_4D, RP_LAT_SIGN_3D

from tactical_helpers import smooth_table

NET = Path(__file__).resolve().parents[2] / "sumo_nets" / "highway3.net.xml"


@pytest.fixture(scope="module")
def road3():
    return load_road(NET, route=["h3a", "h3b"])


def _cfg():
    gains = {"lane_gains": [1.0, 1.0, 4.0]}
    return TacticalConfig.preset("paper", leader=gains, follower=gains)


# (ego lane, human lane) -> right lane of the pair the 4D game is played on
CASES_4D = [
    ((2, 1), 1),  # ego one lane left of her: (her lane, ego's lane)
    ((1, 2), 1),  # ego one lane right of her: (ego's lane, her lane) = (her lane - 1, her lane)
    ((0, 2), 1),  # further apart: the pair next to her, on her right
    ((2, 0), 0),  # she is in the rightmost lane: (0, 1)
    ((1, 1), 0),  # one lane: her lane and the one to its right
]


@pytest.mark.parametrize("lanes,right", CASES_4D, ids=[f"ego{a}-human{b}" for (a, b), _ in CASES_4D])
def test_4d_game_pair_on_three_lanes_through_the_planners_replan(road3, lanes, right):
    c = road3.lanes_at(900.0).centers_m
    assert len(c) == 3 and np.allclose(np.diff(c), 3.7)
    d_ego, d_hum = c[lanes[0]], c[lanes[1]]
    assert game_pair(road3.lanes_at(900.0), d_ego, d_hum, 4) == right
    pl = TacticalPlanner(_cfg(), road3, smooth_table(4), warm_up=False)
    x_ego = np.array([900.0, d_ego, 0.0, 32.0])
    x_hum = np.array([890.0, d_hum, 0.0, 30.0])
    res = pl.plan(x_ego, x_hum)
    assert np.all(np.isfinite(res.leader_controls))
    # the table's right lane (d_table = 0) lies on the pair's right lane
    assert pl.problem.rp[0][RP_LAT_OFFSET_4D] == pytest.approx(c[right])
    assert pl.problem.rp[1][RP_LAT_OFFSET_4D] == pytest.approx(c[right])


@pytest.mark.parametrize("hum_lane", [0, 1, 2])
def test_3d_table_puts_the_humans_lane_on_its_left_lane(road3, hum_lane):
    """Her lane is the table's left lane (d_table = 3.7); its right lane (d_table = 0) the lane to
    her right, or, when she is in the rightmost lane, the lane on her left (the table mirrored)."""
    c = road3.lanes_at(1500.0).centers_m
    pl = TacticalPlanner(_cfg(), road3, smooth_table(3), warm_up=False)
    pl.plan(np.array([1500.0, c[0], 0.0, 32.0]), np.array([1510.0, c[hum_lane], 0.0, 32.0]))
    off, sign = pl.problem.rp[0][RP_LAT_OFFSET_3D], pl.problem.rp[0][RP_LAT_SIGN_3D]
    assert sign == (-1.0 if hum_lane == 0 else 1.0)
    assert sign * (c[hum_lane] - off) == pytest.approx(3.7)  # her lane: the table's left lane
    free = hum_lane + 1 if hum_lane == 0 else hum_lane - 1
    assert sign * (c[free] - off) == pytest.approx(0.0, abs=1e-9)  # the lane to pass her in: its right lane
    assert (pl.problem.rp[1][RP_LAT_OFFSET_3D], pl.problem.rp[1][RP_LAT_SIGN_3D]) == (off, sign)


def test_the_adaptive_planners_mixture_gets_both_maps_on_a_route_road(road3):
    """A mixture of a 3D and a 4D table (the adaptive planner's terminal) replans on the route
    road with each dimension's map of table_map."""
    from hgtp_sumo.tactical.planner import table_map
    from hgtp_sumo.tactical.problem import MixtureTerminalValue

    c = road3.lanes_at(1500.0).centers_m
    mix = MixtureTerminalValue([smooth_table(3), smooth_table(4)])
    pl = TacticalPlanner(_cfg(), road3, mix, warm_up=False)
    res = pl.plan(np.array([1500.0, c[1], 0.0, 32.0]), np.array([1510.0, c[0], 0.0, 30.0]))
    assert np.all(np.isfinite(res.leader_controls))
    lanes = road3.lanes_at(1500.0)
    off3, sgn3 = table_map(lanes, c[1], c[0], 3)
    off4, _ = table_map(lanes, c[1], c[0], 4)
    assert sgn3 == -1.0  # she is in the rightmost lane: the 3D table mirrored
    rp = pl.problem.rp[0]
    assert (rp[RP_LAT_OFFSET_3D], rp[RP_LAT_SIGN_3D], rp[RP_LAT_OFFSET_4D]) == (off3, sgn3, off4)
