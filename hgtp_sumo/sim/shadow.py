"""SUMO's mark of an externally driven car in the next lane (its "shadow"), kept true to its pose.

With continuous lane changes (``--lanechange.duration`` > 0, docs/sumo.md 'Stale next-lane mark') a car whose body
reaches into the next lane is registered there as a *partial occupant*, and SUMO's cars in that
lane follow it as a leader. For a car moved by ``moveToXY`` SUMO sets that mark only when it puts
the car into a new lane (``MSVehicle::enterLaneAtInsertion`` -> ``updateShadowLane``), and never
clears it while the car stays in its lane (``Influencer::postProcessRemoteControl``'s same-lane
path only writes the position). So after every lane change, whose crossing of the lane line puts
the car into the new lane with its body still over the old one, the old lane keeps the mark for as
long as the car stays in its new lane -- on a single-edge highway, for the rest of the run. A SUMO
car in the old lane then treats it as a leader whatever its lateral position: when the ego's front
passes the car's front, the gap (ego's back minus the car's front) is negative and the car brakes
at its ``emergencyDecel`` for about a second. Measured: every chain of hard braking
behind the ``hierarchical_3d`` ego in the traffic sweeps started at a car braking at 9 m/s^2 just
as the ego drew level with it, 4-40 s after the ego's previous lane change (7 chains). SUMO's issue #7496
(``moveToXY`` and the shadow lane) is open.

:class:`ShadowKeeper` watches each externally driven car once per command: the lane SUMO has it
in and its lateral offset there. When SUMO put it into a new lane, the mark it set is the side
the body overlapped then. When that side's overlap has ended, the keeper clears the mark: two
``moveTo`` calls, to the marked lane and back to its own lane at the same position, re-insert the
car with no overlap (``updateShadowLane`` resets the old mark). They run after the step's
``moveToXY``, which SUMO applies at the next step, so the reported pose stays exactly the commanded
one and nothing moves in between. A mark that should exist is left as SUMO makes it: a car that
starts to overlap the next lane from inside its own is seen there only once its centre crosses
(SUMO gives a client no call that sets the mark).

Costs per command: two getters (lane, lateral offset; 0.2-0.5 us each on libsumo, docs/sumo.md 'Costs') and, once per lane
change, two ``moveTo``. Side effect: each clear is a leave/enter of the marked lane at one
instant in SUMO's lane-based outputs (detectors, lane data), as the lane change itself already is.
"""

from __future__ import annotations

#: An overlap below this [m] is none (SUMO's ``NUMERICAL_EPS`` in ``getShadowLane``).
OVERLAP_EPS_M = 0.001


def overlap_side(lateral_m: float, width_m: float, lane_width_m: float) -> int:
    """The side of the next lane the body reaches into: +1 left, -1 right, 0 none.

    ``lateral_m`` [m]: the centre's offset from the lane's centre line (SUMO's
    ``getLateralLanePosition``, left positive); ``width_m``, ``lane_width_m`` [m]."""
    if abs(lateral_m) + 0.5 * width_m - 0.5 * lane_width_m > OVERLAP_EPS_M:
        return 1 if lateral_m > 0.0 else -1
    return 0


class ShadowKeeper:
    """Clears the stale next-lane marks of externally driven cars (module docstring).

    ``vehicle``, ``lane``, ``edge``: the backend's ``vehicle``/``lane``/``edge`` domains (libsumo
    or TraCI); ``widths_m``: ``{vehicle id: width [m]}`` of the cars to keep; ``errors``: what the
    backend raises (a ``moveTo`` SUMO refuses leaves that mark, counted in :attr:`failed`)."""

    def __init__(self, vehicle, lane, edge, widths_m: dict[str, float],
                 errors: tuple[type[BaseException], ...] = (Exception,)):
        self._v, self._lane, self._edge = vehicle, lane, edge
        self._errors = errors
        self._width = dict(widths_m)
        self._lane_width: dict[str, float] = {}
        self._lanes_of: dict[str, int] = {}
        #: per car: (SUMO's lane id, the side SUMO marked when it put the car there)
        self._mark: dict[str, tuple[str, int]] = {}
        #: marks cleared so far, per car
        self.cleared: dict[str, int] = {}
        #: marks SUMO would not let us clear (its ``moveTo`` to the marked lane raised), per car
        self.failed: dict[str, int] = {}

    def _lane_width_m(self, lane_id: str) -> float:
        w = self._lane_width.get(lane_id)
        if w is None:
            w = self._lane_width[lane_id] = float(self._lane.getWidth(lane_id))
        return w

    def _lane_count(self, edge_id: str) -> int:
        n = self._lanes_of.get(edge_id)
        if n is None:
            n = self._lanes_of[edge_id] = int(self._edge.getLaneNumber(edge_id))
        return n

    def sync(self, vid: str) -> bool:
        """Check ``vid`` after its command for the next step was sent (its pose is the one SUMO
        reported at the last step); clear a mark whose overlap has ended. Returns True if it
        cleared one. Raises what the backend raises (the caller's fault handling applies)."""
        lane_id = self._v.getLaneID(vid)
        if not lane_id or lane_id.startswith(":"):
            # off the net or on a junction lane: SUMO re-marks when it puts the car onto the next lane
            self._mark.pop(vid, None)
            return False
        side = overlap_side(float(self._v.getLateralLanePosition(vid)), self._width[vid], self._lane_width_m(lane_id))
        mark = self._mark.get(vid)
        if mark is None or mark[0] != lane_id:
            # SUMO put the car into this lane at the last step: it marked the side it overlapped
            edge_id, _, index = lane_id.rpartition("_")
            i = int(index) + side
            self._mark[vid] = (lane_id, side if side and 0 <= i < self._lane_count(edge_id) else 0)
            return False
        marked = mark[1]
        if marked == 0 or side == marked:
            return False
        edge_id, _, index = lane_id.rpartition("_")
        pos = float(self._v.getLanePosition(vid))
        other = f"{edge_id}_{int(index) + marked}"
        self._mark[vid] = (lane_id, 0)
        try:
            self._v.moveTo(vid, other, min(pos, float(self._lane.getLength(other))))
        except self._errors:
            self.failed[vid] = self.failed.get(vid, 0) + 1
            return False
        self._v.moveTo(vid, lane_id, pos)  # back: a failure here is the caller's fault to handle
        self.cleared[vid] = self.cleared.get(vid, 0) + 1
        return True
