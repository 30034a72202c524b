"""One SUMO simulation: start, insert, read, command, step, close.

This module (with the rest of ``sim/``) is the only code that imports ``libsumo``/``traci``. The
session talks to SUMO through a :class:`~hgtp_sumo.sim.backend.Backend` -- libsumo in-process by
default, or TraCI over a socket (``sumo``/``sumo-gui``, or a SUMO already running); the API is the
same and nothing outside ``sim/`` knows which one is in use. The rules it follows are the checked
facts of docs/sumo.md:

- The net is validated by Python parsers (``road.load_road``, already done by the scenario
  loader) and re-checked here before ``libsumo.start`` sees it: a truncated net crashes the process.
- Safety-relevant options are fixed (0.1 s steps from the scenario, collision action ``warn`` with
  mingap factor 0 and junction checks, no teleports, deterministic vTypes); ``extra_args`` may not
  override them.
- Every vehicle is added and immediately placed with ``moveToXY(..., keepRoute=2)`` at its exact
  initial pose (a plain ``add`` at an unsafe gap may never appear). Externally driven vehicles get
  speed mode 0 and lane-change mode 0 once (both persist), then every step ``moveToXY`` with
  keepRoute 2 + ``setSpeed``: SUMO then reports exactly the commanded pose and speed.
  SUMO-driven vehicles keep SUMO's default modes after the forced first pose.
- Commands are validated before sending (SUMO silently accepts NaN and far-off poses).
- Arrivals, starting teleports and vanished vehicles are checked after every step; SUMO's
  collision list is collected as a cross-check.
- One libsumo simulation per process: a second ``libsumo.start`` silently closes the first, so a
  second concurrent libsumo session raises :class:`SessionActiveError` (TraCI sessions are
  separate processes and may run side by side). ``close`` always runs (context manager).

Frames: see :mod:`hgtp_sumo.sim.frames`. Episode time is ``step_index * dt`` with step 0 the
instant right after insertion (SUMO's clock then reads one step length).
"""

from __future__ import annotations

import contextlib
import math
import os
import shutil
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path


from ..config.base import ConfigError
from ..config.drivers import SumoDriver
from ..config.scenario import Scenario
from ..road import NetError
from ..road.frame import _to_frame1, _to_xy1
from ..road.net import check_net_file
from ..types import Command, VehicleState
from .backend import LIBSUMO, Backend, BackendSpec
from .commands import DEFAULT_LIMITS, CommandChecker, CommandLimits, InvalidCommandError
from .errors import SUMO_ERRORS
from .frames import wrap_angle
from .outputs import OUTPUT_OPTIONS, output_options
from .shadow import ShadowKeeper
from .vtypes import additional_xml, departure, vtype_id

#: Options the session sets itself; ``simulation.sumo.extra_args`` may not name them.
FIXED_OPTIONS: frozenset[str] = frozenset({
    "-n", "--net-file", "-a", "--additional-files", "-r", "--route-files", "-c", "--configuration-file",
    "--step-length", "--seed", "--random", "--begin", "-b", "--end", "-e",
    "--collision.action", "--collision.mingap-factor", "--collision.check-junctions",
    "--time-to-teleport", "--time-to-teleport.highways", "--lanechange.duration",
    "--error-log", "--fcd-output", "--lateral-resolution",
}) | OUTPUT_OPTIONS

_KEEP_ROUTE_FREE = 2  # moveToXY: place anywhere, keep the exact pose (docs/sumo.md, 'Driving a vehicle from outside')
#: moveToXY's lane search radius on route roads [m] (SUMO's default: 100 m). Its cost grows with
#: the shape points of every lane whose box lies within the radius (long curved edges have many,
#: measured: 40 -> 32 us per call on the S-bend, 15 -> 6 us with 50 m edges). A commanded front
#: bumper is never more than half a lane + the command checker's 1 m margin + the front's lateral
#: swing (< 3 m in all) from a lane centre of its route, so 10 m keeps the same match. SUMO accepts
#: a point with no lane in reach and reports lane "" (as far off the road with the default).
_MATCH_THRESHOLD_M = 10.0

# Process-wide guard (not configuration): libsumo holds exactly one simulation per process.
_active: list["SumoSession"] = []


