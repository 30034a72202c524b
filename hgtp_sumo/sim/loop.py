"""One episode: observe -> act (ego first, then humans) -> validate -> apply -> step -> log.

Per step ``k`` (time ``t_k = k * dt``) the loop reads every vehicle's state into row ``k`` of
preallocated arrays, ends the episode if it is over (duration reached, or a vehicle's front
within ``simulation.end_margin_m`` of the road end -- an externally driven ego is clamped at its
route's end and never arrives, docs/sumo.md 'End of route, end of lane'), and otherwise asks every externally driven policy,
the ego first, for its command (each sees the commands issued before it in ``obs.commands``),
validates all of them, and only then sends them and steps SUMO. SUMO-driven vehicles are never
asked. The ego's policy arrives here already wrapped by the safety envelope
(:mod:`hgtp_sumo.safety`, built by the registry); the loop only logs its interventions
(``Command.shield`` -> the ``shield`` column, an event at each onset). Faults -- SUMO raising, a
vehicle vanishing or teleporting, a policy raising or returning an invalid command -- end the
episode with ``status="failed"``, a ``reason`` and an :class:`~hgtp_sumo.types.Event`; nothing
invalid is ever sent to SUMO.
"""

from __future__ import annotations

import math
from array import array
from pathlib import Path
from typing import Mapping

import numpy as np

from ..config.scenario import Scenario
from ..policies.base import DriverPolicy
from ..types import Command, EpisodeLog, Event, Observation, TrafficLog, VehicleState
from .backend import LIBSUMO, BackendSpec
from .commands import HONOUR_POS_M, HONOUR_SPEED_MPS, InvalidCommandError, not_honoured
from .session import SimError, SumoSession


#: Fault kinds applied to the simulation itself (the planner kinds are the policies' business).
SIM_FAULTS = frozenset({"remove_vehicle", "teleport", "collide", "sumo_error", "kill_process"})
# Observed motion beyond speed * dt * factor + slack in one step is a teleport.
_JUMP_FACTOR = 1.5
_JUMP_SLACK_M = 3.0
#: Characters kept of a str column's value (shield kinds, partners).
_STR_CHARS = 64


def _check_policies(scenario: Scenario, policies: Mapping[str, DriverPolicy], sumo_ids: frozenset[str]) -> None:
    ids = [v.id for v in scenario.config.vehicles]
    missing = [i for i in ids if i not in policies]
    extra = [i for i in policies if i not in ids]
    if missing or extra:
        raise ValueError(f"policies must cover exactly the vehicles {ids}: missing {missing}, unknown {extra}")
    for vid in ids:
        p = policies[vid]
        if p.vehicle_id != vid:
            raise ValueError(f"policy for '{vid}' reports vehicle_id '{p.vehicle_id}'")
        if bool(p.driven_by_sumo) != (vid in sumo_ids):
            kind = "a 'sumo' driver" if vid in sumo_ids else "an externally driven driver"
            raise ValueError(f"policy for '{vid}' has driven_by_sumo={p.driven_by_sumo}, but the scenario gives it {kind}")


