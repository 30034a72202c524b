"""run_episode end to end with real libsumo: drivers, determinism, SUMO-native braking, faults."""

from __future__ import annotations

import json

import math

import libsumo
import numpy as np
import pytest

from hgtp_sumo.config import ConfigError

from hgtp_sumo.policies import build_all
from hgtp_sumo.policies.simple import ConstantPolicy
from hgtp_sumo.sim.loop import run_episode
from hgtp_sumo.types import Command, STATE_FIELDS

S, D, PSI, V = range(4)


def _run(scenario, **policies):
    pols = build_all(scenario)
    pols.update(policies)
    return run_episode(scenario, pols)


def test_log_layout_and_scripted_human_keeps_24_mps_in_lane(make_scenario, scenario_data):
    sc = make_scenario(scenario_data(human_driver={"type": "scripted", "speed_mps": 24.0}, duration_s=4.0))
    log = _run(sc)
    assert log.status == "ok" and log.reason == "" and STATE_FIELDS[3] == "speed_mps"
    assert log.vehicle_ids == ("ego", "human") and log.ego_id == "ego"
    assert log.states.shape == (41, 2, 4) and log.present.all()
    assert log.time_s[-1] == pytest.approx(4.0) and np.allclose(np.diff(log.time_s), 0.1)
    h = log.states[:, log.index("human")]
    assert np.all(h[:, V] == 24.0)
    assert np.allclose(h[:, D], 3.7, atol=1e-9) and np.allclose(h[:, PSI], 0.0, atol=1e-12)
    assert np.allclose(np.diff(h[:, S]), 2.4, atol=1e-9)
    e = log.states[:, 0]
    assert np.allclose(np.diff(e[:, S]), 3.0, atol=1e-9) and np.all(e[:, V] == 30.0)
    # commands of the last row are never issued; earlier rows carry the drivers' reported accel
    assert np.all(log.accel_mps2[:-1, 0] == 0.0) and np.isnan(log.accel_mps2[-1]).all()
    assert np.all(log.accel_mps2[:-1, 1] == 0.0)


def test_scripted_lane_change_is_smooth_and_ends_centred(make_scenario, scenario_data):
    T = 2.0
    sc = make_scenario(scenario_data(
        human_start={"s_m": 80.0, "lane": 1, "speed_mps": 24.0},
        human_driver={"type": "scripted", "lane_change_duration_s": T,
                      "profile": [{"t_s": 1.0, "speed_mps": 24.0, "lane": 0}]},
        ego_start={"s_m": 200.0, "lane": 0, "speed_mps": 30.0}, duration_s=5.0,
    ))
    log = _run(sc)
    assert log.status == "ok"
    h = log.states[:, 1]
    t = log.time_s
    assert np.all(h[t <= 1.0 + 1e-9, D] == pytest.approx(3.7, abs=1e-12))
    assert np.all(np.abs(h[t >= 1.0 + T - 1e-9, D]) < 1e-9)  # centred on lane 0 exactly
    vd = np.diff(h[:, D]) / log.dt_s
    peak = 1.875 * 3.7 / T  # quintic peak lateral speed
    assert np.abs(vd).max() <= peak + 1e-9 and np.abs(vd).max() > 0.9 * peak
    ad = np.diff(vd) / log.dt_s
    assert np.abs(ad).max() <= 5.78 * 3.7 / T**2  # quintic peak lateral acceleration
    assert np.all(np.diff(h[:, D]) <= 1e-12)  # monotone toward lane 0, no overshoot
    # heading follows the lateral motion: tan(psi) = d'/s'
    mid = (t > 1.2) & (t < 2.8)
    assert np.all(h[mid, PSI] < -0.01) and h[:, PSI].min() < -0.1
    fd = np.arctan2(np.gradient(h[:, D], log.dt_s), np.gradient(h[:, S], log.dt_s))
    assert np.allclose(h[:, PSI], fd, atol=0.01)
    assert np.allclose(h[:, V], 24.0, atol=1e-9)


