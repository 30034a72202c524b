"""The ``traffic:`` section: background vehicles driven by SUMO around the scenario's own cars.

Background traffic comes from SUMO *flows* that this section describes and/or from the user's own
route files (``route_files``, SUMO ``.rou.xml``, paths relative to the scenario file). Every
background vehicle is driven by SUMO's own car-following and lane-change models; the scenario's
listed vehicles (ego, humans) are inserted after ``warmup_s`` seconds of traffic, so the ego starts
in steady traffic.

```yaml
traffic:
  warmup_s: 120                 # SUMO runs the traffic alone this long before the ego appears
  observe_radius_m: 150         # the ego observes every vehicle within this distance along the road
  flows:
    - {id: main, vehs_per_hour: 1500, lanes: [0, 1]}   # per lane when lanes are listed
    - {id: slow, vehs_per_hour: 300, lanes: [0], truck_share: 0.5,
       car: {desired_speed_mps: 25.0}}                  # this flow's own classes (over the section's)
    - {id: ramp, vehs_per_hour: 400, from_edge: ramp, to_edge: main2}   # routed from/to edges
  arrival: poisson              # or regular (equal headways)
  truck_share: 0.2              # fraction of trucks among the flows' vehicles
  car: {desired_speed_mps: 30.0, desired_speed_dev_mps: 2.0}          # + any SUMO vType key below
  truck: {desired_speed_mps: 23.0, length_m: 12.0, width_m: 2.5, max_speed_mps: 25.0}
  route_files: [my.rou.xml]     # the user's own SUMO routes (vTypes, vehicles, flows), checked at load
```

Randomness (arrival times, desired speeds, car/truck draws) is SUMO's, seeded by
``simulation.seed``: the same scenario and seed give the same traffic.

Insertion of the listed vehicles into running traffic: SUMO places nothing on top of another car,
and a plain ``add`` at an unsafe gap may never appear (docs/sumo.md, 'Insertion'). So at the end of the warm-up
every background vehicle whose footprint comes within the *insertion zone* of a listed vehicle is
removed (``insertion.headway_s`` of its start speed, at least ``insertion.min_gap_m``, ahead of its
front and behind its rear, in the lateral band it occupies), and the listed vehicles are placed
exactly at their starts. The removed ids are recorded (an ``insertion_clear`` event).

Each flow enters at the start of its ``route`` (edge ids), or of the shortest path
``from_edge`` -> ``to_edge`` (resolved and checked at load, as ``road.from_edge``/``to_edge``), or
of the scenario's road. A flow may bring its own ``car``/``truck`` parameters and
``truck_share``: its keys override the section's ``car``/``truck`` (resolved at load, so the
resolved config lists every parameter of each flow's classes) and SUMO gets a vType distribution
for that flow; flows without them share the section's.

Distances are SI; the vType parameters map one-to-one onto SUMO's (``accel_mps2`` -> ``accel``,
``tau_s`` -> ``tau``, ``lc_speed_gain`` -> ``lcSpeedGain``, ...).
"""

from __future__ import annotations

import re
from typing import Literal

from pydantic import Field, field_validator, model_validator

from .base import Seq, Strict

#: SUMO vType ids of the background flows: a distribution of the car and truck types.
BG_DISTRIBUTION, BG_CAR, BG_TRUCK = "hgtp_bg", "hgtp_bg_car", "hgtp_bg_truck"
BACKGROUND_VTYPES: tuple[str, ...] = (BG_DISTRIBUTION, BG_CAR, BG_TRUCK)
#: The vType of a listed vehicle ``v`` is ``LISTED_VTYPE_PREFIX + v`` (sim/vtypes.py).
LISTED_VTYPE_PREFIX = "vt_"
#: SUMO's passenger-car ``decel`` [m/s^2]: what SUMO's cars assume of a car this project drives
#: (``sim/vtypes.py`` gives the externally driven vehicles this ``decel`` and ``apparentDecel``;
#: the safety envelope's courtesy criterion assumes the same).
SUMO_PASSENGER_DECEL_MPS2 = 4.5

_FLOW_ID_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_-]{0,31}$")


class BackgroundVType(Strict):
    """One class of background vehicle (a SUMO vType). ``desired_speed_mps`` is the mean of a
    normal distribution of desired speeds with standard deviation ``desired_speed_dev_mps``, cut
    at +-2 deviations (SUMO's ``speedFactor="normc(...)"`` relative to the lane's limit)."""

    length_m: float = Field(default=4.5, ge=1.0, le=25.0)
    width_m: float = Field(default=1.8, ge=0.5, le=4.0)
    car_following_model: Literal["Krauss", "IDM", "EIDM"] = "IDM"
    desired_speed_mps: float = Field(default=30.0, gt=0.0, le=70.0)
    desired_speed_dev_mps: float = Field(default=2.0, ge=0.0, le=20.0)
    max_speed_mps: float = Field(default=50.0, gt=0.0, le=70.0)
    accel_mps2: float = Field(default=2.6, gt=0.0, le=10.0)
    decel_mps2: float = Field(default=4.5, gt=0.0, le=15.0)
    emergency_decel_mps2: float = Field(default=9.0, gt=0.0, le=20.0)
    tau_s: float = Field(default=1.0, gt=0.0, le=5.0)
    min_gap_m: float = Field(default=2.5, ge=0.0, le=20.0)
    sigma: float = Field(default=0.0, ge=0.0, le=1.0)
    lc_strategic: float = Field(default=1.0, ge=-1.0)
    lc_cooperative: float = Field(default=1.0, ge=-1.0, le=1.0)
    lc_speed_gain: float = Field(default=1.0, ge=0.0)
    lc_keep_right: float = Field(default=1.0, ge=0.0)