def run_episode(
    scenario: Scenario, policies: Mapping[str, DriverPolicy], *, fcd_path: str | Path | None = None,
    output_dir: str | Path | None = None, backend: BackendSpec = LIBSUMO,
) -> EpisodeLog:
    """Run one episode of ``scenario`` with one policy per vehicle id and return its log.

    ``policies`` maps every vehicle id (ego and humans) to its :class:`DriverPolicy`; a policy's
    ``driven_by_sumo`` must match its vehicle's driver type. ``fcd_path`` also writes SUMO's FCD
    output, ``output_dir`` the SUMO outputs of the scenario's ``outputs`` (tripinfo, statistics,
    SSM; written when SUMO closes, before this returns); ``backend`` which SUMO to talk to
    (libsumo by default; the trajectory does not depend on it). The log has ``T <= round(duration / dt) + 1`` rows (row 0: the initial state) for the
    ``N`` vehicles, ego first; see :class:`~hgtp_sumo.types.EpisodeLog`. Faults are returned as
    ``status="failed"`` logs, never raised; a mismatched ``policies`` mapping raises ``ValueError``
    before SUMO starts, and a second simulation in one process raises ``SessionActiveError``.
    """
    cfg = scenario.config
    road = scenario.road
    dt = float(cfg.simulation.step_s)
    seed = int(cfg.simulation.seed)
    vehicles = cfg.vehicles
    ids = tuple(v.id for v in vehicles)
    n = len(ids)
    sess = SumoSession(scenario, fcd_path=fcd_path, output_dir=output_dir, backend=backend)
    _check_policies(scenario, policies, sess.sumo_driven)
    ego_id = ids[0]
    external = tuple((j, vid, policies[vid]) for j, vid in enumerate(ids) if vid not in sess.sumo_driven)
    lengths = np.array([v.length_m for v in vehicles], dtype=float)
    widths = np.array([v.width_m for v in vehicles], dtype=float)
    len_f = [float(v.length_m) for v in vehicles]
    wid_f = [float(v.width_m) for v in vehicles]
    halves = [0.5 * x for x in len_f]
    n_steps = int(round(cfg.simulation.duration_s / dt))
    end_front = road.length_m - cfg.simulation.end_margin_m

    # Simulation-side injected faults (scenario ``faults``), applied in time order.
    sim_faults = sorted((f for f in cfg.faults if f.kind in SIM_FAULTS), key=lambda f: f.at_s)
    jump_limit = _JUMP_FACTOR * dt
    # success kind ``distance``: the episode ends once the ego has covered that distance
    target_m = cfg.success.distance_m if cfg.success.kind == "distance" else None

    rows = n_steps + 1
    time_s = np.arange(rows, dtype=float) * dt
    # states (rows, n, 4), presence and the controls (rows, n) as flat lists of Python values while
    # the episode runs (a list write is several times cheaper than a numpy item write); arrays in _log
    flat: list[float] = [math.nan] * (rows * n * 4)
    present: list[bool] = [False] * (rows * n)
    accel: list[float] = [math.nan] * (rows * n)
    steer: list[float] = [math.nan] * (rows * n)
    n4 = 4 * n
    replan_ms = np.full((rows, n), np.nan)
    fallback = np.zeros((rows, n), dtype=bool)
    # the shield and partner columns (ReplanInfo.partner: whom a planner played with) by flat index
    # k * n + j, only where set; the '<U64' arrays are made once, in _log
    shield: dict[int, str] = {}
    partner: dict[int, str] = {}
    others: dict[tuple[int, int], tuple[str, ...]] = {}  # ReplanInfo.others by (row, vehicle)
    series: dict[str, np.ndarray] = {}  # named per-step diagnostics (ReplanInfo.series), (rows, n)
    events: list[Event] = []
    collisions: list[tuple[float, str, str]] = []
    status, reason = "ok", ""
    used = 0
    sent: dict[int, Command] = {}  # the commands applied at the previous step, by vehicle index
    # each vehicle's state at the previous row as Python floats (None: not present there), so the
    # per-step checks do not read numpy scalars back
    prev_state: list[tuple[float, float, float, float] | None] = [None] * n

    def fail(kind: str, t: float, vid: str, why: str) -> None:
        nonlocal status, reason
        status, reason = "failed", why
        events.append(Event(t, kind, vid, why))

    try:
        for vid in ids:
            try:
                policies[vid].reset(road, dt, seed)
            except Exception as exc:  # a policy's own bug must fail the episode, not the caller
                raise _PolicyFault(vid, f"policy of '{vid}' failed in reset: {type(exc).__name__}: {exc}") from None
        sess.start()
    except _PolicyFault as exc:
        fail("policy_error", 0.0, exc.vehicle_id, str(exc))
        return _log(scenario, ids, lengths, widths, 0, time_s, flat, present, accel, steer, replan_ms, fallback, shield, events, collisions, status, reason, series)
    except SimError as exc:
        fail(exc.kind, 0.0, exc.vehicle_id, str(exc))
        return _log(scenario, ids, lengths, widths, 0, time_s, flat, present, accel, steer, replan_ms, fallback, shield, events, collisions, status, reason, series)

    traffic = sess.traffic  # background traffic: the ego's observer (sim/traffic.py), or None
    # merges into a dense lane: SUMO's own driver for the manoeuvre (sim/cooperation.py)
    handover = sess.merge_handover() if traffic is not None and ego_id not in sess.sumo_driven else None
    for ev in sess.start_events:
        events.append(Event(*ev))
    try:
        read, check, apply = sess.read, sess.check, sess.apply
        live = sess.live_ids  # the session's set of the vehicles in the simulation
        # per vehicle: index, id, half length, length, width [m] (one tuple unpacked a step)
        cars = tuple(zip(range(n), ids, halves, len_f, wid_f))
        for k in range(rows):
            t = k * dt
            used = k + 1
            kb = k * n4
            kp = k * n
            obs_vehicles: dict[str, VehicleState] = {}
            ended = ""
            for j, vid, half, ln, wd in cars:
                if vid not in live:
                    prev_state[j] = None
                    continue
                st = read(vid)
                s, d, psi, v = st
                prev = prev_state[j]
                if prev is not None:
                    # A displacement no driving can produce in one step is a teleport, whatever
                    # SUMO's teleport list says (e.g. a moveTo by another client).
                    if abs(s - prev[0]) + abs(d - prev[1]) > max(prev[3], v) * jump_limit + _JUMP_SLACK_M:
                        raise SimError("teleport", f"vehicle '{vid}' jumped {s - prev[0]:+.1f} m along and "
                                       f"{d - prev[1]:+.1f} m across the road in one step at t={t:.2f} s (a teleport)", vid)
                c = sent.get(j)
                # not_honoured's own test, inline (each car, each step); the message only on a miss
                if c is not None and not (abs(s - c.s_m) + abs(d - c.d_m) <= HONOUR_POS_M
                                          and abs(v - c.speed_mps) <= HONOUR_SPEED_MPS):
                    raise SimError("command_not_honoured", not_honoured(vid, t, s, d, v, c), vid)
                b = kb + 4 * j
                flat[b:b + 4] = prev_state[j] = st
                present[kp + j] = True
                obs_vehicles[vid] = VehicleState(s, d, psi, v, ln, wd)
                if s + half >= end_front and not ended:
                    ended = vid
            if traffic is not None:
                ego_obs = obs_vehicles.get(ego_id)
                if ego_obs is not None:
                    for bid, s, d, psi, v, ln, wd, cf in traffic.observe(k, ego_obs.s_m, sess.last_arrived, sess.last_teleported):
                        obs_vehicles[bid] = VehicleState(s, d, psi, v, ln, wd, cf)
                    if traffic.events:
                        events.extend(Event(*ev) for ev in traffic.events)
                        traffic.events.clear()
            if target_m is not None and present[kp] and flat[kb] - flat[0] >= target_m:
                events.append(Event(t, "distance_reached", ego_id, f"the ego covered {target_m:g} m"))
                break
            if ended:
                events.append(Event(t, "road_end", ended, f"front of '{ended}' within {cfg.simulation.end_margin_m:g} m of the road end"))
                break
            if k == n_steps:
                break
            # One observation per step; its ``commands`` fills in acting order, so each policy
            # sees exactly the commands issued before its own (ego first).
            commands: dict[str, Command] = {}
            obs = Observation(t, k, dt, ego_id, obs_vehicles, commands)
            for j, vid, pol in external:
                if vid not in obs_vehicles:
                    continue
                try:
                    cmd = pol.act(obs)
                except Exception as exc:  # any driver bug ends the episode, recorded
                    fail("policy_error", t, vid, f"policy of '{vid}' raised at t={t:.2f} s: {type(exc).__name__}: {exc}")
                    break
                if not isinstance(cmd, Command):
                    fail("invalid_command", t, vid, f"policy of '{vid}' returned {type(cmd).__name__}, not a Command, at t={t:.2f} s")
                    break
                try:
                    check(vid, cmd)
                except InvalidCommandError as exc:
                    fail("invalid_command", t, vid, str(exc))
                    break
                commands[vid] = cmd
                accel[kp + j] = cmd.accel_mps2
                steer[kp + j] = cmd.steer_rad
                info = cmd.replan
                if info is not None:
                    replan_ms[k, j] = info.wall_ms
                    if info.partner:
                        partner[kp + j] = info.partner
                    if info.others:
                        others[(k, j)] = tuple(info.others)
                    if info.fallback:
                        fallback[k, j] = True
                        events.append(Event(t, "fallback", vid, info.reason))
                    if info.series:
                        for name, value in info.series.items():
                            col = series.get(name)
                            if col is None:
                                col = series[name] = np.full((rows, n), np.nan)
                            col[k, j] = value
                si = cmd.shield
                if si is not None:
                    shield[kp + j] = si.kind
                    # one event per onset (or change) of an intervention, not one per step (the
                    # column keeps 64 characters of a kind)
                    if k == 0 or shield.get(kp - n + j, "")[:_STR_CHARS] != si.kind:
                        events.append(Event(t, "shield", vid, f"{si.kind}: {si.reason}"))
            if status != "ok":
                break
            sent.clear()
            for j, vid, _ in external:
                cmd = commands.get(vid)
                if cmd is not None:
                    if j == 0 and handover is not None:
                        n_changes = len(handover.changes)
                        sumo_drives = handover.sumo_drives(t, cmd)
                        for ch in handover.changes[n_changes:]:
                            events.append(Event(t, "merge_handover" if ch.to_sumo else "merge_takeback", vid, ch.reason))
                        if sumo_drives:
                            continue
                    apply(vid, cmd, checked=True)
                    sent[j] = cmd
            # Injected faults go in after the commands, so that SUMO's next step carries them.
            while sim_faults and sim_faults[0].at_s <= t + 1e-9:
                fault = sim_faults.pop(0)
                if sess.inject(fault.kind, fault.vehicle, fault.other) is False:
                    events.append(Event(t, "fault_target_missing", fault.vehicle or "",
                                        f"{fault.kind}: '{fault.vehicle}'" + (f"/'{fault.other}'" if fault.other else "")
                                        + " not in the simulation; skipped"))
                else:
                    events.append(Event(t, "fault_injected", fault.vehicle or "", fault.kind + (f" onto '{fault.other}'" if fault.other else "")))
            rep = sess.step()
            if not (rep.arrived or rep.collisions):  # a quiet step (StepReport's falsy case)
                continue
            if rep.collisions:
                for c in rep.collisions:
                    collisions.append(c)
                    events.append(Event(c[0], "sumo_collision", c[1], f"SUMO reports '{c[1]}' colliding with '{c[2]}'"))
            if rep.arrived:
                for vid in rep.arrived:
                    events.append(Event(sess.time_s, "arrived", vid, "reached the end of its route"))
                # An arrival means a front passed the road end: a planned end; the next row
                # (the arrival instant) is logged with the survivors.
                if k + 1 <= n_steps:
                    k1 = k + 1
                    for j, vid in enumerate(ids):
                        if vid in live:
                            b = k1 * n4 + 4 * j
                            flat[b:b + 4] = read(vid)
                            present[k1 * n + j] = True
                    used = k1 + 1
                break
    except SimError as exc:
        fail(exc.kind, sess.time_s, exc.vehicle_id, str(exc))
    except InvalidCommandError as exc:  # pragma: no cover - commands are checked before apply
        fail("invalid_command", exc.time_s, exc.vehicle_id, str(exc))
    finally:
        tlog = _traffic_log(sess, used, collisions) if traffic is not None else None
        sess.close()
    return _log(scenario, ids, lengths, widths, used, time_s, flat, present, accel, steer, replan_ms, fallback, shield, events, collisions, status, reason, series, tlog, partner, others)


