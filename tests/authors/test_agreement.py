"""Agreement rules, the trivial baseline, trajectory agreement and run selection
(hgtp_sumo.reproduce.agreement / .selection), on constructed descriptors and the committed extract."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from hgtp_sumo.reproduce.authors_data import load_authors_runs, rms_position_difference
from hgtp_sumo.metrics.descriptors import OutcomeDescriptor
from hgtp_sumo.reproduce.agreement import (
    CHANGE_TIME_TOL_S, PART_M, agreement, outcome_key, trajectory_agreement, trivial_baseline,
)
from hgtp_sumo.reproduce.selection import SelectionError, select, split_ids

MERGED = OutcomeDescriptor(ego_lanes=(0, 1), ego_change_times_s=(4.0,), human_lanes=(1,), human_change_times_s=(),
                           final_order="ahead", final_rel_s_m=30.0, band_m=4.5, target_lane=1, human_yield_m=0.4,
                           human_yielded=False, merge_time_s=4.0)


def test_identical_and_within_the_time_tolerance_agree():
    assert agreement(MERGED, MERGED).agrees and agreement(MERGED, MERGED).differences == ()
    later = replace(MERGED, ego_change_times_s=(4.0 + CHANGE_TIME_TOL_S,), final_rel_s_m=10.0)
    assert agreement(MERGED, later).agrees  # final gap and the change exactly 1 s later: same outcome


def test_each_descriptor_can_make_a_disagreement():
    cases = {
        "AV change 1 at 4.0 vs 5.2 s": replace(MERGED, ego_change_times_s=(5.2,)),
        "AV lanes 0→1 vs 0": replace(MERGED, ego_lanes=(0,), ego_change_times_s=(), final_order="alongside"),
        "ends ahead (+30.0 m) vs alongside (-1.6 m)": replace(MERGED, final_order="alongside", final_rel_s_m=-1.6),
        "she kept her lane (0.4 m) vs yielded (1.2 m)": replace(MERGED, human_yielded=True, human_yield_m=1.2),
        "her lanes 1 vs 1→0": replace(MERGED, human_lanes=(1, 0), human_change_times_s=(3.0,)),
        "collision no vs yes": replace(MERGED, collision=True),
    }
    for text, other in cases.items():
        a = agreement(MERGED, other)
        assert not a.agrees and any(text in d for d in a.differences), (text, a.differences)
    # her lane changes are timed as well
    hers = replace(MERGED, human_lanes=(1, 0), human_change_times_s=(3.0,))
    assert not agreement(hers, replace(hers, human_change_times_s=(4.5,))).agrees
    assert agreement(hers, replace(hers, human_change_times_s=(3.9,))).agrees
    # alongside is its own value: not "behind"
    side = replace(MERGED, ego_lanes=(0,), ego_change_times_s=(), final_order="alongside", final_rel_s_m=-2.0)
    assert not agreement(side, replace(side, final_order="behind", final_rel_s_m=-43.0)).agrees
    # every differing part is named
    assert len(agreement(MERGED, replace(MERGED, human_yielded=True, collision=True)).differences) == 2


def test_outcome_key_leaves_out_timing_and_gaps():
    assert outcome_key(MERGED) == outcome_key(replace(MERGED, ego_change_times_s=(9.0,), final_rel_s_m=5.0))
    assert outcome_key(MERGED) != outcome_key(replace(MERGED, final_order="alongside"))


def test_trivial_baseline_guesses_the_most_common_outcome_with_median_times():
    behind = replace(MERGED, ego_lanes=(0,), ego_change_times_s=(), final_order="behind", final_rel_s_m=-20.0,
                     merge_time_s=None)
    runs = [("a", replace(MERGED, ego_change_times_s=(t,))) for t in (1.0, 1.2, 3.0)] + [("a", behind)]
    runs += [("b", behind), ("b", replace(behind, final_order="alongside")), ("b", behind)]
    base = trivial_baseline(runs)
    guess, n_key, n_group = base.guesses["a"]
    assert (n_key, n_group) == (3, 4) and guess.ego_lanes == (0, 1) and guess.ego_change_times_s == (1.2,)
    # a: 1.0 and 1.2 are within 1 s of 1.2, 3.0 is not, the behind run has other lanes; b: the two behind runs
    assert base.hit == (True, True, False, False, True, False, True) and (base.hits, base.total) == (4, 7)
    # ties: the outcome seen first
    assert trivial_baseline([("c", behind), ("c", MERGED)]).guesses["c"][0].final_order == "behind"
    # scored on other runs than those the guesses come from
    sub = trivial_baseline(runs, [("b", behind), ("a", MERGED)])
    assert (sub.hits, sub.total) == (1, 2) and sub.hit == (True, False)
    with pytest.raises(ValueError, match="no reference runs"):
        trivial_baseline(runs, [("z", MERGED)])


def test_trajectory_agreement_rms_and_parting_time():
    t = np.round(np.arange(0, 101) * 0.1, 10)
    a = np.zeros((t.size, 4))
    b = a.copy()
    b[:, 0] = np.where(t >= 4.0, 0.5 * (t - 4.0), 0.0)  # apart from 4 s, by 0.5 m/s
    r = trajectory_agreement(t, a, t, b)
    assert r.parting_time_s == pytest.approx(6.1)  # first step more than PART_M = 1 m apart
    assert PART_M == 1.0 and r.common_s == pytest.approx(10.0)
    assert r.rms_m == pytest.approx(math.sqrt(np.mean(b[:, 0] ** 2)))
    assert r.rms_m == pytest.approx(rms_position_difference(t, a, t, b))
    assert trajectory_agreement(t, a, t, a).parting_time_s is None  # never part
    # only the common steps count; none in common: NaN
    late = trajectory_agreement(t, a, t[50:], b[50:])
    assert late.common_s == pytest.approx(5.0) and late.parting_time_s == pytest.approx(6.1)
    assert math.isnan(trajectory_agreement(t, a, t + 20.0, b).rms_m)


@pytest.fixture(scope="module")
def runs():
    return load_authors_runs()


def test_select_by_id_folder_short_id_config_and_planner(runs):
    r = runs[5]
    folder = r.id.split("/", 1)[1]
    assert [x.id for x in select(runs, [r.id, folder, r.short_id])] == [r.id]  # the same run once
    assert [x.id for x in select(runs, [runs[9].id, r.id])] == [runs[9].id, r.id]  # in the order given
    cfg = select(runs, config="hierarchical_4d/max_speed_prev_steer")
    assert len(cfg) == 8 and {x.config_name for x in cfg} == {"hierarchical_4d/max_speed_prev_steer"}
    long = select(runs, config="tactical_long")  # every tactical_long configuration, M = 15 included
    assert len(long) == 40 and {x.planner for x in long} == {"tactical_long"}
    assert "tactical_long (M = 15)/prev_opt" in {x.config_name for x in long}
    assert len(select(runs)) == 112
    assert split_ids(" a, b,,c ") == ["a", "b", "c"]


def test_a_bad_name_is_one_line_with_close_names(runs):
    with pytest.raises(SelectionError) as e:
        select(runs, ["3d_strat_val_lsr_no_hessian_overtaking_vs_simple_optimiser_car"])
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith("--ids: no authors' run")
    assert "all_case_studies/3d_strat_val_lsr_no_hessian_overtaking_vs_simple_optimizer_car" in msg
    with pytest.raises(SelectionError, match=r"--config: no configuration 'hierarchical_4d/lrs'; close: .*hierarchical_4d/lsr"):
        select(runs, config="hierarchical_4d/lrs")


def test_tally_line_and_report_structure():
    from hgtp_sumo.reproduce.report import parse_tally, structure, tally_line

    line = tally_line(89, 78, 112)
    assert line == "Agreement with the authors' runs: **89 of 112** (trivial baseline **78 of 112**)"
    assert parse_tally(f"# T\n\n{line}\n") == (89, 78, 112)
    assert parse_tally("Agreement with the authors' runs: **89 of 112** (trivial baseline **78 of 100**)") is None
    text = "# T\n\n## A\n\n| x | y |\n|---|---|\n| 1 | 2 |\n\n### only some runs\n\n## B\n\nNone.\n"
    assert structure(text) == ["# T", "## A", "| x | y |", "## B"]
