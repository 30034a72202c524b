"""What SUMO may raise through either backend, in one tuple every ``sim`` module catches."""

from __future__ import annotations

import libsumo
import traci.exceptions

#: Everything libsumo or traci may raise; libsumo's classes do not derive from traci's.
SUMO_ERRORS: tuple[type[BaseException], ...] = (
    libsumo.TraCIException,
    libsumo.FatalTraCIError,
    traci.exceptions.TraCIException,
    traci.exceptions.FatalTraCIError,
)
