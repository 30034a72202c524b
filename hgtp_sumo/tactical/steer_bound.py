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
