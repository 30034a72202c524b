"""Which listed vehicles the run pictures name, and how they draw the rest.

A takeover lists every car it saw (hundreds in traffic); a picture that gave each its colour and
legend entry would be unreadable. The pictures therefore *name* at most :data:`MAX_NAMED`
vehicles -- a colour, a marker and a legend entry each -- and draw every other listed vehicle as a
thin grey line under one legend entry ("other cars (N)"). Named, in this order:

1. the ego (index 0);
2. the success criterion's other car (``EpisodeMetrics.success_other``);
3. the ego's partners (the cars it played the game with, :func:`hgtp_sumo.scene.log.scene_track`),
   listed ones, the most decisions first, up to :data:`MAX_PARTNERS`;
4. the nearest cars: the smallest footprint clearance to the ego over the episode
   (``EgoHumanMetrics.min_clearance_m``), until :data:`MAX_NAMED` are named.

A log with at most :data:`MAX_NAMED` listed vehicles names them all, in log order (the paper's
scenarios: ego and human).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..types import EpisodeLog

#: The most vehicles a picture names (the ego included).
MAX_NAMED = 8
#: The most of the ego's partners named.
MAX_PARTNERS = 3
#: How the vehicles that are not named are drawn.
OTHER_COLOR = "0.62"
OTHER_LW = 0.5


@dataclass(frozen=True)
class NamedCars:
    """``named`` (K,) listed indices (ego first), ``roles`` (K,) why each is named ("ego", "human",
    "partner", "nearest"); ``others`` (M,) the listed indices drawn grey."""

    named: tuple[int, ...]
    roles: tuple[str, ...]
    others: np.ndarray

    def label(self, log: EpisodeLog, rank: int) -> str:
        """Legend text of the ``rank``-th named vehicle: its id and role (the role alone when
        the id is the role, e.g. "ego")."""
        vid, role = log.vehicle_ids[self.named[rank]], self.roles[rank]
        return vid if vid == role else f"{vid} ({role})"

    def others_label(self) -> str:
        return f"other cars ({self.others.size})"


def named_cars(log: EpisodeLog, metrics=None) -> NamedCars:
    """The :class:`NamedCars` of ``log`` (module docstring); ``metrics``: its
    :class:`~hgtp_sumo.metrics.episode.EpisodeMetrics` (None: partners and log order only)."""
    ids = tuple(log.vehicle_ids)
    n = len(ids)
    if n <= MAX_NAMED:
        return NamedCars(tuple(range(n)), tuple("ego" if i == 0 else "human" for i in range(n)),
                         np.zeros(0, dtype=np.int64))
    index = {v: i for i, v in enumerate(ids)}
    named: list[int] = [0]
    roles: list[str] = ["ego"]

    def add(i: int | None, role: str) -> None:
        if i is not None and i not in named and len(named) < MAX_NAMED:
            named.append(i)
            roles.append(role)

    if metrics is not None and metrics.success_other is not None:
        add(index.get(metrics.success_other), "human")
    for vid in _partners_by_decisions(log)[:MAX_PARTNERS]:
        add(index.get(vid), "partner")
    if metrics is not None:
        near = sorted((h.min_clearance_m, index[h.human_id]) for h in metrics.ego_humans
                      if math.isfinite(h.min_clearance_m) and h.human_id in index)
        for _, i in near:
            add(i, "nearest")
    others = np.setdiff1d(np.arange(n), np.asarray(named, dtype=np.int64))
    return NamedCars(tuple(named), tuple(roles), others)


def _partners_by_decisions(log: EpisodeLog) -> list[str]:
    """The ego's listed partners, the most decisions first (ties: first partnered first)."""
    from ..scene.log import scene_track

    if log.partner is None or not len(log.vehicle_ids):
        return []
    track = scene_track(log, log.vehicle_ids[0])
    q = np.asarray(track.partner, dtype=str)
    q = q[q != ""]
    if not q.size:
        return []
    uniq, first, count = np.unique(q, return_index=True, return_counts=True)
    order = np.lexsort((first, -count))
    listed = set(log.vehicle_ids)
    return [str(uniq[k]) for k in order if str(uniq[k]) in listed]
