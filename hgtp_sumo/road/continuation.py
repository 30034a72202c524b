"""Which lanes continue along a vehicle's own route, and how far: SUMO's strategic lane
information (``vehicle.getBestLanes``) computed from the net.

SUMO lets a vehicle drive a route whenever each edge leads on to the next for its vehicle class;
it changes lanes *on* an edge to reach a lane that has a connection onward (an on-ramp's lane joins
an acceleration lane that ends, an exit leaves from the rightmost lane only, a lane is dropped).
So a route is a graph of lanes, not one chain. Per route edge ``k`` and lane index ``i``:

- ``usable[k][i]``: the vehicle class may drive lane ``i`` (SUMO's ``allow``/``disallow``);
- ``changes[k][i]``: the fewest lane changes needed, from lane ``i`` at the start of edge ``k``, to
  reach the route's end (lane changes only across usable lanes; -1 where the route's end cannot be
  reached from lane ``i`` at all);
- ``run_m[k][i]``: how far lane ``i`` can be driven from its start without any lane change, along
  the route: its own length plus the longest such run over its connections onto the next route
  edge (normal lanes only: the internal junction lanes' lengths are not counted, as in SUMO);
- ``leads_off[k][i]``: lane ``i`` has a connection in the net that is not one along the route
  (an exit's lane on a through route, the motorway's lanes on an exit route): where it stops
  continuing along the route it runs on elsewhere, rather than ending;
- ``length_m[k][i]`` and ``offset[k][i]``: SUMO's ``vehicle.getBestLanes`` figures, ``length`` and
  ``bestLaneOffset`` (:func:`_best_lanes`), over the whole rest of the route (SUMO looks a limited
  number of edges ahead: :data:`SUMO_BEST_LANES_MIN_EDGES`): the length counts one lane change on
  the next edge as free, and the offset is the signed number of lanes to change (+1 one to the
  left, -1 one to the right, 0 stay) to the edge's longest lane.

:func:`route_lanes` builds it from a sumolib net (with internal lanes); :class:`RouteLanes` also
names the links between edges that the route's reference chain (:mod:`hgtp_sumo.road.net`) follows.
:func:`lane_route_ends` carries it into the road frame: per node of the lane table and lane, the
``s`` where the lane stops continuing along the route (``Road.lane_route_end_s``), the figure the
planners fence and penalise lanes by -- and :func:`lane_route_leaves` whether that end is where the
lane leads off the route (``Road.lane_route_leaves``) rather than a dead end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numba import njit

#: The vehicle class SUMO gives a vType that names none.
DEFAULT_VCLASS = "passenger"
#: SUMO's best lanes look ahead over a limited part of the route: at least this many route edges
#: (the vehicle's own included) were always covered in libsumo 1.28 runs on the wheel's OSM
#: motorway interchange, and nine or ten where the route had more; ``length_m`` runs to the
#: route's end, so within this many edges of the end it is SUMO's figure.
SUMO_BEST_LANES_MIN_EDGES = 9


@dataclass(frozen=True)
class Link:
    """A connection from lane ``from_lane`` of route edge ``k`` to lane ``to_lane`` of edge
    ``k + 1``; ``via_length_m`` is the length of its internal junction lanes [m]."""

    from_lane: int
    to_lane: int
    via_length_m: float
    conn: object = None


@dataclass(frozen=True)
class RouteLanes:
    """Per route edge and lane index: usable, lane changes needed, run without a lane change,
    SUMO's best-lanes length and offset (module docstring). ``links[k]``: the usable connections from edge ``k`` onto edge ``k + 1``."""

    edges: tuple[str, ...]
    lane_lengths_m: tuple[tuple[float, ...], ...]
    usable: tuple[tuple[bool, ...], ...]
    links: tuple[tuple[Link, ...], ...]
    changes: tuple[tuple[int, ...], ...]
    run_m: tuple[tuple[float, ...], ...]
    length_m: tuple[tuple[float, ...], ...]
    offset: tuple[tuple[int, ...], ...]
    leads_off: tuple[tuple[bool, ...], ...] = ()

    def edge_index(self, edge: str) -> int:
        return self.edges.index(edge)

    def blocked_at(self) -> int | None:
        """The first route edge ``k`` from which the route's end cannot be reached in any lane
        (None: the route can be driven)."""
        for k, ch in enumerate(self.changes):
            if all(c < 0 for c in ch):
                return k
        return None


