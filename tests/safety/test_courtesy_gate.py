"""The courtesy gate in detail:

1. lanes by the project's lane rule (the follower's lane at its own ``s``, the ego's at its own),
   not the follower's centre +- half a mean lane width: a follower drifting in her lane;
2. vTypes in SUMO's nested ``<carFollowing-IDM .../>`` form are read (with their parameters), and
   background cars of a model the kernels do not know are counted and recorded (real SUMO run);
3. the ego keeps braking until its response time inside the rollout when the follower reacts
   earlier (against a hand integration);
4. the criterion is waived while the ego's own lane ends within ``lane_end_lookahead_s``
   (the on-ramp's acceleration lane of ``sumo_nets/onramp.net.xml``).
"""

from __future__ import annotations

import math
from pathlib import Path
import xml.etree.ElementTree as ET

import pytest

from hgtp_sumo.config.safety import CourtesyConfig, SafetyConfig
from hgtp_sumo.road import load_road
from hgtp_sumo.safety.courtesy import least_follower_accel
from hgtp_sumo.safety.envelope import SafetyEnvelope
from hgtp_sumo.types import CarFollowing, Command, Observation, VehicleState

REPO = Path(__file__).resolve().parents[2]
HIGHWAY = load_road(REPO / "sumo_nets" / "highway2.net.xml")  # lanes at d = 0 and 3.7 (3.7 m wide)
ONRAMP = load_road(REPO / "sumo_nets" / "onramp.net.xml", route=["merge", "out"])  # merge_0 ends at s ~ 300 m
DT = 0.1
L, W = 4.5, 1.8
IDM_CAR = CarFollowing("IDM", 2.6, 4.5, 9.0, 1.0, 2.5, 31.8)


def _decide(road, cfg, ego: VehicleState, rear: VehicleState, heading: float):
    env = SafetyEnvelope(cfg, road, DT, L, W)
    env.warm_up()
    v = ego.speed_mps
    cmd = Command(ego.s_m + v * DT, ego.d_m + v * DT * math.sin(heading), heading, v)
    return env.decide(Observation(0.0, 0, DT, "ego", {"ego": ego, "rear": rear}), "ego", cmd)


def _yields(dec) -> bool:
    return dec.info is not None and "yield_lane_change" in dec.info.kind


def test_the_lanes_are_the_lane_rules_for_a_follower_drifting_in_her_lane():
    cfg = SafetyConfig()
    # the follower drifted right in lane 1 (d = 2.3, border at 1.85); the ego's centre (1.6) is still
    # in lane 0, moving left: a cut-in 12 m ahead of her (RSS-safe, she would brake hard) is yielded.
    # (centre +- half a lane said the ego was already in her lane: not checked)
    ego = VehicleState(100.0, 1.6, 0.05, 25.0, L, W)
    rear = VehicleState(100.0 - L - 12.0, 2.3, 0.0, 25.8, L, W, IDM_CAR)
    assert _yields(_decide(HIGHWAY, cfg, ego, rear, 0.06))
    # she drifted left (d = 5.0); the ego's centre (1.95) is past the border, in her lane by the lane
    # rule: the change is hers to live with, not yielded (centre +- half a lane yielded it)
    ego = VehicleState(100.0, 1.95, 0.05, 25.0, L, W)
    rear = VehicleState(100.0 - L - 12.0, 5.0, 0.0, 25.8, L, W, IDM_CAR)
    dec = _decide(HIGHWAY, cfg, ego, rear, 0.06)
    assert not _yields(dec)


def test_nested_car_following_elements_are_read_with_their_parameters():
    from hgtp_sumo.sim.vtypes import vtype_car_following

    el = ET.fromstring('<vType id="a" delta="3"><carFollowing-IDM accel="2.0" delta="2.5"/></vType>')
    assert vtype_car_following(el) == ("IDM", 2.5)
    el = ET.fromstring('<vType id="b" carFollowModel="Krauss"><carFollowing-EIDM accel="2.0"/></vType>')
    assert vtype_car_following(el) == ("EIDM", 4.0)  # both given: the nested element is taken
    assert vtype_car_following(ET.fromstring('<vType id="c" carFollowModel="W99"/>')) == ("W99", 4.0)
    assert vtype_car_following(ET.fromstring('<vType id="d"/>')) == ("Krauss", 4.0)


