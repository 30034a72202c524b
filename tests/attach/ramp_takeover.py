"""A takeover on SUMO's own ramp example (eclipse-sumo wheel, ``tools/game/ramp.sumocfg``, its
own demand and 0.2 s step), copied as the realworld benchmark copies it but with its end cut, run
by ``hgtp-sumo attach`` with default settings (plots off) in a process of its own: a run that ends
with the simulation leaves libsumo unfit for another in the same process."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hgtp_sumo.bench.realworld import CORPUS, Net, copy_config
from hgtp_sumo.runner.run_folder import load_episode

RAMP = next(net for net in CORPUS if net.name == "ramp")
#: The route of the example's on-ramp vehicles (``onramp.*``), from the ramp to the motorway's end.
ONRAMP_ROUTE = "gneE15 gneE17 gneE18 gneE13 gneE14 gneE7 gneE8 gneE11".split()


@dataclass(frozen=True)
class RampRun:
    """A takeover's run ``folder``, its ``trip`` judgement (metrics.json) and its episode ``log``."""

    folder: Path
    trip: dict[str, Any]
    log: Any


def attach_on_ramp(tmp_path: Path, ego: str, end_s: float, *options: str) -> RampRun:
    """``ego`` taken over on the ramp example cut to ``end_s`` [s]; ``options`` are more
    ``attach`` arguments (``--compare``). The copied configuration is in ``tmp_path / "ramp"``."""
    cfg = copy_config(Net(RAMP.name, RAMP.source, RAMP.sumocfg, RAMP.files, end_s, (ego,)), tmp_path / "ramp")
    proc = subprocess.run([sys.executable, "-m", "hgtp_sumo", "attach", str(cfg), "--ego", ego, *options,
                           "--out", str(tmp_path / "out"), "--set", "outputs.plot=false"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    folder = Path(next(ln.split(": ", 1)[1] for ln in proc.stdout.splitlines() if ln.startswith("folder: ")))
    trip = json.loads((folder / "metrics.json").read_text())["trip"]
    return RampRun(folder, trip, load_episode(folder / "episode.npz"))
