"""The strategic game as arrays: grid, action sets, rewards and one-step dynamics (SI, road frame).

Notation (see :mod:`hgtp_sumo.config.strategic` for the equations): the solver always works on a
4-axis grid ``[x_rel, d_A, d_H, v_rel]``; a 3D game is the special case with a single-node ``d_H``
axis at the human's lane and the single follower lateral rate 0. One step of length ``dt``::

    v_rel+ = v_rel + dt * (a_A - a_H - alpha * v_rel)
    x_rel+ = x_rel + dt * (v_rel + v_rel+) / 2     ("trapezoid", the default; "euler": dt * v_rel)
    d_A+   = d_A + dt * w_A,   d_H+ = d_H + dt * w_H

An action index is ``i_lat * n_accel + i_accel``; the action arrays have columns
``[lat_rate_mps, accel_mps2]``. Rewards split into a state part ``r(s)`` (evaluated at the state a
step starts from) and a control part ``c(action)``, so ``r(s, a_A, a_H) = r(s) + c(a)`` per player.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config.strategic import RewardWeights, StrategicConfig


@dataclass(frozen=True)
class GameArrays:
    """Everything the DP kernels need, as plain arrays (4-axis grid, C order)."""

    lo: np.ndarray  # (4,) grid lower corner [m, m, m, m/s]
    step: np.ndarray  # (4,) node spacing (1.0 on a single-node axis)
    shape: np.ndarray  # (4,) int64 nodes per axis
    leader_actions: np.ndarray  # (nA, 2) [lat_rate_mps, accel_mps2]
    follower_actions: np.ndarray  # (nH, 2)
    r_state_leader: np.ndarray  # (nx, nyA, nyH, nv) state reward of the leader per step
    r_state_follower: np.ndarray  # (nx, nyA, nyH, nv)
    c_leader: np.ndarray  # (nA,) control reward of each leader action
    c_follower: np.ndarray  # (nH,)
    dt: float
    alpha: float
    beta: float  # math.inf for the deterministic follower
    horizon: int
    terminal: bool
    trapezoid: bool  # position update: trapezoid (True) or explicit Euler


def axis_nodes(lo: float, step: float, n: int) -> np.ndarray:
    """Node coordinates ``lo + i * step``, shape (n,)."""
    return lo + step * np.arange(n, dtype=np.float64)


def action_grid(lat: tuple[float, ...], acc: tuple[float, ...]) -> np.ndarray:
    """All (lateral rate, acceleration) pairs, index ``i_lat * len(acc) + i_acc``; shape (n, 2)."""
    lat_a = np.asarray(lat, dtype=np.float64)
    acc_a = np.asarray(acc, dtype=np.float64)
    return np.stack([np.repeat(lat_a, acc_a.size), np.tile(acc_a, lat_a.size)], axis=1)


def _sigmoid(z: np.ndarray) -> np.ndarray:
    # 1 / (1 + exp(z)) without overflow warnings.
    return 0.5 * (1.0 - np.tanh(0.5 * z))


def state_reward(cfg: StrategicConfig, w: RewardWeights, x_rel: np.ndarray, d_a: np.ndarray,
                 d_h: np.ndarray, v_rel: np.ndarray, player: str) -> np.ndarray:
    """State part of one player's per-step reward at states (broadcast arrays, SI).

    ``d_own`` is the player's own lateral position (``d_a`` for the leader, ``d_h`` for the
    follower); ``x_own = x_rel`` for the leader and ``-x_rel`` for the follower.
    """
    d_own = d_a if player == "leader" else d_h
    x_own = x_rel if player == "leader" else -x_rel
    r = np.zeros(np.broadcast(x_rel, d_a, d_h, v_rel).shape)
    r += w.constant
    if w.lane != 0.0:
        lane = np.zeros_like(r)
        for i, c in enumerate(cfg.lane_centres_m):
            gain = 1.0 + w.left_lane_bonus if i == cfg.bonus_lane else 1.0
            lane = lane + gain * np.exp(-((d_own - c) ** 2) / (2.0 * cfg.lane_sigma_m**2))
        r = r + w.lane * lane
    if w.fence != 0.0:
        right, left = cfg.road_edges_m
        fence = _sigmoid(cfg.fence_scale_per_m * (d_own - right)) + _sigmoid(cfg.fence_scale_per_m * (left - d_own))
        r = r + w.fence * fence
    if w.collision != 0.0:
        g = np.exp(-0.5 * (x_rel / cfg.collision_length_m) ** 2 - 0.5 * ((d_a - d_h) / cfg.collision_width_m) ** 2)
        r = r + w.collision * g
    if w.speed != 0.0:
        r = r + w.speed * (v_rel - cfg.goal_v_rel_mps) ** 2
    if w.behind != 0.0:
        # behind the other car *in its lane*: a longitudinal sigmoid times a lateral window
        hw, k = cfg.behind_lateral_half_width_m, cfg.behind_slope_per_m
        dy = d_a - d_h
        window = _sigmoid(-k * (dy + hw)) * _sigmoid(k * (dy - hw))
        r = r + w.behind * _sigmoid(k * x_own) * window
    return r


def control_reward(cfg: StrategicConfig, w: RewardWeights, actions: np.ndarray) -> np.ndarray:
    """Control part of the per-step reward for each action row ``[lat_rate, accel]``; shape (n,)."""
    lat = actions[:, 0] / cfg.control_ref_lat_rate_mps
    acc = actions[:, 1] / cfg.control_ref_accel_mps2
    return w.control * (lat**2 + acc**2)


def grid4(cfg: StrategicConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lo, step, shape) of the 4-axis solver grid (3D: single-node d_H axis at the human's lane)."""
    ax = cfg.axes()
    if cfg.dim == 3:
        x_ax, da_ax, v_ax = ax
        lo = [x_ax.lo, da_ax.lo, cfg.follower_lane_d_m, v_ax.lo]
        step = [x_ax.step, da_ax.step, 1.0, v_ax.step]
        shape = [x_ax.n, da_ax.n, 1, v_ax.n]
    else:
        lo = [a.lo for a in ax]
        step = [a.step for a in ax]
        shape = [a.n for a in ax]
    return np.array(lo, dtype=np.float64), np.array(step, dtype=np.float64), np.array(shape, dtype=np.int64)


