"""Reproduce the paper (Fisac et al., ICRA 2019): its case studies, outcome table and studies.

``reproduce(out_dir, quick=...)`` builds the run matrix (:func:`cases`), runs it in parallel with
the batch machinery (:func:`hgtp_sumo.runner.batch.run_batch`: one process per run, value tables and
numba warmed once before fan-out, per-run ``trajectory.png`` drawn by the children), classifies
every episode in the paper's words (:mod:`hgtp_sumo.metrics.outcomes`), checks it against the
paper's expectations (:mod:`hgtp_sumo.reproduce.paper`), draws the strategic value
snapshots of the hierarchical runs (:mod:`hgtp_sumo.metrics.value_snapshots`, fed with arrays
evaluated here from the run's own value table) and writes ``report.md`` + ``outcomes.json``.

The matrix (every case is one run of an unmodified scenario file plus ``--set`` style overrides;
the authors' starts are never changed):

    matrix      easy_merge, hard_merge, overtaking, far_overtaking
                × tactical, tactical_long, hierarchical_3d, hierarchical_4d
                × the optimizer human (the paper's plan-aware simulated human) and the follower human
    slow_human  overtaking_slow_human (scripted 24 m/s human) × the four planners
    influence   hard_merge × hierarchical_3d/4d with ``tactical.solver.influence: true``
                (the "off" rows are the matrix runs: the paper preset has it off)
    beta        overtaking × hierarchical_4d × beta in BETAS_QUICK / BETAS_FULL
    adaptive    the five scenarios × hierarchical_adaptive (not in the paper: no
                expectation, rows marked —) against the optimizer human (the scripted one in
                overtaking_slow_human)

Where our outcome disagrees with the paper the report says so, with the note in
:data:`hgtp_sumo.reproduce.paper.NOTES`.

The paper's outcomes are those of the *raw* planners: every case runs with the safety envelope
off (``safety.enabled=false``), and once more with it on (the default of every scenario) so that
each row also says how often the envelope intervened and what the outcome became with it
(:class:`EnvelopeRun`); the two runs are identical where it never intervened.
"""

from __future__ import annotations

import math
import os
import subprocess
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ..metrics.episode import EpisodeMetrics
from ..metrics.outcomes import (
    ACCEL_MIN_MPS,
    BRAKE_AFTER_PEAK_MPS,
    CLOSE_IN_MIN_M,
    HARD_BRAKE_MPS2,
    MERGE_ATTEMPT_LATERAL_M,
    Outcome,
    classify,
    describe,
    track_from_log,
)
from ..shipped import SCENARIOS
from .paper import (
    NOTES,
    PAPER,
    BetaSwitch,
    Expectation,
    Verdict,
    beta_expectation,
    check,
    switch_beta,
)

SCENARIO_DIR = SCENARIOS
MATRIX_SCENARIOS = ("easy_merge", "hard_merge", "overtaking", "far_overtaking")
PLANNERS = ("tactical", "tactical_long", "hierarchical_3d", "hierarchical_4d")
HUMANS = ("optimizer", "follower")
BETAS_QUICK = (0.1, 0.2, 0.3, 0.5, 1.0)
BETAS_FULL = (0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.7, 1.0, 2.0, 5.0)
#: Runs that get an animated GIF in the full run.
GIF_CASES = ("matrix/overtaking/hierarchical_3d/optimizer", "matrix/hard_merge/hierarchical_3d/optimizer",
             "matrix/overtaking/hierarchical_4d/optimizer")

#: Diagnostic variants (scenario, ego, what changed, tactical config in YAML flow style): one
#: planner setting changed at a time, to locate the cause of a disagreement with the paper.
DIAGNOSTICS: tuple[tuple[str, str, str, str], ...] = (
    ("easy_merge", "tactical", "inits=shifted,left,right", "{preset: paper, solver: {inits: [shifted, left, right]}}"),
    ("easy_merge", "tactical", "lane_sigma=0.5 lane widths", "{preset: paper, leader: {lane_sigma_lane_widths: 0.5}}"),
    ("hard_merge", "tactical_long", "inits=shifted only", "{preset: paper_long, solver: {inits: [shifted]}}"),
    ("overtaking", "tactical_long", "inits=shifted only", "{preset: paper_long, solver: {inits: [shifted]}}"),
    ("overtaking_slow_human", "tactical_long", "inits=shifted only", "{preset: paper_long, solver: {inits: [shifted]}}"),
)