def via_chain(net, conn) -> list:
    """Internal lanes of one connection, in driving order (a via lane may continue in another)."""
    out = []
    vid = conn.getViaLaneID()
    seen = set()
    while vid and vid not in seen:
        seen.add(vid)
        try:
            lane = net.getLane(vid)
        except Exception:  # noqa: BLE001 - sumolib raises KeyError-like errors for unknown lanes
            break
        out.append(lane)
        nxt = [c for c in lane.getOutgoing() if c.getViaLaneID() and c.getViaLaneID().startswith(":")]
        vid = nxt[0].getViaLaneID() if nxt else ""
    return out


def _via_length(net, conn) -> float:
    """Length [m] of a connection's internal lanes (0 without any)."""
    return float(sum(lane.getLength() for lane in via_chain(net, conn)))


def _reachable_within_edge(usable: Sequence[bool], i: int) -> range:
    """The lane indices reachable from ``i`` by lane changes across usable lanes only."""
    if not usable[i]:
        return range(i, i)
    lo = i
    while lo > 0 and usable[lo - 1]:
        lo -= 1
    hi = i
    while hi + 1 < len(usable) and usable[hi + 1]:
        hi += 1
    return range(lo, hi + 1)


def route_lanes(net, edges: Sequence, vclass: str | None = DEFAULT_VCLASS) -> RouteLanes:
    """The lane graph of a route (module docstring). ``net``: a sumolib net read with internal
    lanes; ``edges``: the route's sumolib edges, each leading to the next; ``vclass``: the
    vehicle's class (None: every lane is usable)."""
    m = len(edges)
    lens = [tuple(float(ln.getLength()) for ln in e.getLanes()) for e in edges]
    usable = [tuple(vclass is None or bool(ln.allows(vclass)) for ln in e.getLanes()) for e in edges]
    links: list[tuple[Link, ...]] = []
    for k in range(m - 1):
        out = []
        for c in edges[k].getConnections(edges[k + 1]):
            a, b = c.getFromLane().getIndex(), c.getToLane().getIndex()
            if usable[k][a] and usable[k + 1][b]:
                out.append(Link(a, b, _via_length(net, c), c))
        links.append(tuple(out))
    changes: list[list[int]] = [[-1] * len(u) for u in usable]
    run: list[list[float]] = [[0.0] * len(u) for u in usable]
    changes[-1] = [0 if u else -1 for u in usable[-1]]
    run[-1] = [lens[-1][i] if usable[-1][i] else 0.0 for i in range(len(usable[-1]))]
    for k in range(m - 2, -1, -1):
        exit_cost = [-1] * len(usable[k])  # fewest changes after leaving edge k from lane j
        for ln in links[k]:
            c = changes[k + 1][ln.to_lane]
            if c >= 0 and (exit_cost[ln.from_lane] < 0 or c < exit_cost[ln.from_lane]):
                exit_cost[ln.from_lane] = c
            run[k][ln.from_lane] = max(run[k][ln.from_lane], lens[k][ln.from_lane] + run[k + 1][ln.to_lane])
        for i in range(len(usable[k])):
            if not usable[k][i]:
                continue
            run[k][i] = max(run[k][i], lens[k][i])
            best = -1
            for j in _reachable_within_edge(usable[k], i):
                if exit_cost[j] >= 0:
                    c = abs(i - j) + exit_cost[j]
                    if best < 0 or c < best:
                        best = c
            changes[k][i] = best
    length, offset = _best_lanes(lens, usable, links)
    on_route = [{(ln.from_lane, ln.to_lane) for ln in links[k]} if k < m - 1 else set() for k in range(m)]
    leads_off = tuple(tuple(any(k == m - 1 or c.getTo() is not edges[k + 1]
                                or (j, c.getToLane().getIndex()) not in on_route[k]
                                for c in ln.getOutgoing()) for j, ln in enumerate(e.getLanes()))
                      for k, e in enumerate(edges))
    return RouteLanes(tuple(e.getID() for e in edges), tuple(lens), tuple(usable), tuple(links),
                      tuple(tuple(c) for c in changes), tuple(tuple(x) for x in run), length, offset, leads_off)


