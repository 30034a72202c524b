"""The planner's scene is in the log: the K other cars it had in its rewards, per step, beside the
partner (EpisodeLog.others, episode.npz, trajectory.csv), re-derived independently from the
logged observation; the partner is marked in the trajectory plot (real libsumo, real planner)."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest
from traffic_helpers import run, traffic_data

from hgtp_sumo.metrics.plots import partner_track
from hgtp_sumo.outputs import load_episode, save_episode, trajectory_csv
from hgtp_sumo.types import D, S


K = 4


@pytest.fixture(scope="module")
def planned():
    # K = 4 others (the cap binds: about 7 cars besides the partner are within 150 m here)
    drv = {"type": "hierarchical_3d", "tactical": {"preset": "paper", "others": {"max_cars": K}}}
    _, log = run(traffic_data(duration_s=2.0, ego_speed=28.0, ego_driver=drv, warmup_s=60.0))
    assert log.status == "ok", log.reason
    return log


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