@dataclass(frozen=True)
class Case:
    """One row of the reproduce matrix: a scenario file, its drivers and overrides."""

    study: str
    scenario: str
    ego: str
    human: str
    variant: str = ""
    overrides: tuple[str, ...] = ()
    beta: float | None = None

    @property
    def key(self) -> str:
        return "/".join(p for p in (self.study, self.scenario, self.ego, self.human, self.variant) if p)

    @property
    def expectation(self) -> Expectation | None:
        if self.study == "beta":
            return beta_expectation(float(self.beta))
        if self.study == "diagnostic":
            # The paper's statement about the unmodified planner, to show what a setting changes.
            return PAPER.get((self.scenario, self.ego, ""))
        if self.study == "matrix" and self.human != "optimizer":
            # The paper's statements are about its plan-aware simulated human (our `optimizer`);
            # the follower rows are checked against the same statements, as a sensitivity.
            return PAPER.get((self.scenario, self.ego, ""))
        return PAPER.get((self.scenario, self.ego, self.variant))


def matrix_case(scenario: str, ego: str, human: str = "optimizer") -> Case:
    """The matrix case of ``scenario`` (a file stem in ``scenarios/``) with ego driver type ``ego``
    (default settings of that type) against the ``human`` driver type."""
    return Case("matrix", scenario, ego, human,
                overrides=(f"ego.driver={{type: {ego}}}", f"humans.0.driver={{type: {human}}}"))


def cases(quick: bool = False) -> tuple[Case, ...]:
    """Every case of the reproduce run (quick: fewer beta values; the same rows otherwise)."""
    out: list[Case] = []
    for scen in MATRIX_SCENARIOS:
        for ego in PLANNERS:
            for human in HUMANS:
                out.append(matrix_case(scen, ego, human))
    for ego in PLANNERS:
        out.append(Case("slow_human", "overtaking_slow_human", ego, "scripted", overrides=(f"ego.driver={{type: {ego}}}",)))
    for ego in ("hierarchical_3d", "hierarchical_4d"):
        out.append(Case("influence", "hard_merge", ego, "optimizer", "influence", overrides=(
            f"ego.driver={{type: {ego}, tactical: {{preset: paper, solver: {{influence: true}}}}}}",
            "humans.0.driver={type: optimizer}")))
        out.append(Case("influence", "hard_merge", ego, "optimizer", "no_influence", overrides=(
            f"ego.driver={{type: {ego}}}", "humans.0.driver={type: optimizer}")))
    for scen, ego, what, tac in DIAGNOSTICS:
        out.append(Case("diagnostic", scen, ego, "scripted" if scen == "overtaking_slow_human" else "optimizer", what,
                        overrides=(f"ego.driver={{type: {ego}, tactical: {tac}}}",)
                        + (() if scen == "overtaking_slow_human" else ("humans.0.driver={type: optimizer}",))))
    for scen in MATRIX_SCENARIOS + ("overtaking_slow_human",):
        human = "scripted" if scen == "overtaking_slow_human" else "optimizer"
        out.append(Case("adaptive", scen, "hierarchical_adaptive", human, overrides=(
            "ego.driver={type: hierarchical_adaptive}",) + (() if human == "scripted" else ("humans.0.driver={type: optimizer}",))))
    for beta in (BETAS_QUICK if quick else BETAS_FULL):
        out.append(Case("beta", "overtaking", "hierarchical_4d", "optimizer", f"beta={beta:g}", beta=beta, overrides=(
            f"ego.driver={{type: hierarchical_4d, strategic: {{preset: paper_4d, beta: {beta!r}}}}}",
            "humans.0.driver={type: optimizer}")))
    return tuple(out)


