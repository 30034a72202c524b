"""The batch's streamed table: one JSON line per finished run, appended as runs finish.

``results.jsonl`` holds the rows of ``results.csv`` (the same keys and typed values) in completion
order, each line written and flushed as its run finishes, so that the driver keeps no run's
result once its row is out, an interrupted batch leaves every finished row on disk, and the final
``results.csv`` and ``summary.json`` are made from this file alone (:func:`read_rows`, run order).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

STREAM_FILE = "results.jsonl"


class RowStream:
    """Appends rows to ``out_dir/results.jsonl``; starts the file afresh (a batch writes every
    row of its sweep, those kept from an earlier attempt included)."""

    def __init__(self, out_dir: Path) -> None:
        self.path = Path(out_dir) / STREAM_FILE
        self._fh = open(self.path, "w", encoding="utf-8")
        self.count = 0

    def add(self, row: dict[str, Any]) -> None:
        self._fh.write(json.dumps(row, separators=(",", ":")) + "\n")
        self._fh.flush()
        self.count += 1

    def close(self) -> None:
        self._fh.close()

    def __enter__(self) -> "RowStream":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def read_rows(path: Path, indices: list[int]) -> list[dict[str, Any]]:
    """The rows of the stream ``path`` for runs ``indices``, in that order (a run's last row
    wins); ``KeyError`` naming the file and the first run without a row."""
    by_index: dict[int, dict[str, Any]] = {}
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            if line.strip():
                row = json.loads(line)
                by_index[row["index"]] = row
    missing = [i for i in indices if i not in by_index]
    if missing:
        raise KeyError(f"{path}: no row for run index {missing[0]} ({len(missing)} missing)")
    return [by_index[i] for i in indices]
