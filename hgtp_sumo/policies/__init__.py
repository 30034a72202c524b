"""Drivers: one :class:`DriverPolicy` protocol for every driver, built from config by the registry.

``build(vehicle_cfg, scenario)`` / ``build_all(scenario)`` construct policies by driver type
(``registry.FACTORIES``); the layer sits above ``safety`` and below ``sim`` (:mod:`hgtp_sumo.layers`).
"""

from .base import DriverPolicy
from .registry import FACTORIES, build, build_all

__all__ = ["DriverPolicy", "FACTORIES", "build", "build_all"]
