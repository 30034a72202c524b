"""Benchmarks behind ``hgtp-sumo bench WHAT``: each module has ``run(args) -> list[Figure]``.

Figures are printed one per line as ``name: value unit`` and, with ``--json FILE``, written as
``{"name": {"value": v, "unit": u}, ..., "_meta": {date, commit, machine, cpus, load_1min, ...}}``
(:func:`hgtp_sumo.provenance.provenance`), which ``hgtp-sumo docs benchmarks`` turns into
``docs/benchmarks.md``. Benchmarks measure; tests check correctness.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True, slots=True)
class Figure:
    name: str
    value: float
    unit: str

    def line(self) -> str:
        v = self.value
        text = f"{v:.4g}" if isinstance(v, float) else f"{v}"  # (4 significant digits: 6.359e+08)
        return f"{self.name}: {text} {self.unit}"


def report(figures: list[Figure], json_path: str | None) -> None:
    """Print each figure on its own line and, if asked, write them as JSON atomically."""
    for fig in figures:
        print(fig.line(), flush=True)
    if json_path:
        from ..provenance import provenance

        data = {f.name: {"value": f.value, "unit": f.unit} for f in figures}
        data["_meta"] = provenance()
        path = Path(json_path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            json.dump(data, fh, indent=2)
        os.replace(tmp, path)
