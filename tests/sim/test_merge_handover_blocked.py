"""An ego standing at the end of an acceleration lane beside an empty through lane (real libsumo,
the repository's on-ramp net): the target lane is not dense and no lane change was refused, yet
``MergeHandover(when_blocked=True)`` hands it to SUMO's own driver because it stands in a lane
that does not continue along its route; SUMO's driver changes lanes and the ego is taken back in
the lane that continues. Without ``when_blocked`` it would stand there for good."""

from __future__ import annotations

from pathlib import Path

import libsumo
import pytest

from hgtp_sumo.sim.cooperation import MergeHandover
from hgtp_sumo.types import Command, ShieldInfo

NET = Path(__file__).resolve().parents[2] / "sumo_nets" / "onramp.net.xml"


def _standing_at_the_lane_end() -> None:
    """SUMO with the ego alone, driven by SUMO with no lane changes to the end of the
    acceleration lane ``merge_0``, where it stops."""
    libsumo.start(["sumo", "-n", str(NET), "--no-step-log", "true", "--no-warnings", "true"])
    libsumo.route.add("r", ["ramp", "merge", "out"])
    libsumo.vehicle.add("ego", "r", departSpeed="10")
    libsumo.simulationStep()
    libsumo.vehicle.setLaneChangeMode("ego", 0)
    for _ in range(600):
        libsumo.simulationStep()
        if libsumo.vehicle.getLaneID("ego") == "merge_0" and libsumo.vehicle.getSpeed("ego") < 0.01:
            return
    raise AssertionError("the ego never stopped at the end of 'merge_0'")


@pytest.mark.parametrize("when_blocked", [True, False])
def test_a_standing_ego_in_a_lane_that_ends_is_handed_to_sumos_driver(when_blocked):
    _standing_at_the_lane_end()
    try:
        handover = MergeHandover(libsumo.vehicle, libsumo.lane, "ego", sumo_limits=None, when_blocked=when_blocked)
        if not when_blocked:  # SUMO's driver may not change lanes: it would stand for good
            libsumo.vehicle.setLaneChangeMode("ego", 0)
        for _ in range(100):
            handover.sumo_drives(libsumo.simulation.getTime(), None)
            if handover.changes and not handover.active:
                break
            libsumo.simulationStep()
        lane = libsumo.vehicle.getLaneID("ego")
    finally:
        libsumo.close()
    if not when_blocked:
        assert handover.changes == [] and lane == "merge_0"
        return
    assert [c.to_sumo for c in handover.changes] == [True, False], handover.changes
    assert "stands in it" in handover.changes[0].reason and "merge_0" in handover.changes[0].reason
    assert "continues along the route" in handover.changes[1].reason
    assert lane == "merge_1"


def _emergency(other: str) -> Command:
    """An envelope command braking at the emergency stage for ``other``."""
    return Command(0.0, 0.0, 0.0, 0.0, shield=ShieldInfo("brake_emergency", f"no safe acceleration behind '{other}'", other))


def test_an_emergency_brake_for_a_car_beside_the_ego_leaves_the_merge_to_sumos_driver():
    # SUMO's driver holds the ego in its lane until its lane changer takes a gap: an emergency
    # brake the envelope gives for a car in the lane beside it (the planner's unsent lane change,
    # RSS's lateral rule) neither ends the handover nor stops it starting; one for a car on the
    # ego's own lane does both
    _standing_at_the_lane_end()
    try:
        pos = libsumo.vehicle.getLanePosition("ego")
        libsumo.route.add("m", ["merge", "out"])
        libsumo.vehicle.add("beside", "m", departLane="1", departPos=str(pos - 3.0), departSpeed="20")
        libsumo.vehicle.add("behind", "m", departLane="0", departPos=str(pos - 60.0), departSpeed="0")
        libsumo.simulationStep()
        assert libsumo.vehicle.getLaneID("beside") == "merge_1" and libsumo.vehicle.getLaneID("behind") == "merge_0"
        t = libsumo.simulation.getTime()
        handover = MergeHandover(libsumo.vehicle, libsumo.lane, "ego", sumo_limits=None, when_blocked=True)
        assert handover.sumo_drives(t, _emergency("beside"))  # handed over (it stands in merge_0)
        assert handover.sumo_drives(t, _emergency("beside"))  # and kept
        assert not handover.sumo_drives(t, _emergency("behind"))
        assert [c.to_sumo for c in handover.changes] == [True, False], handover.changes
        assert "'behind'" in handover.changes[1].reason
        assert not handover.sumo_drives(t, _emergency("behind"))  # no handover during it
        assert len(handover.changes) == 2
    finally:
        libsumo.close()
