"""Reproduce the authors' own 112 logged runs, one by one (``hgtp-sumo reproduce --authors-runs``).

For every run of :mod:`hgtp_sumo.reproduce.authors_data` (their settings, their start): one run of our
system through the batch runner (:func:`hgtp_sumo.runner.batch.run_batch`: one process per run, value
tables and numba warmed once, ``resume``), with the safety envelope off (raw planners, as theirs);
then both their log and ours are described by the same outcome descriptors
(:mod:`hgtp_sumo.metrics.descriptors`: both cars' lane sequences and change times, the final
order with an ``alongside`` band, her yield) and compared (:mod:`hgtp_sumo.reproduce.agreement`),
beside the trivial baseline of guessing each scenario's most common outcome of the authors' runs,
and each car's trajectories are compared (RMS position difference, first parting by more than
1 m). The report (:mod:`hgtp_sumo.reproduce.report`; ``report.md`` and, with ``report_path``,
a copy there) holds the tally, the baseline, the summaries per planner configuration, the
paper's statements re-derived on the runs (:func:`paper_rows`), every run and the cause of every
disagreement, from diagnostic re-runs; overlay plots of both trajectories go to ``overlays/``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

from ..metrics.outcomes import Outcome, classify, track_from_log
from .agreement import (
    CHANGE_TIME_TOL_S,
    Agreement,
    TrajectoryAgreement,
    agreement,
    outcome_key,
    trajectory_agreement,
    trivial_baseline,
)
from .authors_data import (
    NOT_EXPRESSIBLE,
    THEIRS,
    AuthorsRun,
    Mapping,
    episode_log,
    load_authors_runs,
    overrides_for,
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
    """One authors' run against ours: ``theirs`` / ``ours`` outcomes with their descriptors
    (``ours`` None when our run did not finish), their ``agreement`` (None: no run of ours),
    each car's trajectory agreement (``traj_ego``, ``traj_human``), the overlay plot (None when
    not drawn) and the run folder."""

    run: AuthorsRun
    run_name: str
    run_dir: Path
    status: str
    reason: str
    theirs: Outcome
    ours: Outcome | None
    agreement: Agreement | None
    traj_ego: TrajectoryAgreement
    traj_human: TrajectoryAgreement
    plot: Path | None
    fallbacks: int

    @property
    def agrees(self) -> bool:
        """Ours agrees with their log by the descriptors (:func:`~hgtp_sumo.reproduce.agreement.agreement`)."""
        return self.agreement is not None and self.agreement.agrees

    @property
    def class_agrees(self) -> bool:
        """The coarse summary: the same outcome class."""
        return self.ours is not None and self.ours.kind == self.theirs.kind

    @property
    def rms_ego_m(self) -> float:
        return self.traj_ego.rms_m

    @property
    def rms_human_m(self) -> float:
        return self.traj_human.rms_m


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
    #: Runs agreeing with their scenario's trivial guess (:func:`hgtp_sumo.reproduce.agreement.trivial_baseline`).
    baseline_hits: int = 0

    @property
    def agreement(self) -> tuple[int, int]:
        return sum(c.agrees for c in self.comparisons), len(self.comparisons)


def select_runs(ids: Iterable[str] | None = None, config: str | None = None) -> tuple[AuthorsRun, ...]:
    """The authors' runs named by ``ids`` (in the order given) and of configuration ``config``
    (:func:`hgtp_sumo.reproduce.selection.select`; neither: all 112). Raises
    :class:`~hgtp_sumo.reproduce.selection.SelectionError` for a name that matches no run."""
    from .selection import select

    return select(load_authors_runs(), None if ids is None else list(ids), config)


#: The diagnostic: the same runs executing the *last* initialisation's optimum (their
#: ``NestedMaximizer.maximize`` read literally) instead of the best one, for the schemes of
#: several plans.
DIAGNOSTIC_OVERRIDE = "ego.driver.tactical.solver.keep=last"


def diagnostic_runs(runs: tuple[AuthorsRun, ...]) -> tuple[AuthorsRun, ...]:
    """The runs whose ego starts from several plans (``lsr``, ``maintain_speed_lsr``): the ones
    where ``solver.keep`` matters."""
    return tuple(r for r in runs if r.ego_init in ("lsr", "maintain_speed_lsr"))


#: Per-disagreement diagnostics: each re-runs a run that disagrees with one thing changed
#: (name -> (mapping, extra overrides) of the run). ``start +-1 cm``: the ego starts 1 cm further
#: / nearer along the road (a knife-edge start flips); ``barrier at the bound``: their steering
#: barrier carried by the quadratic through its value at the bound instead of its curvature at 0
#: (the other end of what our quadratic penalty can express of it); ``solver further``: every
#: L-BFGS solve run on to a relative stop of :data:`FURTHER_FTOL` and :data:`FURTHER_ITER`
#: iterations (theirs runs to convergence in other units: does our stop decide the outcome?).
KNIFE_EDGE_M = 0.01
FURTHER_FTOL = 1e-12
FURTHER_ITER = 1000
VARIANTS: tuple[str, ...] = ("start +1 cm", "start -1 cm", "barrier at the bound", "solver further")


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
    if name == "solver further":
        return replace(mapping, ftol=FURTHER_FTOL, max_iter=FURTHER_ITER, inner_max_iter=FURTHER_ITER), ()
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
    none = TrajectoryAgreement(math.nan, None, 0.0)
    traj_e = traj_h = none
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
        traj_e = trajectory_agreement(run.time_s, run.ego.states(), log.time_s, log.states[:, e], run.dt_s)
        traj_h = trajectory_agreement(run.time_s, run.human_log.states(), log.time_s, log.states[:, h], run.dt_s)
        if plot_dir is not None:
            theirs_log = episode_log(run, **kw)
            plot = plot_overlay(theirs_log, log, plot_dir / (run.id.replace("/", "__") + ".png"),
                                title=f"{run.id}: authors dashed, ours solid")
    theirs = classify_authors(run, **kw)
    agr = agreement(theirs.descriptor, ours.descriptor) if ours is not None else None
    return RunComparison(run, row["run_name"], run_dir, status, reason, theirs, ours, agr, traj_e, traj_h, plot,
                         fallbacks)


def reproduce_authors(out_dir: Path | str, *, workers: int = 2, resume: bool = False, progress: bool = True,
                      ids: Iterable[str] | None = None, config: str | None = None, plots: bool = True,
                      diagnostics: bool = True, keep_last: bool = False, extra_overrides: tuple[str, ...] = (),
                      mapping: Mapping = THEIRS, report_path: Path | str | None = None,
                      command: str = "hgtp-sumo reproduce --authors-runs") -> AuthorsResult:
    """Run the authors' runs ``ids`` and those of configuration ``config`` (:func:`select_runs`;
    neither: all 112) into ``out_dir/runs/``, compare each with the authors' log and write
    ``out_dir/report.md`` (and the same text to ``report_path`` when given; ``command`` is named in
    it) and ``out_dir/authors_runs.json``.
    ``diagnostics``: then re-run every run that disagrees once per :data:`VARIANTS`
    (into ``out_dir/diagnostics/``), which decides its stated cause (:func:`cause`);
    ``keep_last``: also run :func:`diagnostic_runs` with :data:`DIAGNOSTIC_OVERRIDE` (48 runs).
    ``mapping``: how their code's settings are carried (:class:`~hgtp_sumo.reproduce.authors_data.Mapping`)."""
    from ..runner.batch import run_batch
    from ..runner.run_folder import write_json_atomic, write_text_atomic
    from . import report as rep

    t0 = time.perf_counter()
    start = rep.machine_start()
    runs = select_runs(ids, config)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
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
    base = baseline(comps)
    diag_by_id = {d.run.id: d for d in dcomps}
    causes = {c.run.id: (_cause_kind(c, variants.get(c.run.id), diag_by_id.get(c.run.id)) or "",
                         cause(c, diag_by_id.get(c.run.id), variants.get(c.run.id))) for c in comps if not c.agrees}
    wall = time.perf_counter() - t0
    meta = rep.run_meta(start, wall_s=wall, batch_wall_s=batch_wall, workers=workers, kept=kept, command=command)
    text = rep.render(rep.ReportInputs(
        comps=comps, baseline=base, meta=meta, paper_rows=paper_rows(comps), paper_table=paper_table(comps),
        causes=causes, variants=variants, diagnostics=dcomps, variant_names=VARIANTS, knife_edge_m=KNIFE_EDGE_M,
        not_expressible=NOT_EXPRESSIBLE, n_authors_runs=len(load_authors_runs())))
    report = out / "report.md"
    write_text_atomic(report, text)
    if report_path is not None:
        Path(report_path).parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(Path(report_path), text)
    write_json_atomic(out / "authors_runs.json", [dict(_json_row(c), cause=causes.get(c.run.id, ("", ""))[0] or None,
                                                       baseline_agrees=h) for c, h in zip(comps, base.hit)]
                      + [dict(_json_row(c), diagnostic=DIAGNOSTIC_OVERRIDE) for c in dcomps]
                      + [dict(_json_row(c), diagnostic=v) for vs in variants.values() for v, c in vs.items()])
    return AuthorsResult(out, report, comps, wall, batch_wall, kept, dcomps, variants, base.hits)


