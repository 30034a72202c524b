"""How each planning car's scene behaved over an episode: its partner choice and its others.

Read from the logged scene (:func:`hgtp_sumo.scene.log.scene_track`): for each planning car (a
driver that built a scene -- the AV planners, the ``optimizer`` human), over its decision steps
``p = 1..P`` (rows with a finite ``replan_ms``; partner ``q_p``, '' when it drove alone):

- ``partner_share``: the share of decisions with a partner, ``#{p : q_p != ''} / P``;
- changes between consecutive decisions ``(q_{p-1}, q_p)``, counted separately (the first
  decision is no change): ``partner_switches`` from one partner id to another
  (``q_{p-1} != q_p``, both set), ``partner_acquired`` from none to a partner, ``partner_lost``
  from a partner to none;
- ``longest_partner_s`` [s]: the longest run of consecutive decisions with one partner id, as
  the time from its first decision to the end of its last (each decision holds until the next
  row of the log; a gap in a car's decisions inside a run counts), and that
  ``longest_partner`` id (None, 0 s: never a partner); ``n_partners``: distinct partner ids;
- ``others_mean`` / ``others_max``: the number of other cars in the scene (not the partner),
  mean and max over the decisions.

The partner rule's hysteresis (:mod:`hgtp_sumo.scene.partner`) is what keeps
``partner_switches`` low; these figures measure it. A two-car scene with K = 0 gives the plain
truth: the listed human is the partner at every decision it is observed, no switch, no others.
Logs without a ``partner`` column (written before it existed) give no scene metrics (None: not
known); logs without an ``others`` column have none (0) -- a run where no scene had others, or an
archive written before they were logged. Pure functions of the log, O(P) numpy per car.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..scene.log import SceneTrack, planning_cars, scene_track
from ..types import EpisodeLog


@dataclass(frozen=True, slots=True)
class PartnerStats:
    """The scene figures of one planning car (module docstring)."""

    vehicle_id: str
    n_decisions: int
    partner_share: float
    partner_switches: int
    partner_acquired: int
    partner_lost: int
    longest_partner_s: float
    longest_partner: str | None
    n_partners: int
    others_mean: float
    others_max: int


@dataclass(frozen=True)
class SceneMetrics:
    """:class:`PartnerStats` of every planning car, in log order (ego first when it plans)."""

    cars: tuple[PartnerStats, ...]

    def of(self, vehicle_id: str) -> PartnerStats | None:
        return next((c for c in self.cars if c.vehicle_id == vehicle_id), None)


def partner_stats(track: SceneTrack) -> PartnerStats:
    """The :class:`PartnerStats` of one car's :class:`~hgtp_sumo.scene.log.SceneTrack`."""
    q = np.asarray(track.partner, dtype=str)
    P = q.size
    has = q != ""
    prev, cur = q[:-1], q[1:]
    changed = prev != cur
    switches = int(np.sum(changed & (prev != "") & (cur != "")))
    acquired = int(np.sum(changed & (prev == "")))
    lost = int(np.sum(changed & (cur == "")))
    longest, who = 0.0, None
    if has.any():
        start = np.flatnonzero(np.concatenate(([True], changed)))  # first decision of each run
        last = np.append(start[1:] - 1, P - 1)  # and its last
        t = np.asarray(track.time_s, dtype=float)
        held = t[last] + np.asarray(track.hold_s, dtype=float)[last] - t[start]
        held = np.where(has[start], held, -np.inf)
        r = int(np.argmax(held))
        longest, who = round(float(held[r]), 9), str(q[start[r]])  # to 1 ns: no float noise of the time sums
    n = np.asarray(track.n_others, dtype=int)
    return PartnerStats(
        vehicle_id=track.vehicle_id, n_decisions=int(P),
        partner_share=float(has.mean()) if P else math.nan,
        partner_switches=switches, partner_acquired=acquired, partner_lost=lost,
        longest_partner_s=longest, longest_partner=who, n_partners=int(np.unique(q[has]).size),
        others_mean=float(n.mean()) if P else math.nan, others_max=int(n.max()) if P else 0,
    )


def compute_scene(log: EpisodeLog) -> SceneMetrics | None:
    """The :class:`SceneMetrics` of ``log``; None when no vehicle planned or the log has no
    ``partner`` column (module docstring)."""
    if log.partner is None:
        return None
    cars = planning_cars(log)
    if not cars:
        return None
    return SceneMetrics(tuple(partner_stats(scene_track(log, v)) for v in cars))
