"""A user's SUMO configuration (``.sumocfg``) read and checked before SUMO starts (``attach``).

What is checked, each failure one :class:`~hgtp_sumo.config.base.ConfigError` naming the file
(the ``.sumocfg`` or the route file) and the key:

- the file is a well-formed ``<configuration>``; every option is one SUMO 1.28 knows
  (``sumo_options.txt``, from ``sumo --save-template``) -- SUMO itself would refuse it later;
- ``net-file``, ``route-files`` and ``additional-files`` exist (paths relative to the
  ``.sumocfg``, lists separated by commas or spaces) and the net is a readable SUMO net;
- ``step-length`` is a multiple of 0.1 s from 0.1 s to 1.0 s (SUMO's default is 1 s): the planners
  decide every 0.1 s, :func:`decisions_per_step` of them inside one SUMO step;
- the ego (``--ego ID``) is a ``<vehicle>`` or ``<trip>`` of the route files (or ``<flow>`` id +
  ``.N``), or ``--ego-type`` names a vType that some vehicle, trip or flow uses; it departs before
  the configuration's ``end``; a ``<vehicle>``'s (or the ego's flow's) route edges are in the net
  and connected (the road frame is built from them at the takeover); a trip's (or flow's)
  ``from``/``to`` edges are in the net with a path between them; a flow vehicle ``<flow>.N``
  is one the flow makes (``N`` below its ``number``; with equal headways, departing before the
  flow's ``end``: ``begin + N * period``, which is then its depart time).

Pure XML reading and sumolib, no SUMO simulation.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from .base import ConfigError

#: The planners' decision period [s]: SUMO's step must be a whole number of them.
STEP_S = 0.1
#: The longest SUMO step served [s]: a car at 40 m/s covers 40 m in it, beyond which the envelope's
#: one-step prediction and the handback before a route's end no longer hold.
MAX_STEP_S = 1.0
_OPTIONS_FILE = Path(__file__).with_name("sumo_options.txt")
_SPLIT = re.compile(r"[,\s]+")


def decisions_per_step(step_s: float) -> int | None:
    """How many 0.1 s decisions one SUMO step of ``step_s`` [s] holds; None when the step is not a
    multiple of 0.1 s from 0.1 s to :data:`MAX_STEP_S`."""
    n = round(step_s / STEP_S)
    if not 1 <= n <= round(MAX_STEP_S / STEP_S) or abs(n * STEP_S - step_s) > 1e-9:
        return None
    return n


def step_problem(step_s: float) -> str | None:
    """Why a SUMO step of ``step_s`` [s] cannot be served (None: it can)."""
    if decisions_per_step(step_s) is not None:
        return None
    return (f"expected a multiple of {STEP_S:g} s from {STEP_S:g} to {MAX_STEP_S:g} s (the planners decide "
            f"every {STEP_S:g} s), got {step_s:g} s")


@lru_cache(maxsize=1)
def sumo_option_names() -> frozenset[str]:
    """Every option name SUMO 1.28 accepts in a configuration file."""
    lines = _OPTIONS_FILE.read_text(encoding="utf-8").splitlines()
    return frozenset(ln.strip() for ln in lines if ln.strip() and not ln.startswith("#"))


@dataclass(frozen=True)
class EgoSpec:
    """The ego as the route files give it: ``vehicle_id`` (None with ``vtype`` alone), its vType,
    depart time [s] (NaN when not a number, e.g. ``triggered``) and route edges (empty when SUMO
    computes the route, e.g. a ``<trip>``)."""

    vehicle_id: str | None
    vtype: str | None
    depart_s: float
    route_edges: tuple[str, ...]
    source: Path


@dataclass(frozen=True)
class SumoConfig:
    """A checked ``.sumocfg``: absolute paths, times [s], its options as given (name -> value)."""

    path: Path
    net: Path
    route_files: tuple[Path, ...]
    additional_files: tuple[Path, ...]
    begin_s: float
    end_s: float
    step_s: float
    seed: int
    options: dict[str, str] = field(default_factory=dict)
    ego: EgoSpec | None = None


def read_xml_tree(path: Path) -> ET.ElementTree:
    """The XML tree of a SUMO input file, plain or gzipped (SUMO reads both; told apart by the
    gzip magic bytes, as SUMO does, not by the name). Raises ``ET.ParseError`` / ``OSError``."""
    import gzip

    with open(path, "rb") as fh:
        gz = fh.read(2) == b"\x1f\x8b"
    if not gz:
        return ET.parse(path)
    with gzip.open(path, "rb") as fh:
        try:
            return ET.parse(fh)
        except (EOFError, gzip.BadGzipFile) as exc:
            raise OSError(f"broken gzip file: {exc}") from None


def _parse_xml(path: Path, key: str = "") -> ET.Element:
    if not path.is_file():
        raise ConfigError(path, key, "file not found")
    try:
        return read_xml_tree(path).getroot()
    except ET.ParseError as exc:
        raise ConfigError(path, key, f"not well-formed XML ({exc})") from None
    except OSError as exc:
        raise ConfigError(path, key, f"cannot read file ({exc})") from None


def _options(root: ET.Element, path: Path) -> dict[str, str]:
    known = sumo_option_names()
    out: dict[str, str] = {}
    for section in root:
        if not isinstance(section.tag, str):
            continue
        items = list(section) if len(section) or "value" not in section.attrib else [section]
        for opt in items:
            if not isinstance(opt.tag, str):
                continue
            if opt.tag not in known:
                raise ConfigError(path, f"{section.tag}.{opt.tag}", "unknown SUMO option (SUMO 1.28 has no such option)")
            if "value" not in opt.attrib:
                raise ConfigError(path, f"{section.tag}.{opt.tag}", "expected a value attribute")
            out[opt.tag] = opt.attrib["value"]
        for name, value in section.attrib.items():  # the short form <input net-file="..."/>
            if name == "value":
                continue
            if name not in known:
                raise ConfigError(path, f"{section.tag}.{name}", "unknown SUMO option (SUMO 1.28 has no such option)")
            out[name] = value
    return out


def _files(opts: dict[str, str], names: tuple[str, ...], base: Path, path: Path) -> tuple[Path, ...]:
    for name in names:
        if name in opts:
            out = []
            for item in _SPLIT.split(opts[name].strip()):
                if not item:
                    continue
                p = Path(item).expanduser()
                p = p if p.is_absolute() else (base / p)
                if not p.is_file():
                    raise ConfigError(path, name, f"file not found: {p}")
                out.append(p.resolve())
            return tuple(out)
    return ()


def _time(opts: dict[str, str], names: tuple[str, ...], default: float, path: Path) -> float:
    for name in names:
        if name in opts:
            raw = opts[name].strip()
            try:
                if ":" in raw:  # SUMO also reads [[[d:]h:]m:]s
                    parts = [float(p) for p in raw.split(":")]
                    value = sum(p * f for p, f in zip(reversed(parts), (1, 60, 3600, 86400)))
                else:
                    value = float(raw)
            except ValueError:
                raise ConfigError(path, name, f"expected a time in seconds (got {raw!r})") from None
            return value
    return default


def _flow_index(tag: str, flow_id: str, ego_id: str) -> int | None:
    """``N`` when ``ego_id`` is the ``N``-th vehicle ``<flow id>.N`` of a flow (SUMO's naming)."""
    if tag != "flow" or not ego_id.startswith(flow_id + "."):
        return None
    n = ego_id[len(flow_id) + 1:]
    return int(n) if n.isdigit() else None


def _flow_depart(e: ET.Element, n: int, rf: Path, ego_id: str) -> float:
    """When SUMO departs the ``n``-th vehicle of the flow ``e`` [s]: ``begin + n * period`` for
    flows with equal headways (``period``, ``vehsPerHour``, ``number`` over ``begin``-``end``); NaN
    for random ones (``probability``, ``period="exp(...)"``). :class:`ConfigError` when the flow
    never makes that vehicle (``n >= number``, or its departure at or after the flow's ``end``)."""
    fid = e.attrib.get("id", "")

    def num(key: str) -> float | None:
        raw = e.attrib.get(key)
        if raw is None:
            return None
        try:
            return float(raw)
        except ValueError:
            return None

    begin = num("begin") or 0.0
    end = num("end")
    number = num("number")
    if number is not None and n >= number:
        raise ConfigError(rf, "--ego", f"vehicle '{ego_id}': flow '{fid}' makes {number:g} vehicles "
                          f"({fid}.0 to {fid}.{int(number) - 1}): it never departs")
    period = num("period")
    if period is None and num("vehsPerHour"):
        period = 3600.0 / num("vehsPerHour")
    if period is None and number and end is not None:
        period = (end - begin) / number
    if period is None:
        return math.nan
    dep = begin + n * period
    if end is not None and dep >= end - 1e-9:
        raise ConfigError(rf, "--ego", f"vehicle '{ego_id}': flow '{fid}' (one vehicle every {period:g} s from "
                          f"{begin:g} s) ends at {end:g} s, before its vehicle {n} would depart ({dep:g} s): it never departs")
    return dep


def _find_ego(route_files: tuple[Path, ...], ego_id: str | None, ego_type: str | None, cfg_path: Path,
              additional_files: tuple[Path, ...] = ()) -> EgoSpec:
    routes: dict[str, tuple[str, ...]] = {}
    # routes may also be defined in additional files; a routeDistribution's route is drawn at
    # departure (its edges are known only then: not checked here)
    for af in additional_files:
        for e in _parse_xml(af).iter():
            if e.tag == "route" and "id" in e.attrib:
                routes[e.attrib["id"]] = tuple(e.attrib.get("edges", "").split())
            elif e.tag == "routeDistribution" and "id" in e.attrib:
                routes[e.attrib["id"]] = ()
    found: EgoSpec | None = None
    vtypes: set[str] = set()
    users: dict[str, Path] = {}
    ids: list[str] = []
    flows: list[str] = []
    for rf in route_files:
        root = _parse_xml(rf)
        for e in root.iter():
            tag = e.tag
            if tag == "vType" and "id" in e.attrib:
                vtypes.add(e.attrib["id"])
            elif tag == "route" and "id" in e.attrib:
                routes[e.attrib["id"]] = tuple(e.attrib.get("edges", "").split())
            elif tag == "routeDistribution" and "id" in e.attrib:
                routes[e.attrib["id"]] = ()
            if tag in ("vehicle", "trip", "flow"):
                vid = e.attrib.get("id", "")
                (flows if tag == "flow" else ids).append(vid)
                t = e.attrib.get("type")
                if t is not None:
                    users.setdefault(t, rf)
                if ego_id is not None and found is None and (vid == ego_id or _flow_index(tag, vid, ego_id) is not None):
                    child = e.find("route")
                    edges: tuple[str, ...] = ()
                    if child is not None:
                        edges = tuple(child.attrib.get("edges", "").split())
                    elif "route" in e.attrib:
                        edges = ("@" + e.attrib["route"],)  # resolved below (routes may come later)
                    elif "from" in e.attrib or "to" in e.attrib:
                        edges = ("?" + e.attrib.get("from", "") + " " + e.attrib.get("to", ""),)  # SUMO routes it
                    if tag == "flow" and vid != ego_id:
                        dep = _flow_depart(e, _flow_index(tag, vid, ego_id), rf, ego_id)
                    else:
                        depart = e.attrib.get("depart" if tag != "flow" else "begin", "0")
                        try:
                            dep = float(depart)
                        except ValueError:
                            dep = 0.0 if depart in ("now", "begin") else math.nan
                    found = EgoSpec(ego_id, t, dep, edges, rf)
    if ego_type is not None and ego_id is None:
        if ego_type not in users:
            known = sorted(users)
            raise ConfigError(cfg_path, "--ego-type",
                              f"no vehicle, trip or flow of vType '{ego_type}' in the route files"
                              + (f" (vTypes used: {', '.join(known[:8])})" if known else ""))
        return EgoSpec(None, ego_type, math.nan, (), users[ego_type])
    if found is None:
        names = ", ".join(ids[:6]) + (" ..." if len(ids) > 6 else "")
        raise ConfigError(route_files[0] if route_files else cfg_path, "--ego",
                          f"vehicle '{ego_id}' is not in the route files ({', '.join(p.name for p in route_files) or 'none'}; "
                          f"vehicles: {names or 'none'})")
    if found.route_edges and found.route_edges[0].startswith("@"):
        rid = found.route_edges[0][1:]
        if rid not in routes:
            raise ConfigError(found.source, f"vehicle '{ego_id}'.route", f"route '{rid}' is not defined in the route or additional files")
        found = EgoSpec(found.vehicle_id, found.vtype, found.depart_s, routes[rid], found.source)
    return found


def _trip_route(net: Path, ego: EgoSpec) -> EgoSpec:
    """A trip or flow given by ``from``/``to`` edges: both must be in the net with a path between
    them (SUMO routes it when it departs, on the fastest path; the ego's road is built from the
    route SUMO gives it, so only reachability is checked here)."""
    import sumolib  # (the net was checked readable by check_net_file)

    frm, _, to = ego.route_edges[0][1:].partition(" ")
    key = f"vehicle '{ego.vehicle_id}'"
    netobj = sumolib.net.readNet(str(net))
    for name, edge in (("from", frm), ("to", to)):
        if not edge:
            raise ConfigError(ego.source, f"{key}.{name}", "expected an edge id (a trip needs from and to)")
        if not netobj.hasEdge(edge):
            raise ConfigError(ego.source, f"{key}.{name}", f"edge '{edge}' is not in the net {net.name}")
    path, _ = netobj.getShortestPath(netobj.getEdge(frm), netobj.getEdge(to))
    if path is None:
        raise ConfigError(ego.source, f"{key}.to", f"no path from edge '{frm}' to edge '{to}' in the net {net.name}")
    return EgoSpec(ego.vehicle_id, ego.vtype, ego.depart_s, (), ego.source)


def _ego_vclass(ego: EgoSpec, files: tuple[Path, ...]) -> str | None:
    """The vClass of the ego's vType (SUMO's default ``passenger``; None: a vType distribution,
    whose class is drawn at departure)."""
    if ego.vtype is None or ego.vtype == "DEFAULT_VEHTYPE":
        return "passenger"
    for f in files:
        for e in _parse_xml(f).iter():
            if e.tag == "vType" and e.attrib.get("id") == ego.vtype:
                return e.attrib.get("vClass", "passenger")
    return None


def _lane_allows(lane: ET.Element, vclass: str) -> bool:
    allow = lane.attrib.get("allow")
    if allow is not None:
        classes = allow.split()
        return "all" in classes or vclass in classes
    disallow = lane.attrib.get("disallow", "").split()
    return "all" not in disallow and vclass not in disallow


def _check_vclass(net: Path, ego: EgoSpec, files: tuple[Path, ...]) -> None:
    """Every edge of the ego's route has a lane its vClass may use (SUMO's ``allow``/``disallow``);
    else :class:`ConfigError` naming the route file, the edge and the net."""
    vclass = _ego_vclass(ego, files)
    if vclass is None:
        return
    want = set(ego.route_edges)
    lanes: dict[str, list[ET.Element]] = {}
    for e in read_xml_tree(net).getroot().iter("edge"):
        if e.attrib.get("id") in want:
            lanes[e.attrib["id"]] = [ln for ln in e if ln.tag == "lane"]
    for edge in ego.route_edges:
        here = lanes.get(edge, [])
        if here and not any(_lane_allows(ln, vclass) for ln in here):
            raise ConfigError(ego.source, f"vehicle '{ego.vehicle_id}'.route",
                              f"its vClass '{vclass}' may use no lane of edge '{edge}' in the net {net.name} "
                              f"(lanes allow: {'; '.join(ln.attrib.get('allow') or 'all but ' + ln.attrib.get('disallow', '') for ln in here)})")


def load_sumocfg(path: str | Path, *, ego_id: str | None = None, ego_type: str | None = None) -> SumoConfig:
    """Read and check the ``.sumocfg`` at ``path`` and find the ego in its route files (see the
    module docstring). Raises :class:`ConfigError` naming the file and key; never starts SUMO."""
    p = Path(path).expanduser().resolve()
    root = _parse_xml(p)
    if root.tag != "configuration" and not root.tag.endswith("Configuration"):
        raise ConfigError(p, "", f"not a SUMO configuration (root element <{root.tag}>, expected <configuration>)")
    opts = _options(root, p)
    base = p.parent
    nets = _files(opts, ("net-file", "n"), base, p)
    if not nets:
        raise ConfigError(p, "net-file", "required key is missing (the net the ego drives on)")
    routes = _files(opts, ("route-files", "r"), base, p)
    adds = _files(opts, ("additional-files", "a"), base, p)
    step = _time(opts, ("step-length",), 1.0, p)
    why = step_problem(step)
    if why is not None:
        raise ConfigError(p, "step-length", why)
    begin = _time(opts, ("begin", "b"), 0.0, p)
    end = _time(opts, ("end", "e"), math.inf, p)
    if end < 0:
        end = math.inf
    try:
        seed = int(opts.get("seed", "0"))
    except ValueError:
        raise ConfigError(p, "seed", f"expected an integer (got {opts['seed']!r})") from None
    from ..road.net import check_net_file
    from ..road import NetError

    try:
        check_net_file(nets[0])
    except NetError as exc:
        raise ConfigError(p, "net-file", str(exc)) from None
    ego = None
    if ego_id is not None or ego_type is not None:
        if not routes and ego_id is not None:
            raise ConfigError(p, "route-files", f"no route files: vehicle '{ego_id}' cannot be in them")
        ego = _find_ego(routes, ego_id, ego_type, p, adds)
        if math.isfinite(ego.depart_s) and ego.depart_s >= end:
            raise ConfigError(ego.source, "--ego", f"vehicle '{ego_id}' departs at {ego.depart_s:g} s, at or after the "
                              f"configuration's end ({end:g} s): it never departs")
        if ego.depart_s < begin:
            raise ConfigError(ego.source, "--ego", f"vehicle '{ego_id}' departs at {ego.depart_s:g} s, before the "
                              f"configuration's begin ({begin:g} s): SUMO never inserts it")
        if ego.route_edges and ego.route_edges[0].startswith("?"):
            ego = _trip_route(nets[0], ego)
        if ego.route_edges:
            _check_vclass(nets[0], ego, routes + adds)
            from ..road import load_road

            try:
                load_road(nets[0], route=list(ego.route_edges), vclass=_ego_vclass(ego, routes + adds) or "passenger")
            except NetError as exc:
                raise ConfigError(ego.source, f"vehicle '{ego_id}'.route", str(exc)) from None
    return SumoConfig(path=p, net=nets[0], route_files=routes, additional_files=adds, begin_s=begin, end_s=end,
                      step_s=step, seed=seed, options=opts, ego=ego)


@dataclass(frozen=True, slots=True)
class Departure:
    """One vehicle whose departure is known before SUMO runs: ``depart_s`` [s], its id, the flow
    it belongs to (None for a ``<vehicle>``/``<trip>``) and the id of the route it names (its
    ``route`` attribute or its flow's; None for an inline route or a trip)."""

    depart_s: float
    vehicle_id: str
    flow_id: str | None
    route_id: str | None


def departures(cfg: SumoConfig) -> list[Departure]:
    """Every vehicle of ``cfg``'s route files whose departure is known before SUMO runs, in
    departure order: ``<vehicle>``/``<trip>`` with a numeric ``depart``, and the vehicles
    ``<flow id>.N`` of flows with equal headways (``period``, ``vehsPerHour``, or ``number`` over
    ``begin``-``end``), departing before the flow's and the configuration's ``end``. Random flows
    (``probability``, ``period="exp(...)"``) are left out: which of their vehicles depart is drawn
    by SUMO."""
    out: list[Departure] = []
    for rf in cfg.route_files:
        for e in _parse_xml(rf).iter():
            if e.tag in ("vehicle", "trip"):
                try:
                    dep = float(e.attrib.get("depart", ""))
                except ValueError:
                    continue
                if cfg.begin_s <= dep < cfg.end_s:
                    out.append(Departure(dep, e.attrib.get("id", ""), None, e.attrib.get("route")))
            elif e.tag == "flow":
                fid = e.attrib.get("id", "")

                def num(key: str) -> float | None:
                    try:
                        return float(e.attrib[key])
                    except (KeyError, ValueError):
                        return None

                begin = num("begin") or 0.0
                end = num("end")
                number = num("number")
                period = num("period")
                if period is None and num("vehsPerHour"):
                    period = 3600.0 / num("vehsPerHour")
                if period is None and number and end is not None:
                    period = (end - begin) / number
                if period is None or period <= 0.0:
                    continue
                stop = min(end if end is not None else math.inf, cfg.end_s)
                count = math.inf if number is None else int(number)
                i = 0
                while i < count and begin + i * period < stop - 1e-9:
                    if begin + i * period >= cfg.begin_s:
                        out.append(Departure(begin + i * period, f"{fid}.{i}", fid, e.attrib.get("route")))
                    i += 1
    out.sort(key=lambda d: (d.depart_s, d.vehicle_id))
    return out


def departing_vehicles(cfg: SumoConfig) -> list[tuple[float, str]]:
    """``(depart [s], vehicle id)`` of :func:`departures`, in departure order."""
    return [(d.depart_s, d.vehicle_id) for d in departures(cfg)]


def sample_egos(cfg: SumoConfig, n: int) -> list[str]:
    """``n`` vehicles of ``cfg`` to take over, every ``k``-th of :func:`departing_vehicles`
    (``k = count // n``, from the first); :class:`ConfigError` naming the configuration when fewer
    than ``n`` depart."""
    deps = departing_vehicles(cfg)
    if n < 1:
        raise ConfigError(cfg.path, "--ego-sample", f"expected a number of takeovers >= 1, got {n}")
    if n > len(deps):
        raise ConfigError(cfg.path, "--ego-sample", f"{n} takeovers asked, but only {len(deps)} vehicles of its route "
                          "files depart before its end with a departure known before SUMO runs (vehicles, trips, "
                          "flows with equal headways)")
    k = len(deps) // n
    return [deps[i * k][1] for i in range(n)]
