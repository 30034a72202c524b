"""Strict configuration primitives: the base model, YAML reading, overrides, errors, hashing.

Every schema model derives from :class:`Strict`: unknown keys, wrong types (no silent coercion of
``"3"`` to 3 or ``true`` to 1), NaN/inf and out-of-range values are errors. Errors are reported as
:class:`ConfigError` naming the file and the dotted key path (``humans.0.start.speed_mps``) with
what was expected, so they can be shown to a user as one line.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Annotated, Any, Callable, Mapping, TypeVar

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError


class Strict(BaseModel):
    """Frozen, strict pydantic model: the base of every config section."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


_T = TypeVar("_T")

#: An immutable sequence field that accepts a YAML list (strict mode alone would demand a tuple);
#: the items stay strictly validated.
Seq = Annotated[tuple[_T, ...], Field(strict=False)]


class ConfigError(ValueError):
    """A user-facing configuration error: ``<file>: <dotted.key>: <message>``."""

    def __init__(self, source: str | Path | None, key: str, message: str):
        self.source = str(source) if source is not None else "<config>"
        self.key = key
        self.message = message
        where = f"{self.source}: {key}: " if key else f"{self.source}: "
        super().__init__(where + message)


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that rejects duplicated mapping keys (plain PyYAML keeps the last one)."""


def _construct_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    loader.flatten_mapping(node)
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None,
                f"duplicated key '{key}' (first at line {seen[key] + 1})",
                key_node.start_mark,
            )
        seen[key] = key_node.start_mark.line
    return loader.construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def read_yaml(path: str | Path) -> dict:
    """Read a YAML mapping strictly (duplicate keys rejected). Raises :class:`ConfigError`."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(p, "", "file not found")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(p, "", f"cannot read file ({exc})") from None
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - SafeLoader subclass
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ConfigError(p, "", f"invalid YAML{line}: {problem}") from None
    if data is None:
        raise ConfigError(p, "", "file is empty; expected a mapping of scenario keys")
    if not isinstance(data, dict):
        raise ConfigError(p, "", f"expected a mapping at the top level, got {type(data).__name__}")
    return data


def validation_error(
    source: str | Path | None, exc: ValidationError, union_tags: Mapping[str, frozenset[str]] | None = None
) -> ConfigError:
    """Turn pydantic's first error into a :class:`ConfigError` with a dotted key and the input.

    Pydantic puts the tag of a discriminated union into the error path (``ego.driver.scripted.lane``);
    ``union_tags`` maps a union field name to its tags so that those synthetic parts are dropped and
    the path is what the user wrote.
    """
    err = exc.errors(include_url=False)[0]
    loc = list(err["loc"])
    tags = union_tags or {}
    parts = [
        str(p) for i, p in enumerate(loc)
        if not (i > 0 and isinstance(loc[i - 1], str) and p in tags.get(loc[i - 1], ()))
        and not (isinstance(p, str) and p.startswith("function-"))
    ]
    msg = err["msg"]
    if err["type"] == "extra_forbidden":
        msg = "unknown key"
    elif err["type"] == "missing":
        msg = "required key is missing"
    if "input" in err and err["type"] not in ("missing", "extra_forbidden") and not isinstance(err["input"], (dict, list)):
        msg += f" (got {err['input']!r})"
    return ConfigError(source, ".".join(parts), msg)


def deep_merge(base: Mapping[str, Any], over: Mapping[str, Any], prefix: str = "") -> dict:
    """``base`` with ``over`` merged key by key (nested mappings merged, other values replaced).
    A key of ``over`` that ``base`` lacks is a :class:`ConfigError` naming its dotted path."""
    out = dict(base)
    for key, value in over.items():
        if key not in out:
            raise ConfigError(None, prefix + str(key), "unknown key")
        if isinstance(value, Mapping) and isinstance(out[key], dict):
            out[key] = deep_merge(out[key], value, f"{prefix}{key}.")
        else:
            out[key] = value
    return out


