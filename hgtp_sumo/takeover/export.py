"""``hgtp-sumo export SCENARIO.yaml DIR``: a scenario as plain SUMO files (what ``attach`` takes).

Writes into ``DIR``:

- ``<name>.net.xml`` -- a copy of the scenario's net;
- ``<name>.rou.xml`` -- the vTypes (exactly those of a run, :mod:`hgtp_sumo.sim.vtypes`), the road's
  route, each vehicle's own route (an on-ramp car), the ``traffic:`` section's background vTypes,
  routes and flows (the run's own text, :func:`hgtp_sumo.sim.vtypes.background_xml`), and one
  ``<vehicle>`` per listed car departing where the run inserts it, at the run's insertion time
  (0 s, or ``traffic.warmup_s``): ``departEdge``, lane, speed, ``insertionChecks="none"`` (a run
  forces the start poses; SUMO's checks would hold back a car inserted closer to its follower than
  a safe gap), and the position (below);
- copies of ``traffic.route_files`` (the user's own routes a run loads);
- ``<name>.sumocfg`` -- net + routes, begin 0, end = insertion time + duration + one step (the
  run's last row), step length, seed, the lane-change duration, and the safety options a run uses;
- ``<name>.controller.yaml`` -- the ego's driver, safety and observation settings (``attach --config``).

*Where a car departs.* A run adds every car and then forces its exact pose with ``moveToXY``: the
centre at ``(s, d)`` of the road frame, heading ``psi`` from the frame's direction. SUMO departs a
car with its front bumper at ``departPos`` along its lane's polyline, ``departPosLat`` beside it,
heading along the lane. On a route road the export therefore writes the point where the run puts
the front bumper, projected onto the SUMO lane (offset along the lane's shape, scaled to its length
as SUMO does, and the signed lateral offset): SUMO then puts the front bumper exactly there
(checked: 1e-15 m). What cannot be written is the heading: SUMO heads a departing car along the
chord of its lane's polyline from its back to its front, a run along the smoothed reference
line's tangent -- on the S-bend (``curved2``) 3.5e-4 rad at some starts, at most 7.6e-3 rad
(0.44 deg, 1.7 cm across at the centre) near the inflection. So ``attach`` on an exported curved
scenario differs from the run in the first row (the ego's first observed pose is SUMO's
departure; the humans' first row too) and by what the planner makes of it after, not bit for
bit; on the straight net it is bit-identical. A start in SUMO's terms (``{edge, lane, pos_m}``, an on-ramp)
is projected the same way onto its lane (a run places it through the road frame too).

In the exported simulation every car but the ego is SUMO's: a human with a ``sumo`` driver keeps its
vType; one driven by a model of ours (``optimizer``, ``scripted``, ...) cannot be written as SUMO
files and gets a plain deterministic Krauss vType of its size (listed in :attr:`Export.notes`). A
``sumo`` driver with ``lane_changing: false`` gets ``lcStrategic=-1 lcSpeedGain=0 lcKeepRight=0``
(a run sets TraCI's lane-change mode 0 instead). Also noted: initial headings, the run's clearing
of background cars from the listed cars' insertion zones, ``faults``, ``extra_args``. Pure text and file
copies (sumolib reads the net's lane shapes), no SUMO.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

import yaml

from ..config.drivers import SumoDriver
from ..config.scenario import Scenario
from ..runner.run_folder import write_text_atomic


@dataclass(frozen=True)
class Export:
    """The files written and what could not be carried over."""

    sumocfg: Path
    routes: Path
    net: Path
    controller: Path
    notes: tuple[str, ...] = field(default_factory=tuple)
    #: Copies of the scenario's ``traffic.route_files``, in the order the run loads them.
    route_files: tuple[Path, ...] = ()


@dataclass(frozen=True)
class Departure:
    """Where and how SUMO departs one listed car: ``route`` (its route id), ``edge_index`` into
    that route, ``lane`` (index on that edge), ``pos_m`` (front bumper along the lane, SUMO's
    lane-length units), ``pos_lat_m`` (lateral offset of the front bumper from the lane centre,
    + left)."""

    route: str
    edge_index: int
    lane: int
    pos_m: float
    pos_lat_m: float


def _attrs(d: dict[str, str]) -> str:
    return " ".join(f"{k}={quoteattr(v)}" for k, v in d.items())


class _LaneShapes:
    """SUMO lane shapes and lengths of a net, read once (sumolib)."""

    def __init__(self, net_path: Path):
        self.path = net_path
        self._net = None

    def get(self, lane_id: str) -> tuple[list, float]:
        if self._net is None:
            import sumolib

            self._net = sumolib.net.readNet(str(self.path))
        lane = self._net.getLane(lane_id)
        return lane.getShape(), float(lane.getLength())


def _on_lane(shapes: _LaneShapes, lane_id: str, x: float, y: float) -> tuple[float, float]:
    """``(pos, lat)`` of the point ``(x, y)`` on SUMO lane ``lane_id``: SUMO's lane position (the
    offset along the shape of the nearest point, times length / shape length) and the signed
    distance from the lane's centre line (+ left); lat 0 where the point lies beyond the lane's ends."""
    from sumolib import geomhelper as g

    shape, length = shapes.get(lane_id)
    off, _ = g.polygonOffsetAndDistanceToPoint((x, y), shape)
    total = g.polyLength(shape)
    pos = off * (length / total) if total > 0.0 else 0.0
    if not 0.0 < off < total:
        return min(max(pos, 0.0), length), 0.0
    px, py = g.positionAtShapeOffset(shape, off)
    ang = g.rotationAtShapeOffset(shape, off)  # CCW from +x [rad]
    return pos, -(x - px) * math.sin(ang) + (y - py) * math.cos(ang)


def departure(scenario: Scenario, v, shapes: _LaneShapes) -> Departure:
    """Where the run inserts ``v``, in SUMO's departure terms (module docstring)."""
    from ..sim.vtypes import ROUTE_ID, start_edge, vehicle_route_id

    road = scenario.road
    vr = scenario.vehicle_routes.get(v.id)
    half = 0.5 * float(v.length_m)
    s, d, psi = scenario.start_s(v), scenario.start_d(v), scenario.start_heading(v)
    if road.line is None:
        lane = max(road.lane_of(d), 0)
        front_s = min(max(s + half * math.cos(psi), 0.0), road.length_m)
        return Departure(ROUTE_ID, 0, lane, front_s, d + half * math.sin(psi) - road.lane_centers_m[lane])
    off = scenario.approach_starts.get(v.id)
    if off is not None:  # a start in SUMO's terms: on that lane of its approach
        edge, lane = off.edge, off.lane
    else:
        # the edge of the front bumper (SUMO departs a car by its front), which lies on the next
        # edge when the centre is within half a length of an edge's end (curved2's 50 m edges)
        k, lane = start_edge(road, s + half * math.cos(psi), d + half * math.sin(psi))
        edge = road.edges[k]
    # the front bumper where the run's moveToXY puts it (SumoSession._to_sumo), onto the lane
    xc, yc, th = road.line.xy1(s, d)
    phi = th + psi
    pos, lat = _on_lane(shapes, f"{edge}_{lane}", xc + half * math.cos(phi), yc + half * math.sin(phi))
    if vr is not None:
        return Departure(vehicle_route_id(v.id), vr.edges.index(edge), lane, pos, lat)
    return Departure(ROUTE_ID, road.edges.index(edge), lane, pos, lat)


