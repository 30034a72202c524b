"""Driver configurations: one model per driver ``type``, joined in a discriminated union.

A driver's ``type`` picks the policy that ``policies.build`` constructs; the other keys are that
policy's parameters (SI units, suffixed). Adding a driver = one model here + one registry entry in
``policies/registry.py``.
"""

from __future__ import annotations

from typing import Annotated, Any, ClassVar, Literal, Union, get_args

from pydantic import Field, field_validator, model_validator

from .base import ConfigError, PresetConfig, Seq, Strict
from .strategic import StrategicConfig
from .tactical import TacticalConfig


class ConstantDriver(Strict):
    """Keeps its lane and its initial speed, driven externally (the simplest baseline ego)."""

    type: Literal["constant"]


class ProfilePoint(Strict):
    """From ``t_s`` on, drive at ``speed_mps`` in ``lane`` (None: keep the current target lane)."""

    t_s: float = Field(ge=0.0)
    speed_mps: float = Field(ge=0.0, le=70.0)
    lane: int | None = Field(default=None, ge=0)


class ScriptedDriver(Strict):
    """Externally driven scripted vehicle.

    Constant speed and lane (``speed_mps``/``lane``; None keeps the initial values), or a
    time-indexed ``profile``. Speed changes are tracked with at most ``max_accel_mps2``; lane
    changes follow a smooth quintic lateral profile lasting ``lane_change_duration_s``.
    """

    type: Literal["scripted"]
    speed_mps: float | None = Field(default=None, ge=0.0, le=70.0)
    lane: int | None = Field(default=None, ge=0)
    profile: Seq[ProfilePoint] = ()
    max_accel_mps2: float = Field(default=2.5, gt=0.0, le=10.0)
    lane_change_duration_s: float = Field(default=2.0, ge=0.5, le=10.0)

    @model_validator(mode="after")
    def _profile_sorted(self) -> "ScriptedDriver":
        times = [p.t_s for p in self.profile]
        if any(b <= a for a, b in zip(times, times[1:])):
            raise ValueError("profile times t_s must be strictly increasing")
        return self


class SumoDriver(Strict):
    """SUMO's own driver model: a car-following model with LC2013 lane changing.

    Parameters map one-to-one onto vType attributes; ``sigma`` defaults to 0 (deterministic).
    """

    type: Literal["sumo"]
    car_following_model: Literal["Krauss", "IDM", "EIDM"] = "IDM"
    accel_mps2: float = Field(default=2.6, gt=0.0, le=10.0)
    decel_mps2: float = Field(default=4.5, gt=0.0, le=15.0)
    emergency_decel_mps2: float = Field(default=9.0, gt=0.0, le=20.0)
    tau_s: float = Field(default=1.0, gt=0.0, le=5.0)
    min_gap_m: float = Field(default=2.5, ge=0.0, le=20.0)
    max_speed_mps: float = Field(default=40.0, gt=0.0, le=70.0)
    desired_speed_mps: float | None = Field(default=None, gt=0.0, le=70.0)
    sigma: float = Field(default=0.0, ge=0.0, le=1.0)
    lc_strategic: float = Field(default=1.0, ge=-1.0)
    lc_cooperative: float = Field(default=1.0, ge=-1.0, le=1.0)
    lc_speed_gain: float = Field(default=1.0, ge=0.0)
    lc_keep_right: float = Field(default=1.0, ge=0.0)
    lane_changing: bool = True


# --- planning egos and model-driven humans (tactical/, policies/planners.py, policies/humans.py) ---


def _from_preset_mapping(model: type[PresetConfig], value: Any) -> Any:
    """``{preset: NAME, key: value}`` -> the preset's data with those keys merged in (validated
    afterwards as the section's model, so errors keep their full key path); else unchanged."""
    if not (isinstance(value, dict) and "preset" in value):
        return value
    rest = dict(value)
    name = rest.pop("preset")
    try:
        return model.preset_data(name, rest)
    except ConfigError as exc:
        raise ValueError(f"{exc.key}: {exc.message}") from None


def _resolve_section(model: type[PresetConfig], default_preset: str, value: Any) -> Any:
    """A planner section as written -> the data to validate: None (absent or ``null``) is the
    driver type's ``default_preset``; ``{preset: NAME, key: value}`` that preset with the keys
    merged in; a full mapping unchanged. Presets are expanded here, when the scenario is loaded,
    so the resolved config (and its hash) holds the settings actually used, never ``null``."""
    return _from_preset_mapping(model, {"preset": default_preset} if value is None else value)


