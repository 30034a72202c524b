"""Content-addressed cache of solved value tables on disk.

A table for ``config`` lives at ``<cache_dir>/strategic_<dim>d_<config.content_hash()>.npz``. The
cache directory is the argument, else ``$HGTP_SUMO_CACHE``, else ``$XDG_CACHE_HOME/hgtp_sumo``, else
``~/.cache/hgtp_sumo``. A file is used only if it loads cleanly and its embedded config equals
``config`` (so a table built for other settings is never returned); otherwise the table is solved
again and written through a temporary file and an atomic rename, so two processes building the
same table at once both end with a complete file (the last rename wins; both are identical).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from ..config.strategic import StrategicConfig
from .table import TableError, ValueTable


def default_cache_dir() -> Path:
    """``$HGTP_SUMO_CACHE``, else ``$XDG_CACHE_HOME/hgtp_sumo``, else ``~/.cache/hgtp_sumo``."""
    env = os.environ.get("HGTP_SUMO_CACHE")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    if xdg:
        return Path(xdg) / "hgtp_sumo"
    return Path.home() / ".cache" / "hgtp_sumo"


def table_path(config: StrategicConfig, cache_dir: Path | None = None) -> Path:
    """Where the table of ``config`` is (or would be) cached."""
    root = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    return root / f"strategic_{config.dim}d_{config.content_hash()}.npz"


@dataclass(frozen=True)
class CacheResult:
    """What :func:`lookup_or_build` did: the table, its file and whether it was (re)built."""

    table: ValueTable
    path: Path
    built: bool
    reason: str  # "hit", "miss", or why an existing file was rejected


def lookup_or_build(config: StrategicConfig, cache_dir: Path | None = None) -> CacheResult:
    """Like :func:`get_or_build`, also reporting the path and whether the table was solved."""
    path = table_path(config, cache_dir)
    reason = "miss"
    if path.exists():
        try:
            table = ValueTable.load(path)
        except (TableError, OSError) as exc:
            reason = f"rejected: {exc}"
        else:
            if table.config == config and table.content_hash == config.content_hash():
                return CacheResult(table, path, False, "hit")
            reason = "rejected: the file holds a table for other settings"
    from .solve import solve  # imported here: a cache hit needs no kernels

    table = solve(config)
    table.save(path)
    return CacheResult(table, path, True, reason)


def get_or_build(config: StrategicConfig, cache_dir: Path | None = None) -> ValueTable:
    """The value table of ``config``: loaded from the cache, or solved and cached on a miss.

    Rebuilds when the file is missing, corrupt, partial or made for other settings.
    """
    return lookup_or_build(config, cache_dir).table


def get_or_build_many(configs, cache_dir: Path | None = None, workers: int | None = None) -> list[ValueTable]:
    """The value tables of several ``configs`` (in their order), the missing ones solved in
    parallel: ``workers`` Python threads (default: one per missing table, at most the CPU count)
    each run :func:`lookup_or_build`. The solver's kernels release the GIL and already split each
    backward step over every core, so on a small machine the gain is the overlap of one table's
    set-up (numpy) with another's kernels; identical configs are built once."""
    from concurrent.futures import ThreadPoolExecutor

    configs = list(configs)
    unique: dict[str, StrategicConfig] = {}
    for c in configs:
        unique.setdefault(c.content_hash(), c)
    missing = [c for c in unique.values() if not table_path(c, cache_dir).exists()]
    n = workers if workers is not None else min(len(missing), os.cpu_count() or 1)
    tables: dict[str, ValueTable] = {}
    if missing and n > 1:
        with ThreadPoolExecutor(max_workers=n, thread_name_prefix="hgtp-tables") as pool:
            for c, res in zip(missing, pool.map(lambda c: lookup_or_build(c, cache_dir), missing)):
                tables[c.content_hash()] = res.table
    for h, c in unique.items():
        if h not in tables:
            tables[h] = lookup_or_build(c, cache_dir).table
    return [tables[c.content_hash()] for c in configs]
