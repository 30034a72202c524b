"""A takeover judged like a trip, on real SUMO runs of the S-bend net (radius-300 m arcs): success
is reaching the handback point without a collision; a standing ego is ``stalled``, one that never
gets there before the simulation's end too, a footprint off the road ``offroad``, an ego whose SUMO
route loses its road ``left_route``; lateral acceleration is the world's (``v^2 / R`` on an arc);
SUMO steps of 0.2, 0.5 and 1 s are served with decisions every 0.1 s."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.bench.traffic_cfg import write_traffic_sumocfg
from hgtp_sumo.config.controller import load_controller
from hgtp_sumo.metrics.trip import lateral_kinematics
from hgtp_sumo.runner.run_folder import load_episode
from hgtp_sumo.takeover.attach import attach_run, plan_attach

C3 = "c3a c3b c3c c3d"
C2C3 = "c2a c2b c2c c2d c2e c2f c2g c2h c3a c3b c3c c3d"


def _cli(cfg, out, *sets, driver="tactical"):
    """attach through the command line in its own process (a run that ends with the simulation
    leaves libsumo unfit for a later simulation of the same process); its trip from metrics.json."""
    args = [sys.executable, "-m", "hgtp_sumo", "attach", str(cfg), "--ego", "ego", "--out", str(out), "--driver", driver,
            "--set", "outputs.plot=false", *[a for s in sets for a in ("--set", s)]]
    proc = subprocess.run(args, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    folder = next(ln.split(": ", 1)[1] for ln in proc.stdout.splitlines() if ln.startswith("folder: "))
    return proc.stdout, json.loads((Path(folder) / "metrics.json").read_text())


def test_an_ego_standing_on_a_free_road_is_stalled_not_a_success(tmp_path):
    # the planner's goal speed 0: the ego stops at once and stands, nobody ahead of it
    cfg = write_traffic_sumocfg(tmp_path / "u", vehs_per_hour=600.0, ego_depart_s=2.0, end_s=30.0, ego_route=C2C3,
                                ego_depart='departLane="1" departSpeed="5"')
    out, m = _cli(cfg, tmp_path / "out", "driver.tactical.leader.goal_speed_mps=0")
    assert "success: no" in out and "trip: stalled ('ego' below 1 m/s for 10 s from t=" in out, out
    assert m["success"] is False and m["trip"]["reason"] == "stalled" and not m["trip"]["reached_handback"]
    assert 0.0 < m["trip"]["stalled_at_s"] < 6.0
    assert m["trip"]["trip_time_s"] is None and m["trip"]["time_loss_s"] > 20.0  # SUMO's tripinfo, unfinished


def test_an_ego_that_never_reaches_its_handback_point_is_stalled(tmp_path):
    # 3 m/s: never slow enough to stall by speed, but 627 m of route do not fit in 25 s
    cfg = write_traffic_sumocfg(tmp_path / "u", vehs_per_hour=600.0, ego_depart_s=2.0, end_s=27.0, ego_route=C2C3,
                                ego_depart='departLane="1" departSpeed="3"')
    out, m = _cli(cfg, tmp_path / "out", "driver.tactical.leader.goal_speed_mps=3")
    assert m["trip"]["reason"] == "stalled" and m["trip"]["stalled_at_s"] is None  # never below 1 m/s for 10 s
    assert "never reached its handback point before the simulation's end" in m["trip"]["detail"], out
    log = load_episode(next((tmp_path / "out").glob("*/episode.npz")))
    assert log.events[-1].kind == "sim_end" and float(np.nanmin(log.states[:, 0, 3])) > 1.0


def test_a_wide_ego_whose_footprint_leaves_the_road_is_offroad(tmp_path):
    # a 4.4 m wide vehicle on 3.7 m lanes: lane keeping puts its footprint over the road's edge
    cfg = write_traffic_sumocfg(tmp_path / "u", vehs_per_hour=300.0, ego_depart_s=2.0, end_s=60.0, ego_route=C3,
                                ego_depart='departLane="0" departSpeed="20"')
    rou = cfg.with_name("traffic.rou.xml")
    rou.write_text(rou.read_text().replace('<vType id="av" length="4.5" width="1.8"', '<vType id="av" length="4.5" width="4.4"'))
    res = attach_run(plan_attach(cfg, load_controller(None, ["outputs.plot=false"], driver="tactical_long"), ego_id="ego"),
                     tmp_path / "out")
    trip = res.metrics.extra["trip"]
    assert res.ok and not res.success and trip["reason"] == "offroad", trip
    assert trip["reached_handback"] and trip["offroad_steps"] >= 10 and trip["sumo_offroad_steps"] >= 10  # both maps agree
    assert trip["trip_time_s"] > 0.0  # SUMO finished its trip after the handback


def test_an_ego_whose_route_is_cut_left_its_route(tmp_path):
    """The user's loop cuts the ego's SUMO route to the edge it is on (another client, a rerouter):
    the road it is driven on is no longer its route -- a ``left_route`` fault, handed back."""
    import libsumo

    from hgtp_sumo import Controller

    cfg = write_traffic_sumocfg(tmp_path / "u", vehs_per_hour=600.0, ego_depart_s=1.0, end_s=40.0, ego_route=C3)
    ctl = Controller.from_config({"driver": {"type": "tactical"}}, ego_id="ego")
    libsumo.start(["sumo", "-c", str(cfg), "--no-step-log", "true"])
    try:
        active, last = 0, None
        for _ in range(300):
            last = ctl.step(libsumo)
            if last.done:
                break
            active += last.active
            if active == 10:
                libsumo.vehicle.setRoute("ego", [libsumo.vehicle.getRoadID("ego")])
            libsumo.simulationStep()
        assert last.done and last.fault == "left_route", last
        assert "no longer holds edge(s)" in last.reason and "c3d" in last.reason
        assert active == 10
        assert libsumo.vehicle.getSpeedMode("ego") == 31  # handed back to SUMO
    finally:
        libsumo.close()


def test_lateral_acceleration_on_a_hand_computed_arc():
    # a car on a circle of radius 200 m at 25 m/s: heading phi = v t / R, a_lat = v^2 / R = 3.125 m/s^2,
    # constant (jerk 0); a sample missing in the middle is not bridged
    t = np.arange(0.0, 10.0, 0.1)
    v = np.full(t.size, 25.0)
    phi = 0.3 + v * t / 200.0
    valid = np.ones(t.size, dtype=bool)
    valid[50] = False
    a, j = lateral_kinematics(t, v, phi, valid)
    assert a == pytest.approx(3.125, rel=1e-9) and j == pytest.approx(0.0, abs=1e-6)
    # speeding up from 10 to 30 m/s on it: a_lat = v_mid^2 / R at the interval midpoints
    v2 = 10.0 + 2.0 * t
    phi2 = (10.0 * t + t * t) / 200.0
    a2, _ = lateral_kinematics(t, v2, phi2, np.ones(t.size, dtype=bool))
    v_end = 0.5 * (v2[-1] + v2[-2])
    assert a2 == pytest.approx(v_end * v_end / 200.0, rel=1e-6)


def test_lateral_acceleration_of_a_real_run_on_the_arcs_is_v2_over_r(tmp_path):
    """Lane keeping at ~24 m/s along the S-bend's radius-300 m arcs (left, then right): the
    world's lateral acceleration is v^2 / R in size with the arc's sign; the road frame's second
    difference of d would read ~0 there."""
    from hgtp_sumo.bench.traffic_cfg import NET
    from hgtp_sumo.metrics.trip import lateral_accel, world_heading_rad
    from hgtp_sumo.takeover.controller import road_for_route

    cfg = write_traffic_sumocfg(tmp_path / "u", vehs_per_hour=300.0, ego_depart_s=4.0, end_s=60.0, ego_route=C2C3,
                                ego_depart='departLane="1" departSpeed="25"')
    res = attach_run(plan_attach(cfg, load_controller(None, ["outputs.plot=false", "driver.tactical.leader.goal_speed_mps=25"],
                                                      driver="tactical_long"), ego_id="ego"), tmp_path / "out")
    assert res.success, res.metrics.extra["trip"]
    log = load_episode(res.run_dir / "episode.npz")
    x = log.states[:, 0]
    road = road_for_route(NET, C2C3.split())
    _, a = lateral_accel(log.time_s, x[:, 3], world_heading_rad(road, x[:, 0], x[:, 2]), log.present[:, 0])
    s_mid = 0.5 * (x[1:, 0] + x[:-1, 0])
    v_mid = 0.5 * (x[1:, 3] + x[:-1, 3])
    kappa = road.line.curvature_at(s_mid)
    # the lane centre at d: radius 1/kappa - d (d = 3.4 m, left of the reference)
    expect = v_mid ** 2 * kappa / (1.0 - kappa * x[1:, 1])
    for lo, hi in ((100.0, 380.0), (450.0, 580.0)):  # inside the c2 arcs, inside the c3 arcs
        m = (s_mid > lo) & (s_mid < hi)
        assert np.sign(np.median(a[m])) == np.sign(np.median(expect[m]))
        assert np.median(a[m]) == pytest.approx(np.median(expect[m]), rel=0.1)
        assert abs(np.median(expect[m])) == pytest.approx(24.1 ** 2 / 300.0, rel=0.1)
    assert np.nanmax(np.abs(np.diff(x[:, 1]))) < 0.2  # no frame join moves it sideways


@pytest.mark.parametrize("step_s", [0.2, 0.5, 1.0])
def test_sumo_steps_of_0_2_0_5_1_s_are_driven_to_the_handback(tmp_path, step_s):
    """One real run per step length: the ego reaches its handback point on the S-bend arcs with no
    collision; the log has one row per SUMO step, the planner decided every 0.1 s, the envelope
    counted the longer reaction time; the lateral acceleration is the arc's, not the frame's."""
    cfg = write_traffic_sumocfg(tmp_path / "u", vehs_per_hour=900.0, ego_depart_s=4.0, end_s=60.0, ego_route=C2C3,
                                step_s=step_s)
    res = attach_run(plan_attach(cfg, load_controller(None, ["outputs.plot=false"]), ego_id="ego"), tmp_path / "out")
    trip = res.metrics.extra["trip"]
    assert res.ok and res.success, (res.reason, trip)
    assert trip["reached_handback"] and trip["offroad_steps"] == 0 and not res.metrics.collisions
    log = load_episode(res.run_dir / "episode.npz")
    assert log.dt_s == step_s and np.allclose(np.diff(log.time_s), step_s)
    # radius 300 m, lanes within 5.6 m of the reference: v^2 / (R - 5.6) bounds it
    vmax = float(np.nanmax(log.states[:, 0, 3]))
    assert 0.5 * vmax ** 2 / 300.0 < trip["max_abs_lat_accel_mps2"] < 1.25 * vmax ** 2 / (300.0 - 5.6)
    assert trip["trip_time_s"] > 0.0 and trip["time_loss_s"] >= 0.0


def test_the_controller_decides_every_0_1_s_inside_a_long_step(tmp_path):
    import libsumo

    from hgtp_sumo import Controller

    cfg = write_traffic_sumocfg(tmp_path / "u", vehs_per_hour=600.0, ego_depart_s=1.0, end_s=20.0, ego_route=C3, step_s=0.5)
    ctl = Controller.from_config({"driver": {"type": "tactical"}}, ego_id="ego")
    libsumo.start(["sumo", "-c", str(cfg), "--no-step-log", "true"])
    try:
        outs = []
        while len(outs) < 6:
            out = ctl.step(libsumo)
            if out.active:
                outs.append(out)
            libsumo.simulationStep()
        # five decisions per SUMO step, 0.1 s apart along the road; the last one is what was sent
        assert all(len(o.decisions) == 5 and o.command is o.decisions[-1] for o in outs)
        s = [c.s_m for c in outs[2].decisions]
        assert all(b > a for a, b in zip(s, s[1:]))
        assert [round(o.time_s, 6) for o in outs] == [0.0, 0.5, 1.0, 1.5, 2.0, 2.5]
        assert ctl.policy.cfg.response_time_s == pytest.approx(ctl.config.safety.response_time_s + 0.4)
        ctl.release()
    finally:
        libsumo.close()


def test_the_controller_in_the_users_loop_says_when_its_ego_stalled(tmp_path):
    import libsumo

    from hgtp_sumo import Controller

    cfg = write_traffic_sumocfg(tmp_path / "u", vehs_per_hour=600.0, ego_depart_s=2.0, end_s=30.0, ego_route=C2C3,
                                ego_depart='departLane="1" departSpeed="5"')
    ctl = Controller.from_config({"driver": {"type": "tactical", "tactical": {"leader": {"goal_speed_mps": 0.0}}}},
                                 ego_id="ego")
    libsumo.start(["sumo", "-c", str(cfg), "--no-step-log", "true"])
    try:
        seen = []
        while libsumo.simulation.getTime() < 20.0:
            out = ctl.step(libsumo)
            if out.active:
                seen.append((out.time_s, ctl.stalled_at_s))
            libsumo.simulationStep()
        # stopped within a few seconds, stalled 10 s later; NaN until then
        assert all(math.isnan(a) for t, a in seen if t < 10.0)
        stalled = seen[-1][1]
        assert 0.0 < stalled < 6.0 and not ctl.reached_handback
        ctl.release()
    finally:
        libsumo.close()


def test_every_decision_of_a_long_step_that_falls_back_is_recorded(tmp_path):
    """A replan past its deadline falls back; inside a 0.5 s SUMO step each of the five decisions
    is a replan, and each fallback is an event of its own at its 0.1 s time (not only the last)."""
    cfg = write_traffic_sumocfg(tmp_path / "u", vehs_per_hour=600.0, ego_depart_s=1.0, end_s=6.0, ego_route=C3, step_s=0.5)
    ctl = load_controller(None, ["outputs.plot=false", "driver.tactical.solver.deadline_s=0.000000001"])
    res = attach_run(plan_attach(cfg, ctl, ego_id="ego"), tmp_path / "out")
    log = load_episode(res.run_dir / "episode.npz")
    driven = int(np.sum(np.isfinite(log.replan_ms[:, 0])))
    falls = [e for e in log.events if e.kind == "fallback"]
    assert driven >= 4 and bool(np.all(log.fallback[np.isfinite(log.replan_ms[:, 0]), 0]))
    assert len(falls) == 5 * driven and all("deadline" in e.detail for e in falls)
    t = np.array([e.time_s for e in falls])
    assert np.allclose(np.diff(t), 0.1)
    assert res.metrics.fallback_count == driven  # steps with a fallback
