"""``hgtp-sumo attach``/``export`` with real SUMO: a user's configuration on the S-bend net with
flows and a named ego on its own multi-edge route; an exported scenario gives the run's
trajectory; bad configurations are rejected before SUMO starts, naming the file."""

from __future__ import annotations

import gzip
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.takeover.attach import attach_run, plan_attach
from hgtp_sumo.bench.traffic_cfg import NET, write_traffic_sumocfg
from hgtp_sumo.config import load_scenario
from hgtp_sumo.config.controller import load_controller
from hgtp_sumo.takeover.export import export_scenario
from hgtp_sumo.runner.run_folder import load_episode
from hgtp_sumo.road import load_road
from hgtp_sumo.runner.run import run_scenario
from hgtp_sumo.sim.backend import BackendSpec

REPO = Path(__file__).resolve().parents[2]


def test_ego_taken_over_at_departure_follows_its_route_to_the_end(tmp_path, monkeypatch):
    cfg = write_traffic_sumocfg(tmp_path / "user", vehs_per_hour=1500.0, ego_depart_s=8.0, end_s=120.0,
                                ego_route="c2a c2b c2c c2d c2e c2f c2g c2h c3a c3b c3c c3d")
    # the user's detectors and mean data, writing beside the file, into a subfolder and to an
    # absolute path elsewhere (two detectors share one file, as SUMO allows)
    (cfg.parent / "out").mkdir()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    # gzipped, as SUMO reads it too: the redirected copy is plain XML
    (cfg.parent / "det.add.xml.gz").write_bytes(gzip.compress(f"""<additional>
    <inductionLoop id="d1" lane="c2a_0" pos="10" period="10" file="det.xml"/>
    <inductionLoop id="d2" lane="c2a_1" pos="10" period="10" file="det.xml"/>
    <laneAreaDetector id="a1" lane="c3b_0" pos="2" length="50" period="10" file="out/area.xml"/>
    <edgeData id="ed" period="30" file="{elsewhere / 'edges.xml'}"/>
</additional>
""".encode()))
    cfg.write_text(cfg.read_text().replace(
        '<route-files value="traffic.rou.xml"/>', '<route-files value="traffic.rou.xml"/>\n        <additional-files value="det.add.xml.gz"/>'))
    # the goal speed given (its own desired speed would be its vType's 40 m/s): the ego then keeps
    # near the background cars (30 m/s), which the checks of its log below need
    ctl = load_controller(None, ["outputs.tripinfo=true", "outputs.statistics=true", "outputs.ssm=true",
                                 "driver.tactical.leader.goal_speed_mps=35.0"])
    monkeypatch.chdir(tmp_path)  # a relative output folder, as `--out out` gives it
    res = attach_run(plan_attach(cfg, ctl, ego_id="ego"), "out")
    assert res.ok, res.reason
    d = res.run_dir
    assert d.is_absolute() and d.parent == tmp_path / "out"
    for f in ("config.resolved.yaml", "trajectory.csv", "metrics.json", "episode.npz", "trajectory.png",
              "trajectory_xy.png", "tripinfo.xml", "statistics.xml", "ssm.xml", "sumo/summary.xml",
              "sumo/det.xml", "sumo/area.xml", "sumo/edges.xml"):
        assert (d / f).is_file(), f
    # every output of the user's files is in the run folder, none where the files named them
    assert sorted(p.name for p in cfg.parent.rglob("*.xml*")) == ["det.add.xml.gz", "traffic.rou.xml"]
    assert not any(elsewhere.iterdir())
    det = (d / "sumo" / "det.xml").read_text()
    assert 'id="d1"' in det and 'id="d2"' in det and 'nVehContrib="' in det
    m = json.loads((d / "metrics.json").read_text())
    # taken over in the step SUMO inserted it (its tripinfo depart), at 0.1 s steps
    assert m["sumo"]["ego_trip"]["depart_s"] == pytest.approx(8.0)
    assert m["takeover_time_s"] == pytest.approx(8.1)
    log = load_episode(d / "episode.npz")
    assert log.vehicle_ids[0] == "ego" and len(log.vehicle_ids) >= 2  # background cars were near it
    ego = log.states[:, 0]
    assert ego[0, 0] < 5.0  # at the start of its route (c2a)
    # to its route's end: the arcs c2 + c3 (c2a..c3d) = 627.7 m, handed back 20 m before it; SUMO then finished the trip
    assert ego[-1, 0] + 2.25 >= 627.7 - 20.0 - 3.5
    assert log.events[-1].kind == "road_end"
    assert m["sumo"]["ego_trip"]["arrival_s"] is not None
    assert not m["collision"] and m["sumo"]["statistics"]["teleports"] == 0
    assert (log.replan_ms[:-1, 0] > 0).all()  # the planner decided every step


