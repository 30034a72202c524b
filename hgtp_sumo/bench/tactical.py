"""``hgtp-sumo bench tactical``: replan cost and real-time factor of each AV planner.

One 15 s overtaking episode per planner on the repo net through the real co-simulation loop:
ego at 30 m/s in the left lane 25 m behind a scripted human at a constant 28 m/s in the same
lane. The planner's value tables are cached (built before timing) and its kernels warm (each
planner runs a 1 s episode first). The episode is repeated 5 times and the figures come from the
repeat with the lowest p95 (the least disturbed one on a shared machine, as ``timeit`` takes the
best). Figures per planner ``P``:

- ``P_replan_p50_ms``, ``P_replan_p95_ms``, ``P_replan_max_ms``: wall time of the ego's replans
  (the planner's own ``ReplanInfo.wall_ms``: multi-start IBR solves + result assembly);
- ``P_realtime_factor``: 15 s of simulated time / wall time of ``run_episode`` (SUMO start,
  all steps, close; policy construction and table loading excluded);
- ``P_fallbacks``: replans that ended in the safe fallback (0 expected);
- ``P_replan_p95_ms_safety_off``: the replan p95 of the same episode with the safety envelope off
  (the planner's own solve; the figures above are with the envelope on, the default);
- ``P_decision_p95_ms`` and ``P_decision_p95_ms_safety_off``: wall time of the ego's whole
  decision (its policy's ``act``: the replan plus, when on, the safety envelope's check and
  response), with the envelope on (the default) and off, same episode otherwise;
- ``P_replan_p95_pooled_ratio_safety``: the replan p95 over the replans of *all* repeats with the
  envelope on, divided by the same with it off (pooling ~5 x 150 replans per side makes the p95
  far less sensitive to one disturbed repeat than the least-disturbed-repeat figures above);
- ``P_envelope_decision_p95_ratio``: in each envelope-on episode, the p95 of the whole decision
  divided by the p95 of the planner's ``act`` under the envelope *at the same steps* (so the ratio
  is the envelope's own share -- check, response, warm-start hook -- free of episode-to-episode
  noise); the median over the repeats. The envelope's target (within 10 %) is judged on this one and
  on the pooled ratio.

The safety envelope's own cost, outside any episode (:mod:`hgtp_sumo.safety.envelope`):
``safety_check_us`` is one ``decide`` with 8 cars in range whose command it lets through (the
common case), ``safety_intervene_us`` one where it replaces the command (abort + braking),
best of 5 repeats of 2000 calls.

``hierarchical_adaptive`` plans with the default 8 hypotheses ({4D, 3D} x beta {0.1, 0.3, 1,
3}); its replan time includes the belief update (once per 0.5 s, so about every fifth replan).
``hypotheses_build_s``: wall time to solve those 8 tables from an empty cache (a temporary
folder), as :func:`hgtp_sumo.strategic.cache.get_or_build_many` does before an episode or batch.

Targets (2 cores): hierarchical p95 <= 10 ms (stretch 1 ms), tactical_long p95 <= 100 ms, a
hierarchical episode >= 10x faster than real time; ``safety_check_us`` <= 50 us with 8 cars and the
replan p95 with the envelope within 10 % of without; hierarchical_adaptive p95 <= 2 ms.
The decision p95 (replan + envelope) is reported beside it: where the envelope replaces most
commands of the episode it also carries the response's cost.

The same episode of ``hierarchical_3d`` on the S-bend net (``curved2``, an 18-edge route with
radius-300 m arcs; lanes at each car's ``s``, Frenet dynamics with the route's curvature; envelope
on) gives ``curved_hierarchical_3d_replan_p50_ms`` / ``_p95_ms`` / ``_max_ms`` /
``_realtime_factor`` / ``_fallbacks``, and ``curved_vs_straight_p95_ratio`` (target <= 1.2).

A scene with 8 other cars in range (:func:`scene_data`): the same overtaking start with
eight more scripted cars at 29-30 m/s in both lanes around the ego (all within the scene's 150 m
for the whole episode), ``hierarchical_3d``, envelope on: ``scene_k8_hierarchical_3d_replan_p50_ms``
/ ``_p95_ms`` (target <= 3 ms) / ``_max_ms`` / ``_realtime_factor`` / ``_fallbacks``, and
``scene_k8_mean_others`` (the mean number of other cars in the ego's tactical problem per
replan, 8 expected) and ``scene_k8_vs_pair_p95_ratio`` (against ``hierarchical_3d_replan_p95_ms``).
On a shared machine the wall-time p95 is set by preemption, so the same two episodes are also
timed in the replanning thread's CPU time (``time.thread_time`` around ``plan_scene``):
``hierarchical_3d_replan_cpu_p95_ms``, ``scene_k8_hierarchical_3d_replan_cpu_p95_ms`` and
``scene_k8_vs_pair_cpu_p95_ratio`` (best of the repeats).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from . import Figure
from ..shipped import NETS

_NET = NETS / "highway2.net.xml"
PLANNERS = ("tactical", "tactical_long", "hierarchical_3d", "hierarchical_4d", "hierarchical_adaptive")


_CURVED = {"net": str(_NET.with_name("curved2.net.xml")), "from_edge": "s0", "to_edge": "s4"}


def scenario_data(planner: str, duration_s: float = 15.0, curved: bool = False) -> dict:
    """The benchmark's overtaking scenario (plain YAML-like data) for ``planner`` (on the S-bend
    route with ``curved``)."""
    return {
        "name": f"bench-tactical-{planner}",
        "simulation": {"duration_s": duration_s, "seed": 0},
        "road": dict(_CURVED) if curved else {"net": str(_NET)},
        "ego": {"id": "ego", "start": {"s_m": 100.0, "lane": 1, "speed_mps": 30.0}, "driver": {"type": planner}},
        "humans": [{"id": "human", "start": {"s_m": 125.0, "lane": 1, "speed_mps": 28.0},
                    "driver": {"type": "scripted", "speed_mps": 28.0}}],
        "success": {"kind": "ahead_in_lane", "other": "human"},
    }


#: The scene benchmark's eight other cars: (id, s_m, lane, speed_mps) around the ego (s 100, lane 1).
SCENE_OTHERS: tuple[tuple[str, float, int, float], ...] = (
    ("o1", 40.0, 1, 30.0), ("o2", 70.0, 0, 29.0), ("o3", 110.0, 0, 29.5), ("o4", 150.0, 0, 29.0),
    ("o5", 165.0, 1, 29.0), ("o6", 190.0, 0, 29.5), ("o7", 60.0, 1, 30.0), ("o8", 215.0, 1, 29.0),
)


def scene_data(planner: str = "hierarchical_3d", duration_s: float = 15.0) -> dict:
    """The benchmark's overtaking scenario with the eight other cars of :data:`SCENE_OTHERS`."""
    data = scenario_data(planner, duration_s)
    data["name"] = f"bench-tactical-scene-k8-{planner}"
    data["humans"] = data["humans"] + [
        {"id": vid, "start": {"s_m": s, "lane": lane, "speed_mps": v}, "driver": {"type": "scripted", "speed_mps": v}}
        for vid, s, lane, v in SCENE_OTHERS]
    return data