@dataclass(frozen=True)
class EnvelopeRun:
    """The same case with the safety envelope on: its interventions and its outcome."""

    run_dir: Path
    status: str
    interventions: int
    first_time_s: float | None
    by_stage: dict[str, int]
    outcome: Outcome | None

    def text(self) -> str:
        """One report cell: ``none`` or ``N steps from t s (stages); outcome``."""
        if self.status != "ok":
            return f"run {self.status}"
        if not self.interventions:
            return "none"
        stages = ", ".join(f"{k} {v}" for k, v in self.by_stage.items())
        label = describe(self.outcome) if self.outcome is not None else "—"
        return f"{self.interventions} steps from {self.first_time_s:.1f} s ({stages}); with it: {label}"


@dataclass(frozen=True)
class CaseResult:
    """A case, its raw run (folder, status) and, when it ran, its metrics (typed, read from the
    run folder), outcome and verdict; ``envelope`` the same case with the safety envelope on."""

    case: Case
    run_name: str
    run_dir: Path
    status: str
    reason: str
    outcome: Outcome | None
    verdict: Verdict | None
    metrics: EpisodeMetrics | None
    envelope: EnvelopeRun | None = None


@dataclass(frozen=True)
class CaseRuns:
    """What :func:`run_cases` returns: ``results`` by case key, the batch's wall time [s] and how
    many runs were kept from an earlier batch (``resume``)."""

    results: dict[str, CaseResult]
    batch_wall_s: float
    kept: int


@dataclass(frozen=True)
class ReproduceResult:
    out_dir: Path
    report: Path
    results: tuple[CaseResult, ...]
    wall_s: float
    batch_wall_s: float
    disagreements: int
    switch: BetaSwitch


def _sweep(case_list: tuple[Case, ...], out_dir: Path, quick: bool):
    from ..config import load_scenario
    from ..config.sweep import RunSpec, Sweep, SweepConfig

    runs: list[RunSpec] = []
    names: dict[str, str] = {}
    env_names: dict[str, str] = {}
    seen: set[str] = set()
    for c in case_list:
        path = SCENARIO_DIR / f"{c.scenario}.yaml"
        # the raw planner (the paper's outcome) and the same case behind the safety envelope
        for target, ov in ((names, c.overrides + ("safety.enabled=false", "outputs.plot=true", "outputs.fcd=false")),
                           (env_names, c.overrides + ("safety.enabled=true", "outputs.plot=false", "outputs.fcd=false"))):
            sc = load_scenario(path, ov)
            target[c.key] = sc.run_name
            if sc.run_name in seen:  # an identical run serves several cases
                continue
            seen.add(sc.run_name)
            runs.append(RunSpec(len(runs), sc, path, ov, sc.config.simulation.seed))
    cfg = SweepConfig(name="reproduce-quick" if quick else "reproduce",
                      scenarios=tuple(sorted({str(r.scenario_file) for r in runs})), plots=True, timeout_s=900.0)
    from ..config.base import stable_hash

    sweep = Sweep(config=cfg, source=out_dir / "reproduce", runs=tuple(runs),
                  sweep_hash=stable_hash({"runs": [r.scenario.config_hash for r in runs]}))
    return sweep, names, env_names


def _evaluate(c: Case, run_dir: Path, row: dict[str, Any], reference: dict[str, CaseResult]) -> CaseResult:
    from ..runner.run_folder import load_episode, load_metrics

    status, reason = row["status"], row.get("reason", "")
    metrics: EpisodeMetrics | None = None
    outcome = verdict = None
    mfile = run_dir / "metrics.json"
    if status == "ok" and mfile.is_file():
        metrics = load_metrics(mfile)
        log = load_episode(run_dir / "episode.npz")
        outcome = classify(metrics, track_from_log(log))
        exp = c.expectation
        if exp is not None:
            verdict = check(outcome, exp)
            verdict = _extra_checks(c, outcome, verdict, reference)
    return CaseResult(c, row["run_name"], run_dir, status, reason, outcome, verdict, metrics)