def baseline(comps: tuple[RunComparison, ...]):
    """The trivial baseline scored on ``comps`` (their authors' logs), its guesses made from all
    the authors' runs of each scenario (:func:`hgtp_sumo.reproduce.agreement.trivial_baseline`)."""
    every = load_authors_runs()
    by_id = {c.run.id: c.theirs for c in comps}
    ref = [(r.scenario, (by_id.get(r.id) or classify_authors(r)).descriptor) for r in every]
    return trivial_baseline(ref, [(c.run.scenario, c.theirs.descriptor) for c in comps])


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
    ours satisfy the statement, and how many of ours agree with their log."""

    scenario: str
    planner: str
    statement: str
    runs: tuple[RunComparison, ...]
    theirs_hold: int
    ours_hold: int
    agree: int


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


def _json_row(c: RunComparison) -> dict[str, Any]:
    from dataclasses import asdict

    return {"id": c.run.id, "config": c.run.config_name, "scenario": c.run.scenario, "human": c.run.human,
            "run_name": c.run_name, "status": c.status, "reason": c.reason, "agrees": c.agrees,
            "class_agrees": c.class_agrees, "differences": list(c.agreement.differences) if c.agreement else None,
            "theirs": asdict(c.theirs), "ours": asdict(c.ours) if c.ours else None,
            "traj_ego": asdict(c.traj_ego), "traj_human": asdict(c.traj_human), "notes": list(c.run.notes)}


def _cause_kind(c: RunComparison, variants: dict[str, RunComparison] | None = None,
                diagnostic: RunComparison | None = None) -> str | None:
    """The kind of cause of a disagreement (None when the run agrees): ``knife-edge start``,
    ``the steering barrier``, ``the solver's stop``, ``which initialisation``, ``sensitive
    start``, ``her response``, ``timing`` or ``the AV's decision`` (see :func:`cause`)."""
    if c.agrees:
        return None
    if c.ours is None:
        return "run failed"
    vs = variants or {}
    agrees = lambda v: vs.get(v) is not None and vs[v].agrees  # noqa: E731
    if agrees("start +1 cm") or agrees("start -1 cm"):
        return "knife-edge start"
    if agrees("barrier at the bound"):
        return "the steering barrier"
    if agrees("solver further"):
        return "the solver's stop"
    if diagnostic is not None and diagnostic.agrees:
        return "which initialisation"
    th, ou = c.theirs.descriptor, c.ours.descriptor
    if any(vs.get(v) is not None and vs[v].ours is not None and not agreement(ou, vs[v].ours.descriptor).agrees
           for v in ("start +1 cm", "start -1 cm")):
        return "sensitive start"
    if th.human_lanes != ou.human_lanes or th.human_yielded != ou.human_yielded:
        return "her response"
    if outcome_key(th) == outcome_key(ou):
        return "timing"
    return "the AV's decision"


