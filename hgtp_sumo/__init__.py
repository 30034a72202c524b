"""hgtp_sumo: hierarchical game-theoretic planning (Fisac et al., ICRA 2019) in SUMO.

Layers (DESIGN.md): ``cli`` -> ``batch`` -> ``sim`` -> ``policies`` -> ``tactical`` -> ``strategic``,
all over the leaf modules ``config``, ``types``, ``road``, ``geometry`` and ``dynamics``.
Importing the package has no side effects and does not import libsumo.

Public API: :class:`Controller` (:mod:`hgtp_sumo.takeover.controller`), the planner inside your own
libsumo/TraCI loop; imported on first use.
"""

from __future__ import annotations

from typing import Any

__version__ = "0.1.0"
__all__ = ["Controller", "ControlStep", "ControllerError", "__version__"]


def __getattr__(name: str) -> Any:
    if name in ("Controller", "ControlStep", "ControllerError"):
        from .takeover import controller

        return getattr(controller, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