def _envelope_run(run_dir: Path, row: dict[str, Any]) -> EnvelopeRun:
    from ..runner.run_folder import load_episode, load_metrics

    mfile = run_dir / "metrics.json"
    if row["status"] != "ok" or not mfile.is_file():
        return EnvelopeRun(run_dir, row["status"], 0, None, {}, None)
    metrics = load_metrics(mfile)
    sm = metrics.safety
    outcome = classify(metrics, track_from_log(load_episode(run_dir / "episode.npz")))
    if sm is None:
        return EnvelopeRun(run_dir, "ok", 0, None, {}, outcome)
    return EnvelopeRun(run_dir, "ok", sm.intervention_steps, sm.onsets[0][0] if sm.onsets else None,
                       dict(sm.by_stage), outcome)


def _extra_checks(c: Case, o: Outcome, v: Verdict, reference: dict[str, CaseResult]) -> Verdict:
    """Cross-run statements: on the easy merge the hierarchical AVs merge sooner than tactical."""
    if not (c.scenario == "easy_merge" and c.ego.startswith("hierarchical") and c.study == "matrix"):
        return v
    ref = reference.get(f"matrix/easy_merge/tactical/{c.human}")
    t_tac = ref.outcome.merge_time_s if (ref and ref.outcome) else None
    failed = list(v.failed)
    if o.merge_time_s is not None and t_tac is not None and not o.merge_time_s < t_tac:
        failed.append(f"not sooner than tactical ({o.merge_time_s:.1f} s vs {t_tac:.1f} s)")
    return Verdict(not failed, v.expected, v.measured, tuple(failed))


# ------------------------------------------------------------------------------ value snapshots
def _snapshot_times(o: Outcome, duration_s: float) -> list[float]:
    ts = [0.0] + [round(t, 1) for t in o.lane_change_times_s]
    if len(ts) < 3:
        ts += [round(duration_s / 2, 1), round(duration_s, 1)]
    out: list[float] = []
    for t in sorted(ts):
        if all(abs(t - u) >= 0.5 for u in out):
            out.append(t)
    return out[:4]


def value_snapshots(run_dir: Path, outcome: Outcome, path: Path) -> Path:
    """Draw the AV's strategic value around the human at a few times of a hierarchical run.

    Reads the run's resolved config (its strategic settings, hence its cached value table) and
    ``episode.npz``; evaluates the table on a mesh of candidate ego positions and hands arrays to
    :func:`hgtp_sumo.metrics.value_snapshots.plot_value_snapshots`."""
    import numpy as np

    from ..config import load_scenario
    from ..metrics.value_snapshots import plot_value_snapshots
    from ..runner.run_folder import load_episode
    from ..strategic.cache import get_or_build

    sc = load_scenario(run_dir / "config.resolved.yaml")
    drv = sc.config.ego.driver
    table = get_or_build(drv.strategic)
    log = load_episode(run_dir / "episode.npz")
    e, h = log.index(log.ego_id), 1 if log.index(log.ego_id) == 0 else 0
    times = _snapshot_times(outcome, float(log.time_s[-1]))
    steps = [int(np.argmin(np.abs(log.time_s - t))) for t in times]
    # The table's own x_rel domain (beyond it the value is the clamped edge value).
    xs = np.linspace(float(table.lo[0]), float(table.hi[0]), 161)
    c, w = np.asarray(log.lane_centers_m), np.asarray(log.lane_widths_m)
    ds = np.linspace(c[0] - 0.5 * w[0], c[-1] + 0.5 * w[-1], 49)
    X, Dm = np.meshgrid(xs, ds, indexing="xy")
    vals = np.empty((len(steps), ds.size, xs.size))
    for k, i in enumerate(steps):
        ego, hum = log.states[i, e], log.states[i, h]
        cols = [X.ravel(), Dm.ravel()]
        if table.dim == 4:
            cols.append(np.full(X.size, hum[1]))
        cols.append(np.full(X.size, ego[3] - hum[3]))
        pts = np.clip(np.stack(cols, axis=1), table.lo, table.hi)
        vals[k] = table.values(np.ascontiguousarray(pts)).reshape(X.shape)
    return plot_value_snapshots(
        path, [float(log.time_s[i]) for i in steps], xs, ds, vals, log.states[steps, e], log.states[steps, h],
        (float(log.lengths_m[e]), float(log.lengths_m[h])), (float(log.widths_m[e]), float(log.widths_m[h])),
        tuple(c), tuple(w), title=f"{sc.config.name}: {drv.type} (beta = {drv.strategic.beta}) vs {sc.config.humans[0].driver.type}")


