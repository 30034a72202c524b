"""Merging into a dense lane with the cooperation SUMO's drivers give a SUMO lane changer.

SUMO's drivers open a gap only for a vehicle whose own lane-change model runs: LC2013, blocked
on its way into a lane, tells the blocking follower its wish (``informFollower``) and that
follower slows for it (its ``lcCooperative`` speed adaptation). A vehicle moved by ``moveToXY``
is remote-controlled, and SUMO's lane changer skips it altogether (``MSLaneChanger::change``
returns at ``isRemoteControlled()``), so its wish reaches nobody; blinkers (``setSignals``) and
``changeLane`` requests sent next to ``moveToXY`` do not make that lane changer run for it.

:class:`MergeHandover` therefore hands the ego to SUMO's own driver for the merge itself, and
only for it: while the ego's lane does not continue along its route (SUMO's strategic lane
information, ``vehicle.getBestLanes``: the lane offset it needs is not 0) and the lane it must
change into is dense (at least ``DENSE_MIN_VEHICLES`` vehicles within ``DENSE_WINDOW_M`` of the
ego along that lane; with ``when_blocked``, also from the first step at which the safety envelope
refuses the ego's lane change in such a lane, ``REFUSED_KINDS``, or the ego stands in it, below
``STANDING_MPS``: the target lane has no gap the ego's own driver may take, or the planner, at
rest, has no lateral reach within its horizon), SUMO drives the ego with its default speed mode
(its safe speeds) and lane-change mode, LC2013 and a passenger car's limits
(``SUMO_DRIVER_LIMITS``; a vehicle of the user's own simulation keeps its vType's,
``sumo_limits=None``). The planner and its safety envelope keep running on every step; an
envelope command with an emergency stage (``brake_emergency``) bound by another car in the lane
SUMO holds the ego in (that lane, or SUMO's leader of the ego along its route) ends the handover
and is sent, and no handover starts on such a step. A car in the lane beside it is not one: the
envelope checks the planner's command, whose lateral move SUMO does not make, and RSS's lateral
rule brakes a slow ego for every car that passes close beside it, which braking cannot help;
SUMO's lane changer, which moves the ego into that lane only through a gap it accepts, is the
judge there, as for SUMO's own ego (and the end of the ego's own lane is SUMO's driver's to
handle). Once the ego is in a lane that continues and its lane change is complete (centred, or
its lateral offset no longer moving: ``ALIGNED_M``, ``SETTLED_M``), the planner takes the ego
back (speed and lane-change modes 0, its own limits). Where no such lane change is wanted -- or
no SUMO-driven car is around, as in the two-car scenarios -- nothing here acts.
"""

from __future__ import annotations

from dataclasses import dataclass

#: a target lane is dense with this many vehicles within :data:`DENSE_WINDOW_M` of the ego
DENSE_MIN_VEHICLES = 2
#: half-width of the window along the target lane, centred at the ego's position [m]
DENSE_WINDOW_M = 50.0
#: the ego's lane change counts as complete within this lateral offset from its lane's centre [m]
ALIGNED_M = 0.05
#: ... or once its lateral offset holds within this between two steps [m]: SUMO's driver keeps the
#: offset a planner left (a lane change without sublanes moves the car by whole lanes)
SETTLED_M = 0.01
#: SUMO's default speed mode and lane-change mode: the modes of SUMO's own driver
SUMO_SPEED_MODE = 31
SUMO_LANE_CHANGE_MODE = 1621
#: a passenger car's limits in SUMO (accel, decel, emergencyDecel) [m/s^2], for SUMO's driving of the ego
SUMO_DRIVER_LIMITS = (2.6, 4.5, 9.0)
#: an envelope stage that takes the ego back at once
EMERGENCY_STAGE = "brake_emergency"
#: envelope stages that refuse a lane change (``when_blocked``: the ego is handed over)
REFUSED_KINDS = ("yield_lane_change", "abort_lane_change")
#: below this speed [m/s] the ego stands (``when_blocked``: the ego is handed over)
STANDING_MPS = 1.0
#: how far ahead along its route SUMO's leader of the ego is looked for [m] (an emergency brake
#: bound by it takes the ego back)
LEADER_LOOKAHEAD_M = 100.0


