"""Settings of the strategic game (Fisac et al. 2019, Sec. III-B and Algorithm 1), with presets.

Every number the strategic dynamic program uses is a field here, in SI units (m, s, m/s, m/s^2)
and in the road frame (docs/design.md, 'Road frame') (``d`` lateral from the centre of the right lane, + to the left).

State and dynamics (step ``dt_s``, ``dim`` 3 or 4)::

    3D  s = [x_rel, d_A, v_rel]          4D  s = [x_rel, d_A, d_H, v_rel]
    x_rel' = v_rel,  d_A' = w_A,  d_H' = w_H (4D),  v_rel' = a_A - a_H - alpha * v_rel

discretised with the actions held for one step: ``v_rel+ = v_rel + dt (a_A - a_H - alpha v_rel)``,
``x_rel+ = x_rel + dt (v_rel + v_rel+) / 2`` (``position_update: trapezoid``; ``euler`` uses
``dt v_rel``), ``d+ = d + dt w``.

with ``x_rel = s_A - s_H`` and ``v_rel = v_A - v_H``; in 3D the human stays at ``follower_lane_d_m``.

Per-step reward of each player (leader = AV, follower = human), a weighted sum of named terms
(:class:`RewardWeights`); the state part is evaluated at the state the step starts from, and the
state part of the terminal state is added once more (``terminal_state_reward``)::

    r = constant
      + control   * ((w / control_ref_lat_rate_mps)^2 + (a / control_ref_accel_mps2)^2)
      + lane      * sum_l g_l exp(-(d - c_l)^2 / (2 lane_sigma_m^2)),  g_left = 1 + left_lane_bonus
      + fence     * sum_e 1 / (1 + exp(fence_scale_per_m * (distance of d inside edge e)))
      + collision * exp(-x_rel^2 / (2 collision_length_m^2) - (d_A - d_H)^2 / (2 collision_width_m^2))
      + speed     * (v_rel - (goal_speed_leader_mps - goal_speed_follower_mps))^2
      + behind    * S(k x_rel_own) * S(-k (dy + hw)) * S(k (dy - hw)),   S(z) = 1 / (1 + exp(z))

where ``x_rel_own`` is the player's own position relative to the other (``x_rel`` for the leader,
``-x_rel`` for the follower), ``dy = d_A - d_H``, ``k = behind_slope_per_m`` and
``hw = behind_lateral_half_width_m``: "behind" is ~1 when the player is behind the other car *in
its lane* (|dy| < hw) and ~0 otherwise.

Presets ``paper_3d`` and ``paper_4d`` reproduce the authors' settings (their ``.mat`` files'
``config`` fields, converted from their "vis units" by :func:`_authors_to_si`, the one place where
their units appear in the package). Use ``StrategicConfig.preset("paper_4d", beta=0.5)`` in code, or
in YAML a mapping ``{preset: paper_4d, beta: 0.5, leader_weights: {behind: -2.0}}``: the preset's
values with the given keys replaced (nested sections are merged key by key), validated strictly.

``beta`` is the follower's Boltzmann rationality [1/reward]; the string ``"inf"`` means the
deterministic best response (ties: the first action within 1e-9 of the best).
"""

from __future__ import annotations

import math
from typing import Any, Literal, Mapping

from pydantic import Field, field_validator, model_validator

from .base import PresetConfig, Seq, Strict, stable_hash

#: Bumped whenever the solver's numerics change, so that cached tables of older solvers miss.
SOLVER_VERSION = 3  # 3: the 3D plane kernel (a different summation order in the last bits of 3D tables)

#: Tolerance of the one tie-breaking rule used everywhere: the first action within this of the best.
TIE_TOL = 1e-9


class Axis(Strict):
    """One grid axis: ``n`` equally spaced nodes from ``lo`` to ``hi`` (both included)."""

    lo: float
    hi: float
    n: int = Field(ge=1, le=100_000)

    @model_validator(mode="after")
    def _ordered(self) -> "Axis":
        if self.n >= 2 and not self.hi > self.lo:
            raise ValueError(f"hi ({self.hi}) must be greater than lo ({self.lo}) when n >= 2")
        if self.n == 1 and self.hi != self.lo:
            raise ValueError("an axis with n = 1 must have hi == lo")
        return self

    @property
    def step(self) -> float:
        """Node spacing (1.0 for a single-node axis, never used for interpolation there)."""
        return (self.hi - self.lo) / (self.n - 1) if self.n > 1 else 1.0


class RewardWeights(Strict):
    """Weights of one player's named reward terms (see the module docstring for each feature)."""

    constant: float = 0.0
    control: float = 0.0
    lane: float = 0.0
    left_lane_bonus: float = Field(default=0.0, ge=-1.0)
    fence: float = 0.0
    collision: float = 0.0
    speed: float = 0.0
    behind: float = 0.0


