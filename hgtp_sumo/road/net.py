"""Reading a road from a SUMO ``.net.xml`` with sumolib: one straight edge, or a route.

The file is validated with Python parsers before SUMO ever sees it (an empty or truncated net
crashes ``libsumo.start`` with SIGSEGV, docs/sumo.md 'Packages and nets'). Errors are :class:`NetError` naming the
file and the problem, never a crash.

A route is a list of edge ids, each connected to the next (``Edge.getConnections``), or
``from_edge``/``to_edge`` resolved by ``net.getShortestPath``. Its reference line follows the
*through chain*: starting from the rightmost lane of the first edge from which every later edge of
the route can be reached, and at each junction the rightmost target lane from which the rest of
the route can still be reached, joined through the connections' internal (``via``) lanes. The
lanes of every route edge and of the internal lanes between consecutive route edges are then
projected into that frame (:mod:`hgtp_sumo.road.lanes`).
"""

from __future__ import annotations

import hashlib
import xml.etree.ElementTree as ET
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from .frame import build_reference_line
from .feeders import feeder_lanes
from .continuation import DEFAULT_VCLASS, RouteLanes, route_changes, route_ends, route_cuts, route_lanes, via_chain
from .lanes import build_lane_table
from .model import Road


class NetError(ValueError):
    """The net file cannot be used: missing, unreadable, malformed, or not a supported road.
    ``key`` names the road setting at fault (``net``, ``edge``, ``route``, ``from_edge``, ``to_edge``)."""

    def __init__(self, message: str, key: str = "net"):
        self.key = key
        super().__init__(message)


def _parse_error(path: Path, why: str, key: str = "net") -> NetError:
    return NetError(f"{path}: {why}", key)


def _read_net(path: Path, with_internal: bool):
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
        return sumolib.net.readNet(str(path), withInternal=with_internal)
    except Exception as exc:  # sumolib raises assorted errors on malformed nets
        raise _parse_error(path, f"sumolib cannot read the net ({type(exc).__name__}: {exc})") from None


def check_net_file(net_path: str | Path) -> None:
    """Re-check that a net file is still a readable net (before libsumo sees it: a file truncated
    after validation would SIGSEGV). Raises :class:`NetError`."""
    _read_net(Path(net_path), with_internal=False)


def load_road(net_path: str | Path, edge_id: str | None = None, *, route: Sequence[str] | None = None,
              from_edge: str | None = None, to_edge: str | None = None, vclass: str | None = DEFAULT_VCLASS) -> Road:
    """Read and validate a road from a SUMO ``.net.xml``.

    Without ``route``/``from_edge``: one straight edge (``edge_id``, or the net's only edge), the
    exact affine frame of :mod:`hgtp_sumo.road.model`. With ``route`` (edge ids in driving order)
    or ``from_edge`` + ``to_edge``: a route road (curved, several edges, lanes varying with ``s``).
    ``vclass``: the vehicle class whose lanes the route's reference chain and its lane graph
    (``Road.route_lanes``, :mod:`hgtp_sumo.road.continuation`) use (SUMO's ``allow``/``disallow``;
    None: every lane). Raises :class:`NetError` naming the file and the problem.
    """
    path = Path(net_path)
    if route is not None or from_edge is not None or to_edge is not None:
        return _load_route_cached(path, route, from_edge, to_edge, vclass)
    net = _read_net(path, with_internal=False)
    edges = [e for e in net.getEdges() if e.getFunction() != "internal"]
    if edge_id is None:
        if len(edges) != 1:
            ids = ", ".join(e.getID() for e in edges[:5])
            raise _parse_error(path, f"net has {len(edges)} edges ({ids}); set road.edge to pick one, or road.route")
        edge = edges[0]
    else:
        if not net.hasEdge(edge_id):
            raise _parse_error(path, _not_in_net(net, edge_id), "edge")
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
            raise _parse_error(path, f"lane '{lane.getID()}' is not straight; give road.route for curved roads")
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
        route_edges=(edge.getID(),),
        edge_starts_m=(0.0,),
        lane_shapes={ln.getID(): np.asarray(ln.getShape(), dtype=float) for ln in lanes},
    )


