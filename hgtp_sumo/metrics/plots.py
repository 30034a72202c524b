"""Pictures of one run, from its :class:`~hgtp_sumo.types.EpisodeLog` only.

``plot_trajectory`` draws, in one PNG: the cars over the road (``s`` horizontal, ``d`` vertical,
lane lines and road edges, markers coloured by time, like the paper's Fig. 2/3), the same in the
frame moving with the first human (``s - s_human``; footprints drawn to scale every ``every_s``),
and speed and lateral position over time; ``plot_xy`` the run in SUMO's x-y plane on a route
road. ``animate_run`` makes an animated GIF that follows the cars (frames blitted with Agg, written
with Pillow). A picture names at most eight vehicles and draws the rest thin and grey under one
legend entry (:mod:`hgtp_sumo.metrics.named_cars`); its size is fixed whatever the log
(:data:`TRAJECTORY_FIGSIZE_IN`, :data:`XY_FIGSIZE_IN`). matplotlib is used through ``Figure`` +
``FigureCanvasAgg`` (no pyplot, no global backend switch) and imported inside the functions, so
importing this module has no side effects.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from ..config.scenario import SuccessConfig
from ..types import D, HEADING, S, SPEED, EpisodeLog
from .plot_common import OtherPaths, partner_track, vehicle_style, write_atomic

_CMAP = "viridis"


def _valid(log: EpisodeLog) -> np.ndarray:
    return np.asarray(log.present, dtype=bool) & np.all(np.isfinite(log.states), axis=-1)


def _corners(s: float, d: float, psi: float, length: float, width: float) -> np.ndarray:
    c, si = math.cos(psi), math.sin(psi)
    hl, hw = 0.5 * length, 0.5 * width
    local = np.array([[hl, -hw], [hl, hw], [-hl, hw], [-hl, -hw]])
    return local @ np.array([[c, si], [-si, c]]) + np.array([s, d])


def _draw_lanes(ax, log: EpisodeLog, x0: float, x1: float) -> None:
    """Road surface, road edges (solid) and lane boundaries (dashed) over s in [x0, x1]."""
    c = np.asarray(log.lane_centers_m, dtype=float)
    w = np.asarray(log.lane_widths_m, dtype=float)
    lo, hi = c[0] - 0.5 * w[0], c[-1] + 0.5 * w[-1]
    ax.axhspan(lo, hi, color="0.93", zorder=0)
    for y in (lo, hi):
        ax.axhline(y, color="k", lw=1.4, zorder=1)
    for k in range(len(c) - 1):
        y = 0.5 * ((c[k] + 0.5 * w[k]) + (c[k + 1] - 0.5 * w[k + 1]))
        ax.axhline(y, color="0.45", lw=1.0, ls=(0, (6, 5)), zorder=1)
    ax.set_ylim(lo - 0.6, hi + 0.6)
    ax.set_xlim(x0, x1)


#: Figure size of :func:`plot_trajectory` [in] (width, height without / with the belief panel):
#: fixed, whatever the number of vehicles (at the default 110 dpi at most 1320 x 1375 px).
TRAJECTORY_FIGSIZE_IN = (12.0, 9.5, 12.5)

#: The most markers per vehicle in the road panel (every step up to this many steps, then evenly
#: thinned) and the most footprints per vehicle in the relative panel.
_MAX_MARKERS = 500
_MAX_FOOTPRINTS = 150


def _marker_stride(n_steps: int) -> int:
    """Every how many steps a marker is drawn: 1 up to :data:`_MAX_MARKERS` steps."""
    return max(1, -(-n_steps // _MAX_MARKERS))


def _reference_vehicle(valid: np.ndarray, all_named: bool) -> int:
    """The vehicle of the relative panel: the first human when every vehicle is named (the
    paper's scenarios); among many, the human present together with the ego longest when that is
    at least 80 % of the ego's steps; else the ego (0)."""
    if valid.shape[1] < 2:
        return 0
    if all_named:
        return 1
    together = np.sum(valid[:, 1:] & valid[:, :1], axis=0)
    j = int(np.argmax(together)) + 1
    return j if together[j - 1] >= 0.8 * max(int(valid[:, 0].sum()), 1) else 0


def plot_trajectory(log: EpisodeLog, path: str | Path, *, every_s: float = 1.0, dpi: int = 110,
                    metrics=None) -> Path:
    """Write the trajectory figure of ``log`` (:func:`trajectory_figure`) as a PNG at ``path`` and
    return the path."""
    return write_atomic(trajectory_figure(log, every_s=every_s, metrics=metrics), Path(path), dpi=dpi)


def trajectory_figure(log: EpisodeLog, *, every_s: float = 1.0, metrics=None):
    """The trajectory figure of ``log`` (a matplotlib ``Figure`` on the Agg canvas).

    The vehicles named (:mod:`hgtp_sumo.metrics.named_cars`: the ego, its partners, the nearest
    cars; all of them in a log of at most eight) have a colour, a marker and a legend entry; every
    other listed vehicle is a thin grey line, one legend entry for all. Panels: (1) the road frame,
    each named vehicle's centre path with markers every step (at most 500 per vehicle, evenly
    thinned on long runs) coloured by time [s] (told apart by marker shape and edge colour); (2)
    the frame moving with the first human (among many cars: the human present with the ego
    longest, the ego when none is there for 80 % of its steps), footprints of the named vehicles
    to scale every ``every_s`` [s] (at most 150 per vehicle); (3) speed [m/s] and (4) lateral
    position ``d`` [m] over time with lane
    lines, the named vehicles' lane changes (dotted) and our geometric collisions (red); in (1) the
    ego's partner at each step is ringed in black (:func:`partner_track`); (5, when the ego logged
    one) the adaptive planner's belief over its hypotheses over time, stacked, with the hypothesis
    it planned with (MAP) marked. ``metrics``: the run's
    :class:`~hgtp_sumo.metrics.episode.EpisodeMetrics` (None: computed here). The figure is
    :data:`TRAJECTORY_FIGSIZE_IN` whatever the log. Works with absent vehicles (NaN rows) and
    single-vehicle logs.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.cm import ScalarMappable
    from matplotlib.collections import PolyCollection
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    from .named_cars import OTHER_COLOR, named_cars

    if not (every_s > 0 and math.isfinite(every_s)):
        raise ValueError(f"every_s must be a positive finite number of seconds, got {every_s}")
    t = np.asarray(log.time_s, dtype=float)
    x = np.asarray(log.states, dtype=float)
    valid = _valid(log)
    if metrics is None:
        from .episode import compute

        metrics = compute(log, SuccessConfig(kind="no_collision"))
    m = metrics
    cars = named_cars(log, m)
    norm = Normalize(vmin=float(t[0]), vmax=float(t[-1]) if t[-1] > t[0] else float(t[0]) + 1.0)
    belief = [k for k in log.series if k.startswith("belief_") and k != "belief_map"]
    w_in, h_in, h_belief_in = TRAJECTORY_FIGSIZE_IN
    fig = Figure(figsize=(w_in, h_belief_in if belief else h_in))
    FigureCanvasAgg(fig)
    # Fixed margins instead of the constrained layout engine, which alone costs half the draw.
    rows = 4 if belief else 3
    gs = fig.add_gridspec(rows, 3, height_ratios=[1.0, 1.2, 1.3, 1.1][:rows], width_ratios=[1.0, 1.0, 0.025],
                          left=0.06, right=0.94, bottom=0.05 if belief else 0.06, top=0.96, hspace=0.38, wspace=0.16)
    ax_road = fig.add_subplot(gs[0, :2])
    ax_rel = fig.add_subplot(gs[1, :2])
    ax_v = fig.add_subplot(gs[2, 0])
    ax_d = fig.add_subplot(gs[2, 1])
    cbar = fig.colorbar(ScalarMappable(norm=norm, cmap=_CMAP), cax=fig.add_subplot(gs[0:2, 2]))
    cbar.set_label("time [s]")
    cmap = cbar.cmap
    others = cars.others
    named = list(cars.named)
    xs = np.where(valid[:, named], x[:, named, S], np.nan)  # (T, K) of the named, by rank
    xd = np.where(valid[:, named], x[:, named, D], np.nan)
    grey = OtherPaths(valid, others)
    ok_, oc_ = grey.k, grey.c
    other_handle = Line2D([], [], color=OTHER_COLOR, lw=1.2, label=cars.others_label())

    # (1) road frame
    s_all = x[..., S][valid]
    x0, x1 = (float(s_all.min()) - 10.0, float(s_all.max()) + 10.0) if s_all.size else (0.0, 1.0)
    _draw_lanes(ax_road, log, x0, x1)
    grey.line(ax_road, x[ok_, oc_, S], x[ok_, oc_, D])
    handles = []
    every = _marker_stride(t.shape[0])
    for rank, i in enumerate(cars.named):
        col, mk = vehicle_style(rank)
        v = valid[:, i] & (np.arange(t.shape[0]) % every == 0)
        ax_road.plot(xs[:, rank], xd[:, rank], color=col, lw=0.8, alpha=0.7, zorder=2)
        ax_road.scatter(x[v, i, S], x[v, i, D], c=t[v], cmap=_CMAP, norm=norm, marker=mk, s=22,
                        edgecolors=col, linewidths=0.8, zorder=3)
        handles.append(Line2D([], [], color=col, marker=mk, markerfacecolor="0.8", ls="-", label=cars.label(log, rank)))
    if others.size:
        handles.append(other_handle)
    if m.collisions:
        cx, cy = [], []
        for c in m.collisions:
            k = int(np.searchsorted(t, c.first_time_s))
            for vid in c.vehicles:
                i = log.index(vid)
                cx.append(x[k, i, S])
                cy.append(x[k, i, D])
        ax_road.plot(cx, cy, "x", color="red", ms=11, mew=2.5, ls="", zorder=5)
        handles.append(Line2D([], [], color="red", marker="x", ls="", mew=2.5, label="collision (ours)"))
    # the car the ego played the game with at each step (a listed human or a background car)
    p_steps, p_s, p_d, p_ids = partner_track(log)
    if p_steps.size:
        ring = p_steps % every == 0
        ax_road.scatter(p_s[ring], p_d[ring], s=70, facecolors="none", edgecolors="k", linewidths=0.9, zorder=4)
        names = sorted(set(p_ids))
        label = "ego's partner" + (f" ({', '.join(names)})" if len(names) <= 3 else f" ({len(names)} cars)")
        handles.append(Line2D([], [], color="k", marker="o", markerfacecolor="none", ms=8, ls="", label=label))
    ax_road.legend(handles=handles, loc="upper left", fontsize=8, ncols=min(len(handles), 4), framealpha=0.9)
    ax_road.set_xlabel("s along the road [m]")
    ax_road.set_ylabel("d [m]")
    title = f"{log.scenario_name}  (config {log.config_hash}, seed {log.seed}, status {log.status})"
    if log.reason:
        title += f": {log.reason}"
    ax_road.set_title(title, fontsize=10)

    # (2) frame of the reference vehicle: footprints of the named vehicles to scale every `every_s`
    ref = _reference_vehicle(valid, not others.size)
    ref_s = x[:, ref, S]
    stride = max(1, round(every_s / log.dt_s)) if log.dt_s > 0 else 1
    stride *= -(-t.shape[0] // (stride * _MAX_FOOTPRINTS))  # at most _MAX_FOOTPRINTS per vehicle
    picks = np.arange(0, t.shape[0], stride)
    if picks[-1] != t.shape[0] - 1:
        picks = np.append(picks, t.shape[0] - 1)
    with_ref = valid[:, named] & valid[:, ref: ref + 1]
    rel = np.where(with_ref, x[:, named, S] - ref_s[:, None], np.nan)  # (T, K) of the named
    rel_o = np.abs(x[ok_, oc_, S] - ref_s[ok_])[valid[ok_, ref]]
    rel_all = np.concatenate([np.abs(rel[with_ref]), rel_o])
    if rel_all.size:
        half = max(float(np.max(rel_all)) + 0.6 * float(np.max(log.lengths_m)) + 3.0, 10.0)
    else:
        half = 10.0
    _draw_lanes(ax_rel, log, -half, half)
    grey.line(ax_rel, np.where(valid[ok_, ref], x[ok_, oc_, S] - ref_s[ok_], np.nan), x[ok_, oc_, D])
    polys, faces, edges = [], [], []
    for rank, i in enumerate(cars.named):
        col, _ = vehicle_style(rank)
        ok = with_ref[:, rank]
        ax_rel.plot(rel[:, rank], np.where(ok, x[:, i, D], np.nan), color=col, lw=0.9, zorder=2)
        ks = picks[ok[picks]]
        for k in ks:
            polys.append(_corners(rel[k, rank], x[k, i, D], x[k, i, HEADING], float(log.lengths_m[i]),
                                  float(log.widths_m[i])))
        faces.extend(cmap(norm(t[ks])))
        edges.extend([col] * ks.size)
    if polys:
        ax_rel.add_collection(PolyCollection(polys, closed=True, facecolors=faces, edgecolors=edges, linewidths=1.2,
                                             alpha=0.85, zorder=3))
    ax_rel.set_xlabel(f"s - s[{log.vehicle_ids[ref]}] [m]" if ref else "s - s_ego [m]")
    ax_rel.set_ylabel("d [m]")
    ax_rel.set_title(f"relative to {log.vehicle_ids[ref]}; footprints every {stride * log.dt_s:.1f} s", fontsize=9)

    # (3) speed and (4) lateral position over time
    xv = np.where(valid[:, named], x[:, named, SPEED], np.nan)
    grey.line(ax_v, t[ok_], x[ok_, oc_, SPEED])
    grey.line(ax_d, t[ok_], x[ok_, oc_, D])
    for rank, i in enumerate(cars.named):
        col, _ = vehicle_style(rank)
        ax_v.plot(t, xv[:, rank], color=col, lw=1.5, label=log.vehicle_ids[i])
        ax_d.plot(t, xd[:, rank], color=col, lw=1.5, label=log.vehicle_ids[i])
    rank_of = {i: r for r, i in enumerate(cars.named)}
    lc_times: dict[int, list[float]] = {}
    for lc in m.lane_changes:
        r = rank_of.get(log.index(lc.vehicle_id))
        if r is not None:
            lc_times.setdefault(r, []).append(lc.time_s)
    for r, times in lc_times.items():  # one artist per vehicle and one for all collisions
        ax_d.vlines(times, 0.0, 1.0, transform=ax_d.get_xaxis_transform(), colors=vehicle_style(r)[0], linestyles=":",
                    lw=1.2)
    if m.collisions:
        times = sorted({c.first_time_s for c in m.collisions})
        for ax in (ax_v, ax_d):
            ax.vlines(times, 0.0, 1.0, transform=ax.get_xaxis_transform(), colors="red", lw=1.0, alpha=0.6)
    # safety-envelope interventions on the ego: crosses on its speed and lateral traces
    sh = log.interventions()[:, 0] != ""
    if sh.any():
        ax_v.plot(t[sh], x[sh, 0, SPEED], "x", color="black", ms=4, mew=0.9, zorder=4,
                  label=f"envelope ({int(sh.sum())} steps)")
        ax_d.plot(t[sh], x[sh, 0, D], "x", color="black", ms=4, mew=0.9, zorder=4)
    _draw_lanes(ax_d, log, float(t[0]), float(t[-1]) if t[-1] > t[0] else float(t[0]) + 1.0)
    for cy in log.lane_centers_m:
        ax_d.axhline(cy, color="0.7", lw=0.6, ls=":", zorder=1)
    ax_v.set_xlim(ax_d.get_xlim())
    if others.size:
        v_all = np.concatenate([xv[np.isfinite(xv)], x[ok_, oc_, SPEED]])
        ax_v.set_ylim(float(v_all.min()) - 1.0, float(v_all.max()) + 1.0)
    ax_v.set_xlabel("time [s]")
    ax_v.set_ylabel("speed [m/s]")
    ax_v.grid(alpha=0.3)
    v_handles, _ = ax_v.get_legend_handles_labels()
    # "best" would test every vertex of the grey line for overlap: a fixed corner with others
    ax_v.legend(handles=v_handles + ([other_handle] if others.size else []), fontsize=8,
                loc="upper right" if others.size else "best")
    ax_d.set_xlabel("time [s]")
    ax_d.set_ylabel("d [m]")
    ax_v.set_title("speed", fontsize=9)
    ax_d.set_title("lateral position (lane lines dashed, lane changes dotted, envelope x)", fontsize=9)
    if belief:
        _plot_belief(fig.add_subplot(gs[3, :2]), log, belief, ax_d.get_xlim())
    return fig


def _plot_belief(ax, log: EpisodeLog, keys: list[str], xlim) -> None:
    """The ego's belief over hypotheses over time (stacked; 4D greens/blues, 3D oranges/reds by
    name) and its MAP hypothesis as black ticks at the top."""
    from matplotlib import colormaps

    t = np.asarray(log.time_s, dtype=float)
    B = np.column_stack([np.asarray(log.series[k])[:, 0] for k in keys])
    ok = np.all(np.isfinite(B), axis=1)
    names = [k[len("belief_"):] for k in keys]
    four = [n for n in names if n.startswith("4d")]
    cols = []
    blues, reds, greys = colormaps["Blues"], colormaps["Oranges"], colormaps["Greys"]
    for n in names:
        fam = four if n.startswith("4d") else [m for m in names if m.startswith("3d")]
        cm = blues if n.startswith("4d") else reds if n.startswith("3d") else greys
        i = fam.index(n) if n in fam else 0
        cols.append(cm(0.35 + 0.6 * i / max(len(fam) - 1, 1)))
    ax.stackplot(t[ok], B[ok].T, labels=names, colors=cols, alpha=0.9)
    if "belief_map" in log.series:
        mp = np.asarray(log.series["belief_map"])[:, 0]
        for k in np.flatnonzero(ok):
            if k == 0 or mp[k] != mp[k - 1]:
                ax.annotate(names[int(mp[k])], (t[k], 1.0), xytext=(2, -2), textcoords="offset points", fontsize=7,
                            ha="left", va="top", color="w")
                ax.axvline(t[k], color="k", lw=0.6, ls="--", alpha=0.6)
    ax.set_xlim(xlim)
    ax.set_ylim(0.0, 1.0)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("belief")
    ax.set_title("belief over human-model hypotheses (4D: she may move; 3D: she keeps her lane); dashed: MAP changes", fontsize=9)
    ax.legend(fontsize=7, ncols=min(len(names), 8), loc="lower left", framealpha=0.8)



def animate_run(
    log: EpisodeLog, path_gif: str | Path, *, fps: float = 10.0, max_frames: int = 150,
    window_m: float = 120.0, dpi: int = 80, metrics=None,
) -> Path:
    """Write an animated GIF of ``log`` at ``path_gif`` and return the path.

    The view (``window_m`` [m] of road) moves with the mean ``s`` of the vehicles present, so the
    x axis is ``s - s_view`` [m] (``s_view`` printed in each frame); footprints are drawn to scale
    with a 3 s trail; the named vehicles (:mod:`hgtp_sumo.metrics.named_cars`; ``metrics``
    names the nearest) in colour with a legend entry and their speeds printed, every other listed
    vehicle grey. At most ``max_frames`` frames (steps subsampled evenly), played at ``fps``
    frames per second. Frames are blitted onto a background drawn once (the axes never change),
    then written with Pillow (a matplotlib dependency).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.collections import PolyCollection
    from matplotlib.figure import Figure
    from matplotlib.patches import Polygon
    from PIL import Image

    from .named_cars import OTHER_COLOR, named_cars

    if max_frames < 1 or not (fps > 0) or not (window_m > 0):
        raise ValueError("max_frames must be >= 1 and fps, window_m > 0")
    t = np.asarray(log.time_s, dtype=float)
    x = np.asarray(log.states, dtype=float)
    valid = _valid(log)
    n_t = t.shape[0]
    trail_steps = int(round(3.0 / log.dt_s)) if log.dt_s > 0 else 0
    frames = np.unique(np.linspace(0, n_t - 1, min(n_t, max_frames)).round().astype(int))
    fig = Figure(figsize=(10.0, 2.6), dpi=dpi, layout="constrained")
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    _draw_lanes(ax, log, -0.5 * window_m, 0.5 * window_m)
    ax.set_xlabel("s - s_view [m]")
    ax.set_ylabel("d [m]")
    ax.set_title(f"{log.scenario_name} (config {log.config_hash}, seed {log.seed})", fontsize=9)
    cars = named_cars(log, metrics)
    polys, trails = [], []
    for rank, i in enumerate(cars.named):
        col, _ = vehicle_style(rank)
        p = Polygon(np.zeros((4, 2)), closed=True, facecolor=col, edgecolor="k", lw=0.8, zorder=4,
                    label=log.vehicle_ids[i], animated=True)
        ax.add_patch(p)
        polys.append(p)
        (tr,) = ax.plot([], [], color=col, lw=1.2, alpha=0.6, zorder=3, animated=True)
        trails.append(tr)
    rest = PolyCollection([], facecolors=OTHER_COLOR, edgecolors="0.35", linewidths=0.5, zorder=3.5, animated=True,
                          label=cars.others_label())
    ax.add_collection(rest)
    ax.legend(handles=polys + ([rest] if cars.others.size else []), loc="upper right", fontsize=7)
    text = ax.text(0.01, 0.97, "", transform=ax.transAxes, va="top", fontsize=8, animated=True,
                   bbox={"facecolor": "white", "alpha": 0.8, "lw": 0})
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    images = []
    for k in frames:
        here = valid[k]
        centre = float(np.mean(x[k, here, S])) if here.any() else 0.0
        canvas.restore_region(background)
        if cars.others.size:
            o = cars.others[here[cars.others]]
            o = o[np.abs(x[k, o, S] - centre) <= 0.5 * window_m + 20.0]
            rest.set_verts([_corners(x[k, i, S] - centre, x[k, i, D], x[k, i, HEADING], float(log.lengths_m[i]),
                                     float(log.widths_m[i])) for i in o])
            ax.draw_artist(rest)
        for rank, i in enumerate(cars.named):
            seg = slice(max(0, k - trail_steps), k + 1)
            vv = valid[seg, i]
            trails[rank].set_data(x[seg, i, S][vv] - centre, x[seg, i, D][vv])
            ax.draw_artist(trails[rank])
            if here[i]:
                polys[rank].set_xy(_corners(x[k, i, S] - centre, x[k, i, D], x[k, i, HEADING],
                                            float(log.lengths_m[i]), float(log.widths_m[i])))
                ax.draw_artist(polys[rank])
        speeds = ", ".join(f"{log.vehicle_ids[i]} {x[k, i, SPEED]:.1f} m/s" for i in cars.named if here[i])
        text.set_text(f"t = {t[k]:.1f} s   s_view = {centre:.0f} m   {speeds}")
        ax.draw_artist(text)
        images.append(Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy()))
    path_gif = Path(path_gif)
    path_gif.parent.mkdir(parents=True, exist_ok=True)
    tmp = path_gif.with_name(f".{path_gif.stem}.tmp.gif")
    try:
        # One shared palette keeps the file small and the colours stable across frames.
        # Built from a montage of frames spread over the run, so trails and every car are covered.
        picks = [images[k] for k in np.linspace(0, len(images) - 1, min(len(images), 8)).round().astype(int)]
        montage = Image.new("RGB", (picks[0].width, picks[0].height * len(picks)))
        for r, im in enumerate(picks):
            montage.paste(im, (0, r * im.height))
        pal = montage.quantize(colors=96, method=Image.Quantize.MEDIANCUT)
        frames_p = [im.quantize(palette=pal, dither=Image.Dither.NONE) for im in images]
        frames_p[0].save(tmp, save_all=True, append_images=frames_p[1:], duration=int(round(1000.0 / fps)),
                         loop=0, optimize=False)
        os.replace(tmp, path_gif)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path_gif


