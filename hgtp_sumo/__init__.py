"""hgtp_sumo: hierarchical game-theoretic planning (Fisac et al., ICRA 2019) in SUMO.

The package's rooms, bottom to top (:mod:`hgtp_sumo.layers` holds the order as data; a module
imports only from its own layer or lower ones): the base (``types``, ``geometry``, ``dynamics``,
``config``, ``road``), ``strategic``/``scene``/``inference``, ``tactical``, ``safety``,
``policies``, ``sim`` (the only importer of libsumo/traci), ``metrics``, ``runner``, then
``takeover``/``reproduce``/``bench`` and ``cli``.

The public API is :data:`__all__`, each name imported on first use (module ``__getattr__``), so
importing the package has no side effects and does not import libsumo, numba or matplotlib.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

from .version import __version__

#: public name -> the module (relative to this package) that defines it.
_PUBLIC: dict[str, str] = {
    "Controller": ".takeover.controller",       # the planner inside the user's own libsumo/TraCI loop
    "ControlStep": ".takeover.controller",      # what Controller.step returns: command, replan and shield records
    "ControllerError": ".takeover.controller",  # the one error Controller raises (bad settings, lost ego)
    "load_controller": ".config.controller",    # Controller settings from YAML / --set overrides
    "ConfigError": ".config.base",              # every bad-input error: file, key, expected value
    "Scenario": ".config.scenario",             # a loaded, validated scenario (config + road)
    "load_scenario": ".config.scenario",        # a scenario YAML file -> Scenario (checked before SUMO starts)
    "parse_scenario": ".config.scenario",       # plain data -> Scenario (the same checks)
    "run_scenario": ".runner.run",              # one run of a scenario in SUMO, written as a run folder
    "RunResult": ".runner.run",                 # what run_scenario / attach_run return
    "load_sweep": ".config.sweep",              # a sweep YAML file -> the runs it expands to
    "run_batch": ".runner.batch",               # a sweep's runs, one child process each, resumable
    "plan_attach": ".takeover.attach",          # a .sumocfg + controller settings -> a checked attach plan
    "attach_run": ".takeover.attach",           # drive one vehicle of a .sumocfg with a planner, as a run folder
    "export_scenario": ".takeover.export",      # a scenario written out as a plain SUMO configuration
}

__all__ = [*_PUBLIC, "__version__"]  # __version__: the package's version


def __getattr__(name: str) -> Any:
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(import_module(module, __name__), name)


def __dir__() -> list[str]:
    return sorted({*globals(), *_PUBLIC})