class _Timed:
    """Times ``act`` of the policy it wraps (the ego's whole decision)."""

    def __init__(self, inner):
        self.inner = inner
        self.vehicle_id = inner.vehicle_id
        self.driven_by_sumo = inner.driven_by_sumo
        self.ms: list[float] = []
        self.n_others: list[int] = []

    def reset(self, road, dt_s, seed):
        self.inner.reset(road, dt_s, seed)

    def act(self, obs):
        t0 = time.perf_counter()
        cmd = self.inner.act(obs)
        self.ms.append(1e3 * (time.perf_counter() - t0))
        planner = self.inner
        while getattr(planner, "inner", None) is not None and not hasattr(planner, "scene"):
            planner = planner.inner
        scene = getattr(planner, "scene", None)
        if scene is not None:
            self.n_others.append(scene.n_others)
        return cmd


def _episode(planner: str, duration_s: float, safety: bool = True, curved: bool = False, scene: bool = False):
    from ..config.scenario import parse_scenario
    from ..policies import build_all
    from ..sim.loop import run_episode

    base = scene_data(planner, duration_s) if scene else scenario_data(planner, duration_s, curved)
    data = {**base, "safety": {"enabled": safety}}
    scenario = parse_scenario(data, _NET.parent / "bench.yaml")
    policies = build_all(scenario)  # loads (or once builds) the value tables
    timed = policies["ego"] = _Timed(policies["ego"])
    # with the envelope on, also time the planner under it: the same steps with and without it
    under = timed.inner
    if hasattr(under, "envelope"):
        under.inner = under = _Timed(under.inner)
    else:
        under = timed
    t0 = time.perf_counter()
    log = run_episode(scenario, policies)
    wall = time.perf_counter() - t0
    if log.status != "ok":
        raise RuntimeError(f"benchmark episode of {planner} failed: {log.reason}")
    _episode.last_n_others = timed.n_others  # type: ignore[attr-defined]
    return log, wall, np.asarray(timed.ms), np.asarray(under.ms)


