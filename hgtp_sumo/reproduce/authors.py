"""Reproduce the authors' own 112 logged runs, one by one (``hgtp-sumo reproduce --authors-runs``).

For every run of :mod:`hgtp_sumo.reproduce.authors_data` (their settings, their start): one run of our
system through the batch runner (:func:`hgtp_sumo.runner.batch.run_batch`: one process per run, value
tables and numba warmed once, ``resume``), with the safety envelope off (raw planners, as theirs);
then both their log and ours are measured by the same metrics and the same outcome classifier
(:mod:`hgtp_sumo.metrics.outcomes`) and compared: outcome class (✔/✘), ego lane-change times,
final gap, and the RMS difference of each car's ``(s, d)`` over the common 0.1 s steps. The
report (``report.md``) has one row per run with an overlay plot of both trajectories, a summary
per planner configuration (agreement, median RMS) and the paper's outcome statements re-derived
on the authors' runs that bear on them (:func:`paper_rows`).
"""

from __future__ import annotations

import math
import os
import statistics
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

from ..metrics.outcomes import Outcome, classify, describe, track_from_log
from .authors_data import (
    NOT_EXPRESSIBLE,
    THEIRS,
    AuthorsRun,
    Mapping,
    episode_log,
    load_authors_runs,
    overrides_for,
    rms_position_difference,
    scenario_file,
)
from .paper import PAPER, check

#: Overrides added to every run: the raw planners are compared, so no safety envelope.
EXTRA_OVERRIDES: tuple[str, ...] = ("safety.enabled=false", "outputs.plot=false", "outputs.fcd=false")

#: The CI subset: one run per scenario, hierarchical 3D with their default initialisation
#: ``prev_opt`` (one game per replan, the cheapest), three against their simulated human and the
#: easy merge against their FollowerCar. The two overtakes are the runs that our default solver
#: stop (``solver.ftol`` 1e-8) turned into "stays behind" (``authors_data.Mapping.ftol``).
CI_SUBSET: tuple[str, ...] = (
    "follower_studies/3d_strat_val_prev_opt_no_hessian_easy_merging_vs_follower_car",
    "all_case_studies/3d_strat_val_prev_opt_no_hessian_hard_merging_vs_simple_optimizer_car",
    "all_case_studies/3d_strat_val_prev_opt_no_hessian_overtaking_vs_simple_optimizer_car",
    "all_case_studies/3d_strat_val_prev_opt_no_hessian_far_overtaking_vs_simple_optimizer_car",
)


@dataclass(frozen=True)
class RunComparison:
    """One authors' run against ours: ``theirs`` / ``ours`` outcomes (``ours`` None when our run
    did not finish), ``agrees`` (same outcome kind), RMS position differences [m] of the ego and
    the human, the overlay plot (None when not drawn) and the run folder."""

    run: AuthorsRun
    run_name: str
    run_dir: Path
    status: str
    reason: str
    theirs: Outcome
    ours: Outcome | None
    rms_ego_m: float
    rms_human_m: float
    plot: Path | None
    fallbacks: int
    #: Whether the human ever left her start lane (theirs, ours; None: our run did not finish).
    human_moved: tuple[bool, bool | None] = (False, None)

    @property
    def agrees(self) -> bool:
        return self.ours is not None and self.ours.kind == self.theirs.kind


@dataclass(frozen=True)
class AuthorsResult:
    out_dir: Path
    report: Path
    comparisons: tuple[RunComparison, ...]
    wall_s: float
    batch_wall_s: float
    kept: int
    diagnostics: tuple[RunComparison, ...] = ()
    #: Per disagreeing run id: variant name (:data:`VARIANTS`) -> its comparison.
    variants: dict[str, dict[str, RunComparison]] = field(default_factory=dict)

    @property
    def agreement(self) -> tuple[int, int]:
        return sum(c.agrees for c in self.comparisons), len(self.comparisons)


def select_runs(ids: Iterable[str] | None = None) -> tuple[AuthorsRun, ...]:
    """The authors' runs with these ``id`` s (None: all 112), in the order given."""
    runs = load_authors_runs()
    if ids is None:
        return runs
    by_id = {r.id: r for r in runs}
    missing = [i for i in ids if i not in by_id]
    if missing:
        raise KeyError(f"no such authors' run: {missing}")
    return tuple(by_id[i] for i in ids)