def test_sumo_idm_human_brakes_behind_slower_car_without_collision(make_scenario, scenario_data):
    sc = make_scenario(scenario_data(
        ego_start={"s_m": 140.0, "lane": 0, "speed_mps": 18.0}, ego_driver={"type": "scripted"},
        human_start={"s_m": 100.0, "lane": 0, "speed_mps": 30.0},
        human_driver={"type": "sumo", "car_following_model": "IDM", "lane_changing": False},
        duration_s=20.0,
    ))
    log = _run(sc)
    assert log.status == "ok", log.reason
    e, h = log.states[:, 0], log.states[:, 1]
    gap = (e[:, S] - 0.5 * log.lengths_m[0]) - (h[:, S] + 0.5 * log.lengths_m[1])  # bumper to bumper
    assert gap.min() > 1.0
    assert np.allclose(h[:, D], 0.0, atol=1e-6)  # same lane throughout: the gap is the real clearance
    assert np.diff(h[:, V]).min() < -0.5 * log.dt_s  # it brakes (more than 0.5 m/s^2 at some step)
    assert h[-1, V] == pytest.approx(18.0, abs=1.0) and h[:, V].max() <= 30.0 + 1e-9
    assert log.sumo_collisions == ()


def test_same_scenario_and_seed_give_identical_trajectory(make_scenario, scenario_data):
    data = scenario_data(
        ego_start={"s_m": 140.0, "lane": 0, "speed_mps": 20.0}, ego_driver={"type": "scripted"},
        human_start={"s_m": 100.0, "lane": 0, "speed_mps": 30.0},
        human_driver={"type": "sumo", "car_following_model": "Krauss", "sigma": 0.5},
        duration_s=8.0,
    )
    a, b = _run(make_scenario(data)), _run(make_scenario(data))
    assert a.status == b.status == "ok"
    assert a.trajectory_hash() == b.trajectory_hash()
    assert np.array_equal(a.states, b.states)
    assert np.ptp(a.states[:, 1, D]) > 1.0  # nontrivial: the Krauss human changed lanes to pass


def test_planned_end_near_road_end(make_scenario, scenario_data):
    sc = make_scenario(scenario_data(ego_start={"s_m": 1900.0, "lane": 0, "speed_mps": 30.0},
                                     human_start={"s_m": 1850.0, "lane": 1, "speed_mps": 24.0}, duration_s=5.0))
    log = _run(sc)
    assert log.status == "ok"
    assert log.events[-1].kind == "road_end" and log.events[-1].vehicle_id == "ego"
    front = log.states[:, 0, S] + 2.25
    assert front[-1] >= 2000.0 - 20.0 > front[-2]
    assert len(log.time_s) < 51


class _Nan(ConstantPolicy):
    def act(self, obs):
        cmd = super().act(obs)
        return Command(math.nan, cmd.d_m, 0.0, cmd.speed_mps) if obs.step == 5 else cmd


def test_nan_command_rejected_recorded_not_sent(make_scenario, scenario_data):
    sc = make_scenario(scenario_data())
    log = _run(sc, human=_Nan("human", 3.7, 24.0))
    assert log.status == "failed" and "not a finite number" in log.reason and "human" in log.reason
    assert [ev.kind for ev in log.events] == ["invalid_command"] and log.events[0].time_s == pytest.approx(0.5)
    assert len(log.time_s) == 6 and np.isfinite(log.states).all()


class _Raises(ConstantPolicy):
    def act(self, obs):
        if obs.step == 3:
            raise ZeroDivisionError("planner bug")
        return super().act(obs)


def test_policy_exception_fails_episode(make_scenario, scenario_data):
    log = _run(make_scenario(scenario_data()), ego=_Raises("ego", 0.0, 30.0))
    assert log.status == "failed" and "ZeroDivisionError: planner bug" in log.reason
    assert log.events[-1].kind == "policy_error" and log.events[-1].vehicle_id == "ego"
    assert len(log.time_s) == 4
    assert not libsumo.isLoaded()


class _Remover(ConstantPolicy):
    """An ego whose act removes the human from SUMO at step 5 (a vehicle vanishing mid-run)."""

    def act(self, obs):
        if obs.step == 5:
            libsumo.vehicle.remove("human")
        return super().act(obs)


