"""``hgtp-sumo attach SUMOCFG --ego ID``: drive one vehicle of the user's own SUMO configuration.

    .sumocfg ─► config.sumocfg.load_sumocfg (files, options, step 0.1-1 s, the ego in the routes)
             ─► Controller (driver + safety envelope; value tables built before SUMO starts)
             ─► SUMO (libsumo or TraCI) with the user's configuration unchanged, plus the safety
                options below and our outputs; the user's own outputs redirected into the run folder
             ─► step until the ego departs; from then on Controller.step every SUMO step (a decision every 0.1 s); at the
                handback (route end) SUMO drives the ego on to its arrival, unlogged
             ─► run folder: config.resolved.yaml, trajectory.csv, metrics.json, episode.npz,
                plots, SUMO's outputs (ours under their names, the user's under sumo/)

Options applied over the user's configuration (docs/own-sumo.md): ``--collision.action warn``
(a teleported or removed collider would hide the collision from the record),
``--collision.mingap-factor 0`` (a gap under minGap is not a collision),
``--collision.check-junctions true``, ``--time-to-teleport -1`` (SUMO must never teleport the
ego; SUMO has no per-vehicle switch, so nobody is teleported). Every output file the user's
configuration names -- by option (``*-output``, ``device.*.file``) or inside its additional files
(detectors, mean data, ...: redirected copies of those files are loaded instead) -- is written
under ``sumo/`` of the run folder, and a user's ``output-prefix`` is cleared. The step length is not overridden:
a step that is not a multiple of 0.1 s from 0.1 s to 1 s is refused before SUMO starts.

With ``--traci-port`` the running SUMO keeps its own options: those of the above it has
otherwise are recorded (``sumo_option`` events, ``running_sumo_unsafe_options`` in the metrics).

Other cars of a car-following model the envelope's courtesy criterion does not know (W99, ACC,
...; checked by RSS only) are said once per vType (``bg_model_unchecked`` event at its first car)
and counted by model in ``metrics.json`` (``bg_models_unchecked``).

Faults during the run (SUMO raising, the ego teleported or vanished, an invalid command, the ego
never departing, the ego off its route) end it with ``status: failed`` and a reason, recorded in
the run folder.

The takeover is judged as a trip (:mod:`hgtp_sumo.metrics.trip`): ``success`` means the ego reached
its handback point with no collision; otherwise ``success_reason`` says why (``collision``,
``left_route``, ``offroad``, ``stalled``, or the run's fault), and ``trip`` in ``metrics.json``
holds the trip's figures (trip time and time loss from SUMO's tripinfo, which attach always
writes; off-road steps, lane changes, hard braking caused, min TTC, lateral acceleration and jerk
in the world). A simulation that ends while the ego is still driven hands it back first.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..config.base import file_sha256, stable_hash
from ..config.controller import ControllerConfig
from ..config.sumocfg import STEP_S, SumoConfig
from ..metrics.episode import EpisodeMetrics
from ..runner.run_folder import save_episode, save_metrics, trajectory_csv, write_text_atomic
from ..runner.run import RunResult, sumo_metrics
from ..types import EpisodeLog, Event

#: Options attach sets over the user's configuration (see the module docstring).
SAFETY_OPTIONS: tuple[str, ...] = (
    "--collision.action", "warn", "--collision.mingap-factor", "0", "--collision.check-junctions", "true",
    "--time-to-teleport", "-1",
)
_QUIET = ("--no-step-log", "true", "--duration-log.disable", "true")
_WHY = {
    "collision.action": "a teleported or removed collider hides the collision from the record",
    "collision.mingap-factor": "a gap under minGap counts as a collision",
    "collision.check-junctions": "collisions on junctions are not seen",
    "time-to-teleport": "SUMO may teleport the ego",
}


def unsafe_running_options(api) -> dict[str, str]:
    """The safety options (:data:`SAFETY_OPTIONS`) a SUMO attach did not start (``--traci-port``)
    has other values of, ``{option: its value}``; read with ``simulation.getOption``."""
    out: dict[str, str] = {}
    for name, want in zip(SAFETY_OPTIONS[::2], SAFETY_OPTIONS[1::2]):
        got = str(api.simulation.getOption(name[2:])).strip()
        try:
            same = float(got) == float(want)
        except ValueError:
            same = got.lower() == want.lower()
        if not same:
            out[name[2:]] = got
    return out


@dataclass(frozen=True)
class AttachPlan:
    """Everything ``attach`` will do, resolved before SUMO starts."""

    sumocfg: SumoConfig
    controller: ControllerConfig
    ego_id: str | None
    ego_type: str | None
    run_name: str

    def resolved(self, fitted: ControllerConfig | None = None) -> dict[str, Any]:
        """The run's settings as YAML data. ``fitted``: the controller as fitted to the ego's road
        at takeover (its tables' lane width, lane gains, goal speed: what drove); before the
        takeover, or without one, the controller as given. The run's name hashes the given one."""
        c = self.sumocfg
        return {
            "attach": {"sumocfg": str(c.path), "ego": self.ego_id, "ego_type": self.ego_type,
                       "net": str(c.net), "route_files": [str(p) for p in c.route_files],
                       "additional_files": [str(p) for p in c.additional_files],
                       "begin_s": c.begin_s, "end_s": c.end_s if np.isfinite(c.end_s) else None,
                       "step_s": c.step_s, "seed": c.seed, "overridden_options": list(SAFETY_OPTIONS)},
            "controller": (fitted or self.controller).model_dump(mode="json"),
            "fitted_to_road": fitted is not None,
            "given_controller_hash": self.controller.config_hash(),
        }


def plan_attach(sumocfg: str | Path, controller: ControllerConfig, *, ego_id: str | None = None,
                ego_type: str | None = None) -> AttachPlan:
    """Check the user's configuration and the ego (``ConfigError`` naming the file) and name the run."""
    from ..config.base import ConfigError
    from ..config.sumocfg import load_sumocfg

    cfg = load_sumocfg(sumocfg, ego_id=ego_id, ego_type=ego_type)
    if not controller.outputs.tripinfo:  # the trip is judged on SUMO's tripinfo (its timeLoss, its duration)
        controller = controller.model_copy(update={"outputs": controller.outputs.model_copy(update={"tripinfo": True})})
    if ego_id is None and controller.outputs.ssm:
        # SUMO's SSM device is put on the ego by id when SUMO starts, before a vType's first vehicle
        # is known: with --ego-type it would measure nobody
        raise ConfigError(cfg.path, "outputs.ssm", "the SSM output needs the ego's id: give --ego VEH_ID, "
                          "or turn outputs.ssm off with --ego-type")
    files = [cfg.path, cfg.net, *cfg.route_files, *cfg.additional_files]
    payload = {"files": [file_sha256(p) for p in files], "controller": controller.config_hash(),
               "ego": ego_id, "ego_type": ego_type}
    return AttachPlan(cfg, controller, ego_id, ego_type, f"attach-{cfg.path.stem}-{stable_hash(payload)}")


def _user_outputs(cfg: SumoConfig, names, ours: set[str]) -> list[str]:
    """``--<option> <run folder>/sumo/<file>`` for every output file the user's configuration
    writes by option (named ``*-output`` or ``*.file``), so they land in the run folder; ours take
    precedence."""
    opts: list[str] = []
    for name, value in cfg.options.items():
        if not (name.endswith("-output") or name.endswith("output-file") or (name.startswith("device.") and name.endswith(".file"))):
            continue
        if f"--{name}" in ours or not value.strip():
            continue
        src = Path(value.strip())
        opts += [f"--{name}", str(names(str(src if src.is_absolute() else cfg.path.parent / src)))]
    return opts


def sumo_options(plan: AttachPlan, run_dir: Path, ego_for_ssm: str) -> list[str]:
    """The options SUMO starts with: the user's configuration, our safety options, our outputs
    and the user's outputs redirected into ``run_dir/sumo/``: those its options name, and those
    its additional files name (detectors, mean data, ...: the additional files are then given
    as redirected copies, :func:`hgtp_sumo.sim.outputs.redirect_additional_outputs`)."""
    from ..sim.outputs import OutputNames, output_options, redirect_additional_outputs

    ours = output_options(plan.controller.outputs, run_dir, ego_for_ssm)
    names = OutputNames(run_dir / "sumo")
    redirected = _user_outputs(plan.sumocfg, names, set(ours[::2]))
    adds = list(plan.sumocfg.additional_files)
    new_adds = redirect_additional_outputs(adds, names)
    if new_adds != adds:
        redirected += ["--additional-files", ",".join(str(p) for p in new_adds)]
    if names.redirected:
        names.dest.mkdir(parents=True, exist_ok=True)
    if plan.sumocfg.options.get("output-prefix", "").strip():
        # SUMO would prepend it to the last component of every output path (ours included: the
        # metrics would not find them)
        redirected += ["--output-prefix", ""]
    return ["-c", str(plan.sumocfg.path), *SAFETY_OPTIONS, *_QUIET, *ours, *redirected]


def attach_run(plan: AttachPlan, out_root: str | Path, *, backend=None) -> RunResult:
    """Run ``plan`` (see the module docstring) into ``out_root/<run name>/``."""
    from .controller import Controller, ControllerError
    from ..metrics import compute
    from ..config.scenario import SuccessConfig
    from ..sim.backend import LIBSUMO, Backend
    from ..sim.errors import SUMO_ERRORS

    t_wall = time.perf_counter()
    ctl = Controller(plan.controller, ego_id=plan.ego_id, ego_type=plan.ego_type, net=plan.sumocfg.net,
                     source=plan.sumocfg.path)
    # absolute: the redirected copies of the user's additional files name outputs in it, and SUMO
    # reads a relative path there from the copy's folder
    run_dir = Path(out_root).resolve() / plan.run_name
    run_dir.mkdir(parents=True, exist_ok=True)
    import yaml

    def write_resolved(fitted=None) -> None:
        write_text_atomic(run_dir / "config.resolved.yaml",
                          f"# attach {plan.sumocfg.path}\n" + yaml.safe_dump(plan.resolved(fitted), sort_keys=False))

    write_resolved()
    spec = backend or LIBSUMO
    sumo = Backend(spec)
    end_s = plan.sumocfg.end_s
    ids: list[str] = []
    rows: list[dict[str, tuple[float, float, float, float]]] = []
    dims: dict[str, tuple[float, float]] = {}
    ego_ctrl: list[tuple[float, float, float, bool, str, str, tuple[str, ...]]] = []
    series: dict[str, list[float]] = {}
    events: list[Event] = []
    collisions: list[tuple[float, str, str]] = []
    status, reason = "ok", ""
    fault, handed_back = "", False
    sumo_off: list[bool] = []  # per logged step: the ego off SUMO's road (sim/road_check.py)
    road_check = None

    def fail(kind: str, t: float, vid: str, why: str) -> None:
        nonlocal status, reason, fault
        status, reason, fault = "failed", why, kind
        events.append(Event(t, kind, vid, why))

    ego_label = plan.ego_id or f"first vehicle of vType '{plan.ego_type}'"
    running: dict[str, str] = {}
    said = 0  # the link's unchecked vTypes already said as events
    handed = 0  # the merge handover's changes already recorded as events
    try:
        if spec.port is not None:
            sumo.attach()
            # a SUMO someone else started keeps its options: record those that weaken the record
            running = unsafe_running_options(sumo.api)
            for name, value in running.items():
                want = SAFETY_OPTIONS[SAFETY_OPTIONS.index(f"--{name}") + 1]
                events.append(Event(0.0, "sumo_option", "", f"the running SUMO has --{name} {value} (attach sets {want} "
                                    f"when it starts SUMO): {_WHY[name]}"))
        else:
            sumo.start(sumo_options(plan, run_dir, plan.ego_id or ""), plan.sumocfg.step_s,
                       stderr_path=run_dir / "sumo-stderr.log" if spec.kind == "traci" else None)
        api = sumo.api
        sim = api.simulation
        overlay = None
        while True:
            try:
                out = ctl.step(api)
            except ControllerError as exc:
                fail("controller_error", len(rows) * plan.sumocfg.step_s, ctl.ego_id or "", str(exc))
                break
            if ctl.link is not None and len(ctl.link.unchecked_first) > said:
                # other cars of a model the courtesy criterion does not know: once per vType
                for vid, vtype, model in ctl.link.unchecked_first[said:]:
                    events.append(Event(out.time_s, "bg_model_unchecked", vid,
                                        f"cars of vType '{vtype}' (first: '{vid}') follow SUMO's {model} model, which "
                                        f"the courtesy criterion does not know: lane changes in front of them are "
                                        f"checked by RSS only (counted by model in bg_models_unchecked)"))
                said = len(ctl.link.unchecked_first)
            if ctl.merge_handover is not None and len(ctl.merge_handover.changes) > handed:
                # SUMO's own driver for a merge into a dense lane, and the planner taking the ego back
                for ch in ctl.merge_handover.changes[handed:]:
                    events.append(Event(ch.time_s, "merge_handover" if ch.to_sumo else "merge_takeback",
                                        ctl.ego_id, ch.reason))
                handed = len(ctl.merge_handover.changes)
            if spec.gui and out.active:
                if overlay is None:
                    from ..sim.gui import GuiOverlay

                    overlay = GuiOverlay(api, ctl.road, ctl.ego_id)
                overlay.update(out.command, ctl.link.width_m)
            if out.states:
                # the log holds where the cars are: a feeder lane's car, which the driver sees where
                # it will join the route, is not on the route's frame yet
                joining = ctl.link.joining if ctl.link is not None else frozenset()
                located = {vid: st for vid, st in out.states.items() if vid not in joining}
                rows.append({vid: (st.s_m, st.d_m, st.heading_rad, st.speed_mps) for vid, st in located.items()})
                if road_check is None:
                    from ..sim.road_check import SumoRoadCheck

                    road_check = SumoRoadCheck(api)
                try:
                    sumo_off.append(road_check.off_road(ctl.ego_id, 0.5 * ctl.link.width_m))
                except SUMO_ERRORS:
                    sumo_off.append(False)
                for vid, st in located.items():
                    if vid not in dims:
                        dims[vid] = (st.length_m, st.width_m)
                        ids.append(vid)
                cmd = out.command
                rp = out.replan
                # every 0.1 s decision of the step counts: the slowest replan, any fallback
                replans = [(i, c.replan) for i, c in enumerate(out.decisions) if c.replan is not None]
                ego_ctrl.append((cmd.accel_mps2 if cmd else np.nan, cmd.steer_rad if cmd else np.nan,
                                 max(r.wall_ms for _, r in replans) if replans else np.nan,
                                 any(r.fallback for _, r in replans),
                                 out.shield.kind if out.shield else "", out.partner or "",
                                 tuple(rp.others) if rp is not None else ()))
                for i, r in replans:
                    if r.fallback:
                        events.append(Event(out.time_s + i * STEP_S, "fallback", ctl.ego_id, r.reason))
                if rp is not None and rp.series:
                    for name, value in rp.series.items():
                        series.setdefault(name, [np.nan] * (len(rows) - 1)).append(value)
                for col in series.values():
                    if len(col) < len(rows):
                        col.append(np.nan)
                if out.shield is not None and (len(ego_ctrl) < 2 or ego_ctrl[-2][4] != out.shield.kind):
                    events.append(Event(out.time_s, "shield", ctl.ego_id, f"{out.shield.kind}: {out.shield.reason}"))
            if out.done:
                if out.failed:  # the ego vanished, SUMO raised or did not honour a command: failed
                    fail(out.fault, out.time_s, ctl.ego_id or "", out.reason)
                    break
                events.append(Event(out.time_s, "road_end", ctl.ego_id or "", out.reason))
                handed_back = True
                _finish(api, ctl.ego_id, end_s)
                break
            now = float(sim.getTime())
            if now >= end_s - 1e-9:
                if not rows:
                    fail("never_departed", 0.0, plan.ego_id or "", f"{ego_label} did not depart before the "
                         f"configuration's end ({end_s:g} s)")
                elif ctl.active:  # the simulation ends with the ego still driven: hand it back first
                    events.append(Event(out.time_s, "sim_end", ctl.ego_id or "", f"the simulation ended at {now:g} s "
                                        f"before '{ctl.ego_id}' reached its handback point"))
                    ctl.release("the simulation ended")
                break
            if not ctl.active and sim.getMinExpectedNumber() == 0:
                fail("never_departed", 0.0, plan.ego_id or "", f"{ego_label} never departed (the simulation ran "
                     f"out of vehicles at {now:g} s)")
                break
            api.simulationStep()
            if ctl.active:
                t = float(sim.getTime()) - ctl._t0
                for c in sim.getCollisions():
                    collisions.append((t, c.collider, c.victim))
                    events.append(Event(t, "sumo_collision", c.collider, f"SUMO reports '{c.collider}' colliding with '{c.victim}'"))
                if ctl.ego_id in sim.getStartingTeleportIDList():
                    fail("teleport", t, ctl.ego_id, f"SUMO teleported the ego '{ctl.ego_id}' at t={t:.2f} s")
                    break
                if ctl.ego_id in sim.getArrivedIDList():
                    events.append(Event(t, "arrived", ctl.ego_id, "reached the end of its route"))
                    handed_back = True
                    break
    except SUMO_ERRORS as exc:
        fail("sumo_error", len(rows) * plan.sumocfg.step_s, ctl.ego_id or "", f"SUMO raised: {exc}")
    finally:
        try:
            sumo.close()
        except SUMO_ERRORS:
            pass

    if ctl.link is not None:  # taken over: the settings that drove, fitted to the ego's road
        write_resolved(ctl.config)
    log = _log(plan, ctl, ids, dims, rows, ego_ctrl, series, events, collisions, status, reason)
    if len(log.time_s):
        metrics = compute(log, SuccessConfig(kind="no_collision"))
    else:
        metrics = replace(EpisodeMetrics.not_started(plan.run_name, log.status, log.reason, "the ego was never taken over"),
                          trajectory_hash=log.trajectory_hash())
    extra = {"ego_id": ctl.ego_id, "takeover_time_s": ctl._t0 if ctl.link is not None else None, "backend": spec.name}
    if spec.port is not None:
        extra["running_sumo_unsafe_options"] = running
    if ctl.link is not None:  # cars seen whose model the courtesy criterion does not know, by model
        extra["bg_models_unchecked"] = ctl.unchecked_models
    metrics = replace(metrics, wall_s=time.perf_counter() - t_wall, extra=extra)
    if plan.controller.outputs.any_sumo:
        metrics = replace(metrics, sumo=sumo_metrics(plan.controller.outputs, run_dir, ctl.ego_id or "", metrics))
    if len(log.time_s):
        from ..metrics.trip import judge_trip

        trip = judge_trip(log, metrics, road=ctl.road, ego_trip=metrics.sumo.ego_trip if metrics.sumo else None,
                          reached_handback=handed_back, fault=fault, sumo_offroad=np.array(sumo_off[:len(log.time_s)]))
        metrics = replace(metrics, success=trip.success, success_kind="trip", success_reason=trip.detail,
                          max_abs_lat_accel_mps2=trip.max_abs_lat_accel_mps2,
                          extra={**metrics.extra, "trip": trip.to_json()})
    save_episode(log, run_dir / "episode.npz")
    write_text_atomic(run_dir / "trajectory.csv", trajectory_csv(log))
    save_metrics(metrics, run_dir / "metrics.json")
    if plan.controller.outputs.plot and len(log.time_s):
        from ..runner.run import plot_log

        plot_log(log, run_dir, metrics=metrics)
        if ctl.road is not None and not ctl.road.is_straight:
            from ..metrics.plots import plot_xy

            plot_xy(log, ctl.road, run_dir / "trajectory_xy.png", metrics=metrics)
    return RunResult(run_dir=run_dir, run_name=plan.run_name, status=log.status, reason=log.reason,
                     success=bool(metrics.success), trajectory_hash=log.trajectory_hash(),
                     wall_s=metrics.wall_s, metrics=metrics)


def trip_lines(metrics: EpisodeMetrics) -> list[str]:
    """``name: value`` lines of the trip figures of an attach run's metrics (none before a takeover)."""
    trip = (metrics.extra or {}).get("trip")
    if not trip:
        return []
    out = [f"trip: {'ok' if trip['success'] else trip['reason']}" + (f" ({trip['detail']})" if trip["detail"] else "")]
    for key in ("trip_time_s", "time_loss_s", "offroad_steps", "sumo_offroad_steps", "lane_changes", "hard_braking_caused", "min_ttc_s",
                "max_abs_lat_accel_mps2", "max_abs_lat_jerk_mps3"):
        v = trip[key]
        out.append(f"{key}: {'n/a' if v is None else (f'{v:.3g}' if isinstance(v, float) else v)}")
    return out


def _finish(api, ego_id: str | None, end_s: float) -> None:
    """After the handback: let SUMO drive the ego to its arrival (or to the configuration's end),
    so its trip is complete in SUMO's outputs; nothing is logged any more."""
    sim = api.simulation
    while float(sim.getTime()) < end_s - 1e-9 and sim.getMinExpectedNumber() > 0:
        api.simulationStep()
        if ego_id in sim.getArrivedIDList():
            return


def _log(plan, ctl, ids, dims, rows, ego_ctrl, series, events, collisions, status, reason) -> EpisodeLog:
    n_t, n = len(rows), max(len(ids), 1)
    ids = ids or [ctl.ego_id or plan.ego_id or "ego"]
    states = np.full((n_t, n, 4), np.nan)
    present = np.zeros((n_t, n), dtype=bool)
    col = {vid: j for j, vid in enumerate(ids)}
    for k, row in enumerate(rows):
        for vid, st in row.items():
            j = col[vid]
            states[k, j] = st
            present[k, j] = True
    accel = np.full((n_t, n), np.nan)
    steer = np.full((n_t, n), np.nan)
    replan = np.full((n_t, n), np.nan)
    fallback = np.zeros((n_t, n), dtype=bool)
    shield = np.full((n_t, n), "", dtype="<U64")
    partner = np.full((n_t, n), "", dtype="<U64")
    for k, (a, s, w, f, sh, pa, _) in enumerate(ego_ctrl):
        accel[k, 0], steer[k, 0], replan[k, 0], fallback[k, 0], shield[k, 0], partner[k, 0] = a, s, w, f, sh, pa
    # the other cars of the ego's scene (EpisodeLog.others; None when it never had any)
    k_max = max((len(c[6]) for c in ego_ctrl), default=0)
    others = None
    if k_max:
        others = np.full((n_t, n, k_max), "", dtype=f"<U{max(len(v) for c in ego_ctrl for v in c[6])}")
        for k, c in enumerate(ego_ctrl[:n_t]):
            others[k, 0, :len(c[6])] = c[6]
    ser = {}
    for name, vals in series.items():
        arr = np.full((n_t, n), np.nan)
        arr[: len(vals), 0] = vals[:n_t]
        ser[name] = arr
    road = ctl.road
    return EpisodeLog(
        scenario_name=plan.run_name, config_hash=plan.run_name.rsplit("-", 1)[-1], seed=int(plan.sumocfg.seed),
        dt_s=float(plan.sumocfg.step_s), ego_id=ids[0], vehicle_ids=tuple(ids),
        lengths_m=np.array([dims.get(v, (4.5, 1.8))[0] for v in ids]), widths_m=np.array([dims.get(v, (4.5, 1.8))[1] for v in ids]),
        lane_centers_m=tuple(road.lane_centers_m) if road is not None else (0.0,),
        lane_widths_m=tuple(road.lane_widths_m) if road is not None else (3.2,),
        time_s=np.arange(n_t, dtype=float) * float(plan.sumocfg.step_s), states=states, present=present,
        accel_mps2=accel, steer_rad=steer, replan_ms=replan, fallback=fallback, events=tuple(events),
        sumo_collisions=tuple(collisions), status=status, reason=reason, series=ser, shield=shield, partner=partner,
        others=others,
        safety_enabled=bool(plan.controller.safety.enabled),
        # the lanes at every s of the ego's route (junction lanes, lanes added and dropped), not
        # the first cross-section's: the metrics' lanes and off-road steps are taken from them
        lane_grid=road.lane_grid if road is not None else None,
        approach_grid=road.approach.grid() if road is not None and road.approach is not None else None,
    )
