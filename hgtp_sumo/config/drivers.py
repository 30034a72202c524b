"""Driver configurations: one model per driver ``type``, joined in a discriminated union.

A driver's ``type`` picks the policy that ``policies.build`` constructs; the other keys are that
policy's parameters (SI units, suffixed). Every model subclasses :class:`Driver`; the planners
subclass :class:`PlannerDriver` (:class:`HierarchicalDriver` with a strategic terminal value).
Adding a driver = one model here (in :data:`DriverConfig`) + one registry entry in
``policies/registry.py``.
"""

from __future__ import annotations

from typing import Annotated, Any, ClassVar, Literal, Union, get_args

from pydantic import Field, PrivateAttr, field_validator, model_validator

from .base import ConfigError, PresetConfig, Seq, Strict
from .strategic import StrategicConfig
from .tactical import TacticalConfig


def _dotted_keys(data: dict, prefix: str = "") -> list[str]:
    """Every key path of nested mappings, dotted (lists are leaves)."""
    out = []
    for k, v in data.items():
        path = f"{prefix}{k}"
        out.append(path)
        if isinstance(v, dict):
            out.extend(_dotted_keys(v, path + "."))
    return out


class Driver(Strict):
    """Base of every driver model. What the scenario checks against the road at load is asked of
    the driver through these hooks, so a new driver type says here what it plans with.
    ``given_keys``: the dotted keys the user wrote below the driver (``tactical.leader.lane_gains``),
    so that what is fitted to the road at load (:mod:`hgtp_sumo.config.road_fit`) is only what
    the user left out; not part of the settings or their hash."""

    _given: frozenset[str] = PrivateAttr(default=frozenset())

    @model_validator(mode="wrap")
    @classmethod
    def _record_given(cls, data: Any, handler: Any) -> Any:
        model = handler(data)
        if isinstance(data, dict) and model is not data:
            model._given = frozenset(_dotted_keys(data))
        return model

    @property
    def given_keys(self) -> frozenset[str]:
        return self._given

    def __eq__(self, other: object) -> bool:
        # the settings alone: two drivers with the same settings are equal however they were written
        if not isinstance(other, Driver):
            return NotImplemented
        return type(self) is type(other) and self.__dict__ == other.__dict__

    def value_table(self) -> StrategicConfig | None:
        """The strategic table this driver plays on two adjacent lanes of the road (None: none)."""
        return None

    def tactical_settings(self) -> TacticalConfig | None:
        """The tactical settings whose ``lane_gains`` need one entry per lane of the road (None: none)."""
        return None


class AvoidConfig(Strict):
    """How a model human avoids the *other* cars -- every vehicle but the ego, which she meets
    through her own model (:mod:`hgtp_sumo.policies.avoid`). Longitudinally her acceleration is
    capped by IDM's interaction term toward the nearest car ahead in her lane (and in the lane she
    is moving into)::

        a <= a_max [1 - (s* / gap)^2],  s* = s0 + max(0, v T + v (v - v_lead) / (2 sqrt(a_max b)))

    (no cap without such a car, so a two-car scene is unchanged), at most ``max_decel_mps2`` of
    braking. Laterally she does not start (``scripted``: postpones) or continue (``boltzmann``) a
    move into a lane where another car is within ``s0 + T v`` bumper gap (``v`` the speed of the
    rear car of the two)."""

    enabled: bool = True
    accel_mps2: float = Field(default=2.6, gt=0.0, le=10.0)
    comfort_decel_mps2: float = Field(default=4.5, gt=0.0, le=15.0)
    time_headway_s: float = Field(default=1.0, gt=0.0, le=5.0)
    min_gap_m: float = Field(default=2.5, ge=0.0, le=20.0)
    #: 8 m/s^2: the hardest braking of another car the safety envelope assumes (config/safety.py).
    max_decel_mps2: float = Field(default=8.0, gt=0.0, le=20.0)


class ConstantDriver(Driver):
    """Keeps its lane and its initial speed, driven externally (the simplest baseline ego)."""

    type: Literal["constant"]


