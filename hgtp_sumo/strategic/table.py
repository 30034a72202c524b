"""ValueTable: the solved strategic values of both players, with value + gradient look-ups.

State order (SI, road frame): 3D ``[x_rel_m, d_leader_m, v_rel_mps]``, 4D
``[x_rel_m, d_leader_m, d_follower_m, v_rel_mps]`` with ``x_rel = s_A - s_H``, ``v_rel = v_A - v_H``.
Values are multilinear interpolants of the grid values (:mod:`hgtp_sumo.strategic.interp`), with
its off-grid policy: coordinates are clamped into the grid, and the gradient along a clamped axis
is 0. The map from vehicle states to the strategic state is linear with a constant Jacobian
(:meth:`ValueTable.strategic_state_jacobian`).

One-step queries (:meth:`follower_action_probs`, :meth:`leader_action`) perform one backup of
Algorithm 1 at a continuous state against the k = 1 values::

    q_H(a_H | a_A) = c_H(a_H) + V_H^1(phi(s, a_A, a_H)),   P(a_H | a_A) ∝ exp(beta q_H)
    q_A(a_A) = c_A(a_A) + sum_H P(a_H | a_A) V_A^1(phi(s, a_A, a_H))
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..version import __version__
from ..config.strategic import TIE_TOL, StrategicConfig
from .game import action_grid, control_reward, step_state
from .interp import interp

AXIS_NAMES_3D = ("x_rel_m", "d_leader_m", "v_rel_mps")
AXIS_NAMES_4D = ("x_rel_m", "d_leader_m", "d_follower_m", "v_rel_mps")
_FORMAT = 1


class TableError(ValueError):
    """A table file that cannot be used (corrupt, partial, or built for other settings)."""


@dataclass(frozen=True)
class SolveDiagnostics:
    """How a table was solved: wall and process CPU time [s] of the backward pass, evaluations."""

    wall_s: float
    evals: int
    evals_per_s: float
    n_states: int
    horizon: int
    n_leader_actions: int
    n_follower_actions: int
    finite: bool
    cpu_s: float = float("nan")  # all threads; wall_s ~ cpu_s / threads on an idle machine


@dataclass(frozen=True, eq=False)
class ValueTable:
    """Strategic values of the leader (AV) and follower (human) on the grid of ``config``.

    Arrays: ``lo``, ``step`` (d,) float64 and ``shape`` (d,) int64 describe the grid (axis order
    :attr:`axis_names`); ``leader``, ``follower`` (shape) are the values at k = 0 and
    ``leader_flat``/``follower_flat`` their C-contiguous 1-D views for numba code;
    ``leader_k1``/``follower_k1`` (and ``*_k1_flat``) the values at k = 1; ``leader_policy`` (shape,
    int16) the leader's action index at k = 0 and ``follower_policy`` the follower's most likely
    action index in response; ``leader_actions`` (nA, 2) / ``follower_actions`` (nH, 2) the action
    grids with columns ``[lat_rate_mps, accel_mps2]`` (index ``i_lat * n_accel + i_accel``).
    """

    config: StrategicConfig
    dim: int
    axis_names: tuple[str, ...]
    lo: np.ndarray
    step: np.ndarray
    shape: np.ndarray
    leader: np.ndarray
    follower: np.ndarray
    leader_k1: np.ndarray
    follower_k1: np.ndarray
    leader_policy: np.ndarray
    follower_policy: np.ndarray
    leader_actions: np.ndarray
    follower_actions: np.ndarray
    content_hash: str
    package_version: str
    diagnostics: SolveDiagnostics
    leader_flat: np.ndarray = field(init=False, repr=False)
    follower_flat: np.ndarray = field(init=False, repr=False)
    leader_k1_flat: np.ndarray = field(init=False, repr=False)
    follower_k1_flat: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("leader", "follower", "leader_k1", "follower_k1"):
            arr = np.ascontiguousarray(getattr(self, name), dtype=np.float64)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
            flat = arr.reshape(-1)
            object.__setattr__(self, name + "_flat", flat)
        for name in ("lo", "step", "shape", "leader_policy", "follower_policy", "leader_actions", "follower_actions"):
            getattr(self, name).setflags(write=False)

    # ------------------------------------------------------------------------------ building
    @classmethod
    def from_solver(cls, config: StrategicConfig, va, vh, va_k1, vh_k1, pol_a, pol_h,
                    diag: SolveDiagnostics) -> "ValueTable":
        """Wrap solver output on the 4-axis grid (3D: the single-node d_H axis is dropped)."""
        axes = config.axes()
        lo = np.array([a.lo for a in axes], dtype=np.float64)
        step = np.array([a.step for a in axes], dtype=np.float64)
        shape = np.array([a.n for a in axes], dtype=np.int64)
        sq = (lambda a: a[:, :, 0, :]) if config.dim == 3 else (lambda a: a)
        return cls(
            config=config, dim=config.dim,
            axis_names=AXIS_NAMES_3D if config.dim == 3 else AXIS_NAMES_4D,
            lo=lo, step=step, shape=shape,
            leader=sq(va), follower=sq(vh), leader_k1=sq(va_k1), follower_k1=sq(vh_k1),
            leader_policy=np.ascontiguousarray(sq(pol_a)), follower_policy=np.ascontiguousarray(sq(pol_h)),
            leader_actions=action_grid(config.leader_lat_rate_mps, config.leader_accel_mps2),
            follower_actions=action_grid(config.follower_lat_rate_mps, config.follower_accel_mps2),
            content_hash=config.content_hash(), package_version=__version__, diagnostics=diag,
        )

    # ------------------------------------------------------------------------------ look-ups
    @property
    def hi(self) -> np.ndarray:
        """Upper grid corner, shape (d,)."""
        return self.lo + self.step * (self.shape - 1)

    def _flat(self, player: str, k1: bool = False) -> np.ndarray:
        if player == "leader":
            return self.leader_k1_flat if k1 else self.leader_flat
        if player == "follower":
            return self.follower_k1_flat if k1 else self.follower_flat
        raise ValueError(f"player must be 'leader' or 'follower', got {player!r}")

    def value(self, x: np.ndarray, player: str = "leader") -> float:
        """Interpolated value at one strategic state ``x`` (d,)."""
        v, _ = interp(self._flat(player), self.lo, self.step, self.shape, self._check_state(x))
        return float(v)

    def value_grad(self, x: np.ndarray, player: str = "leader") -> tuple[float, np.ndarray]:
        """Value and gradient (d,) [value per state unit] at one strategic state ``x`` (d,)."""
        v, g = interp(self._flat(player), self.lo, self.step, self.shape, self._check_state(x))
        return float(v), g

    def values(self, xs: np.ndarray, player: str = "leader") -> np.ndarray:
        """Values at a batch of states ``xs`` (n, d); shape (n,)."""
        v, _ = interp(self._flat(player), self.lo, self.step, self.shape, self._check_batch(xs))
        return v

    def values_grads(self, xs: np.ndarray, player: str = "leader") -> tuple[np.ndarray, np.ndarray]:
        """Values (n,) and gradients (n, d) at a batch of states ``xs`` (n, d)."""
        return interp(self._flat(player), self.lo, self.step, self.shape, self._check_batch(xs))

    def _check_state(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        if x.shape != (self.dim,):
            raise ValueError(f"expected a strategic state of shape ({self.dim},) {self.axis_names}, got {x.shape}")
        return x

    def _check_batch(self, xs: np.ndarray) -> np.ndarray:
        xs = np.asarray(xs, dtype=np.float64)
        if xs.ndim != 2 or xs.shape[1] != self.dim:
            raise ValueError(f"expected states of shape (n, {self.dim}), got {xs.shape}")
        return xs

    # ------------------------------------------------------------------------------ state map
    def strategic_state(self, ego_state: np.ndarray, human_state: np.ndarray) -> np.ndarray:
        """Strategic state from vehicle states ``[s, d, heading, speed]`` (4,) or (T, 4) each.

        3D: ``[s_e - s_h, d_e, v_e - v_h]``; 4D: ``[s_e - s_h, d_e, d_h, v_e - v_h]``; shape (d,) or
        (T, d). Linear: the Jacobian is :meth:`strategic_state_jacobian` everywhere.
        """
        e = np.asarray(ego_state, dtype=np.float64)
        h = np.asarray(human_state, dtype=np.float64)
        if e.shape[-1:] != (4,) or h.shape != e.shape:
            raise ValueError(f"ego and human states must both have shape (4,) or (T, 4); got {e.shape}, {h.shape}")
        return np.concatenate([e, h], axis=-1) @ self.strategic_state_jacobian().T

    def strategic_state_jacobian(self) -> np.ndarray:
        """Constant d(strategic state)/d([ego (4), human (4)]), shape (d, 8)."""
        j = np.zeros((self.dim, 8))
        j[0, 0], j[0, 4] = 1.0, -1.0  # x_rel = s_e - s_h
        j[1, 1] = 1.0  # d_leader = d_e
        if self.dim == 4:
            j[2, 5] = 1.0  # d_follower = d_h
        j[-1, 3], j[-1, 7] = 1.0, -1.0  # v_rel = v_e - v_h
        return j

    # ------------------------------------------------------------------------------ one backup
    def _state4(self, state: np.ndarray) -> np.ndarray:
        s = self._check_state(state)
        if self.dim == 3:
            return np.array([s[0], s[1], self.config.follower_lane_d_m, s[2]])
        return s.copy()

    def _to_dim(self, s4: np.ndarray) -> np.ndarray:
        return s4[..., [0, 1, 3]] if self.dim == 3 else s4

    def _next_values(self, state: np.ndarray, leader_action_index: int) -> tuple[np.ndarray, np.ndarray]:
        n_a = self.leader_actions.shape[0]
        if not 0 <= int(leader_action_index) < n_a:
            raise ValueError(f"leader_action_index must be in [0, {n_a}), got {leader_action_index}")
        s4 = self._state4(state)
        a = self.leader_actions[int(leader_action_index)]
        nxt = step_state(s4[None, :], a[None, :], self.follower_actions, self.config.dt_s, self.config.alpha_per_s,
                         self.config.position_update == "trapezoid")
        xs = np.ascontiguousarray(self._to_dim(nxt))
        va, _ = interp(self.leader_k1_flat, self.lo, self.step, self.shape, xs)
        vh, _ = interp(self.follower_k1_flat, self.lo, self.step, self.shape, xs)
        return va, vh

    def follower_action_probs(self, state: np.ndarray, leader_action_index: int) -> np.ndarray:
        """Boltzmann ``P(a_H | s, a_A)`` over the follower actions, shape (nH,), sums to 1.

        One backup at the continuous strategic ``state`` (d,) with the k = 1 values; beta = inf
        gives the one-hot best response (first action within 1e-9 of the best).
        """
        _, vh = self._next_values(state, leader_action_index)
        q = control_reward(self.config, self.config.follower_weights, self.follower_actions) + vh
        return _boltzmann(q, self.config.beta_value)

    def leader_action(self, state: np.ndarray) -> int:
        """The leader's Stackelberg action index at ``state`` (d,): argmax of q_A of one backup."""
        c_a = control_reward(self.config, self.config.leader_weights, self.leader_actions)
        q = np.empty(self.leader_actions.shape[0])
        for i in range(q.size):
            p = self.follower_action_probs(state, i)
            va, _ = self._next_values(state, i)
            q[i] = c_a[i] + float(p @ va)
        return int(np.flatnonzero(q >= q.max() - TIE_TOL)[0])

    # ------------------------------------------------------------------------------ summary
    def summary(self) -> dict:
        """Metadata and value ranges, for ``hgtp-sumo table show``."""
        return {
            "content_hash": self.content_hash,
            "package_version": self.package_version,
            "dim": self.dim,
            "beta": self.config.beta,
            "axes": {n: [float(l), float(h), int(s)] for n, l, h, s in zip(self.axis_names, self.lo, self.hi, self.shape)},
            "n_leader_actions": int(self.leader_actions.shape[0]),
            "n_follower_actions": int(self.follower_actions.shape[0]),
            "leader_value_range": [float(self.leader.min()), float(self.leader.max())],
            "follower_value_range": [float(self.follower.min()), float(self.follower.max())],
            "diagnostics": asdict(self.diagnostics),
        }

    # ------------------------------------------------------------------------------ files
    def save(self, path: str | Path) -> Path:
        """Write the table as ``.npz`` (temp file in the same folder, then atomic rename)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        meta = {
            "format": _FORMAT,
            "config": self.config.model_dump(mode="json"),
            "content_hash": self.content_hash,
            "package_version": self.package_version,
            "diagnostics": asdict(self.diagnostics),
        }
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, meta=np.array(json.dumps(meta)), leader=self.leader, follower=self.follower,
                         leader_k1=self.leader_k1, follower_k1=self.follower_k1,
                         leader_policy=self.leader_policy, follower_policy=self.follower_policy)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        return path

    @classmethod
    def load(cls, path: str | Path) -> "ValueTable":
        """Read a table written by :meth:`save`; raises :class:`TableError` if unusable."""
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as z:
                meta = json.loads(str(z["meta"]))
                arrays = {k: z[k] for k in ("leader", "follower", "leader_k1", "follower_k1",
                                            "leader_policy", "follower_policy")}
        except FileNotFoundError:
            raise
        except Exception as exc:  # zip, pickle, key, json, truncation errors all mean "corrupt"
            raise TableError(f"{path}: not a readable value table ({type(exc).__name__}: {exc})") from None
        try:
            if meta.get("format") != _FORMAT:
                raise TableError(f"{path}: table format {meta.get('format')} is not {_FORMAT}")
            config = StrategicConfig.model_validate(meta["config"])
            if config.content_hash() != meta["content_hash"]:
                raise TableError(f"{path}: content hash does not match its config (other solver version?)")
            expect = tuple(a.n for a in config.axes())
            for k, arr in arrays.items():
                if arr.shape != expect:
                    raise TableError(f"{path}: array {k} has shape {arr.shape}, expected {expect}")
                if k in ("leader", "follower", "leader_k1", "follower_k1") and not np.all(np.isfinite(arr)):
                    raise TableError(f"{path}: array {k} has non-finite values")
            diag = SolveDiagnostics(**meta["diagnostics"])
        except TableError:
            raise
        except Exception as exc:
            raise TableError(f"{path}: bad table metadata ({type(exc).__name__}: {exc})") from None
        axes = config.axes()
        return cls(
            config=config, dim=config.dim, axis_names=AXIS_NAMES_3D if config.dim == 3 else AXIS_NAMES_4D,
            lo=np.array([a.lo for a in axes], dtype=np.float64),
            step=np.array([a.step for a in axes], dtype=np.float64),
            shape=np.array([a.n for a in axes], dtype=np.int64),
            leader=arrays["leader"], follower=arrays["follower"],
            leader_k1=arrays["leader_k1"], follower_k1=arrays["follower_k1"],
            leader_policy=np.ascontiguousarray(arrays["leader_policy"]),
            follower_policy=np.ascontiguousarray(arrays["follower_policy"]),
            leader_actions=action_grid(config.leader_lat_rate_mps, config.leader_accel_mps2),
            follower_actions=action_grid(config.follower_lat_rate_mps, config.follower_accel_mps2),
            content_hash=meta["content_hash"], package_version=meta["package_version"], diagnostics=diag,
        )


def _boltzmann(q: np.ndarray, beta: float) -> np.ndarray:
    """Softmax of ``beta * q`` with the maximum subtracted; one-hot (first within tie) for inf."""
    if math.isinf(beta):
        p = np.zeros_like(q)
        p[int(np.flatnonzero(q >= q.max() - TIE_TOL)[0])] = 1.0
        return p
    e = np.exp(beta * (q - q.max()))
    return e / e.sum()