class _PlannerDriver(Strict):
    """Common keys of the AV planners. ``tactical``: absent or null is the type's preset (``paper``,
    or ``paper_long`` for ``tactical_long``), expanded when the scenario is loaded; a mapping may
    start from ``preset: NAME``. ``human``: the id of the car to plan against (None: the nearest
    other vehicle along the road)."""

    default_tactical_preset: ClassVar[str] = "paper"

    tactical: TacticalConfig = Field(default=None, validate_default=True)  # type: ignore[assignment]
    human: str | None = None

    @field_validator("tactical", mode="before")
    @classmethod
    def _tactical_preset(cls, v: Any) -> Any:
        return _resolve_section(TacticalConfig, cls.default_tactical_preset, v)


class TacticalPlannerDriver(_PlannerDriver):
    """Tactical planner alone: M = 5, no strategic term (the paper's short-horizon baseline)."""

    type: Literal["tactical"]


class TacticalLongPlannerDriver(_PlannerDriver):
    """Tactical planner with M = 20 and full-left / straight / full-right initialisations."""

    default_tactical_preset: ClassVar[str] = "paper_long"
    type: Literal["tactical_long"]


class _HierarchicalDriver(_PlannerDriver):
    """Tactical planner (M = 5) plus the strategic terminal value of ``strategic`` (absent or null:
    the ``paper_3d`` / ``paper_4d`` preset, expanded at load; a mapping may start from
    ``preset: NAME``)."""

    default_strategic_preset: ClassVar[str] = "paper_3d"
    strategic: StrategicConfig = Field(default=None, validate_default=True)  # type: ignore[assignment]

    @field_validator("strategic", mode="before")
    @classmethod
    def _strategic_preset(cls, v: Any) -> Any:
        return _resolve_section(StrategicConfig, cls.default_strategic_preset, v)


class Hierarchical3DDriver(_HierarchicalDriver):
    type: Literal["hierarchical_3d"]

    @field_validator("strategic", mode="after")
    @classmethod
    def _dim(cls, v: StrategicConfig) -> StrategicConfig:
        if v.dim != 3:
            raise ValueError("dim must be 3 for hierarchical_3d")
        return v


class Hierarchical4DDriver(_HierarchicalDriver):
    default_strategic_preset: ClassVar[str] = "paper_4d"
    type: Literal["hierarchical_4d"]

    @field_validator("strategic", mode="after")
    @classmethod
    def _dim(cls, v: StrategicConfig) -> StrategicConfig:
        if v.dim != 4:
            raise ValueError("dim must be 4 for hierarchical_4d")
        return v


class OptimizerHumanDriver(Strict):
    """The paper's simulated human: her own tactical optimiser (the ``follower`` rewards of
    ``tactical``, absent or null: ``paper``, expanded at load) that knows the AV's actual plan for
    her horizon."""

    type: Literal["optimizer"]
    tactical: TacticalConfig = Field(default=None, validate_default=True)  # type: ignore[assignment]

    @field_validator("tactical", mode="before")
    @classmethod
    def _tactical_preset(cls, v: Any) -> Any:
        return _resolve_section(TacticalConfig, "paper", v)


class FollowerHumanDriver(Strict):
    """Executes exactly the AV's prediction of her (keeps lane and speed when there is none)."""

    type: Literal["follower"]


class BoltzmannHumanDriver(Strict):
    """Every ``period_s`` samples her strategic action from ``P(a_H | s, a_A)`` of the table of
    ``strategic`` (absent or null: ``paper_3d``, expanded at load) for the AV's current action, and
    tracks it with first-order lags; seeded per episode."""

    type: Literal["boltzmann"]
    strategic: StrategicConfig = Field(default=None, validate_default=True)  # type: ignore[assignment]
    period_s: float = Field(default=0.5, gt=0.0, le=10.0)
    accel_time_constant_s: float = Field(default=0.3, gt=0.0, le=10.0)
    lateral_time_constant_s: float = Field(default=0.3, gt=0.0, le=10.0)

    @field_validator("strategic", mode="before")
    @classmethod
    def _strategic_preset(cls, v: Any) -> Any:
        return _resolve_section(StrategicConfig, "paper_3d", v)


DriverConfig = Annotated[
    Union[ConstantDriver, ScriptedDriver, SumoDriver,
          TacticalPlannerDriver, TacticalLongPlannerDriver, Hierarchical3DDriver, Hierarchical4DDriver,
          OptimizerHumanDriver, FollowerHumanDriver, BoltzmannHumanDriver],
    Field(discriminator="type"),
]

#: Tags of the union, stripped from error paths (pydantic inserts them into ``loc``).
DRIVER_TAGS: frozenset[str] = frozenset(
    get_args(model.model_fields["type"].annotation)[0] for model in get_args(get_args(DriverConfig)[0])
)