def _authors_to_si() -> dict[str, Any]:
    """The authors' DP settings (``config`` of their ``.mat`` files) converted to SI.

    Their unit of length is the "vis unit": ``metersToCustom`` = 0.13 / 3.7 units per metre; their
    lateral axis points right with the left lane at 0 (not used here: only magnitudes convert).
    """
    m_per_u = 3.7 / 0.13  # 28.4615 m per vis unit (lane width 0.13 units = 3.7 m)
    lane_w = 3.7
    fence_ref_cost, fence_ref_fraction = 0.1, 0.3
    return dict(
        dt_s=0.5,
        horizon_steps=10,
        alpha_per_s=0.016745192307692,
        lat_rate_max_mps=0.08666666666666667 * m_per_u,  # uRB(1,:) = 0.13 / 1.5 units/s
        accel_max_mps2=0.0878 * m_per_u,  # uRB(2,:), uHB
        lane_sigma_m=lane_w / 4.0,  # sigmaLane = laneW / 4
        # sigmoid that is fenceRefCost at fenceRefFraction lane widths inside the edge
        # (fenceScale = 56.339 /unit = log(1/0.1 - 1) / (0.3 * 0.13)).
        fence_scale_per_m=math.log(1.0 / fence_ref_cost - 1.0) / (fence_ref_fraction * lane_w),
        collision_length_m=0.14 * m_per_u,  # ch
        collision_width_m=0.03 * m_per_u,  # cw
        behind_slope_per_m=100.0 / m_per_u,  # behind_slope 100 per unit
        x_half_3d_m=2.0 * m_per_u,
        x_half_4d_m=1.5 * m_per_u,
        v_half_mps=0.3864 * m_per_u,
        speed_weight_per_mps2=-10.0 / m_per_u**2,  # thetaR(5) = -10 per (unit/s)^2
    )


class StrategicConfig(PresetConfig):
    """Every setting of the strategic dynamic program (SI, road frame); see the module docstring."""

    dim: Literal[3, 4] = 3
    beta: float | Literal["inf"] = 1.0
    dt_s: float = Field(default=0.5, gt=0.0, le=10.0)
    horizon_steps: int = Field(default=10, ge=1, le=1000)
    terminal_state_reward: bool = True
    position_update: Literal["trapezoid", "euler"] = "trapezoid"

    x_rel_axis: Axis
    d_leader_axis: Axis
    #: 4D only; in 3D it must be None (the follower stays at ``follower_lane_d_m``).
    d_follower_axis: Axis | None = None
    v_rel_axis: Axis

    leader_lat_rate_mps: Seq[float]
    leader_accel_mps2: Seq[float]
    #: 3D: must be ``[0.0]`` (the human keeps her lane).
    follower_lat_rate_mps: Seq[float]
    follower_accel_mps2: Seq[float]

    alpha_per_s: float = Field(default=0.016745192307692, ge=0.0)
    lane_centres_m: Seq[float] = (0.0, 3.7)
    #: Index into ``lane_centres_m`` of the lane carrying ``left_lane_bonus``.
    bonus_lane: int = Field(default=1, ge=0)
    lane_sigma_m: float = Field(default=0.925, gt=0.0)
    road_edges_m: Seq[float] = (-1.85, 5.55)
    fence_scale_per_m: float = Field(default=1.9795, gt=0.0)
    collision_length_m: float = Field(default=3.9846, gt=0.0)
    collision_width_m: float = Field(default=0.8538, gt=0.0)
    behind_slope_per_m: float = Field(default=3.5135, gt=0.0)
    behind_lateral_half_width_m: float = Field(default=1.85, gt=0.0)
    goal_speed_leader_mps: float = 35.0
    goal_speed_follower_mps: float = 32.0
    control_ref_lat_rate_mps: float = Field(default=2.4667, gt=0.0)
    control_ref_accel_mps2: float = Field(default=2.4989, gt=0.0)
    follower_lane_d_m: float = 3.7

    leader_weights: RewardWeights = RewardWeights()
    follower_weights: RewardWeights = RewardWeights()

    # ------------------------------------------------------------------------------ validation
    @field_validator("beta")
    @classmethod
    def _beta_positive(cls, v: float | str) -> float | str:
        if isinstance(v, float) and not v > 0.0:
            raise ValueError("beta must be > 0 (or the string 'inf')")
        return v

    @field_validator("leader_lat_rate_mps", "leader_accel_mps2", "follower_lat_rate_mps", "follower_accel_mps2")
    @classmethod
    def _actions(cls, v: tuple[float, ...]) -> tuple[float, ...]:
        if not 1 <= len(v) <= 15:
            raise ValueError("expected 1 to 15 action values")
        if len(set(v)) != len(v):
            raise ValueError("action values must be distinct")
        return v

    @field_validator("road_edges_m")
    @classmethod
    def _edges(cls, v: tuple[float, ...]) -> tuple[float, ...]:
        if len(v) != 2 or not v[1] > v[0]:
            raise ValueError("expected [right_edge_m, left_edge_m] with left > right")
        return v

    @model_validator(mode="after")
    def _consistent(self) -> "StrategicConfig":
        if self.dim == 3:
            if self.d_follower_axis is not None:
                raise ValueError("d_follower_axis: must be null for dim 3 (the human keeps her lane)")
            if tuple(self.follower_lat_rate_mps) != (0.0,):
                raise ValueError("follower_lat_rate_mps: must be [0.0] for dim 3 (the human keeps her lane)")
        elif self.d_follower_axis is None:
            raise ValueError("d_follower_axis: required for dim 4")
        if not len(self.lane_centres_m) >= 1:
            raise ValueError("lane_centres_m: expected at least one lane")
        if self.bonus_lane >= len(self.lane_centres_m):
            raise ValueError(f"bonus_lane: {self.bonus_lane} is not an index of lane_centres_m")
        n_states = self.x_rel_axis.n * self.d_leader_axis.n * self.v_rel_axis.n
        if self.d_follower_axis is not None:
            n_states *= self.d_follower_axis.n
        if n_states > 20_000_000:
            raise ValueError(f"the grid has {n_states} states; at most 20 million are allowed")
        return self

    # ------------------------------------------------------------------------------ derived
    @property
    def beta_value(self) -> float:
        """``beta`` as a float (``math.inf`` for ``"inf"``)."""
        return math.inf if self.beta == "inf" else float(self.beta)

    @property
    def goal_v_rel_mps(self) -> float:
        """Goal relative speed of the speed term [m/s]."""
        return self.goal_speed_leader_mps - self.goal_speed_follower_mps

    def axes(self) -> tuple[Axis, ...]:
        """Grid axes in state order (3D: x_rel, d_A, v_rel; 4D: x_rel, d_A, d_H, v_rel)."""
        if self.dim == 3:
            return (self.x_rel_axis, self.d_leader_axis, self.v_rel_axis)
        assert self.d_follower_axis is not None
        return (self.x_rel_axis, self.d_leader_axis, self.d_follower_axis, self.v_rel_axis)

    def content_hash(self) -> str:
        """Stable hash of every setting plus the solver version: the key of a cached table."""
        return stable_hash({"solver_version": SOLVER_VERSION, "config": self.model_dump(mode="json")}, n_hex=16)

    # ------------------------------------------------------------------------------ presets
    @classmethod
    def presets(cls) -> Mapping[str, Any]:
        return PRESETS


