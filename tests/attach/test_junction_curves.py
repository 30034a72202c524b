"""Driving through the sharp junction curves of a real net: SUMO's own ramp example (eclipse-sumo
wheel, ``tools/game/ramp``), whose on-ramp turns by 33, 44 and 43 degrees at junctions with
internal lanes of 4-9 m between straight edges, at the example's own 0.2 s step. The car taken
over with default settings stays on SUMO's lanes all the way (SUMO's map of it: lane and lateral
offset every step), and the run's log holds the lanes of the whole route (real libsumo)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

from hgtp_sumo.runner.run_folder import load_episode
from ramp_takeover import ONRAMP_ROUTE

ENTRY = " ".join(ONRAMP_ROUTE)


def _ramp_cfg(folder: Path) -> Path:
    """The ramp net with one car on the on-ramp route and nothing else."""
    import sumo

    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(Path(sumo.SUMO_HOME) / "tools" / "game" / "ramp" / "ramp.net.xml", folder / "ramp.net.xml")
    (folder / "solo.rou.xml").write_text(
        '<routes>\n    <vType id="car" length="5.0" minGap="2.5" sigma="0" speedDev="0"/>\n'
        f'    <route id="onramp" edges="{ENTRY}"/>\n'
        '    <vehicle id="ego" type="car" route="onramp" depart="0" departSpeed="max"/>\n</routes>\n', encoding="utf-8")
    cfg = folder / "solo.sumocfg"
    cfg.write_text('<configuration>\n    <input><net-file value="ramp.net.xml"/><route-files value="solo.rou.xml"/></input>\n'
                   '    <time><begin value="0"/><end value="80"/><step-length value="0.2"/></time>\n</configuration>\n',
                   encoding="utf-8")
    return cfg


def test_an_entry_through_sharp_junction_curves_never_leaves_sumos_lanes(tmp_path):
    cfg = _ramp_cfg(tmp_path / "ramp")
    out = tmp_path / "out"
    # in its own process: a run that ends with the simulation leaves libsumo unfit for another
    proc = subprocess.run([sys.executable, "-m", "hgtp_sumo", "attach", str(cfg), "--ego", "ego", "--out", str(out),
                           "--set", "outputs.plot=false"], capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr
    folder = Path(next(ln.split(": ", 1)[1] for ln in proc.stdout.splitlines() if ln.startswith("folder: ")))
    trip = json.loads((folder / "metrics.json").read_text())["trip"]
    assert trip["success"] and trip["reason"] == "" and trip["reached_handback"], trip
    # every step, SUMO maps the car onto a lane of its route with its footprint inside the edge
    assert trip["sumo_offroad_steps"] == 0, trip
    # the log's lanes are the route's at every s: one ramp lane, three lanes after the on-ramp joins
    grid = load_episode(folder / "episode.npz").lane_grid
    assert grid is not None and grid.n_nodes > 500
    assert grid.count.min() == 1 and grid.count.max() == 3
