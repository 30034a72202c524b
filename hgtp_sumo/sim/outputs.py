"""SUMO's own outputs of a run (``outputs: {tripinfo, statistics, ssm}``) as command-line options.

Pure text, no SUMO: :func:`output_options` turns the outputs config, the run folder and the ego id
into the options every backend passes to SUMO. The files appear when SUMO closes (it writes
unfinished trips then; an externally driven ego never arrives, docs/sumo.md 'End of route, end of lane'). File names are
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


# ------------------------------------------------------------------ a user's own outputs (attach)
#: Elements of SUMO additional files that write an output file, and the attribute naming it
#: (SUMO 1.28: detectors, mean data, probes, calibrators, TLS switch events).
ADDITIONAL_OUTPUTS: dict[str, str] = {
    "inductionLoop": "file", "e1Detector": "file", "instantInductionLoop": "file",
    "laneAreaDetector": "file", "e2Detector": "file", "multiLaneAreaDetector": "file",
    "entryExitDetector": "file", "e3Detector": "file", "edgeData": "file", "laneData": "file",
    "edgeRelations": "file", "routeProbe": "file", "vTypeProbe": "file", "calibrator": "output",
    "timedEvent": "dest",
}
#: Attributes naming *input* files in additional files, made absolute in a redirected copy so they
#: still resolve from the original's folder (SUMO reads them relative to the file that names them).
_INPUT_FILE_ATTRS = ("href", "file", "imgFile")
_NO_FILE = {"", "nul", "NUL", "/dev/null"}


class OutputNames:
    """Unique file names in one folder for a user's outputs: the same source path always gets
    the same name (SUMO lets several detectors share one file), two sources with the same base
    name get ``name``, ``name_1``, ..."""

    def __init__(self, dest: Path):
        self.dest = Path(dest).resolve()  # the rewritten attributes are absolute paths
        self._by_src: dict[str, Path] = {}
        self._taken: set[str] = set()

    def __call__(self, src: str) -> Path:
        if src in self._by_src:
            return self._by_src[src]
        p = Path(src)
        name, k = p.name, 0
        while name in self._taken:
            k += 1
            name = f"{p.stem}_{k}{p.suffix}"
        self._taken.add(name)
        self._by_src[src] = self.dest / name
        return self._by_src[src]

    @property
    def redirected(self) -> dict[str, Path]:
        """``{source path as SUMO would have written it: new path}``."""
        return dict(self._by_src)


def redirect_additional_outputs(files, names: OutputNames) -> list[Path]:
    """The additional files to give SUMO instead of ``files`` so that every output file they
    name (:data:`ADDITIONAL_OUTPUTS`) is written at ``names(...)``: a file that names outputs is
    replaced by a copy in ``names.dest`` with those attributes rewritten (absolute) and its input
    file references made absolute; the others are kept. SUMO's ``--output-prefix`` cannot do this:
    it is prepended to the last path component of each output's path *after* SUMO made it
    absolute from the file's folder (checked with SUMO 1.28: an absolute prefix gives
    ``user//abs/prefix/x.xml``, a relative one fails for outputs in other folders). Plain XML."""
    import xml.etree.ElementTree as ET

    from ..config.sumocfg import read_xml_tree

    out: list[Path] = []
    for f in files:
        f = Path(f)
        try:
            tree = read_xml_tree(f)  # plain or gzipped; a redirected copy is written as plain XML
        except (ET.ParseError, OSError):  # unreadable: SUMO itself reports it
            out.append(f)
            continue
        base = f.parent
        changed = False
        for el in tree.getroot().iter():
            attr = ADDITIONAL_OUTPUTS.get(el.tag)
            if attr is not None and el.get(attr, "").strip() not in _NO_FILE:
                src = el.get(attr).strip()
                el.set(attr, str(names(str((base / src) if not Path(src).is_absolute() else Path(src)))))
                changed = True
        if not changed:
            out.append(f)
            continue
        for el in tree.getroot().iter():
            for a in _INPUT_FILE_ATTRS:
                if a == ADDITIONAL_OUTPUTS.get(el.tag):
                    continue
                v = el.get(a)
                if v and v.strip() not in _NO_FILE and not Path(v.strip()).is_absolute():
                    el.set(a, str(base / v.strip()))
        names.dest.mkdir(parents=True, exist_ok=True)
        plain = f.name[:-3] if f.name.endswith(".gz") else f.name
        copy = names.dest / f"redirected.{plain}"
        k = 0
        while copy in out:
            k += 1
            copy = names.dest / f"redirected{k}.{plain}"
        tree.write(copy, encoding="utf-8", xml_declaration=True)
        out.append(copy)
    return out
