"""SUMO's own outputs of a run (``outputs: {tripinfo, statistics, ssm}``) as command-line options.

Pure text, no SUMO: :func:`output_options` turns the outputs config, the run folder and the ego id
into the options every backend passes to SUMO. The files appear when SUMO closes (it writes
unfinished trips then; an externally driven ego never arrives, SUMO_NOTES.md). File names are
fixed (:data:`TRIPINFO_FILE`, :data:`STATISTICS_FILE`, :data:`SSM_FILE`), so the metrics find them
in any run folder.
"""

from __future__ import annotations

from pathlib import Path

from ..config.outputs import OutputsConfig

TRIPINFO_FILE = "tripinfo.xml"
STATISTICS_FILE = "statistics.xml"
SSM_FILE = "ssm.xml"

#: Options :func:`output_options` sets; a scenario's ``extra_args`` may not name them.
OUTPUT_OPTIONS: frozenset[str] = frozenset({
    "--tripinfo-output", "--tripinfo-output.write-unfinished", "--statistic-output",
    "--device.ssm.explicit", "--device.ssm.probability", "--device.ssm.file", "--device.ssm.measures",
    "--device.ssm.thresholds", "--device.ssm.range", "--device.ssm.trajectories",
})


def output_files(cfg: OutputsConfig, run_dir: str | Path) -> dict[str, Path]:
    """``{"tripinfo"|"statistics"|"ssm": path}`` of the SUMO outputs ``cfg`` asks for in ``run_dir``."""
    d = Path(run_dir)
    out: dict[str, Path] = {}
    if cfg.tripinfo:
        out["tripinfo"] = d / TRIPINFO_FILE
    if cfg.statistics:
        out["statistics"] = d / STATISTICS_FILE
    if cfg.ssm:
        out["ssm"] = d / SSM_FILE
    return out


def output_options(cfg: OutputsConfig, run_dir: str | Path, ego_id: str) -> list[str]:
    """SUMO options writing the outputs ``cfg`` asks for into ``run_dir``; the SSM device is put on
    ``ego_id`` alone, measuring TTC, DRAC and PET with ``cfg``'s thresholds and range."""
    files = output_files(cfg, run_dir)
    opts: list[str] = []
    if "tripinfo" in files:
        opts += ["--tripinfo-output", str(files["tripinfo"]), "--tripinfo-output.write-unfinished", "true"]
    if "statistics" in files:
        opts += ["--statistic-output", str(files["statistics"])]
    if "ssm" in files:
        opts += [
            "--device.ssm.explicit", ego_id, "--device.ssm.file", str(files["ssm"]),
            "--device.ssm.measures", "TTC DRAC PET",
            "--device.ssm.thresholds", f"{cfg.ssm_ttc_s!r} {cfg.ssm_drac_mps2!r} {cfg.ssm_pet_s!r}",
            "--device.ssm.range", repr(float(cfg.ssm_range_m)), "--device.ssm.trajectories", "false",
        ]
    return opts
