"""A taken-over vehicle whose lane does not continue along its route, on SUMO's own example nets
(the eclipse-sumo wheel's ``tools/game``, real libsumo): the Controller hands the merge to SUMO's
own driver (hgtp_sumo/sim/cooperation.py) where the target lane is dense or the safety envelope
refuses the lane change, takes the ego back once it is in a lane that continues, and the ego
drives its whole trip -- it never waits at its lane's end while the target lane moves. (Driving
at the vehicle's desired speed, the planner may find the gap itself and merge with no handover.)"""

from __future__ import annotations

import math

import libsumo
import pytest

from hgtp_sumo import Controller
from hgtp_sumo.bench.realworld import CORPUS, copy_config

NETS = {net.name: net for net in CORPUS}

#: (net, ego, lane it must leave): a through vehicle inserted in the lane that leads to the
#: off-ramp (0.2 s steps), and a vehicle entering the Bremen motorway by an acceleration lane
#: (0.5 s steps)
CASES = [("ramp", "highway1.30", "gneE2_0"), ("A10KW", "veh25", "4054057_0")]


def _drive(cfg, ego: str):
    ctl = Controller.from_config({"outputs": {"plot": False}}, ego_id=ego)
    libsumo.start(["sumo", "-c", str(cfg), "--no-step-log", "true", "--no-warnings", "true"])
    hits, lanes = [], set()
    try:
        end_s = float(libsumo.simulation.getOption("end"))
        while libsumo.simulation.getMinExpectedNumber() > 0 and libsumo.simulation.getTime() < end_s:
            out = ctl.step(libsumo)
            if out.done:
                break
            if out.active:
                lanes.add(libsumo.vehicle.getLaneID(ego))
            libsumo.simulationStep()
            hits += [c for c in libsumo.simulation.getCollisions() if ego in (c.collider, c.victim)]
    finally:
        libsumo.close()
    return ctl, out, hits, lanes


@pytest.mark.parametrize("net_name, ego, own_lane", CASES)
def test_a_vehicle_whose_lane_leaves_its_route_merges_and_drives_its_trip(tmp_path, net_name, ego, own_lane):
    cfg = copy_config(NETS[net_name], tmp_path / net_name)
    ctl, out, hits, lanes = _drive(cfg, ego)
    assert out.done and not out.failed, out.reason
    assert ctl.reached_handback, out.reason  # its route's end, not the simulation's
    assert math.isnan(ctl.stalled_at_s)
    assert not hits
    assert own_lane in lanes
    assert lanes - {own_lane}  # it left the lane that leaves its route
    changes = ctl.merge_handover.changes
    assert not ctl.merge_handover.active
    if not changes:  # the planner merged by itself, at the vehicle's desired speed
        return
    # SUMO's driver took the merge out of the lane that leaves the route; the planner took the ego
    # back in a lane that continues (its lateral offset there held), or at once for an emergency
    # brake the envelope sent (SUMO's driver may then have taken the merge again), and drove the rest
    assert changes[0].to_sumo and own_lane in changes[0].reason, changes
    assert [c.to_sumo for c in changes] == [k % 2 == 0 for k in range(len(changes))], changes
    assert all("continues along the route" in c.reason or "an emergency" in c.reason for c in changes[1::2]), changes
    assert ctl.merge_handover.steps > 0  # steps SUMO's driver moved the ego
