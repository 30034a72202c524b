"""Cut-ins from both sides at several gaps and closing speeds, in closed loop on real SUMO with the
real planners behind the envelope (``scenarios/safety/cut_in_<side>_<gap>m_<closing>mps.yaml``).

A scripted car cuts into the ego's lane at t = 0 (2 s lane change) and ignores the ego. Where a
command exists that avoids it once the cut-in can be seen, no planner may touch it. Where none
does, the tests say so -- a scripted ego braking at the emergency deceleration from the step the
envelope first intervenes still collides -- and check what the envelope owes then: it brakes at
its emergency deceleration from that step on, never steers toward the cutter (RSS's lateral
rule), and hits no faster than that braking reference.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config import load_scenario
from hgtp_sumo.config.safety import SafetyConfig
from hgtp_sumo.metrics import compute
from hgtp_sumo.policies import build_all
from hgtp_sumo.sim.loop import run_episode

SAFETY = Path(__file__).resolve().parents[2] / "scenarios" / "safety"
PLANNERS = ("hierarchical_3d", "hierarchical_4d", "tactical", "tactical_long")
SIDES = ("left", "right")
#: (gap [m], closing speed [m/s]) that a command avoids once the cut-in can be seen.
AVOIDABLE = ((5, 3), (10, 7), (15, 12))
#: ... and those no command avoids once it can be seen (the first is RSS's motivating case).
UNAVOIDABLE = ((5, 7), (10, 12), (5, 12))
EMERGENCY = SafetyConfig().ego_emergency_decel_mps2


def _path(side: str, gap: int, closing: int) -> Path:
    return SAFETY / f"cut_in_{side}_{gap}m_{closing}mps.yaml"


@lru_cache(maxsize=None)
def _run(path: Path, *overrides: str):
    sc = load_scenario(path, list(overrides))
    log = run_episode(sc, build_all(sc))
    return log, compute(log, sc.config.success)


def _contact(log, m):
    """Row of the first step in contact, the ego's lateral velocity toward the cutter then [m/s]
    and the longitudinal speed [m/s] at which the ego closes on it (0 when it does not)."""
    t = int(round(m.collisions[0].first_time_s / log.dt_s))
    e, c = log.states[t, 0], log.states[t, log.index("cutter")]
    side = 1.0 if c[1] > e[1] else -1.0
    toward = side * e[3] * math.sin(e[2])
    behind = e[0] < c[0]
    closing = (e[3] * math.cos(e[2]) - c[3] * math.cos(c[2])) * (1.0 if behind else -1.0)
    return t, toward, max(closing, 0.0)


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("gap,closing", AVOIDABLE)
@pytest.mark.parametrize("side", SIDES)
def test_an_avoidable_cut_in_is_avoided_by_every_planner(side, gap, closing, planner):
    log, m = _run(_path(side, gap, closing), f"ego.driver.type={planner}")
    assert log.status == "ok", log.reason
    assert log.safety_enabled
    assert not m.collision, f"{side} {gap} m {closing} m/s / {planner}: {m.collisions}, {m.safety.causes}"
    assert m.safety.intervention_steps > 0  # the cut-in is close enough to need the envelope


def _reference(path: Path, brake_from_s: float):
    """The best a command can do from ``brake_from_s``: an ego that keeps its lane and brakes at
    the emergency deceleration from then on (scripted, no envelope)."""
    ego = "{type: scripted, max_accel_mps2: %g, profile: [{t_s: %g, speed_mps: 0.0}]}" % (EMERGENCY, brake_from_s)
    return _run(path, f"ego.driver={ego}", "safety.enabled=false")


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("gap,closing", UNAVOIDABLE)
@pytest.mark.parametrize("side", SIDES)
def test_an_unavoidable_cut_in_is_met_with_full_braking_and_no_steering_toward_it(side, gap, closing, planner):
    path = _path(side, gap, closing)
    log, m = _run(path, f"ego.driver.type={planner}")
    assert log.status == "ok", log.reason
    shield = log.interventions()[:, 0].astype(str)
    first = int(np.flatnonzero(np.char.find(shield, "brake_emergency") >= 0)[0])
    # physically unavoidable in its lane once the envelope sees it: an ego braking at the
    # emergency deceleration from that step on still collides
    ref_log, ref_m = _reference(path, first * log.dt_s)
    assert ref_m.collision, f"{side} {gap} m {closing} m/s: braking from t = {first * log.dt_s:.1f} s avoids it"
    c = log.index("cutter")
    if m.collision:
        end = _contact(log, m)[0]
    else:  # its closest approach: where the bumper gap to the cutter is least
        gap = log.states[:, c, 0] - log.states[:, 0, 0] - 0.5 * (log.lengths_m[0] + log.lengths_m[c])
        end = first + int(np.argmin(np.abs(gap[first:])))
    assert first < end
    # while the cutter is ahead (its centre ahead of the ego's; once alongside-behind, getting
    # away is the ego's best) the ego brakes at its emergency deceleration, from the first step on
    ahead = log.states[:, c, 0] > log.states[:, 0, 0]
    rows = [k for k in range(first, end) if ahead[k]]
    assert rows and all("brake_emergency" in shield[k] for k in rows), [shield[k] for k in rows]
    assert np.all(log.accel_mps2[rows, 0] <= -EMERGENCY + 1e-6)
    if not m.collision:
        return  # its planner escaped (a body moved past the road's edge: 5 m at 7 m/s, tactical)
    # at the contact it does not move toward the cutter (the lateral rule), whatever its planner
    # wanted, and it closes no faster than the lane-keeping braking reference (0.5 m/s: the
    # planners' own lateral escape changes where and when the bodies meet)
    _, toward, closing_mps = _contact(log, m)
    assert toward <= 0.05, toward
    _, _, ref_closing = _contact(ref_log, ref_m)
    assert closing_mps <= ref_closing + 0.5, (closing_mps, ref_closing)
    assert m.safety.ego_caused_collisions <= 1


@pytest.mark.parametrize("side", SIDES)
def test_the_motivating_cut_in_without_the_lateral_rule_steers_into_the_cutter(side):
    """5 m ahead at 7 m/s closing, ``hierarchical_3d``: with the longitudinal envelope only, the
    ego brakes and its planner steers toward the cutter; with the lateral rule it does not, and
    the impact is slower."""
    path = _path(side, 5, 7)
    log0, m0 = _run(path, "ego.driver.type=hierarchical_3d", "safety.lateral.enabled=false")
    log1, m1 = _run(path, "ego.driver.type=hierarchical_3d")
    assert m0.collision and m1.collision
    _, toward0, closing0 = _contact(log0, m0)
    _, toward1, closing1 = _contact(log1, m1)
    assert toward0 > 0.2 and toward1 <= 0.05
    assert closing1 < closing0
    assert m1.collisions[0].first_time_s > m0.collisions[0].first_time_s
    assert not any("hold_lateral" in k for k in log0.interventions()[:, 0])