class ProfilePoint(Strict):
    """From ``t_s`` on, drive at ``speed_mps`` in ``lane`` (None: keep the current target lane)."""

    t_s: float = Field(ge=0.0)
    speed_mps: float = Field(ge=0.0, le=70.0)
    lane: int | None = Field(default=None, ge=0)


class ScriptedDriver(Driver):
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
    #: Avoiding the other cars (not the ego): braking for a car ahead, postponing a lane change
    #: into an occupied gap (``enabled: false``: the script exactly, whatever is in the way).
    avoid: AvoidConfig = AvoidConfig()

    @model_validator(mode="after")
    def _profile_sorted(self) -> "ScriptedDriver":
        times = [p.t_s for p in self.profile]
        if any(b <= a for a, b in zip(times, times[1:])):
            raise ValueError("profile times t_s must be strictly increasing")
        return self


class SumoDriver(Driver):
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


#: The x_rel window [m] of planners without a strategic table: the paper's 3D table's x_rel axis
#: (+-2 vis units = +-56.92 m).
DEFAULT_PARTNER_WINDOW_M: tuple[float, float] = (-2.0 * 3.7 / 0.13, 2.0 * 3.7 / 0.13)


class PartnerConfig(Strict):
    """How a planner picks the partner -- the car it plays the game with -- at each replan
    (:mod:`hgtp_sumo.scene.partner` has the rule in full).

    Candidates: other vehicles with ``x_rel = s_ego - s_car`` inside ``window_m`` whose centre is
    at most ``adjacent_lanes`` lanes from the ego's (its lane and the next ones; lanes by the one
    lane rule at the ego's ``s``, clamped, so a car on an on-ramp counts as in the outer lane).
    Preferred: the nearest candidate ahead in the ego's lane; else the nearest (|x_rel|) in an
    adjacent lane. Hysteresis: the partner stays while it is observed and within ``window_m``
    widened by ``release_margin_m`` on each side; another candidate takes over only when it is
    preferred by class (ahead in the ego's lane over adjacent), or of the same class and nearer by
    ``switch_margin_m``, at every replan for ``switch_hold_s``. No candidate and no kept partner:
    the ego drives alone. ``window_m`` absent: the strategic table's x_rel axis (for the tactical
    planners, and the union of the adaptive planner's tables, :data:`DEFAULT_PARTNER_WINDOW_M` /
    the tables' axes), written out at load."""

    window_m: Seq[float] | None = None
    adjacent_lanes: int = Field(default=1, ge=0, le=10)
    release_margin_m: float = Field(default=10.0, ge=0.0, le=500.0)
    switch_margin_m: float = Field(default=5.0, ge=0.0, le=500.0)
    switch_hold_s: float = Field(default=0.5, ge=0.0, le=60.0)

    @field_validator("window_m")
    @classmethod
    def _window(cls, v: tuple[float, ...] | None) -> tuple[float, ...] | None:
        if v is not None and (len(v) != 2 or not v[0] < v[1]):
            raise ValueError("expected [lo, hi] with lo < hi (x_rel = s_ego - s_other, m)")
        return v

    def with_window(self, lo_m: float, hi_m: float) -> "PartnerConfig":
        """This config with ``window_m`` filled in when it was absent."""
        if self.window_m is not None:
            return self
        return self.model_copy(update={"window_m": (float(lo_m), float(hi_m))})


def _axis_window(strategic: StrategicConfig) -> tuple[float, float]:
    ax = strategic.x_rel_axis
    return float(ax.lo), float(ax.hi)


