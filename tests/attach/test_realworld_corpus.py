"""Takeovers with default settings on the OSM-like nets with their own demand (3.2 m lanes, lane
indices that shift, an exit, an entry, a lane dropped on the left, a bus lane) and on SUMO's own
ramp example: each vehicle drives to its route's end with no collision, no stall, never off SUMO's
road, and its trip takes at most
1.10 times SUMO's own driver's for the same vehicle (real libsumo, both runs)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from hgtp_sumo.bench.realworld import CORPUS, copy_config
from hgtp_sumo.config.controller import load_controller
from hgtp_sumo.takeover.sample import run_takeovers

NETS = {net.name: net for net in CORPUS}

#: (net, ego): the through vehicles of both nets; on the first a vehicle leaving by the exit (whose
#: ramp crosses the entry ramp at grade) and one joining from the entry (whose acceleration lane
#: ends); on the second one joining from the on-ramp; on SUMO's own ramp example (the wheel's
#: ``tools/game``, 0.2 s steps) a through vehicle that departs in the lane leading to the off-ramp
#: and must get over into the motorway's traffic (its on-ramp vehicle at the junction corner where
#: the acceleration lane begins: ``test_corner_steering.py``).
CASES = [("osm_exit_entry", "through.5"), ("osm_exit_entry", "exit.2"), ("osm_exit_entry", "entry.2"),
         ("osm_lane_drop", "through.5"), ("osm_lane_drop", "entry.2"), ("ramp", "highway1.30")]
#: Trips on a free motorway (no car holds the vehicle below its desired speed): the takeover drives
#: at the vehicle's desired speed, as SUMO's driver does, so its trip takes no longer than his.
FREE = {("osm_exit_entry", "through.5"), ("osm_exit_entry", "exit.2")}


@pytest.mark.parametrize("net_name, ego", CASES)
def test_a_default_takeover_drives_the_trip_as_fast_as_sumos_driver(tmp_path, net_name, ego):
    net = NETS[net_name]
    cfg = copy_config(net, tmp_path / net.name)
    rows, summary, _ = run_takeovers(cfg, load_controller(None, ["outputs.plot=false"]), [ego], tmp_path / "runs",
                                     compare=True, timeout_s=600.0)
    row = rows[0]
    assert row["trip"] == "ok", row  # reached its handback point with no collision, not stalled
    assert summary["collisions"] == 0 and summary["stalls"] == 0
    assert row["offroad_steps"] == 0, row
    assert row["sumo_trip_time_s"] and row["trip_time_s"], row
    assert row["trip_time_s"] <= 1.10 * row["sumo_trip_time_s"], row
    if (net_name, ego) in FREE:
        assert row["trip_time_s"] <= row["sumo_trip_time_s"], row
    # the run folder records the settings that drove: the tables fitted to the 3.2 m lanes
    resolved = yaml.safe_load((Path(row["run"]) / "config.resolved.yaml").read_text())
    assert resolved["fitted_to_road"] is True
    centres = resolved["controller"]["driver"]["strategic"]["lane_centres_m"]
    assert centres[1] - centres[0] == pytest.approx(3.2)
