"""The planner's scene is in the log: the K other cars it had in its rewards, per step, beside the
partner (EpisodeLog.others, episode.npz, trajectory.csv), re-derived independently from the
logged observation; the partner is marked in the trajectory plot (real libsumo, real planner).
The scene rebuilt from the log (scene/log.py) is the one the planner built, and the scene metrics
count what the planner's scenes did."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest
from traffic_helpers import run, traffic_data

from hgtp_sumo.metrics import compute
from hgtp_sumo.metrics.plot_common import others_track, partner_track
from hgtp_sumo.policies import build
from hgtp_sumo.policies.planners import PlannerPolicy
from hgtp_sumo.scene.log import logged_scene, scene_track
from hgtp_sumo.runner.run_folder import load_episode, save_episode, trajectory_csv
from hgtp_sumo.types import D, S


K = 4


class SceneRecorder:
    """The ego's real policy (planner behind the safety envelope), unchanged, recording the
    :class:`~hgtp_sumo.scene.model.Scene` its planner built at each step it replanned."""

    def __init__(self, inner):
        self.inner = inner
        self.scenes: dict[int, object] = {}
        p = inner
        while not isinstance(p, PlannerPolicy):
            p = p.inner
        self.planner = p

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def reset(self, *args, **kw):
        return self.inner.reset(*args, **kw)

    def act(self, obs):
        before = self.planner.scene
        cmd = self.inner.act(obs)
        if self.planner.scene is not before:
            self.scenes[obs.step] = self.planner.scene
        return cmd


@pytest.fixture(scope="module")
def recorded():
    # K = 4 others (the cap binds: about 7 cars besides the partner are within 150 m here)
    drv = {"type": "hierarchical_3d", "tactical": {"preset": "paper", "others": {"max_cars": K}}}
    rec: dict[str, SceneRecorder] = {}

    def policies(sc):
        pols = {v.id: build(v, sc) for v in sc.config.vehicles}
        rec["ego"] = pols["ego"] = SceneRecorder(pols["ego"])
        return pols

    sc, log = run(traffic_data(duration_s=2.0, ego_speed=28.0, ego_driver=drv, warmup_s=60.0), policies)
    assert log.status == "ok", log.reason
    return sc, log, rec["ego"].scenes


@pytest.fixture(scope="module")
def planned(recorded):
    return recorded[1]


def _observed(log, k):
    """Every car of the observation at row k: listed vehicles and background rows, id -> (s, d)."""
    out = {v: (log.states[k, i, S], log.states[k, i, D]) for i, v in enumerate(log.vehicle_ids) if log.present[k, i]}
    tr = log.traffic
    for r in np.flatnonzero(tr.step == k):
        out[tr.ids[tr.vehicle[r]]] = (tr.states[r, S], tr.states[r, D])
    return out


def test_the_logged_others_are_the_k_nearest_observed_cars_besides_the_partner(planned):
    log = planned
    others = log.other_ids()
    assert others.shape[:2] == log.present.shape and others.shape[2] == K
    decided = np.flatnonzero(np.isfinite(log.replan_ms[:, 0]))
    assert decided.size >= 15
    full = 0
    for k in decided:
        obs = _observed(log, k)
        s0, d0 = obs["ego"]
        partner = str(log.partners()[k, 0]) or None
        cand = sorted((math.hypot(s - s0, d - d0), v) for v, (s, d) in obs.items()
                      if v not in ("ego", partner) and abs(s - s0) <= 150.0 and math.hypot(s - s0, d - d0) <= 150.0)
        want = tuple(v for _, v in cand[:K])
        assert log.others_at(k, "ego") == want, f"step {k}"
        full += len(want) == K
    assert full > 0, "the test must see the cap bind"
    # a driver without a scene logs none
    assert all(not log.others_at(k, "ego") for k in range(log.time_s.size) if k not in set(decided))


def test_others_in_the_archive_and_the_csv_and_old_archives_still_load(planned, tmp_path):
    log = planned
    save_episode(log, tmp_path / "episode.npz")
    back = load_episode(tmp_path / "episode.npz")
    assert np.array_equal(back.other_ids(), log.other_ids())
    rows = [r for r in csv.DictReader(io.StringIO(trajectory_csv(log))) if r["vehicle_id"] == "ego"]
    assert [r["others"].split() for r in rows] == [list(log.others_at(k, "ego")) for k in range(len(rows))]
    # an archive written before the others were logged (no "others" array) loads with none
    with np.load(tmp_path / "episode.npz") as z:
        old = {k: z[k] for k in z.files if k != "others"}
    np.savez_compressed(tmp_path / "old.npz", **old)
    prev = load_episode(tmp_path / "old.npz")
    assert prev.others is None and prev.other_ids().shape == log.present.shape + (0,)
    assert prev.others_at(0, "ego") == ()
    assert "others" in next(csv.reader(io.StringIO(trajectory_csv(prev))))


def test_the_partner_track_is_where_the_partner_was(planned):
    log = planned
    steps, s, d, ids = partner_track(log)
    assert steps.size > 0 and all(ids)
    for k, sk, dk, pid in zip(steps, s, d, ids):
        assert (sk, dk) == _observed(log, k)[pid]


def test_the_logged_scene_is_the_scene_the_planner_built(recorded):
    sc, log, scenes = recorded
    tac = sc.config.ego.driver.tactical
    decided = np.flatnonzero(np.isfinite(log.replan_ms[:, 0]))
    assert sorted(scenes) == list(decided)  # one scene per logged decision
    bg_partner = bg_others = 0
    for k, want in scenes.items():
        got = logged_scene(log, k, "ego")
        assert (got.self_id, got.partner_id, got.other_ids) == (want.self_id, want.partner_id, want.other_ids), k
        assert got.time_s == want.time_s
        np.testing.assert_array_equal(got.self_state, want.self_state)
        if want.partner_id is None:
            assert got.partner_state is None
        else:
            np.testing.assert_array_equal(got.partner_state, want.partner_state)
        np.testing.assert_array_equal(got.others, want.others)
        np.testing.assert_array_equal(got.other_lengths_m, want.other_lengths_m)
        np.testing.assert_array_equal(got.other_widths_m, want.other_widths_m)
        np.testing.assert_array_equal(got.predictions[:, 0], want.predictions[:, 0])
        # the planner predicted at constant velocity (the default): recomputed, it is the same
        cv = logged_scene(log, k, "ego", horizon_steps=tac.horizon_steps, dt_s=tac.dt_s)
        np.testing.assert_array_equal(cv.predictions, want.predictions)
        bg_partner += want.partner_id is not None and want.partner_id not in log.vehicle_ids
        bg_others += want.n_others
    assert bg_partner > 0 and bg_others > 0, "the run must have background partners and others"


def test_the_scene_metrics_count_what_the_planner_did(recorded):
    sc, log, scenes = recorded
    e = compute(log, sc.config.success).scene.of("ego")
    q = [scenes[k].partner_id or "" for k in sorted(scenes)]
    pairs = list(zip(q[:-1], q[1:]))
    assert e.n_decisions == len(q)
    assert e.partner_share == sum(map(bool, q)) / len(q)
    assert e.partner_switches == sum(a != b and a != "" and b != "" for a, b in pairs)
    assert e.partner_acquired == sum(a == "" and b != "" for a, b in pairs)
    assert e.partner_lost == sum(a != "" and b == "" for a, b in pairs)
    assert e.others_max == max(s.n_others for s in scenes.values()) == K
    assert e.others_mean == pytest.approx(np.mean([s.n_others for s in scenes.values()]))
    assert e.longest_partner in {s.partner_id for s in scenes.values()} and e.longest_partner_s > 0.0
    # the others marked in the traffic plot are the scenes' others, where they were
    steps, s, d, ids = others_track(log)
    assert len(ids) == sum(s_.n_others for s_ in scenes.values())
    for k, sk, dk, v in zip(steps, s, d, ids):
        x = scenes[int(k)].others[scenes[int(k)].other_ids.index(v)]
        assert (sk, dk) == (x[S], x[D])
    assert list(scene_track(log, "ego").steps) == sorted(scenes)
