"""The sweep (batch) schema: base scenarios, a grid of overrides, seeds, seeded perturbations.

A sweep expands into runs: every scenario × every point of the ``grid`` (the cartesian product
of its axes, each axis a dotted config key with a list of values) × every seed. With
``perturb``, each run adds to its base initial state a value drawn uniformly from the given
interval by a generator seeded from (seed, key) -- so a run's perturbation depends only on its
seed and is the same on any worker, backend or resume. Every run is a fully validated
:class:`~hgtp_sumo.config.Scenario`; the whole sweep is validated before any run starts.
"""

from __future__ import annotations

import hashlib
import itertools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import Field, ValidationError, field_validator, model_validator

from .base import ConfigError, Seq, Strict, apply_overrides, read_yaml, stable_hash, validation_error
from .scenario import Scenario, parse_scenario


class SeedRange(Strict):
    start: int = Field(default=0, ge=0)
    count: int = Field(default=1, ge=1, le=100_000)


class Uniform(Strict):
    """A perturbation added to the base value: uniform on ``[lo, hi]``."""

    uniform: Seq[float] = Field(min_length=2, max_length=2)

    @model_validator(mode="after")
    def _ordered(self) -> "Uniform":
        if self.uniform[0] > self.uniform[1]:
            raise ValueError("uniform: [lo, hi] needs lo <= hi")
        return self


class SweepConfig(Strict):
    name: str = Field(min_length=1, max_length=80, pattern=r"^[A-Za-z0-9_.-]+$")
    description: str = ""
    scenarios: Seq[str] = Field(min_length=1)
    grid: dict[str, Seq[Any]] = Field(default_factory=dict)
    seeds: SeedRange = SeedRange()
    perturb: dict[str, Uniform] = Field(default_factory=dict)
    #: Per-run pictures (``trajectory.png``); off by default: drawing costs more than a short run.
    plots: bool = False
    #: Wall-clock limit of one run, including process start [s].
    timeout_s: float = Field(default=600.0, gt=0.0, le=86_400.0)

    @field_validator("grid")
    @classmethod
    def _axes_non_empty(cls, v: dict[str, tuple]) -> dict[str, tuple]:
        for key, values in v.items():
            if not values:
                raise ValueError(f"axis '{key}' has no values")
        return v


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: its scenario (validated) and how it was derived."""

    index: int
    scenario: Scenario
    scenario_file: Path
    overrides: tuple[str, ...]
    seed: int

    @property
    def run_name(self) -> str:
        return self.scenario.run_name


@dataclass(frozen=True)
class Sweep:
    config: SweepConfig
    source: Path
    runs: tuple[RunSpec, ...]
    sweep_hash: str


def _perturbation(seed: int, key: str, lo: float, hi: float) -> float:
    # Seeded by (seed, key) only: independent of run order, worker and backend.
    digest = hashlib.sha256(f"{seed}:{key}".encode()).digest()
    rng = np.random.default_rng(int.from_bytes(digest[:8], "little"))
    return float(rng.uniform(lo, hi))


def _get(data: dict, dotted: str, source: Path, key: str) -> Any:
    node: Any = data
    for part in dotted.split("."):
        if isinstance(node, list) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        elif isinstance(node, dict) and part in node:
            node = node[part]
        else:
            raise ConfigError(source, key, f"'{dotted}' is not set in the base scenario, so it cannot be perturbed")
    return node


def load_sweep(path: str | Path, extra_overrides: tuple[str, ...] = ()) -> Sweep:
    """Read and validate a sweep file and every run it expands to (before anything runs)."""
    source = Path(path)
    data = read_yaml(source)
    try:
        cfg = SweepConfig.model_validate(data)
    except ValidationError as exc:
        raise validation_error(source, exc) from None

    axes = list(cfg.grid.items())
    points = list(itertools.product(*[[(k, v) for v in vals] for k, vals in axes])) or [()]
    runs: list[RunSpec] = []
    seen: dict[str, int] = {}
    for s_idx, rel in enumerate(cfg.scenarios):
        scen_path = Path(rel) if Path(rel).is_absolute() else (source.parent / rel)
        try:
            base = read_yaml(scen_path)
        except ConfigError as exc:
            raise ConfigError(source, f"scenarios.{s_idx}", exc.message + f" ({scen_path})") from None
        for point in points:
            for seed in range(cfg.seeds.start, cfg.seeds.start + cfg.seeds.count):
                overrides = [f"{k}={yaml.safe_dump(v, default_flow_style=True).strip().removesuffix('...').strip()}" for k, v in point]
                overrides.append(f"outputs.plot={'true' if cfg.plots else 'false'}")
                overrides += list(extra_overrides)
                overrides.append(f"simulation.seed={seed}")
                try:
                    d = apply_overrides(base, overrides)
                except ConfigError as exc:
                    raise ConfigError(source, f"grid.{exc.key}", exc.message) from None
                pert = []
                for key, u in cfg.perturb.items():
                    value = _get(d, key, source, f"perturb.{key}")
                    if not isinstance(value, (int, float)) or isinstance(value, bool):
                        raise ConfigError(source, f"perturb.{key}", f"the base value must be a number (got {value!r})")
                    new = float(value) + _perturbation(seed, key, *u.uniform)
                    pert.append(f"{key}={new!r}")
                d = apply_overrides(d, pert)
                try:
                    sc = parse_scenario(d, scen_path)
                except ConfigError as exc:
                    where = ", ".join(overrides + pert)
                    raise ConfigError(source, f"run with {where}", f"{exc.key}: {exc.message}") from None
                if sc.run_name in seen:  # identical runs would share a folder: run once
                    continue
                seen[sc.run_name] = len(runs)
                runs.append(RunSpec(len(runs), sc, scen_path, tuple(overrides + pert), seed))
    sweep_hash = stable_hash({"name": cfg.name, "runs": [r.scenario.config_hash for r in runs]})
    return Sweep(config=cfg, source=source, runs=tuple(runs), sweep_hash=sweep_hash)