def plot_run(log: EpisodeLog, out_dir: str | Path, *, gif: bool = False, metrics=None) -> list[Path]:
    """Write the pictures of a run into ``out_dir``: ``trajectory.png`` (see
    :func:`plot_trajectory`), ``traffic.png`` for a run with background traffic
    (:func:`hgtp_sumo.metrics.traffic_plot.plot_traffic`) and, with ``gif=True``, ``trajectory.gif`` (:func:`animate_run`).
    ``metrics``: the run's :class:`~hgtp_sumo.metrics.episode.EpisodeMetrics` (None: computed
    once here). Returns the written paths."""
    if metrics is None:
        from .episode import compute

        metrics = compute(log, SuccessConfig(kind="no_collision"))
    out = Path(out_dir)
    paths = [plot_trajectory(log, out / "trajectory.png", metrics=metrics)]
    if log.traffic is not None:  # the cars around the ego: space-time per lane
        from .traffic_plot import plot_traffic

        paths.append(plot_traffic(log, out / "traffic.png", metrics=metrics))
    if gif:
        paths.append(animate_run(log, out / "trajectory.gif", metrics=metrics))
    return paths


def _approach_borders(road, lo_s: float, hi_s: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """x-y polylines of both borders of every approach lane of ``road`` (its centre line, from
    where its points project into the road's frame, offset by half its width normal to itself)
    within ``lo_s <= s <= hi_s`` [m]."""
    table = getattr(road, "approach", None)
    if table is None:
        return []
    out = []
    for r, lid in enumerate(table.lane_ids):
        arc = table.lane_arcs.get(lid)
        held = table.lane_ref == r
        if arc is None or not held.any():
            continue
        S, Dl, _ = arc
        keep = (S >= lo_s) & (S <= hi_s)
        if keep.sum() < 2:
            continue
        cx, cy = road.to_xy(S[keep], Dl[keep])
        tx, ty = np.gradient(cx), np.gradient(cy)
        norm = np.hypot(tx, ty)
        norm[norm == 0.0] = 1.0
        half = 0.5 * float(table.widths[held][0])
        for side in (-1.0, 1.0):
            out.append((cx - side * half * ty / norm, cy + side * half * tx / norm))
    return out


#: Figure size of :func:`plot_xy` [in]: fixed, legend inside the axes (at the default 110 dpi
#: 1210 x 715 px).
XY_FIGSIZE_IN = (11.0, 6.5)


def _lane_borders(road, lo_s: float, hi_s: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """x-y polylines of the road's lane borders between ``lo_s`` and ``hi_s`` [m] (the lanes
    present at every metre of ``s``; a border is split where it is absent for more than 1.5 m)."""
    s = np.arange(lo_s, hi_s, 1.0)
    if not s.size:
        return []
    grid = road.lane_grid
    i = grid.node(s)
    k = grid.centers_m.shape[1]
    c, w = grid.centers_m[i], grid.widths_m[i]
    present = np.arange(k)[None, :] < grid.count[i][:, None]
    b = np.round(np.concatenate([c - 0.5 * w, c + 0.5 * w], axis=1), 1)
    b = np.where(np.concatenate([present, present], axis=1), b, np.nan)
    out = []
    for val in np.unique(b[np.isfinite(b)]):
        ss = s[np.any(b == val, axis=1)]
        for part in np.split(ss, np.flatnonzero(np.diff(ss) > 1.5) + 1):
            bx, by = road.to_xy(part, np.full(part.shape, val))
            out.append((bx, by))
    return out


def plot_xy(log: EpisodeLog, road, path: Path, *, metrics=None, dpi: int = 110) -> Path:
    """Write the x-y figure of ``log`` on ``road`` (:func:`xy_figure`) as a PNG at ``path``
    (atomically) and return the path."""
    return write_atomic(xy_figure(log, road, metrics=metrics), Path(path), dpi=dpi)


def xy_figure(log: EpisodeLog, road, *, metrics=None):
    """The run in SUMO's x-y plane on a route road (``road``: a :class:`~hgtp_sumo.road.Road`):
    the road's lane borders (from the lanes present at each ``s``), the lanes of the vehicles'
    approaches (``road.approach``, e.g. an on-ramp; dashed), each named vehicle's
    (:mod:`hgtp_sumo.metrics.named_cars`) centre path coloured by time and its footprint every
    2 s, every other listed vehicle's path thin and grey (one legend entry). ``metrics``: the run's
    metrics, to name the nearest cars (None: the ego, its partners and log order). The figure is
    :data:`XY_FIGSIZE_IN` whatever the log (a matplotlib ``Figure`` on the Agg canvas)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.cm import ScalarMappable
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    from .named_cars import OTHER_COLOR, named_cars

    x = np.asarray(log.states, dtype=float)
    valid = _valid(log)
    t = np.asarray(log.time_s, dtype=float)
    cars = named_cars(log, metrics)
    s_all = x[..., S][valid]
    lo_s, hi_s = max(float(np.min(s_all)) - 60.0, 0.0), min(float(np.max(s_all)) + 60.0, road.length_m)
    fig = Figure(figsize=XY_FIGSIZE_IN)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.07, 0.09, 0.80, 0.83))
    cax = fig.add_axes((0.895, 0.2, 0.015, 0.6))
    ax.add_collection(LineCollection([np.column_stack(b) for b in _lane_borders(road, lo_s, hi_s)], colors="0.4",
                                     linewidths=0.8))
    for bx, by in _approach_borders(road, lo_s, hi_s):
        ax.plot(bx, by, color="0.4", lw=0.8, ls="--")
    # the others: every listed vehicle not named, one grey line broken by NaN
    grey = OtherPaths(valid, cars.others)
    if grey.k.size:
        grey.line(ax, *road.to_xy(x[grey.k, grey.c, S], x[grey.k, grey.c, D]))
    norm = Normalize(float(t[0]), float(t[-1]))
    handles = []
    for rank, i in enumerate(cars.named):
        v = valid[:, i]
        px, py = road.to_xy(x[v, i, S], x[v, i, D])
        col, _ = vehicle_style(rank)
        ax.plot(px, py, color=col, lw=1.0)
        ax.scatter(px[::5], py[::5], c=t[v][::5], cmap=_CMAP, norm=norm, s=10, zorder=3)
        polys = []
        for k in np.nonzero(v)[0][::20]:
            cs = _corners(x[k, i, S], x[k, i, D], x[k, i, HEADING], log.lengths_m[i], log.widths_m[i])
            cx, cy = road.to_xy(cs[:, 0], cs[:, 1])
            polys.append(np.column_stack([cx, cy]))
        if polys:
            ax.add_collection(PolyCollection(polys, facecolors=col, edgecolors="none", alpha=0.6, zorder=4))
        handles.append(Line2D([], [], color=col, lw=1.0, label=cars.label(log, rank)))
    if cars.others.size:
        handles.append(Line2D([], [], color=OTHER_COLOR, lw=1.2, label=cars.others_label()))
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("x [m] (SUMO)")
    ax.set_ylabel("y [m]")
    ax.legend(handles=handles, loc="best" if not cars.others.size else "upper right", fontsize=8, framealpha=0.9)
    ax.set_title(f"{log.scenario_name}: x-y (footprints every 2 s, dots every 0.5 s coloured by time)", fontsize=10)
    fig.colorbar(ScalarMappable(norm=norm, cmap=_CMAP), cax=cax, label="time [s]")
    return fig


def plot_overlay(theirs: EpisodeLog, ours: EpisodeLog, path: str | Path, *, title: str = "", dpi: int = 90) -> Path:
    """Two episodes of the same two cars over each other (``theirs`` dashed, ``ours`` solid; ego
    red, human blue): lateral position over time, the gap ``s_ego - s_human`` over time and speed
    over time. Both logs: ego at index 0, the human at index 1."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 6.5))
    FigureCanvasAgg(fig)
    ax_d, ax_x, ax_v = fig.subplots(3, 1, sharex=True)
    for log, ls, who in ((theirs, "--", "authors"), (ours, "-", "ours")):
        t = np.asarray(log.time_s, dtype=float)
        x = np.asarray(log.states, dtype=float)
        for i in range(min(2, x.shape[1])):
            col, _ = vehicle_style(i)
            name = "ego" if i == 0 else "human"
            ax_d.plot(t, x[:, i, D], ls, color=col, lw=1.4, label=f"{name} ({who})")
            ax_v.plot(t, x[:, i, SPEED], ls, color=col, lw=1.2)
        ax_x.plot(t, x[:, 0, S] - x[:, 1, S], ls, color="k", lw=1.4, label=who)
    c = np.asarray(theirs.lane_centers_m, dtype=float)
    for y in c:
        ax_d.axhline(y, color="0.7", lw=0.8, ls=":")
    ax_x.axhline(0.0, color="0.7", lw=0.8, ls=":")
    ax_d.set_ylabel("d [m]")
    ax_x.set_ylabel("s_ego - s_human [m]")
    ax_v.set_ylabel("speed [m/s]")
    ax_v.set_xlabel("time [s]")
    ax_d.legend(fontsize=7, ncol=4, loc="best")
    ax_x.legend(fontsize=7, loc="best")
    if title:
        ax_d.set_title(title, fontsize=9)
    fig.tight_layout()
    return write_atomic(fig, Path(path), dpi=dpi)
