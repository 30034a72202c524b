"""One-replan limits of the leader's plan: a speed after its first steps and a lateral fence.

A leader at 20 m/s with a goal of 35 m/s accelerates at once and, preferring the left lane (gains
1 and 4), moves toward it. ``limit_next_speed`` holds the first steps to the limit and leaves the
rest of the plan free; ``fence_next`` keeps the plan out of the lanes beyond the fence. Both act
in the next replan only.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgtp_sumo.config.tactical import TacticalConfig
from hgtp_sumo.tactical.planner import TacticalPlanner

XL, XF = np.array([100.0, 0.0, 0.0, 20.0]), np.array([60.0, 3.7, 0.0, 20.0])


def _cfg(backend):
    return TacticalConfig.preset("paper", solver={"deadline_s": 10.0, "backend": backend})


@pytest.mark.parametrize("backend", ["numba", "scipy"])
def test_a_speed_limit_holds_the_first_steps_only_and_the_next_replan_only(road, backend):
    free = TacticalPlanner(_cfg(backend), road).plan(XL, XF)
    assert free.leader_states[2, 3] > 20.3  # it accelerates at once without the limit
    p = TacticalPlanner(_cfg(backend), road)
    p.limit_next_speed(20.0, 0.2)
    r = p.plan(XL, XF)
    assert not r.fallback
    assert np.all(r.leader_states[1:3, 3] <= 20.0 + 1e-9)
    assert r.leader_states[-1, 3] > 20.3  # after the limited steps the plan speeds up again
    again = p.plan(XL, XF)
    np.testing.assert_allclose(again.leader_states, free.leader_states, atol=1e-2)  # warm-started from the limited plan
    with pytest.raises(ValueError, match="within_s"):
        p.limit_next_speed(20.0, 0.0)


@pytest.mark.parametrize("backend", ["numba", "scipy"])
def test_a_lateral_fence_keeps_the_plan_in_its_lane_for_one_replan(road, backend):
    free = TacticalPlanner(_cfg(backend), road).plan(XL, XF)
    assert free.leader_states[-1, 1] > 0.5  # toward the left lane
    p = TacticalPlanner(_cfg(backend), road)
    p.fence_next(-math.inf, 1.85)  # the border between the lanes
    r = p.plan(XL, XF)
    assert not r.fallback
    assert np.max(np.abs(r.leader_states[:, 1])) < 0.05
    again = p.plan(XL, XF)  # the road's lanes again
    np.testing.assert_allclose(again.leader_states, free.leader_states, atol=1e-2)  # warm-started from the limited plan
    with pytest.raises(ValueError, match="fence"):
        p.fence_next(2.0, 1.0)
