"""Heatmap of the AV's strategic value over x_rel x d_A for one (v_rel[, d_H]) slice (paper Fig. 1).

The table is sampled by its own multilinear interpolation on a regular 4x finer mesh of the
(x_rel, d_A) axes; lane centres are dashed lines, road edges solid, the human (x_rel = 0, her
lateral position) a white rectangle of a car's size. Matplotlib with the Agg backend only.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Mapping

import numpy as np


def plot_value_slice(table, slice_values: Mapping[str, float], out: str | Path,
                     player: str = "leader", upsample: int = 4) -> Path:
    """Write a PNG heatmap of ``table``'s value of ``player`` and return its path.

    slice_values: ``{"v_rel_mps": v}`` (3D) or ``{"v_rel_mps": v, "d_follower_m": d}`` (4D), SI.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    cfg = table.config
    v_rel = float(slice_values.get("v_rel_mps", 0.0))
    d_h = float(slice_values.get("d_follower_m", cfg.follower_lane_d_m))
    nx, nd = int(table.shape[0]), int(table.shape[1])
    xs = np.linspace(table.lo[0], table.hi[0], (nx - 1) * upsample + 1)
    ds = np.linspace(table.lo[1], table.hi[1], (nd - 1) * upsample + 1)
    X, D = np.meshgrid(xs, ds, indexing="xy")
    cols = [X.ravel(), D.ravel()]
    if table.dim == 4:
        cols.append(np.full(X.size, d_h))
    cols.append(np.full(X.size, v_rel))
    vals = table.values(np.stack(cols, axis=1), player=player).reshape(X.shape)

    fig, ax = plt.subplots(figsize=(9, 3.6), dpi=120)
    im = ax.imshow(vals, origin="lower", aspect="auto", cmap="viridis",
                   extent=(xs[0], xs[-1], ds[0], ds[-1]))
    fig.colorbar(im, ax=ax, label=f"{player} value (sum of rewards)")
    for c in cfg.lane_centres_m:
        ax.axhline(c, color="white", ls="--", lw=0.8, alpha=0.8)
    for e in cfg.road_edges_m:
        ax.axhline(e, color="white", ls="-", lw=1.5)
    ax.add_patch(Rectangle((-2.4, d_h - 0.9), 4.8, 1.8, fill=False, ec="white", lw=1.2))
    title = f"{table.dim}D strategic value, v_rel = {v_rel:g} m/s"
    if table.dim == 4:
        title += f", d_human = {d_h:g} m"
    ax.set_title(title + f", beta = {cfg.beta}")
    ax.set_xlabel("x_rel = s_AV - s_human [m]")
    ax.set_ylabel("d_AV [m] (+ left)")
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=out.parent, prefix=f".{out.name}.", suffix=".png")
    os.close(fd)
    try:
        fig.savefig(tmp, format="png")
        os.replace(tmp, out)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)
    return out
