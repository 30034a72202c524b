"""A reference line along a route and the curvilinear road frame it defines (numpy + numba).

Notation: the reference line is sampled on a uniform grid ``s_i = i * ds`` (i = 0..n-1) with points
``p_i = (x_i, y_i)``, headings ``theta_i`` (CCW from +x, unwrapped) and curvatures ``kappa_i``.
Between nodes, with ``u = (s - s_i) / ds``::

    P(s)     = (1 - u) p_i + u p_{i+1}                   (position on the line)
    theta(s) = (1 - u) theta_i + u theta_{i+1},   T = (cos theta, sin theta),   N = (-sin theta, cos theta)
    kappa(s) = (1 - u) kappa_i + u kappa_{i+1}           (continuous)

    to_xy(s, d)  = P(s) + d N(s)
    to_frame(q)  = (s*, (q - P(s*)) . N(s*))   with s* the root of f(s) = (q - P(s)) . T(s)

``to_frame`` is the exact inverse of ``to_xy`` up to the residual ``|f(s*)|`` (Newton's method,
driven below 1e-9 m). The root is searched *near a hint* ``s``: the nearest segment within
``window_m`` of the hint (a global nearest point jumps between the branches of a loop or where
``|d| > 1 / kappa``); a NaN hint searches the whole line (first observation only).

Construction (:func:`build_reference_line`): the raw polyline (lane centre lines joined with the
internal junction lanes) is resampled every metre, fitted with a cubic smoothing spline per
coordinate (so heading and curvature are continuous), evaluated densely, re-parameterised by arc
length and sampled on the uniform grid. A straight single-segment polyline is kept as it is.

*Bounded deviation.* SUMO places and judges a moved car by its lanes' polylines, and a junction
of a real net may turn its lanes by 30-45 degrees within a few metres (an internal lane of 1-5 m
between straight ramp edges). A spline smoothed over ``smooth_m`` cuts such a corner by up to a
metre, so the lane's centre swings by that much across the frame within ~10 m -- more than a car
tracking it can follow, and more than the 0.7 m a 1.8 m car has on either side in a 3.2 m lane.
So the fit is repeated with larger weights where a raw sample lies more than ``max_dev_m`` from
its fitted point toward a side with no lane beside the chain (:data:`MAX_DEVIATION_M`; the
weights of the samples within ``smooth_m`` of it times :data:`_REFIT_WEIGHT_GAIN`, at most
:data:`_MAX_REFITS` times) until none does: there the line stays within ``max_dev_m`` of every raw
sample, and its curvature is the corner's. Toward a side where the road goes on (``on_road``
holds the point :data:`NEIGHBOUR_PROBE_M` beside the sample: a lane of the route there) the cut
is left as the spline makes it: a car on the line is on the road, and the lanes' centres in the
frame say where each lane is. This also leaves alone a lane chain that jogs sideways by a lane
within a junction (an OSM one-lane ramp joining a three-lane edge, its internal lane at 50
degrees to both), which a bounded line would follow with a sharp S. A line whose first fit already
keeps within the bound (the smooth roads drawn for the paper) is that fit. Nor is the line drawn
tighter than :data:`MAX_CURVATURE_PER_M` (a refit that turns it sharper somewhere is undone there,
and that stretch keeps its deviation): a lane that jogs sideways by a lane width within a few
metres, as OSM imports have at junctions, is not followed with an S no car could drive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

#: Grid spacing of the reference line [m].
DEFAULT_DS_M = 1.0
#: Search window around the hint [m] (a vehicle moves a few metres per step).
DEFAULT_WINDOW_M = 40.0
#: Largest distance [m] of a raw sample from its point on the fitted line toward a side with no
#: lane beside the chain (module docstring).
MAX_DEVIATION_M = 0.25
#: Curvature [1/m] beyond which the line is not drawn tighter (a 5 m radius: a car's turning
#: circle); where meeting the bound would take more, the line keeps the deviation it has.
MAX_CURVATURE_PER_M = 0.2
#: How far beside a raw sample [m] a lane of the route must cover the road for that side to be
#: free of the bound (less than a lane width: the lane next to the chain's).
NEIGHBOUR_PROBE_M = 2.5
#: Factor on the weights near a sample still too far from the line, per refit.
_REFIT_WEIGHT_GAIN = 4.0
#: Refits at most (the weights grow by ``_REFIT_WEIGHT_GAIN ** _MAX_REFITS`` at most).
_MAX_REFITS = 16


@njit(cache=True)
def _seg_index(s, ds, n):
    i = int(math.floor(s / ds))
    if i < 0:
        return 0
    if i > n - 2:
        return n - 2
    return i


@njit(cache=True)
def _to_xy1(s, d, G, ds):
    """``(x, y, theta(s))`` of frame point (s, d); ``G`` (3, n) = [x; y; theta] of the nodes (one
    array: each array argument costs a numba dispatch ~1 us on the per-step path)."""
    X = G[0]
    Y = G[1]
    TH = G[2]
    n = X.shape[0]
    i = _seg_index(s, ds, n)
    u = (s - i * ds) / ds
    px = X[i] + u * (X[i + 1] - X[i])
    py = Y[i] + u * (Y[i + 1] - Y[i])
    th = TH[i] + u * (TH[i + 1] - TH[i])
    return px - d * math.sin(th), py + d * math.cos(th), th


@njit(cache=True)
def _to_frame1(qx, qy, hint, G, ds, win):
    """(s, d, theta(s), residual) of point q near ``hint`` (NaN: global search); ``G`` as in
    :func:`_to_xy1`."""
    X = G[0]
    Y = G[1]
    TH = G[2]
    n = X.shape[0]
    if math.isnan(hint):
        lo, hi = 0, n - 2
    else:
        ih = _seg_index(hint, ds, n)
        lo = max(ih - win, 0)
        hi = min(ih + win, n - 2)
    best = 1e300
    bi = lo
    bu = 0.0
    for i in range(lo, hi + 1):
        ax = X[i + 1] - X[i]
        ay = Y[i + 1] - Y[i]
        wx = qx - X[i]
        wy = qy - Y[i]
        L2 = ax * ax + ay * ay
        u = (wx * ax + wy * ay) / L2
        if u < 0.0:
            u = 0.0
        elif u > 1.0:
            u = 1.0
        ex = wx - u * ax
        ey = wy - u * ay
        e2 = ex * ex + ey * ey
        if e2 < best:
            best = e2
            bi = i
            bu = u
    # Newton on f(s) = (q - P(s)) . T(s), allowed to walk into neighbouring segments
    s = (bi + bu) * ds
    smax = (n - 1) * ds
    for _ in range(8):
        i = _seg_index(s, ds, n)
        u = (s - i * ds) / ds
        ax = (X[i + 1] - X[i]) / ds
        ay = (Y[i + 1] - Y[i]) / ds
        dth = (TH[i + 1] - TH[i]) / ds
        px = X[i] + u * ds * ax
        py = Y[i] + u * ds * ay
        th = TH[i] + u * ds * dth
        c = math.cos(th)
        sn = math.sin(th)
        rx = qx - px
        ry = qy - py
        f = rx * c + ry * sn
        fp = -(ax * c + ay * sn) + dth * (-rx * sn + ry * c)
        if fp > -1e-6:  # far outside the evolute: fall back to the chord projection
            fp = -(ax * c + ay * sn)
        step = -f / fp
        s_new = s + step
        if s_new < -0.5 * ds * n:
            s_new = -0.5 * ds * n
        if s_new > smax + 0.5 * ds * n:
            s_new = smax + 0.5 * ds * n
        s = s_new
        if abs(f) < 1e-10:
            break
    i = _seg_index(s, ds, n)
    u = (s - i * ds) / ds
    px = X[i] + u * (X[i + 1] - X[i])
    py = Y[i] + u * (Y[i + 1] - Y[i])
    th = TH[i] + u * (TH[i + 1] - TH[i])
    c = math.cos(th)
    sn = math.sin(th)
    rx = qx - px
    ry = qy - py
    return s, -rx * sn + ry * c, th, rx * c + ry * sn


@njit(cache=True)
def _to_frame_many(qx, qy, hint, G, ds, win, S_out, D_out):
    """Vectorised :func:`_to_frame1`; a NaN hint of point k > 0 uses point k-1's s (polylines)."""
    prev = math.nan
    for k in range(qx.shape[0]):
        h = hint[k]
        if math.isnan(h):
            h = prev
        s, d, _, _ = _to_frame1(qx[k], qy[k], h, G, ds, win)
        S_out[k] = s
        D_out[k] = d
        prev = s


