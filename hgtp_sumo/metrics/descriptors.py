"""Outcome descriptors: what happened in a two-car episode, finer than one outcome class.

An :class:`OutcomeDescriptor` records, for the ego and the human, the *lane sequence* (the lane
each starts in, then the lane of every held lane change) with the change times; the *final
longitudinal order* of the two cars with a tolerance band (``alongside`` while their bumpers
overlap); *whether she yielded* (her centre moved more than :data:`YIELD_LATERAL_M` away from the
centre of the ego's target lane, the lane she started in); and the ego's *merge time*. The
outcome classes of :mod:`hgtp_sumo.metrics.outcomes` are a coarse summary of these; comparing two
episodes (:mod:`hgtp_sumo.reproduce.agreement`) compares descriptors.

Input: a :class:`~hgtp_sumo.metrics.outcomes.Track` (duck-typed here: ``time_s`` (T,) [s],
``ego`` / ``human`` (T, 4) ``[s, d, heading, speed]`` with NaN rows when absent, ``car_length_m``,
``lanes()`` -> :class:`~hgtp_sumo.road.lanes.LaneGrid`). Pure functions; no SUMO, no planners.

Definitions (road frame, SI, ``d`` + left, lanes indexed from the right):

- *held lane change*: the rule of :mod:`hgtp_sumo.metrics.episode` (the centre crosses a lane
  border into a lane it then stays in for :data:`LANE_HOLD_S`, or until the end of the record
  ending in the lane's inner half); its time is the crossing time.
- *final order*: from the centre gap ``x_rel = s_ego - s_human`` at the last sample where both
  are present and the band ``b`` = the mean car length: ``ahead`` when ``x_rel >= b`` (the ego's
  rear bumper at or ahead of her front bumper, the scenarios' success lead of 0 m), ``behind``
  when ``x_rel <= -b``, ``alongside`` in between (the bumpers overlap along the road).
- *target lane*: the lane the human starts in (the lane the ego must end ahead of her in, both
  in a merge and in an overtaking); *yield displacement*: the largest ``|d_human - c|`` over the
  episode, ``c`` the target lane's centre at her ``s``.
- *merge time*: the time of the ego's last held change into the target lane, when the ego ends in
  that lane and ahead of her; None otherwise (also when it started there and never left).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..types import D, S
from .episode import held_lane_changes

if TYPE_CHECKING:
    from .outcomes import Track

#: Hold [s] of a lane change: the car stays in the new lane at least this long (the metrics'
#: default ``lane_hold_s``, which the outcome classes use).
LANE_HOLD_S = 1.0
#: "She yielded": her centre moved more than this [m] away from the centre of the ego's target
#: lane (her start lane). A car 1.8 m wide in a 3.7 m lane has 0.95 m to either side; 1 m is more
#: than she drifts while keeping her lane and less than a third of a lane change.
YIELD_LATERAL_M = 1.0
#: Values of :attr:`OutcomeDescriptor.final_order`.
ORDERS: tuple[str, ...] = ("ahead", "alongside", "behind")


@dataclass(frozen=True)
class OutcomeDescriptor:
    """One episode's outcome, descriptor by descriptor (lanes from the right, times [s] from the
    episode start, distances [m]).

    ``ego_lanes`` / ``human_lanes``: the start lane, then the lane of each held change (length =
    changes + 1); ``ego_change_times_s`` / ``human_change_times_s``: when each change crossed the
    border. ``final_order``: one of :data:`ORDERS`; ``final_rel_s_m``: the centre gap it comes
    from; ``band_m``: the half-width of the ``alongside`` band (the mean car length).
    ``target_lane``: her start lane; ``human_yield_m``: her yield displacement; ``human_yielded``:
    ``human_yield_m > YIELD_LATERAL_M``. ``merge_time_s``: see the module docstring.
    ``collision``: the episode's collision metric fired.
    """

    ego_lanes: tuple[int, ...]
    ego_change_times_s: tuple[float, ...]
    human_lanes: tuple[int, ...]
    human_change_times_s: tuple[float, ...]
    final_order: str
    final_rel_s_m: float
    band_m: float
    target_lane: int
    human_yield_m: float
    human_yielded: bool
    merge_time_s: float | None
    collision: bool = False

    def __post_init__(self) -> None:
        if self.final_order not in ORDERS:
            raise ValueError(f"final_order: expected one of {ORDERS}, got {self.final_order!r}")
        for who in ("ego", "human"):
            lanes, times = getattr(self, f"{who}_lanes"), getattr(self, f"{who}_change_times_s")
            if len(lanes) != len(times) + 1:
                raise ValueError(f"{who}_lanes must have one entry more than {who}_change_times_s, "
                                 f"got {len(lanes)} and {len(times)}")

    @property
    def ego_changed_lane(self) -> bool:
        return len(self.ego_lanes) > 1

    @property
    def ego_final_lane(self) -> int:
        return self.ego_lanes[-1]

    @property
    def human_final_lane(self) -> int:
        return self.human_lanes[-1]

    def text(self) -> str:
        """One line, e.g. ``ego 0→1 (4.2 s); her 1; ahead (+30.7 m); she kept her lane (0.4 m)``."""
        def seq(lanes, times):
            if len(lanes) == 1:
                return str(lanes[0])
            return "→".join(str(x) for x in lanes) + " (" + ", ".join(f"{t:.1f}" for t in times) + " s)"
        yld = "she yielded" if self.human_yielded else "she kept her lane"
        col = "; collided" if self.collision else ""
        return (f"ego {seq(self.ego_lanes, self.ego_change_times_s)}; her {seq(self.human_lanes, self.human_change_times_s)}; "
                f"{self.final_order} ({self.final_rel_s_m:+.1f} m); {yld} ({self.human_yield_m:.1f} m){col}")


def _lane_sequence(track: "Track", car: np.ndarray, lane_hold_s: float) -> tuple[tuple[int, ...], tuple[float, ...]]:
    """(lanes, change times) of one car's (T, 4) states over its present samples."""
    grid = track.lanes()
    ok = np.all(np.isfinite(car[:, :2]), axis=1)
    t, s, d = np.asarray(track.time_s, dtype=float)[ok], car[ok, S], car[ok, D]
    lanes = grid.lane_index(s, d)
    changes = held_lane_changes("", t, s, d, lanes, grid, lane_hold_s)
    start = int(lanes[0]) if lanes.size else -1
    return (start,) + tuple(lc.to_lane for lc in changes), tuple(float(lc.time_s) for lc in changes)