class PlannerDriver(Driver):
    """Base of the AV planners' driver models: a new planner's model subclasses it (or
    :class:`HierarchicalDriver`, for a strategic terminal value) and is then a planner everywhere
    -- an ego driver of ``attach``/``Controller``, built by
    :class:`~hgtp_sumo.policies.planners.PlannerPolicy`, checked against the road at load.
    Common keys of the AV planners. ``tactical``: absent or null is the type's preset (``paper``,
    or ``paper_long`` for ``tactical_long``), expanded when the scenario is loaded; a mapping may
    start from ``preset: NAME``. ``human``: the id of the car to play the game with, always (None:
    chosen at each replan by the ``partner`` rule)."""

    default_tactical_preset: ClassVar[str] = "paper"

    tactical: TacticalConfig = Field(default=None, validate_default=True)  # type: ignore[assignment]
    human: str | None = None
    partner: PartnerConfig = PartnerConfig()

    @field_validator("tactical", mode="before")
    @classmethod
    def _tactical_preset(cls, v: Any) -> Any:
        return _resolve_section(TacticalConfig, cls.default_tactical_preset, v)

    def _partner_window(self) -> tuple[float, float]:
        return DEFAULT_PARTNER_WINDOW_M

    @model_validator(mode="after")
    def _resolve_partner(self) -> "PlannerDriver":
        # written out at load, so the resolved config (and its hash) says which window was used
        object.__setattr__(self, "partner", self.partner.with_window(*self._partner_window()))
        return self

    def tactical_settings(self) -> TacticalConfig:
        return self.tactical


class TacticalPlannerDriver(PlannerDriver):
    """Tactical planner alone: M = 5, no strategic term (the paper's short-horizon baseline)."""

    type: Literal["tactical"]


class TacticalLongPlannerDriver(PlannerDriver):
    """Tactical planner with M = 20 and full-left / straight / full-right initialisations."""

    default_tactical_preset: ClassVar[str] = "paper_long"
    type: Literal["tactical_long"]


class HierarchicalDriver(PlannerDriver):
    """Tactical planner (M = 5) plus the strategic terminal value of ``strategic`` (absent or null:
    the ``paper_3d`` / ``paper_4d`` preset, expanded at load; a mapping may start from
    ``preset: NAME``)."""

    default_strategic_preset: ClassVar[str] = "paper_3d"
    strategic: StrategicConfig = Field(default=None, validate_default=True)  # type: ignore[assignment]

    @field_validator("strategic", mode="before")
    @classmethod
    def _strategic_preset(cls, v: Any) -> Any:
        return _resolve_section(StrategicConfig, cls.default_strategic_preset, v)

    def _partner_window(self) -> tuple[float, float]:
        return _axis_window(self.strategic)

    def value_table(self) -> StrategicConfig:
        """The table of the strategic terminal value."""
        return self.strategic


class Hierarchical3DDriver(HierarchicalDriver):
    type: Literal["hierarchical_3d"]

    @field_validator("strategic", mode="after")
    @classmethod
    def _dim(cls, v: StrategicConfig) -> StrategicConfig:
        if v.dim != 3:
            raise ValueError("dim must be 3 for hierarchical_3d")
        return v


class Hierarchical4DDriver(HierarchicalDriver):
    default_strategic_preset: ClassVar[str] = "paper_4d"
    type: Literal["hierarchical_4d"]

    @field_validator("strategic", mode="after")
    @classmethod
    def _dim(cls, v: StrategicConfig) -> StrategicConfig:
        if v.dim != 4:
            raise ValueError("dim must be 4 for hierarchical_4d")
        return v


# --- the adaptive planner: a belief over human-model hypotheses ---


