"""Driving one vehicle of a simulation someone else runs: the SUMO side of a takeover.

``api`` is whatever the user steps -- the ``libsumo`` module, the ``traci`` module or a TraCI
connection (the same functions, docs/sumo.md 'libsumo and TraCI'). :class:`EgoLink` takes the ego over (speed mode 0,
lane-change mode 0: SUMO no longer moves it, docs/sumo.md 'Driving a vehicle from outside'),
observes it and the cars near it in the road frame of its own route, sends its commands
(``moveToXY`` with the exact pose and the edge/lane hint of the lane it is in, mapped onto its
route's edges -- keepRoute 3 -- + ``setSpeed``; :class:`~hgtp_sumo.sim.session.SumoSession` sends
the same with keepRoute 2) and hands it back to SUMO at the end.

Observation: one context subscription on the ego (position, angle, speed, length, width of every
vehicle within ``radius_m``; one call per step on either backend). A car counts as near when it
is on an edge that meets the route (``Road.meeting_edges``: not a ramp crossing it on a bridge)
and its centre projects onto the ego's route (``0 <= s <= length``) within the road's edges plus
one metre; cars on other roads around a junction are left out. A car on a lane that leads into
the route at a junction (``Road.feeder_lanes``: the motorway beside an on-ramp) is placed where
it will join the route, as far along its own lanes before the lane it joins as it is from it now
(:mod:`hgtp_sumo.road.feeders`): a car about to enter the ego's acceleration lane's motorway lane
is seen behind it there, not only once it has crossed the junction; on the route lane it joins, while
its centre still projects beside the road's lanes (turning into the lane at the junction corner), it
is placed by its position along that lane (:func:`~hgtp_sumo.road.feeders.centre_on_lane`), not
dropped until its projection reaches the lanes. Frames as in the session: SUMO gives
the front bumper and navigational degrees; the road frame the centre and a heading relative to
the road (:mod:`hgtp_sumo.sim.frames`); on a route's line the ego's heading is measured from the
chord to its front's point of the lane, so that its front bumper, which SUMO maps onto a lane,
stays on the lane where the road turns (:mod:`hgtp_sumo.sim.body_pose`); the lane hint sent with
its pose is the lane at its front.
"""

from __future__ import annotations

import math

from ..road import Road
from ..road.feeders import centre_on_lane
from ..types import Command, VehicleState
from .body_pose import chord_heading_rad
from .frames import wrap_angle
from .nearby import NO_LANES, OFF_EDGES, ON_ROAD, FrontsToFrame
from .shadow import ShadowKeeper

_KEEP_ROUTE_FREE = 2
#: keepRoute 3: the exact pose (bit 1), mapped onto the edges of the vehicle's own route (bit 0) --
#: where another road crosses the route at grade (ramps of an interchange drawn without levels),
#: the nearest edge may be the other road's, and SUMO would replace the route by it.
_KEEP_ROUTE_ON_ROUTE = 3
# traci.constants, repeated so that this module imports neither SUMO library.
_VAR_SPEED, _VAR_POSITION, _VAR_ANGLE, _VAR_LENGTH, _VAR_WIDTH, _VAR_ROAD_ID = 0x40, 0x42, 0x43, 0x44, 0x4D, 0x50
_VAR_LANE_ID, _VAR_LANEPOSITION = 0x51, 0x56
_CMD_GET_VEHICLE_VARIABLE = 0xA4
_VARS = (_VAR_POSITION, _VAR_ANGLE, _VAR_SPEED, _VAR_LENGTH, _VAR_WIDTH, _VAR_ROAD_ID, _VAR_LANE_ID, _VAR_LANEPOSITION)
#: SUMO's default speed mode and lane-change mode, restored when the ego is handed back.
_SUMO_SPEED_MODE = 31
_SUMO_LANE_CHANGE_MODE = 1621
_OFFROAD_MARGIN_M = 1.0
#: moveToXY's lane search radius on route roads [m], as the session sends it (sim/session.py says why).
_MATCH_THRESHOLD_M = 10.0