def _equivalence_scenario(tmp_path):
    data = (REPO / "scenarios" / "overtaking.yaml").read_text()
    src = tmp_path / "eq.yaml"
    src.write_text(data)
    sets = ["simulation.duration_s=3.0", "ego.driver.type=tactical", "outputs.plot=false",
            f"road.net={REPO / 'sumo_nets' / 'highway2.net.xml'}",
            "humans.0.start={s_m: 205.0, lane: 1, speed_mps: 28.0}",
            "humans.0.driver={type: sumo, car_following_model: IDM}"]
    return load_scenario(src, sets)


def test_attach_on_an_exported_scenario_gives_the_run_trajectory(tmp_path):
    sc = _equivalence_scenario(tmp_path)
    ref = run_scenario(sc, tmp_path / "runs")
    assert ref.ok, ref.reason
    ex = export_scenario(sc, tmp_path / "exported")
    assert ex.notes == ()
    ctl = load_controller(ex.controller)
    plan = plan_attach(ex.sumocfg, ctl, ego_id="ego")
    a = attach_run(plan, tmp_path / "attached")
    b = attach_run(plan, tmp_path / "attached-traci", backend=BackendSpec("traci"))
    assert a.ok and b.ok, (a.reason, b.reason)
    assert a.metrics.n_steps == ref.metrics.n_steps == 31
    assert a.trajectory_hash == ref.trajectory_hash == b.trajectory_hash
    # a SUMO someone else started on the exported files (--traci-port): the same trajectory; its
    # own options are kept, and those weaker than attach's are recorded
    for extra, unsafe in (([], []), (["--collision.action", "teleport", "--time-to-teleport", "300"],
                                     ["collision.action", "time-to-teleport"])):
        c = _attach_on_a_port(plan, ex.sumocfg, extra, tmp_path / f"port{len(extra)}")
        assert c.ok and c.trajectory_hash == ref.trajectory_hash, c.reason
        got = c.metrics.extra["running_sumo_unsafe_options"]
        assert sorted(got) == unsafe and (not got or (got["collision.action"] == "teleport"
                                                      and float(got["time-to-teleport"]) == 300.0))
        kinds = [e.kind for e in load_episode(c.run_dir / "episode.npz").events]
        assert kinds.count("sumo_option") == len(unsafe)