# ------------------------------------------------------------------------------ orchestration
def run_cases(case_list: tuple[Case, ...], out_dir: Path | str, *, workers: int = 2, progress: bool = True,
              quick: bool = False, resume: bool = False) -> "CaseRuns":
    """Run ``case_list`` with :func:`hgtp_sumo.runner.batch.run_batch` into ``out_dir/runs/`` (identical
    runs once) and classify each; returns the :class:`CaseRuns`.
    ``resume`` keeps runs already finished in ``out_dir`` (see :func:`hgtp_sumo.runner.batch.run_batch`)."""
    from ..runner.batch import run_batch

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sweep, names, env_names = _sweep(case_list, out, quick)
    if progress:
        print(f"reproduce: {len(case_list)} cases, {len(sweep.runs)} runs, {workers} workers -> {out}", flush=True)
    batch = run_batch(sweep, out, workers=workers, progress=progress, resume=resume)
    rows = {r["run_name"]: r for r in batch.rows}
    results: dict[str, CaseResult] = {}
    # Tactical first: the easy-merge "sooner than tactical" check needs its merge time.
    for c in sorted(case_list, key=lambda c: c.ego != "tactical"):
        rn, en = names[c.key], env_names[c.key]
        res = _evaluate(c, out / "runs" / rn, rows[rn], results)
        results[c.key] = replace(res, envelope=_envelope_run(out / "runs" / en, rows[en]))
    return CaseRuns(results, batch.wall_s, batch.skipped)


class UnknownCases(ValueError):
    """A ``cases`` pattern that matches no case (the message lists some case keys)."""


def select_cases(case_list: tuple[Case, ...], pattern: str | None) -> tuple[Case, ...]:
    """The cases whose :attr:`Case.key` matches one of the comma-separated shell patterns of
    ``pattern`` (``matrix/overtaking/hierarchical_3d/*``); all of them for None."""
    import fnmatch

    if pattern is None:
        return case_list
    pats = [p.strip() for p in pattern.split(",") if p.strip()]
    out = tuple(c for c in case_list if any(fnmatch.fnmatchcase(c.key, p) for p in pats))
    if not out:
        keys = [c.key for c in case_list]
        raise UnknownCases(f"--cases {pattern!r} matches no case; cases are named like {', '.join(keys[:3])}, ... "
                           f"({len(keys)} in all)")
    return out