def test_vehicle_removed_mid_run_fails_with_reason(make_scenario, scenario_data):
    sc = make_scenario(scenario_data(human_driver={"type": "sumo"}))
    log = _run(sc, ego=_Remover("ego", 0.0, 30.0))
    assert log.status == "failed" and "vanished" in log.reason and "'human'" in log.reason
    assert log.events[-1].kind == "vanished" and log.events[-1].vehicle_id == "human"
    assert not libsumo.isLoaded()


def test_sumo_collisions_are_logged(make_scenario, scenario_data):
    # A constant 30 m/s human right behind a 20 m/s scripted ego in the same lane rams it.
    data = scenario_data(
        ego_start={"s_m": 120.0, "lane": 0, "speed_mps": 20.0}, ego_driver={"type": "scripted"},
        human_start={"s_m": 100.0, "lane": 0, "speed_mps": 30.0}, human_driver={"type": "constant"},
    )
    # a collision made on purpose (the safety envelope would brake the ego once she is through it)
    sc = make_scenario({**data, "safety": {"enabled": False}})
    log = _run(sc)
    assert log.status == "ok"  # a collision is a result for the metrics, not a simulator fault
    assert log.sumo_collisions and set(log.sumo_collisions[0][1:]) == {"ego", "human"}
    overlap = (log.states[:, 1, S] + 2.25) - (log.states[:, 0, S] - 2.25)
    assert log.sumo_collisions[0][0] == pytest.approx(log.time_s[np.argmax(overlap >= 0)])
    assert any(ev.kind == "sumo_collision" for ev in log.events)


def test_policies_must_match_scenario(make_scenario, scenario_data):
    sc = make_scenario(scenario_data(human_driver={"type": "sumo"}))
    pols = build_all(sc)
    with pytest.raises(ValueError, match="missing"):
        run_episode(sc, {"ego": pols["ego"]})
    with pytest.raises(ValueError, match="driven_by_sumo"):
        run_episode(sc, {**pols, "human": ConstantPolicy("human", 3.7, 24.0)})
    assert not libsumo.isLoaded()


def test_sumo_start_failure_is_a_failed_log(make_scenario, scenario_data):
    sc = make_scenario(scenario_data(sumo={"extra_args": ["--no-such-option-xyz", "1"]}))
    log = _run(sc)
    assert log.status == "failed" and "no-such-option-xyz" in log.reason
    assert log.events[-1].kind == "sumo_error" and log.states.shape == (0, 2, 4)
    assert not libsumo.isLoaded()


def test_insertion_refused_by_sumo_is_a_failed_log(make_scenario, scenario_data, tmp_path):
    # A SUMO driver cannot start above its vType's maxSpeed: SUMO refuses the departure. The
    # scenario loader rejects that config up front, so bypass it to reach SUMO's refusal.
    import dataclasses

    with pytest.raises(ConfigError, match="cannot start above its driver.max_speed_mps"):
        make_scenario(scenario_data(human_start={"s_m": 60.0, "lane": 1, "speed_mps": 50.0},
                                    human_driver={"type": "sumo", "max_speed_mps": 40.0}))
    ok = make_scenario(scenario_data(human_start={"s_m": 60.0, "lane": 1, "speed_mps": 50.0},
                                     human_driver={"type": "sumo", "max_speed_mps": 55.0}))
    human = ok.config.humans[0]
    slow = human.model_copy(update={"driver": human.driver.model_copy(update={"max_speed_mps": 40.0})})
    sc = dataclasses.replace(ok, config=ok.config.model_copy(update={"humans": (slow,)}))
    log = _run(sc)
    assert log.status == "failed" and "human" in log.reason and "speed" in log.reason
    assert len(log.time_s) == 0 and not libsumo.isLoaded()
    # A whole run of it is recorded as failed with SUMO's reason, not lost in the metrics.
    from hgtp_sumo.runner.run import run_scenario

    res = run_scenario(sc, tmp_path)
    assert not res.ok and "too high" in res.reason
    metrics = json.loads((res.run_dir / "metrics.json").read_text())
    assert metrics["status"] == "failed" and metrics["success"] is False
