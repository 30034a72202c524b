"""The scene in closed loop on real SUMO (libsumo, the straight two-lane net, the real planners).

- the hierarchical ego among four listed cars (a slow SUMO car ahead in its lane, an
  ``optimizer`` human beside, a scripted car ahead in the other lane) avoids all of them, raw
  (safety envelope off), and logs its partner per step;
- a car out of every range changes nothing: the two-car trajectory is bit-identical with it;
- four model humans (``boltzmann``, ``optimizer``, ``follower``, ``scripted``) each closing on a
  slow car that is not the ego: none collides, and each does without avoidance.
"""

from __future__ import annotations

import numpy as np
import pytest

from hgtp_sumo.config.base import apply_overrides

from hgtp_sumo.metrics import compute
from hgtp_sumo.policies import build_all
from hgtp_sumo.sim.loop import run_episode

EGO_TRAFFIC = {
    "name": "scene-closed-loop",
    "simulation": {"step_s": 0.1, "duration_s": 10.0, "seed": 0},
    "ego": {"id": "ego", "start": {"s_m": 100.0, "lane": 0, "speed_mps": 30.0}, "driver": {"type": "hierarchical_3d"}},
    "humans": [
        {"id": "slow", "start": {"s_m": 150.0, "lane": 0, "speed_mps": 22.0},
         "driver": {"type": "sumo", "car_following_model": "IDM", "desired_speed_mps": 22.0, "lane_changing": False}},
        {"id": "human", "start": {"s_m": 90.0, "lane": 1, "speed_mps": 30.0}, "driver": {"type": "optimizer"}},
        {"id": "far", "start": {"s_m": 200.0, "lane": 1, "speed_mps": 28.0}, "driver": {"type": "scripted", "speed_mps": 28.0}},
    ],
    "success": {"kind": "no_collision"},
    "safety": {"enabled": False},
    "outputs": {"plot": False},
}


def _run(sc):
    log = run_episode(sc, build_all(sc))
    assert log.status == "ok", log.reason
    return log, compute(log, sc.config.success)


def test_the_ego_avoids_every_car_of_its_scene(make_scenario):
    log, m = _run(make_scenario(EGO_TRAFFIC))
    assert not m.collision and m.collisions == () and not log.sumo_collisions, m.collisions
    clear = {h.human_id: h.min_clearance_m for h in m.ego_humans}
    assert set(clear) == {"slow", "human", "far"} and min(clear.values()) > 0.5, clear
    assert min(h.min_gap_m for h in m.ego_humans) > 2.0
    i_ego, i_slow = log.index("ego"), log.index("slow")
    assert log.states[-1, i_ego, 0] > log.states[-1, i_slow, 0] + 10.0  # it got past the slow car
    partners = log.partners()[:, i_ego]
    assert partners[0] == "slow"  # ahead in its lane: the rule's first choice
    assert set(partners[:-1]) <= {"slow", "human", "far", ""}
    changes = int(np.sum(partners[1:-1] != partners[:-2]))
    assert changes <= 4, partners  # hysteresis: no flip-flopping
    # the scene metrics count the same changes, split by kind (the ego decides at every row but the last)
    e = m.scene.of("ego")
    assert e.n_decisions == log.time_s.size - 1
    assert e.partner_switches + e.partner_acquired + e.partner_lost == changes
    assert e.partner_switches == int(np.sum((partners[1:-1] != partners[:-2]) & (partners[1:-1] != "") & (partners[:-2] != "")))
    assert e.partner_share == np.mean(partners[:-1] != "") and e.n_partners == len(set(partners[:-1]) - {""})