@dataclass(frozen=True)
class HandoverChange:
    """A change of who drives the ego: ``to_sumo`` True when SUMO's driver takes it, at ``time_s``."""

    time_s: float
    to_sumo: bool
    reason: str


class MergeHandover:
    """The ego ``ego_id`` of the simulation behind ``vehicle_api`` (libsumo's or TraCI's
    ``vehicle``), handed to SUMO's driver while it must merge into a dense lane; SUMO drives it
    with ``sumo_limits`` (accel, decel, emergencyDecel) [m/s^2], or with its own vType's when None;
    ``when_blocked``: a lane change the envelope refuses there, or standing there, hands it over
    too (module docstring)."""

    def __init__(self, vehicle_api, lane_api, ego_id: str,
                 sumo_limits: tuple[float, float, float] | None = SUMO_DRIVER_LIMITS, when_blocked: bool = False):
        self._v = vehicle_api
        self._sumo_limits = sumo_limits
        self._when_blocked = when_blocked
        self._lane = lane_api
        self.ego_id = ego_id
        self.active = False
        self.changes: list[HandoverChange] = []
        self._own_limits: tuple[float, float, float] | None = None
        #: steps on which SUMO's driver moved the ego
        self.steps = 0
        #: the ego's lane and lateral offset in it [m] at the previous step
        self._last_lateral: tuple[str, float] | None = None

    # ------------------------------------------------------------------ what SUMO knows
    def _wish(self) -> tuple[int, str, float]:
        """The lane offset the ego needs to continue along its route (0: none), its lane and the
        distance its lane continues along the route ahead of it [m]."""
        v = self._v
        lane_id = v.getLaneID(self.ego_id)
        if not lane_id or lane_id.startswith(":"):
            return 0, lane_id, float("inf")
        for entry in v.getBestLanes(self.ego_id):
            if entry[0] == lane_id:
                return int(entry[3]), lane_id, float(entry[1]) - v.getLanePosition(self.ego_id)
        return 0, lane_id, float("inf")

    def _dense(self, lane_id: str, offset: int) -> bool:
        edge, _, index = lane_id.rpartition("_")
        target = f"{edge}_{int(index) + (1 if offset > 0 else -1)}"
        try:
            ids = self._lane.getLastStepVehicleIDs(target)
        except Exception:  # no such lane (the route's lanes end): nothing to merge into here
            return False
        pos = self._v.getLanePosition(self.ego_id)
        near = sum(1 for vid in ids if vid != self.ego_id and abs(self._v.getLanePosition(vid) - pos) <= DENSE_WINDOW_M)
        return near >= DENSE_MIN_VEHICLES

    # ------------------------------------------------------------------ per step
    def sumo_drives(self, time_s: float, cmd) -> bool:
        """Whether SUMO's driver moves the ego in the coming step (then ``cmd``, the envelope's
        command, is not sent); hands over or takes back as the module docstring says."""
        offset, lane_id, ahead_m = self._wish()
        if not self.active:
            # from the first step in such a lane: SUMO's driver handed an ego late (fast, near the
            # lane's end, between lanes) stops at the end and waits there
            if offset != 0 and not self._own_lane_emergency(cmd):
                if self._dense(lane_id, offset):
                    self._hand_over(time_s, f"lane '{lane_id}' ends in {ahead_m:.0f} m (offset {offset:+d}); the target lane is dense")
                elif self._when_blocked and self.refused(cmd):
                    self._hand_over(time_s, f"lane '{lane_id}' ends in {ahead_m:.0f} m (offset {offset:+d}); the safety "
                                            f"envelope refuses its lane change ({cmd.shield.kind}, '{cmd.shield.vehicle_id}')")
                elif self._when_blocked and float(self._v.getSpeed(self.ego_id)) < STANDING_MPS:
                    self._hand_over(time_s, f"lane '{lane_id}' ends in {ahead_m:.0f} m (offset {offset:+d}); the ego "
                                            f"stands in it")
        else:
            if self._own_lane_emergency(cmd):
                self._take_back(time_s, cmd.speed_mps, f"the safety envelope brakes for '{cmd.shield.vehicle_id}' (an emergency)")
            elif offset == 0 and self._settled(lane_id):
                self._take_back(time_s, None, f"in lane '{lane_id}', which continues along the route")
        self._last_lateral = (lane_id, float(self._v.getLateralLanePosition(self.ego_id)))
        if self.active:
            self.steps += 1
        return self.active

    def _settled(self, lane_id: str) -> bool:
        """Whether the ego's lane change into ``lane_id`` is complete (module docstring)."""
        lat = float(self._v.getLateralLanePosition(self.ego_id))
        if abs(lat) <= ALIGNED_M:
            return True
        last = self._last_lateral
        return last is not None and last[0] == lane_id and abs(lat - last[1]) <= SETTLED_M

    def _own_lane_emergency(self, cmd) -> bool:
        """Whether ``cmd``'s envelope intervention is an emergency brake (:meth:`emergency`) bound by
        a car in the lane SUMO holds the ego in: on that lane, or SUMO's leader of the ego."""
        if not self.emergency(cmd):
            return False
        other = cmd.shield.vehicle_id
        v = self._v
        try:
            if v.getLaneID(other) == v.getLaneID(self.ego_id):
                return True
            leader = v.getLeader(self.ego_id, LEADER_LOOKAHEAD_M)  # libsumo: ('', -1.0) when none; TraCI: None
        except Exception:  # the car left the simulation: nothing of the ego's lane binds
            return False
        return bool(leader) and leader[0] == other

    @staticmethod
    def refused(cmd) -> bool:
        """Whether ``cmd``'s envelope intervention refuses a lane change (``REFUSED_KINDS``)."""
        shield = getattr(cmd, "shield", None)
        return shield is not None and any(kind in shield.kind for kind in REFUSED_KINDS)

    @staticmethod
    def emergency(cmd) -> bool:
        """Whether ``cmd``'s envelope intervention is an emergency brake bound by another car."""
        shield = getattr(cmd, "shield", None)
        return shield is not None and EMERGENCY_STAGE in shield.kind and bool(shield.vehicle_id)

    def _hand_over(self, time_s: float, reason: str) -> None:
        v, ego = self._v, self.ego_id
        if self._sumo_limits is not None:
            if self._own_limits is None:
                self._own_limits = (v.getAccel(ego), v.getDecel(ego), v.getEmergencyDecel(ego))
            accel, decel, emergency = self._sumo_limits
            v.setAccel(ego, accel)
            v.setDecel(ego, decel)
            v.setEmergencyDecel(ego, emergency)
        v.setSpeedMode(ego, SUMO_SPEED_MODE)
        v.setLaneChangeMode(ego, SUMO_LANE_CHANGE_MODE)
        v.setSpeed(ego, -1.0)
        self.active = True
        self.changes.append(HandoverChange(time_s, True, reason))

    def _take_back(self, time_s: float, speed_mps: float | None, reason: str) -> None:
        v, ego = self._v, self.ego_id
        v.setSpeedMode(ego, 0)
        v.setLaneChangeMode(ego, 0)
        if self._own_limits is not None:
            accel, decel, emergency = self._own_limits
            v.setAccel(ego, accel)
            v.setDecel(ego, decel)
            v.setEmergencyDecel(ego, emergency)
        v.setSpeed(ego, v.getSpeed(ego) if speed_mps is None else speed_mps)
        self.active = False
        self.changes.append(HandoverChange(time_s, False, reason))
