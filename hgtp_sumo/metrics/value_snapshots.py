"""The strategic value over the road around the human at chosen times, both cars drawn (paper Fig. 1).

For a snapshot at time ``t`` the caller evaluates the AV's strategic value ``V(x_rel, d_A[, d_H],
v_rel)`` on a mesh of *candidate ego positions* ``(s, d)`` around the human -- ``x_rel = s - s_H(t)``,
the human's ``d_H(t)`` and the actual ``v_rel(t) = v_A(t) - v_H(t)`` held fixed -- and passes plain
arrays here (the metrics layer does not import ``strategic/``). Each panel is a heatmap of
``V`` over ``s`` (horizontal) and ``d`` (vertical) with lane lines, road edges, and both cars'
footprints to scale at their logged poses (a car outside the window is named at its edge). matplotlib via ``Figure`` + ``FigureCanvasAgg`` (no
pyplot, no global backend switch), imported inside the function.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import numpy as np

from ..types import D, HEADING, S


def _footprint(s: float, d: float, psi: float, length: float, width: float) -> np.ndarray:
    c, si = math.cos(psi), math.sin(psi)
    local = np.array([[0.5 * length, -0.5 * width], [0.5 * length, 0.5 * width],
                      [-0.5 * length, 0.5 * width], [-0.5 * length, -0.5 * width]])
    return local @ np.array([[c, si], [-si, c]]) + np.array([s, d])


def plot_value_snapshots(
    path: str | Path,
    times_s: Sequence[float],
    s_offsets_m: np.ndarray,
    d_m: np.ndarray,
    values: np.ndarray,
    ego_states: np.ndarray,
    human_states: np.ndarray,
    lengths_m: tuple[float, float],
    widths_m: tuple[float, float],
    lane_centers_m: Sequence[float],
    lane_widths_m: Sequence[float],
    *,
    title: str = "",
    dpi: int = 100,
) -> Path:
    """Write one PNG with a panel per snapshot and return its path.

    ``times_s`` (n,) [s]; ``s_offsets_m`` (ns,) mesh of ``s - s_H(t)`` [m] (the same for every
    panel); ``d_m`` (nd,) mesh of lateral positions [m]; ``values`` (n, nd, ns) the AV's strategic
    value at each candidate ego position; ``ego_states``, ``human_states`` (n, 4)
    ``[s, d, heading, speed]`` at the snapshot times; ``lengths_m``/``widths_m`` of (ego, human);
    the road's lane centres and widths, right lane first.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Polygon

    times = np.asarray(times_s, dtype=float)
    xs = np.asarray(s_offsets_m, dtype=float)
    ds = np.asarray(d_m, dtype=float)
    vals = np.asarray(values, dtype=float)
    ego = np.asarray(ego_states, dtype=float)
    hum = np.asarray(human_states, dtype=float)
    n = times.size
    if n < 1:
        raise ValueError("times_s must name at least one snapshot")
    if vals.shape != (n, ds.size, xs.size):
        raise ValueError(f"values must have shape ({n}, {ds.size}, {xs.size}), got {vals.shape}")
    if ego.shape != (n, 4) or hum.shape != (n, 4):
        raise ValueError(f"ego_states and human_states must have shape ({n}, 4), got {ego.shape}, {hum.shape}")
    centers = np.asarray(lane_centers_m, dtype=float)
    widths = np.asarray(lane_widths_m, dtype=float)
    lo, hi = centers[0] - 0.5 * widths[0], centers[-1] + 0.5 * widths[-1]

    finite = vals[np.isfinite(vals)]
    vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    fig = Figure(figsize=(9.0, 2.2 * n + 0.9), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(n, 1, squeeze=False)[:, 0]
    im = None
    for k, ax in enumerate(axes):
        im = ax.imshow(vals[k], origin="lower", aspect="auto", cmap="viridis", vmin=vmin, vmax=vmax,
                       extent=(xs[0], xs[-1], ds[0], ds[-1]), interpolation="bilinear")
        for y in (lo, hi):
            ax.axhline(y, color="white", lw=1.5)
        for j in range(centers.size - 1):
            ax.axhline(0.5 * ((centers[j] + 0.5 * widths[j]) + (centers[j + 1] - 0.5 * widths[j + 1])),
                       color="white", lw=1.0, ls=(0, (6, 5)))
        s_h = hum[k, S]
        for state, (L, W), color, name in ((hum[k], (lengths_m[1], widths_m[1]), "tab:blue", "human"),
                                           (ego[k], (lengths_m[0], widths_m[0]), "tab:red", "AV")):
            if not np.all(np.isfinite(state)):
                continue
            x = state[S] - s_h
            if not xs[0] <= x <= xs[-1]:  # outside the drawn window: say where it is
                edge = xs[-1] if x > xs[-1] else xs[0]
                ax.annotate(f"{name} at {x:+.0f} m", xy=(edge, state[D]), color=color, fontsize=8, zorder=4,
                            ha="right" if x > xs[-1] else "left", va="center",
                            bbox=dict(boxstyle="round", fc="white", ec=color, alpha=0.85))
                continue
            poly = _footprint(x, state[D], state[HEADING], L, W)
            ax.add_patch(Polygon(poly, closed=True, fc=color, ec="white", lw=1.2, zorder=3, label=name))
        ax.set_xlim(xs[0], xs[-1])
        ax.set_ylim(min(ds[0], lo - 0.3), max(ds[-1], hi + 0.3))
        v_rel = ego[k, 3] - hum[k, 3]
        ax.set_title(f"t = {times[k]:.1f} s, v_rel = {v_rel:+.1f} m/s", fontsize=9)
        ax.set_ylabel("d [m]")
        if k == 0:
            ax.legend(loc="upper right", fontsize=7, framealpha=0.6)
    axes[-1].set_xlabel("s - s_human [m]")
    if im is not None:
        fig.colorbar(im, ax=list(axes), label="AV strategic value", shrink=0.9)
    if title:
        fig.suptitle(title, fontsize=10)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.stem}.tmp{out.suffix}")
    fig.savefig(tmp)
    tmp.replace(out)
    return out
