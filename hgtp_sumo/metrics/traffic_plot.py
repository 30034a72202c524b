"""Space-time picture of the traffic around the ego: one panel per lane, ``s - s_ego`` over time.

Positions are drawn relative to the ego's (the frame moving with it), so gaps, queues and cars
closing in are readable over a 2 km run. Each background car within the observation radius is a thin grey trace in the lane its centre is
in (trucks darker), the listed vehicles are coloured lines (the ego red), the ego's partner at each step a black ring and the
other cars of its scene small orange rings (both read through the logged scene,
:mod:`hgtp_sumo.scene.log`), so queues, gaps the ego used and shock waves behind its lane changes
are visible. Lanes by the one lane rule at each
car's ``s`` (``EpisodeLog.lanes().lane_index``). matplotlib through ``Figure`` + Agg, imported
inside the function.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..types import D, S, EpisodeLog
from .plot_common import others_track, partner_track, vehicle_style, write_atomic


def plot_traffic(log: EpisodeLog, path: str | Path, *, dpi: int = 110) -> Path:
    """Write the space-time plot of ``log`` (which must have a traffic log) to ``path``."""
    from matplotlib.figure import Figure

    tr = log.traffic
    if tr is None:
        raise ValueError("the episode has no background traffic to plot")
    grid = log.lanes()
    n_lanes = int(np.max(grid.count))
    t = np.asarray(log.time_s, dtype=float)
    fig = Figure(figsize=(9.0, 2.6 * n_lanes + 0.6))
    axes = [fig.add_subplot(n_lanes, 1, n_lanes - k) for k in range(n_lanes)]  # the left lane on top
    bl = grid.lane_index(tr.states[:, S], tr.states[:, D])
    bt = t[tr.step]
    truck = np.asarray(tr.lengths_m)[tr.vehicle] > 7.0
    x = np.asarray(log.states, dtype=float)
    listed_lane = grid.lane_index(x[..., S], x[..., D])  # NaN (absent): -1
    ego_s = x[:, 0, S]
    rel = tr.states[:, S] - ego_s[tr.step]
    p_steps, p_s, p_d, _ = partner_track(log)
    p_lane = grid.lane_index(p_s, p_d) if p_steps.size else np.zeros(0, dtype=int)
    o_steps, o_s, o_d, _ = others_track(log)
    o_lane = grid.lane_index(o_s, o_d) if o_steps.size else np.zeros(0, dtype=int)
    for k, ax in enumerate(axes):
        for is_truck, colour, lab in ((False, "0.6", "car"), (True, "0.15", "truck")):
            sel = (bl == k) & (truck == is_truck)
            ax.scatter(bt[sel], rel[sel], s=1.5, c=colour, marker=".", linewidths=0, label=f"background {lab}")
        for i, vid in enumerate(log.vehicle_ids):
            colour, _ = vehicle_style(i)
            s_i = np.where(listed_lane[:, i] == k, x[:, i, S] - ego_s, np.nan)
            ax.plot(t, s_i, color=colour, lw=1.6, label=vid)
        sel = o_lane == k
        if sel.any():
            ax.scatter(t[o_steps[sel]], o_s[sel] - ego_s[o_steps[sel]], s=4, facecolors="none", edgecolors="tab:orange",
                       linewidths=0.4, label="in the ego's scene")
        sel = p_lane == k
        if sel.any():
            ax.scatter(t[p_steps[sel]], p_s[sel] - ego_s[p_steps[sel]], s=9, facecolors="none", edgecolors="k",
                       linewidths=0.5, label="ego's partner")
        ax.set_ylabel(f"lane {k}: s - s_ego [m]")
        ax.set_ylim(-tr.radius_m, tr.radius_m)
        ax.grid(alpha=0.3)
    axes[0].set_xlabel("time [s]")
    axes[-1].legend(loc="upper left", fontsize=7, markerscale=6, ncol=3)
    axes[-1].set_title(f"{log.scenario_name}: traffic within {tr.radius_m:g} m of the ego ({len(tr.ids)} cars seen)")
    fig.tight_layout()
    return write_atomic(fig, Path(path), dpi=dpi)
