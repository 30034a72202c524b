"""The courtesy criterion of the lane-change gate (MOBIL's b_safe under the new follower's own model).

- the IDM and Krauss accelerations of the kernels equal SUMO's own (``vehicle.getFollowSpeed`` of
  real vTypes, libsumo, leaders of several apparent decelerations), emergency braking included;
- the envelope yields a lane change that passes RSS but would make an IDM follower brake hard,
  lets it go with a long gap, and is unchanged for cars whose model is unknown (listed humans);
- closed loop in real traffic (the dense highway, a cut-in the sweep recorded: 9 m/s^2 braking of
  the car behind): with courtesy no hard braking is caused, without it the same start causes it.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config.safety import CourtesyConfig, SafetyConfig
from hgtp_sumo.road import load_road
from hgtp_sumo.safety.courtesy import N_CF, _cf_accel, cf_row, least_follower_accel
from hgtp_sumo.safety.envelope import SafetyEnvelope
from hgtp_sumo.types import CarFollowing, Command, Observation, Plan, VehicleState

REPO = Path(__file__).resolve().parents[2]
ROAD = load_road(REPO / "sumo_nets" / "highway2.net.xml")
DT = 0.1
L, W = 4.5, 1.8
IDM_CAR = CarFollowing("IDM", 2.6, 4.5, 9.0, 1.0, 2.5, 31.8)


def test_idm_and_krauss_are_sumos():
    import libsumo as ls

    d = tempfile.mkdtemp()
    rou = Path(d) / "r.rou.xml"
    rou.write_text(
        '<routes><vType id="i" carFollowModel="IDM" accel="2.6" decel="4.5" emergencyDecel="9" tau="1.0" minGap="2.5" '
        'maxSpeed="31.8"/><vType id="k" carFollowModel="Krauss" accel="2.6" decel="4.5" emergencyDecel="9" tau="1.0" '
        'minGap="2.5" sigma="0" maxSpeed="31.8"/><vType id="t" carFollowModel="Krauss" accel="1.0" decel="4.0" '
        'emergencyDecel="7" tau="1.5" minGap="2.5" sigma="0" maxSpeed="25"/><route id="r" edges="highway"/>'
        '<vehicle id="i" type="i" route="r" depart="0"/><vehicle id="k" type="k" route="r" depart="0" departLane="1"/>'
        '<vehicle id="t" type="t" route="r" depart="1"/></routes>')
    ls.start(["sumo", "-n", str(REPO / "sumo_nets" / "highway2long.net.xml"), "-r", str(rou), "--no-step-log",
              "--step-length", "0.1"])
    try:
        for _ in range(11):
            ls.simulationStep()
        rng = np.random.default_rng(11)
        row = np.empty(N_CF)
        hard = 0
        for vid, model, a, b, be, tau in (("i", "IDM", 2.6, 4.5, 9.0, 1.0), ("k", "Krauss", 2.6, 4.5, 9.0, 1.0),
                                          ("t", "Krauss", 1.0, 4.0, 7.0, 1.5)):
            v_max = ls.vehicle.getMaxSpeed(vid)
            cf_row(CarFollowing(model, a, b, be, tau, 2.5, v_max), row)
            for _ in range(200):  # (a car never drives above its vType's maxSpeed)
                v, gap, vl = rng.uniform(5, v_max), rng.uniform(2, 80), rng.uniform(5, 32)
                b_lead = float(rng.choice([2.0, 4.5, 8.0, 50.0]))  # the leader's apparent decel
                # SUMO's gap argument is the bumper gap less minGap; its follow speed is uncapped
                sumo = (ls.vehicle.getFollowSpeed(vid, v, gap - 2.5, vl, b_lead) - v) / DT
                ours = _cf_accel(row, v, gap, vl, b_lead)
                np.testing.assert_allclose(ours, max(sumo, -be), atol=1e-6, err_msg=f"{vid} {v} {gap} {vl} {b_lead}")
                hard += ours < -b
        assert hard > 20  # the emergency branch of SUMO's Krauss was exercised
    finally:
        ls.close()


def test_krauss_follower_keeps_its_gap_by_the_leaders_apparent_decel():
    # a leader declared able to brake at 50 m/s^2 made the car
    # 10 m behind a faster ego brake at its emergency deceleration; at SUMO's passenger 4.5 it does not
    krauss = CarFollowing("Krauss", 2.6, 4.5, 9.0, 1.0, 2.5, 31.0)
    row = np.empty(N_CF)
    cf_row(krauss, row)
    assert _cf_accel(row, 22.74, 12.33, 25.28, 50.0) == -9.0
    assert _cf_accel(row, 22.74, 12.33, 25.28, 4.5) > -0.5
    assert least_follower_accel(12.33, 25.28, 0.0, 0.2, 22.74, krauss, 0.0, ego_apparent_decel_mps2=50.0) < -2.0
    assert least_follower_accel(12.33, 25.28, 0.0, 0.2, 22.74, krauss, 0.0) > -2.0
    with pytest.raises(ValueError, match="ego_apparent_decel_mps2"):
        least_follower_accel(12.33, 25.28, 0.0, 0.2, 22.74, krauss, 0.0, ego_apparent_decel_mps2=0.0)


def test_least_accel_is_the_follower_reacting_when_the_ego_crosses():
    # at equal speeds the IDM car needs about 33 m; closer, or a later crossing while it closes, is harder
    assert least_follower_accel(40.0, 30.0, 0.0, 0.2, 30.0, IDM_CAR, 1.0) > -2.0
    assert least_follower_accel(25.0, 30.0, 0.0, 0.2, 30.0, IDM_CAR, 1.0) < -2.0
    early = least_follower_accel(40.0, 28.0, 0.0, 0.2, 31.0, IDM_CAR, 0.0)
    late = least_follower_accel(40.0, 28.0, 0.0, 0.2, 31.0, IDM_CAR, 2.0)
    assert late < early < 0.0
    assert least_follower_accel(1.0, 20.0, 0.0, 0.2, 30.0, IDM_CAR, 2.0) == -math.inf  # the gap closes
    with pytest.raises(ValueError, match="follower.model"):
        least_follower_accel(40.0, 30.0, 0.0, 0.2, 30.0, CarFollowing("Wiedemann", 1, 1, 1, 1, 1, 1), 1.0)


def _cmd(ego: VehicleState, heading: float, n: int = 5) -> Command:
    X = np.empty((n + 1, 4))
    X[0] = (ego.s_m, ego.d_m, ego.heading_rad, ego.speed_mps)
    for k in range(n):
        s, d, _, v = X[k]
        X[k + 1] = (s + v * DT * math.cos(heading), d + v * DT * math.sin(heading), heading, v)
    return Command(*map(float, X[1]), 0.0, 0.0, Plan("ego", 0.0, DT, X, np.zeros((n, 2))))


def _decide(cfg: SafetyConfig, gap: float, v_rear: float, cf: CarFollowing | None):
    env = SafetyEnvelope(cfg, ROAD, DT, L, W)
    env.warm_up()
    ego = VehicleState(100.0, 1.2, 0.05, 25.0, L, W)  # centre in lane 0, moving left
    rear = VehicleState(100.0 - L - gap, 3.7, 0.0, v_rear, L, W, cf)
    return env.decide(Observation(0.0, 0, DT, "ego", {"ego": ego, "rear": rear}), "ego", _cmd(ego, 0.06))


def test_gate_yields_to_a_follower_that_would_brake_hard():
    on = SafetyConfig()
    # 12 m ahead of an IDM car at a similar speed (the sweep's cut-ins): RSS-safe, but it would brake hard
    dec = _decide(on, 12.0, 25.8, IDM_CAR)
    assert dec.info is not None and dec.info.kind.startswith("yield_lane_change") and dec.info.vehicle_id == "rear"
    assert "courtesy" in dec.info.reason and dec.command.heading_rad < 0.05  # steering back
    # the same car without a known model (a listed human), or with courtesy off: the old gate, which lets it go
    assert _decide(on, 12.0, 25.8, None).info is None
    assert _decide(SafetyConfig(courtesy=CourtesyConfig(enabled=False)), 12.0, 25.8, IDM_CAR).info is None
    # a long gap: the lane change goes on
    assert _decide(on, 45.0, 25.8, IDM_CAR).info is None
    # unsafe by RSS stays an abort (not a yield)
    assert _decide(on, 5.0, 36.0, IDM_CAR).info.kind.startswith("abort_lane_change")


def test_courtesy_holds_until_the_centre_is_in_the_lane_and_sees_a_heading_turned_toward_it():
    """Two ways a sweep's ego crept past the gate: its rotated body already overlapping the target
    lane (centre still outside), and a command that turns the heading toward the lane without
    moving the ego yet (the next step then crossed faster than a steer-back can undo)."""
    env = SafetyEnvelope(SafetyConfig(), ROAD, DT, L, W)
    env.warm_up()
    rear = VehicleState(100.0 - L - 38.0, 3.7, 0.0, 28.0, L, W, IDM_CAR)  # the sweep case: RSS-safe
    for d0, psi0, psi1, d1 in ((1.66, 0.065, 0.13, 1.81), (1.59, -0.002, 0.065, 1.59)):
        ego = VehicleState(100.0, d0, psi0, 23.0, L, W)
        cmd = Command(100.0 + 2.3, d1, psi1, 23.0)
        dec = env.decide(Observation(0.0, 0, DT, "ego", {"ego": ego, "rear": rear}), "ego", cmd)
        assert dec.info is not None and dec.info.kind.startswith("yield_lane_change"), (d0, psi1)
    # the centre already in the lane: the change is the follower's to live with (not yielded)
    ego = VehicleState(100.0, 1.95, 0.1, 23.0, L, W)
    dec = env.decide(Observation(0.0, 0, DT, "ego", {"ego": ego, "rear": rear}), "ego", Command(102.3, 2.2, 0.12, 23.0))
    assert dec.info is None or "yield" not in dec.info.kind


def test_closed_loop_cut_in_causes_no_hard_braking_with_courtesy(tmp_path):
    from hgtp_sumo.config.scenario import load_scenario
    from hgtp_sumo.runner.run import run_scenario

    # seed 3 at 1200 veh/h/lane: the hierarchical ego's first lane change cut in 12 m ahead of an
    # IDM car, which braked at 9 m/s^2 without the gate
    sets = ["traffic.flows.0.vehs_per_hour=1200", "simulation.duration_s=8.0", "outputs.plot=false",
            "outputs.tripinfo=false", "outputs.statistics=false"]
    caused = {}
    for on in (True, False):
        sc = load_scenario(REPO / "scenarios" / "traffic" / "dense_highway.yaml",
                           sets + [f"safety.courtesy.enabled={str(on).lower()}"], seed=3)
        r = run_scenario(sc, tmp_path / str(on))
        m = r.metrics
        assert m.status == "ok" and not m.traffic.ego_collisions
        caused[on] = len(m.traffic.hard_braking)
        # the attribution (metrics/traffic.py): the new follower's leader at its event is the ego,
        # a bumper gap of a cut-in; its braking is via the ego, and so is every event whose leader
        # is the ego; the count is the events marked so
        hb = m.traffic.hard_braking
        assert all(h.via_ego for h in hb if h.leader == "ego")
        assert m.traffic.hard_braking_via_ego == sum(bool(h.via_ego) for h in hb)
        if not on:
            cut = [h for h in hb if h.leader == "ego"]
            assert cut and all(0.0 < h.leader_gap_m < 30.0 for h in cut), hb
    assert caused[False] >= 1 and caused[True] == 0


def test_the_model_names_come_from_our_vtypes_a_flows_own_and_route_files(tmp_path):
    from hgtp_sumo.config.scenario import load_scenario
    from hgtp_sumo.sim.vtypes import car_following_models

    rou = tmp_path / "mine.rou.xml"
    rou.write_text('<routes><vType id="lorry" carFollowModel="IDM" delta="3"/><vType id="plain"/></routes>')
    sc = load_scenario(REPO / "scenarios" / "traffic" / "dense_highway.yaml",
                       ["traffic.flows.0.car={car_following_model: Krauss, desired_speed_mps: 28.0}",
                        f"traffic.route_files=[{rou}]"])
    m = car_following_models(sc)
    assert m["hgtp_bg_car"] == ("IDM", 4.0) and m["hgtp_bg.main.car"] == ("Krauss", 4.0)
    assert m["lorry"] == ("IDM", 3.0) and m["plain"] == ("Krauss", 4.0) and m["DEFAULT_VEHTYPE"][0] == "Krauss"

