"""The additional file SUMO loads for an episode: one vType per vehicle and the route.

Every vType is deterministic (``sigma`` as configured, 0 by default; ``speedDev = 0``), carries the
vehicle's length and width, and for SUMO-driven vehicles the car-following model and LC2013
parameters of their :class:`~hgtp_sumo.config.drivers.SumoDriver` (one-to-one onto vType
attributes). Externally driven vehicles get generous acceleration and speed limits (with speed mode
0 SUMO does not apply them, and a low ``maxSpeed`` must never clip a commanded speed) but the
``decel`` of SUMO's passenger car, which is what SUMO's other cars assume of them
(:data:`EXTERNAL_DECEL_MPS2`). Pure text, no SUMO.
"""

from __future__ import annotations

import math
from pathlib import Path
from xml.sax.saxutils import quoteattr

from ..config.drivers import SumoDriver
from ..config.scenario import Scenario, VehicleConfig
from ..config.traffic import (
    BG_CAR, BG_DISTRIBUTION, BG_TRUCK, LISTED_VTYPE_PREFIX, SUMO_PASSENGER_DECEL_MPS2, BackgroundVType,
)
from ..road import Road

ROUTE_ID = "hgtp_route"

#: The deceleration [m/s^2] SUMO's cars assume of an externally driven vehicle: SUMO's passenger-car
#: default ``decel`` (the envelope's courtesy criterion assumes the same). SUMO's Krauss followers keep a gap to stop behind a leader braking at
#: ``max(their decel, the leader's apparentDecel)``, and LC2013 sizes the gap it needs in front of
#: or behind a car from that car's ``decel``; a limit of 50 m/s^2 (it is not applied in speed mode 0)
#: made Krauss cars behind the ego brake at their emergency deceleration whenever it entered their
#: lane, and let SUMO's cars cut in front of it as if it could stop at once.
EXTERNAL_DECEL_MPS2 = SUMO_PASSENGER_DECEL_MPS2
#: vType limits of externally driven vehicles (not applied in speed mode 0; see module docstring).
_EXTERNAL_LIMITS = {"accel": 50.0, "decel": EXTERNAL_DECEL_MPS2, "apparentDecel": EXTERNAL_DECEL_MPS2,
                    "emergencyDecel": 50.0, "maxSpeed": 100.0}


def vtype_id(vehicle_id: str) -> str:
    """Name of the vType of ``vehicle_id``."""
    return LISTED_VTYPE_PREFIX + vehicle_id


def vtype_attributes(vehicle: VehicleConfig, scenario: Scenario) -> dict[str, str]:
    """vType attributes of one vehicle, as SUMO strings (``repr`` of floats: exact round trip)."""
    attrs: dict[str, object] = {
        "id": vtype_id(vehicle.id),
        "length": vehicle.length_m,
        "width": vehicle.width_m,
        "speedDev": 0.0,
        "laneChangeModel": "LC2013",
    }
    drv = vehicle.driver
    if isinstance(drv, SumoDriver):
        # Desired speed = speedFactor * lane speed limit (SUMO's rule); lane 0's limit is the
        # reference, which is exact on roads whose lanes share one limit (the repo nets).
        limit = scenario.road.speed_limits_mps[0]
        factor = 1.0 if drv.desired_speed_mps is None else drv.desired_speed_mps / limit
        attrs.update(
            carFollowModel=drv.car_following_model,
            accel=drv.accel_mps2,
            decel=drv.decel_mps2,
            emergencyDecel=drv.emergency_decel_mps2,
            tau=drv.tau_s,
            minGap=drv.min_gap_m,
            maxSpeed=drv.max_speed_mps,
            speedFactor=factor,
            sigma=drv.sigma,
            lcStrategic=drv.lc_strategic,
            lcCooperative=drv.lc_cooperative,
            lcSpeedGain=drv.lc_speed_gain,
            lcKeepRight=drv.lc_keep_right,
        )
    else:
        attrs.update(_EXTERNAL_LIMITS, sigma=0.0, speedFactor=1.0)
    return {k: (repr(float(v)) if isinstance(v, float) else str(v)) for k, v in attrs.items()}


def route_id_from(k: int) -> str:
    """Id of the route made of the road's edges from edge ``k`` on (``ROUTE_ID`` for k = 0)."""
    return ROUTE_ID if k == 0 else f"{ROUTE_ID}_from{k}"