def test_a_car_out_of_every_range_leaves_the_two_car_trajectory_bit_identical(make_scenario):
    pair = {
        "name": "scene-identity", "simulation": {"step_s": 0.1, "duration_s": 4.0, "seed": 0},
        "ego": {"id": "ego", "start": {"s_m": 180.1, "lane": 1, "speed_mps": 32.0}, "driver": {"type": "hierarchical_3d"}},
        "humans": [{"id": "human", "start": {"s_m": 200.0, "lane": 1, "speed_mps": 32.0}, "driver": {"type": "optimizer"}}],
        "success": {"kind": "ahead_in_lane", "lane": 1}, "outputs": {"plot": False},
    }
    far = {"id": "far", "start": {"s_m": 1200.0, "lane": 0, "speed_mps": 32.0}, "driver": {"type": "scripted", "speed_mps": 32.0}}
    a, ma = _run(make_scenario(pair))
    b, mb = _run(make_scenario({**pair, "humans": pair["humans"] + [far]}))
    assert a.fallback.sum() == 0 and b.fallback.sum() == 0
    assert np.array_equal(a.states, b.states[:, :2]) and np.array_equal(a.present, b.present[:, :2])
    assert set(b.partners()[:-1, 0]) == {"human"}
    # the two-car scene (K = 0 others in range): the listed human is the partner at every decision,
    # all along; the optimizer human's partner is the ego; nobody else is in either scene
    for m in (ma, mb):
        assert [c.vehicle_id for c in m.scene.cars] == ["ego", "human"]
        for c, partner in zip(m.scene.cars, ("human", "ego")):
            assert (c.n_decisions, c.partner_share, c.partner_switches, c.partner_acquired, c.partner_lost) == (40, 1.0, 0, 0, 0)
            assert c.longest_partner == partner and c.longest_partner_s == pytest.approx(4.0)
            assert (c.others_mean, c.others_max, c.n_partners) == (0.0, 0, 1)


HUMANS = {
    "name": "scene-humans", "simulation": {"step_s": 0.1, "duration_s": 6.0, "seed": 3},
    "ego": {"id": "ego", "start": {"s_m": 50.0, "lane": 0, "speed_mps": 20.0}, "driver": {"type": "constant"}},
    "humans": [
        {"id": "boltz", "start": {"s_m": 200.0, "lane": 0, "speed_mps": 30.0}, "driver": {"type": "boltzmann"}},
        {"id": "slow_b", "start": {"s_m": 225.0, "lane": 0, "speed_mps": 20.0}, "driver": {"type": "scripted", "speed_mps": 20.0}},
        {"id": "opt", "start": {"s_m": 400.0, "lane": 1, "speed_mps": 30.0}, "driver": {"type": "optimizer"}},
        {"id": "slow_o", "start": {"s_m": 425.0, "lane": 1, "speed_mps": 20.0}, "driver": {"type": "scripted", "speed_mps": 20.0}},
        {"id": "foll", "start": {"s_m": 600.0, "lane": 0, "speed_mps": 30.0}, "driver": {"type": "follower"}},
        {"id": "slow_f", "start": {"s_m": 625.0, "lane": 0, "speed_mps": 20.0}, "driver": {"type": "scripted", "speed_mps": 20.0}},
        {"id": "script", "start": {"s_m": 800.0, "lane": 1, "speed_mps": 30.0}, "driver": {"type": "scripted", "speed_mps": 30.0}},
        {"id": "slow_s", "start": {"s_m": 825.0, "lane": 1, "speed_mps": 20.0}, "driver": {"type": "scripted", "speed_mps": 20.0}},
    ],
    "success": {"kind": "no_collision"}, "outputs": {"plot": False},
}


def test_model_humans_avoid_the_other_cars(make_scenario):
    log, m = _run(make_scenario(HUMANS))
    assert m.collisions == (), m.collisions
    # without avoidance (and the optimizer without the scene's others) each of them collides
    off = ["humans.0.driver.avoid.enabled=false", "humans.2.driver.tactical.others.max_cars=0",
           "humans.4.driver.avoid.enabled=false", "humans.6.driver.avoid.enabled=false"]
    _, m_off = _run(make_scenario(apply_overrides(HUMANS, off)))
    hit = {frozenset(c.vehicles) for c in m_off.collisions}
    assert hit == {frozenset(p) for p in (("boltz", "slow_b"), ("opt", "slow_o"), ("foll", "slow_f"), ("script", "slow_s"))}