def reproduce(out_dir: Path | str, *, quick: bool = False, workers: int = 2, progress: bool = True,
              gifs: bool | None = None, resume: bool = False, only: str | None = None) -> ReproduceResult:
    """Run every case of :func:`cases` into ``out_dir/runs/`` and write ``out_dir/report.md``.

    ``gifs`` (default: not ``quick``) animates the runs of :data:`GIF_CASES`; ``resume`` keeps the
    runs already finished in ``out_dir`` (same configs) and only re-draws and re-writes; ``only``
    runs the cases :func:`select_cases` picks (:class:`UnknownCases` if none). Returns the
    :class:`ReproduceResult`; runs that fail are reported as such, never raised."""
    from ..runner.run import plot_run

    t0 = time.perf_counter()
    out = Path(out_dir)
    case_list = select_cases(cases(quick), only)
    runs = run_cases(case_list, out, workers=workers, progress=progress, quick=quick, resume=resume)
    results, batch_wall = runs.results, runs.batch_wall_s
    ordered = tuple(results[c.key] for c in case_list)

    fig_dir = out / "figures"
    snapshots: dict[str, Path] = {}
    for r in ordered:
        if r.outcome is None or r.case.ego not in ("hierarchical_3d", "hierarchical_4d"):
            continue
        if r.case.study == "beta" and r.case.beta not in (0.1, 0.3, 1.0):
            continue
        name = r.case.key.replace("/", "__").replace("=", "")
        try:
            snapshots[r.case.key] = value_snapshots(r.run_dir, r.outcome, fig_dir / f"value_{name}.png")
        except Exception as exc:  # a picture must not sink the report; say so in it
            print(f"warning: value snapshots of {r.case.key} failed: {type(exc).__name__}: {exc}", flush=True)
    gif_paths: dict[str, Path] = {}
    if gifs if gifs is not None else not quick:
        for key in GIF_CASES:
            r = results.get(key)
            if r is not None and r.outcome is not None:
                gif_paths[key] = [p for p in plot_run(r.run_dir, gif=True) if p.suffix == ".gif"][0]

    betas = [(r.case.beta, r.outcome) for r in ordered if r.case.study == "beta" and r.outcome is not None]
    switch = switch_beta(betas)
    wall = time.perf_counter() - t0
    report = out / "report.md"
    text = render_report(ordered, snapshots, gif_paths, switch, out, quick=quick, wall_s=wall,
                         batch_wall_s=batch_wall, workers=workers, kept=runs.kept)
    from ..runner.run_folder import write_json_atomic, write_text_atomic

    write_text_atomic(report, text)
    write_json_atomic(out / "outcomes.json", [_json_row(r) for r in ordered])
    disagree = sum(1 for r in ordered if r.case.study != "diagnostic"
                   and ((r.verdict is not None and not r.verdict.agrees) or r.status != "ok"))
    return ReproduceResult(out, report, ordered, wall, batch_wall, disagree, switch)


def _json_row(r: CaseResult) -> dict[str, Any]:
    from dataclasses import asdict

    return {
        "case": r.case.key, "study": r.case.study, "scenario": r.case.scenario, "ego": r.case.ego,
        "human": r.case.human, "variant": r.case.variant, "beta": r.case.beta, "run_name": r.run_name,
        "status": r.status, "reason": r.reason,
        "outcome": asdict(r.outcome) if r.outcome else None,
        "expected": r.verdict.expected if r.verdict else None,
        "agrees": r.verdict.agrees if r.verdict else None,
        "failed": list(r.verdict.failed) if r.verdict else [],
        "envelope": None if r.envelope is None else {
            "status": r.envelope.status, "interventions": r.envelope.interventions,
            "first_time_s": r.envelope.first_time_s, "by_stage": r.envelope.by_stage,
            "outcome": asdict(r.envelope.outcome) if r.envelope.outcome else None},
    }


# ------------------------------------------------------------------------------ report
def _f(x: float | None, fmt: str = ".1f") -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "∞" if (isinstance(x, float) and x == math.inf) else "—"
    return format(x, fmt)


def _paper_fig(r: CaseResult, key: str) -> str:
    exp = r.case.expectation
    if exp is None or key not in exp.paper_figures:
        return ""
    return f" (paper {exp.paper_figures[key]})"


def _row(r: CaseResult, rel: Path) -> str:
    c, o, v = r.case, r.outcome, r.verdict
    if o is None:
        exp = c.expectation.text if c.expectation else "—"
        return (f"| {c.scenario} | {c.ego} | {c.human}{' ' + c.variant if c.variant else ''} | run {r.status}: "
                f"{r.reason} | {exp} | ✘ |" + " |" * 11)
    lc = ", ".join(f"{t:.1f}" for t in o.lane_change_times_s) or "none"
    if o.out_time_s is not None:
        lc += _paper_fig(r, "out_time_s").replace("paper", "paper out")
    if o.back_time_s is not None:
        lc += _paper_fig(r, "back_time_s").replace("paper", "paper back")
    succ = _f(o.success_time_s) + (_paper_fig(r, "merge_time_s") if o.merge_time_s is not None else "")
    mark = v.mark if v else "—"
    exp = v.expected if v else "no statement in the paper"
    if v and not v.agrees:
        exp += " — **disagrees**: " + "; ".join(v.failed)
    picture = f"[png]({(r.run_dir / 'trajectory.png').relative_to(rel)})"
    human = c.human + (f" ({c.variant})" if c.variant else "")
    return (f"| {c.scenario} | {c.ego} | {human} | {describe(o)} | {exp} | {mark} | {'yes' if o.success else 'no'} | "
            f"{lc} | {succ} | {_f(o.final_gap_m)} | {_f(o.max_speed_mps)}{_paper_fig(r, 'max_speed_mps')} | "
            f"{_f(o.min_gap_m, '.2f')} | {_f(o.min_ttc_s, '.2f')} | {'**yes**' if o.collision else 'no'} | "
            f"{_f(o.replan_p95_ms)} | {o.fallback_count} | {r.envelope.text() if r.envelope else '—'} | {picture} |")


