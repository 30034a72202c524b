"""Multilinear interpolation: exactness, gradients, off-grid policy, numba-callability."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from hgtp_sumo.strategic.interp import interp, interp_value_grad

LO = np.array([-2.0, 0.5, 10.0])
STEP = np.array([0.5, 0.25, 2.0])
SHAPE = np.array([5, 4, 3], dtype=np.int64)


def _nodes():
    return [LO[i] + STEP[i] * np.arange(SHAPE[i]) for i in range(3)]


def _grid(f):
    X = np.meshgrid(*_nodes(), indexing="ij")
    return np.ascontiguousarray(f(*X).ravel())


def test_exact_at_nodes():
    rng = np.random.default_rng(0)
    vals = rng.normal(size=int(SHAPE.prod()))
    grid = vals.reshape(tuple(SHAPE))
    nodes = _nodes()
    for idx in [(0, 0, 0), (4, 3, 2), (2, 1, 1), (1, 3, 0), (4, 0, 2)]:
        x = np.array([nodes[i][idx[i]] for i in range(3)])
        v, _ = interp(vals, LO, STEP, SHAPE, x)
        assert v == pytest.approx(grid[idx], abs=1e-12)


def test_exact_for_linear_functions_value_and_gradient():
    a = np.array([1.5, -3.0, 0.25])
    vals = _grid(lambda x, y, z: 2.0 + a[0] * x + a[1] * y + a[2] * z)
    rng = np.random.default_rng(1)
    hi = LO + STEP * (SHAPE - 1)
    xs = rng.uniform(LO, hi, size=(50, 3))
    v, g = interp(vals, LO, STEP, SHAPE, xs)
    np.testing.assert_allclose(v, 2.0 + xs @ a, atol=1e-12)
    np.testing.assert_allclose(g, np.broadcast_to(a, g.shape), atol=1e-12)


def test_gradient_matches_finite_differences_inside_cells():
    rng = np.random.default_rng(2)
    vals = rng.normal(size=int(SHAPE.prod()))
    # points strictly inside cells (fractions in [0.2, 0.8]) so the FD step stays in one cell
    cells = rng.integers(0, SHAPE - 1, size=(30, 3))
    frac = rng.uniform(0.2, 0.8, size=(30, 3))
    xs = LO + STEP * (cells + frac)
    h = 1e-6
    for x in xs:
        _, g = interp(vals, LO, STEP, SHAPE, x)
        fd = np.empty(3)
        for i in range(3):
            e = np.zeros(3)
            e[i] = h
            fd[i] = (interp(vals, LO, STEP, SHAPE, x + e)[0] - interp(vals, LO, STEP, SHAPE, x - e)[0]) / (2 * h)
        np.testing.assert_allclose(g, fd, rtol=1e-6, atol=1e-7)


def test_off_grid_clamps_and_zeroes_the_gradient_along_clamped_axes():
    rng = np.random.default_rng(3)
    vals = rng.normal(size=int(SHAPE.prod()))
    hi = LO + STEP * (SHAPE - 1)
    inside = np.array([-1.3, 0.9, 12.7])
    for axis in range(3):
        for beyond in (LO[axis] - 3.0, hi[axis] + 7.5):
            x = inside.copy()
            x[axis] = beyond
            clamped = inside.copy()
            clamped[axis] = min(max(beyond, LO[axis]), hi[axis])
            v, g = interp(vals, LO, STEP, SHAPE, x)
            v_c, g_c = interp(vals, LO, STEP, SHAPE, clamped)
            assert v == pytest.approx(v_c, abs=1e-14)
            assert g[axis] == 0.0
            assert g_c[axis] != 0.0  # the boundary itself keeps the one-sided slope
            others = [i for i in range(3) if i != axis]
            np.testing.assert_allclose(g[others], g_c[others], atol=1e-14)


def test_single_node_axis_is_constant():
    vals = np.ascontiguousarray(np.arange(6.0))
    v, g = interp(vals, np.array([0.0, 3.7]), np.array([1.0, 1.0]), np.array([6, 1], dtype=np.int64),
                  np.array([2.5, 9.0]))
    assert v == pytest.approx(2.5)
    assert g[1] == 0.0 and g[0] == pytest.approx(1.0)


@njit(cache=False)
def _caller(values_flat, lo, step, shape, xs):
    g = np.empty(xs.shape[1])
    total = 0.0
    for n in range(xs.shape[0]):
        total += interp_value_grad(values_flat, lo, step, shape, xs[n], g)
    return total


def test_callable_from_numba_code():
    vals = _grid(lambda x, y, z: x * y + z)
    xs = np.array([[-1.0, 1.0, 11.0], [0.0, 0.75, 13.0]])
    expected = sum(interp(vals, LO, STEP, SHAPE, x)[0] for x in xs)
    assert _caller(vals, LO, STEP, SHAPE, xs) == pytest.approx(expected, abs=1e-12)


def test_bad_inputs_are_rejected():
    vals = np.zeros(int(SHAPE.prod()))
    with pytest.raises(ValueError, match="prod"):
        interp(vals[:-1], LO, STEP, SHAPE, np.zeros(3))
    with pytest.raises(ValueError, match="finite"):
        interp(vals, LO, STEP, SHAPE, np.array([np.nan, 0.0, 0.0]))
    with pytest.raises(ValueError, match="shape"):
        interp(vals, LO, STEP, SHAPE, np.zeros(2))
