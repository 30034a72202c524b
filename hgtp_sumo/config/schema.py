"""The JSON schemas of the files a user writes (scenario, sweep, controller settings), taken from
the pydantic models that validate them, so an editor can complete and check those files and the
reference in ``docs/scenarios.md`` is generated from the same source (``hgtp-sumo docs``)."""

from __future__ import annotations

import json
from typing import Any

#: The user-written file kinds, by name: (model's module, model's class, what the file is).
KINDS: dict[str, tuple[str, str, str]] = {
    "scenario": ("hgtp_sumo.config.scenario", "ScenarioConfig", "a scenario (`hgtp-sumo run FILE`)"),
    "sweep": ("hgtp_sumo.config.sweep", "SweepConfig", "a sweep of scenarios (`hgtp-sumo batch FILE`)"),
    "controller": ("hgtp_sumo.config.controller", "ControllerConfig",
                   "the controller settings of a takeover (`hgtp-sumo attach CFG --config FILE`)"),
}


def json_schema(kind: str) -> dict[str, Any]:
    """The JSON schema (draft 2020-12, as pydantic writes it) of the file ``kind`` (a key of
    :data:`KINDS`), with its ``$schema`` and ``title``. ``KeyError`` for another kind."""
    import importlib

    module, cls, what = KINDS[kind]
    model = getattr(importlib.import_module(module), cls)
    schema = model.model_json_schema()
    _allow_presets(schema)
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": f"hgtp_sumo {kind}",
            "$comment": f"hgtp_sumo: {what}", **{k: v for k, v in schema.items() if k != "title"}}


def dumps(kind: str) -> str:
    """:func:`json_schema` as indented JSON text."""
    return json.dumps(json_schema(kind), indent=2, sort_keys=False) + "\n"


def _subclasses(cls: type) -> list[type]:
    out = []
    for sub in cls.__subclasses__():
        out += [sub, *_subclasses(sub)]
    return out


def _refs(node: Any) -> set[str]:
    if isinstance(node, dict):
        found = {node["$ref"].rsplit("/", 1)[-1]} if "$ref" in node else set()
        return found.union(*(_refs(v) for v in node.values())) if node else found
    if isinstance(node, list):
        return set().union(*(_refs(v) for v in node)) if node else set()
    return set()


def _allow_presets(schema: dict[str, Any]) -> None:
    """Sections with named presets accept ``{preset: NAME, key: value, ...}`` (the loader merges
    the keys into the preset): such a section gets a ``preset`` key naming its presets, and it
    and every section inside it lose their required keys (a preset fills them)."""
    from .base import PresetConfig

    defs = schema.get("$defs", {})
    presets = {c.__name__: c for c in _subclasses(PresetConfig) if c.__name__ in defs}
    inside: set[str] = set()
    todo = list(presets)
    while todo:
        name = todo.pop()
        if name in inside:
            continue
        inside.add(name)
        todo += [r for r in _refs(defs[name]) if r in defs]
    for name in inside:
        defs[name].pop("required", None)
    for name, cls in presets.items():
        defs[name].setdefault("properties", {})["preset"] = {
            "enum": sorted(cls.presets()), "description": "start from this named preset; the other keys override it"}