def _not_in_net(net, edge_id: str, what: str = "edge") -> str:
    """The message for an edge id the net does not have, with the net's edges that continue it
    (``c1`` -> ``c1a, c1b, ...``: curved2's arcs were cut into ~50 m edges) or the
    closest ids, so an old scenario says what to write instead."""
    import difflib

    ids = [e.getID() for e in net.getEdges() if e.getFunction() != "internal"]
    near = sorted(i for i in ids if i.startswith(edge_id)) or difflib.get_close_matches(edge_id, ids, n=4)
    hint = f" (the net has {', '.join(near)}; a route may also be given as from_edge/to_edge)" if near else ""
    return f"{what} '{edge_id}' not in net{hint}"


def _route_edges(net, path: Path, route: Sequence[str]) -> list:
    """The sumolib edges of ``route`` (edge ids), checked: not empty, every edge a normal edge of
    the net, each one leading into the next (else a :class:`NetError` naming ``path`` and key
    ``route``)."""
    if len(route) == 0:
        raise _parse_error(path, "route is empty", "route")
    for e in route:
        if not net.hasEdge(e) or net.getEdge(e).getFunction() == "internal":
            raise _parse_error(path, _not_in_net(net, e, "route edge"), "route")
    edges = [net.getEdge(e) for e in route]
    for a, b in zip(edges, edges[1:]):
        if b not in a.getOutgoing():
            raise _parse_error(path, f"route edges '{a.getID()}' and '{b.getID()}' are not connected "
                               "(the route leaves the net)", "route")
    return edges


def resolve_route(net, path: Path, route: Sequence[str] | None, from_edge: str | None, to_edge: str | None) -> list:
    """The route's sumolib edges, checked: known, not internal, each connected to the next."""
    if route is not None:
        if from_edge is not None or to_edge is not None:
            raise _parse_error(path, "give road.route or road.from_edge/to_edge, not both", "route")
        return _route_edges(net, path, route)
    if from_edge is None or to_edge is None:
        raise _parse_error(path, "give both road.from_edge and road.to_edge", "from_edge" if from_edge is None else "to_edge")
    for key, e in (("from_edge", from_edge), ("to_edge", to_edge)):
        if not net.hasEdge(e) or net.getEdge(e).getFunction() == "internal":
            raise _parse_error(path, _not_in_net(net, e), key)
    edges, _ = net.getShortestPath(net.getEdge(from_edge), net.getEdge(to_edge))
    if not edges:
        raise _parse_error(path, f"no route from edge '{from_edge}' to edge '{to_edge}'", "to_edge")
    return list(edges)


def _blend(a: np.ndarray, b: np.ndarray, step_m: float = 1.0) -> np.ndarray:
    """A centre line that runs from polyline ``a``'s start to polyline ``b``'s end: both are
    sampled at the same fractions of their lengths and mixed with weight ``w = 3t^2 - 2t^3``
    (``t`` the fraction), so it leaves ``a`` and meets ``b`` tangentially (the reference line
    across an edge on which the route needs a lane change)."""
    def at(p: np.ndarray, t: np.ndarray) -> np.ndarray:
        seg = np.hypot(*np.diff(p, axis=0).T)
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        u = t * cum[-1]
        return np.column_stack([np.interp(u, cum, p[:, 0]), np.interp(u, cum, p[:, 1])])

    length = max(float(np.hypot(*np.diff(a, axis=0).T).sum()), float(np.hypot(*np.diff(b, axis=0).T).sum()))
    t = np.linspace(0.0, 1.0, max(int(np.ceil(length / step_m)), 2) + 1)
    w = (t * t * (3.0 - 2.0 * t))[:, None]
    return (1.0 - w) * at(a, t) + w * at(b, t)