def start_edge(road: Road, s_m: float, d_m: float) -> tuple[int, int]:
    """``(index of the route edge, lane index on it)`` where a vehicle at ``(s, d)`` departs: the
    SUMO lane there, or on a junction the next edge's nearest lane."""
    edge, lane, lid = road.sumo_lane(s_m, d_m)
    if lid.startswith(":"):
        k = max(i for i, s0 in enumerate(road.edge_starts_m) if s0 <= s_m)
        k = min(k + 1, len(road.edges) - 1)
        edge, lane, _ = road.sumo_lane(road.edge_starts_m[k] + 1.0, d_m)
    return road.edges.index(edge), lane


def vehicle_route_id(vehicle_id: str) -> str:
    """Id of the route of a vehicle with its own ``route`` (from the edge it starts on)."""
    return f"{ROUTE_ID}_v_{vehicle_id}"


def departure(scenario: Scenario, vehicle: VehicleConfig) -> tuple[str, tuple[str, ...], int, float]:
    """``(route id, route edges, lane index, departPos [m])`` of ``vehicle``: SUMO departs on the
    first edge of the route, so the route runs from the edge the vehicle starts on; ``departPos`` is
    its front bumper along that edge's lane (clamped to >= 0)."""
    road = scenario.road
    vr = scenario.vehicle_routes.get(vehicle.id)
    off = scenario.approach_starts.get(vehicle.id)
    half = 0.5 * float(vehicle.length_m)
    if off is not None:
        return vehicle_route_id(vehicle.id), vr.tail_from(off.edge), off.lane, off.pos_m + half
    s, d = scenario.start_s(vehicle), scenario.start_d(vehicle)
    front_s = min(max(s + half * math.cos(scenario.start_heading(vehicle)), 0.0), road.length_m)
    if road.is_straight:
        return ROUTE_ID, road.edges, max(road.lane_of(d), 0), front_s
    k, lane = start_edge(road, s, d)
    pos = max(front_s - road.edge_starts_m[k], 0.0)
    if vr is not None:
        return vehicle_route_id(vehicle.id), vr.tail_from(road.edges[k]), lane, pos
    return route_id_from(k), road.edges[k:], lane, pos


def additional_xml(scenario: Scenario) -> str:
    """Text of the additional (route) file: all vTypes and the road's route (one edge on the
    straight road), plus the route's tails for vehicles that start on a later edge."""
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', "<routes>"]
    for v in scenario.config.vehicles:
        attrs = " ".join(f"{k}={quoteattr(val)}" for k, val in vtype_attributes(v, scenario).items())
        lines.append(f"    <vType {attrs}/>")
    road = scenario.road
    lines.append(f"    <route id={quoteattr(ROUTE_ID)} edges={quoteattr(' '.join(road.edges))}/>")
    written = {ROUTE_ID}
    for v in scenario.config.vehicles:
        rid, edges, _, _ = departure(scenario, v)
        if rid not in written:
            written.add(rid)
            lines.append(f"    <route id={quoteattr(rid)} edges={quoteattr(' '.join(edges))}/>")
    if scenario.config.traffic is not None:
        lines += background_xml(scenario)
    lines.append("</routes>")
    return "\n".join(lines) + "\n"


def background_vtype_attributes(vt: BackgroundVType, vtype: str, scenario: Scenario) -> dict[str, str]:
    """vType attributes of a background vehicle class: SUMO's car-following and LC2013 parameters,
    the desired speed as ``speedFactor="normc(mean, dev, lo, hi)"`` relative to lane 0's limit
    (cut at +-2 deviations, SUMO draws it per vehicle with the scenario's seed); a deviation of 0
    gives every vehicle exactly the mean (``speedDev="0"``)."""
    limit = scenario.road.speed_limits_mps[0]
    mean, dev = vt.desired_speed_mps / limit, vt.desired_speed_dev_mps / limit
    lo, hi = max(mean - 2.0 * dev, 0.05), mean + 2.0 * dev
    attrs: dict[str, object] = {
        "id": vtype, "length": vt.length_m, "width": vt.width_m, "laneChangeModel": "LC2013",
        "carFollowModel": vt.car_following_model, "accel": vt.accel_mps2, "decel": vt.decel_mps2,
        "emergencyDecel": vt.emergency_decel_mps2, "tau": vt.tau_s, "minGap": vt.min_gap_m,
        "maxSpeed": vt.max_speed_mps, "sigma": vt.sigma,
        "speedFactor": f"normc({mean!r},{dev!r},{lo!r},{hi!r})" if dev > 0 else mean,
        "lcStrategic": vt.lc_strategic, "lcCooperative": vt.lc_cooperative,
        "lcSpeedGain": vt.lc_speed_gain, "lcKeepRight": vt.lc_keep_right,
    }
    if dev <= 0:  # one desired speed: a plain speedFactor alone would get SUMO's default speedDev (0.1)
        attrs["speedDev"] = 0.0
    return {k: (repr(float(v)) if isinstance(v, float) else str(v)) for k, v in attrs.items()}


