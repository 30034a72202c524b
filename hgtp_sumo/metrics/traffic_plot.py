"""Space-time picture of the traffic around the ego: one panel per lane, ``s - s_ego`` over time.

Positions are drawn relative to the ego's (the frame moving with it), so gaps, queues and cars
closing in are readable over a 2 km run. Each background car within the observation radius is a
thin grey trace in the lane its centre is in (trucks darker), the named listed vehicles
(:mod:`hgtp_sumo.metrics.named_cars`) are coloured lines (the ego red), any other listed vehicle a
thin grey line, the ego's partner at each step a black ring and the other cars of its scene small
orange rings (both read through the logged scene, :mod:`hgtp_sumo.scene.log`), so queues, gaps the
ego used and shock waves behind its lane changes are visible. Lanes by the one lane rule at each
car's ``s`` (``EpisodeLog.lanes().lane_index``). The figure is at most :data:`TRAFFIC_FIGSIZE_IN`
(panels share the height when there are many lanes). matplotlib through ``Figure`` + Agg,
imported inside the function.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..types import D, S, EpisodeLog
from .plot_common import OtherPaths, others_track, partner_track, vehicle_style, write_atomic

#: Width and largest height of the figure [in]; a lane panel is 2.6 in high while they fit (at the
#: default 110 dpi at most 990 x 1430 px).
TRAFFIC_FIGSIZE_IN = (9.0, 13.0)
_PANEL_IN = 2.6


def plot_traffic(log: EpisodeLog, path: str | Path, *, dpi: int = 110, metrics=None) -> Path:
    """Write the space-time plot of ``log`` (:func:`traffic_figure`) to ``path``."""
    return write_atomic(traffic_figure(log, metrics=metrics), Path(path), dpi=dpi)


def traffic_figure(log: EpisodeLog, *, metrics=None):
    """The space-time figure of ``log`` (which must have a traffic log; a matplotlib ``Figure``
    on the Agg canvas); ``metrics``: the run's :class:`~hgtp_sumo.metrics.episode.EpisodeMetrics`,
    to name the nearest listed cars (None: the ego, its partners and log order)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    from .named_cars import OTHER_COLOR, named_cars

    tr = log.traffic
    if tr is None:
        raise ValueError("the episode has no background traffic to plot")
    grid = log.lanes()
    n_lanes = int(np.max(grid.count))
    t = np.asarray(log.time_s, dtype=float)
    width_in, max_h_in = TRAFFIC_FIGSIZE_IN
    height_in = min(_PANEL_IN * n_lanes + 0.6, max_h_in)
    fig = Figure(figsize=(width_in, height_in))
    FigureCanvasAgg(fig)
    # fixed margins (tight_layout costs a draw): 0.55 in at the bottom, 0.45 in on top
    fig.subplots_adjust(left=0.1, right=0.97, bottom=0.55 / height_in, top=1.0 - 0.45 / height_in, hspace=0.12)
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
    cars = named_cars(log, metrics)
    rel_listed = x[..., S] - ego_s[:, None]
    grey = OtherPaths(listed_lane >= 0, cars.others)
    grey_lane = listed_lane[grey.k, grey.c]
    grey_rel = rel_listed[grey.k, grey.c]
    for k, ax in enumerate(axes):
        for is_truck, colour in ((False, "0.6"), (True, "0.15")):
            sel = (bl == k) & (truck == is_truck)
            ax.plot(bt[sel], rel[sel], ls="", marker=".", ms=1.2, mew=0, color=colour)
        grey.line(ax, t[grey.k], np.where(grey_lane == k, grey_rel, np.nan))
        for rank, i in enumerate(cars.named):
            colour, _ = vehicle_style(rank)
            ax.plot(t, np.where(listed_lane[:, i] == k, rel_listed[:, i], np.nan), color=colour, lw=1.6)
        sel = o_lane == k
        if sel.any():
            ax.scatter(t[o_steps[sel]], o_s[sel] - ego_s[o_steps[sel]], s=4, facecolors="none", edgecolors="tab:orange",
                       linewidths=0.4)
        sel = p_lane == k
        if sel.any():
            ax.scatter(t[p_steps[sel]], p_s[sel] - ego_s[p_steps[sel]], s=9, facecolors="none", edgecolors="k",
                       linewidths=0.5)
        ax.set_ylabel(f"lane {k}: s - s_ego [m]", fontsize=8 if n_lanes > 4 else 10)
        ax.set_ylim(-tr.radius_m, tr.radius_m)
        ax.set_xlim(float(t[0]), float(t[-1]) if t[-1] > t[0] else float(t[0]) + 1.0)
        ax.grid(alpha=0.3)
        if ax is not axes[0]:
            ax.tick_params(labelbottom=False)
    axes[0].set_xlabel("time [s]")
    handles = [Line2D([], [], ls="", marker=".", ms=6, color="0.6", label="background car"),
               Line2D([], [], ls="", marker=".", ms=6, color="0.15", label="background truck")]
    handles += [Line2D([], [], color=vehicle_style(r)[0], lw=1.6, label=cars.label(log, r)) for r in range(len(cars.named))]
    if cars.others.size:
        handles.append(Line2D([], [], color=OTHER_COLOR, lw=1.2, label=cars.others_label()))
    if o_steps.size:
        handles.append(Line2D([], [], ls="", marker="o", ms=4, mfc="none", mec="tab:orange", label="in the ego's scene"))
    if p_steps.size:
        handles.append(Line2D([], [], ls="", marker="o", ms=5, mfc="none", mec="k", label="ego's partner"))
    axes[-1].legend(handles=handles, loc="upper left", fontsize=7, ncol=3)
    axes[-1].set_title(f"{log.scenario_name}: traffic within {tr.radius_m:g} m of the ego ({len(tr.ids)} cars seen)")
    return fig
