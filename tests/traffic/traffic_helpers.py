"""Helpers of the traffic tests: a small seeded traffic scenario on the 3 km two-lane net."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hgtp_sumo.config import parse_scenario

ROOT = Path(__file__).resolve().parents[2]
NET = str(ROOT / "sumo_nets" / "highway2long.net.xml")
DATA = Path(__file__).resolve().parent / "data"


def traffic_data(*, ego_s: float = 400.0, ego_driver: dict | None = None, duration_s: float = 4.0, seed: int = 3,
                 warmup_s: float = 30.0, vph: float = 1500.0, radius_m: float = 150.0, humans: list | None = None,
                 faults: list | None = None, ego_speed: float = 25.0, ego_lane: int = 0, **traffic: Any) -> dict[str, Any]:
    """Scenario data: a constant ego at 25 m/s in lane 0 at ``ego_s`` after ``warmup_s`` of
    ``vph`` veh/h in each lane (20 % trucks, Poisson arrivals), no listed human."""
    tr = {"warmup_s": warmup_s, "observe_radius_m": radius_m,
          "flows": [{"id": "main", "vehs_per_hour": vph, "lanes": [0, 1]}], "truck_share": 0.2}
    tr.update(traffic)
    return {
        "name": "traffictest",
        "simulation": {"duration_s": duration_s, "seed": seed},
        "road": {"net": NET},
        "ego": {"id": "ego", "start": {"s_m": ego_s, "lane": ego_lane, "speed_mps": ego_speed}, "driver": ego_driver or {"type": "constant"}},
        "humans": humans or [],
        "traffic": tr,
        "success": {"kind": "no_collision"},
        "outputs": {"plot": False},
        "faults": faults or [],
    }


def scenario(data: dict, name: str = "traffic_test.yaml"):
    return parse_scenario(data, ROOT / "tests" / "traffic" / name)


def run(data: dict, policies=None):
    """Run the scenario's episode (policies from the registry unless given) -> (scenario, log)."""
    from hgtp_sumo.policies import build
    from hgtp_sumo.sim.loop import run_episode

    sc = scenario(data)
    pols = policies(sc) if policies else {v.id: build(v, sc) for v in sc.config.vehicles}
    return sc, run_episode(sc, pols)
