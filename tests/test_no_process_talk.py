"""The project speaks of itself, never of how it was built.

Every text file of the package, the tests, the shipped scenarios and nets, ``docs/`` and the
README is searched for words about the project's making rather than its content: numbered work
sessions, numbered issues, review findings, engineers and reviewers. Code and docs say what is and
why; history goes in commit messages and ``CHANGELOG.md``.

Legitimate uses the patterns leave alone: ``SumoSession`` and a SUMO simulation *session*
(no number follows), a process running "in a session of its own" (POSIX sessions), and
SUMO's issue numbers (``eclipse-sumo/sumo #7496``: a ``#NN`` with "sumo" earlier on its line).

Allow-list: :data:`ALLOWED` holds ``(path, phrase)`` pairs; a hit on a line of ``path`` that
contains ``phrase`` passes. Add one only for a fact about the outside world that happens to match
(e.g. a third party's issue number), with a comment saying why.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SEARCHED = ("hgtp_sumo", "tests", "scenarios", "sumo_nets", "docs", "README.md")
SUFFIXES = {".py", ".md", ".yaml", ".yml", ".txt", ".toml", ".cfg", ".sh"}

#: name -> pattern (case-insensitive) of process talk.
PATTERNS: dict[str, re.Pattern[str]] = {name: re.compile(p, re.IGNORECASE) for name, p in {
    "numbered session": r"\bsessions?[- ]\d",
    "session of work": r"\bsessions? of (?!(?:its|their) own\b)",
    "earlier session": r"\b(?:earlier|previous|later|last|next) sessions?\b",
    "numbered issue": r"\bissues?[- ]\d+",
    "the issue": r"\bthe issue's\b",
    "issue reference": r"#\d{2,}\b",
    "review finding": r"\breview (?:finding|fix)",
    "engineer": r"\bengineers?\b",
    "reviewer": r"\breviewers?\b",
}.items()}

#: (path relative to the repository, phrase on the line) pairs that may match a pattern.
ALLOWED: frozenset[tuple[str, str]] = frozenset()


def _files() -> list[Path]:
    out = []
    for name in SEARCHED:
        top = ROOT / name
        paths = [top] if top.is_file() else sorted(p for p in top.rglob("*") if p.is_file())
        out.extend(p for p in paths if p.suffix in SUFFIXES and p != Path(__file__).resolve())
    return out


def _is_sumo_reference(line: str, match: re.Match[str]) -> bool:
    return "sumo" in line[: match.start()].lower()


def process_talk(path: Path, text: str) -> list[str]:
    """``file:line: [pattern] line`` for every hit in ``text`` (the content of ``path``)."""
    rel = path.relative_to(ROOT).as_posix()
    hits = []
    for no, line in enumerate(text.splitlines(), 1):
        for name, pattern in PATTERNS.items():
            for m in pattern.finditer(line):
                if name == "issue reference" and _is_sumo_reference(line, m):
                    continue
                if any(rel == p and phrase in line for p, phrase in ALLOWED):
                    continue
                hits.append(f"{rel}:{no}: [{name}] {line.strip()}")
    return hits


def test_no_process_talk():
    hits = [h for p in _files() for h in process_talk(p, p.read_text(errors="replace"))]
    assert hits == [], "process talk (say what the code is and why):\n" + "\n".join(hits)


def test_the_patterns_find_process_talk_and_leave_sumo_alone():
    probe = ROOT / "hgtp_sumo" / "probe.py"  # never written: its text is given
    talk = ("# added in session 5\n# since earlier sessions\n# (issue 12)\n# review finding 1\n"
            "# why an engineer would\n# the reviewer's point\n# see #123\n# the issue's metric\n")
    assert [h.split(": [")[0] for h in process_talk(probe, talk)] == [f"hgtp_sumo/probe.py:{i}" for i in range(1, 9)]
    fine = ("from .session import SumoSession\n# one SUMO session per process\n"
            "# the child runs in a session of its own\n# eclipse-sumo/sumo #7496 is open\n"
            "# SUMO's issue #7496\n# review the diff\n")
    assert process_talk(probe, fine) == []