_HEADER = ("| scenario | AV | human | outcome (ours) | paper expects | ✔/✘ | success | lane changes [s] | "
           "success at [s] | final gap [m] | max speed [m/s] | min gap [m] | min TTC [s] | collision | "
           "replan p95 [ms] | fallbacks | safety envelope on | trajectory |\n|" + "---|" * 18)


def _beta_summary(rows: list[CaseResult], sw: BetaSwitch) -> str:
    seq = ", ".join(f"{r.case.beta:g}: {r.outcome.label if r.outcome else r.status}" for r in
                    sorted(rows, key=lambda r: r.case.beta))
    parts = [f"Outcome by beta — {seq}.\n"]
    if sw.first_not_behind is None:
        parts.append(f"**No beta tried leaves the position behind the human** (largest tried: {sw.last_behind:g}).")
    else:
        lo = f"beta = {sw.last_behind:g} (stays behind)" if sw.last_behind is not None else "the smallest beta tried"
        parts.append(f"**Behaviour switches between {lo} and beta = {sw.first_not_behind:g} (does not stay behind).**")
        if not sw.monotone:
            parts.append(" **Not monotone:** some larger beta stays behind again.")
        if sw.first_overtake is not None:
            parts.append(f" Smallest beta that overtakes (lane change, pass, back in her lane): {sw.first_overtake:g}.")
        else:
            parts.append(" No beta tried overtakes in the paper's sense (lane change, pass, back in her lane).")
    parts.append(" Paper: beta = 1 overtakes, beta < 0.3 stays behind.\n")
    return "".join(parts)


