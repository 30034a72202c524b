"""Command line: parses arguments and calls the library; no logic of its own.

Exit codes: 0 done, 1 the run (or a benchmark) failed, 2 bad input (a one-line message, no
traceback). ``run``, ``attach`` and ``bench`` run their simulations in a child process of their
own (:mod:`hgtp_sumo.sim.isolation`): a crash in SUMO ends that process, and the command with
exit 1 and one line saying how it died. Library modules are imported inside the handlers so that
``hgtp-sumo --help`` and ``validate`` stay fast and never import libsumo or compile numba kernels.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path


class UserError(Exception):
    """An error caused by the user's input, shown as one line without a traceback."""


def _add_set(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="KEY.PATH=VALUE",
        help="override a config value (YAML syntax), e.g. --set ego.start.speed_mps=30; repeatable",
    )


def _add_backend(p: argparse.ArgumentParser) -> None:
    p.add_argument("--gui", action="store_true", help="watch it in sumo-gui (TraCI; needs a display and the eclipse-sumo wheel)")
    p.add_argument("--realtime", action="store_true", help="with --gui: one simulated second per second")
    p.add_argument("--traci-port", type=int, default=None, metavar="PORT",
                   help="drive the SUMO already listening on PORT (started with --remote-port PORT) over TraCI")
    p.add_argument("--traci", action="store_true", help="TraCI with a headless sumo child process instead of libsumo")


def _backend(args: argparse.Namespace, step_s: float):
    """The backend the flags ask for, its gui needs (binary, display) checked before anything runs."""
    from .sim.backend import BackendSpec, sumo_command

    spec = BackendSpec.from_flags(gui=args.gui, traci_port=args.traci_port, realtime=args.realtime, traci=args.traci)
    if spec.kind == "traci" and spec.port is None:
        sumo_command(spec, [], step_s)  # raises BackendError: no binary / no display
    return spec


# ---------------------------------------------------------------------------------------- run
def _cmd_run(args: argparse.Namespace) -> int:
    from .config import load_scenario
    from .runner.run import run_scenario
    from .sim.isolation import run_isolated

    scenario = load_scenario(_shipped(args.scenario, "scenario"), args.overrides, seed=args.seed)
    backend = _backend(args, scenario.config.simulation.step_s)
    result = run_isolated(run_scenario, scenario, Path(args.out), fcd=args.fcd, backend=backend).unwrap()
    print(result.summary())
    if not result.ok:
        print(f"error: run failed: {result.reason}", file=sys.stderr)
        return 1
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from .config import load_scenario
    from .takeover.export import export_scenario

    scenario = load_scenario(_shipped(args.scenario, "scenario"), args.overrides)
    ex = export_scenario(scenario, Path(args.dir))
    for p in (ex.sumocfg, ex.routes, ex.net, ex.controller):
        print(p)
    for note in ex.notes:
        print(f"note: {note}")
    print(f"attach it: hgtp-sumo attach {ex.sumocfg} --ego {scenario.config.ego.id} --config {ex.controller}")
    return 0


