"""A run's name covers what the user wrote (presets and defaults resolved, code versions), never
values the loader derives from the net: the last bits of a derived float depend on the numerical
packages installed, and a name that followed them would differ from machine to machine."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

import hgtp_sumo.config.scenario as scenario_mod
from hgtp_sumo.config import ConfigError, load_scenario, parse_scenario

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted(p for p in (ROOT / "scenarios").rglob("*.yaml") if "sweeps" not in p.parts)


def _nudge(x: float) -> float:
    """``x`` moved by one unit in its last place (away from zero)."""
    return float(np.nextafter(x, np.inf if x >= 0 else -np.inf))


def test_every_shipped_scenario_is_found():
    assert len(SHIPPED) >= 15
    assert any("edge" in p.read_text() for p in SHIPPED)  # starts in SUMO's terms are among them


def test_derived_floats_in_their_last_bits_do_not_rename_a_run(monkeypatch):
    plain = {p: load_scenario(p) for p in SHIPPED}
    names = {p: sc.run_name for p, sc in plain.items()}
    derive_start = scenario_mod._sumo_start
    derive_approach = scenario_mod._approach_start
    calls = {"start": 0, "approach": 0}

    def nudged_start(*args, **kwargs):
        calls["start"] += 1
        s, d = derive_start(*args, **kwargs)
        return _nudge(s), _nudge(d)

    def nudged_approach(*args, **kwargs):
        calls["approach"] += 1
        a = derive_approach(*args, **kwargs)
        return type(a)(edge=a.edge, lane=a.lane, pos_m=a.pos_m, s_m=_nudge(a.s_m), d_m=_nudge(a.d_m),
                       heading_rad=_nudge(a.heading_rad))

    monkeypatch.setattr(scenario_mod, "_sumo_start", nudged_start)
    monkeypatch.setattr(scenario_mod, "_approach_start", nudged_approach)
    nudged = {p: load_scenario(p) for p in SHIPPED}
    assert calls["start"] >= 2 and calls["approach"] >= 1  # the shipped set exercises both
    assert {p: sc.run_name for p, sc in nudged.items()} == names
    # ... while the derived values really did move (the scenario drives from them)
    moved = [p for p, sc in nudged.items()
             if any(v.start.s_m != plain[p].config.vehicles[i].start.s_m
                    for i, v in enumerate(sc.config.vehicles))]
    assert len(moved) >= 2


def _numeric_leaves(node: Any, path: tuple = ()) -> list[tuple]:
    if isinstance(node, dict):
        return [leaf for k, v in node.items() for leaf in _numeric_leaves(v, (*path, k))]
    if isinstance(node, list):
        return [leaf for i, v in enumerate(node) for leaf in _numeric_leaves(v, (*path, i))]
    if isinstance(node, (int, float)) and not isinstance(node, bool):
        return [path]
    return []


def _set(node: Any, path: tuple, value: Any) -> None:
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(ROOT / "scenarios")))
def test_any_user_given_value_renames_the_run(path):
    data = yaml.safe_load(path.read_text())
    base = parse_scenario(yaml.safe_load(path.read_text()), path).run_name
    leaves = _numeric_leaves(data)
    changed = 0
    for leaf in leaves:
        edited = yaml.safe_load(path.read_text())
        node = edited
        for k in leaf:
            node = node[k]
        for value in ((node + 1) if isinstance(node, int) else node * 0.9 + 0.05, max(node - 1, 0)):
            if value == node:
                continue
            _set(edited, leaf, value)
            try:
                other = parse_scenario(edited, path).run_name
            except ConfigError:
                continue  # not a valid scenario: the loader refuses it (tested elsewhere)
            assert other != base, f"{'.'.join(map(str, leaf))}: {node!r} -> {value!r} kept the name {base}"
            changed += 1
            break
    assert changed >= max(1, len(leaves) // 2), f"only {changed} of {len(leaves)} edits were valid scenarios"


@pytest.mark.parametrize("path", [p for p in SHIPPED if "edge:" in p.read_text() and "start" in p.read_text()],
                         ids=lambda p: p.stem)
def test_the_resolved_config_of_a_sumo_start_loads_back_to_the_same_name(path, tmp_path):
    sc = load_scenario(path)
    (tmp_path / "config.resolved.yaml").write_text(sc.resolved_yaml())
    again = load_scenario(tmp_path / "config.resolved.yaml")
    assert again.run_name == sc.run_name
    assert again.config == sc.config
