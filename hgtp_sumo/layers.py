"""The package's layers as data, bottom first: a module may import only from its own layer or a
lower one, and only ``sim`` imports SUMO's Python libraries. ``tests/test_layers.py`` checks
every import of every module (imports inside functions too) against this table.

Each layer is a set of rooms: a room is a subpackage or a top-level module of ``hgtp_sumo``
(``"config"`` covers ``hgtp_sumo.config`` and everything under it; ``""`` is the package's own
``__init__``). The order follows the data flow: settings and the road -> the games and the scene
-> the tactical planner -> the safety envelope over its commands -> the drivers -> SUMO -> the
metrics of an episode log -> the run folder -> the applications -> the command line.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Layer:
    """One layer: its ``name``, its ``rooms`` and why they sit at this height (``why``)."""

    name: str
    rooms: frozenset[str]
    why: str


LAYERS: tuple[Layer, ...] = (
    Layer("base", frozenset({"types", "geometry", "dynamics", "config", "road", "version", "layers",
                             "shipped", "_shipped", "provenance", "slot_init"}),
          "settings, the road and the vehicle model: what every other layer is written in; "
          "types uses road.lanes and config uses road and geometry, so they share one layer "
          "(shipped/_shipped: where the shipped scenarios and nets are, plain paths; slot_init: "
          "the constructor of the value types)"),
    Layer("models", frozenset({"strategic", "scene", "inference"}),
          "the strategic game and its value tables, the ego's scene, the belief over human models "
          "(inference reads the strategic game's values, so the two share a layer)"),
    Layer("tactical", frozenset({"tactical"}),
          "the short-horizon planner: uses the strategic value as its terminal term"),
    Layer("safety", frozenset({"safety"}),
          "the envelope over one ego command: works on commands and observations, knows no driver"),
    Layer("policies", frozenset({"policies"}),
          "the drivers (planners, human models, the shield wrapper) built from config by the registry"),
    Layer("sim", frozenset({"sim"}),
          "SUMO: the session, the episode loop (asks the drivers), the user's SUMO's ego link"),
    Layer("metrics", frozenset({"metrics"}),
          "pure functions over an episode log (and its figures); above sim only because they are "
          "computed after it, they import neither sim nor policies"),
    Layer("runner", frozenset({"runner"}),
          "one run, a batch of runs, the run folder they write"),
    Layer("applications", frozenset({"takeover", "reproduce", "bench", "docgen"}),
          "the user's own SUMO, the paper's and the authors' runs, the benchmarks (bench measures "
          "attach and batch, so it shares their layer), the generated documentation"),
    Layer("cli", frozenset({"cli", "__main__", ""}),
          "the command line and the package's public names (resolved lazily from every room)"),
)

#: The only rooms that may import these top-level libraries (SUMO's Python bindings).
SUMO_LIBRARIES: frozenset[str] = frozenset({"libsumo", "traci"})
SUMO_ROOMS: frozenset[str] = frozenset({"sim"})


def room_of(module: str) -> str:
    """The room of a dotted module name inside ``hgtp_sumo`` (``"hgtp_sumo.sim.loop"`` -> ``"sim"``,
    ``"hgtp_sumo"`` -> ``""``)."""
    parts = module.split(".")
    if parts[0] != "hgtp_sumo":
        raise ValueError(f"{module!r} is not a module of hgtp_sumo")
    return parts[1] if len(parts) > 1 else ""


def layer_index(module: str) -> int:
    """The index into :data:`LAYERS` of ``module``'s room; ``KeyError`` naming it if no layer lists it."""
    room = room_of(module)
    for i, layer in enumerate(LAYERS):
        if room in layer.rooms:
            return i
    raise KeyError(f"{module}: room {room!r} is in no layer of hgtp_sumo.layers.LAYERS")
