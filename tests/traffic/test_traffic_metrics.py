"""Traffic metrics (metrics/traffic.py) on synthetic logs: the sorted sweep finds exactly the
collisions a brute-force all-pairs test finds, ego gaps/TTC to every car, travel time, hard
braking after an ego lane change, and the archive/CSV round trip of the long-format traffic log."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

from hgtp_sumo.geometry import rectangles_overlap
from hgtp_sumo.metrics.episode import lane_index
from hgtp_sumo.metrics.traffic import compute_traffic, joined_rows, pair_collisions
from hgtp_sumo.runner.run_folder import traffic_to_json
from hgtp_sumo.types import EpisodeLog, TrafficLog

LANES, LANE_W = (0.0, 3.7), (3.7, 3.7)


def make_log(ego: np.ndarray, bg_rows: list[tuple[int, str, float, float, float, float, float]], *,
             lengths: dict | None = None, dt: float = 0.1, sumo_collisions=()) -> EpisodeLog:
    """Ego states (T, 4); background rows ``(step, id, s, d, psi, v, accel)``."""
    n_t = ego.shape[0]
    ids = list(dict.fromkeys(r[1] for r in bg_rows))
    lengths = lengths or {}
    tr = TrafficLog(
        ids=tuple(ids), vtypes=tuple("car" for _ in ids),
        lengths_m=np.array([lengths.get(i, 4.5) for i in ids]), widths_m=np.full(len(ids), 1.8),
        desired_speed_mps=np.full(len(ids), 30.0),
        step=np.array([r[0] for r in bg_rows], dtype=np.int32), vehicle=np.array([ids.index(r[1]) for r in bg_rows], dtype=np.int32),
        states=np.array([r[2:6] for r in bg_rows], dtype=float).reshape(-1, 4),
        accel_mps2=np.array([r[6] for r in bg_rows], dtype=float),
        sample_time_s=np.array([0.0]), net_vehicles=np.array([len(ids) + 1], dtype=np.int32),
        pending=np.array([2], dtype=np.int32), net_mean_speed_mps=np.array([25.0]), radius_m=150.0, warmup_s=10.0,
        pending_by_flow_final={"main": 2},
    )
    nan = np.full((n_t, 1), np.nan)
    return EpisodeLog(
        scenario_name="unit", config_hash="0" * 12, seed=0, dt_s=dt, ego_id="ego", vehicle_ids=("ego",),
        lengths_m=np.array([4.5]), widths_m=np.array([1.8]), lane_centers_m=LANES, lane_widths_m=LANE_W,
        time_s=np.arange(n_t) * dt, states=ego[:, None, :].copy(), present=np.ones((n_t, 1), dtype=bool),
        accel_mps2=nan.copy(), steer_rad=nan.copy(), replan_ms=nan.copy(), fallback=np.zeros((n_t, 1), dtype=bool),
        sumo_collisions=tuple(sumo_collisions), traffic=tr,
    )


def cruise(n_t, s0, d, v, dt=0.1):
    t = np.arange(n_t) * dt
    return np.column_stack([s0 + v * t, np.full(n_t, d), np.zeros(n_t), np.full(n_t, v)])


def test_sweep_finds_exactly_the_brute_force_collisions():
    rng = np.random.default_rng(4)
    n_t, n_bg = 12, 40
    ego = cruise(n_t, 100.0, 0.0, 20.0)
    rows = []
    for k in range(n_t):
        for j in range(n_bg):
            if rng.random() < 0.8:
                rows.append((k, f"c{j}", float(rng.uniform(60, 200)), float(rng.choice([0.0, 3.7]) + rng.normal(0, 0.6)),
                             float(rng.normal(0, 0.05)), 20.0, 0.0))
    log = make_log(ego, rows, lengths={f"c{j}": (12.0 if j % 5 == 0 else 4.5) for j in range(n_bg)})
    jr = joined_rows(log)
    got = pair_collisions(jr, log.time_s)
    want: dict = {}
    for a, b in itertools.combinations(range(jr.s.size), 2):
        if jr.step[a] != jr.step[b]:
            continue
        fa = np.array([jr.s[a], jr.d[a], jr.psi[a], jr.length[a], jr.width[a]])
        fb = np.array([jr.s[b], jr.d[b], jr.psi[b], jr.length[b], jr.width[b]])
        if rectangles_overlap(fa, fb):
            i, j = sorted((int(jr.veh[a]), int(jr.veh[b])))
            want.setdefault((i, j), []).append(int(jr.step[a]))
    assert len(want) > 10  # the random scene does collide
    assert {k: sorted(v) for k, v in got.items()} == {k: sorted(v) for k, v in want.items()}


def test_ego_gap_ttc_travel_time_and_collision_attribution():
    n_t = 101
    ego = cruise(n_t, 0.0, 0.0, 20.0)  # covers 200 m in 10 s
    rows = []
    for k in range(n_t):
        # closing at 5 m/s until step 40, then at the ego's speed
        lead_s, lead_v = (30.0 + 1.5 * k, 15.0) if k <= 40 else (90.0 + 2.0 * (k - 40), 20.0)
        rows.append((k, "lead", lead_s, 0.0, 0.0, lead_v, 0.0))
        rows.append((k, "side", 2.0 * k, 3.7, 0.0, 20.0, 0.0))                # never laterally overlapping
    rows.append((5, "x", 120.0, 3.7, 0.0, 20.0, 0.0))
    rows.append((5, "y", 123.0, 3.7, 0.0, 20.0, 0.0))                         # x and y overlap at step 5
    log = make_log(ego, rows, sumo_collisions=((0.5, "x", "y"), (0.7, "far1", "far2")))
    m = compute_traffic(log, [], target_distance_m=150.0, lane_of=lambda s, d: lane_index(d, LANES, LANE_W))
    assert m.ego_min_ttc_vehicle == "lead" and m.ego_min_gap_vehicle == "lead"
    # the gap shrinks from 25.5 m at 5 m/s to 5.5 m at step 40 (TTC 1.1 s), then holds
    assert m.ego_min_gap_m == pytest.approx(5.5, abs=1e-9)
    assert m.ego_min_ttc_s == pytest.approx(1.1, abs=1e-9) and m.ego_min_ttc_time_s == pytest.approx(4.0)
    assert m.ego_travel_time_s == pytest.approx(7.5, abs=1e-9) and m.ego_mean_speed_mps == pytest.approx(20.0)
    by_pair = {frozenset(c.vehicles): c for c in m.collisions}
    assert by_pair[frozenset(("x", "y"))].source == "both"
    assert by_pair[frozenset(("far1", "far2"))].source == "sumo"  # outside the radius: SUMO alone saw it
    assert not any(c.ego_involved for c in m.collisions)
    assert m.pending_final == 2 and traffic_to_json(m)["insertion_backlog_final"] == 2


def test_hard_braking_behind_the_ego_after_its_lane_change():
    n_t = 60
    ego = cruise(n_t, 100.0, 0.0, 25.0)
    ego[20:, 1] = 3.7  # the ego is in lane 1 from step 20 (its lane change at t = 2.0 s)
    rows = []
    for k in range(n_t):
        a_behind = -4.0 if 25 <= k <= 27 else 0.0       # behind in lane 1, brakes 0.5 s after: counted once
        rows.append((k, "behind", 90.0 + 25.0 * k * 0.1, 3.7, 0.0, 25.0, a_behind))
        a_other = -5.0 if 25 <= k <= 27 else 0.0        # behind but in lane 0: not caused by the ego's change
        rows.append((k, "lane0", 80.0 + 25.0 * k * 0.1, 0.0, 0.0, 25.0, a_other))
        a_late = -6.0 if k == 55 else 0.0               # lane 1, but 3.5 s after the change
        rows.append((k, "late", 70.0 + 25.0 * k * 0.1, 3.7, 0.0, 25.0, a_late))
    log = make_log(ego, rows)
    m = compute_traffic(log, [(2.0, 1)], lane_of=lambda s, d: lane_index(d, LANES, LANE_W))
    assert [(h.vehicle_id, h.decel_mps2) for h in m.hard_braking] == [("behind", 4.0)]
    assert m.hard_braking[0].time_s == pytest.approx(2.5)


def test_traffic_archive_and_csv_round_trip(tmp_path):
    from hgtp_sumo.runner.run_folder import TRAFFIC_CSV_COLUMNS, load_episode, save_episode, traffic_csv

    ego = cruise(5, 0.0, 0.0, 20.0)
    log = make_log(ego, [(k, f"c{k % 2}", 30.0 + k, 3.7, 0.01, 19.0, -0.5) for k in range(5)])
    save_episode(log, tmp_path / "e.npz")
    back = load_episode(tmp_path / "e.npz")
    for f in dataclasses.fields(TrafficLog):
        a, b = getattr(log.traffic, f.name), getattr(back.traffic, f.name)
        if isinstance(a, np.ndarray):
            assert np.array_equal(a, b), f.name
        elif isinstance(a, float) and math.isnan(a):
            assert math.isnan(b), f.name
        else:
            assert a == b, f.name
    lines = traffic_csv(log).splitlines()
    assert lines[0].split(",") == list(TRAFFIC_CSV_COLUMNS) and len(lines) == 1 + 5
    assert lines[2].split(",")[:3] == ["0.100", "c1", "car"]


def test_an_unknown_final_backlog_is_not_reported_as_zero():
    # SUMO failed before the end: the loop records the backlog as unknown ({"unknown": -1})
    import dataclasses

    log = make_log(cruise(11, 0.0, 0.0, 20.0), [(0, "a", 50.0, 0.0, 0.0, 20.0, 0.0)])
    log = dataclasses.replace(log, traffic=dataclasses.replace(log.traffic, pending_by_flow_final={"unknown": -1}))
    m = compute_traffic(log, [], target_distance_m=150.0, lane_of=lambda s, d: lane_index(d, LANES, LANE_W))
    assert m.pending_final is None and traffic_to_json(m)["insertion_backlog_final"] is None
