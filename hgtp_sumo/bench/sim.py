"""``hgtp-sumo bench sim``: cost of the co-simulation loop with trivial drivers.

Figures: the best of 7 repeats (the least disturbed estimate on a shared machine, as ``timeit``
does) and, with ``_median`` in the name, the median:

- ``sim_step_overhead_us``: wall time per 0.1 s step of ``run_episode`` for two vehicles with
  trivial drivers (constant ego, constant-speed scripted human): observe + act + validate + apply
  + SUMO step + log. Measured differentially, ``(wall(60 s) - wall(1 s)) / (600 - 10)`` steps, so
  start-up and close do not count. Target <= 50 us.
- ``episode_20s_wall_s``: wall time of a whole 20 s episode after import: scenario validation,
  policy construction, SUMO start, insertion, 200 steps, close. Target <= 0.2 s.
- ``sumo_bare_step_us``: libsumo's own ``simulation.step`` with the same two vehicles, for context.
- ``curved_sim_step_overhead_us`` (and ``_median``): the same differential step cost on the S-bend
  net (``curved2``, an 18-edge route, radius-300 m arcs cut into ~50 m edges): every read and command goes through the
  curvilinear frame. Target <= 50 us.
- ``traci_step_overhead_us`` (and ``_median``): one session step over TraCI (the eclipse-sumo
  wheel's headless ``sumo`` as a child process, a local socket): read both cars, command both,
  step SUMO -- the session calls of a two-car step, timed inside one session over 500 steps (a
  whole-episode differential drowns in the child process's start-up jitter);
  ``libsumo_session_step_us`` the same loop on libsumo; ``traci_libsumo_step_ratio`` their ratio
  (best figures).
- ``sim_step_overhead_cpu_us``, ``curved_sim_step_overhead_cpu_us``: the same differentials in
  this process's CPU time (``time.process_time``), which the other jobs of a shared machine do not
  inflate the way they inflate wall time (the figure to compare across loads; best of the repeats).
- ``curved_movetoxy_us``: CPU time of one ``moveToXY`` on the S-bend as the session sends it
  (hints + 10 m match radius; best of 5 x 400 calls), the largest part of the curved step; SUMO's
  cost grows with the shape points of the lanes within the match radius.
- ``sumo_calls_us_per_step`` / ``own_us_per_step`` (and ``curved_`` on the S-bend): the
  differential step split within the same two episodes, every SUMO call timed by a thin wrapper
  around the backend's API (:mod:`hgtp_sumo.sim.call_timer`, installed in these timed episodes
  only): the wall time inside the libsumo calls the session makes, and everything else
  (observation, scene, drivers, envelope, logging); the wrapper's own per-call cost is measured
  and charged to neither. The median of 3 x repeats: a differential's best is biased low (a
  slow short episode makes it smaller, even negative), its median is not;
  ``sumo_calls_per_step``: the API calls of one step. Target ``own_us_per_step`` <= 15 us
  (2 cars, straight net).
- ``own_us_per_step_p50`` / ``sumo_calls_us_per_step_p50`` (and ``curved_``): the same split
  per step, as ``bench attach_osm`` measures it: within the long episodes of the split, each
  step from one return of SUMO's step to the next (the loop's read, drivers, envelope, checks,
  commands and SUMO's step), less its SUMO calls and their wrappers; the median over the steps
  of all repeats (the first 10 steps of each episode left out). A step the machine's other jobs
  preempt (a lost time slice, milliseconds) moves a whole-episode differential by several us
  per step; the median step does not see it. It leaves out what an episode costs once
  (start-up, the log's arrays at the end).
- ``frame_to_frame_us``: one point, SUMO x-y -> road frame near a hint (``Road.to_road`` on the
  S-bend route, the scalar path the session uses), averaged over 20 000 points. Target <= 5 us.
"""

from __future__ import annotations

import statistics
import time

from . import Figure
from ..shipped import NETS

_NET = NETS / "highway2.net.xml"
_CURVED = {"net": str(_NET.with_name("curved2.net.xml")), "from_edge": "s0", "to_edge": "s4"}


def _data(duration_s: float, curved: bool = False) -> dict:
    return {
        "name": "bench-sim",
        "simulation": {"duration_s": duration_s, "seed": 0},
        "road": dict(_CURVED) if curved else {"net": str(_NET)},
        "ego": {"id": "ego", "start": {"s_m": 50.0, "lane": 0, "speed_mps": 25.0}, "driver": {"type": "constant"}},
        "humans": [{"id": "human", "start": {"s_m": 40.0, "lane": 1, "speed_mps": 24.0},
                    "driver": {"type": "scripted", "speed_mps": 24.0}}],
        "success": {"kind": "no_collision"},
    }


