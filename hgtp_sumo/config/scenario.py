"""The scenario schema and its loader.

A scenario YAML names the simulation settings, the road (a SUMO net, path relative to the YAML
file), the ego and one or more humans (initial state, dimensions, driver), the success criterion
and the outputs. :func:`load_scenario` validates it completely -- schema, then the net, then the
vehicles against the road (on the paved road, inside the net, not overlapping) -- before any
simulation starts, and raises :class:`~hgtp_sumo.config.base.ConfigError` naming file and key.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import Field, ValidationError, field_validator, model_validator

from ..geometry import rectangles_overlap
from ..road import NetError, Road, load_road
from .base import ConfigError, Seq, Strict, apply_overrides, file_sha256, read_yaml, stable_hash, validation_error
from .drivers import DRIVER_TAGS, DriverConfig, ScriptedDriver, SumoDriver
from .safety import SafetyConfig

_ID_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_.-]{0,63}$")


class SumoOptions(Strict):
    """SUMO start options the scenario may change (the safety-relevant ones are fixed in ``sim``)."""

    lanechange_duration_s: float = Field(default=2.0, ge=0.0, le=10.0)
    extra_args: Seq[str] = ()


class SimulationConfig(Strict):
    step_s: float = Field(default=0.1, gt=0.0, le=1.0)
    duration_s: float = Field(default=15.0, gt=0.0, le=3600.0)
    seed: int = Field(default=0, ge=0, le=2**31 - 1)
    #: The episode ends early when any vehicle's front comes within this distance of the road end.
    end_margin_m: float = Field(default=20.0, ge=0.0)
    sumo: SumoOptions = SumoOptions()


class RoadConfig(Strict):
    net: str = Field(min_length=1)
    edge: str | None = None


class StartState(Strict):
    """Initial state: ``s_m`` of the vehicle centre, lateral position by ``lane`` or ``d_m``."""

    s_m: float = Field(ge=0.0)
    lane: int | None = Field(default=None, ge=0)
    d_m: float | None = None
    speed_mps: float = Field(ge=0.0, le=70.0)
    heading_rad: float = Field(default=0.0, ge=-0.5, le=0.5)

    @model_validator(mode="after")
    def _one_lateral(self) -> "StartState":
        if (self.lane is None) == (self.d_m is None):
            raise ValueError("give exactly one of lane or d_m")
        return self


class VehicleConfig(Strict):
    id: str
    start: StartState
    length_m: float = Field(default=4.5, ge=1.0, le=20.0)
    width_m: float = Field(default=1.8, ge=0.5, le=4.0)
    driver: DriverConfig

    @field_validator("id")
    @classmethod
    def _id_ok(cls, v: str) -> str:
        if not _ID_RE.match(v):
            raise ValueError("must start with a letter and use only letters, digits, '_', '.', '-' (max 64)")
        return v


class SuccessConfig(Strict):
    """``ahead_in_lane``: at the end the ego is ahead of ``other`` (its rear at least
    ``min_lead_m`` ahead of the other's front), in ``lane`` (None: the other's final lane), and
    nothing collided. ``no_collision``: nothing collided."""

    kind: Literal["ahead_in_lane", "no_collision"] = "ahead_in_lane"
    other: str | None = None
    lane: int | None = Field(default=None, ge=0)
    min_lead_m: float = Field(default=0.0, ge=0.0)


class FaultConfig(Strict):
    """A fault injected at ``at_s`` to test that runs record faults instead of hiding them.

    ``remove_vehicle``/``teleport`` act on ``vehicle`` through SUMO; ``sumo_error`` makes the next
    SUMO call raise; ``planner_nan``/``planner_raise``/``planner_overrun`` make ``vehicle``'s driver
    return NaN, raise, or exceed its deadline at that step; ``kill_process`` SIGKILLs the process
    running the episode (a crashed batch worker).
    """

    kind: Literal["remove_vehicle", "teleport", "sumo_error", "planner_nan", "planner_raise", "planner_overrun", "kill_process"]
    at_s: float = Field(ge=0.0)
    vehicle: str | None = None


class OutputsConfig(Strict):
    plot: bool = True
    fcd: bool = False


class ScenarioConfig(Strict):
    name: str = Field(min_length=1, max_length=80, pattern=r"^[A-Za-z0-9_.-]+$")
    description: str = ""
    simulation: SimulationConfig = SimulationConfig()
    road: RoadConfig
    ego: VehicleConfig
    humans: Seq[VehicleConfig] = Field(min_length=1)
    success: SuccessConfig = SuccessConfig()
    outputs: OutputsConfig = OutputsConfig()
    #: The safety envelope between the ego's driver and SUMO (on by default; config/safety.py).
    safety: SafetyConfig = SafetyConfig()
    #: Injected faults, for reliability tests; empty in normal scenarios.
    faults: Seq[FaultConfig] = ()

    @property
    def vehicles(self) -> tuple[VehicleConfig, ...]:
        """Ego first, then the humans in file order."""
        return (self.ego, *self.humans)


@dataclass(frozen=True)
class Scenario:
    """A fully validated scenario: the config (net path absolute), its road and its hash."""

    config: ScenarioConfig
    road: Road
    source: Path
    config_hash: str

    @property
    def run_name(self) -> str:
        return f"{self.config.name}-{self.config_hash}"

    def start_d(self, vehicle: VehicleConfig) -> float:
        """Initial lateral position of ``vehicle`` [m]."""
        st = vehicle.start
        return self.road.lane_centers_m[st.lane] if st.lane is not None else float(st.d_m)

    def resolved_yaml(self) -> str:
        """The resolved config as YAML (what ``config.resolved.yaml`` holds; loadable again)."""
        data = self.config.model_dump(mode="json")
        header = f"# resolved from {self.source}\n# config hash {self.config_hash}\n"
        return header + yaml.safe_dump(data, sort_keys=False)


def _check_against_road(cfg: ScenarioConfig, road: Road, source: Path) -> None:
    ids = [v.id for v in cfg.vehicles]
    for i, vid in enumerate(ids):
        if vid in ids[:i]:
            key = "ego.id" if i == 0 else f"humans.{i - 1}.id"
            raise ConfigError(source, key, f"duplicated vehicle id '{vid}'")

    footprints = []
    for i, v in enumerate(cfg.vehicles):
        key = "ego" if i == 0 else f"humans.{i - 1}"
        st = v.start
        if st.lane is not None and st.lane >= road.n_lanes:
            raise ConfigError(source, f"{key}.start.lane", f"lane {st.lane} does not exist; the road has lanes 0..{road.n_lanes - 1}")
        d = road.lane_centers_m[st.lane] if st.lane is not None else float(st.d_m)
        if d - 0.5 * v.width_m < road.edge_lo_m or d + 0.5 * v.width_m > road.edge_hi_m:
            raise ConfigError(
                source, f"{key}.start.{'lane' if st.lane is not None else 'd_m'}",
                f"vehicle off the road: its lateral extent [{d - 0.5 * v.width_m:.2f}, {d + 0.5 * v.width_m:.2f}] m "
                f"must lie within the road edges [{road.edge_lo_m:.2f}, {road.edge_hi_m:.2f}] m",
            )
        if st.s_m - 0.5 * v.length_m < 0.0 or st.s_m + 0.5 * v.length_m > road.length_m - cfg.simulation.end_margin_m:
            raise ConfigError(
                source, f"{key}.start.s_m",
                f"vehicle must start on the road: s_m within [{0.5 * v.length_m:.2f}, "
                f"{road.length_m - cfg.simulation.end_margin_m - 0.5 * v.length_m:.2f}] m (got {st.s_m})",
            )
        drv = v.driver
        if isinstance(drv, SumoDriver):
            # SUMO refuses a departure above the vehicle's own top speed on that lane:
            # min(maxSpeed, speedFactor * lane limit), speedFactor = desired / lane-0 limit.
            top, what = drv.max_speed_mps, "driver.max_speed_mps"
            if drv.desired_speed_mps is not None:
                lane_i = max(road.lane_of(d), 0)
                desired = drv.desired_speed_mps * road.speed_limits_mps[lane_i] / road.speed_limits_mps[0]
                if desired < top:
                    top, what = desired, "driver.desired_speed_mps"
            if st.speed_mps > top + 1e-9:
                raise ConfigError(source, f"{key}.start.speed_mps",
                                  f"a SUMO-driven vehicle cannot start above its {what} ({top:g}) (got {st.speed_mps})")
        if isinstance(drv, ScriptedDriver):
            lanes = [("lane", drv.lane)] + [(f"profile.{j}.lane", p.lane) for j, p in enumerate(drv.profile)]
            for sub, lane in lanes:
                if lane is not None and lane >= road.n_lanes:
                    raise ConfigError(source, f"{key}.driver.{sub}", f"lane {lane} does not exist; the road has lanes 0..{road.n_lanes - 1}")
        footprints.append((key, (st.s_m, d, st.heading_rad, v.length_m, v.width_m)))

    for (ka, fa), (kb, fb) in itertools.combinations(footprints, 2):
        if rectangles_overlap(fa, fb):
            raise ConfigError(source, f"{kb}.start", f"vehicle overlaps {ka} at the start (footprints intersect)")

    for j, fault in enumerate(cfg.faults):
        needs = fault.kind in ("remove_vehicle", "teleport", "planner_nan", "planner_raise", "planner_overrun")
        if needs and fault.vehicle not in ids:
            raise ConfigError(source, f"faults.{j}.vehicle", f"must name a vehicle ({', '.join(ids)}) for a {fault.kind} fault")

    succ = cfg.success
    if succ.kind == "ahead_in_lane":
        human_ids = [h.id for h in cfg.humans]
        if succ.other is not None and succ.other not in human_ids:
            raise ConfigError(source, "success.other", f"'{succ.other}' is not a human id ({', '.join(human_ids)})")
        if succ.lane is not None and succ.lane >= road.n_lanes:
            raise ConfigError(source, "success.lane", f"lane {succ.lane} does not exist; the road has lanes 0..{road.n_lanes - 1}")


def parse_scenario(data: dict[str, Any], source: str | Path) -> Scenario:
    """Validate plain YAML data (already overridden) as the scenario read from ``source``."""
    source = Path(source)
    if isinstance(data.get("road"), dict) and isinstance(data["road"].get("net"), str):
        net = Path(data["road"]["net"]).expanduser()
        if not net.is_absolute():
            net = (source.parent / net).resolve()
        data = {**data, "road": {**data["road"], "net": str(net)}}
    try:
        cfg = ScenarioConfig.model_validate(data)
    except ValidationError as exc:
        raise validation_error(source, exc, {"driver": DRIVER_TAGS}) from None
    try:
        road = load_road(cfg.road.net, cfg.road.edge)
    except NetError as exc:
        raise ConfigError(source, "road.net" if cfg.road.edge is None or "edge" not in str(exc) else "road.edge", str(exc)) from None
    _check_against_road(cfg, road, source)
    payload = cfg.model_dump(mode="json")
    payload["road"]["net"] = file_sha256(road.net_path)  # content, not machine path, names the run
    return Scenario(config=cfg, road=road, source=source, config_hash=stable_hash(payload))


def load_scenario(path: str | Path, overrides: list[str] | tuple[str, ...] = (), seed: int | None = None) -> Scenario:
    """Read, override and validate a scenario file. ``seed`` overrides ``simulation.seed``.

    Raises :class:`ConfigError` (file, dotted key, expected value) for any problem; never starts SUMO.
    """
    data = read_yaml(path)
    extra = list(overrides)
    if seed is not None:
        extra.append(f"simulation.seed={int(seed)}")
    try:
        data = apply_overrides(data, extra)
    except ConfigError as exc:
        raise ConfigError(f"{path} (--set)", exc.key, exc.message) from None
    return parse_scenario(data, path)