def _reference_chain(net, edges: list, graph: RouteLanes) -> tuple[list[np.ndarray], list[list]]:
    """The polylines of the route's reference chain, in driving order, and the connections
    between consecutive route edges (all of them: their internal lanes belong to the road).

    The chain starts on the rightmost lane of the first edge with the fewest lane changes to the
    route's end and, at each junction, takes the connection that needs the fewest lane changes
    after it (the rightmost target lane on ties), joined through its internal lanes. Where the
    lane it enters an edge on has no such connection (an on-ramp's acceleration lane, a lane that
    is dropped), the chain crosses over on that edge to the nearest lane that has one
    (:func:`_blend`). Where one lane runs through the whole route this is that lane."""
    m = len(edges)
    conns = [list(edges[k].getConnections(edges[k + 1])) for k in range(m - 1)]
    start = [i for i, c in enumerate(graph.changes[0]) if c >= 0]
    lane_idx = min(start, key=lambda i: (graph.changes[0][i], i))
    pts: list[np.ndarray] = []
    for k, e in enumerate(edges):
        shape = np.asarray(e.getLanes()[lane_idx].getShape(), dtype=float)
        if k == m - 1:
            pts.append(shape)
            break
        # the exit lane j on this edge and the link onward: fewest changes, then stay in lane, rightmost target
        cands = [ln for ln in graph.links[k] if graph.changes[k + 1][ln.to_lane] >= 0]
        ln = min(cands, key=lambda ln: (abs(ln.from_lane - lane_idx) + graph.changes[k + 1][ln.to_lane],
                                         abs(ln.from_lane - lane_idx), ln.to_lane))
        if ln.from_lane != lane_idx:
            shape = _blend(shape, np.asarray(e.getLanes()[ln.from_lane].getShape(), dtype=float))
        pts.append(shape)
        for via in via_chain(net, ln.conn):
            pts.append(np.asarray(via.getShape(), dtype=float))
        lane_idx = ln.to_lane
    return pts, conns


def _on_lanes(lanes_in: list):
    """``points (m, 2) -> (m,) bool``: whether each point lies on one of the lanes ``lanes_in``
    (entries as :func:`~hgtp_sumo.road.lanes.build_lane_table` takes them): within half the lane's
    width of its centre line."""
    shapes = [(np.asarray(e[3], dtype=np.float64), 0.5 * float(e[4])) for e in lanes_in if len(e[3]) >= 2]

    def on_road(q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=np.float64)
        inside = np.zeros(q.shape[0], dtype=bool)
        for shape, half in shapes:
            a, b = shape[:-1], shape[1:]
            ab = b - a
            L2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12)
            u = np.clip(((q[:, None, :] - a[None]) * ab[None]).sum(-1) / L2[None], 0.0, 1.0)
            near = a[None] + u[..., None] * ab[None]
            inside |= (np.hypot(*(q[:, None, :] - near).transpose(2, 0, 1)) <= half).any(axis=1)
        return inside

    return on_road


#: Route roads already built in this process, by (net file content hash, route request): building
#: one costs ~0.2-0.6 s (smoothing spline + lane table) and every scenario of a sweep on one net
#: asks for the same road. Roads are immutable values, so sharing one is safe; keyed by content,
#: so an edited net is read again. A few entries: a process plays a handful of nets.
_ROUTE_CACHE: "OrderedDict[tuple, Road]" = OrderedDict()
_ROUTE_CACHE_SIZE = 8


def _load_route_cached(path: Path, route, from_edge, to_edge, vclass: str | None = DEFAULT_VCLASS) -> Road:
    try:
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return _load_route(path, route, from_edge, to_edge, vclass)  # reports the missing file
    key = (str(path.resolve()), digest, None if route is None else tuple(route), from_edge, to_edge, vclass)
    road = _ROUTE_CACHE.get(key)
    if road is None:
        road = _ROUTE_CACHE[key] = _load_route(path, route, from_edge, to_edge, vclass)
        while len(_ROUTE_CACHE) > _ROUTE_CACHE_SIZE:
            _ROUTE_CACHE.popitem(last=False)
    else:
        _ROUTE_CACHE.move_to_end(key)
    return road


