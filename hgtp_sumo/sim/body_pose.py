"""Where a vehicle's body points on a curved road frame: its heading measured from the chord to
its front's point of the lane, not from the road's tangent at its centre.

The road frame holds a vehicle by the centre of its box ``(s, d)`` and a heading ``psi``; SUMO
places it by its *front bumper* and maps that point onto a lane. Measured from the tangent at the
centre, ``psi = 0`` on a curve of curvature ``kappa`` puts the front ``L/2`` ahead along the
tangent, off the lane's centre by about ``kappa (L/2)^2 / 2`` toward the outside: 2.8 m for a
12 m truck in a junction corner of 6.4 m radius (SUMO maps its front bumper 1.4-1.9 m off a
3.2 m lane's centre while its centre stands on the lane's centre), 0.6 m for a 5 m car at
0.18 1/m. SUMO's own driver sets a vehicle's angle from its front and back on the lane, so its
body is a chord of the lane.

So the heading ``psi`` of the frame is measured from the chord ``chi(s, d)`` from the centre's
point ``P(s, d)`` to the point ``P(s_f, d)`` of the same offset half a length ahead (``s_f >= s``
with ``|P(s_f, d) - P(s, d)| = L/2``; ``s_f = s + L/2`` on a straight):
``phi = chi(s, d) + psi`` is the body's world heading, and a vehicle that holds ``psi = 0`` at
``d`` has its front on the lane line at ``d`` wherever the road turns (its centre on that line
too). On a straight stretch ``chi`` is the road's heading. The map is its own exact inverse:
from SUMO's front ``F`` and heading ``phi``, ``C = F - L/2 (cos phi, sin phi)``, ``(s, d)`` the
frame point of ``C``, ``psi = phi - chi(s, d)``.

On gently curved roads (the paper's, 0.0036 1/m at most) the difference is a few centimetres and
the heading stays the tangent's, as SUMO scenarios run by :mod:`hgtp_sumo.sim.session` measure it
(an exported run taken over by ``attach`` then drives the run's trajectory): the chord's turn
counts in full where the line within half a length ahead turns with ``|kappa| >=``
:data:`TIGHT_CURVATURE_PER_M`, not at all up to :data:`GENTLE_CURVATURE_PER_M`, in proportion
between -- a function of ``(s, d)`` alone, so the map stays its own exact inverse.
"""

from __future__ import annotations

import math

from numba import njit

from ..road.frame import _to_xy1


#: Largest ``|kappa|`` [1/m] within half a length ahead where the heading is the tangent's (a
#: radius of 100 m: a 12 m truck's front 0.18 m outside its lane line, a 5 m car's 3 cm).
GENTLE_CURVATURE_PER_M = 0.01
#: From this ``|kappa|`` [1/m] on (a radius of 50 m) the heading is measured from the whole chord.
TIGHT_CURVATURE_PER_M = 0.02
#: Steps of the search for the lane line's point half a length from the centre (``_chord_heading``).
_CHORD_STEPS = 8


@njit(cache=True)
def _chord_share(s, half, K, ds):
    """The share in [0, 1] of the chord's turn a heading is measured from at ``s``: 0 where the
    line's ``|kappa|`` (samples ``K``) stays within :data:`GENTLE_CURVATURE_PER_M` over
    ``[s, s + half]``, 1 from :data:`TIGHT_CURVATURE_PER_M`, linear between."""
    n = K.shape[0]
    i0 = min(max(int(math.floor(s / ds)), 0), n - 1)
    i1 = min(max(int(math.ceil((s + half) / ds)), i0), n - 1)
    k = 0.0
    for i in range(i0, i1 + 1):
        a = abs(K[i])
        if a > k:
            k = a
    if k <= GENTLE_CURVATURE_PER_M:
        return 0.0
    if k >= TIGHT_CURVATURE_PER_M:
        return 1.0
    return (k - GENTLE_CURVATURE_PER_M) / (TIGHT_CURVATURE_PER_M - GENTLE_CURVATURE_PER_M)


@njit(cache=True)
def _chord_heading(s, d, half, G, K, ds):
    """``(x, y, chi)`` [m, m, rad]: the world point of frame point ``(s, d)`` and the heading of the
    chord from it to the point of the line at offset ``d`` a distance ``half`` from it (CCW from
    +x, on the branch of the road's heading at ``s``); ``G`` the reference line's nodes
    (:func:`hgtp_sumo.road.frame._to_xy1`)."""
    xc, yc, th = _to_xy1(s, d, G, ds)
    if half <= 0.0:
        return xc, yc, th
    w = _chord_share(s, half, K, ds)
    if w <= 0.0:
        return xc, yc, th
    # the point of the line at offset d whose distance from the centre is the half length: the
    # distance grows with the arc length ahead (at a rate (1 - kappa d) cos(angle)); secant steps
    # from the centre (distance 0) and s + half converge within a few steps
    s0 = s
    r0 = 0.0
    sf = s + half
    dx = 0.0
    dy = 0.0
    for _ in range(_CHORD_STEPS):
        xf, yf, _t = _to_xy1(sf, d, G, ds)
        dx = xf - xc
        dy = yf - yc
        r = math.sqrt(dx * dx + dy * dy)
        if abs(r - half) < 1e-6 or abs(r - r0) < 1e-9:
            break
        s0, r0, sf = sf, r, sf + (half - r) * (sf - s0) / (r - r0)
    if dx * dx + dy * dy < 1e-12:
        return xc, yc, th
    # the chord's turn from the tangent, in (-pi, pi], added to the tangent's unwrapped heading
    c = math.cos(th)
    sn = math.sin(th)
    return xc, yc, th + w * math.atan2(-dx * sn + dy * c, dx * c + dy * sn)


def chord_heading_rad(line, s_m: float, d_m: float, half_length_m: float) -> tuple[float, float, float]:
    """``(x [m], y [m], chi [rad])`` of a vehicle's centre at frame point ``(s_m, d_m)`` of the
    reference line ``line`` (:class:`~hgtp_sumo.road.frame.ReferenceLine`) and the chord heading
    its frame heading is measured from (module docstring), for half length ``half_length_m``."""
    return _chord_heading(float(s_m), float(d_m), float(half_length_m), line._G, line.kappa, float(line.ds_m))
