"""Sweep expansion: grid x seeds, seeded perturbations, validation of every run up front."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from hgtp_sumo.config import ConfigError
from hgtp_sumo.config.sweep import load_sweep

REPO = Path(__file__).resolve().parents[2]
SMOKE = REPO / "scenarios" / "smoke.yaml"


def _write(tmp_path: Path, data: dict) -> Path:
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_grid_times_seeds(tmp_path: Path):
    sw = load_sweep(_write(tmp_path, {
        "name": "g", "scenarios": [str(SMOKE)],
        "grid": {"humans.0.driver.speed_mps": [24.0, 26.0, 28.0], "ego.start.speed_mps": [30.0, 32.0]},
        "seeds": {"start": 5, "count": 2},
    }))
    assert len(sw.runs) == 12
    assert len({r.run_name for r in sw.runs}) == 12
    assert {r.seed for r in sw.runs} == {5, 6}
    assert {r.scenario.config.humans[0].driver.speed_mps for r in sw.runs} == {24.0, 26.0, 28.0}


def test_perturbation_is_seeded_bounded_and_order_free(tmp_path: Path):
    data = {"name": "p", "scenarios": [str(SMOKE)], "seeds": {"count": 20},
            "perturb": {"humans.0.start.s_m": {"uniform": [-3.0, 3.0]}, "ego.start.speed_mps": {"uniform": [-2.0, 2.0]}}}
    a = load_sweep(_write(tmp_path, data))
    gaps = [r.scenario.config.humans[0].start.s_m - 110.0 for r in a.runs]
    speeds = [r.scenario.config.ego.start.speed_mps - 32.0 for r in a.runs]
    assert all(-3.0 <= g <= 3.0 for g in gaps) and all(-2.0 <= v <= 2.0 for v in speeds)
    assert len(set(gaps)) == 20  # every seed its own draw
    # Same seed -> same perturbation, whatever else the sweep contains.
    data2 = dict(data, seeds={"start": 10, "count": 10})
    b = load_sweep(_write(tmp_path, data2))
    assert [r.scenario.config.humans[0].start.s_m for r in b.runs] == [r.scenario.config.humans[0].start.s_m for r in a.runs[10:]]


@pytest.mark.parametrize("data, key, message", [
    ({"name": "x", "scenarios": []}, "scenarios", "at least 1 item"),
    ({"name": "x", "scenarios": ["nope.yaml"]}, "scenarios.0", "file not found"),
    ({"name": "x", "scenarios": [str(SMOKE)], "grid": {"ego.start.speed_mps": []}}, "grid", "has no values"),
    ({"name": "x", "scenarios": [str(SMOKE)], "grid": {"ego.start.speed_mps": [-1.0]}}, "run with ego.start.speed_mps=-1.0", "ego.start.speed_mps"),
    ({"name": "x", "scenarios": [str(SMOKE)], "perturb": {"ego.start.nothing": {"uniform": [0, 1]}}}, "perturb.ego.start.nothing", "not set in the base"),
    ({"name": "x", "scenarios": [str(SMOKE)], "perturb": {"ego.start.s_m": {"uniform": [1, 0]}}}, "perturb.ego.start.s_m", "lo <= hi"),
    ({"name": "x", "scenarios": [str(SMOKE)], "seeds": {"count": 0}}, "seeds.count", "greater than or equal to 1"),
    ({"name": "x", "scenarios": [str(SMOKE)], "workers": 3}, "workers", "unknown key"),
])
def test_bad_sweep_names_file_and_key(tmp_path: Path, data: dict, key: str, message: str):
    path = _write(tmp_path, data)
    with pytest.raises(ConfigError) as info:
        load_sweep(path)
    assert info.value.source == str(path)
    assert info.value.key.startswith(key), info.value
    assert message in str(info.value)
