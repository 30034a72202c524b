"""Road geometry read from a SUMO net, and the road frame.

The road frame (DESIGN.md): ``s`` along the road from the start of the edge, ``d`` lateral from
the centre of lane 0 (the rightmost lane), positive to the left. For a straight edge with unit
direction ``t`` and left normal ``n = (-t_y, t_x)``:

    s = (p - o) . t,        d = (p - o) . n - c_0

where ``o`` is the first point of the edge's lane-0 shape projected to the edge start and ``c_0``
is zero by construction (the frame origin lies on lane 0's centre line). Lane ``i`` has its centre
at ``d = lane_centers_m[i]`` and the paved road spans ``[edge_lo_m, edge_hi_m]``.

Only straight single-edge roads are supported for now; other nets are rejected with a clear error
instead of being mis-read. Geometry is always read from the net (sumolib), never hard-coded.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np


class NetError(ValueError):
    """The net file cannot be used: missing, unreadable, malformed, or not a supported road."""


@dataclass(frozen=True, slots=True)
class Road:
    """A straight multi-lane road. Lane arrays have shape (n_lanes,), lane 0 rightmost."""

    net_path: Path
    edge_id: str
    length_m: float
    origin_xy: tuple[float, float]
    direction_xy: tuple[float, float]
    lane_centers_m: tuple[float, ...]
    lane_widths_m: tuple[float, ...]
    speed_limits_mps: tuple[float, ...]

    @property
    def n_lanes(self) -> int:
        return len(self.lane_centers_m)

    @property
    def edge_lo_m(self) -> float:
        """Right road edge (d of the outer border of lane 0) [m]."""
        return self.lane_centers_m[0] - 0.5 * self.lane_widths_m[0]

    @property
    def edge_hi_m(self) -> float:
        """Left road edge (d of the outer border of the leftmost lane) [m]."""
        return self.lane_centers_m[-1] + 0.5 * self.lane_widths_m[-1]

    @property
    def heading_rad(self) -> float:
        """Direction of the road in the SUMO x-y plane, counter-clockwise from +x [rad]."""
        return math.atan2(self.direction_xy[1], self.direction_xy[0])

    def lane_of(self, d_m: float) -> int:
        """Index of the lane whose extent contains ``d_m``; -1 if off the paved road."""
        for i, (c, w) in enumerate(zip(self.lane_centers_m, self.lane_widths_m)):
            if c - 0.5 * w <= d_m < c + 0.5 * w or (i == self.n_lanes - 1 and d_m == c + 0.5 * w):
                return i
        return -1

    def to_road(self, x: float, y: float) -> tuple[float, float]:
        """SUMO world point (x, y) [m] -> road frame (s, d) [m]."""
        tx, ty = self.direction_xy
        dx, dy = x - self.origin_xy[0], y - self.origin_xy[1]
        return dx * tx + dy * ty, -dx * ty + dy * tx

    def to_world(self, s: float, d: float) -> tuple[float, float]:
        """Road frame (s, d) [m] -> SUMO world point (x, y) [m]."""
        tx, ty = self.direction_xy
        return self.origin_xy[0] + s * tx - d * ty, self.origin_xy[1] + s * ty + d * tx


def _parse_error(path: Path, why: str) -> NetError:
    return NetError(f"{path}: {why}")


def load_road(net_path: str | Path, edge_id: str | None = None) -> Road:
    """Read and validate a straight road from a SUMO ``.net.xml``.

    Validates with Python parsers before SUMO ever sees the file (an empty or truncated net
    crashes ``libsumo.start`` with SIGSEGV, see SUMO_NOTES.md). ``edge_id`` may be omitted when the
    net has exactly one non-internal edge. Raises :class:`NetError` naming the file and the problem.
    """
    path = Path(net_path)
    if not path.is_file():
        raise _parse_error(path, "net file not found")
    if path.stat().st_size == 0:
        raise _parse_error(path, "net file is empty")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise _parse_error(path, f"not well-formed XML ({exc}); truncated?") from None
    except OSError as exc:
        raise _parse_error(path, f"cannot read net file ({exc})") from None
    if root.tag != "net":
        raise _parse_error(path, f"not a SUMO net (root element <{root.tag}>, expected <net>)")

    import sumolib  # local: sumolib's import is slow-ish and only needed here

    try:
        net = sumolib.net.readNet(str(path))
    except Exception as exc:  # sumolib raises assorted errors on malformed nets
        raise _parse_error(path, f"sumolib cannot read the net ({type(exc).__name__}: {exc})") from None

    edges = [e for e in net.getEdges() if e.getFunction() != "internal"]
    if edge_id is None:
        if len(edges) != 1:
            ids = ", ".join(e.getID() for e in edges[:5])
            raise _parse_error(path, f"net has {len(edges)} edges ({ids}); set road.edge to pick one")
        edge = edges[0]
    else:
        if not net.hasEdge(edge_id):
            raise _parse_error(path, f"edge '{edge_id}' not in net")
        edge = net.getEdge(edge_id)

    lanes = edge.getLanes()
    if len(lanes) < 2:
        raise _parse_error(path, f"edge '{edge.getID()}' has {len(lanes)} lane(s), expected at least 2")
    shape0 = np.asarray(lanes[0].getShape(), dtype=float)
    if shape0.shape[0] < 2:
        raise _parse_error(path, f"lane '{lanes[0].getID()}' has a degenerate shape")
    chord = shape0[-1] - shape0[0]
    length = float(np.hypot(*chord))
    if length <= 0.0:
        raise _parse_error(path, f"edge '{edge.getID()}' has zero length")
    t = chord / length
    n = np.array([-t[1], t[0]])
    # Straightness: every shape point of every lane must lie on a line parallel to lane 0.
    centers, widths, speeds = [], [], []
    for lane in lanes:
        pts = np.asarray(lane.getShape(), dtype=float) - shape0[0]
        offs = pts @ n
        if np.ptp(offs) > 1e-3:
            raise _parse_error(path, f"lane '{lane.getID()}' is not straight; only straight roads are supported")
        centers.append(float(np.mean(offs)))
        widths.append(float(lane.getWidth()))
        speeds.append(float(lane.getSpeed()))
    if np.any(np.diff(centers) <= 0):
        raise _parse_error(path, "lane centres are not ordered right to left")
    return Road(
        net_path=path.resolve(),
        edge_id=edge.getID(),
        length_m=length,
        origin_xy=(float(shape0[0][0]), float(shape0[0][1])),
        direction_xy=(float(t[0]), float(t[1])),
        lane_centers_m=tuple(centers),
        lane_widths_m=tuple(widths),
        speed_limits_mps=tuple(speeds),
    )