@njit(cache=True)
def _to_xy_many(s, d, G, ds, X_out, Y_out):
    for k in range(s.shape[0]):
        x, y, _ = _to_xy1(s[k], d[k], G, ds)
        X_out[k] = x
        Y_out[k] = y


@dataclass(frozen=True, eq=False)
class ReferenceLine:
    """The reference line on a uniform grid (module docstring). Arrays have shape (n,)."""

    ds_m: float
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    kappa: np.ndarray
    window_m: float = DEFAULT_WINDOW_M

    def __post_init__(self) -> None:
        object.__setattr__(self, "_G", np.ascontiguousarray(np.stack([self.x, self.y, self.theta]), dtype=np.float64))
        object.__setattr__(self, "_w", max(int(math.ceil(self.window_m / self.ds_m)), 2))

    @property
    def length_m(self) -> float:
        return (self.x.shape[0] - 1) * self.ds_m

    # --- scalar (hot path) -------------------------------------------------------------
    def frame1(self, x: float, y: float, hint_s: float = math.nan) -> tuple[float, float, float]:
        """One point -> ``(s, d, theta(s))`` [m, m, rad]."""
        s, d, th, _ = _to_frame1(float(x), float(y), float(hint_s), self._G, self.ds_m, self._w)
        return s, d, th

    def xy1(self, s: float, d: float) -> tuple[float, float, float]:
        """One frame point -> ``(x, y, theta(s))`` [m, m, rad]."""
        return _to_xy1(float(s), float(d), self._G, self.ds_m)

    # --- vectorised ----------------------------------------------------------------------
    def to_frame(self, x, y, hint_s=None) -> tuple[np.ndarray, np.ndarray]:
        """Points (k,) -> ``(s (k,), d (k,))``. ``hint_s`` scalar or (k,); None/NaN: each point
        searches near the previous point's ``s`` (the first globally): right for a polyline."""
        qx = np.ascontiguousarray(np.atleast_1d(x), dtype=np.float64)
        qy = np.ascontiguousarray(np.atleast_1d(y), dtype=np.float64)
        h = np.full(qx.shape, np.nan) if hint_s is None else np.ascontiguousarray(
            np.broadcast_to(np.asarray(hint_s, dtype=np.float64), qx.shape))
        S = np.empty_like(qx)
        D = np.empty_like(qx)
        _to_frame_many(qx, qy, h, self._G, self.ds_m, self._w, S, D)
        return S, D

    def to_xy(self, s, d) -> tuple[np.ndarray, np.ndarray]:
        """Frame points (k,) -> ``(x (k,), y (k,))``."""
        s = np.ascontiguousarray(np.atleast_1d(s), dtype=np.float64)
        d = np.ascontiguousarray(np.broadcast_to(np.asarray(d, dtype=np.float64), s.shape))
        X = np.empty_like(s)
        Y = np.empty_like(s)
        _to_xy_many(s, d, self._G, self.ds_m, X, Y)
        return X, Y

    def heading_at(self, s) -> np.ndarray:
        """Heading of the line at ``s`` [rad, CCW from +x], linear between nodes."""
        return self._lin(self.theta, s)

    def curvature_at(self, s) -> np.ndarray:
        """Curvature at ``s`` [1/m], + to the left, linear between nodes (continuous)."""
        return self._lin(self.kappa, s)

    def _lin(self, arr, s):
        s = np.asarray(s, dtype=np.float64)
        n = arr.shape[0]
        i = np.clip(np.floor(s / self.ds_m).astype(np.int64), 0, n - 2)
        u = (s - i * self.ds_m) / self.ds_m
        return arr[i] + u * (arr[i + 1] - arr[i])


