"""One run of one scenario, end to end (docs/design.md, 'Data flow of one run').

    Scenario ─► out/<name>-<hash>/config.resolved.yaml
             ─► policies.build (value tables from the cache, built once per configuration)
             ─► sim.loop.run_episode ─► metrics.compute
             ─► trajectory.csv, metrics.json, episode.npz, trajectory.png
             ─► (outputs.tripinfo/statistics/ssm) SUMO's tripinfo.xml, statistics.xml, ssm.xml,
                 read back into metrics.json's "sumo" section beside our figures

Used by the CLI (``hgtp-sumo run``) and by batches. Faults inside the episode are recorded in the
log and the metrics (``status: failed`` with a reason); they do not raise. Bad input has already
been rejected by :func:`hgtp_sumo.config.load_scenario`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path

from ..config import Scenario
from ..metrics.episode import EpisodeMetrics
from ..metrics.sumo_outputs import SumoSummary
from .run_folder import load_episode, metrics_to_json, save_episode, save_metrics, traffic_csv, trajectory_csv, write_text_atomic


@dataclass(frozen=True)
class RunResult:
    """Outcome of :func:`run_scenario`: where it went, whether it ran, and its metrics (typed;
    ``metrics.json`` is their JSON form, :func:`hgtp_sumo.runner.run_folder.metrics_to_json`)."""

    run_dir: Path
    run_name: str
    status: str
    reason: str
    success: bool
    trajectory_hash: str
    wall_s: float
    metrics: EpisodeMetrics

    @property
    def ok(self) -> bool:
        """True when the episode ran to its end (whether or not the scenario succeeded)."""
        return self.status == "ok"

    def summary(self) -> str:
        m = metrics_to_json(self.metrics)
        lines = [
            f"run: {self.run_name}",
            f"folder: {self.run_dir}",
            f"status: {self.status}" + (f" ({self.reason})" if self.reason else ""),
            f"success: {'yes' if self.success else 'no'}" + (f" ({m.get('success_reason')})" if m.get("success_reason") else ""),
        ]
        for key in ("collision", "min_gap_m", "min_ttc_s", "final_lead_m", "max_speed_mps", "ego_replan_p95_ms"):
            if key in m:
                lines.append(f"{key}: {m[key]}")
        tm = self.metrics.traffic
        if tm is not None:  # ``collision`` above is among the listed vehicles; the traffic's own:
            ego_c = ", ".join(f"{'+'.join(c.vehicles)} at {c.first_time_s:.1f} s" for c in tm.ego_collisions)
            lines.append(f"traffic_collisions_with_ego: {len(tm.ego_collisions)}" + (f" ({ego_c})" if ego_c else ""))
            lines.append(f"traffic_collisions_other: {len(tm.other_collisions)}")
            via = tm.hard_braking_via_ego
            lines.append(f"traffic_hard_braking_caused: {len(tm.hard_braking)}"
                         + (f" ({via} via the ego)" if via is not None else ""))
        lines.append(f"wall_s: {self.wall_s:.2f}")
        return "\n".join(lines)


def run_scenario(scenario: Scenario, out_root: Path, *, fcd: bool | None = None, backend=None) -> RunResult:
    """Run ``scenario`` and write its run folder ``out_root/<name>-<hash>/``.

    ``fcd`` (default: the scenario's ``outputs.fcd``) also writes SUMO's FCD output ``fcd.xml``;
    ``backend`` (a :class:`~hgtp_sumo.sim.backend.BackendSpec`, default libsumo) says which SUMO
    runs it (TraCI for the gui or a SUMO already running).
    Returns the :class:`RunResult`; never raises for faults that happen during the episode.
    """
    from ..metrics import compute
    from ..policies import build
    from ..sim.loop import run_episode

    t0 = time.perf_counter()
    cfg = scenario.config
    # Policies first: building one may reject the config (or build a value table) before
    # anything is written.
    policies = {v.id: build(v, scenario) for v in cfg.vehicles}
    run_dir = Path(out_root) / scenario.run_name
    run_dir.mkdir(parents=True, exist_ok=True)
    write_text_atomic(run_dir / "config.resolved.yaml", scenario.resolved_yaml())
    want_fcd = cfg.outputs.fcd if fcd is None else fcd
    log = run_episode(scenario, policies, fcd_path=(run_dir / "fcd.xml") if want_fcd else None,
                      output_dir=run_dir if cfg.outputs.any_sumo else None,
                      **({} if backend is None else {"backend": backend}))
    if len(log.time_s):
        metrics = compute(log, cfg.success)
    else:  # failed before the first observation (e.g. SUMO refused an insertion): nothing to measure
        metrics = replace(EpisodeMetrics.not_started(cfg.name, log.status, log.reason, "the episode never started",
                                                     config_hash=scenario.config_hash, seed=cfg.simulation.seed),
                          trajectory_hash=log.trajectory_hash())
    wall = time.perf_counter() - t0
    metrics = replace(metrics, wall_s=wall)
    if cfg.outputs.any_sumo:
        metrics = replace(metrics, sumo=sumo_metrics(cfg.outputs, run_dir, cfg.ego.id, metrics))

    if want_fcd:
        write_text_atomic(run_dir / "replay.sumocfg", replay_config(scenario))
    save_episode(log, run_dir / "episode.npz")
    write_text_atomic(run_dir / "trajectory.csv", trajectory_csv(log))
    if log.traffic is not None:
        write_text_atomic(run_dir / "traffic.csv", traffic_csv(log))
    save_metrics(metrics, run_dir / "metrics.json")
    if cfg.outputs.plot and len(log.time_s):
        plot_log(log, run_dir, metrics=metrics)
        if not scenario.road.is_straight:  # a route road: also the run in SUMO's x-y plane
            from ..metrics.plots import plot_xy

            plot_xy(log, scenario.road, run_dir / "trajectory_xy.png", metrics=metrics)
    return RunResult(
        run_dir=run_dir,
        run_name=scenario.run_name,
        status=log.status,
        reason=log.reason,
        success=bool(metrics.success),
        trajectory_hash=log.trajectory_hash(),
        wall_s=wall,
        metrics=metrics,
    )


def sumo_metrics(outputs, run_dir: Path, ego_id: str, ours: EpisodeMetrics) -> SumoSummary:
    """SUMO's figures from the SUMO outputs in ``run_dir`` (``outputs`` says which were asked
    for), with ours (the run's metrics) beside them under ``vs_ours``
    (:mod:`hgtp_sumo.metrics.sumo_outputs`)."""
    from ..metrics.sumo_outputs import safety_side_by_side, sumo_summary
    from ..sim.outputs import output_files

    sumo = sumo_summary(output_files(outputs, run_dir), ego_id)
    return replace(sumo, vs_ours=safety_side_by_side(ours, sumo, ego_id, outputs.ssm_ttc_s))


def replay_config(scenario: Scenario) -> str:
    """A SUMO configuration (net + step length) for replaying ``fcd.xml`` in sumo-gui with SUMO's
    ``tools/fcdReplay.py -k replay.sumocfg -f fcd.xml`` (see the README)."""
    from xml.sax.saxutils import quoteattr

    net = quoteattr(str(scenario.road.net_path))
    step = quoteattr(repr(float(scenario.config.simulation.step_s)))
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n<configuration>\n'
        f'    <input>\n        <net-file value={net}/>\n    </input>\n'
        f'    <time>\n        <step-length value={step}/>\n    </time>\n</configuration>\n'
    )


def plot_log(log, run_dir: Path, *, gif: bool = False, metrics=None) -> list[Path]:
    """Write the run's pictures into ``run_dir`` (``trajectory.png``, and ``trajectory.gif`` with
    ``gif``); ``metrics``: the run's metrics, if computed already; returns their paths."""
    from ..metrics.plots import plot_run as _plot

    return _plot(log, run_dir, gif=gif, metrics=metrics)


