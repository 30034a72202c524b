"""The extract of the authors' 112 logged runs (``hgtp_sumo/reproduce/authors_runs.json``) against
values read by hand from their raw pickles (vis units, their frame), their settings in our
vocabulary, the overrides that configure our scenario files as their runs, and the classifier
on their own logs."""

import math

import numpy as np
import pytest

from hgtp_sumo.reproduce.authors_data import THEIRS, episode_log, load_authors_runs, overrides_for, rms_position_difference, \
    scenario_file
from hgtp_sumo.config import load_scenario
from hgtp_sumo.config.tactical import TacticalConfig, VehicleModelConfig
from hgtp_sumo.reproduce.authors import classify_authors

M = 3.7 / 0.13  # metres per vis unit (their constants.METERS_TO_VIS = 0.13 / 3.7)


@pytest.fixture(scope="module")
def runs():
    return {r.id: r for r in load_authors_runs()}


def test_loader_against_hand_read_raw_values(runs):
    # all_case_studies/3d_strat_val_lsr_no_hessian_overtaking_vs_simple_optimizer_car, raw pickle:
    # robot step 1 (t = 0.1): x0 = [6.88e-18, 0.11243243243243245, 1.5549901708519842, 1.127849815684489],
    #   plan[0] = [-0.009409969448983826, -0.0907562863799065]; human step 0: [0, 0.7, pi/2, 1.1243243243243244]
    # robot step 60 (t = 6.0): x0 = [0.10655228241942218, 7.373364492715428, 1.6004717672405284, 1.3525212691172284]
    # human step 60: [0.007172542424792574, 7.249691687833611, 1.5705156206466893, 1.07308624929001]
    r = runs["all_case_studies/3d_strat_val_lsr_no_hessian_overtaking_vs_simple_optimizer_car"]
    assert r.time_s[1] == pytest.approx(0.1) and r.time_s[60] == pytest.approx(6.0)
    e, h = r.ego, r.human_log
    assert h.s_m[0] == 200.0 and h.d_m[0] == pytest.approx(3.7) and h.speed_mps[0] == pytest.approx(32.0, abs=1e-3)
    assert e.s_m[1] == pytest.approx(200.0 + M * (0.11243243243243245 - 0.7), abs=1e-3)
    assert e.d_m[1] == pytest.approx(3.7, abs=1e-3)  # their lateral 0 = the left lane = our lane 1
    assert e.heading_rad[1] == pytest.approx(1.5549901708519842 - math.pi / 2, abs=1e-4)  # turning right: < 0
    assert e.speed_mps[1] == pytest.approx(M * 1.127849815684489, abs=1e-3)
    assert e.steer_rad[1] == pytest.approx(-0.009409969448983826, abs=1e-5)
    assert e.accel_mps2[1] == pytest.approx(M * -0.0907562863799065, abs=1e-3)
    # At 6.0 s their AV is in the right lane (lateral +0.1066 units = 3.03 m to the right) and
    # 3.5 m ahead of the human: d = 3.7 - 3.03 = 0.67 m > 0 (right-lane centre 0, + left).
    assert e.d_m[60] == pytest.approx(3.7 - M * 0.10655228241942218, abs=1e-3)
    assert 0.0 < e.d_m[60] < 1.85
    assert e.s_m[60] - h.s_m[60] == pytest.approx(M * (7.373364492715428 - 7.249691687833611), abs=2e-3)
    assert h.d_m[60] == pytest.approx(3.7 - M * 0.007172542424792574, abs=1e-3)
    assert e.heading_rad[60] > 0.0  # steering back left


def test_hard_merge_start_and_a_late_sample(runs):
    # follower_studies/4d_strat_val_max_speed_prev_steer_no_hessian_hard_merging_vs_follower_car, raw:
    # robot step 0 [0.13, 0.0, pi/2, 1.1243...]; human step 0 [0.0, 0.3, pi/2, 1.1243...];
    # robot step 150 [0.010713712485029815, 19.109605677195614, ...], human [0.010759775390745085, 16.588620775773244, ...]
    r = runs["follower_studies/4d_strat_val_max_speed_prev_steer_no_hessian_hard_merging_vs_follower_car"]
    assert r.ego.d_m[0] == pytest.approx(0.0) and r.human_log.d_m[0] == pytest.approx(3.7)  # right / left lane
    assert r.ego.s_m[0] == pytest.approx(200.0 - 0.3 * M, abs=1e-3)  # 8.54 m behind, as scenarios/hard_merge.yaml
    assert r.ego.s_m[150] - r.human_log.s_m[150] == pytest.approx(M * (19.109605677195614 - 16.588620775773244), abs=2e-3)
    assert r.ego.d_m[150] == pytest.approx(3.7 - M * 0.010713712485029815, abs=1e-3)


