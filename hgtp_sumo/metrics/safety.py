"""Safety figures of one episode: the envelope's interventions and who caused each collision.

**Interventions** come from the log's ``shield`` column (:attr:`hgtp_sumo.types.EpisodeLog.shield`):
the number of ego steps at which the safety envelope replaced the command, per stage, and the
onsets (first step of each run of consecutive interventions) with their times.

**Collision cause** of a collision between the ego and car ``j`` (our geometric collisions,
:class:`hgtp_sumo.metrics.episode.Collision`), judged from the last logged step *before* first
contact (``k - 1``; the contact step itself when there is none), with lateral extents
``h_d = (L|sin psi| + W|cos psi|)/2``:

- the two shared a lateral band before contact (``|d_j - d_ego| < h_d,ego + h_d,j``): a
  longitudinal collision. ``j`` ahead: ``ego_rear_end`` (the ego's fault) -- unless ``j`` was
  moving backwards (``v cos psi < 0``): ``other_reversed``. ``j`` behind: ``rear_ended_by_other``.
- they did not: a lateral collision. The one whose centre moved more toward the other over the
  step is the cause: the ego -> ``ego_lane_change``; ``j`` -> ``other_cut_in``.

``ego_rear_end`` and ``ego_lane_change`` are *ego-caused*; ``rear_ended_by_other``,
``other_reversed`` and ``other_cut_in`` are collisions the ego could not be required to avoid
(RSS's notion of responsibility), reported separately. Collisions between two other cars are
``not_ego``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
import numpy as np

from ..types import D, HEADING, S, SPEED, EpisodeLog

EGO_CAUSED = frozenset({"ego_rear_end", "ego_lane_change"})


@dataclass(frozen=True, slots=True)
class CollisionCause:
    """Who caused the collision of ``vehicles`` first seen at ``time_s`` (module docstring)."""

    vehicles: tuple[str, str]
    time_s: float
    cause: str

    @property
    def ego_caused(self) -> bool:
        return self.cause in EGO_CAUSED


@dataclass(frozen=True)
class SafetyMetrics:
    """The envelope's activity over an episode and the collisions' causes.

    ``enabled``: the envelope was on for the ego; ``intervention_steps``: ego steps whose command
    it replaced; ``by_stage``: steps per stage (a step may count in two, e.g. an abort that also
    brakes); ``onsets``: ``(time_s, kind)`` of the first step of each run of interventions.
    """

    enabled: bool
    n_steps: int
    intervention_steps: int
    by_stage: dict[str, int]
    onsets: tuple[tuple[float, str], ...]
    causes: tuple[CollisionCause, ...]

    @property
    def ego_caused_collisions(self) -> int:
        return sum(1 for c in self.causes if c.ego_caused)

    @property
    def intervention_rate(self) -> float:
        """Share of the ego's decisions the envelope replaced (NaN without decisions)."""
        return self.intervention_steps / self.n_steps if self.n_steps else math.nan


def _half_d(x: np.ndarray, length: float, width: float) -> float:
    return 0.5 * (length * abs(math.sin(x[HEADING])) + width * abs(math.cos(x[HEADING])))


def collision_cause(log: EpisodeLog, vehicles: tuple[str, str], first_time_s: float) -> str:
    """Cause of the collision of ``vehicles`` first seen at ``first_time_s`` (module docstring)."""
    ego = log.ego_id
    if ego not in vehicles:
        return "not_ego"
    other = vehicles[1] if vehicles[0] == ego else vehicles[0]
    e, j = log.index(ego), log.index(other)
    k = int(np.argmin(np.abs(np.asarray(log.time_s) - first_time_s)))
    kb = k - 1 if k > 0 and log.present[k - 1, e] and log.present[k - 1, j] else k
    xe, xj = log.states[kb, e], log.states[kb, j]
    hd_e = _half_d(xe, float(log.lengths_m[e]), float(log.widths_m[e]))
    hd_j = _half_d(xj, float(log.lengths_m[j]), float(log.widths_m[j]))
    if abs(xj[D] - xe[D]) < hd_e + hd_j:
        if xj[S] >= xe[S]:
            return "other_reversed" if xj[SPEED] * math.cos(xj[HEADING]) < 0.0 else "ego_rear_end"
        return "rear_ended_by_other"
    toward = math.copysign(1.0, xj[D] - xe[D])
    ego_move = (log.states[k, e, D] - xe[D]) * toward
    other_move = (log.states[k, j, D] - xj[D]) * -toward
    return "ego_lane_change" if ego_move >= other_move else "other_cut_in"


def compute_safety(log: EpisodeLog, collisions) -> SafetyMetrics:
    """Safety figures of ``log`` given its geometric ``collisions`` (``Collision`` records)."""
    sh = log.interventions()[:, 0]
    present = np.asarray(log.present[:, 0], dtype=bool)
    # the last row is an observation without a decision
    n_dec = max(int(present.sum()) - 1, 0)
    active = sh != ""
    by_stage: dict[str, int] = {}
    for kind in sh[active]:
        for part in str(kind).split("+"):
            by_stage[part] = by_stage.get(part, 0) + 1
    onsets = []
    for k in np.flatnonzero(active):
        if k == 0 or not active[k - 1]:
            onsets.append((float(log.time_s[k]), str(sh[k])))
    causes = tuple(CollisionCause(c.vehicles, c.first_time_s, collision_cause(log, c.vehicles, c.first_time_s))
                   for c in collisions)
    return SafetyMetrics(bool(log.safety_enabled), n_dec, int(active.sum()), dict(sorted(by_stage.items())),
                         tuple(onsets), causes)