def _load_route(path: Path, route, from_edge, to_edge, vclass: str | None = DEFAULT_VCLASS) -> Road:
    net = _read_net(path, with_internal=True)
    edges = resolve_route(net, path, route, from_edge, to_edge)
    m = len(edges)
    graph = route_lanes(net, edges, vclass)
    k_bad = graph.blocked_at()
    if k_bad is not None:
        if k_bad == m - 1 or not any(graph.usable[k_bad]):
            raise _parse_error(path, f"no lane of edge '{edges[k_bad].getID()}' may be used by vClass '{vclass}'", "route")
        raise _parse_error(path, f"no lane of edge '{edges[k_bad].getID()}' leads on to '{edges[k_bad + 1].getID()}' "
                           f"for vClass '{vclass}'", "route")
    pts, conns = _reference_chain(net, edges, graph)
    raw = np.concatenate(pts)
    lanes_in: list = []
    for k, e in enumerate(edges):
        for ln in e.getLanes():
            lanes_in.append((ln.getID(), e.getID(), ln.getIndex(), ln.getShape(), ln.getWidth(), ln.getSpeed(), False, ln.getLength()))
        if k < m - 1:
            for c in conns[k]:
                for via in via_chain(net, c):
                    lanes_in.append((via.getID(), via.getEdge().getID(), via.getIndex(), via.getShape(), via.getWidth(),
                                     via.getSpeed(), True, via.getLength()))
    try:
        line = build_reference_line(raw, on_road=_on_lanes(lanes_in))
    except ValueError as exc:
        raise _parse_error(path, f"route: {exc}", "route") from None
    first_last = frozenset(ln.getID() for e in (edges[0], edges[-1]) for ln in e.getLanes())
    table = build_lane_table(line, lanes_in, reach_ends=first_last)
    via_links = {via.getID(): (k, c.getFromLane().getIndex(), c.getToLane().getIndex())
                 for k in range(m - 1) for c in conns[k] for via in via_chain(net, c)}
    if table.min_lanes < 1:
        i = int(np.argmin(table.count))
        raise _parse_error(path, f"route has no lane at s={i * table.ds_m:.0f} m (a gap in the lane geometry)", "route")
    # where each edge starts along s: the projection of its through lane's first point
    edge_starts = []
    for e in edges:
        first = np.asarray(e.getLanes()[0].getShape()[0], dtype=float)
        s0, _, _ = line.frame1(first[0], first[1], edge_starts[-1] if edge_starts else np.nan)
        edge_starts.append(max(float(s0), 0.0))
    edge_starts[0] = 0.0
    L0 = table.at(0.0)
    th0 = float(line.theta[0])
    ends = route_ends(table, graph, via_links)
    return Road(
        net_path=path.resolve(), edge_id=edges[0].getID(), length_m=float(line.length_m),
        origin_xy=(float(line.x[0]), float(line.y[0])), direction_xy=(float(np.cos(th0)), float(np.sin(th0))),
        lane_centers_m=L0.centers_m, lane_widths_m=L0.widths_m, speed_limits_mps=L0.speed_limits_mps,
        route_edges=tuple(e.getID() for e in edges), line=line, lanes=table, edge_starts_m=tuple(edge_starts),
        lane_shapes={ln.getID(): np.asarray(ln.getShape(), dtype=float) for e in edges for ln in e.getLanes()},
        route_lanes=graph, lane_route_end_s=ends.end_s, lane_route_leaves=ends.leaves,
        lane_route_cut_s=route_cuts(table, ends.end_s), lane_route_changes=route_changes(ends.end_s, table.count),
        meeting_edges=meeting_edges(net, edges), feeder_lanes=feeder_lanes(net, edges, table.lane_arcs),
    )


def meeting_edges(net, edges: list) -> frozenset[str]:
    """The ids of the edges of ``net`` (sumolib) that meet the route ``edges``: the route's own,
    every edge from or to one of the route's junctions (an on-ramp, an exit, a crossing road),
    and the internal edges of those junctions (``:<junction id>_<k>``). Roads that cross the
    route without a junction (an interchange's ramps drawn without levels) are not among them."""
    nodes = {n.getID() for e in edges for n in (e.getFromNode(), e.getToNode())}
    out = {e.getID() for e in edges}
    for e in net.getEdges(withInternal=True):
        eid = e.getID()
        if eid.startswith(":"):
            if eid[1:].rsplit("_", 1)[0] in nodes:
                out.add(eid)
        elif e.getFromNode().getID() in nodes or e.getToNode().getID() in nodes:
            out.add(eid)
    return frozenset(out)


