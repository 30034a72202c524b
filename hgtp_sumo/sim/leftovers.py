"""What a closed libsumo simulation leaves behind in the process, and clearing it.

libsumo (SUMO 1.28) records every vehicle a client moves with ``moveToXY`` in a process-wide map
(``libsumo::Helper::myRemoteControlledVehicles``, vehicle id -> ``MSVehicle*``) and applies the
moves at the next ``simulationStep`` (``MSNet::postMoveStep`` -> ``Helper::postProcessRemoteControl``),
which then empties the map. ``simulation.close`` -- and ``simulation.load``, which closes first --
deletes the vehicles but not the map. A simulation closed with a ``moveToXY`` sent after its last
step (an episode that ends after the command for the next step went out, a fault between command
and step) therefore hands the *next* simulation of the process a pointer to a deleted vehicle:
its first step looks the id up in the new simulation and, when a vehicle of that id is loaded
there (a user's route file names its ego 'ego' again), runs the move on the freed memory. Seen
as a segmentation fault in ``simulationStep`` (valgrind: an invalid read in
``MSVehicle::Influencer::postProcessRemoteControl`` of a block freed by
``MSVehicleControl::clearState`` in ``Simulation::close``), or, when SUMO has reused that memory
for another vehicle, as that vehicle silently taken off the road. A step in which no id of the
map is known only warns ("Vehicle 'ego' was removed though being controlled by TraCI") and
empties the map.

:func:`clear_remote_control` is that step: a simulation of a one-lane, vehicle-less net started
and stepped once, then closed (~15 ms). :meth:`hgtp_sumo.sim.backend.Backend.close` runs it after
every libsumo close, so no simulation of this package leaves the map filled.
"""

from __future__ import annotations

import re
import tempfile
from pathlib import Path

#: One 10 m lane; nothing drives on it. Valid for SUMO 1.x (an empty or truncated net file would
#: crash the process).
_NET_XML = """<?xml version="1.0" encoding="UTF-8"?>
<net version="1.20" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">
    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,10.00,0.00" origBoundary="0.00,0.00,10.00,0.00" projParameter="!"/>
    <edge id="e" from="a" to="b" priority="-1">
        <lane id="e_0" index="0" speed="10.00" length="10.00" shape="0.00,-1.60 10.00,-1.60"/>
    </edge>
    <junction id="a" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,0.00 0.00,-3.20"/>
    <junction id="b" type="dead_end" x="10.00" y="0.00" incLanes="e_0" intLanes="" shape="10.00,-3.20 10.00,0.00"/>
</net>
"""
_STALE = re.compile(r"(?:Vehicle|Person) '(.*)' was removed though being controlled by TraCI")


class SimulationRunningError(RuntimeError):
    """A libsumo simulation is running: its pending moves are its own, not leftovers."""


def clear_remote_control() -> tuple[str, ...]:
    """Empty libsumo's map of moved vehicles (module docstring); returns the ids it held (a
    vehicle or person a closed simulation moved after its last step), ``()`` when it was empty.

    Raises :class:`SimulationRunningError` while a libsumo simulation runs (close it first), and
    what libsumo raises should the tiny simulation not start."""
    import libsumo

    if libsumo.isLoaded():
        raise SimulationRunningError("a libsumo simulation is running: close it before clearing what it leaves behind")
    with tempfile.TemporaryDirectory(prefix="hgtp_sumo_clear_") as tmp:
        net, log = Path(tmp) / "clear.net.xml", Path(tmp) / "clear.log"
        net.write_text(_NET_XML, encoding="utf-8")
        libsumo.start(["sumo", "-n", str(net), "--no-step-log", "true", "--duration-log.disable", "true",
                       "--no-warnings", "true", "--error-log", str(log)])
        try:
            libsumo.simulationStep()
        finally:
            libsumo.close()
        text = log.read_text(encoding="utf-8", errors="replace") if log.is_file() else ""
    return tuple(m.group(1) for m in _STALE.finditer(text))