def test_settings_in_our_vocabulary(runs):
    rs = list(runs.values())
    assert len(rs) == 112
    assert sum(r.study == "all_case_studies" for r in rs) == 56 and sum(r.human == "follower" for r in rs) == 56
    assert all(r.human == ("optimizer" if r.study == "all_case_studies" else "follower") for r in rs)
    assert {r.scenario for r in rs} == {"easy_merge", "hard_merge", "overtaking", "far_overtaking"}
    assert all(r.beta == 1.0 and not r.second_order and r.opt_timeout_s is None for r in rs)
    assert sorted(r.duration_s for r in rs if r.steps != 151) == [29.9, 29.9]  # the two 300-step 4D runs
    assert {r.config_name for r in rs if r.planner.startswith("hierarchical")} == {
        "hierarchical_3d/lsr", "hierarchical_3d/prev_opt", "hierarchical_4d/lsr", "hierarchical_4d/prev_opt",
        "hierarchical_4d/maintain_speed_prev_steer", "hierarchical_4d/max_speed_prev_steer"}
    # Two folders are named otherwise than their logged config.
    odd = {r.id: r.config_name for r in rs if r.notes}
    assert odd == {"all_case_studies/long_prev_opt_no_hessian_easy_merging_vs_simple_optimizer_car": "tactical/prev_opt",
                   "all_case_studies/short_prev_opt_no_hessian_hard_merging_vs_simple_optimizer_car":
                       "tactical_long (M = 15)/prev_opt"}
    # Their reward weights, goal speeds and control bounds are those of our `paper` preset.
    paper = TacticalConfig.preset("paper")
    veh = VehicleModelConfig()
    for r in rs:
        for who, ours in (("ego", paper.leader), ("ego_model_of_human", paper.follower), ("human", paper.follower)):
            w = r.rewards[who]
            for k in ("lane", "edge", "other_car", "behind", "control", "goal_speed_mps"):
                assert w[k] == pytest.approx(getattr(ours, k)), (r.id, who, k)
            assert tuple(w["lane_gains"]) == tuple(ours.lane_gains)
            assert w["speed_per_mps2"] == pytest.approx(ours.speed_per_mps2, rel=1e-9)
        if r.id == "all_case_studies/long_prev_opt_no_hessian_easy_merging_vs_simple_optimizer_car":
            # the odd one: twice the steering, four times the acceleration bounds
            assert r.control_bounds["ego"]["steer_max_rad"] == pytest.approx(2 * veh.steer_max_rad, abs=1e-3)
            assert r.control_bounds["ego"]["accel_min_mps2"] == pytest.approx(-20.0, abs=0.01)
            continue
        # their model of the human inside the robot's game: HIERARCHICAL_HUMAN_CONTROL_BOUNDS
        assert r.control_bounds["ego_model_of_human"] == {"steer_min_rad": -0.104, "steer_max_rad": 0.104,
                                                          "accel_min_mps2": -2.498923, "accel_max_mps2": 2.498923}
        for b in (r.control_bounds["ego"], r.control_bounds["human"]):
            assert b["steer_max_rad"] == pytest.approx(veh.steer_max_rad, abs=1e-4)
            assert b["accel_min_mps2"] == pytest.approx(veh.accel_min_mps2, abs=0.01)
            assert b["accel_max_mps2"] == pytest.approx(veh.accel_max_mps2, abs=0.01)