def _resample(pts: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    seg = np.hypot(*np.diff(pts, axis=0).T)
    keep = np.concatenate([[True], seg > 1e-6])
    pts = pts[keep]
    seg = np.hypot(*np.diff(pts, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(int(math.ceil(s[-1] / step)), 1) + 1
    t = np.linspace(0.0, s[-1], n)
    return t, np.column_stack([np.interp(t, s, pts[:, 0]), np.interp(t, s, pts[:, 1])])


def _fit(t: np.ndarray, P: np.ndarray, lam: float, smooth_m: float, max_dev_m: float, bound_left: np.ndarray,
         bound_right: np.ndarray):
    """The smoothing splines ``(x(t), y(t))`` of samples ``P`` (n, 2) at ``t`` (n,) [m] with penalty
    ``lam``, refitted with larger weights where a fitted point lies farther than ``max_dev_m`` [m]
    to the left of its sample where ``bound_left`` (n,) holds, or to the right where
    ``bound_right`` does (module docstring, 'Bounded deviation')."""
    from scipy.interpolate import make_smoothing_spline

    tan = np.gradient(P, axis=0)
    tan /= np.maximum(np.hypot(tan[:, 0], tan[:, 1]), 1e-12)[:, None]
    w = None  # the plain fit first: a line within the bound is exactly that fit
    reach = max(int(math.ceil(smooth_m)), 1)
    kernel = np.ones(2 * reach + 1)
    frozen = np.zeros(t.shape[0], dtype=bool)  # where the line turns as sharply as a car can
    raised = None  # the samples whose weights the last refit raised
    for _ in range(2 * _MAX_REFITS + 1):
        sx = make_smoothing_spline(t, P[:, 0], w=w, lam=lam)
        sy = make_smoothing_spline(t, P[:, 1], w=w, lam=lam)
        if raised is not None:
            dx, dy, ddx, ddy = sx(t, 1), sy(t, 1), sx(t, 2), sy(t, 2)
            sharp = np.abs(dx * ddy - dy * ddx) > MAX_CURVATURE_PER_M * np.hypot(dx, dy) ** 3
            back = (np.convolve(sharp.astype(np.float64), kernel, mode="same") > 0.0) & raised
            if back.any():  # too sharp there: that refit is undone there, and no more are made there
                w[back] /= _REFIT_WEIGHT_GAIN
                frozen |= np.convolve(back.astype(np.float64), kernel, mode="same") > 0.0
                raised = None
                continue
        ex, ey = sx(t) - P[:, 0], sy(t) - P[:, 1]
        lat = ey * tan[:, 0] - ex * tan[:, 1]  # + to the left of the chain
        far = ((bound_left & (lat > max_dev_m)) | (bound_right & (lat < -max_dev_m))) & ~frozen
        if not far.any():
            break
        raised = (np.convolve(far.astype(np.float64), kernel, mode="same") > 0.0) & ~frozen
        w = np.ones(t.shape[0]) if w is None else w
        w[raised] *= _REFIT_WEIGHT_GAIN
    return sx, sy


def build_reference_line(points, ds_m: float = DEFAULT_DS_M, smooth_m: float = 8.0,
                         max_dev_m: float = MAX_DEVIATION_M, on_road=None) -> ReferenceLine:
    """The reference line of a raw polyline ``points`` (k, 2) [m] (module docstring).

    ``smooth_m`` is the length scale of the smoothing spline (its penalty is ``smooth_m**3``
    per metre of samples): kinks of the joined lane shapes are rounded over roughly that length,
    but the line keeps within ``max_dev_m`` [m] of the polyline's samples on the sides with no
    lane beside it ('Bounded deviation'). ``on_road``: ``(m, 2) points -> (m,) bool``, whether
    each point lies on a lane of the road; None: no lane beside the polyline anywhere.
    """
    pts = np.asarray(points, dtype=np.float64)
    t, P = _resample(pts, 1.0)
    if t.shape[0] < 5:
        raise ValueError("reference line shorter than 4 m")
    lam = smooth_m**3
    bound_left = bound_right = np.ones(t.shape[0], dtype=bool)
    if on_road is not None and math.isfinite(max_dev_m):
        tan = np.gradient(P, axis=0)
        nrm = np.column_stack([-tan[:, 1], tan[:, 0]]) / np.maximum(np.hypot(tan[:, 0], tan[:, 1]), 1e-12)[:, None]
        bound_left = ~np.asarray(on_road(P + NEIGHBOUR_PROBE_M * nrm), dtype=bool)
        bound_right = ~np.asarray(on_road(P - NEIGHBOUR_PROBE_M * nrm), dtype=bool)
    sx, sy = _fit(t, P, lam, smooth_m, max_dev_m, bound_left, bound_right)
    tf = np.linspace(0.0, t[-1], int(math.ceil(t[-1] / 0.1)) + 1)
    x, y = sx(tf), sy(tf)
    dx, dy = sx(tf, 1), sy(tf, 1)
    ddx, ddy = sx(tf, 2), sy(tf, 2)
    # arc length by the speed |r'(t)| (trapezoid on a 0.1 m parameter grid)
    sp = np.hypot(dx, dy)
    arc = np.concatenate([[0.0], np.cumsum(0.5 * (sp[1:] + sp[:-1]) * np.diff(tf))])
    th = np.unwrap(np.arctan2(dy, dx))
    ka = (dx * ddy - dy * ddx) / sp**3
    n = int(math.floor(arc[-1] / ds_m)) + 1
    sg = np.arange(n) * ds_m
    return ReferenceLine(ds_m, np.interp(sg, arc, x), np.interp(sg, arc, y), np.interp(sg, arc, th), np.interp(sg, arc, ka))
