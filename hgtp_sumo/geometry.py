"""Planar geometry of vehicle footprints in the road frame.

A footprint is an oriented rectangle: centre ``(s, d)`` [m], heading ``psi`` [rad] from the road
direction (counter-clockwise), length ``L`` and width ``W`` [m]. Overlap uses the separating-axis
theorem (two rectangles are disjoint iff their projections on one of the four edge normals are
disjoint); it is exact, not a circle or Gaussian approximation.
"""

from __future__ import annotations

import math

import numpy as np


def corners(s: float, d: float, psi: float, length: float, width: float) -> np.ndarray:
    """Corners of the footprint, shape (4, 2), counter-clockwise from front-right."""
    c, si = math.cos(psi), math.sin(psi)
    hl, hw = 0.5 * length, 0.5 * width
    local = np.array([[hl, -hw], [hl, hw], [-hl, hw], [-hl, -hw]])
    rot = np.array([[c, -si], [si, c]])
    return local @ rot.T + np.array([s, d])


def rectangles_overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """True when footprints ``a`` and ``b`` (each ``[s, d, psi, L, W]``) intersect (touching counts)."""
    ca, cb = corners(*a), corners(*b)
    for poly in (ca, cb):
        for i in range(2):  # two distinct edge normals per rectangle
            edge = poly[i + 1] - poly[i]
            axis = np.array([-edge[1], edge[0]])
            pa, pb = ca @ axis, cb @ axis
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True