class PresetConfig(Strict):
    """A config section with named presets (``paper``, ...): ``preset(name, **overrides)`` in code,
    ``{preset: NAME, key: value, ...}`` in YAML. Overrides are merged into the preset's fully
    resolved data key by key (nested sections too) and the result is validated strictly.
    Subclasses implement :meth:`presets`."""

    @classmethod
    def presets(cls) -> Mapping[str, Callable[[], dict]]:
        """Preset name -> a function returning that preset's complete data."""
        raise NotImplementedError

    @classmethod
    def preset_data(cls, name: Any, overrides: Mapping[str, Any]) -> dict:
        """The preset's data with ``overrides`` merged in, not yet validated."""
        presets = cls.presets()
        if not isinstance(name, str) or name not in presets:
            raise ConfigError(None, "preset", f"unknown preset {name!r}; expected one of {sorted(presets)}")
        return deep_merge(presets[name](), overrides)

    @classmethod
    def preset(cls, name: str, **overrides: Any):
        """A named preset with ``overrides``; :class:`ConfigError` naming the key on bad input."""
        data = cls.preset_data(name, overrides)
        try:
            return cls.model_validate(data)
        except ValidationError as exc:
            raise validation_error(None, exc) from None

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], source: str | None = None):
        """From YAML: ``{preset: NAME, key: value, ...}`` or a full explicit mapping."""
        if not isinstance(data, Mapping):
            raise ConfigError(source, "", f"expected a mapping, got {type(data).__name__}")
        rest = dict(data)
        name = rest.pop("preset", None)
        try:
            if name is None:
                return cls.model_validate(rest)
            return cls.preset(name, **rest)
        except ValidationError as exc:
            raise validation_error(source, exc) from None
        except ConfigError as exc:
            if source is not None and exc.source == "<config>":
                raise ConfigError(source, exc.key, exc.message) from None
            raise


def parse_override(item: str) -> tuple[list[str], Any]:
    """``"a.b.0.c=VALUE"`` -> (["a", "b", "0", "c"], parsed VALUE). VALUE is read as YAML."""
    if "=" not in item:
        raise ConfigError("--set", item, "expected KEY.PATH=VALUE")
    key, raw = item.split("=", 1)
    key = key.strip()
    if not key or any(not part for part in key.split(".")):
        raise ConfigError("--set", item, "expected KEY.PATH=VALUE with a non-empty dotted key")
    try:
        value = yaml.load(raw, Loader=_UniqueKeyLoader) if raw.strip() else None
    except yaml.YAMLError:
        raise ConfigError("--set", key, f"cannot parse value {raw!r} as YAML") from None
    return key.split("."), value


def apply_overrides(data: dict, overrides: list[str] | tuple[str, ...]) -> dict:
    """Return a deep copy of ``data`` with each ``KEY.PATH=VALUE`` override applied.

    Intermediate mappings are created when missing (the schema then validates the result); list
    items are addressed by index (``humans.0.start.speed_mps``).
    """
    out = json.loads(json.dumps(data))  # deep copy of plain YAML data
    for item in overrides:
        path, value = parse_override(item)
        node: Any = out
        for i, part in enumerate(path[:-1]):
            dotted = ".".join(path[: i + 1])
            if isinstance(node, list):
                if not part.isdigit() or int(part) >= len(node):
                    raise ConfigError("--set", dotted, f"no list item {part} (the list has {len(node)})")
                node = node[int(part)]
            elif isinstance(node, dict):
                node = node.setdefault(part, {})
            else:
                raise ConfigError("--set", dotted, "is not a mapping or list")
        last = path[-1]
        if isinstance(node, list):
            if not last.isdigit() or int(last) >= len(node):
                raise ConfigError("--set", ".".join(path), f"no list item {last} (the list has {len(node)})")
            node[int(last)] = value
        elif isinstance(node, dict):
            node[last] = value
        else:
            raise ConfigError("--set", ".".join(path[:-1]), "is not a mapping or list")
    return out


def stable_hash(payload: Mapping[str, Any], n_hex: int = 12) -> str:
    """SHA-256 of the canonical JSON of ``payload`` (sorted keys, no whitespace), truncated."""
    blob = json.dumps(payload, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()[:n_hex]


def file_sha256(path: str | Path) -> str:
    """SHA-256 hex digest of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()
