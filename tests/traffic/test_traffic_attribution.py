"""Attribution of the hard-braking events (metrics/traffic.py): each event's leader (the nearest
logged vehicle ahead in the car's lane at that step) and ``via_ego`` (a chain of braking the ego
started), on a synthetic log with a cut-in chain and an unrelated braking car, against a
brute-force search; the JSON round trip, and old results (no attribution) reading back as
unknown, not False."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
from test_traffic_metrics import LANE_W, LANES, cruise, make_log

from hgtp_sumo.metrics.episode import lane_index
from hgtp_sumo.metrics.traffic import compute_traffic, joined_rows
from hgtp_sumo.runner.run_folder import metrics_from_json, metrics_to_json, traffic_from_json, traffic_to_json

OLD = Path(__file__).resolve().parents[1] / "data" / "metrics"


def lane_of(s, d):
    return lane_index(d, LANES, LANE_W)


def _scene():
    """The ego moves into lane 1 at step 20 (t = 2.0 s) 15 m ahead of A. The chain it starts: A
    brakes at 9 m/s^2 at 2.1 s; B (25 m behind A) at 4.5 at 2.6 s; C behind B and D behind C brake
    at 2.6 s too (the same step: via B, via C). F behind D brakes at 2.4 s, *before* its leader D
    does: not via D. Further back in lane 1 a slow car S (10 m/s, never braking hard) and E 15 m
    behind it braking at 5 m/s^2 at 2.3 s, and G behind E at 3.0 s: behind the ego in the lane it
    entered, so counted by hard_braking_caused, but a chain that S started, not the ego."""
    n_t = 50
    ego = cruise(n_t, 200.0, 0.0, 25.0)
    ego[20:, 1] = 3.7
    rows = []

    def car(name, s0, v, brake_steps, a_hard, d=3.7):
        for k in range(n_t):
            rows.append((k, name, s0 + v * k * 0.1, d, 0.0, v, a_hard if k in brake_steps else 0.0))

    car("A", 185.0, 25.0, (21, 22, 23), -9.0)      # 15 m behind the ego (centres)
    car("B", 160.0, 25.0, (26, 27), -4.5)
    car("D", 110.0, 25.0, (26, 28), -3.2)         # listed before its leader C: resolved in any order
    car("C", 135.0, 25.0, (26,), -3.5)
    car("F", 85.0, 25.0, (24,), -4.0)
    car("S", 60.0, 10.0, (), 0.0)
    car("E", 45.0, 10.0, (23,), -5.0)
    car("G", 20.0, 10.0, (30,), -4.0)
    car("side", 190.0, 25.0, (21,), -6.0, d=0.0)   # lane 0: not counted at all
    return make_log(ego, rows)


def test_the_chain_the_ego_started_is_via_ego_the_unrelated_braking_is_not():
    log = _scene()
    m = compute_traffic(log, [(2.0, 1)], lane_of=lane_of)
    got = {h.vehicle_id: h for h in m.hard_braking}
    assert sorted(got) == ["A", "B", "C", "D", "E", "F", "G"]  # hard_braking_caused: all of them
    assert {v: h.leader for v, h in got.items()} == {"A": "ego", "B": "A", "C": "B", "D": "C", "F": "D", "E": "S",
                                                     "G": "E"}
    assert {v for v, h in got.items() if h.via_ego} == {"A", "B", "C", "D"}
    assert all(h.via_ego is False for v, h in got.items() if v in "EFG")
    assert m.hard_braking_via_ego == 4 and len(m.hard_braking) == 7
    # bumper gaps: centres 15 m apart at 2.1 s, minus two half lengths of 4.5 m
    assert got["A"].leader_gap_m == pytest.approx(15.0 - 4.5, abs=1e-9)
    assert got["E"].leader_gap_m == pytest.approx(15.0 - 4.5, abs=1e-9)
    # the leaders agree with a brute-force search over every row of the event's step
    jr = joined_rows(log)
    lanes = lane_of(jr.s, jr.d)
    for h in m.hard_braking:
        k = int(round(h.time_s / log.dt_s))
        me = np.flatnonzero((jr.step == k) & (np.array(jr.names)[jr.veh] == h.vehicle_id))[0]
        cands = [r for r in np.flatnonzero(jr.step == k) if lanes[r] == lanes[me] and jr.s[r] > jr.s[me]]
        assert jr.names[jr.veh[min(cands, key=lambda r: jr.s[r])]] == h.leader


def test_the_chain_follows_the_same_lane_change_only_and_no_leader_is_not_via_ego():
    n_t = 70
    ego = cruise(n_t, 200.0, 0.0, 25.0)
    ego[10:20, 1] = 3.7        # into lane 1 at 1.0 s, back at 2.0 s, into lane 1 again at 3.0 s
    ego[30:, 1] = 3.7
    rows = []
    for k in range(n_t):
        rows.append((k, "A", 185.0 + 2.5 * k, 3.7, 0.0, 25.0, -6.0 if k == 12 else 0.0))
        rows.append((k, "B", 160.0 + 2.5 * k, 3.7, 0.0, 25.0, -4.0 if k == 35 else 0.0))
    m = compute_traffic(make_log(ego, rows), [(1.0, 1), (2.0, 0), (3.0, 1)], lane_of=lane_of)
    # B at 3.5 s is in the window of the first change (A braked after it: via A, via the ego) and of
    # the third (A has no event of that one: not via the ego there)
    assert [(h.vehicle_id, h.lane_change_time_s, h.leader, h.via_ego) for h in m.hard_braking] == [
        ("A", 1.0, "ego", True), ("B", 1.0, "A", True), ("B", 3.0, "A", False)]
    assert m.hard_braking_via_ego == 2
    # no logged vehicle ahead in its lane at the event's step: leader None, not via the ego
    ego3 = cruise(n_t, 300.0, 0.0, 25.0)
    ego3[10:, 1] = 3.7
    ego3[12, 1] = 0.0  # at the event's step the ego's row is in lane 0 (a weave)
    rows3 = [(k, "alone", 100.0 + 2.5 * k, 3.7, 0.0, 25.0, -5.0 if k == 12 else 0.0) for k in range(n_t)]
    m3 = compute_traffic(make_log(ego3, rows3), [(1.0, 1)], lane_of=lane_of)
    (h3,) = m3.hard_braking
    assert h3.leader is None and h3.leader_gap_m is None and h3.via_ego is False
    assert m3.hard_braking_via_ego == 0


def test_a_car_changing_into_the_lane_is_the_leader_from_the_start_of_its_manoeuvre():
    """SUMO moves a lane changer into its target lane when its manoeuvre starts: X, its centre
    still in lane 0 but heading left (0.06 rad), is the leader of the car braking behind it in
    lane 1 -- not the ego 90 m ahead. The same X driving straight, or heading right, is not."""
    n_t = 30
    ego = cruise(n_t, 300.0, 0.0, 25.0)
    ego[5:, 1] = 3.7  # the ego into lane 1 at 0.5 s

    def scene(x_psi):
        rows = []
        for k in range(n_t):
            rows.append((k, "X", 250.0 + 2.5 * k, 0.6, x_psi, 25.0, 0.0))
            rows.append((k, "Y", 210.0 + 2.5 * k, 3.7, 0.0, 28.0, -4.0 if k == 7 else 0.0))
        return compute_traffic(make_log(ego, rows), [(0.5, 1)], lane_of=lane_of)

    (h,) = scene(0.06).hard_braking
    assert (h.vehicle_id, h.leader, h.via_ego) == ("Y", "X", False)
    hs_x = 0.5 * (4.5 * np.cos(0.06) + 1.8 * np.sin(0.06))  # X's half extent along the road, turned
    assert h.leader_gap_m == pytest.approx(40.0 - hs_x - 2.25, abs=1e-9)
    for psi in (0.0, 0.004, -0.06):
        (h,) = scene(psi).hard_braking
        assert (h.leader, h.via_ego) == ("ego", True), psi


def test_the_attribution_round_trips_and_old_results_read_back_unknown(tmp_path):
    m = compute_traffic(_scene(), [(2.0, 1)], lane_of=lane_of)
    td = json.loads(json.dumps(traffic_to_json(m)))
    assert td["hard_braking_caused"] == 7 and td["hard_braking_via_ego"] == 4
    assert sorted(h["vehicle"] for h in td["hard_braking"] if h["via_ego"]) == ["A", "B", "C", "D"]
    back = traffic_from_json(td)
    assert back.hard_braking == m.hard_braking and back.hard_braking_via_ego == 4
    assert traffic_to_json(back) == td
    # an old metrics.json with an event and no attribution: unknown (None), not False, and the
    # same content written back
    d = json.loads((OLD / "traffic.json").read_text())
    old_event = {"vehicle": "main_l1.3", "time_s": 5.1, "decel_mps2": 9.0, "lane_change_time_s": 5.0, "lane": 1}
    d["traffic"]["hard_braking"] = [old_event]
    d["traffic"]["hard_braking_caused"] = d["traffic_hard_braking_caused"] = 1
    old = metrics_from_json(copy.deepcopy(d))
    (h,) = old.traffic.hard_braking
    assert h.via_ego is None and h.leader is None and old.traffic.hard_braking_via_ego is None
    assert old.traffic.bg_models_unchecked is None
    assert metrics_to_json(old) == d and "traffic_hard_braking_via_ego" not in d


def test_batch_rows_and_summary_carry_the_attributed_count_in_traffic_groups_only():
    from hgtp_sumo.runner.batch import RESULT_COLUMNS, TRAFFIC_LATE_COLUMNS, _csv_text, summarise, table_columns

    base = {"ego_driver": "hierarchical_3d", "status": "ok", "success": True, "collision": False, "min_ttc_s": 3.0,
            "ego_replan_p95_ms": 2.0, "n_steps": 10, "run_name": "r", "index": 0}
    two = [dict(base, human_driver="optimizer")]
    assert table_columns(two) == RESULT_COLUMNS
    assert _csv_text(two).splitlines()[0] == ",".join(RESULT_COLUMNS)  # the two-car table keeps its header
    assert "traffic_hard_braking_via_ego" not in summarise(two)["hierarchical_3d vs optimizer"]
    tr = [dict(base, human_driver="traffic", traffic_vph_per_lane=1500.0, traffic_hard_braking_caused=n,
               traffic_hard_braking_via_ego=v) for n, v in ((4, 1), (3, 3))]
    assert _csv_text(tr).splitlines()[0] == ",".join(RESULT_COLUMNS + TRAFFIC_LATE_COLUMNS)
    assert TRAFFIC_LATE_COLUMNS[0] == "traffic_hard_braking_via_ego"
    s = summarise(tr)["hierarchical_3d vs traffic @ 1500 veh/h/lane"]
    assert s["traffic_hard_braking_caused"] == 7 and s["traffic_hard_braking_via_ego"] == 4
    # a run whose results predate the attribution: the group's attributed count is unknown
    tr.append(dict(tr[0], traffic_hard_braking_via_ego=""))
    assert summarise(tr)["hierarchical_3d vs traffic @ 1500 veh/h/lane"]["traffic_hard_braking_via_ego"] is None
