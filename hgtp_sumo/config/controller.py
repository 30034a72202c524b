"""The controller's settings when it drives one vehicle of someone else's simulation
(:class:`hgtp_sumo.Controller`, ``hgtp-sumo attach``): a YAML file of its own, or ``--set``.

```yaml
driver: {type: hierarchical_3d}      # any planner driver of a scenario (same keys, presets resolved)
safety: {enabled: true}              # the safety envelope (on by default; config/safety.py)
plan_within_envelope: true           # the planner keeps the envelope's gap and refused lanes itself
observe_radius_m: 150.0              # cars within this distance of the ego are observed
end_margin_m: 20.0                   # hand the ego back this far before its route's end
outputs: {plot: true, tripinfo: false, statistics: false, ssm: false}   # attach only
```

The ego's dimensions come from its SUMO vType, its road from its SUMO route (the route-following
frame of :mod:`hgtp_sumo.road`), the step length from SUMO (it must be 0.1 s). Pure schema.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import Field, ValidationError, field_validator

from .base import ConfigError, Strict, apply_overrides, read_yaml, stable_hash, validation_error
from .drivers import DRIVER_TAGS, PLANNER_TAGS, DriverConfig
from .outputs import OutputsConfig
from .safety import SafetyConfig
from .strategic import SOLVER_VERSION
from .tactical import PLANNER_VERSION

#: Driver types that can drive the ego of a user's simulation: the planners (human models need an
#: ego to react to; ``constant``/``scripted`` are defined by a scenario's start state).
EGO_DRIVERS: frozenset[str] = PLANNER_TAGS


class ControllerConfig(Strict):
    """See the module docstring."""

    driver: DriverConfig = Field(default_factory=lambda: _default_driver())
    safety: SafetyConfig = SafetyConfig()
    #: The planner is told the envelope's bounds before it plans -- the speed its longitudinal rule
    #: allows this step, the side of a lane change it refused (``policies/shield.py``) -- so that
    #: it keeps the envelope's following distance and stops retrying refused lane changes itself.
    #: False: it plans as in a scenario run (an exported scenario's settings, whose attach must
    #: give the scenario run's trajectory).
    plan_within_envelope: bool = True
    observe_radius_m: float = Field(default=150.0, gt=0.0, le=2000.0)
    end_margin_m: float = Field(default=20.0, ge=0.0)
    #: Seed of the driver's own sampling (None: SUMO's ``--seed``).
    seed: int | None = Field(default=None, ge=0, le=2**31 - 1)
    outputs: OutputsConfig = OutputsConfig()

    @field_validator("driver")
    @classmethod
    def _ego_driver(cls, v):
        if v.type not in EGO_DRIVERS:
            raise ValueError(f"'{v.type}' cannot drive the ego; expected one of {', '.join(sorted(EGO_DRIVERS))}")
        return v

    def config_hash(self) -> str:
        """Hash of the resolved settings and the planner/solver code versions."""
        payload = self.model_dump(mode="json")
        payload["code_version"] = {"planner": PLANNER_VERSION, "strategic_solver": SOLVER_VERSION}
        return stable_hash(payload)


def _default_driver():
    from pydantic import TypeAdapter

    return TypeAdapter(DriverConfig).validate_python({"type": "hierarchical_3d"})


def parse_controller(data: dict[str, Any], source: str | Path | None) -> ControllerConfig:
    """Validate plain data as controller settings; :class:`ConfigError` naming source and key."""
    try:
        return ControllerConfig.model_validate(data)
    except ValidationError as exc:
        raise validation_error(source, exc, {"driver": DRIVER_TAGS}) from None


def load_controller(path: str | Path | None = None, overrides: list[str] | tuple[str, ...] = (),
                    driver: str | None = None) -> ControllerConfig:
    """Controller settings from the YAML at ``path`` (None: the defaults), ``driver`` (a driver
    type, e.g. ``--driver tactical``) and ``--set`` ``overrides``."""
    data: dict[str, Any] = read_yaml(path) if path is not None else {}
    if driver is not None:
        cur = data.get("driver") if isinstance(data.get("driver"), dict) else {}
        data = {**data, "driver": {**cur, "type": driver} if cur.get("type") in (None, driver) else {"type": driver}}
    if overrides:
        data.setdefault("driver", {"type": "hierarchical_3d"})
        try:
            data = apply_overrides(data, list(overrides))
        except ConfigError as exc:
            raise ConfigError(f"{path or 'controller'} (--set)", exc.key, exc.message) from None
    return parse_controller(data, path or "controller settings")
