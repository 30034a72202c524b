"""``docs/benchmarks.md``: the figures of ``hgtp-sumo bench WHAT --json FILE`` runs, one section
per benchmark with the date, commit and machine each was measured on (its ``_meta``), rendered
from a folder of those JSON files (``hgtp-sumo docs benchmarks --from DIR``)."""

from __future__ import annotations

import json
from pathlib import Path

HEADER = """# Benchmarks

Generated from `hgtp-sumo bench WHAT --json DIR/WHAT.json` files by
`hgtp-sumo docs benchmarks --from DIR`; do not edit by hand. Each section names the commit, the
date and the machine its figures were measured on; the load average says how busy the machine
was (figures in wall time rise with it). What each figure means is in the docstring of
`hgtp_sumo/bench/WHAT.py`.
"""


class BenchFileError(ValueError):
    """A benchmark JSON file that is not what ``bench --json`` writes (the message names it)."""


def read_figures(path: Path) -> tuple[dict, list[tuple[str, float, str]]]:
    """``(meta, [(name, value, unit), ...])`` of one ``bench --json`` file."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise BenchFileError(f"{path}: not a readable JSON file ({exc})") from None
    if not isinstance(data, dict):
        raise BenchFileError(f"{path}: expected a mapping of figures")
    meta = data.get("_meta", {})
    rows = []
    for name, fig in data.items():
        if name == "_meta":
            continue
        if not (isinstance(fig, dict) and "value" in fig and "unit" in fig):
            raise BenchFileError(f"{path}: {name}: expected {{value, unit}}, got {fig!r}")
        rows.append((name, fig["value"], fig["unit"]))
    return meta, rows


def _value(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def render(folder: str | Path) -> str:
    """The text of ``docs/benchmarks.md`` from every ``*.json`` in ``folder`` (sorted by name)."""
    files = sorted(Path(folder).glob("*.json"))
    if not files:
        raise BenchFileError(f"{folder}: no bench --json files (*.json) in this folder")
    lines = [HEADER]
    for path in files:
        meta, rows = read_figures(path)
        lines += [f"## {path.stem}", ""]
        if meta:
            lines += [f"`hgtp-sumo bench {path.stem}` on {meta.get('date', '?')}, commit `{meta.get('commit', '?')}`, "
                      f"{meta.get('machine', '?')} with {meta.get('cpus', '?')} cores, load average "
                      f"{meta.get('load_1min', '?')}, Python {meta.get('python', '?')}.", ""]
        lines += ["| figure | value | unit |", "|---|---:|---|"]
        lines += [f"| `{name}` | {_value(value)} | {unit} |" for name, value, unit in rows]
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"