def test_a_gzipped_route_file_is_read_too(tmp_path):
    import gzip

    from hgtp_sumo.sim.vtypes import route_file_car_following

    p = tmp_path / "r.rou.xml.gz"
    with gzip.open(p, "wb") as fh:
        fh.write(b'<routes><vType id="g"><carFollowing-IDM delta="2"/></vType></routes>')
    assert route_file_car_following([p]) == {"g": ("IDM", 2.0)}


def test_cars_of_a_model_the_kernels_do_not_know_are_counted_in_a_real_run(tmp_path):
    """One ``bg_model_unchecked`` event per vType (at its first car), not one per car; the cars
    counted by model in the traffic log, the typed metrics and metrics.json."""
    import numpy as np

    from hgtp_sumo.config.scenario import load_scenario
    from hgtp_sumo.runner.run_folder import load_episode, load_metrics
    from hgtp_sumo.runner.run import run_scenario
    from hgtp_sumo.sim.vtypes import car_following_models

    rou = tmp_path / "mixed.rou.xml"
    rou.write_text(
        '<routes><vType id="nested_idm" maxSpeed="30"><carFollowing-IDM accel="2.6" decel="4.5" delta="3"/></vType>'
        '<vType id="w99" carFollowModel="W99" maxSpeed="30"/><vType id="w99b" carFollowModel="W99" maxSpeed="29"/>'
        '<vType id="acc" carFollowModel="ACC" maxSpeed="30"/><route id="r" edges="highway"/>'
        '<flow id="i" type="nested_idm" route="r" begin="0" end="30" period="3" departLane="0" departSpeed="max"/>'
        '<flow id="w" type="w99" route="r" begin="0" end="30" period="3" departLane="1" departSpeed="max"/>'
        '<flow id="v" type="w99b" route="r" begin="1.5" end="30" period="3" departLane="1" departSpeed="max"/>'
        '<flow id="a" type="acc" route="r" begin="1.5" end="30" period="3" departLane="0" departSpeed="max"/>'
        '</routes>')
    sets = ["traffic.flows=[]", f"traffic.route_files=[{rou}]", "traffic.warmup_s=20.0", "simulation.duration_s=1.0",
            "ego.start={s_m: 150.0, lane: 0, speed_mps: 25.0}", "ego.driver={type: constant}",
            "outputs.plot=false", "outputs.tripinfo=false", "outputs.statistics=false"]
    sc = load_scenario(REPO / "scenarios" / "traffic" / "dense_highway.yaml", sets, seed=0)
    models = car_following_models(sc)
    assert models["nested_idm"] == ("IDM", 3.0) and models["w99"] == ("W99", 4.0) and models["acc"][0] == "ACC"
    r = run_scenario(sc, tmp_path / "out")
    assert r.ok, r.reason
    log = load_episode(r.run_dir / "episode.npz")
    ev = [e for e in log.events if e.kind == "bg_model_unchecked"]
    # one event per vType of an unknown model, naming it and its first car
    first = {e.detail.split("'")[1]: e.vehicle_id for e in ev}
    assert len(ev) == 3 and sorted(first) == ["acc", "w99", "w99b"], [e.detail for e in ev]
    assert first["w99"].startswith("w.") and first["w99b"].startswith("v.") and first["acc"].startswith("a.")
    assert "W99" in ev[[e.vehicle_id for e in ev].index(first["w99"])].detail
    # the counts by model: every car of those flows the observer read (at least those logged)
    counts = log.traffic.unchecked_models
    logged = np.array([v.split(".")[0] for v in log.traffic.ids])
    n_w, n_v, n_a = (int((logged == f).sum()) for f in ("w", "v", "a"))
    assert n_w >= 2 and n_v >= 2 and n_a >= 2
    assert set(counts) == {"W99", "ACC"} and counts["W99"] >= n_w + n_v and counts["ACC"] >= n_a
    assert counts["W99"] + counts["ACC"] > len(ev)  # more cars than events: the point of the change
    m = load_metrics(r.run_dir / "metrics.json")
    assert m.traffic.bg_models_unchecked == counts == r.metrics.traffic.bg_models_unchecked


