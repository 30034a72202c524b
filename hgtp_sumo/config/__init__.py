"""Configuration: strict, typed, frozen schemas; YAML in, resolved YAML out; a stable hash.

One module per section (``scenario``, ``drivers``, ``strategic``, ``tactical``, ``sweep``) over the
shared strict primitives of ``base``. This package is a leaf: it imports nothing from the layers
above it.
"""

from .base import ConfigError, Strict, apply_overrides, read_yaml, stable_hash
from .scenario import Scenario, ScenarioConfig, VehicleConfig, load_scenario, parse_scenario

__all__ = [
    "ConfigError",
    "Scenario",
    "ScenarioConfig",
    "Strict",
    "VehicleConfig",
    "apply_overrides",
    "load_scenario",
    "parse_scenario",
    "read_yaml",
    "stable_hash",
]
