"""The bad-input corpus: every file in tests/data/bad_scenarios is rejected before SUMO starts.

Each file's first line is ``# expect: <substring of the one-line error>``. The whole corpus is
checked in one child process, which also proves that validation never imports libsumo (so SUMO
cannot have been started) and that nothing crashed the interpreter (a truncated net would SIGSEGV
libsumo).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

CORPUS = Path(__file__).resolve().parents[1] / "data" / "bad_scenarios"
FILES = sorted(CORPUS.glob("*.yaml"))

_CHILD = r"""
import json, sys
from hgtp_sumo.config import ConfigError, load_scenario
out = {}
for path in sys.argv[1:]:
    try:
        load_scenario(path)
    except ConfigError as exc:
        out[path] = {"error": str(exc), "source": exc.source, "key": exc.key}
    else:
        out[path] = {"error": None}
out["__libsumo_imported__"] = "libsumo" in sys.modules or "traci" in sys.modules
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def verdicts() -> dict:
    proc = subprocess.run(
        [sys.executable, "-c", _CHILD, *map(str, FILES)], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def test_corpus_is_large_enough():
    assert len(FILES) >= 30


def test_validation_never_imports_sumo(verdicts):
    assert verdicts["__libsumo_imported__"] is False


@pytest.mark.parametrize("path", FILES, ids=[f.stem for f in FILES])
def test_rejected_with_expected_message(path: Path, verdicts):
    expect = path.read_text().splitlines()[0].removeprefix("# expect:").strip() if path.stat().st_size else ""
    if not expect:  # the empty file carries its expectation in the test instead
        expect = "file is empty"
    got = verdicts[str(path)]["error"]
    assert got is not None, f"{path.name} was accepted"
    assert got.startswith(str(path)), f"error does not name the file: {got}"
    assert expect in got, f"{path.name}: expected {expect!r} in {got!r}"
    assert "\n" not in got, "errors are one line"
