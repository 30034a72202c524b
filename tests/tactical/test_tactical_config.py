"""The tactical settings: presets, YAML mappings, strict errors naming the key."""

import pytest

from hgtp_sumo.config.base import ConfigError
from hgtp_sumo.config.tactical import TacticalConfig


def test_paper_preset_has_the_authors_magnitudes_in_si():
    c = TacticalConfig.preset("paper")
    assert c.horizon_steps == 5 and c.dt_s == 0.1
    a, h = c.leader, c.follower
    assert (a.lane, tuple(a.lane_gains), a.edge, a.other_car, a.behind, a.control, a.terminal_scale) == \
        (1.0, (1.0, 4.0), -50.0, -60.0, -3.0, -0.1, 5.0)
    assert h.behind == 0.0 and a.goal_speed_mps == 35.0 and h.goal_speed_mps == 32.0
    # -10 per (vis unit/s)^2 with 28.46 m per unit
    assert a.speed_per_mps2 == pytest.approx(-10.0 * (0.13 / 3.7) ** 2)
    assert a.other_sigma_long_m == pytest.approx(3.98, abs=0.01) and a.other_sigma_lat_m == pytest.approx(0.854, abs=0.001)
    assert c.vehicle.wheelbase_m == 3.0 and c.vehicle.steer_max_rad == 0.0867
    assert (c.vehicle.accel_min_mps2, c.vehicle.accel_max_mps2) == (-5.0, 2.5)
    long_ = TacticalConfig.preset("paper_long")
    assert long_.horizon_steps == 20 and tuple(long_.solver.inits) == ("left", "straight", "right")


def test_mapping_overrides_and_errors():
    c = TacticalConfig.from_mapping({"preset": "paper", "leader": {"behind": -5.0}, "solver": {"ibr_rounds": 2}})
    assert c.leader.behind == -5.0 and c.leader.other_car == -60.0 and c.solver.ibr_rounds == 2
    with pytest.raises(ConfigError, match="leader.unknown_weight"):
        TacticalConfig.from_mapping({"preset": "paper", "leader": {"unknown_weight": 1.0}})
    with pytest.raises(ConfigError, match="solver.inits"):
        TacticalConfig.from_mapping({"solver": {"inits": ["left", "left"]}})
    with pytest.raises(ConfigError, match="horizon_steps"):
        TacticalConfig.from_mapping({"horizon_steps": "5"})  # strict: no str -> int coercion
    with pytest.raises(ConfigError, match="preset"):
        TacticalConfig.preset("fast")