def test_overrides_configure_our_scenario_as_their_run(runs):
    seen = set()
    for r in runs.values():
        sc = load_scenario(scenario_file(r), overrides_for(r))  # validated, no SUMO
        c = sc.config
        drv = c.ego.driver
        assert drv.type == r.planner and drv.tactical.horizon_steps == r.horizon_steps
        # their NestedMaximizer starts its model of the human from the robot's scheme, bounded
        # by HIERARCHICAL_HUMAN_CONTROL_BOUNDS (steering 0.104 rad, +-0.0878 vis units/s^2)
        assert r.ego_model_of_human_init == r.ego_init and r.human_init == "prev_opt"
        assert tuple(drv.tactical.solver.inits) == (r.ego_init,) and drv.tactical.solver.follower_init == r.ego_init
        fb = drv.tactical.follower_bounds
        assert fb.steer_max_rad == 0.104 and fb.accel_max_mps2 == pytest.approx(2.4989, abs=1e-4)
        assert fb.accel_min_mps2 == -fb.accel_max_mps2
        assert drv.tactical.solver.method == "nested" and drv.tactical.solver.influence is False
        assert drv.tactical.solver.ftol == THEIRS.ftol == 1e-10
        assert c.simulation.duration_s == pytest.approx(r.duration_s)
        h = c.humans[0].driver
        assert h.type == r.human
        if r.human == "optimizer":
            assert h.tactical.horizon_steps == r.horizon_steps and tuple(h.tactical.solver.respond_inits) == ("previous",)
            assert h.tactical.follower_bounds is None  # SimpleOptimizerCar: her own car's bounds
            assert h.tactical.vehicle.accel_min_mps2 == pytest.approx(max(r.control_bounds["human"]["accel_min_mps2"],
                                                                          -15.0), abs=0.01)
        if r.planner.startswith("hierarchical"):
            assert drv.strategic.beta == r.beta
        b = r.control_bounds["ego"]
        assert drv.tactical.vehicle.steer_max_rad == pytest.approx(b["steer_max_rad"], abs=1e-3)
        assert drv.tactical.vehicle.accel_max_mps2 == pytest.approx(b["accel_max_mps2"], abs=0.01)
        assert drv.tactical.vehicle.accel_min_mps2 == pytest.approx(max(b["accel_min_mps2"], -15.0), abs=0.01)
        # our scenario's start is theirs (to 2 cm)
        assert c.ego.start.s_m == pytest.approx(r.ego.s_m[0], abs=0.05)
        assert c.humans[0].start.s_m == pytest.approx(r.human_log.s_m[0], abs=0.05)
        seen.add(sc.run_name)
    assert len(seen) == 112


def test_their_logs_in_the_paper_words(runs):
    o = classify_authors(runs["all_case_studies/3d_strat_val_lsr_no_hessian_overtaking_vs_simple_optimizer_car"])
    assert o.kind == "overtook_merged_back" and o.scenario_kind == "overtake"
    assert o.out_time_s == pytest.approx(3.9, abs=0.3) and o.back_time_s == pytest.approx(6.6, abs=0.3)
    o = classify_authors(runs["all_case_studies/short_lsr_no_hessian_hard_merging_vs_simple_optimizer_car"])
    assert o.kind == "passed_not_merged" and o.final_gap_m > 10.0  # the paper: tactical passes, does not merge
    o = classify_authors(runs["all_case_studies/short_prev_opt_no_hessian_overtaking_vs_simple_optimizer_car"])
    assert o.kind == "stayed_behind" and not o.lane_change_times_s


def test_episode_log_and_rms():
    r = load_authors_runs()[0]
    log = episode_log(r)
    assert log.states.shape == (r.steps, 2, 4) and log.vehicle_ids == ("ego", "human")
    t = np.arange(5) * 0.1
    a = np.zeros((5, 4))
    b = a.copy()
    b[:, 0] = 3.0
    b[:, 1] = 4.0
    assert rms_position_difference(t, a, t, b) == pytest.approx(5.0)
    # only the common steps count: b shifted by one step
    assert rms_position_difference(t, a, t[1:], b[1:]) == pytest.approx(5.0)
    b[0, :2] = 0.0
    assert rms_position_difference(t, a, t, b) == pytest.approx(math.sqrt(4 * 25.0 / 5))
    assert math.isnan(rms_position_difference(t, a, t + 10.0, b))


def test_steer_reference_carries_their_bounded_control_barrier():
    from hgtp_sumo.reproduce.authors_data import steer_reference_rad

    b, w, wc, wb = 0.26 / 3.0, 0.05, -0.1, -50.0

    def theirs(u):  # feature.control (steering part) + feature.bounded_control (steering only)
        return wc * (u / b) ** 2 + wb * (math.exp((u - b) / w) + math.exp((-b - u) / w))

    ref = steer_reference_rad(wc, wb, b)
    h = 1e-4
    curvature = (theirs(h) - 2 * theirs(0.0) + theirs(-h)) / h**2  # their d2/du2 at 0
    assert wc * 2.0 / ref**2 == pytest.approx(curvature, rel=1e-6)
    assert ref == pytest.approx(0.00531, abs=1e-5)  # ~16x below the bound: steering ~266x dearer
    assert steer_reference_rad(wc, 0.0, b) == pytest.approx(b)  # no barrier: their plain control term
    # the diagnostic's other end: the quadratic through their barrier's value at the bound
    sec = steer_reference_rad(wc, wb, b, match="bound")
    assert wc * (b / sec) ** 2 == pytest.approx(theirs(b) - theirs(0.0), rel=1e-9)
    assert sec < ref
    with pytest.raises(ValueError, match="match"):
        steer_reference_rad(wc, wb, b, match="secant")


