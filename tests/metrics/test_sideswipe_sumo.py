"""Our geometric collision metric against SUMO's own collision list, on the real net with libsumo.

A scripted human in the left lane starts a lane change into the ego and aborts it after 0.5 s:
its centre never leaves its lane, but its right flank swings 0.2-0.3 m into the ego, which drives
(``constant``) left of its lane centre. SUMO 1.28 does not report this (it sees a vehicle in the
other lane); our oriented-rectangle test does. A plain rear-end collision in one lane, which SUMO
does report, is the control: there both agree on the pair and the first time.
"""

from __future__ import annotations

import numpy as np

from hgtp_sumo.geometry import corners
from hgtp_sumo.metrics import compute
from hgtp_sumo.policies import build_all
from hgtp_sumo.sim.loop import run_episode


def _scenario(make_scenario, ego_start, human_start, human_driver, duration_s):
    return make_scenario({
        "name": "sideswipe",
        "simulation": {"duration_s": duration_s, "seed": 3},
        "ego": {"id": "ego", "start": ego_start, "driver": {"type": "constant"}},
        "humans": [{"id": "human", "start": human_start, "driver": human_driver}],
        "success": {"kind": "no_collision"},
        # these tests measure the collision metric on collisions made on purpose; the safety
        # envelope would prevent them
        "safety": {"enabled": False},
    })


def test_aborted_cut_in_sideswipe_is_caught_by_our_metric_not_by_sumo(make_scenario):
    swerve = {"type": "scripted", "lane_change_duration_s": 2.0,
              "profile": [{"t_s": 1.0, "speed_mps": 30.0, "lane": 0}, {"t_s": 1.5, "speed_mps": 30.0, "lane": 1}]}
    sc = _scenario(make_scenario, {"s_m": 100.0, "d_m": 0.7, "speed_mps": 30.0},
                   {"s_m": 100.0, "lane": 1, "speed_mps": 30.0}, swerve, 5.0)
    log = run_episode(sc, build_all(sc))
    assert log.status == "ok", log.reason
    m = compute(log, sc.config.success)

    h = log.states[:, 1]
    assert np.all(h[:, 1] > 1.85)  # the human's centre stays in the left lane throughout
    assert m.lane_changes == ()
    assert log.sumo_collisions == ()  # SUMO saw nothing

    assert m.collision and len(m.collisions) == 1
    c = m.collisions[0]
    assert c.vehicles == ("ego", "human") and c.n_steps >= 3
    assert m.sumo_missed_pairs == (("ego", "human"),) and m.sumo_only_pairs == ()
    assert not m.success and "collision ego-human" in m.success_reason

    # Independent check by vertex containment: while the human swings in, its front-right corner
    # enters the ego's box; while it swings back, the ego's rear-left corner is inside the human's
    # rotated box. (Near-parallel boxes of these sizes cannot cross without a vertex inside.)
    e = log.states[:, 0]
    le, we = float(log.lengths_m[0]), float(log.widths_m[0])
    lh, wh = float(log.lengths_m[1]), float(log.widths_m[1])

    def intrudes(k: int) -> bool:
        hp = corners(h[k, 0], h[k, 1], h[k, 2], lh, wh)
        human_in_ego = (np.abs(hp[:, 0] - e[k, 0]) <= 0.5 * le) & (np.abs(hp[:, 1] - e[k, 1]) <= 0.5 * we)
        ep = corners(e[k, 0], e[k, 1], e[k, 2], le, we) - h[k, :2]
        c, si = np.cos(h[k, 2]), np.sin(h[k, 2])
        u, v = ep[:, 0] * c + ep[:, 1] * si, -ep[:, 0] * si + ep[:, 1] * c  # human's own axes
        ego_in_human = (np.abs(u) <= 0.5 * lh) & (np.abs(v) <= 0.5 * wh)
        return bool(human_in_ego.any() or ego_in_human.any())

    k0 = int(np.flatnonzero(log.time_s >= c.first_time_s - 1e-9)[0])
    assert intrudes(k0) and not intrudes(k0 - 1)
    hits = [k for k in range(log.time_s.shape[0]) if intrudes(k)]
    assert len(hits) == c.n_steps


def test_rear_end_collision_reported_by_both(make_scenario):
    # Ego at 30 m/s 20 m behind a 24 m/s human in the same lane, both driven externally.
    sc = _scenario(make_scenario, {"s_m": 80.0, "lane": 0, "speed_mps": 30.0},
                   {"s_m": 100.0, "lane": 0, "speed_mps": 24.0}, {"type": "constant"}, 5.0)
    log = run_episode(sc, build_all(sc))
    assert log.status == "ok", log.reason
    m = compute(log, sc.config.success)
    assert m.collision and m.collisions[0].vehicles == ("ego", "human")
    # Contact when the 20 m centre gap minus one car length (4.5 m) closes at 6 m/s: t = 2.583 s,
    # so the first logged step in contact is t = 2.6 s.
    assert abs(m.collisions[0].first_time_s - 2.6) < 1e-9
    assert log.sumo_collisions and abs(min(t for t, _, _ in log.sumo_collisions) - 2.6) < 1e-9
    assert m.sumo_missed_pairs == () and m.sumo_only_pairs == ()