def insertion_time_s(scenario: Scenario) -> float:
    """When the run inserts the listed cars [s of SUMO time]: after the traffic's warm-up."""
    tr = scenario.config.traffic
    return float(tr.warmup_s) if tr is not None else 0.0


def routes_xml(scenario: Scenario, shapes: _LaneShapes | None = None) -> tuple[str, list[str]]:
    """Text of the route file and the notes on what was approximated."""
    from ..sim.vtypes import ROUTE_ID, background_xml, vehicle_route_id, vtype_attributes, vtype_id

    shapes = shapes or _LaneShapes(Path(scenario.road.net_path))
    notes: list[str] = []
    cfg = scenario.config
    road = scenario.road
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', "<routes>"]
    for v in cfg.vehicles:
        attrs = vtype_attributes(v, scenario)
        drv = v.driver
        if v.id != cfg.ego.id and not isinstance(drv, SumoDriver):
            attrs = {"id": vtype_id(v.id), "length": repr(float(v.length_m)), "width": repr(float(v.width_m)),
                     "carFollowModel": "Krauss", "sigma": "0.0", "speedDev": "0.0", "laneChangeModel": "LC2013"}
            notes.append(f"'{v.id}' ({drv.type}) is driven by SUMO's Krauss model in the export")
        elif isinstance(drv, SumoDriver) and not drv.lane_changing:
            attrs = {**attrs, "lcStrategic": "-1", "lcSpeedGain": "0", "lcKeepRight": "0"}
            notes.append(f"'{v.id}': lane_changing false written as lcStrategic=-1, lcSpeedGain=0, lcKeepRight=0")
        lines.append(f"    <vType {_attrs(attrs)}/>")
    lines.append(f"    <route id={quoteattr(ROUTE_ID)} edges={quoteattr(' '.join(road.edges))}/>")
    for v in cfg.vehicles:
        vr = scenario.vehicle_routes.get(v.id)
        if vr is not None:  # the whole route: attach builds the ego's frame from its SUMO route
            lines.append(f"    <route id={quoteattr(vehicle_route_id(v.id))} edges={quoteattr(' '.join(vr.edges))}/>")
    if cfg.traffic is not None and cfg.traffic.flows:
        # flows first: SUMO loads a route file's departures in time order (flows begin at 0)
        lines += background_xml(scenario)
    t0 = insertion_time_s(scenario)
    for v in cfg.vehicles:
        dep = departure(scenario, v, shapes)
        attrs = {
            "id": v.id, "type": vtype_id(v.id), "route": dep.route, "departEdge": str(dep.edge_index),
            "depart": repr(t0), "departLane": str(dep.lane), "departPos": repr(float(dep.pos_m)),
        }
        if abs(dep.pos_lat_m) > 1e-9:  # (a centred start: SUMO's default)
            attrs["departPosLat"] = repr(float(dep.pos_lat_m))
        attrs["departSpeed"] = repr(float(v.start.speed_mps))
        # a run forces every car onto its start pose; SUMO's insertion checks would hold back a
        # car whose follower is closer than its safe gap
        attrs["insertionChecks"] = "none"
        lines.append("    <vehicle " + _attrs(attrs) + "/>")
    lines.append("</routes>")
    if any(abs(scenario.start_heading(v)) > 0.0 for v in cfg.vehicles if v.id not in scenario.approach_starts):
        notes.append("initial headings are not carried over (SUMO departs along the lane)")
    tr = cfg.traffic
    if tr is not None and tr.warmup_s > 0.0:
        notes.append(f"a run removes background cars from the listed cars' insertion zones at {tr.warmup_s:g} s; "
                     "the export inserts them regardless (insertionChecks none)")
    if cfg.faults:
        notes.append(f"faults ({', '.join(f.kind for f in cfg.faults)}) are not written (they are injected by a run)")
    if cfg.simulation.sumo.extra_args:
        notes.append(f"simulation.sumo.extra_args {list(cfg.simulation.sumo.extra_args)} are not written")
    return "\n".join(lines) + "\n", notes


