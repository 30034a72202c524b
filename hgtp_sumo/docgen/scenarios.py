"""``docs/scenarios.md``: the reference of the scenario, sweep and controller files, rendered from
their JSON schemas (:mod:`hgtp_sumo.config.schema`): one section per settings class (its
docstring, then a table of its keys with type, default and limits)."""

from __future__ import annotations

import json
from typing import Any

from ..config.schema import KINDS, json_schema

HEADER = """# Scenario, sweep and controller files

Generated from the pydantic models that validate these files; do not edit by hand. Regenerate
with `hgtp-sumo docs scenarios` (a test fails when this page is stale). The same schemas as JSON,
for an editor's completion and checks: `hgtp-sumo schema scenario|sweep|controller`.

Units are SI and named in the key (`_m`, `_s`, `_mps`, `_mps2`, `_rad`). A key that is not listed
is an error, reported with the file, the dotted key and what was expected, before SUMO starts.
"""


def _type(node: dict[str, Any]) -> str:
    """A short type text of a schema node."""
    if "$ref" in node:
        name = node["$ref"].rsplit("/", 1)[-1]
        return f"[{name}](#{name.lower()})"
    if "const" in node:
        return f"`{json.dumps(node['const'])}`"
    if "enum" in node:
        return " or ".join(f"`{json.dumps(v)}`" for v in node["enum"])
    for key in ("anyOf", "oneOf"):
        if key in node:
            return " or ".join(dict.fromkeys(_type(n) for n in node[key]))
    t = node.get("type")
    if t == "array":
        items = node.get("items") or (node.get("prefixItems") and {"anyOf": node["prefixItems"]})
        return f"list of {_type(items)}" if items else "list"
    if t == "object":
        extra = node.get("additionalProperties")
        return f"map of {_type(extra)}" if isinstance(extra, dict) else "mapping"
    return {"number": "number", "integer": "integer", "string": "text", "boolean": "true/false",
            "null": "none"}.get(t, t or "any")


def _limits(node: dict[str, Any]) -> str:
    out = []
    for key, sym in (("minimum", ">="), ("exclusiveMinimum", ">"), ("maximum", "<="), ("exclusiveMaximum", "<"),
                     ("minLength", "length >="), ("maxLength", "length <="), ("minItems", "items >="),
                     ("maxItems", "items <="), ("pattern", "matches")):
        if key in node:
            out.append(f"{sym} `{node[key]}`" if key == "pattern" else f"{sym} {node[key]}")
    for sub in node.get("anyOf", []):
        lim = _limits(sub)
        if lim:
            out.append(lim)
    return ", ".join(out)


def _default(node: dict[str, Any], required: bool) -> str:
    if required:
        return "required"
    if "default" not in node:
        return ""
    text = json.dumps(node["default"])
    return f"`{text}`" if len(text) <= 60 else "(see the model)"


def _cell(text: str) -> str:
    return " ".join(text.split()).replace("|", "\\|")


def _section(name: str, node: dict[str, Any], level: str) -> list[str]:
    lines = [f"{level} {name}", ""]
    if node.get("description"):
        lines += [node["description"].strip(), ""]
    props = node.get("properties", {})
    if props:
        required = set(node.get("required", []))
        lines += ["| key | type | default | limits |", "|---|---|---|---|"]
        for key, sub in props.items():
            lines.append(f"| `{key}` | {_cell(_type(sub))} | {_cell(_default(sub, key in required))} | "
                         f"{_cell(_limits(sub))} |")
        lines.append("")
    return lines


def render() -> str:
    """The text of ``docs/scenarios.md``."""
    lines = [HEADER]
    seen: set[str] = set()
    for kind, (_, cls, what) in KINDS.items():
        schema = json_schema(kind)
        lines += [f"## {kind} file: {cls}", "", f"The top level of {what}.", ""]
        lines += _section(cls, schema, "###")[2:]
        for name in sorted(schema.get("$defs", {})):
            if name in seen:
                continue
            seen.add(name)
            lines += _section(name, schema["$defs"][name], "###")
    return "\n".join(lines).rstrip() + "\n"