@dataclass(frozen=True, eq=False)
class VehicleRoute:
    """A vehicle's own SUMO route on the net of a route road (scenario ``route`` of a vehicle).

    ``edges``: the route, in driving order; its edges from ``join_index`` on follow the road's
    route (``road_edge_index`` is where the first of them is on the road), those before it are the
    *approach* (e.g. an on-ramp), off the road's route. ``lane_shapes``: centre lines (k, 2) of the
    approach edges' lanes, by SUMO lane id. ``approach``: those lanes and the junction (via) lanes
    from the last approach edge onto the road, projected into the road's frame
    (:class:`~hgtp_sumo.road.lanes.LaneTable` on the road's grid; empty nodes where they do not
    reach), so a position ``(s, d)`` off the road's lanes can be named as a SUMO lane.

    *In the road frame*, a position on the approach is its projection onto the road's reference
    line near the previous ``s`` (:meth:`ReferenceLine.frame1`): ``s`` is the arc length of the
    nearest point of the line and ``d`` the signed distance (well defined while ``|d|`` stays
    below the line's radius of curvature and the approach does not fold back on itself). It lies
    outside the road edges there (lane rule: -1, off the road); planners and metrics see such a
    car where it is, beside the road.
    """

    edges: tuple[str, ...]
    join_index: int
    road_edge_index: int
    lane_shapes: dict
    approach: "object | None"
    #: Speed limit [m/s] of each approach lane, by SUMO lane id.
    lane_speeds: dict = None
    #: The approach's lanes as :func:`~hgtp_sumo.road.lanes.build_lane_table` takes them.
    lanes_in: tuple = ()

    @property
    def approach_edges(self) -> tuple[str, ...]:
        return self.edges[: self.join_index]

    def tail_from(self, edge: str) -> tuple[str, ...]:
        """The route from ``edge`` (one of its edges) on."""
        return self.edges[self.edges.index(edge):]


def load_vehicle_route(road: Road, route: Sequence[str], *, may_leave: bool = False) -> VehicleRoute:
    """Validate a vehicle's own route against ``road`` (a route road) and its net; raises
    :class:`NetError` (``key`` ``route``) naming the problem: an edge not in the net, two
    consecutive edges that are not connected (the route leaves the net), a route that never joins
    the road's route, or one that leaves it again -- unless ``may_leave`` (a car SUMO drives: it
    follows its own route, e.g. out by an exit, and is seen where it is)."""
    path = Path(road.net_path)
    if road.is_straight:
        raise _parse_error(path, "a vehicle route needs a route road (road.route or road.from_edge/to_edge)", "route")
    net = _read_net(path, with_internal=True)
    edges = _route_edges(net, path, route)
    ids = list(route)
    on = [i for i, e in enumerate(ids) if e in road.edges]
    if not on:
        raise _parse_error(path, f"route {ids} never joins the road's route ({', '.join(road.edges)})", "route")
    j = on[0]
    k = road.edges.index(ids[j])
    for n, e in enumerate(ids[j:]):
        if k + n >= len(road.edges) or road.edges[k + n] != e:
            if may_leave:
                break
            prev = ids[j + n - 1]
            raise _parse_error(path, f"route leaves the road's route after edge '{prev}' (at '{e}'); a vehicle "
                               "route may only approach the road and then follow it (or give the car "
                               "driver type 'sumo': SUMO drives it along its own route)", "route")
    shapes: dict = {}
    speeds: dict = {}
    lanes_in: list = []
    for i, e in enumerate(edges[:j]):
        for ln in e.getLanes():
            shapes[ln.getID()] = np.asarray(ln.getShape(), dtype=float)
            speeds[ln.getID()] = float(ln.getSpeed())
            lanes_in.append((ln.getID(), e.getID(), ln.getIndex(), ln.getShape(), ln.getWidth(), ln.getSpeed(), False, ln.getLength()))
        nxt = edges[i + 1]
        for c in e.getConnections(nxt):
            for via in via_chain(net, c):
                lanes_in.append((via.getID(), via.getEdge().getID(), via.getIndex(), via.getShape(), via.getWidth(),
                                 via.getSpeed(), True, via.getLength()))
    approach = build_lane_table(road.line, lanes_in) if lanes_in else None
    return VehicleRoute(tuple(ids), j, k, shapes, approach, speeds, tuple(lanes_in))


def with_approaches(road: Road, routes) -> Road:
    """``road`` with the lanes of the vehicles' approaches (:class:`VehicleRoute`) in its frame
    (``Road.approach``), so planners can tell a car on an on-ramp where its lane is; ``road``
    itself when no route has an approach."""
    import dataclasses

    seen: dict = {}
    for vr in routes:
        for entry in vr.lanes_in:
            seen.setdefault(entry[0], entry)
    if not seen:
        return road
    return dataclasses.replace(road, approach=build_lane_table(road.line, list(seen.values())))
