"""The takeover sweep schema: configurations of the user's own SUMO simulations × vehicle selectors.

A takeover sweep file names SUMO configurations and, for each, which of its vehicles to take
over; ``hgtp-sumo takeovers FILE`` runs them all as one batch (:mod:`hgtp_sumo.takeover.sweep`)::

    name: my_motorways
    compare: true                  # also SUMO's own driver for every ego (default true)
    controller: {}                 # controller settings, as attach --config (default: the defaults)
    takeovers:
      - sumocfg: a/osm.sumocfg     # relative to this file
        flow: mainline             # every k-th vehicle of the flow 'mainline' ...
        every: 5                   # ... k = 5 (default 1), from the first
      - sumocfg: b/ramp.sumocfg
        route: exit_route          # the vehicles (and flows' vehicles) whose route is 'exit_route'
        every: 2
      - sumocfg: b/ramp.sumocfg
        sample: 4                  # 4 vehicles of all that depart, evenly spaced (as --ego-sample)
      - sumocfg: c.sumocfg
        ids: [veh12, veh25]        # these vehicles

One selector per entry: ``flow``, ``route``, ``sample`` or ``ids``. Only vehicles whose departure
is known before SUMO runs are selected (:func:`hgtp_sumo.config.sumocfg.departures`). The whole
file -- every configuration, every selector, the controller settings -- is checked before any
simulation starts: a bad value is one :class:`~hgtp_sumo.config.base.ConfigError` naming the
file, the key (``takeovers.1.flow``) and what was expected.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import Field, ValidationError, model_validator

from .base import ConfigError, Seq, Strict, read_yaml, validation_error


class TakeoverSelector(Strict):
    """One configuration and the vehicles of it to take over (module docstring)."""

    sumocfg: str = Field(min_length=1)
    flow: str | None = None
    route: str | None = None
    every: int = Field(default=1, ge=1, le=100_000)
    sample: int | None = Field(default=None, ge=1, le=100_000)
    ids: Seq[str] | None = Field(default=None, min_length=1)

    @model_validator(mode="after")
    def _one_selector(self) -> "TakeoverSelector":
        given = [k for k in ("flow", "route", "sample", "ids") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"expected exactly one of flow, route, sample or ids, got {given or 'none'}")
        if self.every != 1 and given[0] not in ("flow", "route"):
            raise ValueError("every: applies to a flow or route selector")
        return self


class TakeoverSweepConfig(Strict):
    name: str = Field(min_length=1, max_length=80, pattern=r"^[A-Za-z0-9_.-]+$")
    description: str = ""
    compare: bool = True
    controller: dict[str, Any] = Field(default_factory=dict)
    #: Wall-clock limit of one takeover (and of SUMO's own driver's run) [s].
    timeout_s: float = Field(default=900.0, gt=0.0, le=86_400.0)
    takeovers: Seq[TakeoverSelector] = Field(min_length=1)


@dataclass(frozen=True)
class TakeoverSweep:
    """A loaded, checked takeover sweep: per configuration (absolute path, in the file's order,
    each once) the egos selected, and the controller settings."""

    path: Path
    config: TakeoverSweepConfig
    controller: Any  # ControllerConfig
    egos: dict[Path, tuple[str, ...]]


def select(cfg, sel: TakeoverSelector, key: str, source: Path) -> list[str]:
    """The vehicle ids of ``cfg`` (a :class:`~hgtp_sumo.config.sumocfg.SumoConfig`) that ``sel``
    picks; :class:`ConfigError` naming ``source`` and ``key`` when it picks none or a vehicle
    that does not depart."""
    from .sumocfg import departures, sample_egos

    if sel.sample is not None:
        try:
            return sample_egos(cfg, sel.sample)
        except ConfigError as exc:
            raise ConfigError(source, f"{key}.sample", exc.message) from None
    deps = departures(cfg)
    if sel.ids is not None:
        known = {d.vehicle_id for d in deps}
        for i, vid in enumerate(sel.ids):
            if vid not in known:
                raise ConfigError(source, f"{key}.ids.{i}", f"no vehicle '{vid}' departs in {cfg.path} before its end "
                                  "with a departure known before SUMO runs")
        return list(dict.fromkeys(sel.ids))
    field, want = ("flow", sel.flow) if sel.flow is not None else ("route", sel.route)
    group = [d.vehicle_id for d in deps if getattr(d, f"{field}_id") == want]
    if not group:
        names = sorted({getattr(d, f"{field}_id") for d in deps if getattr(d, f"{field}_id")})
        raise ConfigError(source, f"{key}.{field}", f"no vehicle of {field} '{want}' departs in {cfg.path} "
                          f"(its {field}s with departures known before SUMO runs: {', '.join(names) or 'none'})")
    return group[::sel.every]


def load_takeover_sweep(path: str | Path) -> TakeoverSweep:
    """Read and check a takeover sweep file (module docstring); nothing runs."""
    from .controller import parse_controller
    from .sumocfg import load_sumocfg

    path = Path(path).resolve()
    data = read_yaml(path)
    try:
        cfg = TakeoverSweepConfig.model_validate(data)
    except ValidationError as exc:
        raise validation_error(path, exc) from None
    try:
        controller = parse_controller(dict(cfg.controller), path)
    except ConfigError as exc:
        raise ConfigError(path, f"controller.{exc.key}" if exc.key else "controller", exc.message) from None
    egos: dict[Path, list[str]] = {}
    for i, sel in enumerate(cfg.takeovers):
        where = Path(sel.sumocfg)
        where = (where if where.is_absolute() else path.parent / where).resolve()
        try:
            sumocfg = load_sumocfg(where)
        except ConfigError as exc:
            raise ConfigError(path, f"takeovers.{i}.sumocfg", str(exc)) from None
        chosen = egos.setdefault(sumocfg.path.resolve(), [])
        chosen += [v for v in select(sumocfg, sel, f"takeovers.{i}", path) if v not in chosen]
    return TakeoverSweep(path, cfg, controller, {k: tuple(v) for k, v in egos.items()})