def test_mapping_switches_one_setting_at_a_time(runs):
    """Each field of the mapping turns one of their code's settings back to ours; the diagnostic
    variants change the start by 1 cm or the barrier's quadratic and nothing else."""
    from dataclasses import replace

    from hgtp_sumo.reproduce.authors_data import Mapping
    from hgtp_sumo.reproduce.authors import VARIANTS, variant_overrides

    r = runs["all_case_studies/3d_strat_val_lsr_no_hessian_overtaking_vs_simple_optimizer_car"]
    base = load_scenario(scenario_file(r), overrides_for(r)).config
    old = load_scenario(scenario_file(r), overrides_for(r, mapping=Mapping(
        model_of_human_init="logged", model_of_human_bounds=False, ftol=None, max_iter=None, inner_max_iter=None))).config
    assert old.ego.driver.tactical.solver.follower_init == "prev_opt" and old.ego.driver.tactical.follower_bounds is None
    assert old.ego.driver.tactical.solver.ftol == 1e-8
    assert (old.ego.driver.tactical.solver.max_iter, old.ego.driver.tactical.solver.inner_max_iter) == (30, 20)
    assert (base.ego.driver.tactical.solver.max_iter, base.ego.driver.tactical.solver.inner_max_iter) == (200, 200)
    assert old.humans[0].driver.tactical.solver.max_iter == 30 and base.humans[0].driver.tactical.solver.max_iter == 200
    with pytest.raises(ValueError, match="model_of_human_init"):
        overrides_for(r, mapping=Mapping(model_of_human_init="human"))
    for v in VARIANTS:
        m, extra = variant_overrides(r, v)
        c = load_scenario(scenario_file(r), overrides_for(r, extra, m)).config
        if v.startswith("start"):
            assert c.ego.start.s_m - base.ego.start.s_m == pytest.approx(0.01 if "+" in v else -0.01, abs=1e-9)
            assert c.ego.driver == base.ego.driver
        elif v == "barrier at the bound":
            assert c.ego.start == base.ego.start
            assert c.ego.driver.tactical.leader.control_ref_steer_rad < base.ego.driver.tactical.leader.control_ref_steer_rad
            assert c.ego.driver.tactical.solver == base.ego.driver.tactical.solver
        else:  # solver further: only the stops of every solve (the AV's and the optimizer human's)
            assert v == "solver further" and c.ego.start == base.ego.start
            sol, b0 = c.ego.driver.tactical.solver, base.ego.driver.tactical.solver
            assert (sol.ftol, sol.max_iter, sol.inner_max_iter) == (1e-12, 1000, 1000)
            assert sol.model_copy(update={"ftol": b0.ftol, "max_iter": b0.max_iter, "inner_max_iter": b0.inner_max_iter}) == b0
            assert c.ego.driver.tactical.leader == base.ego.driver.tactical.leader
            hs = c.humans[0].driver.tactical.solver
            assert (hs.ftol, hs.max_iter) == (1e-12, 1000)
    assert replace(THEIRS, steer_barrier="curvature") == THEIRS
    # the authors had no safety envelope: every run of reproduce --authors-runs is raw
    from hgtp_sumo.reproduce.authors import EXTRA_OVERRIDES

    assert load_scenario(scenario_file(r), overrides_for(r, EXTRA_OVERRIDES)).config.safety.enabled is False
    assert base.safety.enabled is True  # our scenario's default, which the extra overrides turn off


def test_cli_has_the_authors_runs_flag():
    from hgtp_sumo.cli import build_parser

    a = build_parser().parse_args(["reproduce", "--authors-runs", "--workers", "2", "--resume"])
    assert a.authors_runs and a.resume and a.workers == 2 and not a.keep_last
    assert build_parser().parse_args(["reproduce", "--authors-runs", "--keep-last"]).keep_last
    assert not build_parser().parse_args(["reproduce"]).authors_runs