def sumocfg_xml(scenario: Scenario, net_name: str, routes_name: str | list[str]) -> str:
    """Text of the ``.sumocfg``: the run's net, routes, times and the options it sets itself."""
    sim = scenario.config.simulation
    dt = float(sim.step_s)
    # the run's last row is one insertion step after the listed cars' insertion + the duration
    end = insertion_time_s(scenario) + round(sim.duration_s / dt) * dt + dt
    routes = routes_name if isinstance(routes_name, str) else ",".join(routes_name)
    v = quoteattr
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f"<!-- exported by hgtp-sumo from {scenario.source.name} (config hash {scenario.config_hash}) -->\n"
        "<configuration>\n"
        f"    <input>\n        <net-file value={v(net_name)}/>\n        <route-files value={v(routes)}/>\n    </input>\n"
        f"    <time>\n        <begin value=\"0\"/>\n        <end value={v(repr(round(end, 9)))}/>\n"
        f"        <step-length value={v(repr(dt))}/>\n    </time>\n"
        "    <processing>\n"
        f"        <lanechange.duration value={v(repr(float(sim.sumo.lanechange_duration_s)))}/>\n"
        "        <collision.action value=\"warn\"/>\n        <collision.mingap-factor value=\"0\"/>\n"
        "        <collision.check-junctions value=\"true\"/>\n        <time-to-teleport value=\"-1\"/>\n"
        "    </processing>\n"
        f"    <random_number>\n        <seed value={v(str(sim.seed))}/>\n    </random_number>\n"
        "</configuration>\n"
    )


def controller_yaml(scenario: Scenario) -> str:
    """The ego's driver, safety and observation settings as a controller YAML (``attach --config``)."""
    cfg = scenario.config
    data = {"driver": cfg.ego.driver.model_dump(mode="json"), "safety": cfg.safety.model_dump(mode="json"),
            "plan_within_envelope": False, "end_margin_m": float(cfg.simulation.end_margin_m), "seed": int(cfg.simulation.seed),
            "outputs": {"plot": bool(cfg.outputs.plot)}}
    if cfg.traffic is not None:
        data["observe_radius_m"] = float(cfg.traffic.observe_radius_m)
    return f"# the ego of {scenario.source.name}: hgtp-sumo attach <cfg> --ego {cfg.ego.id} --config <this file>\n" + \
        yaml.safe_dump(data, sort_keys=False)


def export_scenario(scenario: Scenario, out_dir: str | Path) -> Export:
    """Write the scenario's SUMO files into ``out_dir`` (see the module docstring)."""
    out = Path(out_dir)
    name = scenario.config.name
    net = out / f"{name}.net.xml"
    routes_text, notes = routes_xml(scenario)  # before anything is written: it reads the net
    out.mkdir(parents=True, exist_ok=True)
    if Path(scenario.road.net_path).resolve() != net.resolve():
        shutil.copyfile(scenario.road.net_path, net)
    routes = out / f"{name}.rou.xml"
    write_text_atomic(routes, routes_text)
    user: list[Path] = []
    tr = scenario.config.traffic
    for p in (tr.route_files if tr is not None else ()):
        src = Path(p)
        dst = out / f"{name}.user{len(user)}.{src.name}"
        shutil.copyfile(src, dst)
        user.append(dst)
    cfg = out / f"{name}.sumocfg"
    write_text_atomic(cfg, sumocfg_xml(scenario, net.name, [routes.name, *(p.name for p in user)]))
    ctl = out / f"{name}.controller.yaml"
    write_text_atomic(ctl, controller_yaml(scenario))
    return Export(cfg, routes, net, ctl, tuple(notes), tuple(user))
