"""Build a driver policy from a vehicle's config: one registry entry per driver ``type``.

Each entry maps a driver ``type`` (the tag of :data:`hgtp_sumo.config.drivers.DriverConfig`) to
the factory ``(vehicle_cfg, scenario) -> DriverPolicy`` of its policy class. Importing the
registry imports every policy module (and the numba kernels they use, compiled only on first
call). Adding a driver = its config model in ``config/drivers.py`` + one line here.
"""

from __future__ import annotations

from typing import Callable, Mapping

from ..config.scenario import Scenario, VehicleConfig
from .adaptive import AdaptivePlannerPolicy
from .base import DriverPolicy
from .faults import with_faults
from .humans import BoltzmannHuman, FollowerHuman, OptimizerHuman
from .planners import PlannerPolicy
from .scripted import ScriptedPolicy
from .shield import with_safety
from .simple import ConstantPolicy, SumoDrivenPolicy

PolicyFactory = Callable[[VehicleConfig, Scenario], DriverPolicy]

#: driver type -> the factory of its policy.
FACTORIES: Mapping[str, PolicyFactory] = {
    "constant": ConstantPolicy.from_config,
    "sumo": SumoDrivenPolicy.from_config,
    "scripted": ScriptedPolicy.from_config,
    "tactical": PlannerPolicy.from_config,
    "tactical_long": PlannerPolicy.from_config,
    "hierarchical_3d": PlannerPolicy.from_config,
    "hierarchical_4d": PlannerPolicy.from_config,
    "hierarchical_adaptive": AdaptivePlannerPolicy.from_config,
    "optimizer": OptimizerHuman.from_config,
    "follower": FollowerHuman.from_config,
    "boltzmann": BoltzmannHuman.from_config,
}


def factory(driver_type: str) -> PolicyFactory:
    """The factory registered for ``driver_type``; ``ValueError`` naming the known types if none."""
    try:
        return FACTORIES[driver_type]
    except KeyError:
        raise ValueError(f"no policy registered for driver type '{driver_type}' (known: {', '.join(sorted(FACTORIES))})") from None


def build(vehicle_cfg: VehicleConfig, scenario: Scenario) -> DriverPolicy:
    """Policy driving ``vehicle_cfg`` in ``scenario`` (not yet reset); the ego's is wrapped by the
    safety envelope (:mod:`hgtp_sumo.safety`) unless ``safety.enabled`` is false."""
    policy = factory(vehicle_cfg.driver.type)(vehicle_cfg, scenario)
    if not isinstance(policy, DriverPolicy) or policy.vehicle_id != vehicle_cfg.id:
        raise TypeError(f"factory for driver type '{vehicle_cfg.driver.type}' did not build a DriverPolicy for '{vehicle_cfg.id}'")
    policy = with_faults(policy, scenario)
    if vehicle_cfg.id == scenario.config.ego.id:
        # The safety envelope sits between the ego's driver (faults included) and SUMO.
        policy = with_safety(policy, scenario.config.safety, vehicle_cfg.length_m, vehicle_cfg.width_m)
    return policy


def build_all(scenario: Scenario) -> dict[str, DriverPolicy]:
    """One policy per vehicle of ``scenario``, keyed by id, ego first."""
    return {v.id: build(v, scenario) for v in scenario.config.vehicles}
