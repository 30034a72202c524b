"""Checks of the user's SUMO route files (``traffic.route_files``) before SUMO sees them.

SUMO reports a broken route file only on its stderr, after it has started, and a vehicle whose
vType is unknown stops the simulation mid-run. So every file is parsed here first (expat, line
numbers kept) and rejected with a :class:`~hgtp_sumo.config.base.ConfigError` naming the scenario,
the key, the route file and the line, for:

- XML that is not well-formed, or a root element other than ``<routes>``;
- a ``vehicle``/``flow``/``trip`` whose ``type`` is not a vType or vTypeDistribution defined before
  it (in SUMO's defaults, the scenario's own vTypes, this file or an earlier route file);
- a ``route`` reference that is not defined before it, and a ``route``/``from``/``to``/``via``
  naming an edge that is not in the net;
- a vehicle or flow id that is also a listed vehicle's id, or defined twice.

Pure Python, no SUMO (validation must never start it).
"""

from __future__ import annotations

import xml.parsers.expat
from pathlib import Path
from typing import Iterable

from .base import ConfigError

#: vTypes SUMO always defines.
SUMO_DEFAULT_VTYPES: frozenset[str] = frozenset({
    "DEFAULT_VEHTYPE", "DEFAULT_PEDTYPE", "DEFAULT_BIKETYPE", "DEFAULT_TAXITYPE", "DEFAULT_RAILTYPE",
    "DEFAULT_CONTAINERTYPE",
})

_VEHICLE_TAGS = ("vehicle", "flow", "trip")


def net_edge_ids(net_path: str | Path) -> frozenset[str]:
    """Ids of the non-internal edges of a SUMO net (a light expat pass, no sumolib)."""
    ids: set[str] = set()

    def start(name, attrs):
        if name == "edge" and attrs.get("function") != "internal" and "id" in attrs:
            ids.add(attrs["id"])

    p = xml.parsers.expat.ParserCreate()
    p.StartElementHandler = start
    with open(net_path, "rb") as fh:
        p.ParseFile(fh)
    return frozenset(ids)


def check_route_files(
    files: Iterable[Path], *, source: Path, key: str, net_edges: frozenset[str],
    known_vtypes: Iterable[str], reserved_ids: Iterable[str],
) -> None:
    """Raise :class:`ConfigError` for the first problem of the route ``files`` (module
    docstring). ``key``: the config key of the list (``traffic.route_files``); the error's key is
    ``<key>.<index>``; ``known_vtypes``: vTypes defined before the files (ours); ``reserved_ids``:
    ids of the listed vehicles."""
    vtypes = set(SUMO_DEFAULT_VTYPES) | set(known_vtypes)
    reserved = set(reserved_ids)
    routes: set[str] = set()
    vehicles: dict[str, str] = {}
    for i, path in enumerate(files):
        _check_one(Path(path), source, f"{key}.{i}", net_edges, vtypes, routes, vehicles, reserved)


def _check_one(path: Path, source: Path, key: str, net_edges, vtypes: set, routes: set, vehicles: dict, reserved: set) -> None:
    if not path.is_file():
        raise ConfigError(source, key, f"route file not found: {path}")
    parser = xml.parsers.expat.ParserCreate()
    stack: list[str] = []
    problem: list[str] = []

    def fail(msg: str) -> None:
        if not problem:
            problem.append(f"{path.name} line {parser.CurrentLineNumber}: {msg}")
        raise _Stop

    def edges_ok(what: str, edges: str) -> None:
        bad = [e for e in edges.split() if e not in net_edges]
        if bad:
            fail(f"{what} names edge(s) {', '.join(bad)} that the net does not have")

    def start(name: str, a: dict) -> None:
        if not stack and name != "routes":
            fail(f"the root element must be <routes>, got <{name}>")
        parent = stack[-1] if stack else ""
        stack.append(name)
        if name == "vType":
            if "id" not in a:
                fail("<vType> without an id")
            vtypes.add(a["id"])
        elif name == "vTypeDistribution":
            if "id" not in a:
                fail("<vTypeDistribution> without an id")
            for t in a.get("vTypes", "").split():
                if t not in vtypes:
                    fail(f"vTypeDistribution '{a['id']}' lists unknown vType '{t}'")
            vtypes.add(a["id"])
        elif name == "route":
            if "edges" not in a:
                fail("<route> without edges")
            edges_ok(f"route '{a.get('id', '(inline)')}'", a["edges"])
            if "id" in a and parent not in _VEHICLE_TAGS:
                routes.add(a["id"])
        elif name in _VEHICLE_TAGS:
            vid = a.get("id")
            if not vid:
                fail(f"<{name}> without an id")
            if vid in reserved:
                fail(f"{name} id '{vid}' is the id of a listed vehicle of the scenario")
            if vid in vehicles:
                fail(f"{name} id '{vid}' defined twice (first in {vehicles[vid]})")
            vehicles[vid] = f"{path.name} line {parser.CurrentLineNumber}"
            t = a.get("type", "DEFAULT_VEHTYPE")
            if t not in vtypes:
                known = ", ".join(sorted(vtypes - SUMO_DEFAULT_VTYPES)) or "none"
                fail(f"{name} '{vid}' uses unknown vType '{t}' (defined before it: {known}; and SUMO's DEFAULT_VEHTYPE)")
            r = a.get("route")
            if r is not None and r not in routes:
                fail(f"{name} '{vid}' uses route '{r}', which is not defined before it")
            for attr in ("from", "to"):
                if attr in a:
                    edges_ok(f"{name} '{vid}' {attr}", a[attr])
            if "via" in a:
                edges_ok(f"{name} '{vid}' via", a["via"])
            if name == "trip" and ("from" not in a or "to" not in a) and r is None:
                fail(f"trip '{vid}' needs from and to edges")

    def end(name: str) -> None:
        stack.pop()

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        with open(path, "rb") as fh:
            parser.ParseFile(fh)
    except _Stop:
        pass
    except xml.parsers.expat.ExpatError as exc:
        raise ConfigError(source, key, f"{path.name} line {exc.lineno}: not well-formed XML ({xml.parsers.expat.ErrorString(exc.code)})") from None
    if problem:
        raise ConfigError(source, key, problem[0])
    if not vehicles and not routes and not stack and parser.CurrentLineNumber <= 1 and path.stat().st_size == 0:
        raise ConfigError(source, key, f"{path.name}: the file is empty")


class _Stop(Exception):
    """Internal: the first problem was found; stop parsing."""