def outcome_descriptor(track: "Track", collision: bool = False, *, lane_hold_s: float = LANE_HOLD_S,
                       yield_lateral_m: float = YIELD_LATERAL_M) -> OutcomeDescriptor:
    """The :class:`OutcomeDescriptor` of ``track``; ``collision``: the episode's collision metric.
    Raises ``ValueError`` when the ego and the human are never both present."""
    ego, hum = np.asarray(track.ego, dtype=float), np.asarray(track.human, dtype=float)
    both = np.all(np.isfinite(ego[:, :2]), axis=1) & np.all(np.isfinite(hum[:, :2]), axis=1)
    if not both.any():
        raise ValueError("the ego and the human are never both present")
    i1 = int(np.flatnonzero(both)[-1])
    ego_lanes, ego_t = _lane_sequence(track, ego, lane_hold_s)
    hum_lanes, hum_t = _lane_sequence(track, hum, lane_hold_s)

    band = float(track.car_length_m)
    x_rel = float(ego[i1, S] - hum[i1, S])
    order = "ahead" if x_rel >= band else ("behind" if x_rel <= -band else "alongside")

    grid = track.lanes()
    target = hum_lanes[0]
    h_ok = np.all(np.isfinite(hum[:, :2]), axis=1)
    centres = grid.centers_m[grid.node(hum[h_ok, S]), target]  # NaN where her start lane is not there
    dev = np.abs(hum[h_ok, D] - centres)
    yield_m = float(np.nanmax(dev)) if np.isfinite(dev).any() else 0.0

    merge_t = None
    if ego_lanes[-1] == target and order == "ahead" and len(ego_lanes) > 1:
        into = [tc for tc, lane in zip(ego_t, ego_lanes[1:]) if lane == target]
        merge_t = into[-1] if into else None
    return OutcomeDescriptor(
        ego_lanes=ego_lanes, ego_change_times_s=ego_t, human_lanes=hum_lanes, human_change_times_s=hum_t,
        final_order=order, final_rel_s_m=x_rel, band_m=band, target_lane=int(target), human_yield_m=yield_m,
        human_yielded=bool(yield_m > yield_lateral_m), merge_time_s=merge_t, collision=bool(collision))