def _best_lanes(lens, usable, links, start: int = 0, stop: int | None = None
                ) -> tuple[tuple[tuple[float, ...], ...], tuple[tuple[int, ...], ...]]:
    """SUMO's best-lanes ``length`` and ``bestLaneOffset`` per route edge and lane (module
    docstring), from the route's end backwards. A lane with no connection onward counts its own
    length. A lane with connections counts its own length plus that of its best connected lane
    on the next edge (longest; fewest lane changes on ties) -- or, when that lane is as long as
    the longest lane reachable from this edge and needs at most one lane change, the longest
    length on the next edge (SUMO treats that one change as free). The offset points from each
    lane to the nearest longest lane of its edge (:func:`_offsets`). Over the route's edges
    ``start`` to ``stop - 1`` (default: all), the last of them taken as the route's end; the
    result has one row per edge of that window."""
    stop = len(lens) if stop is None else min(stop, len(lens))
    lens, usable, links = lens[start:stop], usable[start:stop], links[start:stop - 1]
    m = len(lens)
    L = [[0.0] * len(u) for u in usable]
    off = [[0] * len(u) for u in usable]
    L[-1] = [lens[-1][i] if usable[-1][i] else 0.0 for i in range(len(usable[-1]))]
    for k in range(m - 2, -1, -1):
        nxt_len, nxt_off = L[k + 1], off[k + 1]
        best_next = max(nxt_len, default=0.0)
        connected = [ln for ln in links[k]]
        best_connected = max((nxt_len[ln.to_lane] for ln in connected), default=-1.0)
        for i in range(len(usable[k])):
            if not usable[k][i]:
                continue
            mine = [ln.to_lane for ln in connected if ln.from_lane == i]
            total = lens[k][i]
            if mine:
                b = min(mine, key=lambda t: (-nxt_len[t], abs(nxt_off[t])))
                if nxt_len[b] == best_connected and abs(nxt_off[b]) < 2:
                    total += best_next
                else:
                    total += nxt_len[b]
            L[k][i] = total
        _offsets(L[k], off[k])
    _offsets(L[-1], off[-1])
    return tuple(tuple(r) for r in L), tuple(tuple(r) for r in off)


def _offsets(length: list[float], out: list[int]) -> None:
    """``out[i]``: from lane ``i`` to the nearest lane of the longest ``length`` (the right one
    of two equally near), 0 for the longest lanes themselves."""
    top = max(length, default=0.0)
    best = [i for i in range(len(length)) if length[i] >= top]
    for i in range(len(length)):
        out[i] = min(best, key=lambda b: (abs(b - i), b)) - i


def lane_route_ends(table, graph: RouteLanes, via_links: dict) -> np.ndarray:
    """Per node ``i`` and lane slot ``k`` of lane table ``table`` (n, K): the ``s`` [m] where that
    lane stops continuing along the route without a lane change -- ``inf`` where it runs to the
    route's end. A lane of route edge ``e`` runs on through its usable connections onto the next
    route edge (the farthest of them); with none it ends where its shape ends (an exit's
    neighbours, a dropped lane, an acceleration lane); a lane its vehicle class may not use has
    ended where it starts. ``via_links``: internal lane id -> ``(edge index, from lane, to lane)``
    of the connection it belongs to (it runs on as that connection's target lane)."""
    return route_ends(table, graph, via_links).end_s


def lane_route_leaves(table, graph: RouteLanes, via_links: dict) -> np.ndarray:
    """Per node and lane slot of lane table ``table`` (n, K), bool: True where the lane's route end
    (:func:`lane_route_ends`) is where it leads off the route -- it runs on in the net, into an exit
    not on the route, along the motorway past the route's exit, or into a lane its vehicle class
    may not use -- and False where it runs to the route's end or its route end is a dead end (an
    acceleration lane, a dropped lane: no connection onward at all). A driver who knows its route
    leaves such a lane early; a dead end is where merging happens."""
    return route_ends(table, graph, via_links).leaves


@dataclass(frozen=True)
class RouteEnds:
    """Per node and lane slot of a lane table (n, K): ``end_s`` [m] (:func:`lane_route_ends`) and
    ``leaves`` (bool, :func:`lane_route_leaves`)."""

    end_s: np.ndarray
    leaves: np.ndarray