def test_the_ego_keeps_braking_until_its_response_time_when_the_follower_reacts_first():
    gap0, v_e, a_e, rho, v_f, horizon = 30.0, 26.0, -4.0, 0.2, 27.0, 3.0
    got = least_follower_accel(gap0, v_e, a_e, rho, v_f, IDM_CAR, 0.0, horizon)  # she reacts at t = 0

    def idm(v, g, vl):
        a, b, s0, T, v0, delta, be = 2.6, 4.5, 2.5, 1.0, 31.8, 4.0, 9.0
        s_star = s0 + max(0.0, v * T + v * (v - vl) / (2.0 * math.sqrt(a * b)))
        return max(a * (1.0 - (v / v0) ** delta - (s_star / g) ** 2), -be)

    def hand(brake_steps):  # by hand: the ego brakes for brake_steps x 0.1 s, then holds its speed
        g, vf, ve, worst = gap0, v_f, v_e, math.inf
        for k in range(int(horizon / DT + 0.5)):
            acc = idm(vf, g, ve)
            worst = min(worst, acc)
            vn = max(vf + acc * DT, 0.0)
            ve1 = ve + a_e * DT if k < brake_steps else ve
            g += 0.5 * (ve + ve1) * DT - 0.5 * (vf + vn) * DT
            vf, ve = vn, ve1
        return worst

    assert abs(got - hand(2)) < 1e-9
    # holding the ego's speed from t = 0 (the old rollout) was optimistic: it passed b_safe = 2 here
    assert hand(0) > -2.0 > got


def test_the_criterion_is_waived_while_the_egos_own_lane_ends_on_the_onramp():
    # the ego in the acceleration lane (merge_0, d = -3.7, it ends at s ~ 300 m) moving left in front
    # of an IDM car 12 m behind in merge_1 (RSS-safe; she would brake hard)
    rear_cf = IDM_CAR

    def case(s_m, cfg):
        ego = VehicleState(s_m, -2.3, 0.05, 25.0, L, W)
        rear = VehicleState(s_m - L - 12.0, 0.0, 0.0, 25.8, L, W, rear_cf)
        return _decide(ONRAMP, cfg, ego, rear, 0.06)

    on = SafetyConfig()
    assert _yields(case(100.0, on))           # the lane goes on past 3 s of travel: yielded
    dec = case(250.0, on)                     # it ends within 3 s (75 m): waived, RSS still gates
    # (44 m from its end the merge must brake at 5.2 m/s^2 for the lane end, which RSS refuses in
    # front of a car 12 m behind: aborted by the lane end's re-check, not yielded by courtesy)
    assert not _yields(dec) and (dec.info is None or "abort" not in dec.info.kind
                                 or "the braking its lane's end asks for" in dec.info.reason)
    never = SafetyConfig(courtesy=CourtesyConfig(lane_end_lookahead_s=0.0))
    assert _yields(case(250.0, never))        # 0 never waives
    env = SafetyEnvelope(on, ONRAMP, DT, L, W)
    assert env.own_lane_ends(250.0, -3.7, 25.0) and not env.own_lane_ends(250.0, 0.0, 25.0)


@pytest.mark.parametrize("relative", [False, True])
def test_the_controller_fills_the_other_cars_models_from_the_users_route_files(tmp_path, monkeypatch, relative):
    """Item 5: ``attach`` / the library Controller: the other cars' car-following models come from
    the user's route files (the same parser), so the envelope's courtesy criterion acts there --
    also when the user started SUMO with a relative ``-c`` (SUMO then reports its files already
    resolved against the working directory: joining the configuration's folder again found none)."""
    import libsumo

    from hgtp_sumo import Controller
    from hgtp_sumo.bench.traffic_cfg import write_traffic_sumocfg

    cfg = write_traffic_sumocfg(tmp_path / "user", vehs_per_hour=1200.0, ego_depart_s=10.0, end_s=40.0)
    ctl = Controller.from_config({"driver": {"type": "tactical"}}, ego_id="ego")
    if relative:
        monkeypatch.chdir(tmp_path)
    libsumo.start(["sumo", "-c", str(cfg.relative_to(tmp_path)) if relative else str(cfg), "--no-step-log", "true"])
    try:
        seen = {}
        for _ in range(200):
            out = ctl.step(libsumo)
            if out.done:
                break
            if ctl.active:
                for vid, st in ctl.link.observe().items():
                    if vid != "ego":
                        seen[vid] = st.car_following
            libsumo.simulationStep()
            if len(seen) >= 3:
                break
    finally:
        libsumo.close()
    assert seen, "no other car was observed"
    # the file's background vType 'car' is Krauss with accel 2.6, decel 4.5 (bench/traffic_cfg.py)
    assert all(cf is not None and cf.model == "Krauss" and abs(cf.accel_mps2 - 2.6) < 1e-9
               and abs(cf.decel_mps2 - 4.5) < 1e-9 for cf in seen.values()), seen