#: The diagnostic: the same runs executing the *last* initialisation's optimum (their
#: ``NestedMaximizer.maximize`` read literally) instead of the best one, for the schemes of
#: several plans.
DIAGNOSTIC_OVERRIDE = "ego.driver.tactical.solver.keep=last"


def diagnostic_runs(runs: tuple[AuthorsRun, ...]) -> tuple[AuthorsRun, ...]:
    """The runs whose ego starts from several plans (``lsr``, ``maintain_speed_lsr``): the ones
    where ``solver.keep`` matters."""
    return tuple(r for r in runs if r.ego_init in ("lsr", "maintain_speed_lsr"))


#: Per-disagreement diagnostics: each re-runs a run whose class disagrees with one thing changed
#: (name -> (mapping, extra overrides) of the run). ``start +-1 cm``: the ego starts 1 cm further
#: / nearer along the road (a knife-edge start flips); ``barrier at the bound``: their steering
#: barrier carried by the quadratic through its value at the bound instead of its curvature at 0
#: (the other end of what our quadratic penalty can express of it).
KNIFE_EDGE_M = 0.01
VARIANTS: tuple[str, ...] = ("start +1 cm", "start -1 cm", "barrier at the bound")


def variant_overrides(run: AuthorsRun, name: str, mapping: Mapping = THEIRS) -> tuple[Mapping, tuple[str, ...]]:
    """The mapping and extra overrides of diagnostic variant ``name`` (:data:`VARIANTS`) of ``run``."""
    from dataclasses import replace

    from ..config import load_scenario

    if name in ("start +1 cm", "start -1 cm"):
        s0 = load_scenario(scenario_file(run)).config.ego.start.s_m
        ds = KNIFE_EDGE_M if name.startswith("start +") else -KNIFE_EDGE_M
        return mapping, (f"ego.start.s_m={round(s0 + ds, 6)!r}",)
    if name == "barrier at the bound":
        return replace(mapping, steer_barrier="bound"), ()
    raise KeyError(f"no such diagnostic variant: {name!r}")


def _sweep(items: list[tuple[str, AuthorsRun, Mapping, tuple[str, ...]]], out_dir: Path, name: str = "reproduce-authors"):
    """The batch of ``items`` = (key, authors' run, mapping, extra overrides); ``names``: key -> run name."""
    from ..config import load_scenario
    from ..config.base import stable_hash
    from ..config.sweep import RunSpec, Sweep, SweepConfig

    specs: list[RunSpec] = []
    names: dict[str, str] = {}
    seen: set[str] = set()
    for key, r, mapping, ex in items:
        path = scenario_file(r)
        ov = overrides_for(r, EXTRA_OVERRIDES + ex, mapping)
        sc = load_scenario(path, ov)
        names[key] = sc.run_name
        if sc.run_name in seen:  # two of their runs with identical settings (a mislabelled folder)
            continue
        seen.add(sc.run_name)
        specs.append(RunSpec(len(specs), sc, path, ov, sc.config.simulation.seed))
    cfg = SweepConfig(name=name, scenarios=tuple(sorted({str(s.scenario_file) for s in specs})),
                      plots=False, timeout_s=900.0)
    sweep = Sweep(config=cfg, source=out_dir / name, runs=tuple(specs),
                  sweep_hash=stable_hash({"runs": [s.scenario.config_hash for s in specs]}))
    return sweep, names


def classify_authors(run: AuthorsRun, lengths_m=(4.5, 4.5), widths_m=(1.8, 1.8),
                     lane_centers_m=(0.0, 3.7), lane_widths_m=(3.7, 3.7)) -> Outcome:
    """The authors' logged run in the paper's words, by our metrics and classifier (the success
    criterion of our scenario file of the same start)."""
    from ..config import load_scenario
    from ..metrics.episode import compute

    log = episode_log(run, lengths_m=lengths_m, widths_m=widths_m, lane_centers_m=lane_centers_m,
                      lane_widths_m=lane_widths_m)
    success = load_scenario(scenario_file(run)).config.success
    return classify(compute(log, success), track_from_log(log))