def _attach_on_a_port(plan, sumocfg, extra, out):
    import socket

    from hgtp_sumo.sim.backend import find_binary

    with socket.socket() as s:
        s.bind(("localhost", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen([find_binary(BackendSpec("traci")), "-c", str(sumocfg), "--remote-port", str(port),
                             "--no-step-log", "true", *extra], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        res = attach_run(plan, out, backend=BackendSpec("traci", port=port))
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:  # never leave a SUMO behind, whatever failed
            proc.kill()
            proc.wait()
    return res


def test_attach_on_an_exported_curved_scenario_gives_the_run_trajectory_to_a_millimetre(tmp_path):
    """On the S-bend the export departs each car with its front bumper where the run puts it
    (takeover/export.py): the humans then follow the run's trajectory exactly from the first step SUMO
    drives them; what remains is SUMO's departure heading (its lane's chord, the run's our
    line's tangent), < 4e-4 rad, ~1 mm across at the centre at these starts (up to 0.44 deg near
    the inflection), in the first row, which the planner carries on as a few micrometres. Before the export wrote the projected front bumper, the ego
    started 0.15 m and the human 0.35 m behind the run's."""
    sets = ["simulation.duration_s=3.0", "ego.driver.type=tactical", "outputs.plot=false",
            # her front bumper mid-chord of c1b_0 (SUMO departs along the lane's 5 m chord)
            "humans.0.start={s_m: 203.0, lane: 0, speed_mps: 28.0}",
            "humans.0.driver={type: sumo, car_following_model: IDM}"]
    sc = load_scenario(REPO / "scenarios" / "curved_overtaking.yaml", sets)
    assert not sc.road.is_straight and len(sc.road.edges) >= 3
    ref = run_scenario(sc, tmp_path / "runs")
    ex = export_scenario(sc, tmp_path / "exported")
    assert ex.notes == ()
    plan = plan_attach(ex.sumocfg, load_controller(ex.controller), ego_id="ego")
    a = attach_run(plan, tmp_path / "attached")
    b = attach_run(plan, tmp_path / "attached-traci", backend=BackendSpec("traci"))
    assert ref.ok and a.ok and b.ok, (ref.reason, a.reason, b.reason)
    assert a.trajectory_hash == b.trajectory_hash  # libsumo and TraCI: bit for bit
    run_log, att = load_episode(ref.run_dir / "episode.npz"), load_episode(a.run_dir / "episode.npz")
    assert att.vehicle_ids == run_log.vehicle_ids == ("ego", "human") and att.states.shape == run_log.states.shape
    diff = np.abs(att.states - run_log.states)  # (T, 2, [s, d, psi, v])
    assert diff[:, :, :2].max() < 1e-3 and diff[:, :, 2].max() < 4e-4 and diff[:, :, 3].max() < 1e-4
    assert diff[1:, 1].max() < 1e-9  # the human: SUMO's own motion from the same lane position
    assert diff[-1, 0, :2].max() < 1e-4  # the ego at the end: within 0.1 mm of the run
    assert run_log.states[-1, 0, 0] - run_log.states[0, 0, 0] > 80.0  # it drove along the bend


def _s_bend_edges(min_length_m: float) -> list[str]:
    """The S-bend's edges after its first straight, whatever the net cuts its arcs into, until
    they are ``min_length_m`` long."""
    import sumolib

    net = sumolib.net.readNet(str(NET))
    path, _ = net.getShortestPath(net.getEdge("s0"), net.getEdge("s4"))
    out, total = [], 0.0
    for e in path[1:-1]:
        out.append(e.getID())
        total += e.getLength()
        if total >= min_length_m:
            break
    return out


def test_attach_in_traffic_plays_the_game_with_a_partner_among_others(tmp_path):
    """The multi-car planner (hierarchical 3D, the scene's partner rule) on a user's sumocfg with
    a flow: the ego departs among 15 m/s traffic (2400 veh/h) on its ~600 m route, plays the game
    with a partner while other cars are near, and drives to its route's end without a collision."""
    route = _s_bend_edges(600.0)  # old ids: c1 c2
    cfg = write_traffic_sumocfg(tmp_path / "user", vehs_per_hour=2400.0, ego_depart_s=40.0, end_s=120.0,
                                ego_route=" ".join(route), ego_depart='departLane="free" departSpeed="avg"',
                                bg_max_speed_mps=15.0)
    ctl = load_controller(None, ["outputs.plot=false", "outputs.statistics=true"])
    assert ctl.driver.type == "hierarchical_3d"
    res = attach_run(plan_attach(cfg, ctl, ego_id="ego"), tmp_path / "out")
    assert res.ok, res.reason
    log = load_episode(res.run_dir / "episode.npz")
    partner = log.partner[:, 0]
    played = partner != ""
    assert played.mean() > 0.9 and len(set(partner[played])) >= 2  # a partner nearly always, several in turn
    col = {vid: j for j, vid in enumerate(log.vehicle_ids)}
    assert all(log.present[k, col[p]] for k, p in enumerate(partner) if p)  # one of the cars observed then
    assert (log.present.sum(axis=1)[played] >= 3).mean() > 0.9  # ego + partner + others
    # the others of the ego's scene are logged too, each a car observed then, and its scene metrics read them
    n_others = (log.other_ids()[:, 0] != "").sum(axis=1)
    assert (n_others[played] >= 1).mean() > 0.9
    assert all(log.present[k, col[v]] for k in range(log.time_s.size) for v in log.others_at(k, log.vehicle_ids[0]))
    m = res.metrics
    e = m.scene.of(log.vehicle_ids[0])
    assert e.others_max == int(n_others.max()) and e.partner_share > 0.9 and e.n_partners == len(set(partner[played]))
    assert not m.collision and m.sumo.statistics.collisions == 0
    # to its route's end: handed back when its front came within 20 m of it (one step: < 3.5 m)
    length = load_road(NET, route=route).length_m
    assert log.events[-1].kind == "road_end" and log.states[-1, 0, 0] + 2.25 >= length - 20.0 - 3.5

_CHILD = r"""
import json, sys
from hgtp_sumo.takeover.attach import plan_attach
from hgtp_sumo.config import ConfigError
from hgtp_sumo.config.controller import load_controller
out = {}
for arg in sys.argv[1:]:
    path, ego = arg.split("::")
    kw = {"ego_type": ego[5:]} if ego.startswith("type:") else {"ego_id": ego}
    try:
        plan_attach(path, load_controller(), **kw)
    except ConfigError as exc:
        out[arg] = str(exc)
    else:
        out[arg] = None
out["__sumo__"] = "libsumo" in sys.modules or "traci" in sys.modules
print(json.dumps(out))
"""


def test_bad_configurations_rejected_before_sumo_starts_naming_the_file(tmp_path):
    def make(name, **kw):
        return write_traffic_sumocfg(tmp_path / name, **kw)

    ok = make("ok")
    late = make("late", ego_depart_s=500.0, end_s=100.0)
    step = make("step", step_s=0.25)
    long_step = make("long_step", step_s=1.5)
    unknown = make("unknown")
    unknown.write_text(unknown.read_text().replace("<random_number>", '<processing>\n        <no-such-option value="1"/>\n    </processing>\n    <random_number>'))
    nostep = make("nostep")
    nostep.write_text(nostep.read_text().replace('        <step-length value="0.1"/>\n', ""))
    missing = make("missing")
    (missing.parent / "traffic.rou.xml").unlink()
    badroute = make("badroute", ego_route="c1a c3a")
    trip = make("trip")
    rou = trip.with_name("traffic.rou.xml")
    text = rou.read_text()
    start, stop = text.index('<vehicle id="ego"'), text.index("</vehicle>") + len("</vehicle>")
    rou.write_text(text[:start] + '<trip id="ego" type="av" depart="10" from="c1a" to="nowhere"/>' + text[stop:])
    # accepted: the ego's route defined in an additional file, or drawn from a routeDistribution
    elsewhere = make("elsewhere")
    rou2 = elsewhere.with_name("traffic.rou.xml")
    text = rou2.read_text()
    start, stop = text.index('<vehicle id="ego"'), text.index("</vehicle>") + len("</vehicle>")
    rou2.write_text(text[:start] + '<vehicle id="ego" type="av" depart="10" route="egos"/>\n'
                    '    <vehicle id="ego2" type="av" depart="11" route="mix"/>' + text[stop:])
    edges = " ".join(_s_bend_edges(300.0))
    (elsewhere.parent / "r.add.xml").write_text(f'<additional><route id="egos" edges="{edges}"/><routeDistribution id="mix">'
                                                f'<route id="m1" edges="{edges}" probability="1"/></routeDistribution></additional>')
    elsewhere.write_text(elsewhere.read_text().replace(
        '<route-files value="traffic.rou.xml"/>', '<route-files value="traffic.rou.xml"/>\n        <additional-files value="r.add.xml"/>'))
    cases = {
        f"{late}::ego": (str(late.with_name("traffic.rou.xml")), "departs at 500 s, at or after the configuration's end (100 s): it never departs"),
        f"{step}::ego": (str(step), "step-length: expected a multiple of 0.1 s from 0.1 to 1 s (the planners decide every 0.1 s), got 0.25 s"),
        f"{long_step}::ego": (str(long_step), "step-length: expected a multiple of 0.1 s from 0.1 to 1 s (the planners decide every 0.1 s), got 1.5 s"),
        f"{unknown}::ego": (str(unknown), "processing.no-such-option: unknown SUMO option"),
        f"{missing}::ego": (str(missing), "route-files: file not found"),
        f"{ok}::nobody": (str(ok.with_name("traffic.rou.xml")), "--ego: vehicle 'nobody' is not in the route files"),
        f"{ok}::type:truck": (str(ok), "--ego-type: no vehicle, trip or flow of vType 'truck'"),
        f"{badroute}::ego": (str(badroute.with_name("traffic.rou.xml")), "are not connected"),
        f"{tmp_path / 'none.sumocfg'}::ego": (str(tmp_path / "none.sumocfg"), "file not found"),
        # a flow's vehicle N departs at begin + N * 3 s (1200 veh/h): the 99999th never, before 200 s
        f"{ok}::bg.99999": (str(ok.with_name("traffic.rou.xml")), "flow 'bg' (one vehicle every 3 s from 0 s) ends at 200 s"),
        f"{trip}::ego": (str(rou), "vehicle 'ego'.to: edge 'nowhere' is not in the net"),
    }
    proc = subprocess.run([sys.executable, "-c", _CHILD, f"{ok}::ego", f"{ok}::type:av", f"{ok}::bg.3", f"{elsewhere}::ego", f"{elsewhere}::ego2", f"{nostep}::ego", *cases],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout)
    assert got.pop("__sumo__") is False  # nothing started SUMO, nothing imported it
    assert got.pop(f"{ok}::ego") is None and got.pop(f"{ok}::type:av") is None and got.pop(f"{ok}::bg.3") is None
    assert got.pop(f"{elsewhere}::ego") is None and got.pop(f"{elsewhere}::ego2") is None
    assert got.pop(f"{nostep}::ego") is None  # SUMO's default step, 1 s: ten decisions per step
    for arg, (file, expect) in cases.items():
        assert got[arg] is not None, f"{arg} accepted"
        assert got[arg].startswith(file) and expect in got[arg], (arg, got[arg])
    # the command line: one line, exit 2
    cli = subprocess.run([sys.executable, "-m", "hgtp_sumo", "attach", str(step), "--ego", "ego"],
                         capture_output=True, text=True, timeout=120)
    assert cli.returncode == 2 and cli.stderr.count("\n") == 1 and "step-length" in cli.stderr


def test_attach_reports_the_other_cars_of_a_model_courtesy_does_not_know(tmp_path):
    """The user's background cars follow W99 and ACC (models the courtesy kernels do not know):
    attach says so once per vType (a ``bg_model_unchecked`` event at its first car) and reports
    the cars by model in its results (``bg_models_unchecked`` in metrics.json)."""
    # to its route's end (~200 m), where attach hands it back and SUMO finishes its trip (a run that
    # ends at the configuration's end with the ego still taken over leaves libsumo in a state
    # in which a later simulation of this process crashes when a vehicle 'ego' is removed)
    cfg = write_traffic_sumocfg(tmp_path / "user", vehs_per_hour=1800.0, ego_depart_s=50.0, end_s=100.0,
                                ego_route="c3a c3b c3c c3d")
    rou = cfg.with_name("traffic.rou.xml")
    text = rou.read_text().replace('carFollowModel="Krauss"', 'carFollowModel="W99"').replace(
        '<vType id="av"', '<vType id="acc" length="4.5" width="1.8" maxSpeed="28" carFollowModel="ACC"/>\n    <vType id="av"')
    text = text.replace('<vehicle id="ego"', '<flow id="acc" type="acc" route="through" begin="1" end="100" '
                        'vehsPerHour="1200" departLane="best" departSpeed="max"/>\n    <vehicle id="ego"')
    rou.write_text(text)
    ctl = load_controller(None, ["driver={type: tactical}", "outputs.plot=false"])
    res = attach_run(plan_attach(cfg, ctl, ego_id="ego"), tmp_path / "out")
    assert res.ok, res.reason
    log = load_episode(res.run_dir / "episode.npz")
    assert log.events[-1].kind == "road_end"
    ev = [e for e in log.events if e.kind == "bg_model_unchecked"]
    assert sorted(e.detail.split("'")[1] for e in ev) == ["acc", "car"], [e.detail for e in ev]
    first = {e.detail.split("'")[1]: e for e in ev}
    assert first["car"].vehicle_id.startswith("bg.") and "W99" in first["car"].detail
    assert first["acc"].vehicle_id.startswith("acc.") and "ACC" in first["acc"].detail
    counts = json.loads((res.run_dir / "metrics.json").read_text())["bg_models_unchecked"]
    seen = {f: sum(v.startswith(f + ".") for v in log.vehicle_ids) for f in ("bg", "acc")}
    assert seen["bg"] >= 2 and seen["acc"] >= 1, log.vehicle_ids
    assert set(counts) == {"W99", "ACC"} and counts["W99"] >= seen["bg"] and counts["ACC"] >= seen["acc"]
    assert counts["W99"] > 1  # several cars, one event
    assert res.metrics.extra["bg_models_unchecked"] == counts