def route_ends(table, graph: RouteLanes, via_links: dict) -> RouteEnds:
    """:func:`lane_route_ends` and :func:`lane_route_leaves` from one walk of the route's lanes."""
    m = len(graph.edges)
    arcs = table.lane_arcs
    ends: dict[tuple[int, int], float] = {}
    leaves: dict[tuple[int, int], bool] = {}
    leads_off = graph.leads_off or tuple((False,) * len(u) for u in graph.usable)

    def arc_end(lid: str, last: bool) -> float:
        arc = arcs.get(lid)
        if arc is None:
            return math.inf
        return float(arc[0][-1] if last else arc[0][0])

    for k in range(m - 1, -1, -1):
        for j in range(len(graph.usable[k])):
            lid = f"{graph.edges[k]}_{j}"
            if not graph.usable[k][j]:
                ends[(k, j)], leaves[(k, j)] = arc_end(lid, False), True
            elif k == m - 1:
                ends[(k, j)], leaves[(k, j)] = math.inf, False
            else:
                nxt = [(ends[(k + 1, ln.to_lane)], leaves[(k + 1, ln.to_lane)])
                       for ln in graph.links[k] if ln.from_lane == j]
                if nxt:
                    ends[(k, j)], leaves[(k, j)] = max(nxt)
                else:
                    ends[(k, j)], leaves[(k, j)] = arc_end(lid, True), bool(leads_off[k][j])
    usable_link = {(k, ln.from_lane, ln.to_lane) for k in range(m - 1) for ln in graph.links[k]}
    by_ref = np.full(len(table.lane_ids), math.inf)
    off_ref = np.zeros(len(table.lane_ids), dtype=bool)
    for r, lid in enumerate(table.lane_ids):
        if lid in via_links:
            k, a, b = via_links[lid]
            if (k, a, b) in usable_link:
                by_ref[r], off_ref[r] = ends[(k + 1, b)], leaves[(k + 1, b)]
            else:
                by_ref[r], off_ref[r] = arc_end(lid, True), True
            continue
        e, j = table.edge_of[r], table.index_on_edge[r]
        if e in graph.edges:
            key = (graph.edges.index(e), j)
            by_ref[r], off_ref[r] = ends[key], leaves[key]
    out = np.full(table.centers.shape, math.inf)
    off = np.zeros(table.centers.shape, dtype=bool)
    for i in range(table.n_nodes):
        c = int(table.count[i])
        refs = table.lane_ref[i, :c]
        out[i, :c] = by_ref[refs]
        off[i, :c] = off_ref[refs]
    off &= np.isfinite(out)
    return RouteEnds(out, off)


#: A lane's route end counts as a cut (:func:`route_cuts`) only this far [m] before the end its
#: geometry gives: within it the two are one end, seen through the lane table's 1 m nodes.
ROUTE_CUT_TOL_M = 5.0


@njit(cache=True, nogil=True)
def _geometric_lane_ends(count, centers, widths, ds, out):
    """Fill ``out`` (n, m) with the ``s`` [m] where the lane in slot k of node i ends by geometry
    (``inf`` where it runs to the last node): it continues into the first lane of node i + 1
    whose centre is within half its width, else it ends at node i. ``count`` (n,) lanes per node,
    ``centers`` / ``widths`` (n, m) [m], ``ds`` the node spacing [m]."""
    n, m = out.shape
    out[:, :] = math.inf
    for i in range(n - 2, -1, -1):
        for k in range(count[i]):
            c = centers[i, k]
            half = 0.5 * widths[i, k]
            end = i * ds
            for j in range(count[i + 1]):
                if abs(centers[i + 1, j] - c) < half:
                    end = out[i + 1, j]
                    break
            out[i, k] = end


def geometric_lane_ends(table) -> np.ndarray:
    """:func:`_geometric_lane_ends` of a lane table: (n, K) ``s`` [m] where each lane ends."""
    end = np.empty(table.centers.shape)
    _geometric_lane_ends(table.count.astype(np.int64), np.asarray(table.centers, dtype=np.float64),
                         np.asarray(table.widths, dtype=np.float64), float(table.ds_m), end)
    return end


def route_cuts(table, route_end_s: np.ndarray) -> np.ndarray:
    """(n, K): the ``s`` [m] where a lane stops continuing along the route *before* its geometry
    ends -- it runs on into a lane it has no connection to along the route, or into one its
    vehicle class may not use (a bus lane) -- else ``inf``. Where a lane simply ends (an
    acceleration lane, a dropped lane, an exit's neighbours) its geometry says so already and
    there is no cut."""
    geo = geometric_lane_ends(table)
    with np.errstate(invalid="ignore"):
        return np.where(route_end_s < geo - ROUTE_CUT_TOL_M, route_end_s, np.inf)


def route_changes(route_end_s: np.ndarray, count: np.ndarray) -> np.ndarray:
    """(n, K) int: per node and lane slot, the lane changes from that lane to the nearest lane of
    the same node that continues farther along the route (``route_end_s`` (n, K) of
    :func:`lane_route_ends`, by more than :data:`ROUTE_CUT_TOL_M`); 0 for a lane none continues
    farther than (it is among the best). On an exit route the lane two to the left of the exit
    lane needs 2 before its route end."""
    n, K = route_end_s.shape
    out = np.zeros((n, K), dtype=np.int64)
    for i in range(n):
        c = int(count[i])
        e = route_end_s[i, :c]
        for k in range(c):
            if not math.isfinite(e[k]):
                continue
            better = [j for j in range(c) if e[j] > e[k] + ROUTE_CUT_TOL_M]
            out[i, k] = min(abs(j - k) for j in better) if better else 0
    return out
