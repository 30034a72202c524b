"""The planner keeps the safety envelope's following distance itself (real SUMO).

On the repository's OSM-like lane-drop net the taken-over ``through.5`` departs faster than
``through.4`` ahead of it in its lane and catches up with it after about 20 s. The planner plans
within the envelope's own longitudinal bound (``SafetyEnvelope.safe_speed_mps``, handed to it by
the shield before every replan), so it settles behind the slower car at a gap the envelope's
rear-car rule accepts, and the envelope hardly ever has to replace its command.
"""

from __future__ import annotations

import dataclasses
import math

from hgtp_sumo.bench.realworld import CORPUS, copy_config
from hgtp_sumo.config.controller import load_controller
from hgtp_sumo.config.safety import SafetyConfig
from hgtp_sumo.runner.run_folder import load_episode
from hgtp_sumo.safety.rss import min_gap
from hgtp_sumo.takeover.attach import attach_run, plan_attach

EGO, LEADER = "through.5", "through.4"


def test_planner_alone_keeps_the_envelopes_gap_behind_a_slower_leader(tmp_path):
    net = dataclasses.replace(next(n for n in CORPUS if n.name == "osm_lane_drop"), end_s=45.0)
    cfg = copy_config(net, tmp_path / "net")
    res = attach_run(plan_attach(cfg, load_controller(None, ["outputs.plot=false"]), ego_id=EGO), tmp_path / "out")
    log = load_episode(res.run_dir / "episode.npz")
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
