"""``outputs: {tripinfo, statistics, ssm}``: SUMO's own files in the run folder, read back into
``metrics.json`` beside our figures -- and where the two views differ (real libsumo, highway2).

- An in-lane approach: the ego (externally driven, 20 m/s) closes on a slower car in its lane.
  SUMO's SSM device on the ego and our geometry agree on the smallest TTC.
- The same approach with the ego near its lane's left line behind a car near the right line of
  the left lane:
  the boxes overlap laterally (ours: a TTC), but the leader is on another lane for SUMO (its SSM
  records nothing).
- An aborted cut-in whose flank swings into the ego: ours is a collision, SUMO counts none
  (statistics and collision list), the files say so.
- A plain rear-end collision: both count it.
"""

from __future__ import annotations

import json
import math

import pytest

from hgtp_sumo.metrics.sumo_outputs import read_ssm, read_statistics, read_tripinfo
from hgtp_sumo.runner.run import run_scenario

OUTPUTS = {"plot": False, "tripinfo": True, "statistics": True, "ssm": True}


def _run(make_scenario, tmp_path, ego_start, human_start, human_driver, duration_s, name):
    sc = make_scenario({
        "name": name,
        "simulation": {"duration_s": duration_s, "seed": 3},
        "ego": {"id": "ego", "start": ego_start, "driver": {"type": "constant"}},
        "humans": [{"id": "human", "start": human_start, "driver": human_driver}],
        "success": {"kind": "no_collision"},
        # collisions and near misses made on purpose: the safety envelope would prevent them
        "safety": {"enabled": False},
        "outputs": OUTPUTS,
    })
    res = run_scenario(sc, tmp_path)
    assert res.ok, res.reason
    for f in ("tripinfo.xml", "statistics.xml", "ssm.xml", "metrics.json", "trajectory.csv"):
        assert (res.run_dir / f).is_file(), f
    m = json.loads((res.run_dir / "metrics.json").read_text())
    return res, m


def test_in_lane_approach_ttc_agrees(make_scenario, tmp_path):
    res, m = _run(make_scenario, tmp_path, {"s_m": 200.0, "lane": 0, "speed_mps": 20.0},
                  {"s_m": 240.0, "lane": 0, "speed_mps": 15.0}, {"type": "constant"}, 6.0, "approach")
    sumo = m["sumo"]
    # gap 40 - 4.5 = 35.5 m closing at 5 m/s: TTC 7.1 s at the start, 1.1 s after 6 s
    assert sumo["ssm"]["conflicts"] == 1 and sumo["ssm"]["foes"] == ["human"]
    assert sumo["ssm"]["min_ttc_s"] == pytest.approx(1.1, abs=0.011)
    assert m["humans"]["human"]["min_ttc_s"] == pytest.approx(1.1, abs=1e-6)
    assert sumo["vs_ours"]["differ"] == []
    assert sumo["statistics"]["collisions"] == 0 and sumo["statistics"]["teleports"] == 0
    # the ego never arrives (externally driven): its trip is in the file as unfinished
    trips = {t.vehicle_id: t for t in read_tripinfo(res.run_dir / "tripinfo.xml")}
    assert set(trips) == {"ego", "human"} and not trips["ego"].finished
    assert sumo["ego_trip"]["route_length_m"] == pytest.approx(20.0 * 6.0, abs=2.1)


def test_offset_approach_ttc_only_ours(make_scenario, tmp_path):
    # The ego's centre at d = 1.6 m (lane 0: the lane line is at 1.85 m), the human's at 3.0 m
    # (lane 1): the 1.8 m wide boxes overlap laterally by 0.4 m, so ours measures a TTC; SUMO,
    # which sees the leader on the other lane, does not.
    _, m = _run(make_scenario, tmp_path, {"s_m": 200.0, "d_m": 1.6, "speed_mps": 20.0},
                {"s_m": 240.0, "d_m": 3.0, "speed_mps": 15.0}, {"type": "constant"}, 6.0, "offset")
    assert m["humans"]["human"]["min_ttc_s"] == pytest.approx(1.1, abs=1e-6)
    assert m["sumo"]["ssm"]["conflicts"] == 0 and m["sumo"]["ssm"]["min_ttc_s"] is None
    assert m["sumo"]["vs_ours"]["differ"] == ["ego_min_ttc_s"]


def test_sideswipe_collision_only_ours(make_scenario, tmp_path):
    swerve = {"type": "scripted", "lane_change_duration_s": 2.0,
              "profile": [{"t_s": 1.0, "speed_mps": 30.0, "lane": 0}, {"t_s": 1.5, "speed_mps": 30.0, "lane": 1}]}
    res, m = _run(make_scenario, tmp_path, {"s_m": 100.0, "d_m": 0.7, "speed_mps": 30.0},
                  {"s_m": 100.0, "lane": 1, "speed_mps": 30.0}, swerve, 5.0, "sideswipe")
    assert m["collision"] and m["collision_count"] == 1
    st = read_statistics(res.run_dir / "statistics.xml")
    assert st.collisions == 0
    vs = m["sumo"]["vs_ours"]
    assert vs["ego_collision"] == {"ours": True, "sumo": False}
    assert vs["collisions"] == {"ours": 1, "sumo": 0}
    assert "ego_collision" in vs["differ"] and "collisions" in vs["differ"]


def test_rear_end_collision_counted_by_both(make_scenario, tmp_path):
    res, m = _run(make_scenario, tmp_path, {"s_m": 80.0, "lane": 0, "speed_mps": 30.0},
                  {"s_m": 100.0, "lane": 0, "speed_mps": 24.0}, {"type": "constant"}, 4.0, "rear_end")
    vs = m["sumo"]["vs_ours"]
    assert vs["ego_collision"] == {"ours": True, "sumo": True}
    assert vs["collisions"]["sumo"] >= 1 and "ego_collision" not in vs["differ"]
    conflicts = read_ssm(res.run_dir / "ssm.xml")
    assert conflicts and conflicts[0].foe == "human"
    assert min(c.min_ttc_s for c in conflicts if math.isfinite(c.min_ttc_s)) < 0.2