class SimError(RuntimeError):
    """A fault of the simulation. ``kind``: ``"sumo_error"`` (SUMO raised), ``"insertion"`` (a
    vehicle could not be inserted), ``"vanished"`` (a vehicle disappeared without arriving),
    ``"teleport"`` (SUMO teleported a vehicle), ``"closed"`` (used after close)."""

    def __init__(self, kind: str, message: str, vehicle_id: str = ""):
        self.kind = kind
        self.vehicle_id = vehicle_id
        super().__init__(message)


class SessionActiveError(RuntimeError):
    """A second simulation was started in a process that already runs one."""


@dataclass(frozen=True, slots=True)
class StepReport:
    """What one ``step`` produced besides motion: listed vehicles that arrived (reached the end
    of their route) and SUMO's collision reports ``(time_s, collider, victim)`` (any vehicles,
    background ones included). Falsy when empty."""

    arrived: tuple[str, ...] = ()
    collisions: tuple[tuple[float, str, str], ...] = ()

    def __bool__(self) -> bool:
        return bool(self.arrived or self.collisions)


_QUIET = StepReport()


class SumoSession:
    """Context manager around one SUMO simulation of ``scenario``.

    ``with SumoSession(scenario, fcd_path=...) as sim:`` starts SUMO and inserts every vehicle at
    its initial state; then per step ``sim.read(vid)`` / ``sim.apply(vid, cmd)`` / ``sim.step()``.
    ``fcd_path`` also writes SUMO's FCD output there (``.xml``, or ``.csv``/``.parquet``);
    ``output_dir`` receives the SUMO outputs the scenario's ``outputs`` asks for (tripinfo,
    statistics, SSM: :mod:`hgtp_sumo.sim.outputs`), complete once the session is closed.
    ``backend`` says which SUMO to talk to (:class:`~hgtp_sumo.sim.backend.BackendSpec`; libsumo
    by default).
    """

    def __init__(
        self, scenario: Scenario, *, fcd_path: str | Path | None = None, output_dir: str | Path | None = None,
        limits: CommandLimits = DEFAULT_LIMITS, backend: BackendSpec = LIBSUMO,
    ):
        cfg = scenario.config
        self.scenario = scenario
        self.road = scenario.road
        self.dt_s = float(cfg.simulation.step_s)
        self.limits = limits
        self._checker = CommandChecker(self.road, self.dt_s, limits)
        self.fcd_path = Path(fcd_path) if fcd_path is not None else None
        self.output_dir = Path(output_dir) if output_dir is not None else None
        self.backend = backend
        self._sumo = Backend(backend)
        #: sumo-gui's drawing of the ego's plan and prediction (:mod:`hgtp_sumo.sim.gui`); with --gui.
        self.overlay = None
        vehicles = cfg.vehicles
        #: All vehicle ids, ego first.
        self.vehicle_ids: tuple[str, ...] = tuple(v.id for v in vehicles)
        #: Ids of vehicles moved by SUMO's own driver model.
        self.sumo_driven: frozenset[str] = frozenset(v.id for v in vehicles if isinstance(v.driver, SumoDriver))
        self._length = {v.id: float(v.length_m) for v in vehicles}
        self._half = {v.id: 0.5 * float(v.length_m) for v in vehicles}
        self._width = {v.id: float(v.width_m) for v in vehicles}
        self._last: dict[str, tuple[float, float, float, float]] = {}
        self._present: set[str] = set()  # filled and emptied in place, never replaced (live_ids)
        self._step = 0
        self._running = False
        self._tmp: Path | None = None
        # Road frame constants, cached for the per-step conversions (frames.py has the equations).
        self._ox, self._oy = self.road.origin_xy
        self._tx, self._ty = self.road.direction_xy
        self._theta = self.road.heading_rad
        #: Route roads: the curvilinear frame (scalar numba calls); None on the straight road.
        self._line = self.road.line
        #: the line's frame kernels' arguments (nodes, spacing, search window), for the per-step
        #: calls without ReferenceLine's wrappers
        self._frame_args = (self._line._G, self._line.ds_m, self._line._w) if self._line is not None else ()
        self._lanes = self.road.lanes
        self._hint: dict[str, float] = {}
        #: Approach lanes (LaneTable in the road frame) of vehicles with their own route.
        self._approach = {vid: vr.approach for vid, vr in scenario.vehicle_routes.items() if vr.approach is not None}
        self._checkers = {vid: CommandChecker(self.road, self.dt_s, limits, a) for vid, a in self._approach.items()}
        #: each externally driven vehicle's command test (``CommandChecker.problem``), bound once
        self._problem = {vid: self._checkers.get(vid, self._checker).problem
                         for vid in self.vehicle_ids if vid not in self.sumo_driven}
        #: Background traffic (``traffic:``): the ego's observer, built at start (sim/traffic.py).
        self.traffic = None
        self._traffic_cfg = cfg.traffic
        #: Events of the start (e.g. background cars cleared for the insertion): (time, kind, vehicle, detail).
        self.start_events: list[tuple[float, str, str, str]] = []
        #: Background cars removed to make room for the listed vehicles at their insertion.
        self.cleared: tuple[str, ...] = ()
        #: Clears SUMO's stale next-lane marks of the externally driven cars (sim/shadow.py); only
        #: where SUMO drives a car that could react to one (continuous lane changes on).
        self.shadows = None
        #: SUMO's lists of the last step (background traffic only): arrived and teleported ids.
        self.last_arrived: tuple[str, ...] = ()
        self.last_teleported: tuple[str, ...] = ()

    # ------------------------------------------------------------------------------ lifecycle
    def __enter__(self) -> "SumoSession":
        self.start()
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    @property
    def running(self) -> bool:
        return self._running

    @property
    def step_index(self) -> int:
        """Steps done since insertion (0 right after insertion)."""
        return self._step

    @property
    def time_s(self) -> float:
        """Episode time [s]: ``step_index * dt``."""
        return self._step * self.dt_s

    def is_present(self, vid: str) -> bool:
        """True while ``vid`` is in the simulation (inserted, not arrived or vanished)."""
        return vid in self._present

    @property
    def present(self) -> frozenset[str]:
        """Ids of the vehicles currently in the simulation."""
        return frozenset(self._present)

    @property
    def live_ids(self) -> set[str]:
        """The session's own set of the ids in the simulation, kept up to date as vehicles arrive
        or vanish (the same set for the whole session): ``vid in live_ids`` is :meth:`is_present`
        without a method call, for the per-step loop. Read only; :attr:`present` is a copy."""
        return self._present

    def _options(self, add_file: Path, err_file: Path) -> list[str]:
        sim = self.scenario.config.simulation
        for arg in sim.sumo.extra_args:
            if arg.split("=", 1)[0] in FIXED_OPTIONS:
                raise ConfigError(
                    self.scenario.source, "simulation.sumo.extra_args",
                    f"'{arg}' overrides an option the simulation sets itself ({', '.join(sorted(FIXED_OPTIONS))})",
                )
        opts = [
            "-n", str(self.road.net_path), "-a", str(add_file),
            "--step-length", repr(self.dt_s), "--seed", str(sim.seed), "--begin", "0",
            "--collision.action", "warn", "--collision.mingap-factor", "0", "--collision.check-junctions", "true",
            "--time-to-teleport", "-1", "--lanechange.duration", repr(float(sim.sumo.lanechange_duration_s)),
            "--no-step-log", "true", "--no-warnings", "true", "--duration-log.disable", "true",
            "--error-log", str(err_file),
        ]
        if self.fcd_path is not None:
            self.fcd_path.parent.mkdir(parents=True, exist_ok=True)
            opts += ["--fcd-output", str(self.fcd_path)]
        if self.output_dir is not None:
            self.output_dir.mkdir(parents=True, exist_ok=True)
            opts += output_options(self.scenario.config.outputs, self.output_dir, self.vehicle_ids[0])
        tr = self._traffic_cfg
        if tr is not None and tr.route_files:
            opts += ["-r", ",".join(str(p) for p in tr.route_files)]
        return opts + list(sim.sumo.extra_args)

    @staticmethod
    @contextlib.contextmanager
    def _stderr_to(path: Path):
        """Send file descriptor 2 to ``path`` while SUMO starts: errors in the command line are
        printed before ``--error-log`` takes effect and libsumo raises only 'Could not parse
        commandline options' / 'Process Error' (docs/sumo.md, 'Errors')."""
        try:
            sys.stderr.flush()
            saved = os.dup(2)
        except (OSError, ValueError):  # no usable fd 2 (embedded interpreter): leave it alone
            yield
            return
        try:
            with open(path, "wb") as fh:
                os.dup2(fh.fileno(), 2)
                try:
                    yield
                finally:
                    os.dup2(saved, 2)
        finally:
            os.close(saved)

    def _error_log_tail(self, n: int = 3) -> str:
        if self._tmp is None:
            return ""
        lines: list[str] = []
        for name in ("sumo-start.log", "sumo-errors.log"):
            try:
                text = (self._tmp / name).read_text(errors="replace")
            except OSError:
                continue
            for ln in text.splitlines():
                ln = ln.strip()
                if not ln:
                    continue
                if lines and not ln.startswith(("Error", "Warning")):
                    lines[-1] += " " + ln  # SUMO continues a message on indented lines
                else:
                    lines.append(ln)
        errors = [ln for ln in lines if ln.startswith("Error")] or lines
        return " | ".join(errors[-n:])

    def start(self) -> None:
        """Start SUMO and insert every vehicle at its exact initial state (one step is taken).

        Raises :class:`SessionActiveError` if a simulation already runs in this process,
        :class:`~hgtp_sumo.config.base.ConfigError` for forbidden extra options, and
        :class:`SimError` (kind ``sumo_error``/``insertion``) when SUMO refuses; the session is
        closed again in every failure case.
        """
        if self._running:
            raise SessionActiveError("this SUMO simulation is already running")
        if self._sumo.is_libsumo and (any(a._sumo.is_libsumo for a in _active) or self._sumo.busy()):
            raise SessionActiveError(
                "a SUMO simulation already runs in this process (libsumo allows one per process); "
                "close it first or use a child process"
            )
        # Never let libsumo see an unvalidated net (a truncated file is a SIGSEGV, not an error).
        try:
            check_net_file(self.road.net_path)
        except NetError as exc:
            raise ConfigError(self.scenario.source, "road.net", str(exc)) from None
        self._tmp = Path(tempfile.mkdtemp(prefix="hgtp_sumo_"))
        add_file = self._tmp / "episode.add.xml"
        add_file.write_text(additional_xml(self.scenario), encoding="utf-8")
        try:
            opts = self._options(add_file, self._tmp / "sumo-errors.log")
            _active.append(self)
            self._running = True
            if self._sumo.is_libsumo:
                with self._stderr_to(self._tmp / "sumo-start.log"):
                    self._sumo.start(opts, self.dt_s)
            else:
                self._sumo.start(opts, self.dt_s, stderr_path=self._tmp / "sumo-start.log")
            self._bind()
            if self._traffic_cfg is not None:
                self._warm_up()
            self._insert()
            external = {vid: self._width[vid] for vid in self.vehicle_ids if vid not in self.sumo_driven}
            if (self.scenario.config.simulation.sumo.lanechange_duration_s > 0.0 and external
                    and (self._traffic_cfg is not None or self.sumo_driven)):
                self.shadows = ShadowKeeper(self._vehicle, self._sumo.api.lane, self._sumo.api.edge, external, SUMO_ERRORS)
            if self._traffic_cfg is not None:
                from .traffic import TrafficObserver

                self.traffic = TrafficObserver(self, self.vehicle_ids[0], self._traffic_cfg.observe_radius_m)
            if self.backend.gui:
                from .gui import GuiOverlay

                self.overlay = GuiOverlay(self._sumo.api, self.road, self.vehicle_ids[0])
        except SUMO_ERRORS as exc:
            why = self._error_log_tail() or str(exc)
            self.close()
            raise SimError("sumo_error", f"SUMO failed to start or insert the vehicles: {why}") from None
        except BaseException:
            self.close()
            raise

    def _bind(self) -> None:
        """Per-session bindings of the backend's functions used every step (the hot path)."""
        b = self._sumo
        self._vehicle = b.api.vehicle
        self._simulation = b.api.simulation
        self._get_position = b.raw("vehicle", "getPosition")
        self._get_angle = b.raw("vehicle", "getAngle")
        self._get_speed = b.raw("vehicle", "getSpeed")
        self._move_to_xy = b.raw("vehicle", "moveToXY")
        self._set_speed = b.raw("vehicle", "setSpeed")
        self._id_count = b.raw("vehicle", "getIDCount")
        self._sim_step = b.raw("simulation", "step")
        self._arrived_ids = b.raw("simulation", "getArrivedIDList")
        self._teleport_ids = b.raw("simulation", "getStartingTeleportIDList")
        self._collisions = b.raw("simulation", "getCollisions")
    def _warm_up(self) -> None:
        """Run the background traffic alone for ``traffic.warmup_s``, then remove the background
        cars in the insertion zones of the listed vehicles (config/traffic.py), recorded."""
        tr = self._traffic_cfg
        for _ in range(int(round(tr.warmup_s / self.dt_s))):
            self._sim_step()
        if not self.vehicle_ids:
            return
        cleared = self._clear_insertion_zones()
        if cleared:
            self.start_events.append((0.0, "insertion_clear", ",".join(cleared),
                                      f"removed {len(cleared)} background car(s) from the listed vehicles' insertion zones: "
                                      + ", ".join(cleared)))
        self.cleared = tuple(cleared)

    def _clear_insertion_zones(self) -> list[str]:
        """Background cars whose footprint reaches into a listed vehicle's insertion zone (its
        footprint extended by ``max(min_gap_m, headway_s * start speed)`` ahead and behind, in its
        lateral band) are removed; returns their ids. Reads every vehicle once (at insertion only)."""
        sc = self.scenario
        ins = self._traffic_cfg.insertion
        zones = []
        for v in sc.config.vehicles:
            gap = max(ins.min_gap_m, ins.headway_s * v.start.speed_mps)
            s, d = sc.start_s(v), sc.start_d(v)
            zones.append((s - 0.5 * v.length_m - gap, s + 0.5 * v.length_m + gap, d, 0.5 * v.width_m))
        edges = self.road.edges
        out = []
        for vid in self._vehicle.getIDList():
            road_id = self._vehicle.getRoadID(vid)
            if road_id not in edges:
                continue  # on a junction or off the scenario's road: cannot block a start on it
            length, width = self._vehicle.getLength(vid), self._vehicle.getWidth(vid)
            x, y = self._vehicle.getPosition(vid)
            phi = math.radians(90.0 - self._vehicle.getAngle(vid))
            xc, yc = x - 0.5 * length * math.cos(phi), y - 0.5 * length * math.sin(phi)
            hint = (self.road.edge_starts_m[edges.index(road_id)] if self.road.edge_starts_m else 0.0) + self._vehicle.getLanePosition(vid)
            s, d = self.road.to_road(xc, yc, hint) if self._line is not None else self.road.to_road(xc, yc)
            for lo, hi, dz, hw in zones:
                if s + 0.5 * length >= lo and s - 0.5 * length <= hi and abs(d - dz) < hw + 0.5 * width:
                    out.append(vid)
                    break
        for vid in out:
            self._vehicle.remove(vid)
        return out

    def _insert(self) -> None:
        _vehicle, _simulation = self._vehicle, self._simulation
        sc = self.scenario
        for v in sc.config.vehicles:
            s, d, psi, speed = sc.start_s(v), sc.start_d(v), sc.start_heading(v), v.start.speed_mps
            # the route from the edge the vehicle starts on (SUMO departs on a route's first edge)
            route_id, _, lane, pos = departure(sc, v)
            if self._line is not None:
                self._hint[v.id] = s
            _vehicle.add(
                v.id, route_id, typeID=vtype_id(v.id), depart="now",
                departLane=str(lane), departPos=repr(pos), departSpeed=repr(float(speed)),
            )
            x, y, angle = self._to_sumo(v.id, s, d, psi)
            _vehicle.moveToXY(v.id, "", -1, x, y, angle, _KEEP_ROUTE_FREE)
            if v.id in self.sumo_driven:
                if not v.driver.lane_changing:
                    _vehicle.setLaneChangeMode(v.id, 0)
            else:
                _vehicle.setSpeedMode(v.id, 0)
                _vehicle.setLaneChangeMode(v.id, 0)
                _vehicle.setSpeed(v.id, float(speed))
        _simulation.step()
        known = set(_vehicle.getIDList())
        missing = [vid for vid in self.vehicle_ids if vid not in known]
        if missing:
            why = self._error_log_tail()
            raise SimError(
                "insertion", f"SUMO did not insert vehicle(s) {', '.join(missing)}" + (f": {why}" if why else ""),
                vehicle_id=missing[0],
            )
        self._present.clear()
        self._present.update(self.vehicle_ids)
        self._step = 0

    def close(self) -> None:
        """Close SUMO (idempotent; safe after failures) and remove the session's temp files."""
        if self._running:
            try:
                self._sumo.close()
            except SUMO_ERRORS:
                pass  # already closed or never fully started: nothing left to release
            self._running = False
        if self in _active:
            _active.remove(self)
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None

    # ------------------------------------------------------------------------------ frames
    def _to_sumo(self, vid: str, s: float, d: float, psi: float) -> tuple[float, float, float]:
        if self._line is not None:
            G, ds, _ = self._frame_args
            xc, yc, th = _to_xy1(float(s), float(d), G, ds)
            phi = th + psi
            half = self._half[vid]
            angle = math.fmod(90.0 - math.degrees(phi), 360.0)
            return xc + half * math.cos(phi), yc + half * math.sin(phi), angle + 360.0 if angle < 0.0 else angle
        # frames.road_to_sumo, inlined with cached constants (hot path)
        phi = self._theta + psi
        c, si = math.cos(phi), math.sin(phi)
        half = self._half[vid]
        tx, ty = self._tx, self._ty
        x = self._ox + s * tx - d * ty + half * c
        y = self._oy + s * ty + d * tx + half * si
        angle = math.fmod(90.0 - math.degrees(phi), 360.0)
        return x, y, angle + 360.0 if angle < 0.0 else angle

    def sumo_lane(self, vid: str, s_m: float, d_m: float) -> tuple[str, int, str]:
        """The SUMO lane ``(edge, index, id)`` at ``(s, d)`` for ``vid``: the road's lane there, or,
        for a car with an approach (its own route, e.g. an on-ramp) that is off the road's lanes,
        the nearest lane of its approach at that ``s`` (the road frame alone cannot name it)."""
        approach = self._approach.get(vid)
        if approach is not None and self.road.lanes_at(s_m).lane_of(d_m) < 0:
            got = approach.sumo_lane(s_m, d_m)
            if got is not None:
                return got
        return self.road.sumo_lane(s_m, d_m)

    def _fault(self, vid: str, exc: BaseException) -> SimError:
        if not self._running:
            return SimError("closed", "the simulation is closed", vid)
        try:
            known = vid in self._vehicle.getIDList()
        except SUMO_ERRORS:
            known = True
        if not known:
            self._present.discard(vid)
            return SimError(
                "vanished", f"vehicle '{vid}' vanished from the simulation at t={self.time_s:.2f} s "
                "(it neither arrived nor teleported)", vid,
            )
        return SimError("sumo_error", f"SUMO raised for vehicle '{vid}' at t={self.time_s:.2f} s: {exc}", vid)

    # ------------------------------------------------------------------------------ faults
    def inject(self, kind: str, vehicle_id: str | None = None, other: str | None = None) -> bool:
        """Inject a simulation fault (scenario ``faults``, for reliability tests).

        ``remove_vehicle``: SUMO removes the vehicle (it then never arrives: a vanished vehicle);
        ``teleport``: SUMO moves the vehicle 60 m ahead in one step (what a teleport looks like to
        the controller); ``sumo_error``: the simulation is closed underneath the session, so the
        next SUMO call raises as it would after a SUMO failure; ``kill_process``: SIGKILL to this
        process (a crashed batch worker); ``collide``: ``vehicle_id`` is moved onto ``other`` (its
        centre 1 m behind the other's centre, same heading). Background vehicles are moved in
        SUMO's x-y plane. Returns False (nothing done) when a background target is not in the
        simulation.
        """
        if vehicle_id is not None and vehicle_id not in self._length and kind in ("remove_vehicle", "teleport", "collide"):
            return self._inject_background(kind, vehicle_id, other)
        if kind == "collide":
            return self._inject_background(kind, vehicle_id, other)
        if kind == "remove_vehicle":
            self._vehicle.remove(vehicle_id)
        elif kind == "teleport":
            s, d, psi, _ = self._last[vehicle_id]
            x, y, angle = self._to_sumo(vehicle_id, s + 60.0, d, psi)
            self._vehicle.moveToXY(vehicle_id, "", -1, x, y, angle, _KEEP_ROUTE_FREE)
        elif kind == "sumo_error":
            self._sumo.api.close()
        elif kind == "kill_process":
            os.kill(os.getpid(), 9)
        else:
            raise ValueError(f"not a simulation fault: {kind!r}")
        return True

    def _inject_background(self, kind: str, vid: str, other: str | None) -> bool:
        try:
            if kind == "remove_vehicle":
                self._vehicle.remove(vid)
                return True
            if kind == "teleport":
                x, y = self._vehicle.getPosition(vid)
                angle = self._vehicle.getAngle(vid)
                phi = math.radians(90.0 - angle)
                self._vehicle.moveToXY(vid, "", -1, x + 60.0 * math.cos(phi), y + 60.0 * math.sin(phi), angle, _KEEP_ROUTE_FREE)
                return True
            # collide: centre 1 m behind the other's centre
            x, y = self._vehicle.getPosition(other)
            angle = self._vehicle.getAngle(other)
            phi = math.radians(90.0 - angle)
            shift = 0.5 * self._vehicle.getLength(other) - 0.5 * self._vehicle.getLength(vid) + 1.0
            self._vehicle.moveToXY(vid, "", -1, x - shift * math.cos(phi), y - shift * math.sin(phi), angle, _KEEP_ROUTE_FREE)
            return True
        except SUMO_ERRORS:
            return False

    # ------------------------------------------------------------------------------ per step
    def read(self, vid: str) -> tuple[float, float, float, float]:
        """Observed ``(s, d, heading, speed)`` of ``vid`` [m, m, rad, m/s], road frame, centre of
        the vehicle. Raises :class:`SimError` (``vanished``/``sumo_error``)."""
        try:
            x, y = self._get_position(vid)
            angle = self._get_angle(vid)
            speed = self._get_speed(vid)
        except SUMO_ERRORS as exc:
            raise self._fault(vid, exc) from None
        phi = math.radians(90.0 - angle)
        half = self._half[vid]
        if self._line is not None:
            s, d, th, _ = _to_frame1(float(x - half * math.cos(phi)), float(y - half * math.sin(phi)),
                                     float(self._hint.get(vid, math.nan)), *self._frame_args)
            self._hint[vid] = s
            psi = phi - th
            if not -math.pi < psi <= math.pi:
                psi = wrap_angle(psi)
            out = (s, d, psi, speed)
            self._last[vid] = out
            return out
        # frames.sumo_to_road, inlined with cached constants (hot path)
        dx = x - half * math.cos(phi) - self._ox
        dy = y - half * math.sin(phi) - self._oy
        tx, ty = self._tx, self._ty
        psi = phi - self._theta
        if not -math.pi < psi <= math.pi:
            psi = wrap_angle(psi)
        out = (dx * tx + dy * ty, -dx * ty + dy * tx, psi, speed)
        self._last[vid] = out
        return out

    def state(self, vid: str) -> VehicleState:
        """Observed state of ``vid`` as a :class:`~hgtp_sumo.types.VehicleState`."""
        s, d, psi, v = self.read(vid)
        return VehicleState(s, d, psi, v, self._length[vid], self._width[vid])

    def merge_handover(self):
        """The ego's :class:`~hgtp_sumo.sim.cooperation.MergeHandover` in this simulation."""
        from .cooperation import MergeHandover

        return MergeHandover(self._vehicle, self._sumo.api.lane, self.vehicle_ids[0])

    def check(self, vid: str, cmd: Command) -> None:
        """Raise :class:`InvalidCommandError` unless ``cmd`` is a plausible next state of ``vid``
        from its last observed state (``read`` must have been called this step)."""
        last = self._last.get(vid)
        problem = self._problem.get(vid)
        if problem is None or last is None:
            if vid in self.sumo_driven:
                raise InvalidCommandError(vid, self.time_s, "vehicle is driven by SUMO; it takes no commands")
            if last is None:
                raise InvalidCommandError(vid, self.time_s, "no observed state to command from (call read first)")
            problem = self._checker.problem  # a vehicle the scenario does not list: the road's bounds
        why = problem(cmd, last[0], last[1], last[3])
        if why is not None:
            raise InvalidCommandError(vid, self.time_s, why)

    def apply(self, vid: str, cmd: Command, *, checked: bool = False) -> None:
        """Send ``cmd`` (target pose and speed at t + dt) for the externally driven ``vid``:
        ``moveToXY`` keepRoute 2 + ``setSpeed``. Validates first unless ``checked``; raises
        :class:`InvalidCommandError` (nothing sent) or :class:`SimError`."""
        if not checked:
            self.check(vid, cmd)
        try:
            if self._line is None:
                # _to_sumo's straight-road case, inlined (the per-step path)
                phi = self._theta + cmd.heading_rad
                half = self._half[vid]
                tx, ty = self._tx, self._ty
                s, d = cmd.s_m, cmd.d_m
                angle = math.fmod(90.0 - math.degrees(phi), 360.0)
                self._move_to_xy(vid, "", -1, self._ox + s * tx - d * ty + half * math.cos(phi),
                                 self._oy + s * ty + d * tx + half * math.sin(phi),
                                 angle + 360.0 if angle < 0.0 else angle, _KEEP_ROUTE_FREE)
            else:
                x, y, angle = self._to_sumo(vid, cmd.s_m, cmd.d_m, cmd.heading_rad)
                # the edge/lane hints of the lane the car is in (internal junction lanes: no hint)
                if vid in self._approach:
                    e, i, lid = self.sumo_lane(vid, cmd.s_m, cmd.d_m)
                else:  # Road.sumo_lane's route case, without its layers (the per-step path)
                    got = self._lanes.sumo_lane(cmd.s_m, cmd.d_m)
                    if got is None:
                        raise ValueError(f"no lane at s={cmd.s_m:.1f} m")
                    e, i, lid = got
                if lid.startswith(":"):
                    e, i = "", -1
                self._move_to_xy(vid, e, i, x, y, angle, _KEEP_ROUTE_FREE, _MATCH_THRESHOLD_M)
            self._set_speed(vid, cmd.speed_mps)
            if self.shadows is not None:
                self.shadows.sync(vid)
            if self.overlay is not None and vid == self.vehicle_ids[0]:
                self.overlay.update(cmd, self._width[vid])
        except SUMO_ERRORS as exc:
            raise self._fault(vid, exc) from None

    def step(self) -> StepReport:
        """Advance SUMO by one step and check what happened. Returns arrivals and SUMO's collision
        reports; raises :class:`SimError` for a teleport, a vanished vehicle or a SUMO error."""
        if not self._running:
            raise SimError("closed", "the simulation is closed")
        try:
            self._sim_step()
            self._step += 1
            arrived = self._arrived_ids()
            teleported = self._teleport_ids()
            collisions = self._collisions()
            traffic = self.traffic
            # the count finds a vanished listed vehicle; with background traffic its next read does
            count = self._id_count() if traffic is None else 0
        except SUMO_ERRORS as exc:
            why = self._error_log_tail(1)
            raise SimError("sumo_error", f"SUMO raised at t={self.time_s:.2f} s: {exc}" + (f" ({why})" if why else "")) from None
        if teleported:
            ours = [vid for vid in teleported if vid in self._present]
            if ours:
                raise SimError("teleport", f"SUMO teleported vehicle '{ours[0]}' at t={self.time_s:.2f} s", ours[0])
        if arrived:
            self._present.difference_update(arrived)
        if traffic is not None:
            self.last_arrived, self.last_teleported = arrived, teleported
            traffic.note_departed(self._simulation.getDepartedIDList())
            if not collisions:
                return StepReport(tuple(a for a in arrived if a in self._length)) if arrived else _QUIET
        elif count != len(self._present):
            known = set(self._vehicle.getIDList())
            gone = [vid for vid in self.vehicle_ids if vid in self._present and vid not in known]
            if gone:
                self._present.difference_update(gone)
                raise SimError(
                    "vanished", f"vehicle '{gone[0]}' vanished from the simulation at t={self.time_s:.2f} s "
                    "(it neither arrived nor teleported)", gone[0],
                )
        if not arrived and not collisions:
            return _QUIET
        t = self.time_s
        return StepReport(
            tuple(a for a in arrived if a in self._length),
            tuple((t, c.collider, c.victim) for c in collisions),
        )
