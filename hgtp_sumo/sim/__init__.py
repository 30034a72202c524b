"""SUMO co-simulation: the only package that imports ``libsumo``/``traci`` (:mod:`hgtp_sumo.layers`).

- :mod:`.frames`: SUMO frame (front bumper, navigational degrees) <-> road frame (no SUMO)
- :mod:`.commands`: validation of commands before they are sent (no SUMO)
- :mod:`.vtypes`: the generated vType/route file (no SUMO)
- :mod:`.session`: :class:`SumoSession`, the context manager around one libsumo simulation
- :mod:`.loop`: :func:`run_episode`

``SumoSession`` and ``run_episode`` are imported lazily so that ``import hgtp_sumo.sim.frames``
does not load libsumo.
"""

from __future__ import annotations

from typing import Any

__all__ = ["SumoSession", "SimError", "SessionActiveError", "StepReport", "run_episode"]


def __getattr__(name: str) -> Any:
    if name in ("SumoSession", "SimError", "SessionActiveError", "StepReport"):
        from . import session

        return getattr(session, name)
    if name == "run_episode":
        from .loop import run_episode

        return run_episode
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
