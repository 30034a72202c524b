"""A user-style SUMO configuration on the S-bend net, for the ``attach`` tests and benchmark.

:func:`write_traffic_sumocfg` writes ``traffic.sumocfg`` + ``traffic.rou.xml`` into a folder: the
``curved2`` net of ``sumo_nets/`` (18 edges: the radius-300 m arcs cut into ~50 m edges), a flow of SUMO cars over the
whole road (``vehs_per_hour``, Krauss, deterministic, top speed ``bg_max_speed_mps``), and a named ego ``ego`` of vType ``av``
on its own multi-edge route over the three arcs (``c1a`` .. ``c3d``) departing at ``ego_depart_s`` (``ego_depart``: its
departure attributes) -- the kind of file a SUMO user already has. Plain text, no SUMO.
"""

from __future__ import annotations

from pathlib import Path
from ..shipped import NETS

NET = NETS / "curved2.net.xml"


def write_traffic_sumocfg(folder: str | Path, *, vehs_per_hour: float = 1200.0, ego_depart_s: float = 10.0,
                          end_s: float = 200.0, seed: int = 1, ego_route: str = "c1a c1b c1c c1d c2a c2b c2c c2d c2e c2f c2g c2h c3a c3b c3c c3d",
                          step_s: float = 0.1, ego_depart: str = 'departLane="1" departSpeed="max"',
                          bg_max_speed_mps: float = 30.0) -> Path:
    """Write the configuration into ``folder``; returns the ``.sumocfg`` path."""
    d = Path(folder)
    d.mkdir(parents=True, exist_ok=True)
    (d / "traffic.rou.xml").write_text(f"""<?xml version="1.0" encoding="UTF-8"?>
<routes>
    <vType id="car" length="4.5" width="1.8" accel="2.6" decel="4.5" sigma="0" speedDev="0" maxSpeed="{bg_max_speed_mps:g}" carFollowModel="Krauss"/>
    <vType id="av" length="4.5" width="1.8" accel="3.0" decel="6.0" sigma="0" speedDev="0" maxSpeed="40"/>
    <route id="through" edges="s0 c1a c1b c1c c1d c2a c2b c2c c2d c2e c2f c2g c2h c3a c3b c3c c3d s4"/>
    <flow id="bg" type="car" route="through" begin="0" end="{end_s:g}" vehsPerHour="{vehs_per_hour:g}" departLane="best" departSpeed="max"/>
    <vehicle id="ego" type="av" depart="{ego_depart_s:g}" {ego_depart}>
        <route edges="{ego_route}"/>
    </vehicle>
</routes>
""", encoding="utf-8")
    cfg = d / "traffic.sumocfg"
    cfg.write_text(f"""<?xml version="1.0" encoding="UTF-8"?>
<configuration>
    <input>
        <net-file value="{NET}"/>
        <route-files value="traffic.rou.xml"/>
    </input>
    <time>
        <begin value="0"/>
        <end value="{end_s:g}"/>
        <step-length value="{step_s:g}"/>
    </time>
    <output>
        <summary-output value="summary.xml"/>
    </output>
    <random_number>
        <seed value="{seed}"/>
    </random_number>
</configuration>
""", encoding="utf-8")
    return cfg