def compare(run: AuthorsRun, run_dir: Path, row: dict[str, Any], plot_dir: Path | None) -> RunComparison:
    """Measure our run folder ``run_dir`` (batch ``row``) against the authors' ``run``."""
    from ..metrics.plots import plot_overlay
    from ..runner.run_folder import load_episode, load_metrics

    status, reason = row["status"], row.get("reason", "")
    ours = None
    rms_e = rms_h = math.nan
    plot = None
    fallbacks = 0
    kw: dict[str, Any] = {}
    if status == "ok" and (run_dir / "metrics.json").is_file():
        log = load_episode(run_dir / "episode.npz")
        ours = classify(load_metrics(run_dir / "metrics.json"), track_from_log(log))
        fallbacks = ours.fallback_count
        kw = dict(lengths_m=tuple(float(x) for x in log.lengths_m[:2]), widths_m=tuple(float(x) for x in log.widths_m[:2]),
                  lane_centers_m=log.lane_centers_m, lane_widths_m=log.lane_widths_m)
        e, h = log.index(log.ego_id), 1 - log.index(log.ego_id)
        rms_e = rms_position_difference(run.time_s, run.ego.states(), log.time_s, log.states[:, e], run.dt_s)
        rms_h = rms_position_difference(run.time_s, run.human_log.states(), log.time_s, log.states[:, h], run.dt_s)
        if plot_dir is not None:
            theirs_log = episode_log(run, **kw)
            plot = plot_overlay(theirs_log, log, plot_dir / (run.id.replace("/", "__") + ".png"),
                                title=f"{run.id}: authors dashed, ours solid")
    theirs = classify_authors(run, **kw)
    moved_ours = _human_moved(log.states[:, h, 1], log.lane_centers_m) if ours is not None else None
    moved_theirs = _human_moved(run.human_log.d_m, kw.get("lane_centers_m", (0.0, 3.7)))
    return RunComparison(run, row["run_name"], run_dir, status, reason, theirs, ours, rms_e, rms_h, plot, fallbacks,
                         (moved_theirs, moved_ours))


def _human_moved(d_m, lane_centers_m) -> bool:
    """Whether a lateral trace ``d_m`` (T,) ever gets nearer another lane centre than its first one."""
    import numpy as np

    c = np.asarray(lane_centers_m, dtype=float)
    d = np.asarray(d_m, dtype=float)
    d = d[np.isfinite(d)]
    lanes = np.argmin(np.abs(d[:, None] - c[None, :]), axis=1)
    return bool(np.any(lanes != lanes[0]))