def render_report(results: tuple[CaseResult, ...], snapshots: dict[str, Path], gifs: dict[str, Path],
                  switch: BetaSwitch, out: Path, *, quick: bool, wall_s: float,
                  batch_wall_s: float, workers: int, kept: int = 0) -> str:
    """The text of ``report.md`` (markdown; links relative to ``out``)."""
    by_study: dict[str, list[CaseResult]] = {}
    for r in results:
        by_study.setdefault(r.case.study, []).append(r)
    checked = [r for r in results if r.verdict is not None and r.case.study != "diagnostic"]
    n_ok = sum(r.verdict.agrees for r in checked)
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=Path(__file__).resolve().parent, capture_output=True,
                                text=True, timeout=5).stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        commit = "unknown"
    load = os.getloadavg() if hasattr(os, "getloadavg") else (math.nan,) * 3
    L: list[str] = []
    L.append("# Reproducing Fisac et al. (ICRA 2019) in SUMO\n")
    L.append(f"Mode: **{'quick' if quick else 'full'}**; {len(results)} cases; wall time **{wall_s:.0f} s** "
             f"(runs {batch_wall_s:.0f} s with {workers} workers"
             + (f"; {kept} runs kept from an earlier run (--resume), so this is not the full wall time" if kept else "")
             + f"); commit `{commit}`; load average at the end "
             f"{load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f}.\n")
    L.append(f"Agreement with the paper: **{n_ok} of {len(checked)}** checked rows ✔; rows without a statement "
             "in the paper are marked —; the diagnostics table (modified planners) is not counted. Scenario files are the authors' starts, unmodified "
             "(`scenarios/*.yaml`); only drivers, beta and the influence flag are switched.\n")
    L.append("Outcome words (`hgtp_sumo/metrics/outcomes.py`): *merged ahead* = ends ahead of the human in "
             "her lane (the success predicate); *overtook and merged back* = left her lane, passed, ended "
             "ahead in her lane; *passed in the other lane but did not merge* = ends ahead in another lane; "
             "*stayed behind* = ends behind. Thresholds: merge attempt = moves "
             f"{MERGE_ATTEMPT_LATERAL_M:g} m toward her lane while not past her; closing in = gap shrinks by "
             f"≥ {CLOSE_IN_MIN_M:g} m before the first lane change; hard braking = peak deceleration ≥ "
             f"{HARD_BRAKE_MPS2:g} m/s²; accelerate-then-brake = +{ACCEL_MIN_MPS:g} m/s then −"
             f"{BRAKE_AFTER_PEAK_MPS:g} m/s. Final gap = bumper to bumper, + = ego ahead. "
             "Fallbacks = replans that missed their deadline or failed (a fallback can change a trajectory).\n")
    L.append("Every outcome is the *raw* planner's (safety envelope off), as in the paper. Each case also ran "
             "with the envelope on (the default of every scenario): the column *safety envelope on* gives the "
             "ego steps at which it replaced the command, from when, per stage, and the outcome it led to; "
             "*none* = it never intervened, so that run is identical to the raw one.\n")

    sections = [
        ("matrix", "optimizer", "Case studies vs the paper's simulated human (`optimizer`: her own tactical "
         "optimiser, knows the AV's plan)"),
        ("matrix", "follower", "Sensitivity: the `follower` human (does exactly what the AV predicts); "
         "checked against the same statements"),
        ("slow_human", None, "Constant 24 m/s human (`overtaking_slow_human`)"),
        ("influence", None, "Influence term on / off (hard merge); *off* = the paper preset, the same runs as above"),
        ("beta", None, "Beta sweep (`hierarchical_4d`, overtaking)"),
        ("adaptive", None, "The adaptive planner (`hierarchical_adaptive`; not in the paper): a belief "
         "over {4D, 3D} x beta {0.1, 0.3, 1, 3}, updated from her motion; see each run's `metrics.json` "
         "(`belief_final`, `belief_map_changes`) and the belief panel of its `trajectory.png`"),
        ("diagnostic", None, "Diagnostics: one planner setting changed (human column says which); checked "
         "against the paper's statement for the unmodified planner"),
    ]
    for study, human, title in sections:
        rows = [r for r in by_study.get(study, []) if human is None or r.case.human == human]
        if not rows:
            continue
        L.append(f"\n## {title}\n")
        if study == "beta":
            L.append(_beta_summary(rows, switch))
        L.append(_HEADER)
        for r in rows:
            L.append(_row(r, out))
        L.append("")
    dis = [r for r in results if r.case.study != "diagnostic"
           and ((r.verdict is not None and not r.verdict.agrees) or r.status != "ok")]
    L.append("\n## Where ours disagrees with the paper\n")
    if not dis:
        L.append("Nowhere: every checked row agrees.\n")
    for r in dis:
        why = "; ".join(r.verdict.failed) if r.verdict else f"run {r.status}: {r.reason}"
        L.append(f"- **{r.case.key}**: {why}.")
        note = NOTES.get(r.case.key) or NOTES.get("/".join(r.case.key.split("/")[:3]))
        if note:
            L.append(f"  Likely cause: {note}")
    L.append("\n## Figures\n")
    L.append("Every run folder has `trajectory.png` (road view coloured by time, the frame moving with the "
             "human, speed and lateral position over time); linked in the tables above.\n")
    if snapshots:
        L.append("Strategic value over the road around the human (AV red, human blue) at the start, at the "
                 "AV's lane changes and later:\n")
        for key, p in snapshots.items():
            L.append(f"- {key}: ![{key}]({p.relative_to(out)})")
    if gifs:
        L.append("\nAnimations:\n")
        for key, p in gifs.items():
            L.append(f"- {key}: ![{key}]({p.relative_to(out)})")
    L.append("")
    return "\n".join(L)