class HypothesisConfig(Strict):
    """One human model: a strategic game (3D: she keeps her lane; 4D: she may move) at a beta.
    ``strategic`` is a full strategic config or ``{preset: NAME, key: value}``, expanded at load."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.-]{1,40}$")
    strategic: StrategicConfig

    @field_validator("strategic", mode="before")
    @classmethod
    def _strategic_preset(cls, v: Any) -> Any:
        return _from_preset_mapping(StrategicConfig, v)


def hypothesis_name(dim: int, beta: float | str) -> str:
    """``4d_b0.3``-style name of the hypothesis of a ``dim``-D game at ``beta``."""
    return f"{dim}d_b{beta:g}" if not isinstance(beta, str) else f"{dim}d_b{beta}"


class BeliefNoiseConfig(Strict):
    """Observation noise of the belief update: standard deviations of the human's lateral position
    [m] and speed [m/s] one strategic step (``dt_s`` of the tables, 0.5 s) after an observation,
    around each discrete action's predicted next state. ``lateral_m`` is also the 3D model's
    lane-keeping noise (its human has no lateral action), so it must cover a lane-keeping wiggle;
    both must cover how far a smoothly tracking human falls short of a held action in 0.5 s."""

    lateral_m: float = Field(default=0.15, gt=0.0, le=5.0)
    speed_mps: float = Field(default=0.5, gt=0.0, le=10.0)
    #: The human tracks her chosen action with a first-order lag of this time constant (0: the
    #: action is held from the start of the step, the tables' own model). The default is the
    #: ``boltzmann`` human's (a typical driver response time).
    tracking_time_constant_s: float = Field(default=0.3, ge=0.0, le=5.0)


#: The default hypotheses: the paper's 4D and 3D games, each at these betas.
DEFAULT_HYPOTHESIS_PRESETS: tuple[str, ...] = ("paper_4d", "paper_3d")
DEFAULT_HYPOTHESIS_BETAS: tuple[float, ...] = (0.1, 0.3, 1.0, 3.0)


class AdaptiveConfig(Strict):
    """Settings of ``hierarchical_adaptive`` (policies/adaptive.py, inference/belief.py).

    ``hypotheses``: a list of :class:`HypothesisConfig`, or the product shorthand
    ``{presets: [paper_4d, paper_3d], betas: [0.1, 0.3, 1.0, 3.0]}`` (the default), expanded at
    load into one named hypothesis per (preset, beta). All must share the strategic ``dt_s``
    (the belief updates once per such step). ``prior``: one weight per hypothesis (normalised;
    absent: uniform, written out at load). Each update mixes the posterior with the uniform
    distribution, ``b <- (1 - epsilon) b + epsilon / n``, then applies ``floor``:
    ``b <- floor + (1 - n floor) b`` (so every hypothesis keeps at least ``floor`` and the belief
    can recover when the human changes). ``outlier_sigma``: an observation farther than this many
    standard deviations from every hypothesis' every prediction (a teleport) is not evidence and
    is skipped. ``mode``: ``expectation`` plans with the belief-weighted leader value; ``map``
    with the most probable hypothesis' value alone, switching only when another hypothesis'
    belief exceeds the current one's by ``map_margin`` (hysteresis). Either way the tactical
    prediction of the human uses the most probable hypothesis (with the same hysteresis)."""

    hypotheses: Seq[HypothesisConfig] = Field(default=None, validate_default=True, min_length=1, max_length=32)  # type: ignore[assignment]
    prior: Seq[float] | None = None
    noise: BeliefNoiseConfig = BeliefNoiseConfig()
    epsilon: float = Field(default=0.01, ge=0.0, lt=1.0)
    floor: float = Field(default=1e-4, ge=0.0, le=0.01)
    outlier_sigma: float = Field(default=8.0, gt=1.0)
    mode: Literal["expectation", "map"] = "expectation"
    map_margin: float = Field(default=0.1, ge=0.0, lt=1.0)

    @field_validator("hypotheses", mode="before")
    @classmethod
    def _expand(cls, v: Any) -> Any:
        if v is None:
            v = {"presets": list(DEFAULT_HYPOTHESIS_PRESETS), "betas": list(DEFAULT_HYPOTHESIS_BETAS)}
        if isinstance(v, dict):
            extra = set(v) - {"presets", "betas"}
            if extra:
                raise ValueError(f"the product form takes 'presets' and 'betas' only (got {sorted(extra)})")
            presets, betas = v.get("presets"), v.get("betas")
            if not isinstance(presets, (list, tuple)) or not isinstance(betas, (list, tuple)) or not presets or not betas:
                raise ValueError("the product form needs non-empty lists 'presets' and 'betas'")
            out = []
            for p in presets:
                for b in betas:
                    data = _from_preset_mapping(StrategicConfig, {"preset": p, "beta": b})
                    out.append({"name": hypothesis_name(int(data["dim"]), b), "strategic": data})
            return out
        return v

    @model_validator(mode="after")
    def _consistent(self) -> "AdaptiveConfig":
        names = [h.name for h in self.hypotheses]
        if len(set(names)) != len(names):
            raise ValueError(f"hypotheses: names must be distinct (got {names})")
        dts = {h.strategic.dt_s for h in self.hypotheses}
        if len(dts) != 1:
            raise ValueError(f"hypotheses: all must share the strategic dt_s (got {sorted(dts)})")
        if self.prior is None:
            # absent prior: uniform, written out so the resolved config says what was used
            object.__setattr__(self, "prior", tuple(1.0 / len(names) for _ in names))
        if len(self.prior) != len(names):
            raise ValueError(f"prior: expected {len(names)} weights (one per hypothesis), got {len(self.prior)}")
        if any(not p >= 0.0 for p in self.prior) or not sum(self.prior) > 0.0:
            raise ValueError("prior: weights must be >= 0 with a positive sum")
        if len(names) * self.floor >= 1.0:
            raise ValueError(f"floor: n * floor must be < 1 (n = {len(names)})")
        return self

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(h.name for h in self.hypotheses)


class HierarchicalAdaptiveDriver(PlannerDriver):
    """Tactical planner (M = 5) whose terminal value is the belief-weighted mixture of the
    ``adaptive.hypotheses``' leader values, the belief updated online from the human's motion."""

    type: Literal["hierarchical_adaptive"]
    adaptive: AdaptiveConfig = Field(default_factory=AdaptiveConfig)

    def _partner_window(self) -> tuple[float, float]:
        wins = [_axis_window(h.strategic) for h in self.adaptive.hypotheses]
        return min(w[0] for w in wins), max(w[1] for w in wins)


class OptimizerHumanDriver(Driver):
    """The paper's simulated human: her own tactical optimiser (the ``follower`` rewards of
    ``tactical``, absent or null: ``paper``, expanded at load) that knows the AV's actual plan for
    her horizon."""

    type: Literal["optimizer"]
    tactical: TacticalConfig = Field(default=None, validate_default=True)  # type: ignore[assignment]

    @field_validator("tactical", mode="before")
    @classmethod
    def _tactical_preset(cls, v: Any) -> Any:
        return _resolve_section(TacticalConfig, "paper", v)

    def tactical_settings(self) -> TacticalConfig:
        return self.tactical


class FollowerHumanDriver(Driver):
    """Executes exactly the AV's prediction of her (keeps lane and speed when there is none,
    braking for the other cars ahead in her lane by ``avoid``)."""

    type: Literal["follower"]
    avoid: AvoidConfig = AvoidConfig()


class BoltzmannHumanDriver(Driver):
    """Every ``period_s`` samples her strategic action from ``P(a_H | s, a_A)`` of the table of
    ``strategic`` (absent or null: ``paper_3d``, expanded at load) for the AV's current action, and
    tracks it with first-order lags; seeded per episode."""

    type: Literal["boltzmann"]
    strategic: StrategicConfig = Field(default=None, validate_default=True)  # type: ignore[assignment]
    period_s: float = Field(default=0.5, gt=0.0, le=10.0)
    accel_time_constant_s: float = Field(default=0.3, gt=0.0, le=10.0)
    lateral_time_constant_s: float = Field(default=0.3, gt=0.0, le=10.0)
    avoid: AvoidConfig = AvoidConfig()

    @field_validator("strategic", mode="before")
    @classmethod
    def _strategic_preset(cls, v: Any) -> Any:
        return _resolve_section(StrategicConfig, "paper_3d", v)

    def value_table(self) -> StrategicConfig:
        return self.strategic


DriverConfig = Annotated[
    Union[ConstantDriver, ScriptedDriver, SumoDriver,
          TacticalPlannerDriver, TacticalLongPlannerDriver, Hierarchical3DDriver, Hierarchical4DDriver,
          HierarchicalAdaptiveDriver, OptimizerHumanDriver, FollowerHumanDriver, BoltzmannHumanDriver],
    Field(discriminator="type"),
]

#: Tags of the union, stripped from error paths (pydantic inserts them into ``loc``).
DRIVER_TAGS: frozenset[str] = frozenset(
    get_args(model.model_fields["type"].annotation)[0] for model in get_args(get_args(DriverConfig)[0])
)
#: Tags of the planners (models subclassing :class:`PlannerDriver`): the drivers of an ego.
PLANNER_TAGS: frozenset[str] = frozenset(
    get_args(model.model_fields["type"].annotation)[0] for model in get_args(get_args(DriverConfig)[0])
    if issubclass(model, PlannerDriver)
)