def reproduce_authors(out_dir: Path | str, *, workers: int = 2, resume: bool = False, progress: bool = True,
                      ids: Iterable[str] | None = None, plots: bool = True, diagnostics: bool = True,
                      keep_last: bool = False, extra_overrides: tuple[str, ...] = (),
                      mapping: Mapping = THEIRS) -> AuthorsResult:
    """Run the authors' runs ``ids`` (None: all 112) into ``out_dir/runs/``, compare each with the
    authors' log and write ``out_dir/report.md`` and ``out_dir/authors_runs.json``.
    ``diagnostics``: then re-run every run whose class disagrees once per :data:`VARIANTS`
    (into ``out_dir/diagnostics/``), which decides its stated cause (:func:`cause`);
    ``keep_last``: also run :func:`diagnostic_runs` with :data:`DIAGNOSTIC_OVERRIDE` (48 runs).
    ``mapping``: how their code's settings are carried (:class:`~hgtp_sumo.reproduce.authors_data.Mapping`)."""
    from ..runner.batch import run_batch
    from ..runner.run_folder import write_json_atomic, write_text_atomic

    t0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    runs = select_runs(ids)
    extra = tuple(extra_overrides)
    diag = diagnostic_runs(runs) if keep_last else ()
    items = [(r.id, r, mapping, extra) for r in runs]
    items += [(f"diag:{r.id}", r, mapping, extra + (DIAGNOSTIC_OVERRIDE,)) for r in diag]
    sweep, names = _sweep(items, out)
    if progress:
        print(f"reproduce --authors-runs: {len(runs)} authors' runs, {len(sweep.runs)} runs, {workers} workers -> {out}",
              flush=True)
    _warm(sweep, out, resume)
    batch = run_batch(sweep, out, workers=workers, progress=progress, resume=resume, warm=False)
    rows = {r["run_name"]: r for r in batch.rows}
    plot_dir = out / "overlays" if plots else None
    comps = tuple(compare(r, out / "runs" / names[r.id], rows[names[r.id]], plot_dir) for r in runs)
    dcomps = tuple(compare(r, out / "runs" / names[f"diag:{r.id}"], rows[names[f"diag:{r.id}"]], None) for r in diag)
    variants: dict[str, dict[str, RunComparison]] = {}
    batch_wall = batch.wall_s
    kept = batch.skipped
    dis = [c.run for c in comps if not c.agrees and c.ours is not None]
    if diagnostics and dis:
        vitems = []
        for r in dis:
            for v in VARIANTS:
                m, ex = variant_overrides(r, v, mapping)
                vitems.append((f"{v}:{r.id}", r, m, extra + ex))
        vdir = out / "diagnostics"
        vsweep, vnames = _sweep(vitems, vdir, "reproduce-authors-diagnostics")
        if progress:
            print(f"diagnostics: {len(dis)} disagreements x {len(VARIANTS)} variants -> {vdir}", flush=True)
        vbatch = run_batch(vsweep, vdir, workers=workers, progress=progress, resume=resume, warm=False)
        vrows = {r["run_name"]: r for r in vbatch.rows}
        batch_wall += vbatch.wall_s
        kept += vbatch.skipped
        for r in dis:
            variants[r.id] = {v: compare(r, vdir / "runs" / vnames[f"{v}:{r.id}"], vrows[vnames[f"{v}:{r.id}"]], None)
                              for v in VARIANTS}
    wall = time.perf_counter() - t0
    report = out / "report.md"
    write_text_atomic(report, render_report(comps, out, wall_s=wall, batch_wall_s=batch_wall, workers=workers,
                                            kept=kept, diagnostics=dcomps, variants=variants))
    write_json_atomic(out / "authors_runs.json", [dict(_json_row(c), cause=_cause_kind(c, variants.get(c.run.id)))
                                                  for c in comps]
                      + [dict(_json_row(c), diagnostic=DIAGNOSTIC_OVERRIDE) for c in dcomps]
                      + [dict(_json_row(c), diagnostic=v) for vs in variants.values() for v, c in vs.items()])
    return AuthorsResult(out, report, comps, wall, batch_wall, kept, dcomps, variants)


def _warm(sweep, out: Path, resume: bool) -> None:
    """Warm numba's cache and build the value tables once per (ego type, horizon, human type,
    strategic settings) before fan-out -- the batch runner's own warm-up runs one episode per
    distinct driver config (~45 here), and tables and compiled kernels depend on these only."""
    import json as _json

    from ..config.sweep import Sweep
    from ..runner.batch import _finished, warm_up

    reps: dict[str, Any] = {}
    for spec in sweep.runs:
        if resume and _finished(out / "runs" / spec.run_name) is not None:
            continue
        c = spec.scenario.config
        e = c.ego.driver
        key = _json.dumps([e.type, e.tactical.horizon_steps if e.tactical else None,
                           e.strategic.model_dump(mode="json") if getattr(e, "strategic", None) else None,
                           [h.driver.type for h in c.humans]], sort_keys=True)
        reps.setdefault(key, spec)
    if reps:
        warm_up(Sweep(sweep.config, sweep.source, tuple(reps.values()), sweep.sweep_hash), out)


# ------------------------------------------------------------------------------ paper rows
@dataclass(frozen=True)
class PaperRow:
    """One of the paper's outcome statements and the authors' runs that bear on it (same scenario
    and planner type, any initialisation, both human models): how many of their logs and of
    ours satisfy the statement, and how often ours has their outcome class."""

    scenario: str
    planner: str
    statement: str
    runs: tuple[RunComparison, ...]
    theirs_hold: int
    ours_hold: int
    same_class: int


def paper_rows(comps: tuple[RunComparison, ...]) -> tuple[PaperRow, ...]:
    """Every statement of :data:`hgtp_sumo.reproduce.paper.PAPER` without a variant, re-derived."""
    out = []
    for (scen, ego, variant), exp in PAPER.items():
        if variant:
            continue
        sup = tuple(c for c in comps if c.run.scenario == scen and c.run.planner == ego)
        th = sum(check(c.theirs, exp).agrees for c in sup)
        ou = sum(check(c.ours, exp).agrees for c in sup if c.ours is not None)
        out.append(PaperRow(scen, ego, exp.text, sup, th, ou, sum(c.agrees for c in sup)))
    return tuple(out)


