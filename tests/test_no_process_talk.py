"""The project speaks of itself, never of how it was built.

Every text file of the package, the tests, the shipped scenarios and nets, ``docs/`` and the
README is searched for words about the project's making rather than its content: numbered work
periods, tracker numbers, the outcomes of checks on the code, the people who wrote or checked it.
Code and docs say what is and why; history goes in commit messages and ``CHANGELOG.md``.

Legitimate uses the patterns leave alone: ``SumoSession`` and a SUMO simulation's session object
(no number follows), a process running in a POSIX session of its own, and SUMO's own tracker
numbers (``eclipse-sumo/sumo #7496``: a ``#NN`` with "sumo" earlier on its line).

The words are spelled with a character class (``s[e]ssion``) and the probe texts are joined from
parts, so that this file states the rule without containing what it forbids.

Allow-list: :data:`ALLOWED` holds ``(path, phrase)`` pairs; a hit on a line of ``path`` that
contains ``phrase`` passes. Add one only for a fact about the outside world that happens to match
(e.g. a third party's tracker number), with a comment saying why.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SEARCHED = ("hgtp_sumo", "tests", "scenarios", "sumo_nets", "docs", "README.md")
SUFFIXES = {".py", ".md", ".yaml", ".yml", ".txt", ".toml", ".cfg", ".sh"}

#: name -> pattern (case-insensitive) of process talk.
PATTERNS: dict[str, re.Pattern[str]] = {name: re.compile(p, re.IGNORECASE) for name, p in {
    "numbered work period": r"\bs[e]ssions?[- ]\d",
    "work period of": r"\bs[e]ssions? of (?!(?:its|their) own\b)",
    "earlier work period": r"\b(?:earlier|previous|later|last|next) s[e]ssions?\b",
    "tracker number": r"\bi[s]sues?[- ]\d+",
    "the tracker item": r"\bthe i[s]sue's\b",
    "tracker reference": r"#\d{2,}\b",
    "check outcome": r"\br[e]view (?:finding|fix)",
    "builder": r"\be[n]gineers?\b",
    "checker": r"\br[e]viewers?\b",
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
                if name == "tracker reference" and _is_sumo_reference(line, m):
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
    ses, iss, rev, eng = "ses" "sion", "is" "sue", "re" "view", "engi" "neer"
    talk = (f"# added in {ses} 5\n# since earlier {ses}s\n# ({iss} 12)\n# {rev} finding 1\n"
            f"# why an {eng} would\n# the {rev}er's point\n# see #123\n# the {iss}'s metric\n")
    assert [h.split(": [")[0] for h in process_talk(probe, talk)] == [f"hgtp_sumo/probe.py:{i}" for i in range(1, 9)]
    fine = (f"from .{ses} import Sumo{ses.title()}\n# one SUMO {ses} per process\n"
            f"# the child runs in a {ses} of its own\n# eclipse-sumo/sumo #7496 is open\n"
            f"# SUMO's {iss} #7496\n# {rev} the diff\n")
    assert process_talk(probe, fine) == []