def _traffic_log(sess: SumoSession, used: int, collisions) -> "TrafficLog":
    """The background-traffic record of the episode (read before SUMO closes: the final backlog)."""
    from collections import Counter

    obs = sess.traffic
    try:
        pending = obs.pending_by_flow() if sess.running else Counter()
    except Exception:  # SUMO already failed underneath: the backlog is unknown, not zero
        pending = Counter({"unknown": -1})
    return obs.rec.build(radius_m=obs.radius_m, warmup_s=sess.scenario.config.traffic.warmup_s, n_rows=used,
                         cleared=sess.cleared, departed=obs.departed, pending_final=pending,
                         observe_wall_s=obs.wall_s, observe_calls=obs.calls, observe_cpu_s=obs.cpu_s,
                         unchecked_models=obs.unchecked_models)


class _PolicyFault(Exception):
    def __init__(self, vehicle_id: str, message: str):
        self.vehicle_id = vehicle_id
        super().__init__(message)


def _log(scenario, ids, lengths, widths, used, time_s, flat, present, accel, steer, replan_ms, fallback, shield, events, collisions, status, reason, series=None, traffic=None, partner=None, others=None) -> EpisodeLog:
    cfg = scenario.config
    road = scenario.road
    return EpisodeLog(
        scenario_name=cfg.name,
        config_hash=scenario.config_hash,
        seed=int(cfg.simulation.seed),
        dt_s=float(cfg.simulation.step_s),
        ego_id=ids[0],
        vehicle_ids=ids,
        lengths_m=lengths,
        widths_m=widths,
        lane_centers_m=tuple(road.lane_centers_m),
        lane_widths_m=tuple(road.lane_widths_m),
        time_s=time_s[:used].copy(),
        states=_states(flat, used, len(ids)),
        present=np.array(present[:used * len(ids)], dtype=bool).reshape(used, len(ids)),
        accel_mps2=np.array(accel[:used * len(ids)], dtype=np.float64).reshape(used, len(ids)),
        steer_rad=np.array(steer[:used * len(ids)], dtype=np.float64).reshape(used, len(ids)),
        replan_ms=replan_ms[:used].copy(),
        fallback=fallback[:used].copy(),
        events=tuple(events),
        sumo_collisions=tuple(collisions),
        status=status,
        reason=reason,
        shield=_str_column(shield, used, len(ids)),
        safety_enabled=bool(cfg.safety.enabled) and cfg.ego.driver.type != "sumo",
        series={name: col[:used].copy() for name, col in (series or {}).items()},
        lane_grid=road.lane_grid,
        traffic=traffic,
        approach_grid=road.approach.grid() if road.approach is not None else None,
        partner=_str_column(partner, used, len(ids)) if partner is not None else None,
        others=_others_array(others, used, len(ids)),
    )


