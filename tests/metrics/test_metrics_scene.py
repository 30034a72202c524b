"""The scene metrics (metrics/scene.py) on synthetic logs with known partner sequences, the logged
scene rebuilt from such a log (scene/log.py), and their form in metrics.json (pure data, no SUMO)."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from metrics_logs import build_log, straight

from hgtp_sumo.config.scenario import SuccessConfig
from hgtp_sumo.metrics import compute
from hgtp_sumo.metrics.scene import compute_scene
from hgtp_sumo.runner.run_folder import metrics_from_json, metrics_to_json
from hgtp_sumo.scene.log import logged_scene, others_states, partner_states, planning_cars, scene_track

#: The ego's partner at rows 0..9 (row 10, the last observation, has no decision): a -> b is a
#: switch, b -> '' a loss, '' -> a an acquisition, a -> c a switch; the longest run is c's 3 rows.
EGO_PARTNERS = ["a", "a", "b", "b", "", "", "a", "c", "c", "c"]
EGO_OTHERS = [["b"], ["b", "c"], ["a", "c"], ["a"], [], [], ["b", "c"], ["a", "b"], ["a"], []]


def _log(with_others: bool = True):
    T = 11
    ids = ("ego", "a", "b", "c", "p")
    X = np.stack([straight(T, 100.0, 0.0, 30.0), straight(T, 130.0, 0.0, 25.0), straight(T, 90.0, 3.7, 31.0),
                  straight(T, 150.0, 3.7, 28.0), straight(T, 400.0, 3.7, 20.0)], axis=1)
    replan = np.full((T, 5), np.nan)
    replan[:10, 0] = 1.0  # the ego plans at rows 0..9
    replan[:10, 4] = 2.0  # "p" plans too, always alone; a, b, c do not plan
    log = build_log(X, ids=ids, replan_ms=replan, lengths=(4.5, 4.5, 12.0, 4.5, 4.5), widths=(1.8, 1.8, 2.5, 1.8, 1.8))
    partner = np.full((T, 5), "", dtype="<U8")
    partner[:10, 0] = EGO_PARTNERS
    others = np.full((T, 5, 2), "", dtype="<U8")
    for k, row in enumerate(EGO_OTHERS):
        others[k, 0, :len(row)] = row
    return dataclasses.replace(log, partner=partner, others=others if with_others else None)


def test_partner_switches_losses_and_acquisitions_are_counted_apart():
    sm = compute_scene(_log())
    assert planning_cars(_log()) == ("ego", "p") and [c.vehicle_id for c in sm.cars] == ["ego", "p"]
    e = sm.of("ego")
    assert e.n_decisions == 10
    assert e.partner_share == pytest.approx(0.8)
    assert (e.partner_switches, e.partner_lost, e.partner_acquired) == (2, 1, 1)
    assert e.longest_partner == "c" and e.longest_partner_s == pytest.approx(0.3)
    assert e.n_partners == 3
    assert e.others_mean == pytest.approx(sum(map(len, EGO_OTHERS)) / 10) and e.others_max == 2
    p = sm.of("p")  # a planning car that always drove alone
    assert (p.n_decisions, p.partner_share, p.partner_switches, p.partner_lost, p.partner_acquired) == (10, 0.0, 0, 0, 0)
    assert p.longest_partner is None and p.longest_partner_s == 0.0 and p.n_partners == 0 and p.others_max == 0
    assert sm.of("a") is None  # not a planning car


def test_one_partner_all_along_is_one_run_over_the_whole_episode():
    log = _log()
    partner = log.partner.copy()
    partner[:10, 0] = "a"
    e = compute_scene(dataclasses.replace(log, partner=partner)).of("ego")
    assert (e.partner_switches, e.partner_lost, e.partner_acquired, e.n_partners) == (0, 0, 0, 1)
    assert e.partner_share == 1.0 and e.longest_partner == "a" and e.longest_partner_s == pytest.approx(1.0)


def test_the_scene_at_a_step_is_the_logged_ids_with_their_logged_states():
    log = _log()
    sc = logged_scene(log, 7, "ego")
    assert sc.self_id == "ego" and sc.partner_id == "c" and sc.other_ids == ("a", "b")
    assert sc.time_s == pytest.approx(0.7)
    np.testing.assert_array_equal(sc.self_state, log.states[7, 0])
    np.testing.assert_array_equal(sc.partner_state, log.states[7, 3])
    np.testing.assert_array_equal(sc.others, log.states[7, [1, 2]])
    np.testing.assert_array_equal(sc.other_lengths_m, [4.5, 12.0])
    np.testing.assert_array_equal(sc.other_widths_m, [1.8, 2.5])
    # no prediction is made up: an empty horizon holding the states of the step
    assert sc.predictions.shape == (2, 1, 4)
    np.testing.assert_array_equal(sc.predictions[:, 0], sc.others)
    # on request, constant velocity recomputed: s advances by v dt per step
    cv = logged_scene(log, 7, "ego", horizon_steps=5, dt_s=0.2)
    assert cv.predictions.shape == (2, 6, 4) and cv.dt_s == 0.2
    np.testing.assert_allclose(cv.predictions[:, 5, 0], log.states[7, [1, 2], 0] + 5 * 0.2 * np.array([25.0, 31.0]))
    alone = logged_scene(log, 4, "ego")
    assert alone.partner_id is None and alone.partner_state is None and alone.n_others == 0
    with pytest.raises(ValueError, match="no decision at row 10"):
        logged_scene(log, 10, "ego")
    with pytest.raises(ValueError, match="'a' made no decision"):
        logged_scene(log, 3, "a")


def test_the_vectorised_tracks_agree_with_the_scene_of_each_step():
    log = _log()
    tk = scene_track(log, "ego")
    assert list(tk.steps) == list(range(10)) and list(tk.partner) == EGO_PARTNERS
    assert list(tk.n_others) == [len(r) for r in EGO_OTHERS]
    steps, ids, X = partner_states(log, "ego")
    o_steps, o_ids, OX = others_states(log, "ego")
    want_p, want_o = [], []
    for k in range(10):
        sc = logged_scene(log, k, "ego")
        if sc.partner_id:
            want_p.append((k, sc.partner_id, tuple(sc.partner_state)))
        want_o += [(k, v, tuple(x)) for v, x in zip(sc.other_ids, sc.others)]
    assert [(int(k), str(v), tuple(x)) for k, v, x in zip(steps, ids, X)] == want_p
    assert [(int(k), str(v), tuple(x)) for k, v, x in zip(o_steps, o_ids, OX)] == want_o


def test_a_log_without_others_or_partner_columns_still_summarises():
    old = _log(with_others=False)  # an archive written before the others were logged
    e = compute_scene(old).of("ego")
    assert (e.partner_switches, e.partner_lost, e.partner_acquired) == (2, 1, 1)
    assert e.others_mean == 0.0 and e.others_max == 0
    assert logged_scene(old, 7, "ego").other_ids == ()
    older = dataclasses.replace(old, partner=None)  # before the partner was logged: unknown
    assert compute_scene(older) is None
    m = compute(older, SuccessConfig(kind="no_collision"))
    assert m.scene is None and "scene" not in metrics_to_json(m)


def test_the_scene_section_of_metrics_json_round_trips():
    m = compute(_log(), SuccessConfig(kind="no_collision"))
    d = json.loads(json.dumps(metrics_to_json(m)))
    assert list(d["scene"]) == ["ego", "p"]
    assert d["scene"]["ego"]["partner_switches"] == 2 and d["scene"]["p"]["longest_partner"] is None
    back = metrics_from_json(d)
    assert back.scene == m.scene and "scene" not in back.extra
    assert json.dumps(metrics_to_json(back)) == json.dumps(d)
    # a file without the section reads back without one (and writes back without one)
    d.pop("scene")
    assert metrics_from_json(d).scene is None and "scene" not in metrics_to_json(metrics_from_json(d))
    assert not math.isnan(m.scene.of("ego").others_mean)
