"""Scenario loading: overrides, resolved output, and the stable hash that names a run."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

from hgtp_sumo.config import ConfigError, load_scenario, parse_scenario

REPO = Path(__file__).resolve().parents[2]
SMOKE = REPO / "scenarios" / "smoke.yaml"


def test_every_shipped_scenario_validates():
    files = sorted((REPO / "scenarios").glob("*.yaml"))
    assert files
    for path in files:
        load_scenario(path)


def test_override_sets_nested_and_list_values():
    sc = load_scenario(SMOKE, ["humans.0.start.speed_mps=25", "simulation.duration_s=3"])
    assert sc.config.humans[0].start.speed_mps == 25.0
    assert sc.config.simulation.duration_s == 3.0


def test_seed_argument_overrides_and_changes_hash():
    a, b = load_scenario(SMOKE), load_scenario(SMOKE, seed=7)
    assert b.config.simulation.seed == 7
    assert a.config_hash != b.config_hash


def test_hash_is_stable_and_location_independent(tmp_path: Path):
    a = load_scenario(SMOKE)
    assert load_scenario(SMOKE).config_hash == a.config_hash
    # Same content somewhere else (scenario + net copied): same hash; it names content, not paths.
    (tmp_path / "nets").mkdir()
    shutil.copy(REPO / "sumo_nets" / "highway2.net.xml", tmp_path / "nets" / "h.net.xml")
    data = yaml.safe_load(SMOKE.read_text())
    data["road"]["net"] = "nets/h.net.xml"
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(data))
    assert load_scenario(tmp_path / "s.yaml").config_hash == a.config_hash


def test_hash_changes_with_net_content(tmp_path: Path):
    net = (REPO / "sumo_nets" / "highway2.net.xml").read_text()
    (tmp_path / "h.net.xml").write_text(net.replace('speed="50.00"', 'speed="45.00"'))
    data = yaml.safe_load(SMOKE.read_text())
    data["road"]["net"] = str(tmp_path / "h.net.xml")
    assert parse_scenario(data, tmp_path / "s.yaml").config_hash != load_scenario(SMOKE).config_hash


def test_resolved_yaml_loads_back_to_the_same_config(tmp_path: Path):
    sc = load_scenario(SMOKE, ["ego.start.speed_mps=31.5"])
    path = tmp_path / "config.resolved.yaml"
    path.write_text(sc.resolved_yaml())
    again = load_scenario(path)
    assert again.config == sc.config
    assert again.config_hash == sc.config_hash


@pytest.mark.parametrize(
    "override, key, message",
    [
        ("humans.3.start.speed_mps=20", "humans.3", "no list item 3"),
        ("ego.start.speed_mps", "ego.start.speed_mps", "expected KEY.PATH=VALUE"),
        ("ego..speed=1", "ego..speed=1", "non-empty dotted key"),
        ("ego.start.speed_mps=[1", "ego.start.speed_mps", "cannot parse value"),
        ("ego.start.speed_mps.x=1", "ego.start.speed_mps", "is not a mapping or list"),
    ],
)
def test_bad_override_is_a_clear_error(override: str, key: str, message: str):
    with pytest.raises(ConfigError) as info:
        load_scenario(SMOKE, [override])
    assert info.value.key == key
    assert message in info.value.message
    assert "--set" in info.value.source


def test_override_value_is_validated_like_the_file():
    with pytest.raises(ConfigError, match=r"ego\.start\.speed_mps: Input should be a valid number \(got 'fast'\)"):
        load_scenario(SMOKE, ["ego.start.speed_mps=fast"])


def test_a_route_entering_from_a_ramp_loads(make_scenario):
    """The ramp's lane feeds an acceleration lane that ends: SUMO drives ramp -> merge -> out by a
    lane change on 'merge', and the scenario's road follows it."""
    sc = make_scenario({
        "name": "ramp_route", "road": {"net": str(REPO / "sumo_nets" / "onramp.net.xml"), "from_edge": "ramp", "to_edge": "out"},
        "ego": {"id": "ego", "start": {"s_m": 50.0, "lane": 0, "speed_mps": 30.0}, "driver": {"type": "constant"}},
        "humans": [{"id": "human", "start": {"s_m": 80.0, "lane": 0, "speed_mps": 30.0}, "driver": {"type": "constant"}}],
    })
    assert sc.road.edges == ("ramp", "merge", "out")
    assert sc.road.lanes.count[0] == 1 and sc.road.max_lanes == 3
