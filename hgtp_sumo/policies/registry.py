"""Build a driver policy from a vehicle's config: one registry entry per driver ``type``.

Each entry maps a driver ``type`` (the tag of :data:`hgtp_sumo.config.drivers.DriverConfig`) to
``"module:attribute.path"`` of a factory ``(vehicle_cfg, scenario) -> DriverPolicy``. The import
happens only when that type is built, so registering a planner does not make ``policies`` import
numba kernels. Adding a driver = its config model in ``config/drivers.py`` + one line here.
"""

from __future__ import annotations

import importlib
from typing import Callable, Mapping

from ..config.scenario import Scenario, VehicleConfig
from .base import DriverPolicy
from .faults import with_faults

PolicyFactory = Callable[[VehicleConfig, Scenario], DriverPolicy]

#: driver type -> "module:attribute.path" of its factory.
FACTORIES: Mapping[str, str] = {
    "constant": "hgtp_sumo.policies.simple:ConstantPolicy.from_config",
    "sumo": "hgtp_sumo.policies.simple:SumoDrivenPolicy.from_config",
    "scripted": "hgtp_sumo.policies.scripted:ScriptedPolicy.from_config",
    # issue 4: AV planners and model-driven humans
    "tactical": "hgtp_sumo.policies.planners:PlannerPolicy.from_config",
    "tactical_long": "hgtp_sumo.policies.planners:PlannerPolicy.from_config",
    "hierarchical_3d": "hgtp_sumo.policies.planners:PlannerPolicy.from_config",
    "hierarchical_4d": "hgtp_sumo.policies.planners:PlannerPolicy.from_config",
    # issue 12: the adaptive planner (belief over human-model hypotheses)
    "hierarchical_adaptive": "hgtp_sumo.policies.adaptive:AdaptivePlannerPolicy.from_config",
    "optimizer": "hgtp_sumo.policies.humans:OptimizerHuman.from_config",
    "follower": "hgtp_sumo.policies.humans:FollowerHuman.from_config",
    "boltzmann": "hgtp_sumo.policies.humans:BoltzmannHuman.from_config",
}


def factory(driver_type: str) -> PolicyFactory:
    """The factory registered for ``driver_type``; ``ValueError`` naming the known types if none."""
    try:
        spec = FACTORIES[driver_type]
    except KeyError:
        raise ValueError(f"no policy registered for driver type '{driver_type}' (known: {', '.join(sorted(FACTORIES))})") from None
    module_name, _, attr_path = spec.partition(":")
    obj: object = importlib.import_module(module_name)
    for part in attr_path.split("."):
        obj = getattr(obj, part)
    return obj  # type: ignore[return-value]


def build(vehicle_cfg: VehicleConfig, scenario: Scenario) -> DriverPolicy:
    """Policy driving ``vehicle_cfg`` in ``scenario`` (not yet reset); the ego's is wrapped by the
    safety envelope (:mod:`hgtp_sumo.safety`) unless ``safety.enabled`` is false."""
    policy = factory(vehicle_cfg.driver.type)(vehicle_cfg, scenario)
    if not isinstance(policy, DriverPolicy) or policy.vehicle_id != vehicle_cfg.id:
        raise TypeError(f"factory for driver type '{vehicle_cfg.driver.type}' did not build a DriverPolicy for '{vehicle_cfg.id}'")
    policy = with_faults(policy, scenario)
    if vehicle_cfg.id == scenario.config.ego.id:
        # The safety envelope sits between the ego's driver (faults included) and SUMO.
        from .shield import with_safety

        policy = with_safety(policy, scenario.config.safety, vehicle_cfg.length_m, vehicle_cfg.width_m)
    return policy


def build_all(scenario: Scenario) -> dict[str, DriverPolicy]:
    """One policy per vehicle of ``scenario``, keyed by id, ego first."""
    return {v.id: build(v, scenario) for v in scenario.config.vehicles}
