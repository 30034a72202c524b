"""``hgtp-sumo export SCENARIO.yaml DIR``: a scenario as plain SUMO files (what ``attach`` takes).

Writes into ``DIR``:

- ``<name>.net.xml`` -- a copy of the scenario's net;
- ``<name>.rou.xml`` -- the vTypes (exactly those of a run, :mod:`hgtp_sumo.sim.vtypes`), the road's
  route, and one ``<vehicle>`` per car departing at 0 s where the run inserts it
  (``departEdge``, lane, front position, speed; ``insertionChecks="none"``: a run forces the start poses, SUMO's
  checks would hold back a car inserted closer to its follower than a safe gap);
- ``<name>.sumocfg`` -- net + routes, begin 0, end = duration + one step (the run's insertion
  step), step length, seed, the lane-change duration, and the safety options a run uses;
- ``<name>.controller.yaml`` -- the ego's driver and safety settings (``attach --config``).

In the exported simulation every car but the ego is SUMO's: a human with a ``sumo`` driver keeps its
vType; one driven by a model of ours (``optimizer``, ``scripted``, ...) cannot be written as SUMO
files and gets a plain deterministic Krauss vType of its size (listed in :attr:`Export.notes`). A
``sumo`` driver with ``lane_changing: false`` gets ``lcStrategic=-1 lcSpeedGain=0 lcKeepRight=0``
(a run sets TraCI's lane-change mode 0 instead). Pure text and a file copy, no SUMO.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

import yaml

from .config.drivers import SumoDriver
from .config.scenario import Scenario
from .outputs import write_text_atomic


@dataclass(frozen=True)
class Export:
    """The files written and what could not be carried over."""

    sumocfg: Path
    routes: Path
    net: Path
    controller: Path
    notes: tuple[str, ...] = field(default_factory=tuple)


def _attrs(d: dict[str, str]) -> str:
    return " ".join(f"{k}={quoteattr(v)}" for k, v in d.items())


def _departure(scenario: Scenario, v) -> tuple[int, int, float]:
    """``(index of the departure edge in the route, lane index, front position on that edge)`` as a
    run inserts ``v``."""
    from .sim.vtypes import start_edge

    road = scenario.road
    s, d, psi = v.start.s_m, scenario.start_d(v), v.start.heading_rad
    front_s = min(max(s + 0.5 * v.length_m * math.cos(psi), 0.0), road.length_m)
    if road.line is None:
        return 0, max(road.lane_of(d), 0), front_s
    k, lane = start_edge(road, s, d)
    return k, lane, max(front_s - road.edge_starts_m[k], 0.0)


def routes_xml(scenario: Scenario) -> tuple[str, list[str]]:
    """Text of the route file and the notes on what was approximated."""
    from .sim.vtypes import ROUTE_ID, vtype_attributes, vtype_id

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
        k, lane, pos = _departure(scenario, v)
        # every car on the whole route (the ego's SUMO route is the road attach builds its frame
        # from), departing on the edge the run inserts it on
        lines.append("    <vehicle " + _attrs({
            "id": v.id, "type": vtype_id(v.id), "route": ROUTE_ID, "departEdge": str(k), "depart": "0.00",
            "departLane": str(lane),
            "departPos": repr(float(pos)), "departSpeed": repr(float(v.start.speed_mps)),
            # a run forces every car onto its start pose; SUMO's insertion checks would hold back a
            # car whose follower is closer than its safe gap
            "insertionChecks": "none",
        }) + "/>")
    lines.append("</routes>")
    if any(abs(v.start.heading_rad) > 0.0 for v in cfg.vehicles):
        notes.append("initial headings are not carried over (SUMO departs along the lane)")
    if any(abs(scenario.start_d(v) - _lane_centre(scenario, v)) > 1e-6 for v in cfg.vehicles):
        notes.append("starts off a lane centre are not carried over (SUMO departs on the lane centre)")
    if getattr(cfg, "traffic", None) is not None:
        notes.append("the traffic: section (background flows) is not written; add your own flows to the route file")
    if cfg.simulation.sumo.extra_args:
        notes.append(f"simulation.sumo.extra_args {list(cfg.simulation.sumo.extra_args)} are not written")
    return "\n".join(lines) + "\n", notes


def _lane_centre(scenario: Scenario, v) -> float:
    here = scenario.road.lanes_at(v.start.s_m)
    d = scenario.start_d(v)
    return float(here.centers_m[max(min(here.lane_of(d), here.n_lanes - 1), 0)])


def sumocfg_xml(scenario: Scenario, net_name: str, routes_name: str) -> str:
    """Text of the ``.sumocfg``: the run's net, routes, times and the options it sets itself."""
    sim = scenario.config.simulation
    dt = float(sim.step_s)
    end = round(sim.duration_s / dt) * dt + dt  # the run's last row is one insertion step later
    v = quoteattr
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f"<!-- exported by hgtp-sumo from {scenario.source.name} (config hash {scenario.config_hash}) -->\n"
        "<configuration>\n"
        f"    <input>\n        <net-file value={v(net_name)}/>\n        <route-files value={v(routes_name)}/>\n    </input>\n"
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
    """The ego's driver and safety settings as a controller YAML (``attach --config``)."""
    cfg = scenario.config
    data = {"driver": cfg.ego.driver.model_dump(mode="json"), "safety": cfg.safety.model_dump(mode="json"),
            "end_margin_m": float(cfg.simulation.end_margin_m), "seed": int(cfg.simulation.seed),
            "outputs": {"plot": bool(cfg.outputs.plot)}}
    return f"# the ego of {scenario.source.name}: hgtp-sumo attach <cfg> --ego {cfg.ego.id} --config <this file>\n" + \
        yaml.safe_dump(data, sort_keys=False)


def _check_exportable(scenario: Scenario) -> None:
    """Refuse, before anything is written, what the export cannot write faithfully: a vehicle on
    its own route (an on-ramp car) or started in SUMO's terms off the road's route."""
    from .config.base import ConfigError

    for i, v in enumerate(scenario.config.vehicles):
        key = "ego" if v.id == scenario.config.ego.id else f"humans.{i - 1}"
        if v.id in scenario.vehicle_routes or v.id in scenario.approach_starts or v.start.s_m is None:
            raise ConfigError(scenario.source, f"{key}.route",
                              f"export writes every car on the road's route from a start at s_m; '{v.id}' has "
                              "its own route or a start in SUMO's terms, which export does not support yet")


def export_scenario(scenario: Scenario, out_dir: str | Path) -> Export:
    """Write the scenario's SUMO files into ``out_dir`` (see the module docstring); a
    :class:`~hgtp_sumo.config.base.ConfigError` before anything is written when a vehicle has its
    own route or a start in SUMO's terms."""
    _check_exportable(scenario)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    name = scenario.config.name
    net = out / f"{name}.net.xml"
    if Path(scenario.road.net_path).resolve() != net.resolve():
        shutil.copyfile(scenario.road.net_path, net)
    routes_text, notes = routes_xml(scenario)
    routes = out / f"{name}.rou.xml"
    write_text_atomic(routes, routes_text)
    cfg = out / f"{name}.sumocfg"
    write_text_atomic(cfg, sumocfg_xml(scenario, net.name, routes.name))
    ctl = out / f"{name}.controller.yaml"
    write_text_atomic(ctl, controller_yaml(scenario))
    return Export(cfg, routes, net, ctl, tuple(notes))