def flow_ids(scenario: Scenario) -> list[tuple[str, object, int | None]]:
    """``(SUMO flow id, FlowConfig, lane or None)`` of every flow SUMO gets: one per listed lane
    (``<id>_l<lane>``) or one per flow without lanes (``<id>``)."""
    tr = scenario.config.traffic
    out = []
    for fl in tr.flows if tr is not None else ():
        if fl.lanes is None:
            out.append((fl.id, fl, None))
        else:
            out += [(f"{fl.id}_l{lane}", fl, lane) for lane in fl.lanes]
    return out


def flow_vtype_distribution(flow_id: str) -> str:
    """The SUMO vTypeDistribution of a flow with classes of its own (``FlowConfig.own_vtypes``);
    ``.`` cannot be in a flow id, so these never clash with each other or the shared ones."""
    return f"{BG_DISTRIBUTION}.{flow_id}"


def _distribution(dist: str, car, truck, share: float, scenario: Scenario) -> list[str]:
    lines = [f"    <vTypeDistribution id={quoteattr(dist)}>"]
    shared = dist == BG_DISTRIBUTION
    for vtype, vt, p in ((BG_CAR if shared else f"{dist}.car", car, 1.0 - share),
                         (BG_TRUCK if shared else f"{dist}.truck", truck, share)):
        if p <= 0.0:
            continue
        attrs = " ".join(f"{k}={quoteattr(val)}" for k, val in background_vtype_attributes(vt, vtype, scenario).items())
        lines.append(f"        <vType {attrs} probability={quoteattr(repr(float(p)))}/>")
    lines.append("    </vTypeDistribution>")
    return lines


def background_xml(scenario: Scenario) -> list[str]:
    """Lines of the background traffic: the car/truck vTypes in a distribution (probabilities
    ``1 - truck_share`` / ``truck_share``), one per flow with classes of its own, one route per
    flow on a route (flows given by ``from_edge``/``to_edge`` are routed by SUMO, checked at load)
    and the flows themselves."""
    tr = scenario.config.traffic
    cfg = scenario.config
    lines = _distribution(BG_DISTRIBUTION, tr.car, tr.truck, tr.truck_share, scenario)
    for fl in tr.flows:
        if fl.own_vtypes:
            lines += _distribution(flow_vtype_distribution(fl.id), fl.car or tr.car, fl.truck or tr.truck,
                                   tr.truck_share if fl.truck_share is None else fl.truck_share, scenario)
    end = tr.warmup_s + cfg.simulation.duration_s + 10.0
    for fl in tr.flows:
        if fl.from_edge is None:
            edges = fl.route if fl.route is not None else scenario.road.edges
            lines.append(f"    <route id={quoteattr('hgtp_bg_route_' + fl.id)} edges={quoteattr(' '.join(edges))}/>")
    for fid, fl, lane in flow_ids(scenario):
        rate = fl.vehs_per_hour / 3600.0
        how = f'period="exp({rate!r})"' if tr.arrival == "poisson" else f'vehsPerHour="{fl.vehs_per_hour!r}"'
        way = (f"from={quoteattr(fl.from_edge)} to={quoteattr(fl.to_edge)}" if fl.from_edge is not None
               else f"route={quoteattr('hgtp_bg_route_' + fl.id)}")
        vtype = flow_vtype_distribution(fl.id) if fl.own_vtypes else BG_DISTRIBUTION
        lines.append(
            f"    <flow id={quoteattr(fid)} type={quoteattr(vtype)} {way} "
            f'begin="{fl.begin_s!r}" end="{end!r}" {how} departLane="{"best" if lane is None else lane}" '
            f'departSpeed="{tr.depart_speed}" departPos="base"/>'
        )
    return lines


#: SUMO's default ``carFollowModel`` and IDM ``delta`` (vType attributes left unset).
SUMO_DEFAULT_CF_MODEL = "Krauss"
SUMO_DEFAULT_IDM_DELTA = 4.0


#: Car-following models the courtesy kernels know (:mod:`hgtp_sumo.safety.courtesy`); a background
#: car of another model (W99, ACC, CACC, ...) is not checked, and the traffic observer says so.
COURTESY_MODELS = frozenset({"IDM", "EIDM", "Krauss"})


