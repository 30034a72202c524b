"""Check that the pins CI installs match what pyproject.toml declares.

Every dependency of the package and of its extras needs an exact pin (``name==version``) in the
constraints file, inside the range pyproject.toml declares. Prints one line naming the first
package that fails and exits 1; exits 0 silently when all match.

    python .ci/check_pins.py [PYPROJECT] [CONSTRAINTS]
"""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]


def read_pins(path: Path) -> dict[str, Version]:
    """``{canonical name: version}`` of the ``name==version`` lines of a constraints file."""
    pins: dict[str, Version] = {}
    for n, raw in enumerate(path.read_text().splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        req = Requirement(line)
        spec = list(req.specifier)
        if len(spec) != 1 or spec[0].operator != "==":
            raise SystemExit(f"{path}:{n}: '{line}' is not an exact pin (expected name==version)")
        pins[canonicalize_name(req.name)] = Version(spec[0].version)
    return pins


def declared(pyproject: Path) -> list[tuple[str, Requirement]]:
    """``(where, requirement)`` for every dependency and extra of the project, self-references out."""
    project = tomllib.loads(pyproject.read_text())["project"]
    me = canonicalize_name(project["name"])
    out = [("dependencies", Requirement(r)) for r in project.get("dependencies", [])]
    for extra, reqs in project.get("optional-dependencies", {}).items():
        out += [(f"optional-dependencies.{extra}", Requirement(r)) for r in reqs]
    return [(w, r) for w, r in out if canonicalize_name(r.name) != me]


def check(pyproject: Path, constraints: Path) -> str | None:
    """The first mismatch as one line, or None."""
    pins = read_pins(constraints)
    for where, req in declared(pyproject):
        name = canonicalize_name(req.name)
        if name not in pins:
            return f"{constraints.name}: {req.name} ({pyproject.name} {where}: '{req}') has no pin"
        if not req.specifier.contains(pins[name], prereleases=True):
            return (f"{constraints.name}: {req.name}=={pins[name]} is outside {pyproject.name} {where}: "
                    f"'{req}'")
    return None


if __name__ == "__main__":
    args = [Path(a) for a in sys.argv[1:]]
    pyproject = args[0] if args else ROOT / "pyproject.toml"
    constraints = args[1] if len(args) > 1 else ROOT / ".ci" / "constraints.txt"
    problem = check(pyproject, constraints)
    if problem:
        print(problem)
        sys.exit(1)
