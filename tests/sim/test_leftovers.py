"""libsumo keeps the vehicles moved after a simulation's last step across ``close`` (and
``simulation.load``) and applies those moves, to the deleted vehicles, at the next simulation's
first step (sim/leftovers.py); the package's Backend clears them when it closes, so a second
simulation of the process keeps every one of its vehicles."""

from __future__ import annotations

from pathlib import Path

import libsumo
import pytest

from hgtp_sumo.sim.backend import Backend
from hgtp_sumo.sim.leftovers import SimulationRunningError, clear_remote_control


def _options(net: Path) -> list[str]:
    return ["-n", str(net), "--step-length", "0.1", "--no-step-log", "true", "--no-warnings", "true"]


def _move_after_the_last_step(api) -> None:
    """'ego' inserted and stepped once, then moved: the move waits for a step that never comes."""
    api.route.add("r", ["highway"])
    api.vehicle.add("ego", "r", depart="now", departPos="10", departSpeed="20")
    api.simulationStep()
    x, y = api.vehicle.getPosition("ego")
    api.vehicle.moveToXY("ego", "", -1, x + 2.0, y, 90.0, 2)


def test_libsumo_keeps_a_move_sent_after_the_last_step_across_close_and_load(net_path):
    libsumo.start(["sumo", *_options(net_path)])
    _move_after_the_last_step(libsumo)
    libsumo.close()
    assert clear_remote_control() == ("ego",)
    assert clear_remote_control() == ()
    # simulation.load closes the simulation the same way: the move is still there after it
    libsumo.start(["sumo", *_options(net_path)])
    _move_after_the_last_step(libsumo)
    libsumo.simulation.load(_options(net_path))
    libsumo.close()
    assert clear_remote_control() == ("ego",)


def test_backend_close_leaves_no_move_behind(net_path):
    sumo = Backend()
    sumo.start(_options(net_path), 0.1)
    try:
        _move_after_the_last_step(sumo.api)
        with pytest.raises(SimulationRunningError):
            clear_remote_control()  # a running simulation's moves are its own
    finally:
        sumo.close()
    assert clear_remote_control() == ()


def _two_simulations(net: str, hold_freed_memory: bool) -> dict:
    """Simulation A closes with a move on 'ego' pending; simulation B loads its own 'ego'
    (departing at 5 s) and 20 other cars and runs 10 s. ``hold_freed_memory``: between the two,
    take free blocks of an MSVehicle's size (928 bytes in SUMO 1.28) from the heap, so that A's
    freed vehicle is not reused by B (a pointer to it then reads zeroed memory: a crash)."""
    a = Backend()
    a.start(_options(Path(net)), 0.1)
    _move_after_the_last_step(a.api)
    a.close()
    held = [bytearray(927) for _ in range(64)] if hold_freed_memory else []
    b = Backend()
    b.start(_options(Path(net)), 0.1)
    api = b.api
    try:
        api.route.add("r", ["highway"])
        for i in range(20):
            api.vehicle.add(f"bg.{i}", "r", depart=repr(0.4 * i), departLane="free", departSpeed="max")
        api.vehicle.add("ego", "r", depart="5", departPos="10", departSpeed="20")
        departed, arrived = set(), set()
        for _ in range(100):
            api.simulationStep()
            departed.update(api.simulation.getDepartedIDList())
            arrived.update(api.simulation.getArrivedIDList())
        running = set(api.vehicle.getIDList())
    finally:
        b.close()
    del held
    return {"departed": len(departed), "vanished": sorted(departed - arrived - running)}


@pytest.mark.parametrize("hold_freed_memory", [False, True], ids=["plain", "freed-memory-held"])
def test_a_second_simulation_keeps_all_its_vehicles(net_path, in_child, hold_freed_memory):
    # In a child: with the leftover move, this segfaults (freed memory held) or takes a car off
    # the road (its memory reused by SUMO for 'bg.0').
    out = in_child(_two_simulations, str(net_path), hold_freed_memory)
    assert out.ok, out.fault.reason
    assert out.value == {"departed": 21, "vanished": []}
