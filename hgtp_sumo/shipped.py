"""The files the package ships with it: SUMO nets, scenarios and sweeps, the benchmark scenarios.

They live in the repository's top-level ``scenarios/`` and ``sumo_nets/`` folders, which
``hgtp_sumo/_shipped/`` links to; a built wheel holds copies at the same place, so one path serves
a checkout, an editable install and an installed package alike. A scenario's relative
``road.net`` (``../sumo_nets/...``) resolves the same way in all three.

Shipped scenarios are named by their path below ``scenarios/`` without ``.yaml``
(``overtaking``, ``safety/cut_in``, ``sweeps/robustness``); a name's last part alone
(``cut_in``) works where it is unique.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from pathlib import Path

import yaml

#: Folder holding ``scenarios/`` and ``sumo_nets/``.
ROOT = Path(__file__).resolve().parent / "_shipped"
SCENARIOS = ROOT / "scenarios"
NETS = ROOT / "sumo_nets"


class UnknownScenario(LookupError):
    """A name that is neither an existing path nor a shipped scenario; the message lists the
    closest shipped names."""


@dataclass(frozen=True)
class Shipped:
    """One shipped file: ``name`` (path below ``scenarios/`` without suffix), ``path``,
    ``kind`` (``"scenario"`` or ``"sweep"``), ``description`` (the first sentence of its
    ``description:``, at most 100 characters)."""

    name: str
    path: Path
    kind: str
    description: str


def catalogue() -> list[Shipped]:
    """Every shipped scenario and sweep, sorted by name."""
    out = []
    for path in sorted(SCENARIOS.rglob("*.yaml")):
        rel = path.relative_to(SCENARIOS).with_suffix("")
        name = rel.as_posix()
        kind = "sweep" if rel.parts[0] == "sweeps" else "scenario"
        try:
            data = yaml.safe_load(path.read_text()) or {}
        except yaml.YAMLError:
            data = {}
        text = " ".join(str(data.get("description", "")).split()) if isinstance(data, dict) else ""
        out.append(Shipped(name=name, path=path, kind=kind, description=_first_sentence(text)))
    return out


def _first_sentence(text: str, limit: int = 100) -> str:
    """The first sentence of ``text``, cut at a word to at most ``limit`` characters."""
    head = text.split(". ", 1)[0].rstrip(".")
    head = head + "." if head else ""
    if len(head) <= limit:
        return head
    return head[: limit - 1].rsplit(" ", 1)[0] + "…"


def resolve(name_or_path: str | Path, kind: str | None = None) -> Path:
    """The file ``name_or_path`` means: an existing path wins; else a shipped name (of ``kind``,
    if given). Raises :class:`UnknownScenario` naming the closest shipped names."""
    path = Path(name_or_path).expanduser()
    if path.exists():
        return path
    text = str(name_or_path).removesuffix(".yaml")
    items = [s for s in catalogue() if kind is None or s.kind == kind]
    for s in items:
        if s.name == text:
            return s.path
    by_stem = [s for s in items if s.name.rsplit("/", 1)[-1] == text]
    if len(by_stem) == 1:
        return by_stem[0].path
    names = [s.name for s in items]
    close = by_stem and [s.name for s in by_stem] or difflib.get_close_matches(text, names, n=4, cutoff=0.4)
    what = {"sweep": "shipped sweep", "scenario": "shipped scenario"}.get(kind or "", "shipped scenario or sweep")
    if path.is_absolute() or path.suffix in (".yaml", ".yml"):  # meant as a file
        hint = f" (shipped names close to it: {', '.join(close)})" if close else ""
        raise UnknownScenario(f"{name_or_path}: file not found{hint}")
    hint = f"closest: {', '.join(close)}" if close else "list them with: hgtp-sumo scenarios"
    raise UnknownScenario(f"{name_or_path}: no such file and no {what} of that name ({hint})")
