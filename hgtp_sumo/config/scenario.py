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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import Field, ValidationError, field_validator, model_validator

from ..geometry import rectangles_overlap
from ..road import NetError, Road, VehicleRoute, load_road, load_vehicle_route, with_approaches
from .base import ConfigError, Seq, Strict, apply_overrides, file_sha256, read_yaml, stable_hash, validation_error
from .drivers import DRIVER_TAGS, DriverConfig, ScriptedDriver, SumoDriver
from .outputs import OutputsConfig
from .road_fit import WIDTH_STEP_M, fit_driver, route_lane_width_m
from .safety import CourtesyConfig, SafetyConfig
from .strategic import SOLVER_VERSION
from .tactical import PLANNER_VERSION, OthersConfig
from .traffic import BACKGROUND_VTYPES, LISTED_VTYPE_PREFIX, TrafficConfig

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
    """The road: a SUMO net and, on it, one straight ``edge`` (the default: the net's only edge)
    or a ``route`` (edge ids in driving order) or ``from_edge`` + ``to_edge`` (sumolib's shortest
    path); see :mod:`hgtp_sumo.road`."""

    net: str = Field(min_length=1)
    edge: str | None = None
    route: Seq[str] | None = None
    from_edge: str | None = None
    to_edge: str | None = None

    @model_validator(mode="after")
    def _one_kind(self) -> "RoadConfig":
        if self.edge is not None and (self.route is not None or self.from_edge is not None or self.to_edge is not None):
            raise ValueError("give edge, or route, or from_edge and to_edge")
        if self.route is not None and (self.from_edge is not None or self.to_edge is not None):
            raise ValueError("give route or from_edge and to_edge, not both")
        if (self.from_edge is None) != (self.to_edge is None):
            raise ValueError("give both from_edge and to_edge")
        return self


class StartState(Strict):
    """Initial state: ``s_m`` of the vehicle centre along the road, lateral position by ``lane``
    (index at ``s`` counted from the rightmost lane present) or ``d_m``; or, in SUMO's terms,
    ``{edge, lane, pos_m}`` (the lane index on that edge, the centre's position along the lane),
    which the loader turns into ``s_m`` and ``d_m`` (``Scenario.config`` holds those; the run is named by the start as written)."""

    s_m: float | None = Field(default=None, ge=0.0)
    lane: int | None = Field(default=None, ge=0)
    d_m: float | None = None
    edge: str | None = None
    pos_m: float | None = Field(default=None, ge=0.0)
    speed_mps: float = Field(ge=0.0, le=70.0)
    heading_rad: float = Field(default=0.0, ge=-0.5, le=0.5)

    @model_validator(mode="after")
    def _one_lateral(self) -> "StartState":
        if self.edge is not None or self.pos_m is not None:
            if self.edge is None or self.pos_m is None or self.lane is None:
                raise ValueError("a start in SUMO's terms needs edge, lane and pos_m")
            if self.s_m is not None or self.d_m is not None:
                raise ValueError("give s_m (with lane or d_m) or edge/lane/pos_m, not both")
            return self
        if self.s_m is None:
            raise ValueError("give s_m (with lane or d_m) or edge/lane/pos_m")
        if (self.lane is None) == (self.d_m is None):
            raise ValueError("give exactly one of lane or d_m")
        return self