def _episode(duration_s: float, curved: bool = False, backend=None) -> tuple[float, float]:
    from ..config.scenario import parse_scenario
    from ..policies import build_all
    from ..sim.loop import run_episode

    t0, c0 = time.perf_counter(), time.process_time()
    scenario = parse_scenario(_data(duration_s, curved), _NET.parent / "bench.yaml")
    log = run_episode(scenario, build_all(scenario), **({} if backend is None else {"backend": backend}))
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    if log.status != "ok" or abs(log.time_s[-1] - duration_s) > 1e-6:
        raise RuntimeError(f"benchmark episode did not run to its end: {log.status} {log.reason}")
    return wall, cpu


def _split(curved: bool, per_step: list[tuple[float, float]] | None = None) -> tuple[float, float, float]:
    """One differential (60 s minus 1 s episode) with every SUMO call timed, split within the same
    two episodes: (SUMO's calls [us], the rest [us], calls) per step; the wrapper's own cost per
    call (:func:`~hgtp_sumo.sim.call_timer.wrapper_overhead_s`) is charged to neither.
    ``per_step`` receives ``(SUMO's calls [us], the rest [us])`` of each step of the long episode
    (from one return of SUMO's step to the next; the first 10 left out)."""
    from ..sim.backend import BackendSpec
    from ..sim.call_timer import CallTimer, wrapper_overhead_s

    long_t, short_t = CallTimer(per_step=True), CallTimer()
    long_ = _episode(60.0, curved, BackendSpec("libsumo", timer=long_t))
    short = _episode(1.0, curved, BackendSpec("libsumo", timer=short_t))
    steps = 600 - 10
    wall = (long_[0] - short[0]) / steps
    sumo = (long_t.total_s - short_t.total_s) / steps
    calls = (long_t.calls - short_t.calls) / steps
    over = wrapper_overhead_s(20_000)
    if per_step is not None:
        marks = long_t.steps[10:]
        for (t0, s0, c0), (t1, s1, c1) in zip(marks, marks[1:]):
            per_step.append(((s1 - s0) * 1e6, (t1 - t0 - (s1 - s0) - (c1 - c0) * over) * 1e6))
    return sumo * 1e6, (wall - sumo - calls * over) * 1e6, calls


def _movetoxy_us(n_rep: int = 5) -> float:
    import math

    from ..config.scenario import parse_scenario
    from ..sim import session as ses

    scenario = parse_scenario(_data(60.0, True), _NET.parent / "bench.yaml")
    road = scenario.road
    pts = []
    for k in range(400):  # along the arcs, s = 200 .. 1000 m
        s = 200.0 + 2.0 * k
        x, y = road.to_world(s, 0.0)
        e, i, lid = road.sumo_lane(s, 0.0)
        if lid.startswith(":"):
            e, i = "", -1
        pts.append((e, i, x, y, (90.0 - math.degrees(road.heading_at(s))) % 360.0))
    best = math.inf
    with ses.SumoSession(scenario) as sim:
        move = sim._move_to_xy  # the session's own binding (libsumo)
        for _ in range(n_rep):
            c0 = time.process_time()
            for e, i, x, y, a in pts:
                move("ego", e, i, x, y, a, ses._KEEP_ROUTE_FREE, ses._MATCH_THRESHOLD_M)
            best = min(best, (time.process_time() - c0) / len(pts) * 1e6)
    return best


def _bare_step_us(n: int = 2000) -> float:
    from ..config.scenario import parse_scenario
    from ..sim.session import SumoSession

    scenario = parse_scenario(_data(60.0), _NET.parent / "bench.yaml")
    with SumoSession(scenario) as sess:
        step = sess._simulation.step
        t0 = time.perf_counter()
        for _ in range(n):
            step()
        return (time.perf_counter() - t0) / n * 1e6


def _session_step_us(backend, n: int = 500) -> float:
    """Wall time [us] of one two-car session step (read, command, step) on ``backend``."""
    from ..config.scenario import parse_scenario
    from ..sim.session import SumoSession
    from ..types import Command

    scenario = parse_scenario(_data(60.0), _NET.parent / "bench.yaml")
    with SumoSession(scenario, backend=backend) as sess:
        read, apply, step = sess.read, sess.apply, sess.step
        t0 = 0.0
        for k in range(n + 10):
            if k == 10:
                t0 = time.perf_counter()
            s, d, _, v = read("ego")
            apply("ego", Command(s + v * 0.1, d, 0.0, v), checked=True)
            s, d, _, v = read("human")
            apply("human", Command(s + v * 0.1, d, 0.0, v), checked=True)
            step()
        return (time.perf_counter() - t0) / n * 1e6