@dataclass(frozen=True)
class PaperTableRow:
    """One row of ``hgtp-sumo reproduce``'s outcome matrix (scenario x planner x human) on the
    authors' own settings for it: their run of that row with their default initialisation
    ``prev_opt`` (``run.py``'s default, the scheme of their main case studies) and the planner
    type's horizon; ``comparison`` None (with ``why``) when no logged run has those settings.
    ``theirs_agrees`` / ``ours_agrees``: whether their log / our run satisfies the paper's
    statement for the row (None: no statement or no run)."""

    scenario: str
    planner: str
    human: str
    statement: str
    comparison: RunComparison | None
    why: str
    theirs_agrees: bool | None
    ours_agrees: bool | None


def paper_table(comps: tuple[RunComparison, ...]) -> tuple[PaperTableRow, ...]:
    """The 32 rows of the ``reproduce`` matrix (:data:`hgtp_sumo.reproduce.paper_cases.MATRIX_SCENARIOS` x
    ``PLANNERS`` x ``HUMANS``), each on the authors' run with their settings for it (:class:`PaperTableRow`)."""
    from .paper_cases import HUMANS, MATRIX_SCENARIOS, PLANNERS

    out = []
    for scen in MATRIX_SCENARIOS:
        for planner in PLANNERS:
            for human in HUMANS:
                exp = PAPER.get((scen, planner, ""))
                m = 20 if planner == "tactical_long" else 5
                cands = [c for c in comps if (c.run.scenario, c.run.planner, c.run.human, c.run.ego_init,
                                              c.run.horizon_steps) == (scen, planner, human, "prev_opt", m)]
                cands.sort(key=lambda c: len(c.run.notes))  # a folder named as its config first
                c = cands[0] if cands else None
                why = ""
                if c is None:
                    odd = [x for x in comps if (x.run.scenario, x.run.human, x.run.ego_init) == (scen, human, "prev_opt")
                           and x.run.notes and planner in x.run.notes[0]]
                    why = (f"their folder for it ran {odd[0].run.config_name} (`{odd[0].run.id.split('/')[-1]}`)" if odd
                           else "no logged run with these settings")
                th = check(c.theirs, exp).agrees if (c is not None and exp is not None) else None
                ou = check(c.ours, exp).agrees if (c is not None and exp is not None and c.ours is not None) else None
                out.append(PaperTableRow(scen, planner, human, exp.text if exp else "—", c, why, th, ou))
    return tuple(out)


# ------------------------------------------------------------------------------ report
def _f(x: float | None, fmt: str = ".1f") -> str:
    if x is None or not math.isfinite(x):
        return "—"
    return format(x, fmt)


def _lc(o: Outcome | None) -> str:
    if o is None:
        return "—"
    return ", ".join(f"{t:.1f}" for t in o.lane_change_times_s) or "none"


def _median(xs: list[float]) -> float:
    xs = [x for x in xs if math.isfinite(x)]
    return statistics.median(xs) if xs else math.nan


def _json_row(c: RunComparison) -> dict[str, Any]:
    from dataclasses import asdict

    return {"id": c.run.id, "config": c.run.config_name, "scenario": c.run.scenario, "human": c.run.human,
            "run_name": c.run_name, "status": c.status, "reason": c.reason, "agrees": c.agrees,
            "theirs": asdict(c.theirs), "ours": asdict(c.ours) if c.ours else None,
            "rms_ego_m": c.rms_ego_m, "rms_human_m": c.rms_human_m, "notes": list(c.run.notes)}