def _default_truck() -> BackgroundVType:
    return BackgroundVType(length_m=12.0, width_m=2.5, desired_speed_mps=23.0, desired_speed_dev_mps=1.0,
                           max_speed_mps=25.0, accel_mps2=1.0, decel_mps2=4.0, emergency_decel_mps2=7.0, tau_s=1.5)


class FlowConfig(Strict):
    """A stream of background vehicles entering at the start of ``route`` or of the shortest path
    ``from_edge`` -> ``to_edge`` (default: the scenario's road). ``lanes``: one SUMO flow per
    listed lane, each with ``vehs_per_hour``; absent: one flow of ``vehs_per_hour`` in total, SUMO
    picking the lane (``departLane="best"``). ``car``/``truck``/``truck_share``: this flow's own
    classes (None: the section's; given, resolved at load over the section's, key by key)."""

    id: str
    vehs_per_hour: float = Field(gt=0.0, le=10000.0)
    lanes: Seq[int] | None = None
    route: Seq[str] | None = None
    from_edge: str | None = None
    to_edge: str | None = None
    begin_s: float = Field(default=0.0, ge=0.0)
    car: BackgroundVType | None = None
    truck: BackgroundVType | None = None
    truck_share: float | None = Field(default=None, ge=0.0, le=1.0)

    @property
    def own_vtypes(self) -> bool:
        """True when this flow has classes of its own (a vType distribution of its own in SUMO)."""
        return self.car is not None or self.truck is not None or self.truck_share is not None

    @field_validator("id")
    @classmethod
    def _id_ok(cls, v: str) -> str:
        if not _FLOW_ID_RE.match(v):
            raise ValueError("must start with a letter and use only letters, digits, '_', '-' (max 32)")
        return v

    @field_validator("lanes")
    @classmethod
    def _lanes_ok(cls, v):
        if v is not None:
            if not v:
                raise ValueError("list at least one lane (or leave lanes out)")
            if any(x < 0 for x in v) or len(set(v)) != len(v):
                raise ValueError("lane indices must be distinct and >= 0")
        return v


class InsertionConfig(Strict):
    """The zone cleared of background vehicles around each listed vehicle when it is inserted
    (module docstring): ``max(min_gap_m, headway_s * start speed)`` ahead and behind."""

    headway_s: float = Field(default=1.0, ge=0.0, le=10.0)
    min_gap_m: float = Field(default=5.0, ge=0.0, le=200.0)


class TrafficConfig(Strict):
    """Background traffic (module docstring)."""

    warmup_s: float = Field(default=120.0, ge=0.0, le=3600.0)
    observe_radius_m: float = Field(default=150.0, gt=0.0, le=2000.0)
    flows: Seq[FlowConfig] = ()
    arrival: Literal["poisson", "regular"] = "poisson"
    truck_share: float = Field(default=0.0, ge=0.0, le=1.0)
    car: BackgroundVType = BackgroundVType()
    truck: BackgroundVType = Field(default_factory=_default_truck)
    depart_speed: Literal["desired", "max", "avg", "last"] = "desired"
    route_files: Seq[str] = ()
    insertion: InsertionConfig = InsertionConfig()

    @model_validator(mode="before")
    @classmethod
    def _resolve_flow_classes(cls, data):
        """A flow's ``car``/``truck`` keys over the section's (over the defaults), before
        validation, so errors name the flow's key and the resolved config is complete."""
        if not isinstance(data, dict) or not isinstance(data.get("flows"), (list, tuple)):
            return data
        base = {"car": BackgroundVType().model_dump(), "truck": _default_truck().model_dump()}
        for name in base:
            if isinstance(data.get(name), dict):
                base[name] = {**base[name], **data[name]}
        flows = []
        for fl in data["flows"]:
            if isinstance(fl, dict):
                fl = {**fl, **{n: {**base[n], **fl[n]} for n in base if isinstance(fl.get(n), dict)}}
            flows.append(fl)
        return {**data, "flows": flows}

    @model_validator(mode="after")
    def _something(self) -> "TrafficConfig":
        if not self.flows and not self.route_files:
            raise ValueError("give flows and/or route_files (or leave the traffic section out)")
        ids = [f.id for f in self.flows]
        dup = sorted({i for i in ids if ids.count(i) > 1})
        if dup:
            raise ValueError(f"duplicated flow id(s) {', '.join(dup)}")
        return self
