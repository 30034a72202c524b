"""The fast DP kernel against the literal pure-Python Algorithm 1 and against exact special cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgtp_sumo.config.strategic import RewardWeights, StrategicConfig
from hgtp_sumo.strategic.game import action_grid, build_game, control_reward, state_reward
from hgtp_sumo.strategic.reference import solve_reference
from hgtp_sumo.strategic.solve import solve


def _sq(cfg, a):
    return a[:, :, 0, :] if cfg.dim == 3 else a


@pytest.mark.parametrize("beta", [1.0, 40.0, "inf"])
@pytest.mark.parametrize("leader", ["paper", "3x3"])
def test_kernel_equals_reference_3d(small_3d, beta, leader):
    # 3D games with five follower accelerations use the plane kernel for any leader action set
    extra = {} if leader == "paper" else dict(leader_lat_rate_mps=[-2.0, 0.0, 1.0], leader_accel_mps2=[-2.5, 0.0, 2.5])
    cfg = small_3d(beta=beta, **extra)
    fast = solve(cfg)
    ref = solve_reference(cfg)
    assert np.abs(fast.leader - _sq(cfg, ref.leader)).max() <= 1e-9
    assert np.abs(fast.follower - _sq(cfg, ref.follower)).max() <= 1e-9
    np.testing.assert_array_equal(fast.leader_policy, _sq(cfg, ref.leader_policy))
    np.testing.assert_array_equal(fast.follower_policy, _sq(cfg, ref.follower_policy))
    assert fast.diagnostics.finite


@pytest.mark.parametrize("beta", [1.0, "inf"])
def test_kernel_equals_reference_4d(small_4d, beta):
    cfg = small_4d(beta=beta)
    fast = solve(cfg)
    ref = solve_reference(cfg)
    assert np.abs(fast.leader - ref.leader).max() <= 1e-9
    assert np.abs(fast.follower - ref.follower).max() <= 1e-9
    np.testing.assert_array_equal(fast.leader_policy, ref.leader_policy)
    np.testing.assert_array_equal(fast.follower_policy, ref.follower_policy)
    # the game is non-trivial: values vary and the leader uses several actions
    assert np.ptp(fast.leader) > 10.0 and len(np.unique(fast.leader_policy)) > 3


def test_kernel_equals_reference_euler_no_terminal(small_4d):
    cfg = small_4d(position_update="euler", terminal_state_reward=False, beta=0.3)
    fast = solve(cfg)
    ref = solve_reference(cfg)
    assert np.abs(fast.leader - ref.leader).max() <= 1e-9
    assert np.abs(fast.follower - ref.follower).max() <= 1e-9
    np.testing.assert_array_equal(fast.leader_policy, ref.leader_policy)


@pytest.mark.parametrize("dim", [3, 4])
def test_result_does_not_depend_on_the_thread_split(small_3d, small_4d, dim, monkeypatch):
    # the backward step runs as one share of the grid tasks per thread (NUMBA_NUM_THREADS)
    import numba

    cfg = (small_3d if dim == 3 else small_4d)(beta=1.0)
    tables = []
    for n in (1, 2, 5):
        monkeypatch.setattr(numba.config, "NUMBA_NUM_THREADS", n)
        tables.append(solve(cfg))
    for t in tables[1:]:
        np.testing.assert_array_equal(t.leader, tables[0].leader)
        np.testing.assert_array_equal(t.follower, tables[0].follower)
        np.testing.assert_array_equal(t.leader_policy, tables[0].leader_policy)
        np.testing.assert_array_equal(t.follower_policy, tables[0].follower_policy)


def test_zero_rewards_give_zero_values(small_4d):
    cfg = small_4d(leader_weights=RewardWeights().model_dump(), follower_weights=RewardWeights().model_dump())
    t = solve(cfg)
    assert np.all(t.leader == 0.0) and np.all(t.follower == 0.0)
    assert np.all(t.leader_k1 == 0.0)


def _lateral_dp(cfg: StrategicConfig, w: RewardWeights, player: str, nodes: np.ndarray, beta: float | None):
    """Single-player DP over one lateral axis; beta None: maximiser, else Boltzmann expectation."""
    if player == "leader":
        acts = action_grid(cfg.leader_lat_rate_mps, cfg.leader_accel_mps2)
        r = state_reward(cfg, w, 0.0, nodes, cfg.follower_lane_d_m, 0.0, "leader")
    else:
        acts = action_grid(cfg.follower_lat_rate_mps, cfg.follower_accel_mps2)
        r = state_reward(cfg, w, 0.0, 0.0, nodes, 0.0, "follower")
    c = control_reward(cfg, w, acts)
    v = r.copy() if cfg.terminal_state_reward else np.zeros_like(nodes)
    for _ in range(cfg.horizon_steps):
        nxt = np.clip(nodes[:, None] + cfg.dt_s * acts[None, :, 0], nodes[0], nodes[-1])
        q = c[None, :] + np.interp(nxt, nodes, v)
        if beta is None:
            v = r + q.max(axis=1)
        else:
            p = np.exp(beta * (q - q.max(axis=1, keepdims=True)))
            p /= p.sum(axis=1, keepdims=True)
            v = r + (p * q).sum(axis=1)
    return v


def test_decoupled_game_equals_two_single_player_dps(small_4d):
    # No term couples the players (no collision, behind or speed terms): the leader solves its own
    # lateral problem, the follower its own Boltzmann-rational one.
    # (nested overrides merge key by key, so start from all-zero weights)
    lw = RewardWeights(constant=5.0, control=-0.4, lane=2.0, left_lane_bonus=0.5, fence=-20.0).model_dump()
    fw = RewardWeights(constant=-1.0, control=-0.2, lane=1.0, left_lane_bonus=3.0, fence=-50.0).model_dump()
    cfg = small_4d(leader_weights=lw, follower_weights=fw, beta=0.7, horizon_steps=4,
                   d_leader_axis={"n": 7}, d_follower_axis={"n": 6})
    t = solve(cfg)
    a_nodes = t.lo[1] + t.step[1] * np.arange(t.shape[1])
    h_nodes = t.lo[2] + t.step[2] * np.arange(t.shape[2])
    va = _lateral_dp(cfg, cfg.leader_weights, "leader", a_nodes, None)
    vh = _lateral_dp(cfg, cfg.follower_weights, "follower", h_nodes, cfg.beta_value)
    np.testing.assert_allclose(t.leader, np.broadcast_to(va[None, :, None, None], t.leader.shape), atol=1e-9)
    np.testing.assert_allclose(t.follower, np.broadcast_to(vh[None, None, :, None], t.follower.shape), atol=1e-9)


@pytest.mark.parametrize("dim", [3, 4])
def test_large_beta_equals_deterministic_follower(small_3d, small_4d, dim):
    # beta = 1e7 underflows the shared-maximum normaliser almost everywhere: the kernels' exact
    # per-action path (the 3D plane kernel's and the general one's) carries the result
    make = small_3d if dim == 3 else small_4d
    det = solve(make(beta="inf"))
    big = solve(make(beta=1e7))
    soft = solve(make(beta=0.05))
    assert np.abs(big.leader - det.leader).max() < 1e-6
    assert np.abs(big.follower - det.follower).max() < 1e-6
    np.testing.assert_array_equal(big.leader_policy, det.leader_policy)
    # ...while a very noisy follower changes the game
    assert np.abs(soft.follower - det.follower).max() > 1.0


def test_values_finite_on_paper_grids_with_projection(paper_3d_table, paper_4d_table):
    # off-grid next states are projected onto the grid: no -inf anywhere (the authors' 3D had 5.5%)
    for t in (paper_3d_table, paper_4d_table):
        assert np.all(np.isfinite(t.leader)) and np.all(np.isfinite(t.follower))
        assert t.diagnostics.finite
        assert t.diagnostics.evals == int(np.prod(t.shape)) * 25 * t.follower_actions.shape[0] * 10


def test_one_step_queries_agree_with_the_k0_backup_at_nodes(small_4d):
    t = solve(small_4d())
    rng = np.random.default_rng(5)
    for _ in range(15):
        idx = tuple(int(rng.integers(0, n)) for n in t.shape)
        s = t.lo + t.step * np.array(idx)
        assert t.leader_action(s) == t.leader_policy[idx]
        p = t.follower_action_probs(s, int(t.leader_policy[idx]))
        assert p.shape == (t.follower_actions.shape[0],) and p.sum() == pytest.approx(1.0)
        assert int(np.argmax(p)) == t.follower_policy[idx]


def test_state_reward_values_of_the_paper_preset():
    # one place to see the reward *values* the preset produces (authors' units converted to SI)
    cfg = StrategicConfig.preset("paper_4d")
    w = cfg.leader_weights
    # AV alone in the left lane centre far ahead at the goal relative speed: 100 + 4 - fence
    r = state_reward(cfg, w, 40.0, 3.7, 0.0, 3.0, "leader")
    fence = 50.0 / (1.0 + math.exp(cfg.fence_scale_per_m * 1.85))  # nearer edge; the far one ~0
    assert float(r) == pytest.approx(100.0 + 4.0 * 1.0 + math.exp(-(3.7**2) / (2 * 0.925**2)) - fence, abs=1e-3)
    # the fence sigmoid is 0.1 at 0.3 lane widths inside an edge (the authors' fenceRefCost)
    assert 1.0 / (1.0 + math.exp(cfg.fence_scale_per_m * 0.3 * 3.7)) == pytest.approx(0.1, rel=1e-12)
    # behind the human in her lane costs 3 per step, beside her almost nothing
    behind_same = state_reward(cfg, w, -30.0, 3.7, 3.7, 3.0, "leader") - state_reward(cfg, w, 30.0, 3.7, 3.7, 3.0, "leader")
    behind_other = state_reward(cfg, w, -30.0, 0.0, 3.7, 3.0, "leader") - state_reward(cfg, w, 30.0, 0.0, 3.7, 3.0, "leader")
    assert float(behind_same) == pytest.approx(-3.0, abs=0.01)
    assert abs(float(behind_other)) < 0.01
    # control effort is -0.1 per squared fraction of the action bounds
    c = control_reward(cfg, w, np.array([[cfg.leader_lat_rate_mps[-1], cfg.leader_accel_mps2[0]]]))
    assert c[0] == pytest.approx(-0.2)
    g = build_game(cfg)
    assert g.r_state_leader.shape == (75, 12, 12, 21)
