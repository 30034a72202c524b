"""``hgtp-sumo bench realworld``: takeovers with default settings on a corpus of real-world
motorway configurations, each against SUMO's own driver for the same vehicle.

The corpus (:data:`CORPUS`): the repository's two OSM-like nets with their demand
(``sumo_nets/osm_exit_entry.sumocfg``: 3.2 m lanes, an exit, an entry whose acceleration lane
ends, lane indices that shift; ``sumo_nets/osm_lane_drop.sumocfg``: an on-ramp, a lane dropped on
the left, an off-ramp, a bus lane) and SUMO's own examples from the eclipse-sumo wheel's
``tools/game`` (``ramp.sumocfg``: a motorway with an off-ramp and an on-ramp, 0.2 s steps;
``A10KW.sumocfg``: an OSM import of the A10 interchange with its own demand, 0.5 s steps). Each
configuration is copied into a temporary folder with its own step length and its ``end`` cut to
the net's :attr:`Net.end_s` (nothing else changed). On each net a through, an exit and an entry
vehicle are taken over (on A10KW a through and two entry vehicles: its exit routes run on into the
city, where SUMO's own driver does not arrive before 300 s), one after the other, with the default controller (plots off) and
``--compare`` semantics (:func:`hgtp_sumo.takeover.sample.run_takeovers`: each takeover and SUMO's
own driver for its vehicle in their own child processes).

Per net ``<net>_``:

- ``takeovers``, ``takeovers_ok``: takeovers run, and those that reached their handback point
  with no collision (the trip judgement, :mod:`hgtp_sumo.metrics.trip`);
- ``trip_time_ratio_vs_sumo_median`` / ``_max``: the takeover's trip time over SUMO's own
  driver's for the same vehicle (targets <= 1.00 and <= 1.10);
- ``envelope_rate``: share of the controlled steps at which the safety envelope replaced the
  command (target <= 0.10);
- ``hard_braking_caused``, ``stalls``, ``collisions``, ``offroad``, ``left_route`` (targets 0).

The rows of each net (one per takeover, with the reason of a failed one) are printed above its
figures.
"""

from __future__ import annotations

import re
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

from . import Figure

REPO_NETS = Path(__file__).resolve().parents[1] / "_shipped" / "sumo_nets"


@dataclass(frozen=True, slots=True)
class Net:
    """One configuration of the corpus: ``source`` is ``"repo"`` (``sumo_nets/``) or ``"game"``
    (the wheel's ``tools/game``); ``files`` the folders or files copied beside the
    ``.sumocfg``; ``egos`` the vehicles taken over (a through, an exit and an entry vehicle)."""

    name: str
    source: str
    sumocfg: str
    files: tuple[str, ...]
    end_s: float
    egos: tuple[str, ...]


CORPUS = (
    Net("osm_exit_entry", "repo", "osm_exit_entry.sumocfg", ("osm_exit_entry.net.xml", "osm_exit_entry.rou.xml"),
        130.0, ("through.5", "exit.2", "entry.2")),
    Net("osm_lane_drop", "repo", "osm_lane_drop.sumocfg", ("osm_lane_drop.net.xml", "osm_lane_drop.rou.xml"),
        170.0, ("through.5", "exit.2", "entry.2", "entry_exit.1")),
    Net("ramp", "game", "ramp.sumocfg", ("ramp", "input_additional.add.xml"), 150.0,
        ("highway1.30", "offramp.6", "onramp.8")),
    Net("A10KW", "game", "A10KW.sumocfg", ("A10KW", "input_additional.add.xml"), 150.0,
        ("veh_mw58", "veh12", "veh25")),
)

#: Each takeover (and each run of SUMO's own driver) is stopped after this wall time [s].
TIMEOUT_S = 300.0
#: Per-net figures, in the order printed (summary keys of :func:`hgtp_sumo.takeover.sample.summarise`).
FIGURES = (("takeovers", "takeovers"), ("takeovers_ok", "takeovers"), ("trip_time_ratio_vs_sumo_median", "x"),
           ("trip_time_ratio_vs_sumo_max", "x"), ("envelope_rate", "fraction"),
           ("hard_braking_caused", "cars"), ("stalls", "takeovers"), ("collisions", "takeovers"),
           ("offroad", "takeovers"), ("left_route", "takeovers"))


def copy_config(net: Net, folder: Path) -> Path:
    """A copy of ``net``'s configuration in ``folder`` with its ``end`` cut to ``net.end_s``."""
    if net.source == "repo":
        src = REPO_NETS
    else:
        import sumo as wheel  # the eclipse-sumo wheel

        src = Path(wheel.SUMO_HOME) / "tools" / "game"
    folder.mkdir(parents=True, exist_ok=True)
    for name in net.files:
        if (src / name).is_dir():
            shutil.copytree(src / name, folder / name, dirs_exist_ok=True)
        else:
            shutil.copy(src / name, folder / name)
    text = (src / net.sumocfg).read_text(encoding="utf-8")
    text, n = re.subn(r'<end value="[^"]*"/>', f'<end value="{net.end_s:g}"/>', text)
    if n == 0:
        text = text.replace("<time>", f'<time>\n        <end value="{net.end_s:g}"/>', 1)
    text = re.sub(r'<verbose value="[^"]*"/>', '<verbose value="false"/>', text)
    text = re.sub(r'<duration-log.statistics value="[^"]*"/>', "", text)
    path = folder / net.sumocfg
    path.write_text(text, encoding="utf-8")
    return path


def run(args) -> list[Figure]:
    """Run the corpus and return the figures (module docstring)."""
    from ..config.controller import load_controller
    from ..takeover.sample import run_takeovers, table_lines

    ctl = load_controller(None, ["outputs.plot=false"])
    figures: list[Figure] = []
    with tempfile.TemporaryDirectory(prefix="hgtp_bench_realworld_") as tmp:
        for net in CORPUS:
            cfg = copy_config(net, Path(tmp) / net.name)
            rows, summary, _ = run_takeovers(cfg, ctl, list(net.egos), Path(tmp) / "runs", compare=True,
                                             timeout_s=TIMEOUT_S)
            for line in table_lines(rows, summary, net.name)[:2 + len(rows)]:
                print(line, flush=True)
            for row in rows:
                if row.get("trip") != "ok":
                    print(f"{net.name} {row['ego']}: {row.get('trip')} {row.get('detail', '')}", flush=True)
            for key, unit in FIGURES:
                v = summary.get(key)
                figures.append(Figure(f"{net.name}_{key}", float("nan") if v is None else v, unit))
    return figures
