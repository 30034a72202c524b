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
- ``length_m[k][i]``: how far lane ``i`` can be driven from its start without a lane change, along
  the route: its own length plus the longest such run over its connections onto the next route
  edge (SUMO's best-lanes ``length``; internal junction lanes count, as in SUMO);
- ``offset[k][i]``: the signed number of lanes to change (+1 one to the left, -1 one to the right,
  0 stay) to the nearest usable lane of the edge whose ``length_m`` is the longest (SUMO's
  ``bestLaneOffset``; ties between a left and a right lane go to the right).

:func:`route_lanes` builds it from a sumolib net (with internal lanes); :class:`RouteLanes` also
names the links between edges that the route's reference chain (:mod:`hgtp_sumo.road.net`) follows.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

#: The vehicle class SUMO gives a vType that names none.
DEFAULT_VCLASS = "passenger"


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
    """Per route edge and lane index: usable, lane changes needed, continuing length, offset
    (module docstring). ``links[k]``: the usable connections from edge ``k`` onto edge ``k + 1``."""

    edges: tuple[str, ...]
    lane_lengths_m: tuple[tuple[float, ...], ...]
    usable: tuple[tuple[bool, ...], ...]
    links: tuple[tuple[Link, ...], ...]
    changes: tuple[tuple[int, ...], ...]
    length_m: tuple[tuple[float, ...], ...]
    offset: tuple[tuple[int, ...], ...]

    def edge_index(self, edge: str) -> int:
        return self.edges.index(edge)

    def blocked_at(self) -> int | None:
        """The first route edge ``k`` from which the route's end cannot be reached in any lane
        (None: the route can be driven)."""
        for k, ch in enumerate(self.changes):
            if all(c < 0 for c in ch):
                return k
        return None


def _via_length(net, conn) -> float:
    total, vid, seen = 0.0, conn.getViaLaneID(), set()
    while vid and vid not in seen:
        seen.add(vid)
        try:
            lane = net.getLane(vid)
        except Exception:  # noqa: BLE001 - sumolib raises KeyError-like errors for unknown lanes
            break
        total += float(lane.getLength())
        nxt = [c for c in lane.getOutgoing() if c.getViaLaneID() and c.getViaLaneID().startswith(":")]
        vid = nxt[0].getViaLaneID() if nxt else ""
    return total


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
    length: list[list[float]] = [[0.0] * len(u) for u in usable]
    changes[-1] = [0 if u else -1 for u in usable[-1]]
    length[-1] = [lens[-1][i] if usable[-1][i] else 0.0 for i in range(len(usable[-1]))]
    for k in range(m - 2, -1, -1):
        exit_cost = [-1] * len(usable[k])  # fewest changes after leaving edge k from lane j
        for ln in links[k]:
            c = changes[k + 1][ln.to_lane]
            if c >= 0 and (exit_cost[ln.from_lane] < 0 or c < exit_cost[ln.from_lane]):
                exit_cost[ln.from_lane] = c
            run = lens[k][ln.from_lane] + ln.via_length_m + length[k + 1][ln.to_lane]
            length[k][ln.from_lane] = max(length[k][ln.from_lane], run)
        for i in range(len(usable[k])):
            if not usable[k][i]:
                continue
            if length[k][i] == 0.0:
                length[k][i] = lens[k][i]
            best = -1
            for j in _reachable_within_edge(usable[k], i):
                if exit_cost[j] >= 0:
                    c = abs(i - j) + exit_cost[j]
                    if best < 0 or c < best:
                        best = c
            changes[k][i] = best
    offset = []
    for k in range(m):
        top = max((length[k][i] for i in range(len(usable[k])) if usable[k][i]), default=0.0)
        best_lanes = [i for i in range(len(usable[k])) if usable[k][i] and length[k][i] >= top - 1e-6]
        row = []
        for i in range(len(usable[k])):
            if not best_lanes:
                row.append(0)
                continue
            j = min(best_lanes, key=lambda b: (abs(b - i), b))
            row.append(j - i)
        offset.append(tuple(row))
    return RouteLanes(tuple(e.getID() for e in edges), tuple(lens), tuple(usable), tuple(links),
                      tuple(tuple(c) for c in changes), tuple(tuple(x) for x in length), tuple(offset))
