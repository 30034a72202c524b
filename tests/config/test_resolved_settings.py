"""Configs that tell the truth: driver presets are expanded when a scenario is
loaded, so ``config.resolved.yaml`` holds the effective tactical and strategic settings, and the
run hash covers them and the planner code version."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from hgtp_sumo.config import load_scenario
from hgtp_sumo.config import tactical as tactical_cfg
from hgtp_sumo.config.strategic import StrategicConfig
from hgtp_sumo.config.tactical import TacticalConfig

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", ["overtaking", "hard_merge", "easy_merge", "smoke"])
@pytest.mark.parametrize("ego", ["hierarchical_3d", "hierarchical_4d", "tactical_long"])
def test_load_resolve_save_load_gives_the_same_config_and_hash(tmp_path: Path, name: str, ego: str):
    sc = load_scenario(REPO / "scenarios" / f"{name}.yaml", [f"ego.driver={{type: {ego}}}"])
    text = sc.resolved_yaml()
    data = yaml.safe_load(text)
    drv = data["ego"]["driver"]
    assert drv["tactical"] is not None and drv["tactical"]["horizon_steps"] == (20 if ego == "tactical_long" else 5)
    if ego.startswith("hierarchical"):
        assert drv["strategic"]["dim"] == int(ego[-2])
    path = tmp_path / "config.resolved.yaml"
    path.write_text(text)
    again = load_scenario(path)
    assert again.config == sc.config
    assert again.config_hash == sc.config_hash
    # ... and once more: resolving is idempotent.
    path.write_text(again.resolved_yaml())
    assert load_scenario(path).config_hash == sc.config_hash


def test_absent_null_and_named_preset_are_the_same_settings():
    base = REPO / "scenarios" / "overtaking.yaml"
    a = load_scenario(base, ["ego.driver={type: hierarchical_4d}"])
    b = load_scenario(base, ["ego.driver={type: hierarchical_4d, tactical: null, strategic: null}"])
    c = load_scenario(base, ["ego.driver={type: hierarchical_4d, tactical: {preset: paper}, strategic: {preset: paper_4d}}"])
    assert a.config_hash == b.config_hash == c.config_hash
    assert a.config.ego.driver.strategic == StrategicConfig.preset("paper_4d")
    assert a.config.ego.driver.tactical == TacticalConfig.preset("paper")
    d = load_scenario(base, ["ego.driver={type: hierarchical_4d, strategic: {preset: paper_4d, beta: 0.3}}"])
    assert d.config_hash != a.config_hash


def test_hash_covers_preset_content_and_planner_version(monkeypatch):
    base = REPO / "scenarios" / "overtaking.yaml"
    before = load_scenario(base).config_hash
    paper = tactical_cfg.PRESETS["paper"]

    def changed():
        d = paper()
        d["leader"] = dict(d["leader"], goal_speed_mps=34.0)
        return d

    monkeypatch.setitem(tactical_cfg.PRESETS, "paper", changed)
    assert load_scenario(base).config_hash != before
    monkeypatch.setitem(tactical_cfg.PRESETS, "paper", paper)
    assert load_scenario(base).config_hash == before
    import hgtp_sumo.config.scenario as scenario_mod

    monkeypatch.setattr(scenario_mod, "PLANNER_VERSION", tactical_cfg.PLANNER_VERSION + 1)
    assert load_scenario(base).config_hash != before