def _cmd_attach(args: argparse.Namespace) -> int:
    from .takeover.attach import attach_run, plan_attach, trip_lines
    from .config.controller import load_controller
    from .sim.isolation import run_isolated

    if sum(x is not None for x in (args.ego, args.ego_type, args.ego_sample)) != 1:
        raise UserError("give exactly one of --ego VEH_ID, --ego-type VTYPE or --ego-sample N")
    if args.compare and args.traci_port is not None:
        raise UserError("--compare runs the untouched simulation itself, which a SUMO already running on "
                        f"--traci-port {args.traci_port} cannot give: drop one of them")
    ctl = load_controller(args.config, args.overrides, driver=args.driver)
    if args.ego_sample is None and (args.workers != 1 or args.batch_backend != "local" or args.ray_address):
        raise UserError("--workers, --backend and --ray-address schedule the takeovers of --ego-sample N")
    if args.ego_sample is not None:
        if args.workers < 1:
            raise UserError(f"--workers: expected a number of parallel takeovers >= 1, got {args.workers}")
        if args.gui or args.traci or args.traci_port is not None:
            raise UserError("--ego-sample runs its takeovers with libsumo, one process each: drop --gui/--traci/--traci-port")
        from .takeover.sample import run_sample, table_lines

        rows, summary, path = run_sample(args.sumocfg, ctl, args.ego_sample, Path(args.out), compare=args.compare,
                                         workers=args.workers, backend=args.batch_backend, ray_address=args.ray_address)
        import json as _json

        for line in table_lines(rows, summary, _json.loads(path.read_text())["net"]):
            print(line)
        print(f"sample: {path}")
        return 0
    plan = plan_attach(args.sumocfg, ctl, ego_id=args.ego, ego_type=args.ego_type)
    backend = _backend(args, plan.sumocfg.step_s)
    result = run_isolated(attach_run, plan, Path(args.out), backend=backend).unwrap()
    print(result.summary())
    for line in trip_lines(result.metrics):
        print(line)
    if args.compare and result.metrics.extra.get("trip"):
        from .takeover.compare import compare_table, sumo_driver_trip, write_compare

        ego = result.metrics.extra["ego_id"]
        own = sumo_driver_trip(plan, result.run_dir, ego)
        if "error" in own:
            print(f"error: --compare: {own['error']}", file=sys.stderr)
            return 1
        for line in compare_table(result.metrics.extra["trip"], own):
            print(line)
        print(f"compare: {write_compare(result.run_dir, result.metrics.extra['trip'], own)}")
    if not result.ok:
        print(f"error: run failed: {result.reason}", file=sys.stderr)
        return 1
    return 0


def _shipped(name_or_path: str, kind: str) -> Path:
    """A path as given, or the shipped scenario/sweep of that name (one line naming the closest)."""
    from .shipped import UnknownScenario, resolve

    try:
        return resolve(name_or_path, kind)
    except UnknownScenario as exc:
        raise UserError(str(exc)) from None


def _is_sweep(path: Path) -> bool:
    """A sweep file names base ``scenarios:``; a scenario file has a ``road:``."""
    import yaml

    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError):
        return False
    return isinstance(data, dict) and "scenarios" in data and "road" not in data


