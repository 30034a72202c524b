"""A taken-over planner does what the safety envelope would otherwise make it do (real SUMO).

- Following: on the repository's OSM-like lane-drop net the taken-over ``through.5`` departs
  faster than ``through.4`` ahead of it in its lane and catches up with it after about 20 s. The
  planner plans within the envelope's own longitudinal bound (``SafetyEnvelope.safe_speed_mps``,
  handed to it by the shield before every replan), so it settles behind the slower car at a gap
  the envelope's rear-car rule accepts, and the envelope hardly ever has to replace its command.
- Refused lane changes: on the exit/entry net the taken-over ``entry.2`` wants the lane on its
  left for about 30 s while the car behind in it would brake harder than the courtesy criterion
  allows. The envelope refuses the change; the planner then keeps out of that side for
  ``REFUSAL_HOLD_S`` instead of trying again at every step.
- At SUMO's own long steps (the wheel's ``tools/game`` examples): on A10KW (0.5 s steps) the
  taken-over ``veh_mw70`` wants the lane on its side early on while the cars in it would be cut
  off; the planner stays out of that side while the envelope's gate would still refuse the
  change, rather than try again each time the hold runs out (each try is a replaced SUMO step:
  one in four at 0.5 s steps).
"""

from __future__ import annotations

import dataclasses
import math

from hgtp_sumo.bench.realworld import CORPUS, copy_config
from hgtp_sumo.config.controller import load_controller
from hgtp_sumo.config.safety import SafetyConfig
from hgtp_sumo.policies.shield import REFUSAL_HOLD_S
from hgtp_sumo.runner.run_folder import load_episode
from hgtp_sumo.safety.rss import min_gap
from hgtp_sumo.takeover.attach import attach_run, plan_attach

EGO, LEADER = "through.5", "through.4"


def _shielded_steps(log, ego: str) -> tuple[list[int], list[int]]:
    """(the controlled steps of ``ego``, those the envelope replaced its command in)."""
    e = list(log.vehicle_ids).index(ego)
    controlled = [t for t in range(log.time_s.shape[0]) if log.present[t, e] and not math.isnan(log.accel_mps2[t, e])]
    return controlled, [t for t in controlled if log.shield[t, e]]


def _takeover(tmp_path, net_name: str, ego: str, end_s: float):
    net = dataclasses.replace(next(n for n in CORPUS if n.name == net_name), end_s=end_s)
    cfg = copy_config(net, tmp_path / "net")
    res = attach_run(plan_attach(cfg, load_controller(None, ["outputs.plot=false"]), ego_id=ego), tmp_path / "out")
    return res, load_episode(res.run_dir / "episode.npz")


def test_planner_alone_keeps_the_envelopes_gap_behind_a_slower_leader(tmp_path):
    res, log = _takeover(tmp_path, "osm_lane_drop", EGO, 45.0)
    ids = list(log.vehicle_ids)
    e, k = ids.index(EGO), ids.index(LEADER)
    assert not res.metrics.collisions
    safety = SafetyConfig()
    controlled = shielded = following = 0
    closest = math.inf
    for t in range(log.time_s.shape[0]):
        if not (log.present[t, e] and log.present[t, k]) or math.isnan(log.accel_mps2[t, e]):
            continue
        controlled += 1
        shielded += bool(log.shield[t, e])
        s_e, d_e, _, v_e = log.states[t, e]
        s_k, d_k, _, v_k = log.states[t, k]
        gap = (s_k - s_e) - 0.5 * (log.lengths_m[e] + log.lengths_m[k])
        if abs(d_k - d_e) < 1.0 and 0.0 < gap < 60.0:  # the slower car ahead in the ego's lane
            following += 1
            # the envelope's rear-car rule at the speed the ego holds: it keeps the ego's speed for
            # the response time and brakes at the emergency limit, the car ahead brakes at once
            left = min_gap(gap, v_e, (0.0, safety.response_time_s, -safety.ego_emergency_decel_mps2),
                           v_k, (-safety.other_max_decel_mps2, 0.0, -safety.other_max_decel_mps2))
            closest = min(closest, left)
    assert following >= 100, f"the ego followed {LEADER} in only {following} steps: the scene changed"
    # the gap holds the envelope's minimum at every step the ego follows
    assert closest >= safety.min_gap_m, f"gap left by the rear-car rule {closest:.2f} m < {safety.min_gap_m} m"
    assert controlled >= 300
    assert shielded <= 0.02 * controlled, f"the envelope replaced {shielded} of {controlled} commands ({following} following)"


