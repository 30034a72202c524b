"""Extract the few hundred reference figures the strategic tests need from the authors' grids.

Reads ``value_{3d,4d}_beta1.mat`` (the authors' published grids, from their repository
``shermanluo/personalDriving``) from the folder given as the first argument and writes ``authors_3d.json`` and ``authors_4d.json`` beside this script:
the grid axes and a fixed random sample of finite cells, converted to SI and to this package's
frame, plus the documented properties evaluated on the authors' grid.

This is the only place the authors' frame appears (:func:`authors_to_road`): their lateral axis
points right with the left lane centre at 0 and lengths in "vis units" of 28.46 m; ours is ``d``
from the right lane centre, + to the left, in metres. Their AV lateral-rate axis is therefore
flipped too, which only matters for policies (not stored here).

Run: ``python tests/data/reference/extract.py FOLDER_WITH_THE_MAT_FILES``
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import scipy.io

M_PER_UNIT = 3.7 / 0.13  # config.metersToCustom = 0.13 / 3.7
LEFT_LANE_D_M = 3.7  # the authors' lateral 0 (left lane centre) in our frame
N_SAMPLES = 300
SEED = 20190520


def authors_to_road(lateral_u: np.ndarray) -> np.ndarray:
    """Authors' lateral coordinate [vis units, + right, left lane = 0] -> our d [m, + left]."""
    return LEFT_LANE_D_M - M_PER_UNIT * np.asarray(lateral_u, dtype=np.float64)


def _load(path: Path) -> dict:
    return scipy.io.loadmat(path, squeeze_me=True, struct_as_record=False)


def _interp_nodes(values: np.ndarray, axes: list[np.ndarray], x: list[float]) -> float:
    """Multilinear interpolation on a (possibly descending-axis-free) regular grid, clamped."""
    idx = []
    for ax, xi in zip(axes, x):
        xi = min(max(xi, ax[0]), ax[-1])
        j = int(np.clip(np.searchsorted(ax, xi, side="right") - 1, 0, len(ax) - 2))
        t = (xi - ax[j]) / (ax[j + 1] - ax[j])
        idx.append(((j, 1.0 - t), (j + 1, t)))
    total = 0.0
    for corner in np.ndindex(*(2,) * len(axes)):
        w = 1.0
        ii = []
        for a, c in enumerate(corner):
            j, wt = idx[a][c]
            w *= wt
            ii.append(j)
        total += w * values[tuple(ii)]
    return float(total)


def extract_3d(path: Path) -> dict:
    m = _load(path)
    y_u, x_u, v_u = m["sgvs1"], m["sgvs2"], m["sgvs3"]  # vR axes: (lateral, x_rel, v_rel)
    d = authors_to_road(y_u)[::-1]  # ascending d
    x = M_PER_UNIT * x_u
    v = M_PER_UNIT * v_u
    vr = np.transpose(m["vR"], (1, 0, 2))[:, ::-1, :]  # our order (x_rel, d_A, v_rel)
    vh = np.transpose(m["vH"], (1, 0, 2))[:, ::-1, :]
    return _package(3, [x, d, v], vr, vh, _properties(vr, [x, d, v], None), m)


def extract_4d(path: Path) -> dict:
    m = _load(path)
    ya_u, yh_u, x_u, v_u = m["sgvs1"], m["sgvs2"], m["sgvs3"], m["sgvs4"]  # (lat_A, lat_H, x, v)
    da = authors_to_road(ya_u)[::-1]
    dh = authors_to_road(yh_u)[::-1]
    x = M_PER_UNIT * x_u
    v = M_PER_UNIT * v_u
    vr = np.transpose(m["vR"], (2, 0, 1, 3))[:, ::-1, ::-1, :]  # (x_rel, d_A, d_H, v_rel)
    vh = np.transpose(m["vH"], (2, 0, 1, 3))[:, ::-1, ::-1, :]
    return _package(4, [x, da, dh, v], vr, vh, _properties(vr, [x, da, dh, v], LEFT_LANE_D_M), m)


def _properties(vr: np.ndarray, axes: list[np.ndarray], d_human: float | None) -> dict:
    """README properties at v_rel = 0 (human in the left lane), 34 m behind / ahead / alongside."""
    far = 1.2 * M_PER_UNIT  # 34.2 m: on the plateaus of both grids

    def val(x_rel: float, d_a: float) -> float:
        s = [x_rel, d_a, 0.0] if d_human is None else [x_rel, d_a, d_human, 0.0]
        return _interp_nodes(vr, axes, s)

    left, right = LEFT_LANE_D_M, 0.0
    p = {
        "left_behind": val(-far, left), "left_ahead": val(far, left), "left_alongside": val(0.0, left),
        "right_behind": val(-far, right), "right_ahead": val(far, right),
    }
    p["left_gap_ahead_minus_behind"] = p["left_ahead"] - p["left_behind"]
    p["right_rise_ahead_minus_behind"] = p["right_ahead"] - p["right_behind"]
    p["left_lane_bonus_ahead"] = p["left_ahead"] - p["right_ahead"]
    p["states"] = {"far_m": far, "d_left_m": left, "d_right_m": right, "v_rel_mps": 0.0, "d_human_m": d_human}
    return p


def _package(dim: int, axes: list[np.ndarray], vr: np.ndarray, vh: np.ndarray, props: dict, m: dict) -> dict:
    rng = np.random.default_rng(SEED + dim)
    finite = np.argwhere(np.isfinite(vr) & np.isfinite(vh))
    pick = finite[rng.choice(len(finite), size=N_SAMPLES, replace=False)]
    pick = pick[np.lexsort(pick.T[::-1])]
    names = ["x_rel_m", "d_leader_m", "v_rel_mps"] if dim == 3 else ["x_rel_m", "d_leader_m", "d_follower_m", "v_rel_mps"]
    samples = [
        {"index": [int(i) for i in idx], "state": [float(axes[a][i]) for a, i in enumerate(idx)],
         "leader": float(vr[tuple(idx)]), "follower": float(vh[tuple(idx)])}
        for idx in pick
    ]
    return {
        "source": "shermanluo/personalDriving@5e80bb7, the published value grids value_{3d,4d}_beta1.mat",
        "matfile_config_beta": float(m["config"].beta),
        "dim": dim,
        "axis_names": names,
        "axes": {n: {"lo": float(a[0]), "hi": float(a[-1]), "n": int(a.size)} for n, a in zip(names, axes)},
        "nonfinite_fraction": float(1.0 - np.isfinite(vr).mean()),
        "samples": samples,
        "properties": props,
    }


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print("usage: extract.py FOLDER_WITH_THE_MAT_FILES (value_3d_beta1.mat, value_4d_beta1.mat)")
        return 2
    src = Path(argv[1])
    out = Path(__file__).resolve().parent
    for dim, fn in ((3, extract_3d), (4, extract_4d)):
        data = fn(src / f"value_{dim}d_beta1.mat")
        (out / f"authors_{dim}d.json").write_text(json.dumps(data, indent=1) + "\n")
        print(f"authors_{dim}d.json: {len(data['samples'])} samples, properties "
              + ", ".join(f"{k}={v:.2f}" for k, v in data["properties"].items() if isinstance(v, float)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