def build_game(cfg: StrategicConfig) -> GameArrays:
    """Arrays of the game of ``cfg`` (state rewards tabulated at every grid node)."""
    lo, step, shape = grid4(cfg)
    nodes = [axis_nodes(lo[i], step[i], int(shape[i])) for i in range(4)]
    x, da, dh, v = np.meshgrid(*nodes, indexing="ij")
    la = action_grid(cfg.leader_lat_rate_mps, cfg.leader_accel_mps2)
    fa = action_grid(cfg.follower_lat_rate_mps, cfg.follower_accel_mps2)
    return GameArrays(
        lo=lo, step=step, shape=shape, leader_actions=la, follower_actions=fa,
        r_state_leader=np.ascontiguousarray(state_reward(cfg, cfg.leader_weights, x, da, dh, v, "leader")),
        r_state_follower=np.ascontiguousarray(state_reward(cfg, cfg.follower_weights, x, da, dh, v, "follower")),
        c_leader=control_reward(cfg, cfg.leader_weights, la),
        c_follower=control_reward(cfg, cfg.follower_weights, fa),
        dt=cfg.dt_s, alpha=cfg.alpha_per_s, beta=cfg.beta_value, horizon=cfg.horizon_steps,
        terminal=cfg.terminal_state_reward, trapezoid=cfg.position_update == "trapezoid",
    )


def position_update(x, v, v_next, dt: float, trapezoid: bool):
    """x_rel+ from x_rel, v_rel and v_rel+ (broadcast arrays): trapezoid or explicit Euler."""
    return x + dt * 0.5 * (v + v_next) if trapezoid else x + dt * v + 0.0 * v_next


def step_state(s4: np.ndarray, a_leader: np.ndarray, a_follower: np.ndarray, dt: float, alpha: float,
               trapezoid: bool = True) -> np.ndarray:
    """One step of the 4-axis dynamics for states ``(..., 4)`` and action rows ``[lat, accel]``."""
    s4 = np.asarray(s4, dtype=np.float64)
    shape = np.broadcast_shapes(s4.shape, np.shape(a_leader)[:-1] + (4,), np.shape(a_follower)[:-1] + (4,))
    out = np.empty(shape)
    v_next = s4[..., 3] + dt * (a_leader[..., 1] - a_follower[..., 1] - alpha * s4[..., 3])
    out[..., 0] = position_update(s4[..., 0], s4[..., 3], v_next, dt, trapezoid)
    out[..., 1] = s4[..., 1] + dt * a_leader[..., 0]
    out[..., 2] = s4[..., 2] + dt * a_follower[..., 0]
    out[..., 3] = v_next
    return out
