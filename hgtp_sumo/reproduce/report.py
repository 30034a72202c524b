"""The report of ``hgtp-sumo reproduce --authors-runs``: markdown from measured comparisons.

:func:`render` writes the report from a :class:`ReportInputs` (the per-run comparisons of the
reproduction, the trivial baseline, the paper's statements on the runs, the causes of the
disagreements and the :class:`RunMeta` of the run: date, commit, machine). Its first lines hold
the tally as ``Agreement with the authors' runs: **X of Y** (trivial baseline **B of Y**)``
(:data:`TALLY_PREFIX`); every section is written even when it is empty, so that reports of any
subset of the runs have the same structure (:func:`structure`). :func:`run_meta` reads the
commit and the machine's state. Rendering only; what is compared lives in
:mod:`hgtp_sumo.reproduce.agreement` and :mod:`hgtp_sumo.metrics.descriptors`.
"""

from __future__ import annotations

import datetime as _dt
import math
import os
import re
import statistics
import subprocess
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Sequence

from ..metrics.descriptors import LANE_HOLD_S, YIELD_LATERAL_M
from .agreement import CHANGE_TIME_TOL_S, PART_M, Baseline, agreement

TALLY_PREFIX = "Agreement with the authors' runs: "
TITLE = "# The authors' own runs, reproduced one by one"
_HERE = Path(__file__).resolve().parent


@dataclass(frozen=True)
class RunMeta:
    """When, on what and how a report was made: ``date_utc`` (ISO 8601), ``commit`` (short hash
    of HEAD, ``unknown`` outside git), ``dirty`` (uncommitted changes under ``hgtp_sumo/`` (the
    extract of the authors' runs included), ``scenarios/`` or ``sumo_nets/`` -- the report then did
    not run on ``commit`` alone),
    ``cores`` (``os.cpu_count()``), ``load_start`` / ``load_end`` (1/5/15-min load averages),
    wall and batch times [s], ``workers``, ``kept`` (runs kept from an earlier batch by
    ``--resume``) and the ``command`` that made it."""

    date_utc: str
    commit: str
    dirty: bool
    cores: int
    load_start: tuple[float, float, float]
    load_end: tuple[float, float, float]
    wall_s: float
    batch_wall_s: float
    workers: int
    kept: int
    command: str


def _load() -> tuple[float, float, float]:
    return tuple(os.getloadavg()) if hasattr(os, "getloadavg") else (math.nan,) * 3  # type: ignore[return-value]