def _replan_cpu_ms(scene: bool) -> np.ndarray:
    """CPU time [ms] of the ego's replans (``plan_scene``, its own thread) over one 15 s episode of
    the pair benchmark (``scene`` False) or the scene with 8 others, envelope on."""
    from ..config.scenario import parse_scenario
    from ..policies import build_all
    from ..sim.loop import run_episode

    data = scene_data() if scene else scenario_data("hierarchical_3d")
    scenario = parse_scenario({**data, "safety": {"enabled": True}}, _NET.parent / "bench.yaml")
    policies = build_all(scenario)
    planner = policies["ego"]
    while not hasattr(planner, "planner") and getattr(planner, "inner", None) is not None:
        planner = planner.inner
    cpu: list[float] = []
    reset = planner.reset

    def timed_reset(road, dt_s, seed):
        reset(road, dt_s, seed)
        plan = planner.planner.plan_scene

        def plan_scene(sc, shift=1):
            c0 = time.thread_time()
            r = plan(sc, shift)
            cpu.append(1e3 * (time.thread_time() - c0))
            return r

        planner.planner.plan_scene = plan_scene

    planner.reset = timed_reset
    log = run_episode(scenario, policies)
    if log.status != "ok":
        raise RuntimeError(f"benchmark episode failed: {log.reason}")
    return np.asarray(cpu)


def scene_figures(repeats: int = 3, pair_p95_ms: float | None = None) -> list[Figure]:
    """The scene-with-8-others figures of the module docstring (best of ``repeats`` by p95)."""
    _episode("hierarchical_3d", 1.0, True, scene=True)  # warm-up
    runs = []
    for _ in range(repeats):
        log, wall, _, _ = _episode("hierarchical_3d", 15.0, True, scene=True)
        ms = log.replan_ms[:, 0]
        ms = ms[np.isfinite(ms)]
        runs.append((float(np.percentile(ms, 95)), ms, log, wall, list(_episode.last_n_others)))  # type: ignore[attr-defined]
    p95, ms, log, wall, n_others = min(runs, key=lambda r: r[0])
    figs = [
        Figure("scene_k8_hierarchical_3d_replan_p50_ms", float(np.percentile(ms, 50)), "ms"),
        Figure("scene_k8_hierarchical_3d_replan_p95_ms", p95, "ms"),
        Figure("scene_k8_hierarchical_3d_replan_max_ms", float(ms.max()), "ms"),
        Figure("scene_k8_hierarchical_3d_realtime_factor", float((log.time_s[-1] - log.time_s[0]) / wall), "x"),
        Figure("scene_k8_hierarchical_3d_fallbacks", float(log.fallback[:, 0].sum()), "replans"),
        Figure("scene_k8_mean_others", float(np.mean(n_others)) if n_others else 0.0, "cars"),
    ]
    if pair_p95_ms:
        figs.append(Figure("scene_k8_vs_pair_p95_ratio", p95 / pair_p95_ms, "x"))
    cpu = {sc: min(float(np.percentile(_replan_cpu_ms(sc), 95)) for _ in range(repeats)) for sc in (False, True)}
    figs += [
        Figure("hierarchical_3d_replan_cpu_p95_ms", cpu[False], "ms"),
        Figure("scene_k8_hierarchical_3d_replan_cpu_p95_ms", cpu[True], "ms"),
        Figure("scene_k8_vs_pair_cpu_p95_ratio", cpu[True] / cpu[False], "x"),
    ]
    return figs


def _safety_check_us(intervene: bool) -> float:
    """Microseconds per ``SafetyEnvelope.decide`` with 8 cars in range (module docstring)."""
    from ..config.safety import SafetyConfig
    from ..road import load_road
    from ..safety.envelope import SafetyEnvelope
    from ..types import Command, Observation, VehicleState

    env = SafetyEnvelope(SafetyConfig(), load_road(_NET), 0.1, 4.5, 1.8)
    env.warm_up()
    ego = VehicleState(500.0, 0.0, 0.02, 32.0, 4.5, 1.8)
    cars = {f"c{i}": VehicleState(500.0 + ds, d, 0.0, 31.0, 4.5, 1.8) for i, (ds, d) in enumerate(
        [(40.0, 0.0), (90.0, 0.0), (-40.0, 0.0), (30.0, 3.7), (-60.0, 3.7), (120.0, 3.7), (-120.0, 0.0), (200.0, 3.7)])}
    if intervene:  # a slow car close ahead in the target lane of a move to the left
        cars["c3"] = VehicleState(512.0, 3.7, 0.0, 25.0, 4.5, 1.8)
        ego = VehicleState(500.0, 1.2, 0.05, 32.0, 4.5, 1.8)
    obs = Observation(0.0, 0, 0.1, "ego", {"ego": ego, **cars})
    cmd = Command(ego.s_m + 3.2, ego.d_m + 3.2 * np.sin(ego.heading_rad), ego.heading_rad, ego.speed_mps + 0.1, 1.0, 0.0)
    if (env.decide(obs, "ego", cmd).info is not None) != intervene:
        raise RuntimeError("safety benchmark: the envelope did not do what the case expects")
    best = np.inf
    n = 2000
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(n):
            env.decide(obs, "ego", cmd)
        best = min(best, (time.perf_counter() - t0) / n)
    return 1e6 * best