def vtype_car_following(el) -> tuple[str, float]:
    """``(carFollowModel, delta)`` of one ``<vType>`` element (``xml.etree`` element) in either of
    SUMO's forms: the ``carFollowModel="..."`` attribute, or a nested ``<carFollowing-<Model> .../>``
    element (taken when both are given -- not checked against SUMO's own precedence; its
    parameters, e.g. ``delta``, override the vType's own).
    Unset: SUMO's defaults (Krauss, delta 4)."""
    model = el.get("carFollowModel", SUMO_DEFAULT_CF_MODEL)
    delta = el.get("delta")
    for child in el:
        tag = child.tag if isinstance(child.tag, str) else ""
        if tag.startswith("carFollowing-"):
            model = tag[len("carFollowing-"):]
            delta = child.get("delta", delta)
    return model, float(SUMO_DEFAULT_IDM_DELTA if delta is None else delta)


def car_following_models(scenario: Scenario) -> dict[str, tuple[str, float]]:
    """``vType id -> (carFollowModel, delta)`` of the background vTypes: ours (``traffic.car`` /
    ``traffic.truck``, and a flow's own ``car``/``truck``) and the ``<vType>`` elements of the user's
    route files (attribute or nested ``<carFollowing-...>`` form, :func:`vtype_car_following`;
    unset attributes take SUMO's defaults, SUMO's own ``DEFAULT_VEHTYPE`` is Krauss). The other
    parameters are read from SUMO per vehicle (``sim/traffic.py``); SUMO has no getter for the
    model's name, hence this map. Pure parsing, no SUMO."""
    tr = scenario.config.traffic
    out: dict[str, tuple[str, float]] = {"DEFAULT_VEHTYPE": (SUMO_DEFAULT_CF_MODEL, SUMO_DEFAULT_IDM_DELTA)}
    if tr is None:
        return out
    out[BG_CAR] = (tr.car.car_following_model, SUMO_DEFAULT_IDM_DELTA)
    out[BG_TRUCK] = (tr.truck.car_following_model, SUMO_DEFAULT_IDM_DELTA)
    for fl in tr.flows:  # flows with classes of their own (the ids of _distribution)
        if fl.own_vtypes:
            dist = flow_vtype_distribution(fl.id)
            out[f"{dist}.car"] = ((fl.car or tr.car).car_following_model, SUMO_DEFAULT_IDM_DELTA)
            out[f"{dist}.truck"] = ((fl.truck or tr.truck).car_following_model, SUMO_DEFAULT_IDM_DELTA)
    out.update(route_file_car_following(tr.route_files))
    return out


def car_following_of(vehicle_api, vid: str, models: dict[str, tuple[str, float]], speed_limit_mps: float):
    """``(CarFollowing or None, model name or None)`` of the SUMO vehicle ``vid``: its vType's model
    from ``models`` (:func:`car_following_models` / :func:`route_file_car_following`; a vType SUMO
    cloned for one vehicle, ``<type>@<vehicle>``, keeps its model), the parameters from SUMO's
    getters (``vehicle_api``: libsumo's or TraCI's ``vehicle``). None when the vType is not in
    ``models`` or its model is not one of :data:`COURTESY_MODELS` (the name is returned then, for
    the caller to count)."""
    from ..types import CarFollowing

    vtype = vehicle_api.getTypeID(vid)
    model = models.get(vtype)
    if model is None:
        model = models.get(vtype.split("@", 1)[0])
    if model is None:
        return None, None
    if model[0] not in COURTESY_MODELS:
        return None, model[0]
    desired = min(vehicle_api.getMaxSpeed(vid), vehicle_api.getSpeedFactor(vid) * speed_limit_mps)
    return CarFollowing(model[0], float(vehicle_api.getAccel(vid)), float(vehicle_api.getDecel(vid)),
                        float(vehicle_api.getEmergencyDecel(vid)), float(vehicle_api.getTau(vid)),
                        float(vehicle_api.getMinGap(vid)), float(desired), float(model[1])), model[0]


def route_file_car_following(paths) -> dict[str, tuple[str, float]]:
    """``vType id -> (carFollowModel, delta)`` of every ``<vType>`` in the route/additional files
    ``paths`` (:func:`vtype_car_following`; plain or gzipped); files that do not parse are skipped
    (the caller checks them). Pure parsing, no SUMO."""
    import xml.etree.ElementTree as ET

    from ..config.sumocfg import read_xml_tree

    out: dict[str, tuple[str, float]] = {}
    for path in paths:
        try:
            root = read_xml_tree(Path(path)).getroot()  # plain or gzipped, as SUMO reads them
        except (OSError, ET.ParseError):
            continue
        for el in root.iter("vType"):
            vid = el.get("id")
            if vid:
                out[vid] = vtype_car_following(el)
    return out
