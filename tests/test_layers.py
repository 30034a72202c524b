"""Every import of every module of the package against the layer order of :mod:`hgtp_sumo.layers`.

Parses each file with ``ast`` (no import runs), so imports inside functions and under
``TYPE_CHECKING`` count as much as module-level ones.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from hgtp_sumo.layers import LAYERS, SUMO_LIBRARIES, SUMO_ROOMS, layer_index, room_of

PKG = Path(__file__).resolve().parents[1] / "hgtp_sumo"


def _module_name(path: Path) -> tuple[str, bool]:
    parts = list(path.relative_to(PKG.parent).with_suffix("").parts)
    is_pkg = parts[-1] == "__init__"
    if is_pkg:
        parts = parts[:-1]
    return ".".join(parts), is_pkg


def _is_module(dotted: str) -> bool:
    rel = Path(*dotted.split("."))
    return (PKG.parent / rel).with_suffix(".py").is_file() or (PKG.parent / rel / "__init__.py").is_file()


def imports_of(path: Path, source: str | None = None) -> list[tuple[str, int]]:
    """``(imported module, line)`` of every import in ``path`` (its text, or ``source``), relative
    ones resolved; ``from pkg import name`` names the submodule ``pkg.name`` when there is one."""
    mod, is_pkg = _module_name(path)
    out: list[tuple[str, int]] = []
    text = path.read_text() if source is None else source
    for node in ast.walk(ast.parse(text, filename=str(path))):
        if isinstance(node, ast.Import):
            out.extend((a.name, node.lineno) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = mod.split(".") if is_pkg else mod.split(".")[:-1]
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            subs = [f"{target}.{a.name}" for a in node.names if _is_module(f"{target}.{a.name}")]
            out.extend((s, node.lineno) for s in subs)
            if len(subs) < len(node.names):
                out.append((target, node.lineno))
    return out


MODULES = sorted(PKG.rglob("*.py"))


def test_every_room_has_a_layer():
    rooms = sorted({room_of(_module_name(p)[0]) for p in MODULES})
    listed = set().union(*(layer.rooms for layer in LAYERS))
    assert [r for r in rooms if r not in listed] == [], "rooms missing from hgtp_sumo.layers.LAYERS"
    assert len(listed) == sum(len(layer.rooms) for layer in LAYERS), "a room is listed in two layers"


def problems_of(path: Path, source: str | None = None) -> list[str]:
    """One line per import of ``path`` against the layers: the importing module, the imported one
    and the rule it breaks."""
    mod, _ = _module_name(path)
    own = layer_index(mod)
    problems = []
    for target, line in imports_of(path, source):
        top = target.split(".")[0]
        where = f"{path.relative_to(PKG.parent)}:{line}"
        if top in SUMO_LIBRARIES and room_of(mod) not in SUMO_ROOMS:
            problems.append(f"{where}: {mod} imports {target}: only {sorted(SUMO_ROOMS)} may import SUMO's "
                            f"libraries {sorted(SUMO_LIBRARIES)}")
        if top != "hgtp_sumo":
            continue
        theirs = layer_index(target)
        if theirs > own:
            problems.append(f"{where}: {mod} (layer {LAYERS[own].name!r}) imports {target} (layer "
                            f"{LAYERS[theirs].name!r}): a module imports only from its own layer or lower ones")
    return problems


def test_imports_follow_the_layers():
    problems = [p for path in MODULES for p in problems_of(path)]
    assert problems == [], "\n".join(problems)


PROBE = PKG / "safety" / "probe.py"  # never written: its source is given


@pytest.mark.parametrize("source, expected", [
    ("from ..sim.session import SumoSession\n", ("hgtp_sumo.sim.session", 1)),
    ("def f():\n    from ..policies import shield\n", ("hgtp_sumo.policies.shield", 2)),
    ("from .. import config\n", ("hgtp_sumo.config", 1)),
    ("import traci.constants as tc\n", ("traci.constants", 1)),
])
def test_imports_are_resolved_inside_functions_too(source, expected):
    assert imports_of(PROBE, source) == [expected]


def test_an_import_upwards_is_named_with_its_rule():
    (up,) = problems_of(PROBE, "def f():\n    from ..policies.base import DriverPolicy\n")
    assert "hgtp_sumo.safety.probe (layer 'safety') imports hgtp_sumo.policies.base (layer 'policies')" in up
    assert "own layer or lower" in up
    (sumo,) = problems_of(PROBE, "import libsumo\n")
    assert "only ['sim'] may import" in sumo
    assert problems_of(PROBE, "from ..road import Road\nfrom .envelope import SafetyEnvelope\n") == []