def hypotheses_build_s() -> float:
    """Seconds to solve the default hypothesis tables into an empty (temporary) cache."""
    import tempfile

    from ..config.drivers import AdaptiveConfig
    from ..strategic.cache import get_or_build_many

    configs = [h.strategic for h in AdaptiveConfig().hypotheses]
    with tempfile.TemporaryDirectory(prefix="hgtp-bench-tables-") as tmp:
        t0 = time.perf_counter()
        get_or_build_many(configs, Path(tmp))
        return time.perf_counter() - t0


def run(args) -> list[Figure]:
    """Measure and return the figures (see the module docstring)."""
    repeats = int(getattr(args, "repeats", None) or 5)
    figures: list[Figure] = [Figure("safety_check_us", _safety_check_us(False), "us"),
                             Figure("safety_intervene_us", _safety_check_us(True), "us")]
    for planner in PLANNERS:
        _episode(planner, 1.0)  # warm-up: table cache, numba cache, imports
        best: dict[bool, tuple] = {}
        pooled: dict[bool, list[np.ndarray]] = {True: [], False: []}
        same_steps: list[float] = []
        # envelope on and off interleaved, so that a disturbance hits both alike
        for _ in range(repeats):
            for safety in (True, False):
                log, wall, dec, under = _episode(planner, 15.0, safety)
                ms = log.replan_ms[:, 0]
                ms = ms[np.isfinite(ms)]
                pooled[safety].append(ms)
                if safety:  # the same steps' decisions with and without the envelope's share
                    same_steps.append(float(np.percentile(dec, 95) / np.percentile(under, 95)))
                run = (float(np.percentile(ms, 95)), ms, log, wall, dec)
                if safety not in best or run[0] < best[safety][0]:
                    best[safety] = run  # the least disturbed repeat
        _, ms, log, wall, dec = best[True]
        p95_on, p95_off = (float(np.percentile(np.concatenate(pooled[s]), 95)) for s in (True, False))
        figures += [
            Figure(f"{planner}_replan_p50_ms", float(np.percentile(ms, 50)), "ms"),
            Figure(f"{planner}_replan_p95_ms", float(np.percentile(ms, 95)), "ms"),
            Figure(f"{planner}_replan_max_ms", float(ms.max()), "ms"),
            Figure(f"{planner}_realtime_factor", float((log.time_s[-1] - log.time_s[0]) / wall), "x"),
            Figure(f"{planner}_fallbacks", float(log.fallback[:, 0].sum()), "replans"),
            Figure(f"{planner}_replan_p95_ms_safety_off", float(best[False][0]), "ms"),
            Figure(f"{planner}_decision_p95_ms", float(np.percentile(dec, 95)), "ms"),
            Figure(f"{planner}_decision_p95_ms_safety_off", float(np.percentile(best[False][4], 95)), "ms"),
            Figure(f"{planner}_replan_p95_pooled_ratio_safety", p95_on / p95_off, "x"),
            Figure(f"{planner}_envelope_decision_p95_ratio", float(np.median(same_steps)), "x"),
        ]
    # the S-bend, hierarchical 3D, envelope on
    _episode("hierarchical_3d", 1.0, True, True)
    runs = []
    for _ in range(repeats):
        log, wall, _, _ = _episode("hierarchical_3d", 15.0, True, True)
        ms = log.replan_ms[:, 0]
        ms = ms[np.isfinite(ms)]
        runs.append((float(np.percentile(ms, 95)), ms, log, wall))
    p95, ms, log, wall = min(runs, key=lambda r: r[0])
    straight = next(f.value for f in figures if f.name == "hierarchical_3d_replan_p95_ms")
    figures += [
        Figure("curved_hierarchical_3d_replan_p50_ms", float(np.percentile(ms, 50)), "ms"),
        Figure("curved_hierarchical_3d_replan_p95_ms", p95, "ms"),
        Figure("curved_hierarchical_3d_replan_max_ms", float(ms.max()), "ms"),
        Figure("curved_hierarchical_3d_realtime_factor", float((log.time_s[-1] - log.time_s[0]) / wall), "x"),
        Figure("curved_hierarchical_3d_fallbacks", float(log.fallback[:, 0].sum()), "replans"),
        Figure("curved_vs_straight_p95_ratio", p95 / straight, "x"),
    ]
    figures += scene_figures(repeats, straight)
    figures.append(Figure("hypotheses_build_s", hypotheses_build_s(), "s"))
    return figures