def cause(c: RunComparison, diagnostic: RunComparison | None = None,
          variants: dict[str, RunComparison] | None = None) -> str:
    """The cause of a disagreement, derived from the diagnostic variants (:data:`VARIANTS`) and
    from what differs between the two runs, in plain words with the facts that show it:
    ``knife-edge start`` when the ego starting 1 cm further or nearer agrees with their log,
    ``the steering barrier`` when carrying their barrier by its value at the bound does (a setting
    we cannot express exactly), ``the solver's stop`` when solving further does, ``which
    initialisation`` when the ``keep: last`` diagnostic does; else ``sensitive start`` when 1 cm
    of start changes our own outcome (to another one than theirs: the start decides at this
    precision), ``her response`` when her lanes or her yield differ, ``timing`` when only change
    times do, else ``the AV's decision`` (the last three: a difference of model)."""
    r, th, ou = c.run, c.theirs, c.ours
    if ou is None:
        return f"our run did not finish ({c.status}: {c.reason})."
    facts = [f"centre gap at the end theirs {th.descriptor.final_rel_s_m:+.1f} m, ours {ou.descriptor.final_rel_s_m:+.1f} m"]
    if ou.collision:
        facts.append(f"ours collided (min gap {_f(ou.min_gap_m, '.2f')} m)")
    kind = _cause_kind(c, variants, diagnostic)
    if kind == "knife-edge start":
        which = [v for v in ("start +1 cm", "start -1 cm") if variants[v].agrees]
        text = f"**knife-edge start**: {' and '.join(which)} agrees with their log"
    elif kind == "the steering barrier":
        text = ("**the steering barrier**: their exponential barrier carried by its value at the bound instead of its "
                "curvature agrees with their log (a setting we cannot express exactly)")
    elif kind == "the solver's stop":
        text = (f"**the solver's stop**: every solve run on to a relative stop of {FURTHER_FTOL:g} and "
                f"{FURTHER_ITER} iterations agrees with their log")
    elif kind == "sensitive start":
        moved = [v for v in ("start +1 cm", "start -1 cm") if variants.get(v) is not None and variants[v].ours is not None
                 and not agreement(ou.descriptor, variants[v].ours.descriptor).agrees]
        text = (f"**sensitive start**: {' and '.join(moved)} {'changes' if len(moved) == 1 else 'change'} our own "
                "outcome, though not to theirs (at this start 1 cm decides)")
    elif kind == "which initialisation":
        text = ("**which initialisation**: executing the last instead of the best initialisation (`keep: last`) "
                "agrees with their log")
    elif kind == "her response":
        text = ("**her response**: her lanes or her yield differ"
                + (" (their FollowerCar executes the AV's prediction of her)"
                   if r.human == "follower" else " (her optimiser is theirs vs ours: same rewards, other solver)"))
    elif kind == "timing":
        text = (f"**timing**: the same lane sequences, final order and yield; a lane change more than "
                f"{CHANGE_TIME_TOL_S:g} s from theirs")
    else:
        text = "**the AV's decision**: her lanes and yield are the same; the AV's lanes or the final order differ"
    return text + "; " + "; ".join(facts) + "."