def _str_column(values: dict[int, str], rows: int, n: int) -> np.ndarray:
    """The (rows, n) '<U64' array of the str column ``{k * n + j: value}`` ('' where unset; a value
    keeps its first 64 characters)."""
    out = np.zeros((rows, n), dtype=f"<U{_STR_CHARS}")
    flat = out.reshape(-1)
    m = rows * n
    for i, value in values.items():
        if i < m:
            flat[i] = value
    return out


def _states(flat: list[float], rows: int, n: int) -> np.ndarray:
    """The (rows, n, 4) float64 array of the first ``rows`` rows of the flat state list."""
    return np.frombuffer(array("d", flat[:rows * n * 4])).reshape(rows, n, 4).copy()


def _others_array(others: dict[tuple[int, int], tuple[str, ...]] | None, rows: int, n: int) -> np.ndarray | None:
    """The (rows, n, K) str array of :attr:`EpisodeLog.others` from ``{(row, vehicle): ids}``
    (K: the most ids at any entry; None when there is none)."""
    if not others:
        return None
    k_max = max(len(v) for v in others.values())
    width = max(len(x) for v in others.values() for x in v)
    out = np.full((rows, n, k_max), "", dtype=f"<U{max(width, 1)}")
    for (k, j), ids in others.items():
        if k < rows:
            out[k, j, :len(ids)] = ids
    return out
