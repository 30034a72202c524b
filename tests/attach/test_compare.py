"""``attach --compare`` (SUMO's own driver for the same vehicle, side by side) and ``--ego-sample N``
(a batch of takeovers of one configuration, one table per net, resumable) on real SUMO runs of the
S-bend net; their bad input (and an ego route its vClass may not use) as one line before SUMO starts."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from hgtp_sumo.bench.traffic_cfg import NET, write_traffic_sumocfg
from hgtp_sumo.config.base import ConfigError
from hgtp_sumo.config.sumocfg import departing_vehicles, load_sumocfg, sample_egos

C2C3 = "c2a c2b c2c c2d c2e c2f c2g c2h c3a c3b c3c c3d"


def _attach(*args, timeout=180):
    return subprocess.run([sys.executable, "-m", "hgtp_sumo", "attach", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout)


def test_compare_prints_the_takeover_beside_sumos_own_driver(tmp_path):
    cfg = write_traffic_sumocfg(tmp_path / "u", vehs_per_hour=900.0, ego_depart_s=4.0, end_s=60.0, ego_route=C2C3, step_s=0.5)
    proc = _attach(cfg, "--ego", "ego", "--out", tmp_path / "out", "--set", "outputs.plot=false", "--compare")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    head = next(i for i, ln in enumerate(lines) if ln.split() == ["takeover", "sumo_driver"])
    table = {ln.split()[0]: ln.split()[1:] for ln in lines[head + 1:] if ln and not ln.startswith("compare:")}
    assert table["trip"] == ["ok", "ok"]
    for key in ("trip_time_s", "time_loss_s", "min_ttc_s", "hard_braking_caused"):
        assert len(table[key]) == 2, key
    folder = Path(next(ln.split(": ", 1)[1] for ln in lines if ln.startswith("folder: ")))
    data = json.loads((folder / "compare.json").read_text())
    ours, sumo = data["takeover"], data["sumo_driver"]
    # both drove the same 627 m trip to its end: SUMO's driver at its own speed (40 m/s vType, 50 m/s limit)
    assert 12.0 < sumo["trip_time_s"] < 25.0 and 12.0 < ours["trip_time_s"] < 30.0
    assert data["trip_time_ratio"] == pytest.approx(ours["trip_time_s"] / sumo["trip_time_s"])
    assert sumo["success"] and sumo["sumo_offroad_steps"] == 0 and sumo["reached_handback"]
    assert float(table["trip_time_s"][1]) == pytest.approx(sumo["trip_time_s"], rel=1e-2)
    assert (folder / "sumo_driver" / "tripinfo.xml").is_file()


def test_ego_sample_runs_every_kth_vehicle_as_one_resumable_batch(tmp_path):
    cfg = write_traffic_sumocfg(tmp_path / "u", vehs_per_hour=600.0, ego_depart_s=4.0, end_s=50.0, ego_route=C2C3, step_s=0.5)
    c = load_sumocfg(cfg)
    deps = departing_vehicles(c)
    # the flow's cars every 6 s from 0 s before 50 s (bg.0 .. bg.8), and the ego at 4 s
    assert [v for _, v in deps] == ["bg.0", "ego", "bg.1", "bg.2", "bg.3", "bg.4", "bg.5", "bg.6", "bg.7", "bg.8"]
    assert sample_egos(c, 2) == ["bg.0", "bg.4"] and sample_egos(c, 3) == ["bg.0", "bg.2", "bg.5"]
    args = (cfg, "--ego-sample", 2, "--out", tmp_path / "out", "--set", "outputs.plot=false", "--workers", 2)
    first = _attach(*args)
    assert first.returncode == 0, first.stderr
    data = json.loads((tmp_path / "out" / "sample-traffic.json").read_text())
    assert [r["ego"] for r in data["rows"]] == ["bg.0", "bg.4"]
    assert data["summary"]["takeovers"] == 2 and data["net"] == str(NET.resolve())
    assert f"net: {NET.resolve()}" in first.stdout and "takeovers_ok: " in first.stdout
    assert (tmp_path / "out" / "sample-traffic.csv").read_text().splitlines()[0].startswith("ego,trip,trip_time_s")
    runs = sorted(p for p in (tmp_path / "out").iterdir() if p.is_dir())
    assert len(runs) == 2
    stamps = [(p / "metrics.json").stat().st_mtime_ns for p in runs]
    again = _attach(*args)  # resumed: read, not run again
    assert again.returncode == 0, again.stderr
    assert [(p / "metrics.json").stat().st_mtime_ns for p in runs] == stamps
    assert json.loads((tmp_path / "out" / "sample-traffic.json").read_text())["rows"] == data["rows"]
    # as Ray tasks that get the files as data: the same takeovers, the run folders written here
    ray_run = _attach(cfg, "--ego-sample", 2, "--out", tmp_path / "ray", "--set", "outputs.plot=false",
                      "--backend", "ray", "--workers", 2, timeout=300)
    assert ray_run.returncode == 0, ray_run.stderr
    rows = json.loads((tmp_path / "ray" / "sample-traffic.json").read_text())["rows"]
    assert [r["ego"] for r in rows] == ["bg.0", "bg.4"] and all(r["node_id"] for r in rows)
    for mine, theirs in zip(rows, data["rows"]):
        assert Path(mine["run"]).parent == tmp_path / "ray" and Path(mine["run"]).name == Path(theirs["run"]).name
        same = ("trip", "trip_time_s", "min_ttc_s", "offroad_steps", "envelope_steps", "controlled_steps")
        assert {k: mine[k] for k in same} == {k: theirs[k] for k in same}
        hashes = [json.loads((Path(r["run"]) / "metrics.json").read_text())["trajectory_hash"] for r in (mine, theirs)]
        assert hashes[0] == hashes[1]  # the same trajectory, bit for bit


def test_a_takeover_payload_names_no_driver_path(tmp_path):
    from hgtp_sumo.config.controller import load_controller
    from hgtp_sumo.takeover.attach import plan_attach
    from hgtp_sumo.takeover.remote import make_payload

    cfg = write_traffic_sumocfg(tmp_path / "u", vehs_per_hour=600.0, ego_depart_s=4.0, end_s=50.0, ego_route=C2C3)
    plan = plan_attach(cfg, load_controller(None, []), ego_id="bg.1")
    payload, files = make_payload(plan, True, 60.0)
    assert len(files) == len(payload.files) >= 3 and all(f.is_file() for f in files)  # .sumocfg, net, routes
    text = repr(payload)
    assert str(tmp_path) not in text and str(NET.parent) not in text
    assert not any(Path(f).is_absolute() for f in (payload.sumocfg, *payload.files))


def test_bad_input_of_compare_and_ego_sample_is_one_line(tmp_path):
    cfg = write_traffic_sumocfg(tmp_path / "u", vehs_per_hour=600.0, ego_depart_s=4.0, end_s=50.0, ego_route=C2C3)
    both = _attach(cfg, "--ego", "ego", "--compare", "--traci-port", 12345, "--out", tmp_path / "out")
    assert both.returncode == 2 and both.stderr.count("\n") == 1 and "--compare" in both.stderr and "--traci-port" in both.stderr
    many = _attach(cfg, "--ego-sample", 11, "--out", tmp_path / "out")
    assert many.returncode == 2 and many.stderr.count("\n") == 1, many.stderr
    assert many.stderr.startswith(f"error: {cfg.resolve()}: --ego-sample: 11 takeovers asked, but only 10 vehicles")
    ray_alone = _attach(cfg, "--ego", "ego", "--backend", "ray", "--out", tmp_path / "out")
    assert ray_alone.returncode == 2 and ray_alone.stderr.count("\n") == 1 and "--ego-sample" in ray_alone.stderr
    assert not (tmp_path / "out").exists()  # nothing ran


def test_an_ego_route_its_vclass_may_not_use_is_refused_naming_the_edge(tmp_path):
    net = tmp_path / "net.net.xml"
    text = NET.read_text()
    # edge c2c's lanes for buses only (SUMO's allow): a passenger ego routed over it cannot drive there
    start = text.index('<edge id="c2c"')
    stop = text.index("</edge>", start)
    net.write_text(text[:start] + text[start:stop].replace('<lane id="c2c_', '<lane allow="bus" id="c2c_') + text[stop:])
    cfg = write_traffic_sumocfg(tmp_path / "u", ego_route=C2C3)
    cfg.write_text(cfg.read_text().replace(str(NET), str(net)))
    with pytest.raises(ConfigError) as err:
        load_sumocfg(cfg, ego_id="ego")
    msg = str(err.value)
    assert msg.startswith(str(cfg.with_name("traffic.rou.xml"))) and "\n" not in msg
    assert "vehicle 'ego'.route" in msg and "vClass 'passenger' may use no lane of edge 'c2c'" in msg
    # a bus may
    rou = cfg.with_name("traffic.rou.xml")
    rou.write_text(rou.read_text().replace('<vType id="av" ', '<vType id="av" vClass="bus" '))
    assert load_sumocfg(cfg, ego_id="ego").ego.route_edges[2] == "c2c"
