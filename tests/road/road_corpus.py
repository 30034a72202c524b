"""The real-world corpus of the road tests: the repository's OSM-like nets and SUMO's own
example nets from the eclipse-sumo wheel (``tools/game``, copied whole: its configurations refer
to ``../input_additional.add.xml``), with through, exit and entry routes on each."""

from __future__ import annotations

import shutil
from pathlib import Path

NETS = Path(__file__).resolve().parents[2] / "sumo_nets"

#: (net, kind, route edges) on the repository's nets.
REPO_ROUTES = [
    ("osm_exit_entry.net.xml", "through", "m1 m2 m3 m4"),
    ("osm_exit_entry.net.xml", "exit", "m1 exit"),
    ("osm_exit_entry.net.xml", "entry", "entry m3 m4"),
    ("osm_lane_drop.net.xml", "through", "n1 n2 n3 n4"),
    ("osm_lane_drop.net.xml", "entry_exit", "onramp n2 n3 offramp"),
    ("osm_lane_drop.net.xml", "exit", "n1 n2 n3 offramp"),
]

#: (net under tools/game, kind, route edges): the routes of the wheel's own route files.
GAME_ROUTES = [
    ("ramp/ramp.net.xml", "through", "gneE2 offramp gneE3 gneE7 gneE8 gneE11"),
    ("ramp/ramp.net.xml", "exit", "gneE2 offramp gneE4 gneE16 gneE18 gneE9"),
    # starting on a two-lane edge whose lanes shift index where the acceleration lane is added
    ("ramp/ramp.net.xml", "through", "gneE3 gneE7 gneE8 gneE11"),
    ("ramp/ramp.net.xml", "entry", "gneE15 gneE17 gneE18 gneE13 gneE14 gneE7 gneE8 gneE11"),
    ("highway/highway.net.xml", "through", "145354574 189597495 E0 191842213"),
    # starting on an edge cut at an angle whose rightmost lanes end at its junction
    ("highway/highway.net.xml", "through", "E0 191842213"),
    ("highway/highway.net.xml", "entry", "153180751 201283198 201283198.145 201283198.145.16 E0 191842213"),
    ("A10KW/osm.net.xml", "through", "264306385 264308375 264308383 4054057 264308376"),
    ("A10KW/osm.net.xml", "through", "290296351 240042212 151495040 264308374 399250313 264308373"),
    ("A10KW/osm.net.xml", "exit", "264306385 264308375 151495034 -256366919"),
    ("A10KW/osm.net.xml", "entry", "-24498410#1 256366918 24498409 4054057 264308376"),
    # ten and twelve edges: longer than SUMO's best-lanes look-ahead (the second is the wheel's
    # rampWest flow)
    ("A10KW/osm.net.xml", "exit_entry", "264306385 264308375 151495034 -256366919 24498410#0 256366925 "
                                        "240042192#0 151495020 308396220 264308374"),
    ("A10KW/osm.net.xml", "entry", "26216780#0 26216780#1 253109042 253109039 253109043 4935288 240042194#0 "
                                   "151495020 308396220 264308374 399250313 264308373"),
]


def game_dir(tmp: Path) -> Path:
    """A copy of the eclipse-sumo wheel's ``tools/game`` folder under ``tmp``."""
    import sumo

    out = tmp / "game"
    if not out.is_dir():
        shutil.copytree(Path(sumo.SUMO_HOME) / "tools" / "game", out)
    return out
