"""Agreement with the original authors' value grids (sampled into tests/data/reference/*.json).

The JSON files were extracted from the authors' .mat files by tests/data/reference/extract.py
(converted to SI and this package's frame); the paper presets must reproduce them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import spearmanr

REF = Path(__file__).resolve().parents[1] / "data" / "reference"


def _ref(dim: int) -> dict:
    return json.loads((REF / f"authors_{dim}d.json").read_text())


def _samples(table, ref):
    idx = np.array([s["index"] for s in ref["samples"]])
    theirs = np.array([s["leader"] for s in ref["samples"]])
    theirs_h = np.array([s["follower"] for s in ref["samples"]])
    ours = table.leader[tuple(idx.T)]
    ours_h = table.follower[tuple(idx.T)]
    # same grid nodes: the sampled states are our nodes
    states = np.array([s["state"] for s in ref["samples"]])
    np.testing.assert_allclose(states, table.lo + table.step * idx, atol=1e-9)
    return ours, theirs, ours_h, theirs_h


@pytest.mark.parametrize("dim", [3, 4])
def test_same_grid_as_the_authors(dim, paper_3d_table, paper_4d_table):
    table = paper_3d_table if dim == 3 else paper_4d_table
    ref = _ref(dim)
    for name, lo, hi, n in zip(table.axis_names, table.lo, table.hi, table.shape):
        ax = ref["axes"][name]
        assert (ax["lo"], ax["hi"], ax["n"]) == pytest.approx((lo, hi, n), abs=1e-9)


@pytest.mark.parametrize("dim,min_rho", [(3, 0.995), (4, 0.9999)])
def test_spearman_rank_correlation_with_the_authors(dim, min_rho, paper_3d_table, paper_4d_table):
    table = paper_3d_table if dim == 3 else paper_4d_table
    ours, theirs, ours_h, theirs_h = _samples(table, _ref(dim))
    rho = spearmanr(ours, theirs).correlation
    assert rho >= 0.95  # the agreement required
    assert rho >= min_rho  # what this implementation reaches (measured 0.9990 and 0.999996 on all cells)
    if dim == 4:
        # the values themselves (offset included) agree closely, both players
        assert np.median(np.abs(ours - theirs)) < 0.05
        assert spearmanr(ours_h, theirs_h).correlation >= 0.999


@pytest.mark.parametrize("dim", [3, 4])
def test_documented_properties_within_ten_percent(dim, paper_3d_table, paper_4d_table):
    table = paper_3d_table if dim == 3 else paper_4d_table
    props = _ref(dim)["properties"]
    st = props["states"]
    far, left, right = st["far_m"], st["d_left_m"], st["d_right_m"]

    def val(x, d):
        s = [x, d, 0.0] if dim == 3 else [x, d, st["d_human_m"], 0.0]
        return table.value(np.array(s))

    ours = {
        "left_gap_ahead_minus_behind": val(far, left) - val(-far, left),
        "right_rise_ahead_minus_behind": val(far, right) - val(-far, right),
        "left_lane_bonus_ahead": val(far, left) - val(far, right),
        "alongside_dip": val(far, left) - val(0.0, left),
    }
    theirs = {k: props[k] for k in ours if k in props}
    theirs["alongside_dip"] = props["left_ahead"] - props["left_alongside"]
    for k, v in theirs.items():
        assert ours[k] == pytest.approx(v, rel=0.10), k
    if dim == 3:
        # the README's figures: gap ~31 (10 steps x the -3 behind penalty), bonus ~7, right-lane rise
        assert 28 < ours["left_gap_ahead_minus_behind"] < 34
        assert 6 < ours["left_lane_bonus_ahead"] < 8.5
        assert ours["right_rise_ahead_minus_behind"] > 15
        xs = np.linspace(-far, far, 21)
        right_lane = [val(x, right) for x in xs]
        assert np.all(np.diff(right_lane) > -0.5)  # rises (smoothly) from behind to ahead
