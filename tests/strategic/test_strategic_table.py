"""ValueTable look-ups, state map, save/load, and the config presets."""

from __future__ import annotations

import numpy as np
import pytest

from hgtp_sumo.config.base import ConfigError
from hgtp_sumo.config.strategic import StrategicConfig
from hgtp_sumo.strategic.interp import interp_value_grad
from hgtp_sumo.strategic.solve import solve
from hgtp_sumo.strategic.table import TableError, ValueTable


def test_value_and_gradient_of_the_table(small_3d):
    t = solve(small_3d())
    idx = (3, 2, 1)
    node = t.lo + t.step * np.array(idx)
    assert t.value(node) == pytest.approx(t.leader[idx], abs=1e-12)
    assert t.value(node, "follower") == pytest.approx(t.follower[idx], abs=1e-12)
    x = node + 0.37 * t.step
    v, g = t.value_grad(x)
    h = 1e-6
    for i in range(3):
        e = np.zeros(3)
        e[i] = h
        assert g[i] == pytest.approx((t.value(x + e) - t.value(x - e)) / (2 * h), rel=1e-5, abs=1e-6)
    xs = np.stack([x, node])
    vs, gs = t.values_grads(xs)
    assert vs[0] == pytest.approx(v) and np.allclose(gs[0], g)
    np.testing.assert_allclose(t.values(xs, "follower"), [t.value(x, "follower"), t.follower[idx]])
    # the flat views are what numba code uses
    gbuf = np.empty(3)
    assert interp_value_grad(t.leader_flat, t.lo, t.step, t.shape, x, gbuf) == pytest.approx(v)
    assert t.leader_flat.flags.c_contiguous and t.leader_flat.dtype == np.float64
    with pytest.raises(ValueError):
        t.value(np.zeros(4))
    with pytest.raises(ValueError):
        t.value(x, player="ego")


def test_strategic_state_map_is_linear(small_3d, small_4d):
    ego = np.array([[100.0, 0.2, 0.01, 30.0], [105.0, 0.5, 0.0, 31.0]])
    hum = np.array([[90.0, 3.6, 0.0, 28.0], [94.0, 3.7, 0.0, 28.5]])
    for t in (solve(small_3d(horizon_steps=1)), solve(small_4d(horizon_steps=1))):
        s = t.strategic_state(ego, hum)
        expect = [[10.0, 0.2, 2.0], [11.0, 0.5, 2.5]] if t.dim == 3 else [[10.0, 0.2, 3.6, 2.0], [11.0, 0.5, 3.7, 2.5]]
        np.testing.assert_allclose(s, expect)
        np.testing.assert_allclose(t.strategic_state(ego[0], hum[0]), expect[0])
        np.testing.assert_allclose(t.strategic_state_jacobian() @ np.concatenate([ego[1], hum[1]]), expect[1])


def test_action_grids_columns(paper_4d_table):
    t = paper_4d_table
    assert t.leader_actions.shape == (25, 2) and t.follower_actions.shape == (25, 2)
    np.testing.assert_allclose(sorted(set(t.leader_actions[:, 0])), [-2.4667, -1.2333, 0.0, 1.2333, 2.4667], atol=1e-4)
    np.testing.assert_allclose(t.leader_actions[7], [-1.2333333, 0.0], atol=1e-6)  # i_lat=1, i_acc=2


def test_save_load_roundtrip(tmp_path, small_4d):
    t = solve(small_4d())
    p = t.save(tmp_path / "t.npz")
    u = ValueTable.load(p)
    assert u.config == t.config and u.content_hash == t.content_hash
    np.testing.assert_array_equal(u.leader, t.leader)
    np.testing.assert_array_equal(u.follower_k1, t.follower_k1)
    np.testing.assert_array_equal(u.leader_policy, t.leader_policy)
    assert u.diagnostics == t.diagnostics
    assert not list(tmp_path.glob(".*tmp"))  # temp file renamed away
    s = t.lo + 0.3 * t.step
    assert u.follower_action_probs(s, 3) == pytest.approx(t.follower_action_probs(s, 3))


def test_load_rejects_truncated_and_garbage_files(tmp_path, small_3d):
    t = solve(small_3d(horizon_steps=1))
    p = t.save(tmp_path / "t.npz")
    data = p.read_bytes()
    (tmp_path / "half.npz").write_bytes(data[: len(data) // 2])
    (tmp_path / "junk.npz").write_bytes(b"not a zip file")
    for name in ("half.npz", "junk.npz"):
        with pytest.raises(TableError):
            ValueTable.load(tmp_path / name)


def test_presets_overrides_and_yaml_form():
    c = StrategicConfig.preset("paper_4d", beta=0.5, leader_weights={"behind": -2.0})
    assert c.dim == 4 and c.beta == 0.5 and c.leader_weights.behind == -2.0
    assert c.leader_weights.collision == -60.0  # merged, not replaced
    y = StrategicConfig.from_mapping({"preset": "paper_4d", "beta": 0.5, "leader_weights": {"behind": -2.0}})
    assert y == c and y.content_hash() == c.content_hash()
    assert StrategicConfig.preset("paper_4d").content_hash() != c.content_hash()
    assert StrategicConfig.preset("paper_3d", beta="inf").beta_value == float("inf")
    full = StrategicConfig.from_mapping(StrategicConfig.preset("paper_3d").model_dump(mode="json"))
    assert full == StrategicConfig.preset("paper_3d")
    h = full.content_hash()
    assert len(h) == 16 and h == StrategicConfig.preset("paper_3d").content_hash()


@pytest.mark.parametrize("data,key", [
    ({"preset": "paper_5d"}, "preset"),
    ({"preset": "paper_3d", "betta": 1.0}, "betta"),
    ({"preset": "paper_3d", "beta": 0.0}, "beta"),
    ({"preset": "paper_3d", "beta": "infinite"}, "beta"),
    ({"preset": "paper_3d", "beta": "1.0"}, "beta"),
    ({"preset": "paper_3d", "x_rel_axis": {"n": "101"}}, "x_rel_axis.n"),
    ({"preset": "paper_3d", "x_rel_axis": {"lo": 60.0}}, "x_rel_axis"),
    ({"preset": "paper_3d", "follower_lat_rate_mps": [0.0, 1.0]}, "follower_lat_rate_mps"),
    ({"preset": "paper_3d", "d_follower_axis": {"lo": 0.0, "hi": 3.7, "n": 3}}, "d_follower_axis"),
    ({"preset": "paper_4d", "leader_weights": {"lame": 1.0}}, "leader_weights.lame"),
])
def test_bad_config_is_a_clear_error(data, key):
    with pytest.raises(ConfigError) as info:
        StrategicConfig.from_mapping(data, source="s.yaml")
    assert key in str(info.value) and "s.yaml" in str(info.value)