def _git(*args: str) -> str | None:
    try:
        p = subprocess.run(["git", *args], cwd=_HERE, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return p.stdout if p.returncode == 0 else None


def machine_start() -> dict[str, Any]:
    """What :func:`run_meta` needs from the start of a run: the date and the load."""
    return {"date_utc": _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat(), "load_start": _load()}


def run_meta(start: dict[str, Any], *, wall_s: float, batch_wall_s: float, workers: int, kept: int,
             command: str) -> RunMeta:
    """The :class:`RunMeta` of a run that began with ``start`` (:func:`machine_start`)."""
    head = (_git("rev-parse", "--short", "HEAD") or "").strip() or "unknown"
    status = _git("status", "--porcelain", "--", ":/hgtp_sumo", ":/scenarios", ":/sumo_nets")
    return RunMeta(start["date_utc"], head, bool(status and status.strip()), int(os.cpu_count() or 0),
                   tuple(start["load_start"]), _load(), wall_s, batch_wall_s, workers, kept, command)


@dataclass(frozen=True)
class ReportInputs:
    """Everything :func:`render` prints. ``comps``: the per-run comparisons of
    :mod:`hgtp_sumo.reproduce.authors` (``run``, ``theirs`` / ``ours`` outcomes with their
    descriptors, ``agreement``, ``agrees``, ``class_agrees``, ``traj_ego`` / ``traj_human``,
    ``status``, ``reason``, ``fallbacks``); ``baseline``: the trivial baseline evaluated on those
    runs; ``paper_rows`` / ``paper_table``: the paper's statements on them; ``causes``: run id ->
    (cause kind, sentence) of every disagreement; ``variants``: run id -> variant name -> its
    comparison; ``diagnostics``: the ``keep: last`` re-runs (empty when not run)."""

    comps: tuple[Any, ...]
    baseline: Baseline
    meta: RunMeta
    paper_rows: tuple[Any, ...] = ()
    paper_table: tuple[Any, ...] = ()
    causes: dict[str, tuple[str, str]] = field(default_factory=dict)
    variants: dict[str, dict[str, Any]] = field(default_factory=dict)
    diagnostics: tuple[Any, ...] = ()
    variant_names: tuple[str, ...] = ()
    knife_edge_m: float = 0.01
    not_expressible: tuple[str, ...] = ()
    n_authors_runs: int = 112


def tally_line(agree: int, baseline: int, total: int) -> str:
    """``Agreement with the authors' runs: **X of Y** (trivial baseline **B of Y**)``."""
    return f"{TALLY_PREFIX}**{agree} of {total}** (trivial baseline **{baseline} of {total}**)"


def parse_tally(text: str) -> tuple[int, int, int] | None:
    """(agree, baseline, total) from a report's tally line (None when there is none)."""
    m = re.search(re.escape(TALLY_PREFIX) + r"\*\*(\d+) of (\d+)\*\* \(trivial baseline \*\*(\d+) of (\d+)\*\*\)", text)
    if m is None or m.group(2) != m.group(4):
        return None
    return int(m.group(1)), int(m.group(3)), int(m.group(2))


def structure(text: str) -> list[str]:
    """The skeleton of a report: its ``#`` / ``##`` headings and the header rows of its tables, in
    order (what every report has whatever runs it holds)."""
    out, lines = [], text.splitlines()
    for k, line in enumerate(lines):
        if line.startswith(("# ", "## ")):  # not the per-configuration "###" of the disagreements
            out.append(line)
        elif line.startswith("|") and k + 1 < len(lines) and lines[k + 1].startswith("|---"):
            out.append(line)
    return out


# ------------------------------------------------------------------------------ helpers
def _f(x: float | None, fmt: str = ".1f") -> str:
    if x is None or not math.isfinite(x):
        return "—"
    return format(x, fmt)


def _pct(a: int, n: int) -> str:
    return f"{100.0 * a / n:.0f} %" if n else "—"


def _rms_dist(xs: Sequence[float]) -> str:
    """``median / max`` [m] of the finite values."""
    v = [x for x in xs if math.isfinite(x)]
    return f"{statistics.median(v):.1f} / {max(v):.1f}" if v else "—"


def _part_dist(xs: Sequence[float | None]) -> str:
    """``median / max`` [s] of parting times (None = never parted, counted as later than any)."""
    if not xs:
        return "—"
    v = sorted(math.inf if x is None else x for x in xs)
    show = lambda x: "never" if x == math.inf else f"{x:.1f}"  # noqa: E731
    return f"{show(statistics.median_low(v))} / {show(v[-1])}"


def _part(x: float | None) -> str:
    return "never" if x is None else f"{x:.1f}"


def _desc(o) -> str:
    return o.descriptor.text() if o is not None else "—"


def _by_config(comps) -> dict[str, list[Any]]:
    out: dict[str, list[Any]] = {}
    for c in comps:
        out.setdefault(c.run.config_name, []).append(c)
    return out


#: Rows of the report's sensitivity table: (label, lane-change time tolerance [s], fold
#: ``alongside`` into ahead / behind by the sign of the centre gap).
_SENSITIVITY: tuple[tuple[str, float, bool], ...] = (
    (f"as defined: lane changes within {CHANGE_TIME_TOL_S:g} s", CHANGE_TIME_TOL_S, False),
    ("lane changes within 0.5 s", 0.5, False),
    ("lane changes within 2 s", 2.0, False),
    ("change times not compared", math.inf, False),
    (f"alongside folded into ahead / behind by the sign of the centre gap (within {CHANGE_TIME_TOL_S:g} s)",
     CHANGE_TIME_TOL_S, True),
)


def _fold(d):
    if d.final_order != "alongside":
        return d
    return replace(d, final_order="ahead" if d.final_rel_s_m > 0 else "behind")


def _tally_under(comps, base: Baseline, time_tol_s: float, fold: bool) -> tuple[int, int]:
    """(agree, baseline hits) of ``comps`` under another time tolerance / with ``alongside`` folded."""
    f = _fold if fold else (lambda d: d)
    ok = sum(c.ours is not None and agreement(f(c.theirs.descriptor), f(c.ours.descriptor), time_tol_s).agrees
             for c in comps)
    hits = sum(agreement(f(c.theirs.descriptor), f(base.guesses[c.run.scenario][0]), time_tol_s).agrees for c in comps)
    return ok, hits


# ------------------------------------------------------------------------------ render
def render(inp: ReportInputs) -> str:
    """The report's markdown."""
    comps, meta, base = inp.comps, inp.meta, inp.baseline
    n = len(comps)
    ok = sum(c.agrees for c in comps)
    hit = dict(zip((c.run.id for c in comps), base.hit))
    L: list[str] = [TITLE, "", tally_line(ok, base.hits, n), ""]
    margin = 100.0 * (ok - base.hits) / n if n else math.nan
    L.append(f"Agreement {_pct(ok, n)}, trivial baseline {_pct(base.hits, n)}: **{margin:+.0f} points** above it. "
             f"The old outcome class agrees in {sum(c.class_agrees for c in comps)} of {n}.\n")
    load = lambda x: " / ".join(f"{v:.2f}" for v in x)  # noqa: E731
    L.append(f"Generated {meta.date_utc} by `{meta.command}` on commit `{meta.commit}`"
             + (" **with uncommitted changes**" if meta.dirty else "")
             + f"; machine: {meta.cores} cores, load average (1/5/15 min) {load(meta.load_start)} at the start and "
             f"{load(meta.load_end)} at the end; wall {meta.wall_s:.0f} s (runs {meta.batch_wall_s:.0f} s with "
             f"{meta.workers} workers" + (f", {meta.kept} runs kept from an earlier batch by --resume" if meta.kept else "")
             + f"). {n} of the authors' {inp.n_authors_runs} logged runs (`shermanluo/personalDriving`), each run in "
             "SUMO from the same start with the same settings (`hgtp_sumo/reproduce/authors_data.py`), safety envelope off.\n")

    L.append("## The measure\n")
    L.append("Both logs, theirs and ours, are described by the same code (`hgtp_sumo/metrics/descriptors.py`, car "
             "sizes and lanes of our scenario) and a run **agrees** when all of these match "
             "(`hgtp_sumo/reproduce/agreement.py`):\n")
    L.append(f"- **lane sequences** of the AV and of the human: the lane each starts in, then every held lane change "
             f"(the centre crosses a lane border into a lane it stays in for {LANE_HOLD_S:g} s, or to the end of the "
             "run ending in the lane's inner half);")
    L.append(f"- **lane-change times**: each change within {CHANGE_TIME_TOL_S:g} s of its counterpart;")
    L.append("- **final order**: *ahead* when the AV's rear bumper is at or ahead of her front bumper, *behind* when its "
             "front bumper is at or behind her rear bumper, *alongside* when the bumpers overlap along the road;")
    L.append(f"- **yield**: she yielded when her centre moved more than {YIELD_LATERAL_M:g} m away from the centre of "
             "the AV's target lane (the lane she started in);")
    L.append("- **collision**: both runs collide or neither does.\n")
    L.append("The **trivial baseline** guesses, for every run, the most common outcome of the authors' runs of its "
             f"scenario (all {inp.n_authors_runs}, whatever the planner) -- the most common lane sequences, order, yield "
             "and collision, with the median change times of the authors' runs that have it -- and is judged by the "
             "same measure against the authors' log of the run. *Trajectory agreement*: the RMS over the common "
             "0.1 s steps of the distance between their and our position `(s, d)` of the same car, and the first time "
             f"the two positions are more than {PART_M:g} m apart (*parting*; *never* when they stay within it).\n")

    L.append("How the tally moves with the measure (the same runs; the headline is the first row):\n")
    L.append("| measure | agree | trivial baseline |\n|---|---|---|")
    for label, tol, fold in _SENSITIVITY:
        a, b = _tally_under(comps, base, tol, fold)
        L.append(f"| {label} | {a} of {n} | {b} of {n} |")
    L.append("")

    L.append("## Trivial baseline\n")
    L.append("| scenario | runs here | guess (most common outcome of the authors' runs) | authors' runs with it | "
             "baseline agrees | ours agree |\n|---|---|---|---|---|---|")
    scen: dict[str, list[Any]] = {}
    for c in comps:
        scen.setdefault(c.run.scenario, []).append(c)
    for s, cs in scen.items():
        g, with_key, of = base.guesses[s]
        L.append(f"| {s} | {len(cs)} | {g.text()} | {with_key} of {of} | {sum(hit[c.run.id] for c in cs)} | "
                 f"{sum(c.agrees for c in cs)} |")

    L.append("\n## Per planner configuration\n")
    L.append("| configuration | runs | agree | trivial baseline | old class agrees | disagreeing runs |\n"
             "|---|---|---|---|---|---|")
    configs = _by_config(comps)
    for name, cs in configs.items():
        dis = ", ".join(f"{c.run.scenario}/{c.run.human}" for c in cs if not c.agrees) or "—"
        L.append(f"| {name} | {len(cs)} | {sum(c.agrees for c in cs)} | {sum(hit[c.run.id] for c in cs)} | "
                 f"{sum(c.class_agrees for c in cs)} | {dis} |")

    L.append("\n## Trajectory agreement\n")
    ran = [c for c in comps if c.ours is not None]
    L.append(f"Over the {len(ran)} runs that finished: RMS [m] (median / max) ego {_rms_dist([c.traj_ego.rms_m for c in ran])}, "
             f"human {_rms_dist([c.traj_human.rms_m for c in ran])}; parting time [s] (median / max) ego "
             f"{_part_dist([c.traj_ego.parting_time_s for c in ran])}, human "
             f"{_part_dist([c.traj_human.parting_time_s for c in ran])}; "
             f"{sum(c.traj_ego.parting_time_s is None for c in ran)} ego and "
             f"{sum(c.traj_human.parting_time_s is None for c in ran)} human trajectories never part.\n")
    L.append("| configuration | runs | RMS ego median / max [m] | RMS human median / max [m] | parting ego median / max [s] "
             "| parting human median / max [s] |\n|---|---|---|---|---|---|")
    for name, cs in configs.items():
        cs = [c for c in cs if c.ours is not None]
        L.append(f"| {name} | {len(cs)} | {_rms_dist([c.traj_ego.rms_m for c in cs])} | "
                 f"{_rms_dist([c.traj_human.rms_m for c in cs])} | {_part_dist([c.traj_ego.parting_time_s for c in cs])} | "
                 f"{_part_dist([c.traj_human.parting_time_s for c in cs])} |")

    L.append("\n## The paper's statements, on the authors' runs that bear on them\n")
    L.append("Runs = the authors' runs here of that scenario and planner type (every initialisation, both human "
             "models). Each statement is checked word by word on the descriptors (`hgtp_sumo/reproduce/paper.py` "
             "`PAPER`): *theirs hold* / *ours hold*: how many of their logs / of our runs satisfy it; *agree*: how "
             "many of ours agree with their log by the measure above.\n")
    L.append("| scenario | planner | paper says | runs | theirs hold | ours hold | agree |\n|---|---|---|---|---|---|---|")
    for p in inp.paper_rows:
        k = len(p.runs)
        if k:
            L.append(f"| {p.scenario} | {p.planner} | {p.statement} | {k} | {p.theirs_hold}/{k} | {p.ours_hold}/{k} | "
                     f"{p.agree}/{k} |")

    have = [t for t in inp.paper_table if t.ours_agrees is not None]
    L.append("\n## The paper's outcome table, each row on the authors' own settings\n")
    L.append("The rows of `hgtp-sumo reproduce`'s matrix (scenario x planner x human), each on the authors' logged run "
             "of that row with their settings: their default initialisation `prev_opt`, the planner type's horizon. "
             f"Ours satisfy the paper's statement in **{sum(t.ours_agrees for t in have)} of {len(have)}** rows with "
             f"an authors' run here; their own logs in **{sum(t.theirs_agrees for t in have)} of {len(have)}**.\n")
    L.append("| scenario | planner | human | paper says | authors' run | theirs | ✔/✘ | ours | ✔/✘ |\n"
             "|---|---|---|---|---|---|---|---|---|")
    mark = lambda b: "—" if b is None else ("✔" if b else "✘")  # noqa: E731
    for t in inp.paper_table:
        c = t.comparison
        if c is None:
            continue
        L.append(f"| {t.scenario} | {t.planner} | {t.human} | {t.statement} | `{c.run.id.split('/')[-1]}` | "
                 f"{c.theirs.label} | {mark(t.theirs_agrees)} | {c.ours.label if c.ours else c.status} | "
                 f"{mark(t.ours_agrees)} |")

    L.append("\n## Every run\n")
    L.append("Descriptors: AV and human lane sequences (change times), final order (centre gap), yield (her largest "
             "distance from her lane's centre). Overlay plots of both runs of each (theirs dashed, ours solid) are "
             "written to `overlays/` in the `--out` folder, not into this file.\n")
    L.append("| authors' run | configuration | human | theirs | ours | ✔/✘ | what differs | RMS ego / human [m] | "
             "parting ego / human [s] | fallbacks |\n|" + "---|" * 10)
    for c in comps:
        note = f" ({'; '.join(c.run.notes)})" if c.run.notes else ""
        ours = _desc(c.ours) if c.ours is not None else f"run {c.status}: {c.reason}"
        what = "; ".join(c.agreement.differences) if c.agreement is not None else "our run did not finish"
        L.append(f"| `{c.run.id.split('/')[-1]}`{note} | {c.run.config_name} | {c.run.human} | {_desc(c.theirs)} | "
                 f"{ours} | {'✔' if c.agrees else '✘'} | {what or '—'} | {_f(c.traj_ego.rms_m)} / "
                 f"{_f(c.traj_human.rms_m)} | {_part(c.traj_ego.parting_time_s)} / {_part(c.traj_human.parting_time_s)} | "
                 f"{c.fallbacks} |")

    L.append("\n## Diagnostic: execute the last initialisation (`solver.keep: last`)\n")
    if not inp.diagnostics:
        L.append("Not run (`--keep-last` runs it).\n")
    else:
        by_id = {c.run.id: c for c in comps}
        d = inp.diagnostics
        L.append("Read literally, their `NestedMaximizer.maximize` executes the optimum of the *last* initialisation "
                 "it tried; the runs above execute the best one (`keep: best`). The runs with several "
                 f"initialisations, both ways: agree in **{sum(by_id[c.run.id].agrees for c in d)} of {len(d)}** with "
                 f"`keep: best` and **{sum(c.agrees for c in d)} of {len(d)}** with `keep: last`.\n")
        L.append("| authors' run | configuration | human | keep best | keep last | RMS ego best / last [m] |\n"
                 "|---|---|---|---|---|---|")
        for c in d:
            m = by_id[c.run.id]
            L.append(f"| `{c.run.id.split('/')[-1]}` | {c.run.config_name} | {c.run.human} | {'✔' if m.agrees else '✘'} | "
                     f"{'✔' if c.agrees else '✘'} | {_f(m.traj_ego.rms_m)} / {_f(c.traj_ego.rms_m)} |")

    dis = [c for c in comps if not c.agrees]
    L.append("\n## Disagreements and their causes\n")
    if not dis:
        L.append("None.\n")
    else:
        L.append("Each disagreeing run was re-run once per diagnostic variant, one thing changed at a time: "
                 + "; ".join(f"*{v}*" for v in inp.variant_names) + f" (the ego's start moved by "
                 f"{100 * inp.knife_edge_m:.0f} cm along the road; their steering barrier carried by the quadratic "
                 "through its value at the bound instead of its curvature at 0; every solve run on further). The cause "
                 "is derived in this order: a start variant agrees with their log -> **knife-edge start**; the barrier "
                 "variant does -> **the steering barrier** (a setting we cannot express exactly); solving further does "
                 "-> **the solver's stop**; else a start variant changes our own outcome -> **sensitive start** (1 cm "
                 "decides); else her lanes or her yield differ -> **her response**; else only change times differ -> "
                 "**timing**; else **the AV's decision** (the last three: a difference of model -- simulator, solver, "
                 "value tables).\n")
        counts: dict[str, int] = {}
        for c in dis:
            kind = inp.causes.get(c.run.id, ("run failed", ""))[0]
            counts[kind] = counts.get(kind, 0) + 1
        L.append("By cause: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())) + ".\n")
        for name, cs in configs.items():
            cs = [c for c in cs if not c.agrees]
            if not cs:
                continue
            L.append(f"### {name}\n")
            for c in cs:
                kind, why = inp.causes.get(c.run.id, ("run failed", ""))
                what = "; ".join(c.agreement.differences) if c.agreement is not None else f"our run {c.status}"
                vs = inp.variants.get(c.run.id) or {}
                tried = ("Variants: " + "; ".join(
                    f"{v}: {'agrees' if x.agrees else ('; '.join(x.agreement.differences) if x.agreement else 'run ' + x.status)}"
                    for v, x in vs.items()) + ".") if vs else "No variants run."
                L.append(f"- `{c.run.id}` ({c.run.human}): differs in {what}. {why} {tried}")
            L.append("")

    L.append("\n## Settings of theirs we cannot express\n")
    for s in inp.not_expressible:
        L.append(f"- {s}")
    L.append("")
    return "\n".join(L)
