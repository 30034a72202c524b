"""The libsumo / TraCI switch (``sim/backend.py``): the same integration checks on both backends,
the same trajectory on both, and the gui's command line built and validated without a display.

TraCI runs the eclipse-sumo wheel's headless ``sumo`` binary over a local socket (the ``test``
extra installs the wheel). sumo-gui itself cannot be tested headless; only its command line is.
"""

from __future__ import annotations

import json
import socket
import subprocess
from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config import load_scenario
from hgtp_sumo.policies import build_all
from hgtp_sumo.sim.backend import Backend, BackendError, BackendSpec, find_binary, sumo_command
from hgtp_sumo.sim.loop import run_episode
from hgtp_sumo.sim.session import SumoSession
from hgtp_sumo.types import Command

BACKENDS = [BackendSpec("libsumo"), BackendSpec("traci")]
IDS = ["libsumo", "traci"]


@pytest.mark.parametrize("backend", BACKENDS, ids=IDS)
def test_insertion_and_commanded_pose_exact(make_scenario, scenario_data, backend):
    sc = make_scenario(scenario_data(
        ego_start={"s_m": 100.0, "d_m": 0.4, "speed_mps": 31.5, "heading_rad": 0.05},
        human_start={"s_m": 60.0, "lane": 1, "speed_mps": 24.0},
        human_driver={"type": "sumo", "car_following_model": "IDM"},
    ))
    with SumoSession(sc, backend=backend) as sim:
        assert sim.present == {"ego", "human"}
        assert sim.read("ego") == pytest.approx((100.0, 0.4, 0.05, 31.5), abs=1e-9)
        assert sim.read("human") == pytest.approx((60.0, 3.7, 0.0, 24.0), abs=1e-9)
        for s, d, psi, v in [(103.15, 0.5, 0.04, 31.0), (106.2, 0.7, 0.03, 30.5)]:
            sim.read("ego")
            sim.apply("ego", Command(s, d, psi, v))
            sim.step()
            assert sim.read("ego") == pytest.approx((s, d, psi, v), abs=1e-9)
        assert sim.time_s == pytest.approx(0.2)


@pytest.mark.parametrize("backend", BACKENDS, ids=IDS)
def test_collisions_faults_and_start_failures_recorded(make_scenario, scenario_data, backend):
    two_cars = scenario_data
    rams = two_cars(ego_start={"s_m": 120.0, "lane": 0, "speed_mps": 20.0}, ego_driver={"type": "scripted"},
                    human_start={"s_m": 100.0, "lane": 0, "speed_mps": 30.0}, human_driver={"type": "constant"})
    sc = make_scenario({**rams, "safety": {"enabled": False}})
    log = run_episode(sc, build_all(sc), backend=backend)
    assert log.status == "ok" and log.sumo_collisions and set(log.sumo_collisions[0][1:]) == {"ego", "human"}

    for fault, kind in (("remove_vehicle", "vanished"), ("sumo_error", "sumo_error")):
        sc = make_scenario({**two_cars(human_driver={"type": "sumo"}),
                            "faults": [{"kind": fault, "at_s": 1.0, "vehicle": "human"}]})
        log = run_episode(sc, build_all(sc), backend=backend)
        assert log.status == "failed" and log.events[-1].kind == kind, log.reason
        assert 1.0 <= log.time_s[-1] <= 1.2

    sc = make_scenario(two_cars(sumo={"extra_args": ["--no-such-option-xyz", "1"]}))
    log = run_episode(sc, build_all(sc), backend=backend)
    assert log.status == "failed" and "no-such-option-xyz" in log.reason and log.events[-1].kind == "sumo_error"


def test_libsumo_and_traci_give_the_same_trajectory_and_outputs(tmp_path):
    # A planner (tactical, M = 5) against a SUMO IDM car on the S-bend: many steps of reading,
    # planning from what was read, commanding, and SUMO's own car-following in between.
    from hgtp_sumo.runner.run import run_scenario

    sets = ["simulation.duration_s=4.0", "ego.driver.type=tactical", "outputs.plot=false",
            "outputs.statistics=true", "outputs.ssm=true", "humans.0.driver={type: sumo, car_following_model: IDM}"]
    sc = load_scenario(Path(__file__).resolve().parents[2] / "scenarios" / "curved_overtaking.yaml", sets)
    a = run_scenario(sc, tmp_path / "libsumo")
    b = run_scenario(sc, tmp_path / "traci", backend=BackendSpec("traci"))
    assert a.ok and b.ok, (a.reason, b.reason)
    assert a.metrics.n_steps == b.metrics.n_steps == 41
    assert a.trajectory_hash == b.trajectory_hash
    ma, mb = (json.loads((r.run_dir / "metrics.json").read_text()) for r in (a, b))
    assert ma["sumo"]["statistics"] == mb["sumo"]["statistics"] and ma["sumo"]["ssm"] == mb["sumo"]["ssm"]


