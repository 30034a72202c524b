"""What the run's figures share (:mod:`.plots`, :mod:`.traffic_plot`): the colour and marker of
each named vehicle, the vehicles that are not named as one grey polyline (:class:`OtherPaths`), the
ego's partner and scene cars read from the log, and the atomic PNG write. matplotlib is not
imported here.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from ..types import D, S, EpisodeLog

_VEHICLE_COLORS = ("tab:red", "tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:pink",
                   "tab:cyan", "tab:olive")
_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "h", "*")


def vehicle_style(i: int) -> tuple[str, str]:
    """Colour and marker of the ``i``-th named vehicle (the ego is 0; :mod:`.named_cars`)."""
    return _VEHICLE_COLORS[i % len(_VEHICLE_COLORS)], _MARKERS[i % len(_MARKERS)]


def partner_track(log: EpisodeLog) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[str, ...]]:
    """Where the ego's partner was at each decision it had one, read through the logged scene
    (:func:`hgtp_sumo.scene.log.partner_states`; a listed car or a background car of the traffic
    log): ``steps`` (P,) int, ``s``, ``d`` (P,) [m] and the partner ids (P,); NaN where the
    partner has no logged state at that step."""
    from ..scene.log import partner_states

    if not len(log.vehicle_ids):
        return np.zeros(0, dtype=int), np.zeros(0), np.zeros(0), ()
    steps, ids, X = partner_states(log, log.vehicle_ids[0])
    return steps, X[:, S], X[:, D], tuple(str(v) for v in ids)


def others_track(log: EpisodeLog) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[str, ...]]:
    """The other cars of the ego's scene at each decision (not the partner), long format through
    the logged scene (:func:`hgtp_sumo.scene.log.others_states`): ``steps`` (R,), ``s``, ``d``
    (R,) [m] and ids (R,)."""
    from ..scene.log import others_states

    if not len(log.vehicle_ids):
        return np.zeros(0, dtype=int), np.zeros(0), np.zeros(0), ()
    steps, ids, X = others_states(log, log.vehicle_ids[0])
    return steps, X[:, S], X[:, D], tuple(str(v) for v in ids)


def write_atomic(fig, path: Path, **kw) -> Path:
    """``fig`` saved to ``path`` through a temporary file beside it (``savefig`` keywords ``kw``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=path.suffix)
    os.close(fd)
    try:
        fig.savefig(tmp, **kw)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


class OtherPaths:
    """The samples of the listed vehicles drawn grey (columns ``cols`` of the (T, N) mask
    ``valid``) as rows ``(k, c)``, vehicle by vehicle in time order, drawn as one polyline broken
    (NaN) between vehicles and where a vehicle is absent: one Line2D instead of an artist per
    vehicle."""

    def __init__(self, valid: np.ndarray, cols: np.ndarray):
        cols = np.asarray(cols, dtype=np.int64)
        c, k = np.nonzero(valid[:, cols].T) if cols.size else (np.zeros(0, dtype=np.int64),) * 2
        self.k, self.c = k, cols[c]
        self.cut = np.flatnonzero((np.diff(c) != 0) | (np.diff(k) != 1)) + 1

    def line(self, ax, xv: np.ndarray, yv: np.ndarray, zorder: float = 1.5) -> None:
        """Draw the values ``xv``, ``yv`` (R,) of the rows on ``ax`` (NaN: a gap)."""
        from .named_cars import OTHER_COLOR, OTHER_LW

        if self.k.size:
            ax.plot(np.insert(xv, self.cut, np.nan), np.insert(yv, self.cut, np.nan), color=OTHER_COLOR, lw=OTHER_LW,
                    alpha=0.8, zorder=zorder)
