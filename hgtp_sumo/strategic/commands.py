"""Library side of ``hgtp-sumo table ...``: build a config from CLI-style options, describe a table.

The CLI only parses arguments and calls these functions.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..config.base import ConfigError, apply_overrides
from ..config.strategic import StrategicConfig
from .cache import CacheResult, lookup_or_build
from .table import TableError, ValueTable


def config_from_options(dim: int = 3, beta: str | float | None = None,
                        overrides: list[str] | tuple[str, ...] = ()) -> StrategicConfig:
    """``paper_<dim>d`` preset with ``--beta`` (a number or ``inf``) and ``--set KEY=VALUE`` overrides."""
    if dim not in (3, 4):
        raise ConfigError("--dim", "dim", f"expected 3 or 4, got {dim!r}")
    data = apply_overrides({}, list(overrides))
    if beta is not None:
        text = str(beta).strip().lower()
        if text in ("inf", "infinity"):
            data["beta"] = "inf"
        else:
            try:
                data["beta"] = float(text)
            except ValueError:
                raise ConfigError("--beta", "beta", f"expected a positive number or 'inf', got {beta!r}") from None
    if "dim" in data:
        raise ConfigError("--set", "dim", "use --dim to choose the dimension")
    return StrategicConfig.preset(f"paper_{dim}d", **data)


def build_table(dim: int = 3, beta: str | float | None = None, overrides: list[str] | tuple[str, ...] = (),
                cache_dir: str | Path | None = None) -> CacheResult:
    """Get or build the table for the options; returns the cache result (path, built or hit)."""
    cfg = config_from_options(dim, beta, overrides)
    return lookup_or_build(cfg, Path(cache_dir) if cache_dir is not None else None)


def load_table(path: str | Path) -> ValueTable:
    """Load a table file, turning unusable files into a one-line :class:`ConfigError`."""
    try:
        return ValueTable.load(path)
    except FileNotFoundError:
        raise ConfigError(path, "", "file not found") from None
    except TableError as exc:
        raise ConfigError(path, "", str(exc)) from None


def describe_table(path: str | Path) -> str:
    """Metadata and value ranges of a table file as indented JSON text."""
    return json.dumps(load_table(path).summary(), indent=2)


def _parse_pairs(text: str, option: str, names: dict[str, str], example: str, what: str) -> dict[str, float]:
    """``"a=1,b=2"`` -> ``{names[a]: 1.0, names[b]: 2.0}`` (names maps accepted spellings to
    canonical keys); a bad part raises a one-line :class:`ConfigError` naming ``option`` and the key."""
    out: dict[str, float] = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        if "=" not in part:
            raise ConfigError(option, part, f"expected NAME=VALUE ({example})")
        key, val = (s.strip() for s in part.split("=", 1))
        if key not in names:
            raise ConfigError(option, key, f"unknown {what}; expected one of {sorted(set(names))}")
        try:
            out[names[key]] = float(val)
        except ValueError:
            raise ConfigError(option, key, f"expected a number, got {val!r}") from None
    return out


def parse_slice(text: str, dim: int) -> dict[str, float]:
    """``"v_rel=0,d_human=3.7"`` -> ``{"v_rel_mps": 0.0, "d_follower_m": 3.7}`` (4D needs d_human)."""
    names = {"v_rel": "v_rel_mps", "v_rel_mps": "v_rel_mps", "d_human": "d_follower_m",
             "d_follower": "d_follower_m", "d_follower_m": "d_follower_m", "d_human_m": "d_follower_m"}
    out = _parse_pairs(text, "--slice", names, "v_rel=0,d_human=3.7", "slice name")
    out.setdefault("v_rel_mps", 0.0)
    if dim == 4:
        out.setdefault("d_follower_m", 3.7)
    elif "d_follower_m" in out:
        raise ConfigError("--slice", "d_human", "a 3D table has no human lateral axis")
    return out


def parse_state(text: str, dim: int) -> list[float]:
    """``"x_rel=-15,d_ego=3.7,d_human=3.7,v_rel=0"`` -> the strategic state in the table's axis
    order (SI); every axis is required (``d_human`` only in 4D)."""
    names = {"x_rel": "x_rel", "x_rel_m": "x_rel", "d_ego": "d_ego", "d_leader": "d_ego", "d_leader_m": "d_ego",
             "d_human": "d_human", "d_follower": "d_human", "d_follower_m": "d_human",
             "v_rel": "v_rel", "v_rel_mps": "v_rel"}
    needed = ["x_rel", "d_ego", "v_rel"] if dim == 3 else ["x_rel", "d_ego", "d_human", "v_rel"]
    got = _parse_pairs(text, "--state", names, "x_rel=-15,d_ego=3.7,d_human=3.7,v_rel=0", "axis")
    if dim == 3 and "d_human" in got:
        raise ConfigError("--state", "d_human", "a 3D table has no human lateral axis")
    for name in needed:
        if name not in got:
            raise ConfigError("--state", name, f"missing; a {dim}D state needs {', '.join(needed)}")
    return [got[n] for n in needed]