def test_connect_to_a_running_sumo_on_a_port(make_scenario, scenario_data):
    two_cars = scenario_data
    # A SUMO started by someone else, listening on a port (e.g. another co-simulation): the
    # session loads its own options into it and gives the trajectory libsumo gives.
    sc = make_scenario(two_cars(human_driver={"type": "sumo", "car_following_model": "IDM"}))
    ref = run_episode(sc, build_all(sc))
    with socket.socket() as s:
        s.bind(("localhost", 0))
        port = s.getsockname()[1]
    net = str(sc.road.net_path)
    proc = subprocess.Popen([find_binary(BackendSpec("traci")), "-n", net, "--remote-port", str(port),
                             "--no-step-log", "true"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        log = run_episode(sc, build_all(sc), backend=BackendSpec("traci", port=port))
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:  # never leave a SUMO behind, whatever failed
            proc.kill()
            proc.wait()
    assert log.status == "ok" and log.trajectory_hash() == ref.trajectory_hash()
    assert proc.returncode == 0


def test_nothing_listening_on_the_port_is_one_clear_error():
    with socket.socket() as s:
        s.bind(("localhost", 0))
        port = s.getsockname()[1]
    with pytest.raises(BackendError, match=f"--traci-port {port}: nothing is listening"):
        Backend(BackendSpec("traci", port=port)).attach()


def test_gui_command_line_built_and_validated_without_a_display():
    spec = BackendSpec.from_flags(gui=True, realtime=True)
    assert spec.kind == "traci" and spec.name == "traci-gui"
    cmd = sumo_command(spec, ["-n", "x.net.xml", "--step-length", "0.1"], 0.1, env={"DISPLAY": ":0"})
    assert cmd[0].endswith("sumo-gui") and cmd[1:5] == ["-n", "x.net.xml", "--step-length", "0.1"]
    assert cmd[5:] == ["--start", "true", "--quit-on-end", "true", "--delay", "100.0"]
    with pytest.raises(BackendError, match="no display"):
        sumo_command(spec, [], 0.1, env={})
    assert BackendSpec.from_flags() == BackendSpec("libsumo")
    assert BackendSpec.from_flags(traci_port=8813).name == "traci-port:8813"
    with pytest.raises(BackendError, match="need the TraCI backend"):
        BackendSpec("libsumo", gui=True)
    with pytest.raises(BackendError, match="only with --gui"):
        BackendSpec("traci", realtime=True)
    with pytest.raises(BackendError, match="not found"):
        find_binary(BackendSpec("traci", binary="no-such-sumo-binary"))


def test_gui_overlay_draws_plan_prediction_and_partner_headless(make_scenario, scenario_data):
    # What --gui draws, on a headless sumo over TraCI (polygons and colours need no window; the
    # view calls are skipped without a gui): the ego's plan and its prediction of the human as
    # polygons that move with them every step, the partner car coloured.
    from hgtp_sumo.sim.gui import PARTNER_RGBA, PLAN_ID, PREDICTION_ID, GuiOverlay, plan_outline

    sc = make_scenario(scenario_data(ego_driver={"type": "tactical"}, human_driver={"type": "sumo"},
                                     human_start={"s_m": 120.0, "lane": 0, "speed_mps": 26.0}))
    pols = build_all(sc)
    for vid, p in pols.items():
        p.reset(sc.road, 0.1, 0)
    with SumoSession(sc, backend=BackendSpec("traci")) as sim:
        api = sim._sumo.api
        sim.overlay = GuiOverlay(api, sc.road, "ego")
        assert sim.overlay.has_gui is False
        shapes = []
        for k in range(3):
            from hgtp_sumo.types import Observation

            obs = Observation(k * 0.1, k, 0.1, "ego", {"ego": sim.state("ego"), "human": sim.state("human")})
            cmd = pols["ego"].act(obs)
            sim.apply("ego", cmd)
            plan, pred = api.polygon.getShape(PLAN_ID), api.polygon.getShape(PREDICTION_ID)
            # (arrays: pytest >= 9.2's approx refuses nested sequences of points)
            np.testing.assert_allclose(np.asarray(plan), np.asarray(plan_outline(sc.road, cmd.plan.states, 1.8)),
                                       rtol=1e-6, atol=1e-9)
            np.testing.assert_allclose(np.asarray(pred),
                                       np.asarray(plan_outline(sc.road, cmd.predictions["human"].states, 1.8)),
                                       rtol=1e-6, atol=1e-9)
            shapes.append(plan[0][0])
            assert api.vehicle.getColor("human") == PARTNER_RGBA
            sim.step()
        assert shapes[0] < shapes[1] < shapes[2]  # updated every step, moving with the ego
