"""The steering bound a replan may use where the road turns: enough to follow the road's curvature
ahead of the car, with the same lane-keeping headroom on a curve as on a straight.

On a curve of curvature ``kappa`` [1/m] a kinematic bicycle of wheelbase ``L`` holds its heading
relative to the road only with ``delta = atan(L kappa)`` (``psi' = v tan(delta) / L - kappa s'``,
:mod:`hgtp_sumo.dynamics`). The vehicle's own bound ``steer_max_rad`` (the paper's 0.0867 rad:
0.029 1/m on a 3 m wheelbase) is kept wherever it leaves at least half of itself for lane keeping
above what the road needs; where it does not (a ramp's loop of 0.044 1/m), the bound of the replan
is ``atan(L |kappa|max) + steer_max_rad / 2``, with ``|kappa|max`` the largest curvature within
the reach of the horizon ahead of the car (its speed times the horizon, plus :data:`REACH_PAD_M`).
On the paper's roads (straight, or 0.0036 1/m at most) the bound is the vehicle's own.

Where the bound is widened, each step of the plan also gets its own steering window: the steer
that holds the car's heading relative to the road at the curvature it can meet during that step,
``atan(L kappa / (1 - kappa d))`` over the ``s`` it reaches at the model's acceleration bounds, give or take the vehicle's own ``steer_max_rad``, within the
replan's bound (:func:`steer_window_rad`); toward the corner's outside (less steer than the corner
needs) the window keeps ``steer_max_rad`` only from :data:`CRAWL_FULL_MPS` up, and a share of it
in proportion to the speed below (:data:`CRAWL_MIN_SHARE` at least). The control term pulls the
steer toward zero, which on a corner is that side's edge; where the car is slow its lane term sees
too little road within the horizon to pull back, and a steer at that edge turns the heading away
from the road's by ``steer_max_rad / L`` per metre travelled whatever the speed: a truck queued
through a 6.4 m-radius corner, a metre at a time, turned 0.1 rad off the road, which put its front
bumper, 6 m ahead, 0.7 m off its lane's centre. The replan's bound alone is one box for the whole
horizon: on a junction corner shorter than the horizon's reach (a ramp's 6.6 m radius, 45 degrees
in 12 m) it let the plan steer by the corner's need plus its own bound *against* the corner (a
right-hand corner's 0.42 rad taken at +0.47 rad: a swing across two lanes within 0.4 s), and at a
crawl through such a corner, where the lane term sees little of the road within the horizon, the
control term held the steer near zero while the road turned under the car (its heading 0.16 rad
off the road after a metre, the car's front off the lane). Within the window the car follows the
corner and keeps its own bound for lane keeping and lane changes, as on a straight road.

Where the bound is widened, the control term's steering reference (``control_ref_steer_rad``,
:mod:`hgtp_sumo.tactical.terms`) is widened in the same ratio (:func:`steer_ref_rad`): the paper's
reference prices a steer of its own bound as a hard manoeuvre, and on a junction curve of a real
net (a 0.13 1/m ramp corner, 0.37 rad merely to follow it) that price outweighs the lane term, so
the planned car cuts too little of the curve and leaves its lane on the far side. Scaled, following
such a curve costs what following the paper's curve costs. Elsewhere the reference is the car's own.
"""

from __future__ import annotations

import math

import numpy as np

#: Added to the horizon's reach at the car's speed [m]: the car's length and a replan's slack.
REACH_PAD_M = 10.0
#: Share of the vehicle's steering bound kept for lane keeping above the road's need.
HEADROOM_SHARE = 0.5
#: Smallest ``1 - kappa d`` of a window's road-following steer (a car far inside a tight curve).
MIN_FRAME_SCALE = 0.5
#: Speed [m/s] from which a window's side toward the corner's outside is the car's whole
#: ``steer_max_rad``; below it that side shrinks in proportion to the speed.
CRAWL_FULL_MPS = 5.0
#: Smallest share of ``steer_max_rad`` a window keeps toward the corner's outside (at a standstill).
CRAWL_MIN_SHARE = 0.1


