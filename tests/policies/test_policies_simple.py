"""Policies without SUMO: registry, constant, scripted (speed tracking, quintic lane change).

The scripted tests close the loop through an ideal plant that reports exactly the commanded state,
which is what SUMO does for externally driven vehicles (pinned by tests/sim/test_sim_session.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgtp_sumo.policies.shield import ShieldedPolicy
from hgtp_sumo.policies import FACTORIES, DriverPolicy, build, build_all
from hgtp_sumo.policies.registry import factory
from hgtp_sumo.policies.scripted import ScriptedPolicy, _quintic
from hgtp_sumo.policies.simple import ConstantPolicy, SumoDrivenPolicy
from hgtp_sumo.types import Command, Observation, VehicleState


def _data(human_driver, human_start=None):
    return {
        "name": "poltest",
        "ego": {"id": "ego", "start": {"s_m": 100.0, "lane": 0, "speed_mps": 30.0}, "driver": {"type": "constant"}},
        "humans": [{"id": "human", "start": human_start or {"s_m": 60.0, "lane": 1, "speed_mps": 20.0},
                    "driver": human_driver}],
    }


def _drive(policy, scenario, steps: int):
    """Run ``policy`` for ``steps`` steps against an ideal plant; states (steps + 1, 4)."""
    road, dt = scenario.road, scenario.config.simulation.step_s
    policy.reset(road, dt, 0)
    vcfg = next(v for v in scenario.config.vehicles if v.id == policy.vehicle_id)
    x = (vcfg.start.s_m, scenario.start_d(vcfg), vcfg.start.heading_rad, vcfg.start.speed_mps)
    out = [x]
    for k in range(steps):
        me = VehicleState(*x, vcfg.length_m, vcfg.width_m)
        cmd = policy.act(Observation(k * dt, k, dt, "ego", {policy.vehicle_id: me}))
        assert isinstance(cmd, Command)
        x = (cmd.s_m, cmd.d_m, cmd.heading_rad, cmd.speed_mps)
        out.append(x)
    return np.array(out)


def test_registry_builds_each_type(make_scenario):
    sc = make_scenario(_data({"type": "sumo"}))
    pols = build_all(sc)
    # the ego's driver sits behind the safety envelope (on by default); humans are not wrapped
    assert isinstance(pols["ego"], ShieldedPolicy) and isinstance(pols["ego"].inner, ConstantPolicy)
    assert isinstance(pols["human"], SumoDrivenPolicy)
    assert not pols["ego"].driven_by_sumo and pols["human"].driven_by_sumo
    assert all(isinstance(p, DriverPolicy) for p in pols.values())
    sc2 = make_scenario(_data({"type": "scripted", "speed_mps": 25.0}))
    assert isinstance(build(sc2.config.humans[0], sc2), ScriptedPolicy)
    for name in FACTORIES:  # every entry resolves to a callable
        assert callable(factory(name))
    with pytest.raises(ValueError, match="known: .*constant"):
        factory("no_such_driver")


def test_sumo_marker_is_never_asked(make_scenario):
    p = SumoDrivenPolicy("h")
    with pytest.raises(RuntimeError, match="driven by SUMO"):
        p.act(Observation(0.0, 0, 0.1, "ego", {}))


def test_constant_keeps_lane_and_speed(make_scenario):
    sc = make_scenario(_data({"type": "sumo"}))
    x = _drive(build(sc.config.ego, sc), sc, 30)
    assert np.all(x[:, 1] == 0.0) and np.all(x[:, 2] == 0.0) and np.all(x[:, 3] == 30.0)
    assert np.allclose(np.diff(x[:, 0]), 3.0)


def test_scripted_speed_profile_respects_max_accel(make_scenario):
    sc = make_scenario(_data({"type": "scripted", "max_accel_mps2": 2.0,
                              "profile": [{"t_s": 0.5, "speed_mps": 26.0}, {"t_s": 6.0, "speed_mps": 15.0}]}))
    x = _drive(build(sc.config.humans[0], sc), sc, 120)
    v = x[:, 3]
    assert np.all(v[:6] == 20.0)  # until t = 0.5 s the initial speed
    assert np.abs(np.diff(v)).max() <= 2.0 * 0.1 + 1e-12
    assert v[60] == pytest.approx(26.0) and v[-1] == pytest.approx(15.0)
    assert np.allclose(x[:, 1], 3.7) and np.all(x[:, 2] == 0.0)
    # s advances by the trapezoid rule of the speed
    assert np.allclose(np.diff(x[:, 0]), 0.05 * (v[1:] + v[:-1]))


def test_scripted_constant_lane_change_at_start_ends_centred(make_scenario):
    sc = make_scenario(_data({"type": "scripted", "lane": 0, "lane_change_duration_s": 1.5}))
    x = _drive(build(sc.config.humans[0], sc), sc, 40)
    assert x[15:, 1] == pytest.approx(0.0, abs=1e-12)
    vd = np.diff(x[:, 1]) / 0.1
    assert np.abs(vd).max() <= 1.875 * 3.7 / 1.5 + 1e-9
    assert np.allclose(x[:, 3], 20.0)  # speed along the path unchanged


def test_scripted_initial_heading_is_straightened(make_scenario):
    sc = make_scenario(_data({"type": "scripted"}, {"s_m": 60.0, "d_m": 3.2, "speed_mps": 20.0, "heading_rad": 0.05}))
    x = _drive(build(sc.config.humans[0], sc), sc, 30)
    # the quintic starts with the initial lateral speed v sin(psi0) and ends at rest at d0
    assert (x[1, 1] - x[0, 1]) / 0.1 == pytest.approx(20.0 * math.sin(0.05), rel=0.1)
    assert x[-1, 1] == pytest.approx(3.2, abs=1e-12) and x[-1, 2] == 0.0


@pytest.mark.parametrize("d0,v0,a0,d1,T", [(0.0, 0.0, 0.0, 3.7, 2.0), (1.0, 0.8, -0.4, 3.7, 1.5), (3.7, -1.0, 0.6, 0.0, 2.5)])
def test_quintic_boundary_conditions(d0, v0, a0, d1, T):
    lat = _quintic(2.0, T, d0, v0, a0, d1)
    assert lat.at(2.0) == pytest.approx((d0, v0, a0), abs=1e-12)
    assert lat.at(2.0 + T - 1e-9) == pytest.approx((d1, 0.0, 0.0), abs=1e-6)
    assert lat.at(2.0 + T + 0.3) == (d1, 0.0, 0.0)
    # derivative consistency by central differences
    t, h = 2.0 + 0.37 * T, 1e-6
    d_p, d_m = lat.at(t + h)[0], lat.at(t - h)[0]
    assert lat.at(t)[1] == pytest.approx((d_p - d_m) / (2 * h), abs=1e-6)