def plot_run(run_dir: Path, *, gif: bool = False) -> list[Path]:
    """(Re)make the pictures of an existing run folder from its ``episode.npz``."""
    from ..config import ConfigError

    archive = Path(run_dir) / "episode.npz"
    if not archive.is_file():
        raise ConfigError(run_dir, "", "not a run folder (no episode.npz)")
    log = load_episode(archive)
    paths = plot_log(log, Path(run_dir), gif=gif)
    # a route road: the run in SUMO's x-y plane needs the road, from the run's resolved scenario
    # (an attach folder's resolved file describes the attachment, not a scenario: no x-y picture)
    resolved = Path(run_dir) / "config.resolved.yaml"
    if len(log.time_s) and resolved.is_file() and not resolved.read_text(encoding="utf-8").startswith("# attach"):
        from ..config import load_scenario
        from ..metrics.plots import plot_xy

        try:
            scenario = load_scenario(resolved)
        except ConfigError as exc:  # e.g. a folder from before its net changed: the other pictures stand
            import sys

            print(f"note: trajectory_xy.png not remade: {exc}", file=sys.stderr)
            return paths
        if not scenario.road.is_straight:
            paths = list(paths) + [plot_xy(log, scenario.road, Path(run_dir) / "trajectory_xy.png")]
    return paths
