"""``hgtp_sumo.Controller`` inside the user's own loop: the README's example runs as written
(libsumo), and a TraCI connection the user started works the same way (ego found by vType)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from hgtp_sumo.bench.traffic_cfg import write_traffic_sumocfg

REPO = Path(__file__).resolve().parents[2]


def _readme_example() -> str:
    text = (REPO / "README.md").read_text()
    block = re.search(r"<!-- controller-example -->\s*```python\n(.*?)```", text, re.S)
    assert block, "README lost its controller example"
    return block.group(1)


def test_readme_example_runs(tmp_path):
    code = _readme_example()
    assert 15 <= len(code.strip().splitlines()) <= 25
    cfg = write_traffic_sumocfg(tmp_path / "user", vehs_per_hour=900.0, ego_depart_s=3.0, end_s=60.0, ego_route="c3a c3b c3c c3d")
    script = tmp_path / "example.py"
    script.write_text(code)
    proc = subprocess.run([sys.executable, str(script), str(cfg)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    last = proc.stdout.strip().splitlines()[-1]
    steps = int(re.match(r"controlled (\d+) steps", last).group(1))
    # the arc c3 (c3a..c3d) is 209.1 m; departing at ~30 m/s and handed back 20 m before its end: ~6 s of control
    assert 40 <= steps <= 90, last


def test_controller_with_a_users_traci_connection_and_an_ego_vtype(tmp_path):
    import traci

    from hgtp_sumo import Controller
    from hgtp_sumo.sim.backend import BackendSpec, find_binary

    cfg = write_traffic_sumocfg(tmp_path / "user", vehs_per_hour=900.0, ego_depart_s=3.0, end_s=60.0, ego_route="c3a c3b c3c c3d")
    routes = cfg.with_name("traffic.rou.xml")
    routes.write_text(routes.read_text().replace('id="ego"', 'id="veh7"'))
    ctl = Controller.from_config({"driver": {"type": "tactical"}}, ego_type="av")
    traci.start([find_binary(BackendSpec("traci")), "-c", str(cfg), "--no-step-log", "true"], label="user-loop")
    conn = traci.getConnection("user-loop")
    try:
        active, first = 0, None
        for _ in range(300):
            out = ctl.step(conn)
            if out.active:
                active += 1
                first = first if first is not None else conn.simulation.getTime()
                assert out.command is not None and out.replan is not None and "veh7" in out.states
                assert conn.vehicle.getSpeedMode("veh7") == 0  # ours, not SUMO's
            if out.done:
                break
            conn.simulationStep()
        assert ctl.ego_id == "veh7" and ctl.policy.vehicle_id == "veh7" and out.done and active > 40
        assert abs(first - 3.1) < 1e-9  # taken over in the step after its departure at 3 s
        assert conn.vehicle.getSpeedMode("veh7") == 31  # handed back to SUMO's driver
    finally:
        conn.close()
