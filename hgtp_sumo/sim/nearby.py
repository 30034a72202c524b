"""The cars near a taken-over ego in the road frame, all in one kernel call per step.

SUMO reports each car's front bumper ``(x, y)`` [m] and its navigational angle [deg, clockwise
from north]; the road frame wants its centre ``(s, d)`` and its heading relative to the road
(:mod:`hgtp_sumo.sim.frames`). :func:`fronts_to_frame` converts the K cars of one observation at
once with the same arithmetic, operation by operation, as the scalar path of
:class:`~hgtp_sumo.sim.ego_link.EgoLink` (``_from_sumo``, then ``Road.lanes_at`` for the road's
edges at the car), so both give the same floats; it also says, per car, whether the car is on the
road (:data:`ON_ROAD`), beyond either end of it (:data:`OFF_ENDS`), beside it (:data:`OFF_EDGES`:
more than ``margin_m`` outside the paved edges of the lanes at its ``s``), or at ``s`` where the
road has no lanes (:data:`NO_LANES`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..road import Road
from ..road.frame import _to_frame1

#: :func:`fronts_to_frame` codes, per car.
ON_ROAD, OFF_ENDS, OFF_EDGES, NO_LANES = 0, 1, 2, 3
# columns of the input rows
_X, _Y, _ANGLE, _HALF, _HINT = range(5)
_N_IN = 5


@njit(cache=True)
def _fronts_to_frame(q, G, ds, win, curved, straight, length_m, edge_lo, edge_hi, lane_ds, margin_m, out, code):
    """Rows ``q`` (K, 5) ``[x, y, angle_deg, half_length, hint_s]`` of front bumpers -> ``out``
    (K, 3) ``[s, d, psi]`` of the centres (``psi`` not wrapped) and ``code`` (K,) (module
    docstring). ``G``, ``ds``, ``win``: the reference line's nodes (``curved`` != 0); else
    ``straight`` (5,) ``[ox, oy, tx, ty, theta]``. ``edge_lo``/``edge_hi`` (n,): the paved edges
    [m] of the lanes at the nodes ``i * lane_ds`` (nearest node)."""
    n_nodes = edge_lo.shape[0]
    for k in range(q.shape[0]):
        phi = math.radians(90.0 - q[k, _ANGLE])
        half = q[k, _HALF]
        xc = q[k, _X] - half * math.cos(phi)
        yc = q[k, _Y] - half * math.sin(phi)
        if curved != 0:
            s, d, th, _ = _to_frame1(xc, yc, q[k, _HINT], G, ds, win)
            psi = phi - th
        else:
            dx = xc - straight[0]
            dy = yc - straight[1]
            s = dx * straight[2] + dy * straight[3]
            d = -dx * straight[3] + dy * straight[2]
            psi = phi - straight[4]
        out[k, 0] = s
        out[k, 1] = d
        out[k, 2] = psi
        if not (0.0 <= s <= length_m):
            code[k] = OFF_ENDS
            continue
        i = int(math.floor(s / lane_ds + 0.5))
        i = min(max(i, 0), n_nodes - 1)
        lo = edge_lo[i]
        if lo != lo:  # NaN: no lanes at that node
            code[k] = NO_LANES
        elif lo - margin_m <= d <= edge_hi[i] + margin_m:
            code[k] = ON_ROAD
        else:
            code[k] = OFF_EDGES


@dataclass(frozen=True, eq=False)
class RoadEdges:
    """The paved edges of ``Road.lanes_at`` per lane node, for :func:`fronts_to_frame`: ``lo``,
    ``hi`` (n,) [m] (NaN where a node has no lanes), nodes every ``ds_m`` [m]."""

    lo: np.ndarray
    hi: np.ndarray
    ds_m: float


def road_edges(road: Road) -> RoadEdges:
    """:class:`RoadEdges` of ``road``: each node's ``LaneSet.edge_lo_m`` / ``edge_hi_m`` (the
    right lane's centre minus half its width, the left lane's centre plus half its width)."""
    table = road.lanes
    if table is None:
        c, w = road.lane_centers_m, road.lane_widths_m
        lo = np.array([c[0] - 0.5 * w[0]])
        hi = np.array([c[-1] + 0.5 * w[-1]])
        return RoadEdges(lo, hi, 1.0)
    count = np.asarray(table.count, dtype=np.int64)
    n = count.shape[0]
    lo = np.full(n, np.nan)
    hi = np.full(n, np.nan)
    has = count > 0
    rows = np.nonzero(has)[0]
    last = count[has] - 1
    lo[has] = table.centers[rows, 0] - 0.5 * table.widths[rows, 0]
    hi[has] = table.centers[rows, last] + 0.5 * table.widths[rows, last]
    return RoadEdges(lo, hi, float(table.ds_m))


class FrontsToFrame:
    """:func:`_fronts_to_frame` bound to one road (its line or straight frame, its length and
    edges) and to output buffers grown as needed; :meth:`__call__` takes the rows as a flat list."""

    def __init__(self, road: Road, margin_m: float):
        line = road.line
        if line is not None:
            self._G, self._ds, self._win, self._curved = line._G, float(line.ds_m), int(line._w), 1
        else:
            self._G, self._ds, self._win, self._curved = np.zeros((3, 2)), 1.0, 2, 0
        ox, oy = road.origin_xy
        tx, ty = road.direction_xy
        self._straight = np.array([ox, oy, tx, ty, road.heading_rad], dtype=np.float64)
        self._length = float(road.length_m)
        edges = road_edges(road)
        self._lo, self._hi, self._lane_ds = edges.lo, edges.hi, edges.ds_m
        self._margin = float(margin_m)
        self._out = np.empty((64, 3))
        self._code = np.empty(64, dtype=np.int8)

    def warm_up(self) -> None:
        """Compile (or load) the kernel outside any deadline."""
        self([0.0, 0.0, 90.0, 2.0, math.nan])

    def __call__(self, flat: list[float]) -> tuple[list[list[float]], list[int]]:
        """``flat``: K rows ``[x, y, angle_deg, half_length, hint_s]`` one after the other ->
        (K rows ``[s, d, psi]``, K codes)."""
        q = np.array(flat, dtype=np.float64).reshape(-1, _N_IN)
        k = q.shape[0]
        if k > self._out.shape[0]:
            self._out = np.empty((2 * k, 3))
            self._code = np.empty(2 * k, dtype=np.int8)
        out, code = self._out[:k], self._code[:k]
        _fronts_to_frame(q, self._G, self._ds, self._win, self._curved, self._straight, self._length, self._lo,
                         self._hi, self._lane_ds, self._margin, out, code)
        return out.tolist(), code.tolist()