def max_curvature_ahead(ds_m: float, kappa: np.ndarray, s_m: float, reach_m: float) -> float:
    """``max |kappa|`` [1/m] of the samples ``kappa`` (n,) (every ``ds_m`` from s = 0) over
    ``[s_m, s_m + reach_m]``; the nearest sample when the span holds none."""
    n = kappa.shape[0]
    i0 = min(max(int(math.floor(s_m / ds_m)), 0), n - 1)
    i1 = min(max(int(math.ceil((s_m + max(reach_m, 0.0)) / ds_m)), i0), n - 1)
    return float(np.abs(kappa[i0:i1 + 1]).max())


def steer_bound_rad(steer_max_rad: float, wheelbase_m: float, kappa_max: float) -> float:
    """The steering bound [rad] of a replan whose road ahead turns with at most ``kappa_max``
    [1/m] (module docstring): ``steer_max_rad`` unless the road needs more."""
    need = math.atan(wheelbase_m * abs(kappa_max)) + HEADROOM_SHARE * steer_max_rad
    return max(steer_max_rad, need)


def steer_ref_rad(steer_ref_rad: float, steer_max_rad: float, bound_rad: float) -> float:
    """The control term's steering reference [rad] of a replan whose steering bound is
    ``bound_rad`` (module docstring): ``steer_ref_rad`` scaled by ``bound_rad / steer_max_rad``
    where the bound is widened above the car's own ``steer_max_rad``, else ``steer_ref_rad``."""
    if bound_rad <= steer_max_rad:
        return steer_ref_rad
    return steer_ref_rad * bound_rad / steer_max_rad


def steer_window_rad(ds_m: float, kappa: np.ndarray, s_m: float, d_m: float, speed_mps: float, dt_s: float,
                     steps: int, accel_lo_mps2: float, accel_hi_mps2: float, wheelbase_m: float,
                     steer_max_rad: float, bound_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """Per-step steering windows ``(lo (steps,), hi (steps,))`` [rad] of a replan from ``s_m``,
    ``d_m`` at ``speed_mps`` (module docstring): step ``k`` starts within the travel of
    ``k dt_s`` at accelerations ``accel_lo_mps2 .. accel_hi_mps2`` (never backwards); its window is
    the road-following steer over that span (the curvature linear between its samples, as the
    model reads it) widened by ``steer_max_rad`` either side, clipped to ``[-bound_rad, bound_rad]``."""
    n = kappa.shape[0]
    v = max(float(speed_mps), 0.0)
    lo = np.empty(steps)
    hi = np.empty(steps)
    out = steer_max_rad * min(max(v / CRAWL_FULL_MPS, CRAWL_MIN_SHARE), 1.0)
    grid = np.arange(n) * ds_m
    for k in range(steps):
        t = k * dt_s
        a = s_m + max(v * t + 0.5 * min(accel_lo_mps2, 0.0) * t * t, 0.0)
        b = s_m + v * t + 0.5 * max(accel_hi_mps2, 0.0) * t * t
        i0 = min(max(int(math.ceil(a / ds_m)), 0), n - 1)
        i1 = min(max(int(math.floor(b / ds_m)), 0), n - 1)
        kap = np.concatenate([np.interp([a, b], grid, kappa), kappa[i0:i1 + 1] if i1 >= i0 else kappa[:0]])
        need = np.arctan(wheelbase_m * kap / np.maximum(1.0 - kap * d_m, MIN_FRAME_SCALE))
        n_lo, n_hi = float(need.min()), float(need.max())
        lo[k] = min(max(n_lo - (out if n_lo > 0.0 else steer_max_rad), -bound_rad), bound_rad)
        hi[k] = min(max(n_hi + (out if n_hi < 0.0 else steer_max_rad), -bound_rad), bound_rad)
    return lo, hi