class VehicleConfig(Strict):
    """One vehicle. ``route``: its own SUMO route (edge ids in driving order; default: the road's
    route from the edge it starts on), for a car that comes onto the road from elsewhere, e.g. an
    on-ramp: the edges before the first one on the road's route are its *approach*; from there on
    the route must follow the road's route. A car starting on its approach gives its start in
    SUMO's terms (``{edge, lane, pos_m}``; ``heading_rad`` then counts from that lane's direction);
    it is observed in the road's frame (:class:`~hgtp_sumo.road.net.VehicleRoute`)."""

    id: str
    start: StartState
    route: Seq[str] | None = None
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
    nothing collided. ``no_collision``: nothing collided. ``distance``: the ego covered
    ``distance_m`` along the road from its start and nothing the ego was part of collided (the
    traffic scenarios: collisions among background cars are recorded, not the ego's failure)."""

    kind: Literal["ahead_in_lane", "no_collision", "distance"] = "ahead_in_lane"
    other: str | None = None
    lane: int | None = Field(default=None, ge=0)
    min_lead_m: float = Field(default=0.0, ge=0.0)
    distance_m: float | None = Field(default=None, gt=0.0)

    @model_validator(mode="after")
    def _distance(self) -> "SuccessConfig":
        if (self.kind == "distance") != (self.distance_m is not None):
            raise ValueError("distance_m is given exactly when kind is 'distance'")
        return self


class FaultConfig(Strict):
    """A fault injected at ``at_s`` to test that runs record faults instead of hiding them.

    ``remove_vehicle``/``teleport`` act on ``vehicle`` through SUMO; ``sumo_error`` makes the next
    SUMO call raise; ``planner_nan``/``planner_raise``/``planner_overrun`` make ``vehicle``'s driver
    return NaN, raise, or exceed its deadline at that step; ``kill_process`` SIGKILLs the process
    running the episode (a crashed batch worker). ``collide`` (traffic only) moves ``vehicle``
    onto ``other`` (its centre 1 m behind the other's), so that the two footprints overlap: a
    collision between background cars. With ``traffic``, ``vehicle``/``other`` of
    ``remove_vehicle``/``teleport``/``collide`` may name background vehicles by their SUMO ids
    (``<flow id>_l<lane>.<n>`` for per-lane flows, ``<flow id>.<n>`` otherwise); one that is not
    in the simulation at ``at_s`` is recorded (``fault_target_missing``) and skipped.
    """

    kind: Literal["remove_vehicle", "teleport", "collide", "sumo_error", "planner_nan", "planner_raise", "planner_overrun",
                  "kill_process"]
    at_s: float = Field(ge=0.0)
    vehicle: str | None = None
    other: str | None = None


class ScenarioConfig(Strict):
    name: str = Field(min_length=1, max_length=80, pattern=r"^[A-Za-z0-9_.-]+$")
    description: str = ""
    simulation: SimulationConfig = SimulationConfig()
    road: RoadConfig
    ego: VehicleConfig
    #: The listed humans; may be empty only when ``traffic`` brings other cars.
    humans: Seq[VehicleConfig] = ()
    success: SuccessConfig = SuccessConfig()
    outputs: OutputsConfig = OutputsConfig()
    #: The safety envelope between the ego's driver and SUMO (on by default; config/safety.py).
    safety: SafetyConfig = SafetyConfig()
    #: Injected faults, for reliability tests; empty in normal scenarios.
    faults: Seq[FaultConfig] = ()
    #: Background traffic driven by SUMO (config/traffic.py); None: only the listed vehicles.
    traffic: TrafficConfig | None = None

    @property
    def vehicles(self) -> tuple[VehicleConfig, ...]:
        """Ego first, then the humans in file order."""
        return (self.ego, *self.humans)


@dataclass(frozen=True, slots=True)
class ApproachStart:
    """A start on a vehicle's approach (off the road's route), in SUMO's terms and in the road
    frame: ``edge``, ``lane`` (index on the edge), ``pos_m`` (centre along the lane) and the
    projection ``(s_m, d_m)`` of the centre with the heading ``heading_rad`` relative to the road."""

    edge: str
    lane: int
    pos_m: float
    s_m: float
    d_m: float
    heading_rad: float


@dataclass(frozen=True)
class Scenario:
    """A fully validated scenario: the config (net path absolute), its road and its hash;
    ``vehicle_routes``: the vehicles' own routes (:class:`~hgtp_sumo.road.net.VehicleRoute`, by
    id; absent: the road's route); ``approach_starts``: starts off the road's route, by id;
    ``as_written``: the config with the starts in the terms the user gave them (SUMO's
    ``{edge, lane, pos_m}`` kept; ``config`` holds the derived ``s_m``/``d_m``): what names the run
    and what ``config.resolved.yaml`` holds. None: the same as ``config``."""

    config: ScenarioConfig
    road: Road
    source: Path
    config_hash: str
    vehicle_routes: dict = field(default_factory=dict)
    approach_starts: dict = field(default_factory=dict)
    as_written: ScenarioConfig | None = None

    @property
    def run_name(self) -> str:
        return f"{self.config.name}-{self.config_hash}"

    def start_s(self, vehicle: VehicleConfig) -> float:
        """Initial ``s`` of ``vehicle``'s centre [m] (the projection for a start off the road)."""
        off = self.approach_starts.get(vehicle.id)
        return off.s_m if off is not None else float(vehicle.start.s_m)

    def start_heading(self, vehicle: VehicleConfig) -> float:
        """Initial heading of ``vehicle`` relative to the road direction at its ``s`` [rad]."""
        off = self.approach_starts.get(vehicle.id)
        return off.heading_rad if off is not None else float(vehicle.start.heading_rad)

    def start_d(self, vehicle: VehicleConfig) -> float:
        """Initial lateral position of ``vehicle`` [m] (a lane's centre at its ``s``)."""
        off = self.approach_starts.get(vehicle.id)
        if off is not None:
            return off.d_m
        st = vehicle.start
        if st.lane is None:
            return float(st.d_m)
        if self.road.is_straight:
            return self.road.lane_centers_m[st.lane]
        return self.road.lanes_at(st.s_m).centers_m[st.lane]

    def resolved_yaml(self) -> str:
        """The resolved config as YAML (what ``config.resolved.yaml`` holds; loads again to the
        same config and hash): presets and defaults expanded, starts as the user wrote them."""
        data = (self.as_written or self.config).model_dump(mode="json")
        header = f"# resolved from {self.source}\n# config hash {self.config_hash}\n"
        return header + yaml.safe_dump(data, sort_keys=False)


def _check_against_road(cfg: ScenarioConfig, road: Road, source: Path, routes: dict, approach: dict) -> None:
    ids = [v.id for v in cfg.vehicles]
    for i, vid in enumerate(ids):
        if vid in ids[:i]:
            key = "ego.id" if i == 0 else f"humans.{i - 1}.id"
            raise ConfigError(source, key, f"duplicated vehicle id '{vid}'")

    footprints = []
    for i, v in enumerate(cfg.vehicles):
        key = "ego" if i == 0 else f"humans.{i - 1}"
        st = v.start
        off = approach.get(v.id)
        if off is not None:  # on its approach: checked against its own lane in _sumo_start
            footprints.append((key, (off.s_m, off.d_m, off.heading_rad, v.length_m, v.width_m)))
            continue
        vr = routes.get(v.id)
        if vr is not None:
            s_join = road.edge_starts_m[vr.road_edge_index]
            last = vr.road_edge_index + len(vr.edges) - vr.join_index
            s_end = road.edge_starts_m[last] if last < len(road.edges) else road.length_m
            if not s_join <= st.s_m <= s_end:
                raise ConfigError(source, f"{key}.start.s_m",
                                  f"s_m={st.s_m:g} is not on the vehicle's route (its part of the road is s in "
                                  f"[{s_join:.1f}, {s_end:.1f}] m; start on its approach in SUMO's terms, "
                                  "{edge, lane, pos_m})")
        if st.s_m > road.length_m:
            raise ConfigError(source, f"{key}.start.s_m", f"s_m={st.s_m:g} is beyond the end of the road ({road.length_m:.1f} m)")
        here = road.lanes_at(st.s_m)
        if st.lane is not None and st.lane >= here.n_lanes:
            where = "the road has" if road.is_straight else f"at s={st.s_m:g} m the road has"
            raise ConfigError(source, f"{key}.start.lane", f"lane {st.lane} does not exist; {where} lanes 0..{here.n_lanes - 1}")
        d = here.centers_m[st.lane] if st.lane is not None else float(st.d_m)
        if d - 0.5 * v.width_m < here.edge_lo_m or d + 0.5 * v.width_m > here.edge_hi_m:
            raise ConfigError(
                source, f"{key}.start.{'lane' if st.lane is not None else 'd_m'}",
                f"vehicle off the road: its lateral extent [{d - 0.5 * v.width_m:.2f}, {d + 0.5 * v.width_m:.2f}] m "
                f"must lie within the road edges [{here.edge_lo_m:.2f}, {here.edge_hi_m:.2f}] m",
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
                lane_i = max(here.lane_of(d), 0)
                desired = drv.desired_speed_mps * here.speed_limits_mps[lane_i] / road.speed_limits_mps[0]
                if desired < top:
                    top, what = desired, "driver.desired_speed_mps"
            if st.speed_mps > top + 1e-9:
                raise ConfigError(source, f"{key}.start.speed_mps",
                                  f"a SUMO-driven vehicle cannot start above its {what} ({top:g}) (got {st.speed_mps})")
        if isinstance(drv, ScriptedDriver):
            lanes = [("lane", drv.lane)] + [(f"profile.{j}.lane", p.lane) for j, p in enumerate(drv.profile)]
            for sub, lane in lanes:
                if lane is not None and lane >= road.max_lanes:
                    raise ConfigError(source, f"{key}.driver.{sub}", f"lane {lane} does not exist; the road has lanes 0..{road.max_lanes - 1}")
        footprints.append((key, (st.s_m, d, st.heading_rad, v.length_m, v.width_m)))

    for (ka, fa), (kb, fb) in itertools.combinations(footprints, 2):
        if rectangles_overlap(fa, fb):
            raise ConfigError(source, f"{kb}.start", f"vehicle overlaps {ka} at the start (footprints intersect)")

    for j, fault in enumerate(cfg.faults):
        needs = fault.kind in ("remove_vehicle", "teleport", "collide", "planner_nan", "planner_raise", "planner_overrun")
        background_ok = cfg.traffic is not None and fault.kind in ("remove_vehicle", "teleport", "collide")
        if needs and fault.vehicle not in ids and not (background_ok and fault.vehicle):
            raise ConfigError(source, f"faults.{j}.vehicle", f"must name a vehicle ({', '.join(ids)}) for a {fault.kind} fault")
        if fault.kind == "collide":
            if cfg.traffic is None:
                raise ConfigError(source, f"faults.{j}.kind", "a collide fault needs background traffic (a traffic: section)")
            if not fault.other or fault.other == fault.vehicle:
                raise ConfigError(source, f"faults.{j}.other", "must name the other vehicle of a collide fault")
    if not cfg.humans and cfg.traffic is None:
        raise ConfigError(source, "humans", "Tuple should have at least 1 item (a scenario without listed humans needs a traffic: section)")
    if cfg.traffic is not None:
        _check_traffic(cfg, road, source)

    succ = cfg.success
    if succ.kind == "distance":
        end = road.length_m - cfg.simulation.end_margin_m - 0.5 * cfg.ego.length_m
        if cfg.ego.start.s_m + succ.distance_m > end:
            raise ConfigError(source, "success.distance_m",
                              f"the ego cannot cover {succ.distance_m:g} m: from s={cfg.ego.start.s_m:g} m the road "
                              f"(minus simulation.end_margin_m) ends after {end - cfg.ego.start.s_m:.1f} m")
    if succ.kind == "ahead_in_lane":
        human_ids = [h.id for h in cfg.humans]
        if succ.other is not None and succ.other not in human_ids:
            raise ConfigError(source, "success.other", f"'{succ.other}' is not a human id ({', '.join(human_ids)})")
        if succ.lane is not None and succ.lane >= road.max_lanes:
            raise ConfigError(source, "success.lane", f"lane {succ.lane} does not exist; the road has lanes 0..{road.max_lanes - 1}")
    _check_planners(cfg, road, source)


def _check_traffic(cfg: ScenarioConfig, road: Road, source: Path) -> None:
    """The traffic section against the road and the net: flow lanes and routes, the user's route
    files (config/routefiles.py, file and line named), before SUMO starts."""
    from ..road.net import _read_net, resolve_route
    from .routefiles import check_route_files, net_edge_ids

    tr = cfg.traffic
    for j, fl in enumerate(tr.flows):
        key = f"traffic.flows.{j}"
        if fl.route is not None and (fl.from_edge is not None or fl.to_edge is not None):
            raise ConfigError(source, f"{key}.from_edge" if fl.from_edge is not None else f"{key}.to_edge",
                              "give route or from_edge/to_edge, not both")
        if (fl.from_edge is None) != (fl.to_edge is None):
            missing = "to_edge" if fl.to_edge is None else "from_edge"
            raise ConfigError(source, f"{key}.{missing}",
                              f"missing: a flow with {'from_edge' if missing == 'to_edge' else 'to_edge'} needs "
                              f"{missing} too (an edge id of the net; the flow is routed from one to the other)")
        if fl.route is not None or fl.from_edge is not None:
            try:
                edges = resolve_route(_read_net(road.net_path, False), road.net_path, fl.route, fl.from_edge, fl.to_edge)
            except NetError as exc:
                sub = "route" if fl.route is not None else exc.key
                why = exc.args[0].split(": ", 1)[-1]
                if fl.route is None and why.endswith("not in net"):  # no close id named: list some
                    known = sorted(net_edge_ids(road.net_path))
                    why += f" (expected one of {', '.join(known[:12])}{', ...' if len(known) > 12 else ''})"
                raise ConfigError(source, f"{key}.{sub}", why) from None
            n_first = edges[0].getLaneNumber()
        else:
            n_first = road.lanes_at(0.0).n_lanes
        for lane in fl.lanes or ():
            if lane >= n_first:
                raise ConfigError(source, f"traffic.flows.{j}.lanes",
                                  f"lane {lane} does not exist where the flow enters (lanes 0..{n_first - 1})")
    if tr.route_files:
        check_route_files(
            [Path(p) for p in tr.route_files], source=source, key="traffic.route_files",
            net_edges=net_edge_ids(road.net_path),
            known_vtypes=[*BACKGROUND_VTYPES, *(LISTED_VTYPE_PREFIX + v.id for v in cfg.vehicles)],
            reserved_ids=[v.id for v in cfg.vehicles],
        )


def _fit_to_road(cfg: ScenarioConfig, road: Road) -> ScenarioConfig:
    """``cfg`` with every vehicle's driver fitted to ``road`` (:func:`~hgtp_sumo.config.road_fit.fit_driver`)."""
    vehicles = [v if (d := fit_driver(v.driver, road)) is v.driver else v.model_copy(update={"driver": d})
                for v in cfg.vehicles]
    if all(a is b for a, b in zip(vehicles, cfg.vehicles)):
        return cfg
    return cfg.model_copy(update={"ego": vehicles[0], "humans": tuple(vehicles[1:])})


def _check_planners(cfg: ScenarioConfig, road: Road, source: Path) -> None:
    """Planner settings against the road, at load time (not at the first replan): a driver's value
    table (:meth:`~hgtp_sumo.config.drivers.Driver.value_table`) for the road's lane width (the
    most common one, :func:`~hgtp_sumo.config.road_fit.route_lane_width_m`), one tactical
    ``lane_gains`` entry (:meth:`~hgtp_sumo.config.drivers.Driver.tactical_settings`) per lane of
    the road's widest cross-section. Drivers fitted by :func:`_fit_to_road` pass; what the user
    gave that contradicts the road does not."""
    width = route_lane_width_m(road)
    for i, v in enumerate(cfg.vehicles):
        key = "ego" if i == 0 else f"humans.{i - 1}"
        drv = v.driver
        scfg = drv.value_table()
        if scfg is not None:
            c = scfg.lane_centres_m
            if len(c) != 2 or abs((c[1] - c[0]) - width) > 0.5 * WIDTH_STEP_M:
                raise ConfigError(
                    source, f"{key}.driver.strategic.lane_centres_m",
                    f"the value table's lanes {list(c)} m do not match the road's {width:g} m lanes "
                    "(the game is played on two adjacent lanes)",
                )
        tcfg = drv.tactical_settings()
        if tcfg is None:
            continue
        for who in ("leader", "follower"):
            gains = getattr(tcfg, who).lane_gains
            if len(gains) != road.max_lanes:
                raise ConfigError(
                    source, f"{key}.driver.tactical.{who}.lane_gains",
                    f"expected {road.max_lanes} entries (one per lane of the road's widest cross-section, right first), "
                    f"got {len(gains)}",
                )


def _resolve_sumo_starts(data: dict[str, Any], road: Road, source: Path, routes: dict, approach: dict) -> dict[str, Any]:
    """Starts given as ``{edge, lane, pos_m}`` on the road's route -> ``{s_m, d_m}`` on ``road``
    (plain data); starts on a vehicle's approach stay in SUMO's terms and go to ``approach``."""
    out = dict(data)
    for key in ("ego", "humans"):
        group = out.get(key)
        items = group if key == "humans" else [group]
        if not isinstance(items, list):
            continue
        new = []
        for j, veh in enumerate(items):
            st = veh.get("start") if isinstance(veh, dict) else None
            if isinstance(st, dict) and st.get("edge") is not None:
                k = "ego.start" if key == "ego" else f"humans.{j}.start"
                vr = routes.get(veh.get("id"))
                if vr is not None and st.get("edge") in vr.edges and st.get("edge") not in road.edges:
                    approach[veh["id"]] = _approach_start(road, vr, st, source, k)
                    new.append(veh)
                    continue
                if vr is not None and st.get("edge") not in vr.edges:
                    raise ConfigError(source, f"{k}.edge", f"edge '{st.get('edge')}' is not on the vehicle's route ({', '.join(vr.edges)})")
                s, d = _sumo_start(road, st, source, k)
                st = {kk: vv for kk, vv in st.items() if kk not in ("edge", "pos_m", "lane")}
                veh = {**veh, "start": {**st, "s_m": s, "d_m": d}}
            new.append(veh)
        out[key] = new if key == "humans" else new[0]
    return out


def _sumo_start(road: Road, st: dict, source: Path, key: str) -> tuple[float, float]:
    import numpy as np

    edge, lane, pos = st.get("edge"), st.get("lane"), st.get("pos_m")
    if edge not in road.edges:
        raise ConfigError(source, f"{key}.edge", f"edge '{edge}' is not on the road's route ({', '.join(road.edges)})")
    if not isinstance(lane, int) or isinstance(lane, bool) or not isinstance(pos, (int, float)) or isinstance(pos, bool):
        raise ConfigError(source, f"{key}", "a start in SUMO's terms needs an integer lane and a number pos_m")
    lid = f"{edge}_{lane}"
    shape = road.lane_shapes.get(lid)
    if shape is None:
        n = sum(1 for x in road.lane_shapes if x.rsplit("_", 1)[0] == edge)
        raise ConfigError(source, f"{key}.lane", f"lane {lane} does not exist on edge '{edge}' (lanes 0..{n - 1})")
    seg = np.hypot(*np.diff(shape, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    if not 0.0 <= pos <= cum[-1]:
        raise ConfigError(source, f"{key}.pos_m", f"pos_m={pos:g} is beyond lane '{lid}' (length {cum[-1]:.1f} m)")
    x, y = np.interp(pos, cum, shape[:, 0]), np.interp(pos, cum, shape[:, 1])
    k = road.edges.index(edge)
    s, d = road.to_road(float(x), float(y), road.edge_starts_m[k] + pos if road.edge_starts_m else float("nan"))
    return float(s), float(d)


def _lane_point(shape, pos: float, lid: str, source: Path, key: str) -> tuple[float, float, float]:
    """``(x, y, heading CCW from +x)`` at ``pos`` [m] along a lane centre line ``shape`` (k, 2)."""
    import numpy as np

    seg = np.hypot(*np.diff(shape, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    if not 0.0 <= pos <= cum[-1]:
        raise ConfigError(source, f"{key}.pos_m", f"pos_m={pos:g} is beyond lane '{lid}' (length {cum[-1]:.1f} m)")
    i = min(int(np.searchsorted(cum, pos, side="right")) - 1, len(seg) - 1)
    th = float(np.arctan2(shape[i + 1, 1] - shape[i, 1], shape[i + 1, 0] - shape[i, 0]))
    return float(np.interp(pos, cum, shape[:, 0])), float(np.interp(pos, cum, shape[:, 1])), th


def _approach_start(road: Road, vr: VehicleRoute, st: dict, source: Path, key: str) -> ApproachStart:
    """A start ``{edge, lane, pos_m}`` on a vehicle's approach: checked against that lane, then
    projected into the road frame (global search: the first observation)."""
    import math

    edge, lane, pos = st.get("edge"), st.get("lane"), st.get("pos_m")
    if not isinstance(lane, int) or isinstance(lane, bool) or not isinstance(pos, (int, float)) or isinstance(pos, bool):
        raise ConfigError(source, f"{key}", "a start in SUMO's terms needs an integer lane and a number pos_m")
    lid = f"{edge}_{lane}"
    shape = vr.lane_shapes.get(lid)
    if shape is None:
        n = sum(1 for x in vr.lane_shapes if x.rsplit("_", 1)[0] == edge)
        raise ConfigError(source, f"{key}.lane", f"lane {lane} does not exist on edge '{edge}' (lanes 0..{n - 1})")
    x, y, th_lane = _lane_point(shape, float(pos), lid, source, key)
    limit = vr.lane_speeds[lid]
    if float(st.get("speed_mps", 0.0)) > limit:  # SUMO refuses a departure above the lane's limit
        raise ConfigError(source, f"{key}.speed_mps", f"speed_mps={st.get('speed_mps')} is above the speed limit "
                          f"of lane '{lid}' ({limit:g} m/s); SUMO refuses such a departure")
    s, d = road.to_road(x, y)
    psi = th_lane - float(road.heading_at(s)) + float(st.get("heading_rad", 0.0))
    psi = math.atan2(math.sin(psi), math.cos(psi))
    return ApproachStart(str(edge), int(lane), float(pos), float(s), float(d), psi)


def _load_routes(data: dict[str, Any], road: Road, source: Path) -> dict:
    """The vehicles' own routes, validated against the road (``{id: VehicleRoute}``)."""
    routes: dict = {}
    groups = [("ego", [data.get("ego")])] + [("humans", data.get("humans") or [])]
    for group, items in groups:
        for j, veh in enumerate(items):
            if not isinstance(veh, dict) or veh.get("route") is None:
                continue
            key = "ego" if group == "ego" else f"humans.{j}"
            try:
                driver = veh.get("driver")
                sumo_driven = isinstance(driver, dict) and driver.get("type") == "sumo"
                routes[veh["id"]] = load_vehicle_route(road, list(veh["route"]), may_leave=sumo_driven)
            except NetError as exc:
                raise ConfigError(source, f"{key}.route", str(exc)) from None
    return routes
def _relative_to(source: Path, name: str) -> Path:
    p = Path(name).expanduser()
    return p if p.is_absolute() else (source.parent / p).resolve()


#: Keys added after runs were already named by the hash, with the value that means "not used":
#: left out of the hash payload when unset, so every earlier scenario keeps its run name.
_NEW_KEYS_UNSET: tuple[tuple[tuple[str, ...], Any], ...] = (
    (("traffic",), None),
    (("success", "distance_m"), None),
)


def _drop_unset_new_keys(payload: dict[str, Any]) -> None:
    for path, unset in _NEW_KEYS_UNSET:
        node = payload
        for k in path[:-1]:
            node = node.get(k, {})
        if path[-1] in node and node[path[-1]] == unset:
            del node[path[-1]]
    for f in payload.get("faults", []):
        if f.get("other") is None:
            f.pop("other", None)
    for fl in (payload.get("traffic") or {}).get("flows", []):  # optional flow keys: absent when unset
        for k in ("from_edge", "to_edge", "car", "truck", "truck_share"):
            if fl.get(k) is None:
                fl.pop(k, None)
    _drop_ineffective_defaults(payload)


#: Keys added after runs were named, left out of the hash at their defaults where they cannot act:
#: the courtesy criterion acts only on background traffic (cars with a known car-following
#: model); the others' behind fade only where a planning car has others (traffic, or more than
#: two listed vehicles). So the two-car scenarios keep their run names.
_COURTESY_DEFAULT = CourtesyConfig().model_dump(mode="json")
_BEHIND_FADE_DEFAULT = {k: OthersConfig.model_fields[k].default for k in ("behind_range_m", "behind_fade_per_m")}


def _drop_ineffective_defaults(payload: dict[str, Any]) -> None:
    no_traffic = payload.get("traffic") is None
    court = payload.get("safety", {}).get("courtesy")
    if isinstance(court, dict) and court.get("lane_end_lookahead_s") == _COURTESY_DEFAULT["lane_end_lookahead_s"]:
        del court["lane_end_lookahead_s"]  # added after the traffic runs were named
    if no_traffic and court == {k: v for k, v in _COURTESY_DEFAULT.items() if k != "lane_end_lookahead_s"}:
        del payload["safety"]["courtesy"]
    if not (no_traffic and len(payload.get("humans", [])) <= 1):
        return

    def walk(node: Any) -> None:
        if isinstance(node, dict):
            oth = node.get("others")
            if isinstance(oth, dict) and all(oth.get(k) == v for k, v in _BEHIND_FADE_DEFAULT.items()):
                for k in _BEHIND_FADE_DEFAULT:
                    oth.pop(k, None)
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(payload.get("ego"))
    walk(payload.get("humans"))


def parse_scenario(data: dict[str, Any], source: str | Path) -> Scenario:
    """Validate plain YAML data (already overridden) as the scenario read from ``source``."""
    source = Path(source)
    if isinstance(data.get("road"), dict) and isinstance(data["road"].get("net"), str):
        net = Path(data["road"]["net"]).expanduser()
        if not net.is_absolute():
            net = (source.parent / net).resolve()
        data = {**data, "road": {**data["road"], "net": str(net)}}
    tr = data.get("traffic")
    if isinstance(tr, dict) and isinstance(tr.get("route_files"), list):
        files = [str(_relative_to(source, f)) if isinstance(f, str) else f for f in tr["route_files"]]
        data = {**data, "traffic": {**tr, "route_files": files}}
    try:
        cfg = ScenarioConfig.model_validate(data)
    except ValidationError as exc:
        raise validation_error(source, exc, {"driver": DRIVER_TAGS}) from None
    rc = cfg.road
    try:
        road = load_road(rc.net, rc.edge, route=rc.route, from_edge=rc.from_edge, to_edge=rc.to_edge)
    except NetError as exc:
        raise ConfigError(source, f"road.{exc.key}", str(exc)) from None
    routes = _load_routes(cfg.model_dump(mode="python"), road, source)
    road = with_approaches(road, routes.values())
    approach: dict = {}
    # The name covers what the user wrote: starts in SUMO's terms are hashed as given, never as the
    # (s_m, d_m) the loader derives from the net, whose last bits depend on the numerical packages.
    as_written = cfg
    if any(isinstance(v.start.edge, str) for v in cfg.vehicles):
        data = _resolve_sumo_starts(data, road, source, routes, approach)
        try:
            cfg = ScenarioConfig.model_validate(data)
        except ValidationError as exc:  # pragma: no cover - the resolved starts are plain numbers
            raise validation_error(source, exc, {"driver": DRIVER_TAGS}) from None
    # the drivers' settings fitted to this road (lane width, lane count, speed limit), once, here
    cfg, as_written = _fit_to_road(cfg, road), _fit_to_road(as_written, road)
    _check_against_road(cfg, road, source, routes, approach)
    payload = as_written.model_dump(mode="json")
    payload["road"]["net"] = file_sha256(road.net_path)  # content, not machine path, names the run
    for veh in [payload["ego"], *payload["humans"]]:
        if veh.get("route") is None:  # the default keeps the hashes of scenarios written before routes
            veh.pop("route", None)
    _drop_unset_new_keys(payload)
    if cfg.traffic is not None:
        payload["traffic"]["route_files"] = [file_sha256(p) for p in cfg.traffic.route_files]
    # The settings are resolved (presets expanded by the driver models); the code versions make
    # runs of other planner or solver code other runs.
    payload["code_version"] = {"planner": PLANNER_VERSION, "strategic_solver": SOLVER_VERSION}
    return Scenario(config=cfg, road=road, source=source, config_hash=stable_hash(payload),
                    vehicle_routes=routes, approach_starts=approach,
                    as_written=None if as_written is cfg else as_written)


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
