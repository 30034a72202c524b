"""metrics.json is the JSON form of the typed EpisodeMetrics, written and read in one place
(hgtp_sumo.runner.run_folder): files written before the metrics were typed read back and re-serialise to
the same bytes, and the typed result gives what the old dict consumers read."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from metrics_logs import build_log, straight

from hgtp_sumo.config.scenario import SuccessConfig
from hgtp_sumo.metrics import compute
from hgtp_sumo.metrics.episode import EpisodeMetrics
from hgtp_sumo.runner.run_folder import load_metrics, metrics_from_json, metrics_to_json, save_metrics

OLD = Path(__file__).resolve().parents[1] / "data" / "metrics"


@pytest.mark.parametrize("name", ["two", "adaptive", "crash", "shield", "traffic"])
def test_old_metrics_files_read_back_typed_and_write_the_same_bytes(name, tmp_path):
    src = OLD / f"{name}.json"
    m = load_metrics(src)
    assert isinstance(m, EpisodeMetrics) and m.started
    save_metrics(m, tmp_path / "metrics.json")
    assert (tmp_path / "metrics.json").read_text() == src.read_text()
    d = json.loads(src.read_text())
    # the typed figures are the file's
    assert m.success == d["success"] and m.collision == d["collision"]
    assert m.ego_lane_change_times_s == tuple(d["ego_lane_change_times_s"])
    assert m.trajectory_hash == d["trajectory_hash"] and m.wall_s == d["wall_s"]
    lead = d["final_lead_m"]
    assert (math.isnan(m.final_lead_m) and lead is None) or m.final_lead_m == lead
    assert m.shield_interventions == d["shield_interventions"]
    assert m.safety.intervention_rate == d["safety"]["intervention_rate"]
    if name == "traffic":
        assert m.traffic is not None and m.sumo.statistics.collisions == d["sumo"]["statistics"]["collisions"]
        assert m.sumo.trips.count == d["sumo"]["trips"]["count"] and m.sumo.ego_trip is not None
        assert len(m.traffic.hard_braking) == d["traffic_hard_braking_caused"]
    if name == "crash":
        assert m.safety.causes[0].cause == "ego_rear_end" and m.ego_caused_collisions == 1
        assert m.sumo.ssm.min_ttc_foe == "cutter" and m.sumo.vs_ours.differ == () and m.sumo.statistics is None
    if name == "adaptive":
        assert m.belief.map_final == d["belief_map_final"] and m.belief.hypotheses == tuple(d["belief_hypotheses"])


def test_a_computed_episode_round_trips_and_the_short_forms_keep_their_keys():
    ego, hum = straight(40, 100.0, 0.0, 33.0), straight(40, 90.0, 3.7, 30.0)
    m = compute(build_log(np.stack([ego, hum], 1)), SuccessConfig())
    d = json.loads(json.dumps(metrics_to_json(m)))
    assert d["trajectory_hash"] == m.trajectory_hash and "wall_s" not in d  # wall time: set by run/attach
    assert json.loads(json.dumps(metrics_to_json(metrics_from_json(d)))) == d
    # an episode that never started (run's and attach's forms), and attach's extra keys after the hash
    run_form = {"scenario_name": "s", "config_hash": "abc", "seed": 3, "status": "failed", "reason": "why",
                "n_steps": 0, "success": False, "success_reason": "the episode never started", "wall_s": 0.5,
                "trajectory_hash": "0" * 16}
    attach_form = {"scenario_name": "a", "status": "failed", "reason": "r", "n_steps": 0, "success": False,
                   "success_reason": "the ego was never taken over", "wall_s": 1.0, "trajectory_hash": "1" * 16,
                   "ego_id": None, "takeover_time_s": None, "backend": "libsumo", "sumo": {"files": [], "missing": []}}
    for form in (run_form, attach_form):
        back = metrics_to_json(metrics_from_json(form))
        assert list(back) == list(form) and back == form
        assert not metrics_from_json(form).started
    with pytest.raises(ValueError, match="not the content of a metrics.json.*vehicle_ids"):
        metrics_from_json({k: v for k, v in d.items() if k != "vehicle_ids"})
    assert metrics_from_json({}) is None
