"""What the strategic level wants from a state: its policy rolled out on a table.

``policy_rollout(table, state, steps)`` applies, every strategic step (``dt_s``, 0.5 s in the paper
presets), the leader action of :meth:`ValueTable.leader_action` and a human action to the
simplified dynamics of the game (:func:`hgtp_sumo.strategic.game.step_state`): either her most
likely response under the table's Boltzmann model (``human="likely"``) or keeping her lane and
speed (``human="keep"``, what SUMO's IDM driver does on a straight road). It does not involve
the tactical planner or SUMO: it shows the strategic intent (for example a fixed point where the
AV follows rather than overtakes), for ``hgtp-sumo table rollout``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .game import step_state
from .table import ValueTable

HUMAN_MODES = ("keep", "likely")


@dataclass(frozen=True)
class PolicyRollout:
    """``states`` (steps+1, dim) in the table's axes (SI); ``leader_actions``, ``human_actions``
    (taken) and ``human_likely`` (her most likely response) (steps, 2) ``[lat_rate_mps,
    accel_mps2]``; ``dt_s`` the strategic step."""

    axis_names: tuple[str, ...]
    dt_s: float
    states: np.ndarray
    leader_actions: np.ndarray
    human_actions: np.ndarray
    human_likely: np.ndarray

    def text(self) -> str:
        """A plain table, one line per step."""
        head = ["t_s", *self.axis_names, "ego_lat", "ego_acc", "human_lat", "human_acc", "likely_lat", "likely_acc"]
        lines = [" ".join(f"{h:>12}" for h in head)]
        for k in range(self.states.shape[0]):
            cells = [f"{v:12.3f}" for v in (k * self.dt_s, *self.states[k])]
            if k < self.leader_actions.shape[0]:  # (the final state has no action)
                acts = np.concatenate([self.leader_actions[k], self.human_actions[k], self.human_likely[k]])
                cells += [f"{v:12.3f}" for v in acts]
            lines.append(" ".join(cells))
        return "\n".join(lines)


def policy_rollout(table: ValueTable, state: np.ndarray, steps: int, human: str = "keep") -> PolicyRollout:
    """Roll the table's leader policy out for ``steps`` strategic steps from ``state`` (dim,)."""
    if human not in HUMAN_MODES:
        raise ValueError(f"human: expected one of {HUMAN_MODES}, got {human!r}")
    if steps < 1:
        raise ValueError(f"steps: expected >= 1, got {steps}")
    cfg = table.config
    s = np.asarray(state, dtype=np.float64).copy()
    if s.shape != (table.dim,) or not np.all(np.isfinite(s)):
        raise ValueError(f"state: expected {table.dim} finite numbers, got {state!r}")
    states = [s.copy()]
    lead, taken, likely = [], [], []
    for _ in range(steps):
        i = table.leader_action(s)
        a = table.leader_actions[i]
        h_likely = table.follower_actions[int(np.argmax(table.follower_action_probs(s, i)))]
        h = h_likely if human == "likely" else np.zeros(2)
        s4 = table._state4(s)
        s = table._to_dim(step_state(s4, a, h, cfg.dt_s, cfg.alpha_per_s, cfg.position_update == "trapezoid"))
        states.append(s.copy())
        lead.append(a)
        taken.append(h)
        likely.append(h_likely)
    return PolicyRollout(tuple(table.axis_names), float(cfg.dt_s), np.array(states), np.array(lead),
                         np.array(taken), np.array(likely))