def test_a_lane_change_the_envelope_refuses_is_not_tried_again_at_every_step(tmp_path):
    res, log = _takeover(tmp_path, "osm_exit_entry", "entry.2", 130.0)
    assert res.metrics.extra["trip"]["success"], res.metrics.extra["trip"]
    assert not res.metrics.collisions
    e = list(log.vehicle_ids).index("entry.2")
    controlled = [t for t in range(log.time_s.shape[0]) if log.present[t, e] and not math.isnan(log.accel_mps2[t, e])]
    refused = [float(log.time_s[t]) for t in controlled if "lane_change" in str(log.shield[t, e])]
    shielded = sum(bool(log.shield[t, e]) for t in controlled)
    # the scene: the envelope does refuse the change (once: the planner then waits for the gate's
    # verdict, and SUMO's driver takes the merge where the target lane stays dense)
    assert len(refused) >= 1, f"{len(refused)} refusals: the scene changed"
    # after a refusal the planner waits before it tries that lane again, rather than at every
    # step (without the hold: 259 of 534 steps, one refusal every step for 30 s). Refusals on
    # consecutive steps remain where the envelope aborts a change already under way, and near
    # the end of the acceleration lane, where the ego must merge.
    starts = [b for a, b in zip([-math.inf] + refused, refused) if b - a > 0.1 + 1e-6]
    assert len(refused) <= 0.06 * len(controlled), f"{len(refused)} refused steps of {len(controlled)}"
    # Two such tries come early, near the end of the acceleration lane (at 24 s and 29 s).
    early = [b - a for a, b in zip(starts, starts[1:]) if b - a < REFUSAL_HOLD_S - 1e-6]
    assert len(early) <= 2, f"new attempts {early} s after the one before (of {len(starts)})"
    # the figure bench realworld reports per net, at its target
    assert shielded <= 0.10 * len(controlled), f"the envelope replaced {shielded} of {len(controlled)} commands"


def test_at_half_second_steps_a_refused_lane_change_waits_for_the_envelopes_gate(tmp_path):
    res, log = _takeover(tmp_path, "A10KW", "veh_mw70", 150.0)
    trip = res.metrics.extra["trip"]
    assert trip["success"], trip
    assert not [c for c in res.metrics.collisions if "veh_mw70" in c.vehicles]
    assert not res.metrics.sumo_collisions
    e = list(log.vehicle_ids).index("veh_mw70")
    controlled, shielded = _shielded_steps(log, "veh_mw70")
    assert len(controlled) >= 100, f"{len(controlled)} controlled steps: the scene changed"
    refused = [float(log.time_s[t]) for t in controlled if "lane_change" in str(log.shield[t, e])]
    assert refused, "the envelope refused no lane change: the scene changed"
    step = float(log.time_s[1] - log.time_s[0])
    assert abs(step - 0.5) < 1e-9
    # a new attempt of a refused change after a pause (not the same change aborted over
    # consecutive steps), while the cars that made the gate refuse it are still there: without
    # the gate's verdict before each replan, one every 2 s from 7.5 s to 13.5 s and again at 42 s
    starts = [b for a, b in zip([-math.inf] + refused, refused) if b - a > step + 1e-6]
    assert len(starts) <= 3, f"refused lane changes begun at {starts} s"
    # the figure bench realworld reports per net, at its target
    assert len(shielded) <= 0.10 * len(controlled), f"the envelope replaced {len(shielded)} of {len(controlled)} commands"