def _cmd_validate(args: argparse.Namespace) -> int:
    from .config import ConfigError, load_scenario
    from .config.sweep import load_sweep

    bad = 0
    for name in args.files:
        try:
            path = _shipped(name, None)
            if _is_sweep(path):
                sweep = load_sweep(path, tuple(args.overrides))
                print(f"ok: {name} (sweep {sweep.config.name}-{sweep.sweep_hash}, {len(sweep.runs)} runs)")
            else:
                sc = load_scenario(path, args.overrides)
                print(f"ok: {name} ({sc.run_name})")
        except (ConfigError, UserError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            bad += 1
    return 2 if bad else 0


def _cmd_takeovers(args: argparse.Namespace) -> int:
    from .config.takeover_sweep import load_takeover_sweep
    from .takeover.sweep import run_sweep

    if args.workers < 1:
        raise UserError(f"--workers: expected a number of parallel takeovers >= 1, got {args.workers}")
    sweep = load_takeover_sweep(args.sweep)  # every configuration and selector checked first
    result, path = run_sweep(sweep, Path(args.out), workers=args.workers, backend=args.backend,
                             ray_address=args.ray_address)
    for key, value in result["total"].items():
        print(f"total_{key}: {value if value is not None else 'n/a'}")
    print(f"takeovers: {path}")
    return 0


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from .shipped import catalogue

    items = catalogue()
    width = max(len(s.name) for s in items)
    for kind, title in (("scenario", "scenarios (hgtp-sumo run NAME)"), ("sweep", "sweeps (hgtp-sumo batch NAME)")):
        print(f"{title}:")
        for s in items:
            if s.kind == kind:
                print(f"  {s.name:<{width}}  {s.description}".rstrip())
    return 0


def _cmd_plot(args: argparse.Namespace) -> int:
    from .runner.run import plot_run

    for path in plot_run(Path(args.run_dir), gif=args.gif):
        print(path)
    return 0


# -------------------------------------------------------------------------------------- batch
def _cmd_batch(args: argparse.Namespace) -> int:
    from .runner.batch import run_batch
    from .config.sweep import load_sweep

    sweep = load_sweep(_shipped(args.sweep, "sweep"), tuple(args.overrides))
    out = Path(args.out) if args.out else Path("out") / f"{sweep.config.name}-{sweep.sweep_hash}"
    if args.dry_run:
        for r in sweep.runs:
            extra = " ".join(r.overrides)
            print(f"{r.index:5d}  {r.run_name}  seed {r.seed}  {r.scenario_file.name}  {extra}".rstrip())
        print(f"batch: {len(sweep.runs)} runs -> {out} (dry run: nothing ran)")
        return 0
    print(f"batch: {len(sweep.runs)} runs -> {out}", flush=True)
    result = run_batch(sweep, out, workers=args.workers, backend=args.backend, resume=args.resume,
                       ray_address=args.ray_address)
    counts = result.counts()
    print(f"ran: {result.ran}, kept from before: {result.skipped}, wall: {result.wall_s:.1f} s")
    print("status: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    for group, s in result.summary.items():
        if s.get("headline_source") == "traffic":  # the figures of every car, not the listed pairs
            coll = f"runs with a collision {s['collisions']} (with the ego {s['traffic_runs_with_ego_collision']})"
            ttc = f"ego min TTC to any car p5 {s['min_ttc_s_p5']:.2f} s"
        else:
            coll = f"collisions {s['collisions']} (ego-caused {s['ego_caused_collisions']})"
            ttc = f"min TTC p5 {s['min_ttc_s_p5']:.2f} s"
        print(f"{group}: success {s['success_rate']:.0%} of {s['ok']} ok runs, {coll}, {ttc}, replan p95 max "
              f"{s['replan_p95_ms_max']:.1f} ms, envelope intervened in {s['runs_with_interventions']} runs")
        if "traffic_ego_collisions" in s:  # background traffic: the ego against every car
            print(f"  traffic: collisions with the ego {s['traffic_ego_collisions']}, others {s['traffic_other_collisions']}, "
                  f"reached {s['traffic_reached']}, travel time mean {s['traffic_travel_time_s_mean']:.1f} s, ego min TTC "
                  f"p5 {s['traffic_ego_min_ttc_s_p5']:.2f} s, hard braking caused {s['traffic_hard_braking_caused']} "
                  f"(via the ego {_or_unknown(s.get('traffic_hard_braking_via_ego'))})")
        if s.get("scene_ego_runs"):  # the ego planned: how its partner choice behaved
            print(f"  scene: ego partner in {s['scene_ego_partner_share_mean']:.0%} of its decisions, partner switches "
                  f"{s['scene_ego_partner_switches']} in {s['scene_ego_runs']} runs (at most "
                  f"{s['scene_ego_partner_switches_max']} in one), up to {s['scene_ego_others_max']} others")
    print(f"results: {out / 'results.csv'}")
    return 0 if counts["crashed"] == counts["timeout"] == counts["failed"] == 0 else 1


def _or_unknown(x) -> str:
    return "unknown" if x is None else str(x)


# ---------------------------------------------------------------------------------- reproduce
def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .reproduce.paper_cases import reproduce

    if args.workers < 1:
        raise UserError("--workers must be >= 1")
    if args.authors_runs:
        return _cmd_reproduce_authors(args)
    for flag in ("ids", "config"):
        if getattr(args, flag) is not None:
            raise UserError(f"--{flag} needs --authors-runs")
    from .reproduce.paper_cases import UnknownCases

    out = Path(args.out) if args.out else Path("out") / ("reproduce-quick" if args.quick else "reproduce")
    try:
        result = reproduce(out, quick=args.quick, workers=args.workers, resume=args.resume, only=args.cases)
    except UnknownCases as exc:
        raise UserError(str(exc)) from None
    print(f"report: {result.report}")
    if args.report:
        import shlex

        from .docgen.reproduction import as_docs_page
        from .runner.run_folder import write_text_atomic

        command = "hgtp-sumo reproduce" + (" --quick" if args.quick else "") + \
            (f" --cases {shlex.quote(args.cases)}" if args.cases else "") + f" --report {args.report}"
        write_text_atomic(Path(args.report), as_docs_page(result.report.read_text(), command))
        print(f"page: {args.report}")
    print(f"wall: {result.wall_s:.1f} s; rows disagreeing with the paper or failed: {result.disagreements}")
    return 0 if all(r.status == "ok" for r in result.results) else 1


def _cmd_reproduce_authors(args: argparse.Namespace) -> int:
    import shlex

    from .reproduce.selection import SelectionError, split_ids
    from .reproduce.authors import reproduce_authors, select_runs

    ids = split_ids(args.ids) if args.ids is not None else None
    if ids is not None and not ids:
        raise UserError("--ids: expected ID[,ID...], got an empty list")
    try:
        select_runs(ids, args.config)  # a bad name fails here, before any simulation
    except SelectionError as exc:
        raise UserError(str(exc)) from None
    out = Path(args.out) if args.out else Path("out") / "reproduce-authors"
    cmd = ["hgtp-sumo", "reproduce", "--authors-runs"]
    for flag, val in (("--ids", args.ids), ("--config", args.config), ("--out", args.out), ("--report", args.report)):
        if val is not None:
            cmd += [flag, val]
    cmd += ["--workers", str(args.workers)] + [f for f, on in (("--resume", args.resume), ("--keep-last", args.keep_last),
                                                              ("--no-diagnostics", args.no_diagnostics)) if on]
    res = reproduce_authors(out, workers=args.workers, resume=args.resume, keep_last=args.keep_last, ids=ids,
                            config=args.config, diagnostics=not args.no_diagnostics, report_path=args.report,
                            command=" ".join(shlex.quote(c) for c in cmd))
    ok, n = res.agreement
    print(f"report: {res.report}" + (f" (and {args.report})" if args.report else ""))
    print(f"wall: {res.wall_s:.1f} s; agreement with the authors' runs: {ok} of {n} (trivial baseline "
          f"{res.baseline_hits} of {n})")
    return 0 if all(c.status == "ok" for c in res.comparisons) else 1


# -------------------------------------------------------------------------------------- bench
def _cmd_bench(args: argparse.Namespace) -> int:
    import importlib

    from .bench import report
    from .sim.isolation import run_isolated

    module = importlib.import_module(f".bench.{args.what}", __package__)
    figures = run_isolated(module.run, args).unwrap()
    report(figures, args.json)
    return 0


# --------------------------------------------------------------------------------- docs, schema
def _cmd_schema(args: argparse.Namespace) -> int:
    from .config.schema import dumps

    text = dumps(args.kind)
    if args.out:
        from .runner.run_folder import write_text_atomic

        write_text_atomic(Path(args.out), text)
        print(args.out)
    else:
        sys.stdout.write(text)
    return 0


def _cmd_docs(args: argparse.Namespace) -> int:
    from .runner.run_folder import write_text_atomic

    if args.page == "scenarios":
        from .docgen.scenarios import render

        text = render()
    else:
        from .docgen.benchmarks import BenchFileError, render

        if not args.source:
            raise UserError("docs benchmarks: give --from DIR (a folder of bench --json files)")
        try:
            text = render(args.source)
        except BenchFileError as exc:
            raise UserError(str(exc)) from None
    out = Path(args.out) if args.out else Path("docs") / f"{args.page}.md"
    write_text_atomic(out, text)
    print(out)
    return 0


# -------------------------------------------------------------------------------------- table
def _cmd_table_build(args: argparse.Namespace) -> int:
    from .strategic.commands import build_table

    result = build_table(args.dim, args.beta, args.overrides, args.cache_dir)
    print(result.path)
    return 0


def _cmd_table_show(args: argparse.Namespace) -> int:
    from .strategic.commands import describe_table

    print(describe_table(args.path))
    return 0


def _cmd_table_plot(args: argparse.Namespace) -> int:
    from .metrics.value_plot import plot_value_slice
    from .strategic.commands import load_table, parse_slice

    table = load_table(args.path)
    out = Path(args.out) if args.out else Path(args.path).with_suffix(".png")
    print(plot_value_slice(table, parse_slice(args.slice, table.dim), out))
    return 0


def _cmd_table_rollout(args: argparse.Namespace) -> int:
    from .strategic.commands import load_table, parse_state
    from .strategic.rollout import policy_rollout

    table = load_table(args.path)
    if args.steps < 1:
        raise UserError(f"--steps: expected >= 1, got {args.steps}")
    print(policy_rollout(table, parse_state(args.state, table.dim), args.steps, args.human).text())
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hgtp-sumo",
        description="Hierarchical game-theoretic planning (Fisac et al., ICRA 2019) in SUMO.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("run", help="run one scenario and write its run folder")
    p.add_argument("scenario", help="scenario YAML file, or a shipped scenario's name (hgtp-sumo scenarios)")
    p.add_argument("--out", default="out", help="parent folder of the run folder (default: out)")
    p.add_argument("--seed", type=int, default=None, help="override simulation.seed")
    p.add_argument("--fcd", action="store_true", help="also write SUMO's FCD output (fcd.xml) for sumo-gui")
    _add_backend(p)
    _add_set(p)
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("export", help="write a scenario as plain SUMO files (.sumocfg + routes + net) into DIR")
    p.add_argument("scenario", help="scenario YAML file, or a shipped scenario's name")
    p.add_argument("dir", help="output folder")
    _add_set(p)
    p.set_defaults(func=_cmd_export)

    p = sub.add_parser("attach", help="drive one vehicle of your own .sumocfg with the planner; SUMO drives the rest")
    p.add_argument("sumocfg", help="the SUMO configuration, run unchanged (step length a multiple of 0.1 s up to 1 s)")
    p.add_argument("--ego", default=None, metavar="VEH_ID", help="the vehicle to take over when it departs")
    p.add_argument("--ego-type", default=None, metavar="VTYPE", help="take over the first vehicle of this vType")
    p.add_argument("--driver", default=None, help="the ego's driver type (default hierarchical_3d)")
    p.add_argument("--config", default=None, metavar="YAML", help="controller settings (driver, safety, outputs, ...)")
    p.add_argument("--out", default="out", help="parent folder of the run folder (default: out)")
    p.add_argument("--ego-sample", type=int, default=None, metavar="N",
                   help="N takeovers, every k-th departing vehicle of the configuration, as one batch (resumable)")
    p.add_argument("--compare", action="store_true",
                   help="also run the untouched simulation (SUMO's own driver for the ego) and print both trips side by side")
    p.add_argument("--workers", type=int, default=1, help="--ego-sample: takeovers at a time (default 1)")
    p.add_argument("--backend", dest="batch_backend", choices=["local", "ray"], default="local",
                   help="--ego-sample: the takeovers as processes here, or as Ray tasks (no shared disk needed)")
    p.add_argument("--ray-address", default=None, help="--ego-sample with --backend ray: existing Ray cluster (default: a local one)")
    _add_backend(p)
    _add_set(p)
    p.set_defaults(func=_cmd_attach)

    p = sub.add_parser("takeovers", help="a takeover sweep: vehicles of your own .sumocfg files, each taken over "
                       "beside SUMO's own driver, as one batch")
    p.add_argument("sweep", help="takeover sweep YAML (configurations x vehicle selectors)")
    p.add_argument("--out", default="out", help="parent folder of the run folders and tables (default: out)")
    p.add_argument("--workers", type=int, default=1, help="takeovers at a time (default 1)")
    p.add_argument("--backend", choices=["local", "ray"], default="local")
    p.add_argument("--ray-address", default=None, help="existing Ray cluster (default: start a local one)")
    p.set_defaults(func=_cmd_takeovers)

    p = sub.add_parser("scenarios", help="list the shipped scenarios and sweeps by name")
    p.set_defaults(func=_cmd_scenarios)

    p = sub.add_parser("validate", help="check scenario and sweep files (or shipped names) without running them")
    p.add_argument("files", nargs="+")
    _add_set(p)
    p.set_defaults(func=_cmd_validate)

    p = sub.add_parser("plot", help="(re)make the plots of a run folder")
    p.add_argument("run_dir")
    p.add_argument("--gif", action="store_true", help="also write an animated trajectory.gif")
    p.set_defaults(func=_cmd_plot)

    p = sub.add_parser("batch", help="run a sweep of scenarios, one process per run")
    p.add_argument("sweep", help="sweep YAML file, or a shipped sweep's name (hgtp-sumo scenarios)")
    p.add_argument("--dry-run", action="store_true", help="list the runs the sweep makes and stop")
    p.add_argument("--workers", type=int, default=max(1, os.cpu_count() or 1), help="parallel runs (default: cores)")
    p.add_argument("--backend", choices=["local", "ray"], default="local")
    p.add_argument("--ray-address", default=None, help="existing Ray cluster (default: start a local one)")
    p.add_argument("--out", default=None, help="batch folder (default: out/<sweep>-<hash>)")
    p.add_argument("--resume", action="store_true", help="keep finished runs, run the rest")
    _add_set(p)
    p.set_defaults(func=_cmd_batch)

    p = sub.add_parser("table", help="strategic value tables: build, show, plot, rollout")
    tsub = p.add_subparsers(dest="table_command", required=True)
    t = tsub.add_parser("build", help="get or build the table of the paper preset (prints its path)")
    t.add_argument("--dim", type=int, choices=[3, 4], default=3)
    t.add_argument("--beta", default=None, help="follower rationality: a number > 0 or 'inf'")
    t.add_argument("--cache-dir", default=None, help="default: $HGTP_SUMO_CACHE or ~/.cache/hgtp_sumo")
    _add_set(t)
    t.set_defaults(func=_cmd_table_build)
    t = tsub.add_parser("show", help="metadata and value ranges of a table file")
    t.add_argument("path")
    t.set_defaults(func=_cmd_table_show)
    t = tsub.add_parser("plot", help="heatmap PNG of the AV value over x_rel x d_A")
    t.add_argument("path")
    t.add_argument("--slice", default="v_rel=0", help="v_rel=V[,d_human=D] (SI; default v_rel=0, d_human=3.7)")
    t.add_argument("--out", default=None, help="PNG path (default: the table path with .png)")
    t.set_defaults(func=_cmd_table_plot)
    t = tsub.add_parser("rollout", help="the strategic policy rolled out on the table from a state (no SUMO)")
    t.add_argument("path")
    t.add_argument("--state", required=True, help="x_rel=X,d_ego=D,[d_human=D,]v_rel=V (SI)")
    t.add_argument("--steps", type=int, default=30, help="strategic steps (default 30)")
    t.add_argument("--human", choices=["keep", "likely"], default="keep",
                   help="she keeps lane and speed (default) or takes her most likely response")
    t.set_defaults(func=_cmd_table_rollout)

    p = sub.add_parser("reproduce", help="reproduce the paper's case studies; writes report.md")
    p.add_argument("--quick", action="store_true", help="fewer beta values, no GIFs (<= 10 min on 2 cores)")
    p.add_argument("--out", default=None, help="output folder (default: out/reproduce or out/reproduce-quick)")
    p.add_argument("--workers", type=int, default=2, help="parallel runs (default: 2)")
    p.add_argument("--resume", action="store_true", help="keep finished runs in --out, run the rest, rewrite the report")
    p.add_argument("--cases", default=None, metavar="GLOB[,GLOB]",
                   help="only the cases whose key matches, e.g. 'matrix/overtaking/hierarchical_3d/*'")
    p.add_argument("--authors-runs", action="store_true",
                   help="instead: the authors' 112 logged runs one by one, with their settings (default --out "
                        "out/reproduce-authors)")
    p.add_argument("--keep-last", action="store_true",
                   help="with --authors-runs: also re-run the 48 multi-initialisation runs executing the last "
                        "initialisation's optimum (solver.keep: last), their code read literally")
    p.add_argument("--ids", default=None, metavar="ID,ID",
                   help="with --authors-runs: only these runs (id <study>/<folder>, the folder alone, or "
                        "<scenario>/<config>/<human>)")
    p.add_argument("--config", default=None, metavar="NAME",
                   help="with --authors-runs: only the runs of this configuration (e.g. hierarchical_4d/lsr) or "
                        "planner type (e.g. tactical_long)")
    p.add_argument("--report", default=None, metavar="PATH",
                   help="also write the report as a docs page to PATH (docs/reproduction.md; with --authors-runs "
                        "docs/reproduction_authors.md)")
    p.add_argument("--no-diagnostics", action="store_true",
                   help="with --authors-runs: do not re-run the disagreements with the diagnostic variants "
                        "(their causes are then not derived)")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("schema", help="print the JSON schema of a scenario, sweep or controller file")
    p.add_argument("kind", choices=["scenario", "sweep", "controller"])
    p.add_argument("--out", default=None, metavar="FILE", help="write it to FILE instead")
    p.set_defaults(func=_cmd_schema)

    p = sub.add_parser("docs", help="regenerate a generated page of docs/ (scenarios, benchmarks)")
    p.add_argument("page", choices=["scenarios", "benchmarks"])
    p.add_argument("--from", dest="source", default=None, metavar="DIR",
                   help="benchmarks: the folder of bench --json files")
    p.add_argument("--out", default=None, metavar="FILE", help="default: docs/PAGE.md")
    p.set_defaults(func=_cmd_docs)

    p = sub.add_parser("bench", help="benchmarks; print 'name: value unit' lines")
    p.add_argument("what", choices=["sim", "strategic", "tactical", "batch", "traffic", "attach", "attach_osm",
                                    "metrics", "realworld"])
    p.add_argument("--json", default=None, metavar="FILE", help="also write the figures as JSON")
    p.add_argument("--repeats", type=int, default=None, metavar="N",
                   help="repeats per figure where a benchmark repeats (default: its own, e.g. 7)")
    p.add_argument("--runs", type=int, default=None, metavar="N",
                   help="batch: runs of the many-runs memory figure (default 1000)")
    p.set_defaults(func=_cmd_bench)

    return parser


def _interrupt(signum, frame) -> None:
    """Ctrl-C, and SIGTERM (e.g. a CI time limit), unwind as KeyboardInterrupt, so batches kill
    their child runs. While a module is being imported, or in code without a source file
    (``<string>``), it is raised 50 ms later instead (SIGALRM), until the program is back in its
    own code: raised inside an import, libraries swallowed it (a weakref callback of importlib's
    module locks: 'Exception ignored'; the batch went on), wrapped it (pydantic's class creation:
    RuntimeError) or, out of a string an extension runs through the C API, left CPython's
    'unhandled KeyboardInterrupt' mark set (the process died by SIGINT after 'interrupted')."""
    import signal

    if _deferred(frame):
        signal.signal(signal.SIGALRM, _interrupt)
        signal.setitimer(signal.ITIMER_REAL, 0.05)
        return
    raise KeyboardInterrupt


def _deferred(frame) -> bool:
    """True when ``frame`` has no source file or an import is on its stack."""
    if frame is not None and frame.f_code.co_filename.startswith("<"):
        return True
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib"):
            return True
        frame = frame.f_back
    return False


def main(argv: list[str] | None = None) -> int:
    import signal

    # Ctrl-C at any moment -- even while the first imports run -- ends with one line, no traceback.
    try:
        signal.signal(signal.SIGINT, _interrupt)
        signal.signal(signal.SIGTERM, _interrupt)
        from .config import ConfigError
        from .sim.backend import BackendError
        from .sim.isolation import ChildCrashed

        args = build_parser().parse_args(argv)
        try:
            return int(args.func(args) or 0)
        except (ConfigError, UserError, BackendError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        except ChildCrashed as exc:  # the simulation's own process died: the command did not
            print(f"error: {args.command} crashed: {exc}", file=sys.stderr)
            return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    raise SystemExit(main())
