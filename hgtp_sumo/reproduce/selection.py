"""Which of the authors' runs to re-run: ``--ids ID,ID`` and ``--config NAME`` of
``hgtp-sumo reproduce --authors-runs``.

A run is named by its ``id`` (``<study>/<folder>``), its folder alone (when unique) or its
``short_id`` (``<scenario>/<config>/<human>``); a configuration by its ``config_name`` (e.g.
``hierarchical_4d/max_speed_prev_steer``) or by a planner type (``tactical_long``: all of its
configurations). An unknown name raises :class:`SelectionError` with one line naming the close
valid names. Pure; no SUMO.
"""

from __future__ import annotations

import difflib
from typing import Iterable, Sequence

from .authors_data import AuthorsRun


class SelectionError(ValueError):
    """An ``--ids`` / ``--config`` value that names no run (one line, with close valid names)."""


def _close(word: str, names: Iterable[str], n: int = 4) -> list[str]:
    names = list(dict.fromkeys(names))
    close = difflib.get_close_matches(word, names, n=n, cutoff=0.5)
    if not close:  # a fragment of a long id: names containing it
        close = [x for x in names if word and word in x][:n]
    return close


def split_ids(text: str) -> list[str]:
    """``"A,B, C"`` -> ``["A", "B", "C"]`` (empty parts dropped)."""
    return [p.strip() for p in text.split(",") if p.strip()]


def select(runs: Sequence[AuthorsRun], ids: Iterable[str] | None = None,
           config: str | None = None) -> tuple[AuthorsRun, ...]:
    """The runs named by ``ids`` (in the order given, each once) and, with ``config``, those of
    that configuration or planner type (in file order); neither: all ``runs``. Raises
    :class:`SelectionError` for a name that matches nothing."""
    by_name: dict[str, AuthorsRun] = {}
    folders: dict[str, list[AuthorsRun]] = {}
    for r in runs:
        by_name[r.id] = r
        by_name[r.short_id] = r
        folders.setdefault(r.id.split("/", 1)[-1], []).append(r)
    for f, rs in folders.items():
        if len(rs) == 1:
            by_name.setdefault(f, rs[0])
    out: list[AuthorsRun] = []
    seen: set[str] = set()

    def add(r: AuthorsRun) -> None:
        if r.id not in seen:
            seen.add(r.id)
            out.append(r)

    if ids is not None:
        for i in ids:
            r = by_name.get(i)
            if r is None:
                close = _close(i, [x.id for x in runs] + [x.short_id for x in runs])
                hint = f"; close: {', '.join(close)}" if close else ""
                raise SelectionError(f"--ids: no authors' run {i!r}{hint}")
            add(r)
    if config is not None:
        picked = [r for r in runs if r.config_name == config or r.planner == config]
        if not picked:
            names = sorted({r.config_name for r in runs}) + sorted({r.planner for r in runs})
            close = _close(config, names)
            hint = f"; close: {', '.join(close)}" if close else ""
            raise SelectionError(f"--config: no configuration {config!r}{hint}")
        for r in picked:
            add(r)
    if ids is None and config is None:
        return tuple(runs)
    return tuple(out)
