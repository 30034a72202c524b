"""What the run's figures share (:mod:`.plots`, :mod:`.traffic_plot`): the colour and marker of
each listed vehicle, the ego's partner and scene cars read from the log, and the atomic PNG write.
matplotlib is not imported here.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from ..types import D, S, EpisodeLog

_VEHICLE_COLORS = ("tab:red", "tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:pink")
_MARKERS = ("o", "s", "^", "D", "v", "P", "X")


def vehicle_style(i: int) -> tuple[str, str]:
    """Colour and marker of the ``i``-th listed vehicle (the ego is 0)."""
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
