"""``hgtp-sumo takeovers FILE``: a takeover sweep (:mod:`hgtp_sumo.config.takeover_sweep`) as one
batch -- every configuration's selected vehicles taken over, each beside SUMO's own driver.

Each configuration's takeovers run as one :func:`hgtp_sumo.takeover.sample.run_takeovers` batch
(``workers`` at a time, local or Ray, resumable), into ``out_root/``; each writes its table
(``sample-<config>.csv``, ``.json``). Over them, ``takeovers-<name>.json`` holds one summary per
net (keyed by the configuration) and the totals; the same figures print as ``name: value`` lines.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..runner.run_folder import write_text_atomic
from .sample import run_takeovers, summarise, table_lines


def run_sweep(sweep, out_root: str | Path, *, workers: int = 1, backend: str = "local",
              ray_address: str | None = None) -> tuple[dict[str, Any], Path]:
    """Run ``sweep`` (a loaded :class:`~hgtp_sumo.config.takeover_sweep.TakeoverSweep`); returns
    ``{"nets": {sumocfg: summary}, "total": summary}`` and the ``.json`` written. Prints each
    net's table as it finishes."""
    out = Path(out_root).resolve()
    nets: dict[str, Any] = {}
    every_row: list[dict[str, Any]] = []
    for sumocfg, egos in sweep.egos.items():
        rows, summary, _ = run_takeovers(sumocfg, sweep.controller, list(egos), out, compare=sweep.config.compare,
                                         timeout_s=sweep.config.timeout_s, workers=workers, backend=backend,
                                         ray_address=ray_address)
        for line in table_lines(rows, summary, str(sumocfg)):
            print(line, flush=True)
        nets[str(sumocfg)] = summary
        every_row += rows
    result = {"sweep": str(sweep.path), "nets": nets, "total": summarise(every_row)}
    path = out / f"takeovers-{sweep.config.name}.json"
    write_text_atomic(path, json.dumps(result, indent=2) + "\n")
    return result, path