def _frame_us(n: int = 20000) -> float:
    import numpy as np

    from ..road import load_road

    road = load_road(_CURVED["net"], from_edge=_CURVED["from_edge"], to_edge=_CURVED["to_edge"])
    rng = np.random.default_rng(0)
    s = rng.uniform(10.0, road.length_m - 10.0, n)
    x, y = road.to_xy(s, rng.uniform(-2.0, 6.0, n))
    pts = list(zip(x.tolist(), y.tolist(), (s + rng.uniform(-3.0, 3.0, n)).tolist()))
    to_road = road.to_road
    to_road(*pts[0])
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for px, py, h in pts:
            to_road(px, py, h)
        best = min(best, (time.perf_counter() - t0) / n * 1e6)
    return best


def run(args) -> list[Figure]:
    """Measure and return the figures (see the module docstring)."""
    repeats = int(getattr(args, "repeats", None) or 7)
    _episode(1.0)  # warm-up: first-call imports and caches
    overhead, wall20, cpu = [], [], []
    for _ in range(repeats):
        long_, short = _episode(60.0), _episode(1.0)
        overhead.append((long_[0] - short[0]) / (600 - 10) * 1e6)
        cpu.append((long_[1] - short[1]) / (600 - 10) * 1e6)
        wall20.append(_episode(20.0)[0])
    bare = [_bare_step_us() for _ in range(3)]
    _episode(1.0, True)
    curved, curved_cpu = [], []
    for _ in range(repeats):
        long_, short = _episode(60.0, True), _episode(1.0, True)
        curved.append((long_[0] - short[0]) / (600 - 10) * 1e6)
        curved_cpu.append((long_[1] - short[1]) / (600 - 10) * 1e6)
    frame = _frame_us()
    steps: dict[bool, list[tuple[float, float]]] = {False: [], True: []}
    split = {c: [_split(c, steps[c]) for _ in range(3 * repeats)] for c in (False, True)}
    from ..sim.backend import BackendSpec

    remote = [_session_step_us(BackendSpec("traci")) for _ in range(max(3, repeats // 2))]
    local = [_session_step_us(BackendSpec("libsumo")) for _ in range(max(3, repeats // 2))]
    return [
        Figure("curved_sim_step_overhead_us", min(curved), "us"),
        Figure("curved_sim_step_overhead_median_us", statistics.median(curved), "us"),
        Figure("curved_sim_step_overhead_cpu_us", min(curved_cpu), "us"),
        Figure("curved_movetoxy_us", _movetoxy_us(), "us"),
        Figure("sim_step_overhead_cpu_us", min(cpu), "us"),
        Figure("frame_to_frame_us", frame, "us"),
        Figure("sumo_calls_us_per_step", statistics.median(x[0] for x in split[False]), "us"),
        Figure("own_us_per_step", statistics.median(x[1] for x in split[False]), "us"),
        Figure("sumo_calls_per_step", split[False][0][2], "calls"),
        Figure("sumo_calls_us_per_step_p50", statistics.median(x[0] for x in steps[False]), "us"),
        Figure("own_us_per_step_p50", statistics.median(x[1] for x in steps[False]), "us"),
        Figure("curved_sumo_calls_us_per_step", statistics.median(x[0] for x in split[True]), "us"),
        Figure("curved_own_us_per_step", statistics.median(x[1] for x in split[True]), "us"),
        Figure("curved_sumo_calls_per_step", split[True][0][2], "calls"),
        Figure("curved_sumo_calls_us_per_step_p50", statistics.median(x[0] for x in steps[True]), "us"),
        Figure("curved_own_us_per_step_p50", statistics.median(x[1] for x in steps[True]), "us"),
        Figure("sim_step_overhead_us", min(overhead), "us"),
        Figure("sim_step_overhead_median_us", statistics.median(overhead), "us"),
        Figure("episode_20s_wall_s", min(wall20), "s"),
        Figure("episode_20s_wall_median_s", statistics.median(wall20), "s"),
        Figure("sumo_bare_step_us", min(bare), "us"),
        Figure("traci_step_overhead_us", min(remote), "us"),
        Figure("traci_step_overhead_median_us", statistics.median(remote), "us"),
        Figure("libsumo_session_step_us", min(local), "us"),
        Figure("traci_libsumo_step_ratio", min(remote) / min(local), "x"),
    ]
