"""The controller as a library: drop the ego's planner into your own SUMO loop.

    import libsumo                                   # or: import traci / a traci connection
    from hgtp_sumo import Controller

    ctl = Controller.from_yaml("controller.yaml", ego_id="ego")   # or Controller.from_config({...})
    libsumo.start(["sumo", "-c", "my.sumocfg"])
    while libsumo.simulation.getMinExpectedNumber() > 0:
        out = ctl.step(libsumo)                      # observe, plan, shield, apply the ego's command
        libsumo.simulationStep()                     # you keep stepping

Per ``step(sumo)``: before the ego departs nothing happens (``out.active`` False); at its first
step in the simulation the controller takes it over -- the road frame of *its own SUMO route*
(:mod:`hgtp_sumo.road`), its dimensions from its vType, speed mode 0 and lane-change mode 0 -- and
from then on observes it and the cars near it (:mod:`hgtp_sumo.sim.ego_link`), asks the driver
(the safety envelope of :mod:`hgtp_sumo.safety` in between, on by default) for a command, checks
it, and sends it. ``step`` returns a :class:`ControlStep`: the command, the replan and shield
diagnostics, the car the planner played against, what was observed. A command that fails the
checks is never sent: :class:`ControllerError` is raised instead. Within ``end_margin_m`` of its
route's end the ego is handed back to SUMO (``out.done``), which then drives it to its arrival.

Where the ego's lane does not continue along its route and the lane it must change into is
dense, or the safety envelope refuses its lane change there, or the ego stands there, SUMO's own
driver (its vType's limits, LC2013) drives the ego for that lane change
(:class:`hgtp_sumo.sim.cooperation.MergeHandover`, as in scenario runs): SUMO's drivers open a
gap only for a SUMO lane changer, and a planner-driven ego that cannot get in would wait at its
lane's end while the target lane moves. The planner and its envelope keep deciding on every step
(an emergency brake for another car takes the ego back and is sent); the ego is taken back once
it is in a lane that continues. ``ControlStep.sumo_drives`` says when SUMO moved it,
``Controller.merge_handover.changes`` when and why it changed hands.

SUMO's step may be any multiple of 0.1 s up to 1.0 s (:func:`hgtp_sumo.config.sumocfg.decisions_per_step`):
the driver still decides every 0.1 s. One ``step(sumo)`` observes once, then runs ``n = step / 0.1``
decisions: the first from the observation, each next one from the ego's commanded state of the
decision before and the other cars moved on at their observed speed and heading for 0.1 s (what
can be known inside one SUMO step); each decision is checked like a sent command, and the pose of
the last one -- the ego at the end of SUMO's step -- is sent. The safety envelope's response time
grows by the step beyond 0.1 s (``safety.response_time_s + step - 0.1``): the ego's reaction to
what it sees comes up to one SUMO step later. The handback comes one step's travel earlier too,
so the last command never reaches past the route's end. Deciding every 0.1 s rather than once per
SUMO step keeps the planners at the decision period their value tables and horizons are built for.

Besides its SUMO route's end, the ego's trip may end as a fault: ``left_route`` when SUMO's route
of the ego no longer holds the road it is driven on (another client or a rerouting device changed
it), or SUMO puts it on an edge off that road. ``stalled_at_s`` says, as it happens, when the ego
began a stall by the trip's rule (:class:`hgtp_sumo.metrics.trip.StallWatch`: below 1 m/s for 10 s
with its lane free 50 m ahead; NaN while none), and ``reached_handback`` whether it got to its
handback point; a whole run is judged as a trip by :func:`hgtp_sumo.metrics.trip.judge_trip`
(what ``attach`` does).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from ..config.controller import ControllerConfig, load_controller, parse_controller
from ..types import Command, Observation, ReplanInfo, ShieldInfo, VehicleState


class ControllerError(RuntimeError):
    """The controller cannot go on (bad step length, invalid command, the ego vanished)."""


@dataclass(frozen=True)
class ControlStep:
    """What one :meth:`Controller.step` did.

    ``active``: the controller drove the ego this step; ``done``: it has handed the ego back
    (route end, or the ego left the simulation) and does nothing any more; ``fault``: why that
    handback was a fault, '' when it was not: ``vanished`` (the ego could not be observed: it left
    the simulation or SUMO raised), ``command_not_honoured`` (SUMO did not put it where it was
    commanded) or ``left_route`` (its SUMO route or edge is off the road it is driven on), with
    the ``reason``; ``command``: the command sent (the last decision of the step), ``decisions``:
    every 0.1 s decision of the step in order (one at 0.1 s steps); ``shield``: the first
    intervention of the envelope among them; ``time_s``: episode
    time since the takeover [s]; ``states``: the ego and the observed cars as the driver saw them
    (road frame, ego first; a car on a lane feeding the route where it will join the route,
    ``EgoLink.joining``); ``partner``: the car the planner played against (None: none near).
    """

    active: bool
    done: bool = False
    fault: str = ""
    time_s: float = math.nan
    command: Command | None = None
    states: Mapping[str, VehicleState] = field(default_factory=dict)
    partner: str | None = None
    replan: ReplanInfo | None = None
    shield: ShieldInfo | None = None
    reason: str = ""
    decisions: tuple[Command, ...] = ()
    #: SUMO's own driver moves the ego in the coming step (a merge into a dense lane; the
    #: module docstring): ``command`` was decided and checked but not sent
    sumo_drives: bool = False

    @property
    def failed(self) -> bool:
        """The handback was a fault (``fault``)."""
        return bool(self.fault)


_IDLE = ControlStep(active=False)


def road_for_route(net: str | Path, edges: list[str] | tuple[str, ...], vclass: str | None = "passenger"):
    """The road frame of a SUMO route: one straight edge -> the exact affine frame; otherwise the
    route-following frame (:func:`hgtp_sumo.road.load_road`) over the lanes ``vclass`` may use."""
    from ..road import NetError, load_road

    if len(edges) == 1:
        try:
            return load_road(net, edges[0])
        except NetError:
            pass
    return load_road(net, route=list(edges), vclass=vclass)


class Controller:
    """The ego's planner inside the user's own loop (see the module docstring)."""

    def __init__(self, config: ControllerConfig, *, ego_id: str | None = None, ego_type: str | None = None,
                 net: str | Path | None = None, source: str | Path | None = None):
        if (ego_id is None) == (ego_type is None):
            raise ValueError("give exactly one of ego_id or ego_type")
        self.config = config
        self.ego_id = ego_id
        self.ego_type = ego_type
        self.net = Path(net) if net is not None else None
        self.source = source
        self.road = None
        self.policy = None
        self.link = None
        self.merge_handover = None
        self._checker = None
        self._k = 0
        self._sent: Command | None = None  # the command applied at the previous step
        self._t0 = math.nan
        self._done = False
        self._dt = 0.1  # the decision period [s]
        self._n = 1  # decisions per SUMO step
        self._route_edges: frozenset[str] = frozenset()
        from ..metrics.trip import StallWatch

        self._stall = StallWatch()
        #: the ego got to its handback point (its route's end less ``end_margin_m``)
        self.reached_handback = False
        self._inner = self._build_driver()

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_config(cls, config: ControllerConfig | Mapping[str, Any] | None = None, *, ego_id: str | None = None,
                    ego_type: str | None = None, net: str | Path | None = None) -> "Controller":
        """From settings (a :class:`ControllerConfig` or plain data with its keys; None: the
        defaults, ``hierarchical_3d`` behind the safety envelope)."""
        if config is None:
            config = load_controller()
        elif not isinstance(config, ControllerConfig):
            config = parse_controller(dict(config), "Controller.from_config")
        return cls(config, ego_id=ego_id, ego_type=ego_type, net=net)

    @classmethod
    def from_yaml(cls, path: str | Path, *, ego_id: str | None = None, ego_type: str | None = None,
                  overrides: list[str] | tuple[str, ...] = (), net: str | Path | None = None) -> "Controller":
        """From a controller YAML file (:mod:`hgtp_sumo.config.controller`) and ``--set``-style overrides."""
        return cls(load_controller(path, overrides), ego_id=ego_id, ego_type=ego_type, net=net, source=path)

    def _vehicle_config(self, length_m: float = 4.5, width_m: float = 1.8):
        from ..config.scenario import StartState, VehicleConfig

        return VehicleConfig.model_construct(
            id=self.ego_id or "ego", start=StartState.model_construct(s_m=0.0, lane=0, speed_mps=0.0, heading_rad=0.0),
            length_m=length_m, width_m=width_m, driver=self.config.driver)

    def _build_driver(self):
        """The driver policy (value tables loaded or built now, not at the takeover)."""
        from ..policies.registry import factory

        return factory(self.config.driver.type)(self._vehicle_config(), None)

    # ------------------------------------------------------------------ the loop
    @property
    def active(self) -> bool:
        """True between the takeover and the handback."""
        return self.link is not None and not self._done

    @property
    def stalled_at_s(self) -> float:
        """Episode time [s] at which the ego began a stall (module docstring); NaN while none."""
        return self._stall.stalled_at_s

    @property
    def unchecked_models(self) -> dict[str, int] | None:
        """The other cars seen so far whose car-following model the envelope's courtesy criterion
        does not know (W99, ACC, ...; checked by RSS only), by model; None before the takeover."""
        return None if self.link is None else dict(sorted(self.link.unchecked_models.items()))

    def _find_ego(self, api) -> str | None:
        if self.ego_id is not None:
            return self.ego_id if self.ego_id in api.vehicle.getIDList() else None
        for vid in api.simulation.getDepartedIDList():
            if api.vehicle.getTypeID(vid) == self.ego_type:
                return vid
        return None

    @staticmethod
    def _sim_path(api, part: str) -> Path:
        """A file path as SUMO reports it (``simulation.getOption``). SUMO has already resolved a
        configuration's relative paths against the working directory (``-c user/x.sumocfg`` gives
        ``user/x.rou.xml``), and a command-line path is relative to it: the path as given when it
        exists, else joined to the configuration file's folder (a SUMO started elsewhere)."""
        p = Path(part)
        if p.is_absolute() or p.exists():
            return p
        cfg = ""
        try:
            cfg = api.simulation.getOption("configuration-file")
        except Exception:
            pass
        return (Path(cfg).parent if cfg else Path(os.getcwd())) / p

    def _net_path(self, api) -> Path:
        if self.net is not None:
            return self.net
        return self._sim_path(api, api.simulation.getOption("net-file"))

    def _sim_files(self, api, option: str) -> list[Path]:
        """The files of SUMO option ``option`` (comma-separated, :meth:`_sim_path`); [] when the
        option is unset or unreadable."""
        try:
            value = api.simulation.getOption(option)
        except Exception:
            return []
        return [self._sim_path(api, part.strip()) for part in str(value or "").split(",") if part.strip()]

    def _car_following_models(self, api) -> dict[str, tuple[str, float]]:
        """``vType id -> (model, delta)`` of the simulation's route and additional files (the same
        parser as the scenario runner's, :func:`hgtp_sumo.sim.vtypes.route_file_car_following`), so
        the envelope's courtesy criterion sees the other cars' models; SUMO's ``DEFAULT_VEHTYPE``
        is Krauss."""
        from ..sim.vtypes import (
            SUMO_DEFAULT_CF_MODEL,
            SUMO_DEFAULT_IDM_DELTA,
            route_file_car_following,
        )

        out = {"DEFAULT_VEHTYPE": (SUMO_DEFAULT_CF_MODEL, SUMO_DEFAULT_IDM_DELTA)}
        out.update(route_file_car_following(self._sim_files(api, "route-files") + self._sim_files(api, "additional-files")))
        return out

    def take_over(self, api) -> None:
        """Take the ego over now (``step`` calls this at the ego's first step)."""
        from ..policies.shield import with_safety
        from ..sim.commands import DEFAULT_LIMITS, CommandChecker, CommandLimits
        from ..sim.ego_link import EgoLink

        from ..config.sumocfg import STEP_S, decisions_per_step, step_problem

        step_s = float(api.simulation.getDeltaT())
        n = decisions_per_step(step_s)
        if n is None:
            raise ControllerError(f"the simulation's step-length: {step_problem(step_s)}")
        dt = STEP_S
        vid = self.ego_id
        edges = list(api.vehicle.getRoute(vid))
        try:
            self.road = road_for_route(self._net_path(api), edges, api.vehicle.getVehicleClass(vid))
        except Exception as exc:  # NetError and sumolib's own: one line naming the route
            raise ControllerError(f"cannot build the road of '{vid}''s route {edges}: {exc}") from None
        self._fit_to_road(api, vid)
        link = EgoLink(api, vid, self.road, self.config.observe_radius_m, self._car_following_models(api))
        self._inner.vehicle_id = vid  # (found by vType: known only now)
        safety = self.config.safety
        if n > 1:  # the ego answers what it sees up to one SUMO step later
            safety = safety.model_copy(update={"response_time_s": safety.response_time_s + (n - 1) * dt})
        self.policy = with_safety(self._inner, safety, link.length_m, link.width_m, link.apparent_decel_mps2,
                                  advise_planner=self.config.plan_within_envelope)
        seed = self.config.seed
        if seed is None:
            try:
                seed = int(api.simulation.getOption("seed"))
            except Exception:
                seed = 0
        self.policy.reset(self.road, dt, seed)
        # a command above the vehicle's maxSpeed is refused (the planner never plans one)
        limits = CommandLimits(max_speed_mps=min(DEFAULT_LIMITS.max_speed_mps, self._max_speed_mps + 1e-6))
        self._checker = CommandChecker(self.road, dt, limits,
                                       s_lo_m=-0.5 * link.length_m - DEFAULT_LIMITS.step_slack_m)
        link.take_over()
        from ..sim.cooperation import MergeHandover

        #: SUMO's own driver for a merge into a dense lane (module docstring), with its vType's limits
        self.merge_handover = MergeHandover(api.vehicle, api.lane, vid, sumo_limits=None, when_blocked=True)
        self.link = link
        self._dt = dt
        self._n = n
        self._route_edges = frozenset(edges)
        self._t0 = float(api.simulation.getTime())
        self._k = 0
        self._sent = None

    def _fit_to_road(self, api, vid: str) -> None:
        """The driver's settings fitted to the ego's road and its own speed wish (its
        ``speedFactor`` and vType ``maxSpeed``; :mod:`hgtp_sumo.config.road_fit`), the driver
        rebuilt when they change, then checked against the road."""
        from ..config.road_fit import VehicleSpeed, fit_driver
        from ..tactical.speed_limits import goal_speed_rules

        wish = VehicleSpeed(float(api.vehicle.getSpeedFactor(vid)), float(api.vehicle.getMaxSpeed(vid)))
        driver = fit_driver(self.config.driver, self.road, wish)
        if driver is not self.config.driver:
            self.config = self.config.model_copy(update={"driver": driver})
            self._inner = self._build_driver()
        # its maxSpeed bounds the plans; the goal speeds follow the lane's limit where it is
        set_limits = getattr(self._inner, "set_speed_limits", None)
        if set_limits is not None:
            set_limits(wish.max_speed_mps, *goal_speed_rules(driver, wish))
        self._max_speed_mps = wish.max_speed_mps
        self._check_lane_gains()

    def _check_lane_gains(self) -> None:
        from types import SimpleNamespace

        from ..config.scenario import _check_planners

        cfg = SimpleNamespace(vehicles=(self._vehicle_config(),))
        _check_planners(cfg, self.road, Path(str(self.source or "controller settings")))

    def release(self, reason: str = "") -> None:
        """Hand the ego back to SUMO (idempotent)."""
        if self.link is not None and not self._done:
            self._done = True
            try:
                self.link.release()
            except Exception:  # the ego may have left the simulation already
                pass
        self._reason = reason

    def step(self, sumo) -> ControlStep:
        """The ego's decisions for one SUMO step of the simulation behind ``sumo`` (the libsumo
        module, the traci module or a TraCI connection; module docstring); call it once per
        simulation step, before stepping."""
        if self._done:
            return ControlStep(active=False, done=True, reason=getattr(self, "_reason", ""))
        if self.link is None:
            if self.ego_id is None:
                found = self._find_ego(sumo)
                if found is None:
                    return _IDLE
                self.ego_id = found
            elif self.ego_id not in sumo.vehicle.getIDList():
                return _IDLE
            self.take_over(sumo)
        link = self.link
        t = self._k * self._dt
        from ..sim.errors import SUMO_ERRORS

        try:
            vehicles = link.observe()
        except SUMO_ERRORS as exc:  # the ego left the simulation, or SUMO failed: a fault, not a handback
            self.release(f"the ego could not be observed: {exc}")
            return ControlStep(active=False, done=True, fault="vanished", time_s=t, reason=self._reason)
        ego = vehicles[self.ego_id]
        if self._sent is not None:
            from ..sim.commands import not_honoured

            why = not_honoured(self.ego_id, t, ego.s_m, ego.d_m, ego.speed_mps, self._sent)
            if why is not None:
                self.release(why)
                return ControlStep(active=False, done=True, fault="command_not_honoured", time_s=t,
                                   states=vehicles, reason=self._reason)
        why = self._off_route(sumo)
        if why is not None:
            self.release(why)
            return ControlStep(active=False, done=True, fault="left_route", time_s=t, states=vehicles, reason=self._reason)
        reach = ego.speed_mps * (self._n - 1) * self._dt  # travel within one SUMO step beyond a decision
        self._stall.update(t, ego, [st for vid, st in vehicles.items() if vid != self.ego_id])
        if ego.s_m + 0.5 * ego.length_m + reach >= self.road.length_m - self.config.end_margin_m:
            self.reached_handback = True
            self.release(f"front of '{self.ego_id}' within {self.config.end_margin_m:g} m of its route's end")
            return ControlStep(active=False, done=True, time_s=t, states=vehicles, reason=self._reason)
        decisions: list[Command] = []
        seen = vehicles
        state = ego
        for i in range(self._n):
            if i:
                seen = _advanced(seen, self.ego_id, decisions[-1], self._dt)
                state = seen[self.ego_id]
            obs = Observation(t + i * self._dt, self._k, self._dt, self.ego_id, seen, {})
            try:
                cmd = self.policy.act(obs)
            except BaseException:
                self.release("the driver raised")  # hand the ego back to SUMO before the error propagates
                raise
            if not isinstance(cmd, Command):
                msg = f"the driver returned {type(cmd).__name__}, not a Command, at t={t + i * self._dt:.2f} s"
                self.release(msg)
                raise ControllerError(msg)
            why = self._checker.problem(cmd, state.s_m, state.d_m, state.speed_mps)
            if why is not None:
                msg = f"invalid command for '{self.ego_id}' at t={t + i * self._dt:.2f} s (not sent): {why}"
                self.release(msg)
                raise ControllerError(msg)
            decisions.append(cmd)
            self._k += 1
        # an emergency brake among the step's decisions takes the ego back from SUMO's driver; a
        # refused lane change among them hands it over
        handover = self.merge_handover
        probe = next((c for c in decisions if handover.emergency(c)), None) \
            or next((c for c in decisions if handover.refused(c)), cmd)
        sumo_drives = handover.sumo_drives(t, probe)
        if sumo_drives:
            self._sent = None  # SUMO's driver moves the ego: no pose to honour
        else:
            link.apply(cmd)
            self._sent = cmd
        rp = cmd.replan
        partner = (rp.partner or None) if rp is not None else None
        shield = next((c.shield for c in decisions if c.shield is not None), None)
        return ControlStep(active=True, time_s=t, command=cmd, states=vehicles, partner=partner,
                           replan=cmd.replan, shield=shield, decisions=tuple(decisions), sumo_drives=sumo_drives)

    def _off_route(self, api) -> str | None:
        """Why the ego is no longer on the road it is driven on (its SUMO route lost an edge of
        it, or SUMO put it on an edge off it; junction lanes count as on it), or None."""
        vid = self.ego_id
        route = api.vehicle.getRoute(vid)
        if not self._route_edges.issubset(route):
            lost = sorted(self._route_edges.difference(route))
            return (f"'{vid}' left its route: SUMO's route of it {list(route)} no longer holds edge(s) "
                    f"{lost} of the road it is driven on")
        edge = api.vehicle.getRoadID(vid)
        if edge and not edge.startswith(":") and edge not in self._route_edges:
            return f"'{vid}' left its route: SUMO puts it on edge '{edge}', which is not on its route"
        return None


def _advanced(vehicles: Mapping[str, VehicleState], ego_id: str, cmd: Command, dt_s: float) -> dict[str, VehicleState]:
    """The scene ``dt_s`` [s] on: the ego at its commanded state, every other car moved at its
    speed and heading (road frame, constant velocity)."""
    from dataclasses import replace

    out: dict[str, VehicleState] = {}
    for vid, st in vehicles.items():
        if vid == ego_id:
            out[vid] = replace(st, s_m=cmd.s_m, d_m=cmd.d_m, heading_rad=cmd.heading_rad, speed_mps=cmd.speed_mps)
        else:
            out[vid] = replace(st, s_m=st.s_m + st.speed_mps * math.cos(st.heading_rad) * dt_s,
                               d_m=st.d_m + st.speed_mps * math.sin(st.heading_rad) * dt_s)
    return out