def render_report(comps: tuple[RunComparison, ...], out: Path, *, wall_s: float, batch_wall_s: float,
                  workers: int, kept: int = 0, diagnostics: tuple[RunComparison, ...] = (),
                  variants: dict[str, dict[str, RunComparison]] | None = None) -> str:
    """The text of ``report.md`` (markdown, links relative to ``out``)."""
    n_ok = sum(c.agrees for c in comps)
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=Path(__file__).resolve().parent,
                                capture_output=True, text=True, timeout=5).stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        commit = "unknown"
    load = os.getloadavg() if hasattr(os, "getloadavg") else (math.nan,) * 3
    L: list[str] = ["# The authors' own runs, reproduced one by one\n"]
    L.append(f"{len(comps)} of the authors' logged runs (`shermanluo/personalDriving`, "
             "`assets/data/interaction_data/{all_case_studies,follower_studies}`), each run in SUMO from the same "
             "start with the same settings (`hgtp_sumo/reproduce/authors_data.py`), safety envelope off. Wall time "
             f"**{wall_s:.0f} s** (runs {batch_wall_s:.0f} s with {workers} workers"
             + (f"; {kept} runs kept from an earlier run (--resume)" if kept else "")
             + f"); commit `{commit}`; load average at the end {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f}.\n")
    L.append(f"**Outcome class agrees in {n_ok} of {len(comps)} runs ({100.0 * n_ok / max(len(comps), 1):.0f} %).** "
             "Both logs are classified by the same metrics and classifier (`hgtp_sumo/metrics/outcomes.py`; car "
             "sizes and lanes of our scenario). RMS = root mean square over the common 0.1 s steps of the distance "
             "between their and our position `(s, d)` of the same car.\n")

    # per configuration
    L.append("\n## Per planner configuration\n")
    L.append("| configuration | runs | outcome agrees | theirs: classes | ours: classes | median RMS ego [m] | "
             "median RMS human [m] |\n|---|---|---|---|---|---|---|")
    configs: dict[str, list[RunComparison]] = {}
    for c in comps:
        configs.setdefault(c.run.config_name, []).append(c)
    for name, cs in configs.items():
        def classes(get) -> str:
            cnt: dict[str, int] = {}
            for c in cs:
                o = get(c)
                k = o.kind if o is not None else "not run"
                cnt[k] = cnt.get(k, 0) + 1
            return ", ".join(f"{k} {v}" for k, v in sorted(cnt.items()))
        L.append(f"| {name} | {len(cs)} | {sum(c.agrees for c in cs)} | {classes(lambda c: c.theirs)} | "
                 f"{classes(lambda c: c.ours)} | {_f(_median([c.rms_ego_m for c in cs]))} | "
                 f"{_f(_median([c.rms_human_m for c in cs]))} |")

    # paper rows
    L.append("\n## The paper's statements, on the authors' runs that bear on them\n")
    L.append("Runs = the authors' runs of that scenario and planner type (every initialisation, both human models; "
             "the paper's own main case studies were run against `FollowerCar`). *Theirs hold* / *ours hold*: how "
             "many of their logs / of our runs satisfy the paper's statement (`reproduce/paper.py` `PAPER`); "
             "*same class*: how many of ours have their outcome class.\n")
    L.append("| scenario | planner | paper says | runs | theirs hold | ours hold | same class |\n|---|---|---|---|---|---|---|")
    none = []
    for p in paper_rows(comps):
        n = len(p.runs)
        if not n:
            none.append(f"{p.scenario} / {p.planner}")
            continue
        L.append(f"| {p.scenario} | {p.planner} | {p.statement} | {n} | {p.theirs_hold}/{n} | {p.ours_hold}/{n} | "
                 f"{p.same_class}/{n} |")
    L.append("\nNo authors' run bears on the influence-term rows (`USE_SECOND_ORDER` is off in all 112)"
             + (f" or on {', '.join(none)}" if none else "") + ".\n")

    # the reproduce matrix on the authors' settings
    tab = paper_table(comps)
    have = [t for t in tab if t.ours_agrees is not None]
    L.append("\n## The paper's outcome table, each row on the authors' own settings\n")
    L.append("The 32 rows of `hgtp-sumo reproduce`'s matrix (scenario x planner x human; there on our presets), "
             "each here on the authors' logged run of that row with their settings: their default initialisation "
             "`prev_opt` (`run.py`'s default and the scheme of their main case studies, which are not among the "
             "logged runs), the planner type's horizon, their bounds, barrier and solver (this report's runs). "
             f"**Ours satisfy the paper's statement in {sum(t.ours_agrees for t in have)} of {len(have)} rows with "
             f"an authors' run; their own logs in {sum(t.theirs_agrees for t in have)} of {len(have)}**"
             + (f"; {len(tab) - len(have)} rows have no run with their settings" if len(have) < len(tab) else "")
             + ".\n")
    L.append("| scenario | planner | human | paper says | authors' run | theirs | ✔/✘ | ours | ✔/✘ |\n|---|---|---|---|---|---|---|---|---|")
    mark = lambda b: "—" if b is None else ("✔" if b else "✘")  # noqa: E731
    for t in tab:
        c = t.comparison
        if c is None:
            L.append(f"| {t.scenario} | {t.planner} | {t.human} | {t.statement} | none: {t.why} | — | — | — | — |")
            continue
        L.append(f"| {t.scenario} | {t.planner} | {t.human} | {t.statement} | `{c.run.id.split('/')[-1]}` | "
                 f"{c.theirs.label} | {mark(t.theirs_agrees)} | {c.ours.label if c.ours else c.status} | "
                 f"{mark(t.ours_agrees)} |")

    # every run
    L.append("\n## Every run\n")
    L.append("| authors' run | configuration | human | theirs | ours | ✔/✘ | lane changes theirs / ours [s] | "
             "final gap theirs / ours [m] | RMS ego / human [m] | fallbacks | overlay |\n|" + "---|" * 11)
    for c in comps:
        ours = describe(c.ours) if c.ours is not None else f"run {c.status}: {c.reason}"
        link = f"[png]({c.plot.relative_to(out)})" if c.plot is not None else "—"
        note = f" ({'; '.join(c.run.notes)})" if c.run.notes else ""
        L.append(f"| `{c.run.id.split('/')[-1]}`{note} | {c.run.config_name} | {c.run.human} | {describe(c.theirs)} | "
                 f"{ours} | {'✔' if c.agrees else '✘'} | {_lc(c.theirs)} / {_lc(c.ours)} | "
                 f"{_f(c.theirs.final_gap_m)} / {_f(c.ours.final_gap_m if c.ours else None)} | "
                 f"{_f(c.rms_ego_m)} / {_f(c.rms_human_m)} | {c.fallbacks} | {link} |")

    if diagnostics:
        by_id = {c.run.id: c for c in comps}
        n_d = sum(c.agrees for c in diagnostics)
        n_m = sum(by_id[c.run.id].agrees for c in diagnostics)
        L.append("\n## Diagnostic: execute the last initialisation (`solver.keep: last`)\n")
        L.append("Read literally, their `NestedMaximizer.maximize` executes the optimum of the *last* initialisation "
                 "it tried (it returns its loop variable `opt_r`, not `best_opt_r`); the runs above execute the best "
                 "one (`keep: best`), which their logs bear out. The runs with several initialisations, both ways: "
                 f"outcome class agrees in **{n_m} of {len(diagnostics)}** with `keep: best` and "
                 f"**{n_d} of {len(diagnostics)}** with `keep: last`; median RMS ego "
                 f"{_f(_median([by_id[c.run.id].rms_ego_m for c in diagnostics]))} m vs "
                 f"{_f(_median([c.rms_ego_m for c in diagnostics]))} m.\n")
        L.append("| authors' run | configuration | human | theirs | ours, keep best | ours, keep last | RMS ego best / last [m] |"
                 "\n|---|---|---|---|---|---|---|")
        for c in diagnostics:
            m = by_id[c.run.id]
            L.append(f"| `{c.run.id.split('/')[-1]}` | {c.run.config_name} | {c.run.human} | {c.theirs.label} | "
                     f"{m.ours.label if m.ours else m.status} {'✔' if m.agrees else '✘'} | "
                     f"{c.ours.label if c.ours else c.status} {'✔' if c.agrees else '✘'} | "
                     f"{_f(m.rms_ego_m)} / {_f(c.rms_ego_m)} |")

    dis = [c for c in comps if not c.agrees]
    variants = variants or {}
    L.append("\n## Disagreements and their causes\n")
    if not dis:
        L.append("None.\n")
    else:
        L.append("Each disagreeing run was re-run once per diagnostic variant, one thing changed at a time: "
                 + "; ".join(f"*{v}*" for v in VARIANTS) + f" (the ego's start moved by {100 * KNIFE_EDGE_M:.0f} cm "
                 "along the road; their steering barrier carried by the quadratic through its value at the bound "
                 "instead of its curvature at 0). The cause is derived from them in this order: a start variant "
                 "gives their class -> **knife-edge start**; the barrier variant does -> **the steering barrier** (a "
                 "setting we cannot express exactly); else the human changed lane in one run and not the other -> "
                 "**her response**, or not -> **the AV's decision** (both: a difference of model -- simulator, "
                 "solver, value tables).\n")
    diag_by_id = {d.run.id: d for d in diagnostics}
    counts: dict[str, int] = {}
    lines = []
    for c in dis:
        ours = c.ours.label if c.ours is not None else f"run {c.status}"
        vs = variants.get(c.run.id)
        why = cause(c, diag_by_id.get(c.run.id), vs)
        key = _cause_kind(c, vs, diag_by_id.get(c.run.id)) or "run failed"
        counts[key] = counts.get(key, 0) + 1
        tried = ""
        if vs:
            tried = " Variants: " + "; ".join(
                f"{v}: {x.ours.kind if x.ours is not None else 'run ' + x.status}{' ✔' if x.agrees else ''}"
                for v, x in vs.items()) + "."
        lines.append(f"- `{c.run.id}` ({c.run.config_name}): theirs *{c.theirs.label}*, ours *{ours}*. {why}{tried}")
    if dis:
        L.append("By cause: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())) + ".\n")
    L.extend(lines)
    L.append("\n## Settings of theirs we cannot express\n")
    for s in NOT_EXPRESSIBLE:
        L.append(f"- {s}")
    L.append("")
    return "\n".join(L)


def _cause_kind(c: RunComparison, variants: dict[str, RunComparison] | None = None,
                diagnostic: RunComparison | None = None) -> str | None:
    """The kind of cause of a disagreement (None when the run agrees): ``knife-edge start``,
    ``the steering barrier``, ``which initialisation``, ``her response`` or ``the AV's decision``
    (see :func:`cause`)."""
    if c.agrees:
        return None
    if c.ours is None:
        return "run failed"
    vs = variants or {}
    if any(vs.get(v) is not None and vs[v].agrees for v in ("start +1 cm", "start -1 cm")):
        return "knife-edge start"
    if vs.get("barrier at the bound") is not None and vs["barrier at the bound"].agrees:
        return "the steering barrier"
    if diagnostic is not None and diagnostic.ours is not None and diagnostic.ours.kind == c.theirs.kind:
        return "which initialisation"
    moved_t, moved_o = c.human_moved
    if moved_o is not None and moved_t != moved_o:
        return "her response"
    return "the AV's decision"


def cause(c: RunComparison, diagnostic: RunComparison | None = None,
          variants: dict[str, RunComparison] | None = None) -> str:
    """The cause of a disagreement, derived from the diagnostic variants (:data:`VARIANTS`) and
    from what differs between the two runs, in plain words with the facts that show it:
    ``knife-edge start`` when the ego starting 1 cm further or nearer gives their class, ``the
    steering barrier`` when carrying their barrier by its value at the bound does (a setting we
    cannot express exactly), ``which initialisation`` when the ``keep: last`` diagnostic does,
    ``her response`` when the human changed lane in one run and not in the other, else ``the AV's
    decision`` (the last two: a difference of model)."""
    r, th, ou = c.run, c.theirs, c.ours
    if ou is None:
        return f"our run did not finish ({c.status}: {c.reason})."
    facts = []
    side = lambda o: "ahead" if o.final_rel_s_m > 0 else "behind"  # noqa: E731
    facts.append(f"theirs ends {side(th)} ({_f(th.final_gap_m)} m), ours {side(ou)} ({_f(ou.final_gap_m)} m)")
    if ou.collision:
        facts.append(f"ours collided (min gap {_f(ou.min_gap_m, '.2f')} m)")
    kind = _cause_kind(c, variants, diagnostic)
    moved_t, moved_o = c.human_moved
    if kind == "knife-edge start":
        which = [v for v in ("start +1 cm", "start -1 cm") if variants[v].agrees]
        text = f"**knife-edge start**: {' and '.join(which)} gives their class"
    elif kind == "the steering barrier":
        text = ("**the steering barrier**: their exponential barrier carried by its value at the bound instead of its "
                "curvature gives their class (a setting we cannot express exactly)")
    elif kind == "which initialisation":
        text = ("**which initialisation**: executing the last instead of the best initialisation (`keep: last`) "
                "gives their class")
    elif kind == "her response":
        text = ("**her response**: the human " + ("changed lane in theirs, not in ours" if moved_t else
                                                   "changed lane in ours, not in theirs")
                + (" (their FollowerCar executes the AV's prediction of her)"
                   if r.human == "follower" else " (her optimiser is theirs vs ours: same rewards, other solver)"))
    else:
        text = "**the AV's decision**: same human behaviour class, the AV chose otherwise"
    return text + "; " + "; ".join(facts) + "."