def _paper(dim: int) -> dict[str, Any]:
    a = _authors_to_si()
    w, acc = a["lat_rate_max_mps"], a["accel_max_mps2"]
    lat5 = [-w, -w / 2, 0.0, w / 2, w]
    acc5 = [-acc, -acc / 2, 0.0, acc / 2, acc]
    x_half = a["x_half_3d_m"] if dim == 3 else a["x_half_4d_m"]
    n_x, n_d, n_v = (101, 17, 43) if dim == 3 else (75, 12, 21)
    d_axis = dict(lo=-1.85, hi=5.55, n=n_d)
    common_terms = dict(control=-0.1, fence=-50.0, collision=-60.0)
    if dim == 3:
        # The 3D file's human only pays for her control and for collisions (her lane is fixed, and
        # her value there is ~ -0.48, so no constant); the AV has no speed term in that file.
        leader = dict(constant=100.0, lane=1.0, left_lane_bonus=3.0, behind=-3.0, **common_terms)
        follower = dict(control=-0.1, collision=-60.0)
    else:
        leader = dict(constant=100.0, lane=1.0, left_lane_bonus=3.0, behind=-3.0,
                      speed=a["speed_weight_per_mps2"], **common_terms)
        follower = dict(constant=100.0, lane=1.0, left_lane_bonus=3.0, **common_terms)
    return dict(
        dim=dim, beta=1.0, dt_s=a["dt_s"], horizon_steps=a["horizon_steps"], terminal_state_reward=True,
        position_update="trapezoid",
        x_rel_axis=dict(lo=-x_half, hi=x_half, n=n_x),
        d_leader_axis=d_axis,
        d_follower_axis=None if dim == 3 else d_axis,
        v_rel_axis=dict(lo=-a["v_half_mps"], hi=a["v_half_mps"], n=n_v),
        leader_lat_rate_mps=lat5, leader_accel_mps2=acc5,
        follower_lat_rate_mps=[0.0] if dim == 3 else lat5, follower_accel_mps2=acc5,
        alpha_per_s=a["alpha_per_s"],
        lane_centres_m=[0.0, 3.7], bonus_lane=1, lane_sigma_m=a["lane_sigma_m"],
        road_edges_m=[-1.85, 5.55], fence_scale_per_m=a["fence_scale_per_m"],
        collision_length_m=a["collision_length_m"], collision_width_m=a["collision_width_m"],
        behind_slope_per_m=a["behind_slope_per_m"], behind_lateral_half_width_m=3.7 / 2.0,
        goal_speed_leader_mps=35.0, goal_speed_follower_mps=32.0,
        control_ref_lat_rate_mps=w, control_ref_accel_mps2=acc,
        follower_lane_d_m=3.7,
        leader_weights=leader, follower_weights=follower,
    )


def _resolved(dim: int) -> dict[str, Any]:
    # every field present, so that overrides of fields the preset leaves at their defaults merge
    return StrategicConfig.model_validate(_paper(dim)).model_dump()


#: Named presets: functions returning the full (every field) plain-data form of the settings.
PRESETS = {"paper_3d": lambda: _resolved(3), "paper_4d": lambda: _resolved(4)}