class EgoLink:
    """The ego ``ego_id`` of the simulation behind ``api``, on ``road`` (its own route)."""

    def __init__(self, api, ego_id: str, road: Road, radius_m: float,
                 car_following_models: dict[str, tuple[str, float]] | None = None):
        self.api = api
        #: ``vType id -> (model, delta)`` of the simulation's vTypes (``sim/vtypes.route_file_car_following``
        #: of its route/additional files); the other cars' :class:`~hgtp_sumo.types.CarFollowing` is
        #: filled from it (the envelope's courtesy criterion). None: not filled.
        self._cf_models = car_following_models
        self._cf: dict[str, object] = {}
        #: cars seen whose model the courtesy kernels do not know, by model (not checked)
        from collections import Counter

        self.unchecked_models: Counter = Counter()
        #: ``(vehicle, vType, model)`` of the first car of each vType whose model is not known, in
        #: sighting order (attach says each once, as a ``bg_model_unchecked`` event)
        self.unchecked_first: list[tuple[str, str, str]] = []
        self._unchecked_vtypes: set[str] = set()
        self._limit = float(road.speed_limits_mps[0])
        self.ego_id = ego_id
        self.road = road
        self.radius_m = float(radius_m)
        self._v = api.vehicle
        self._line = road.line
        self._ox, self._oy = road.origin_xy
        self._tx, self._ty = road.direction_xy
        self._theta = road.heading_rad
        self._hint: dict[str, float] = {}
        self._dims: dict[str, tuple[float, float]] = {}
        self.length_m = float(self._v.getLength(ego_id))
        self.width_m = float(self._v.getWidth(ego_id))
        #: the ego's deceleration as SUMO's cars assume it [m/s^2] (its vType's apparentDecel)
        self.apparent_decel_mps2 = float(self._v.getApparentDecel(ego_id))
        self._dims[ego_id] = (self.length_m, self.width_m)
        #: the cars of the last observation placed where they will join the route (on a feeder
        #: lane, or turning into the lane it leads into: not yet on the route's frame): the driver
        #: sees them, a log of where cars are does not
        self.joining: frozenset[str] = frozenset()
        #: the frame arcs of the route lanes the feeder lanes lead into, by SUMO lane id
        feeders = road.feeder_lanes
        arcs = road.lanes.lane_arcs if road.lanes is not None else {}
        self._joined_arcs = {f.target_lane: arcs[f.target_lane] for f in feeders.values()} if feeders else {}
        #: the other cars' frame conversion and road test, all cars in one call (sim/nearby.py)
        self._fronts = FrontsToFrame(road, _OFFROAD_MARGIN_M)
        self._subscribed = False
        self._fresh = True
        #: clears SUMO's stale next-lane mark of the ego (sim/shadow.py); with continuous lane changes
        self.shadows: ShadowKeeper | None = None

    # ------------------------------------------------------------------ takeover and release
    def take_over(self, s_hint_m: float | None = None) -> None:
        """SUMO stops moving the ego (speed mode 0, lane-change mode 0); subscribe to the cars near it."""
        v = self._v
        v.setSpeedMode(self.ego_id, 0)
        v.setLaneChangeMode(self.ego_id, 0)
        if s_hint_m is not None:
            self._hint[self.ego_id] = float(s_hint_m)
        v.subscribeContext(self.ego_id, _CMD_GET_VEHICLE_VARIABLE, self.radius_m, list(_VARS))
        self._fronts.warm_up()
        self._subscribed = True
        self._fresh = True  # SUMO fills the subscription at its next step: poll until then
        if float(self.api.simulation.getOption("lanechange.duration")) > 0.0:
            self.shadows = ShadowKeeper(v, self.api.lane, self.api.edge, {self.ego_id: self.width_m})

    def _poll(self) -> dict[str, dict[int, object]]:
        """What the context subscription holds, read call by call (the takeover step)."""
        v = self._v
        ex, ey = v.getPosition(self.ego_id)
        r2 = self.radius_m * self.radius_m
        out: dict[str, dict[int, object]] = {}
        for vid in v.getIDList():
            x, y = v.getPosition(vid)
            if (x - ex) ** 2 + (y - ey) ** 2 <= r2:
                out[vid] = {_VAR_POSITION: (x, y), _VAR_ANGLE: v.getAngle(vid), _VAR_SPEED: v.getSpeed(vid),
                            _VAR_LENGTH: v.getLength(vid), _VAR_WIDTH: v.getWidth(vid), _VAR_ROAD_ID: v.getRoadID(vid),
                            _VAR_LANE_ID: v.getLaneID(vid), _VAR_LANEPOSITION: v.getLanePosition(vid)}
        return out

    def release(self) -> None:
        """Hand the ego back to SUMO's own driver (its default modes); end the subscription."""
        v = self._v
        if self._subscribed:
            v.unsubscribeContext(self.ego_id, _CMD_GET_VEHICLE_VARIABLE, self.radius_m)
            self._subscribed = False
        v.setSpeedMode(self.ego_id, _SUMO_SPEED_MODE)
        v.setLaneChangeMode(self.ego_id, _SUMO_LANE_CHANGE_MODE)

    # ------------------------------------------------------------------ frames
    def _from_sumo(self, vid: str, x: float, y: float, angle: float, speed: float, hint: float) -> tuple[float, float, float, float]:
        phi = math.radians(90.0 - angle)
        half = 0.5 * self._dims[vid][0]
        xc, yc = x - half * math.cos(phi), y - half * math.sin(phi)
        if self._line is not None:
            s, d, _ = self._line.frame1(xc, yc, hint)
            psi = phi - chord_heading_rad(self._line, s, d, half)[2]
        else:
            dx, dy = xc - self._ox, yc - self._oy
            s, d = dx * self._tx + dy * self._ty, -dx * self._ty + dy * self._tx
            psi = phi - self._theta
        if not -math.pi < psi <= math.pi:
            psi = wrap_angle(psi)
        return s, d, psi, speed

    def to_sumo(self, s: float, d: float, psi: float, half: float) -> tuple[float, float, float]:
        """SUMO ``(x, y, angle)`` of the front bumper of a car with centre ``(s, d)``, heading ``psi``
        (from the chord to its front's point of the lane on a route's line: :mod:`hgtp_sumo.sim.body_pose`)."""
        if self._line is not None:
            xc, yc, th = chord_heading_rad(self._line, s, d, half)
            phi = th + psi
        else:
            phi = self._theta + psi
            xc = self._ox + s * self._tx - d * self._ty
            yc = self._oy + s * self._ty + d * self._tx
        angle = math.fmod(90.0 - math.degrees(phi), 360.0)
        return xc + half * math.cos(phi), yc + half * math.sin(phi), angle + 360.0 if angle < 0.0 else angle

    # ------------------------------------------------------------------ per step
    def observe(self) -> dict[str, VehicleState]:
        """The ego and the cars near it (see the module docstring), ego first, road frame."""
        if self._fresh or not self._subscribed:
            res = self._poll()
            self._fresh = False
        else:
            res = self._v.getContextSubscriptionResults(self.ego_id)
            if self.ego_id not in res:
                res = self._poll()
        ego_vals = res[self.ego_id]
        ex, ey = ego_vals[_VAR_POSITION]
        hint = self._hint.get(self.ego_id, math.nan)
        s, d, psi, sp = self._from_sumo(self.ego_id, ex, ey, ego_vals[_VAR_ANGLE], ego_vals[_VAR_SPEED], hint)
        self._hint[self.ego_id] = s
        out = {self.ego_id: VehicleState(s, d, psi, sp, self.length_m, self.width_m)}
        # along-road direction at the ego, for the other cars' projection hints
        if self._line is not None:
            th = self._line.xy1(s, 0.0)[2]
        else:
            th = self._theta
        c, si = math.cos(th), math.sin(th)
        # every other car's row for the frame kernel (sim/nearby.py), then one call for all
        ids: list[str] = []
        flat: list[float] = []
        dims, hints = self._dims, self._hint
        meets = self.road.meeting_edges
        feeders = self.road.feeder_lanes
        joining: list[tuple[str, float, float]] = []
        for vid, vals in res.items():
            if vid == self.ego_id:
                continue
            if meets is not None and vals[_VAR_ROAD_ID] not in meets:
                continue  # on a road that does not meet the route (a ramp on a bridge over it)
            dim = dims.get(vid)
            if dim is None:
                dim = dims[vid] = (float(vals[_VAR_LENGTH]), float(vals[_VAR_WIDTH]))
                if self._cf_models is not None:
                    self._first_sight(vid)
            feed = feeders.get(vals[_VAR_LANE_ID]) if feeders else None
            if feed is not None:  # on a lane leading into the route: where it will join it
                s_j = feed.centre_s_m(float(vals[_VAR_LANEPOSITION]), dim[0])
                if 0.0 <= s_j <= self.road.length_m:
                    joining.append((vid, s_j, feed.d_join_m))
                hints.pop(vid, None)
                continue
            x, y = vals[_VAR_POSITION]
            h = hints.get(vid)
            if h is None:
                h = s + (x - ex) * c + (y - ey) * si
            ids.append(vid)
            flat += (x, y, vals[_VAR_ANGLE], 0.5 * dim[0], h)
        for vid, s_j, d_j in joining:
            length, width = dims[vid]
            out[vid] = VehicleState(s_j, d_j, 0.0, res[vid][_VAR_SPEED], length, width, self._cf.get(vid))
        if not ids:
            self.joining = frozenset(vid for vid, _, _ in joining)
            return out
        rows, codes = self._fronts(flat)
        cfs = self._cf
        pi = math.pi
        joined = self._joined_arcs
        for vid, row, code in zip(ids, rows, codes):
            if code != ON_ROAD:
                arc = joined.get(res[vid][_VAR_LANE_ID]) if joined else None
                if arc is not None:  # on the lane a feeder leads into, still turning into it
                    length, width = dims[vid]
                    s_o, d_o, psi_o = centre_on_lane(arc, float(res[vid][_VAR_LANEPOSITION]), length)
                    hints.pop(vid, None)
                    if 0.0 <= s_o <= self.road.length_m:
                        out[vid] = VehicleState(s_o, d_o, psi_o, res[vid][_VAR_SPEED], length, width, cfs.get(vid))
                        joining.append((vid, s_o, d_o))
                    continue
                if code == OFF_EDGES:
                    hints.pop(vid, None)
                elif code == NO_LANES:  # the road's edges there are undefined (LaneSet.edge_lo_m's error)
                    raise IndexError(f"no lanes at s={row[0]:.1f} m of the road, where '{vid}' is")
                continue
            s_o, d_o, psi_o = row
            if not -pi < psi_o <= pi:
                psi_o = wrap_angle(psi_o)
            hints[vid] = s_o
            length, width = dims[vid]
            out[vid] = VehicleState(s_o, d_o, psi_o, res[vid][_VAR_SPEED], length, width, cfs.get(vid))
        self.joining = frozenset(vid for vid, _, _ in joining)
        return out

    def _first_sight(self, vid: str) -> None:
        from .vtypes import car_following_of

        try:
            cf, model = car_following_of(self._v, vid, self._cf_models, self._limit)
        except Exception:  # the user's SUMO: a getter failing leaves the car unchecked, not the step
            cf, model = None, None
        self._cf[vid] = cf
        if cf is None and model is not None:
            self.unchecked_models[model] += 1
            try:
                vtype = str(self._v.getTypeID(vid))
            except Exception:
                vtype = "?"
            if vtype not in self._unchecked_vtypes:
                self._unchecked_vtypes.add(vtype)
                self.unchecked_first.append((vid, vtype, model))

    def apply(self, cmd: Command) -> None:
        """Send ``cmd`` (the ego's pose and speed at t + dt): ``moveToXY`` with the exact pose,
        on route roads keepRoute 3 (mapped onto its route's edges) with the edge/lane hint of the
        lane it is in (none on junction lanes) and a 10 m match radius, else keepRoute 2, then ``setSpeed``; then clears a stale next-lane mark (:mod:`hgtp_sumo.sim.shadow`)."""
        x, y, angle = self.to_sumo(cmd.s_m, cmd.d_m, cmd.heading_rad, 0.5 * self.length_m)
        if self._line is None:
            self._v.moveToXY(self.ego_id, "", -1, x, y, angle, _KEEP_ROUTE_FREE)
        else:
            e, i, lid = self.road.sumo_lane(min(cmd.s_m + 0.5 * self.length_m, self.road.length_m), cmd.d_m)
            if lid.startswith(":"):
                e, i = "", -1
            self._v.moveToXY(self.ego_id, e, i, x, y, angle, _KEEP_ROUTE_ON_ROUTE, _MATCH_THRESHOLD_M)
        self._v.setSpeed(self.ego_id, cmd.speed_mps)
        if self.shadows is not None:
            self.shadows.sync(self.ego_id)
