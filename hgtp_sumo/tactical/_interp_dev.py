"""TEMPORARY development stand-in for ``hgtp_sumo.strategic.interp.interp_value_grad`` (issue 3).

Used only while the strategic layer's module does not exist; removed once it lands.
Multilinear interpolation over a C-order flattened grid, clamped off-grid (zero gradient along
clamped axes).
"""

import numpy as np
from numba import njit


@njit(cache=True)
def interp_value_grad(values_flat, lo, step, shape, x, grad_out):
    n = shape.shape[0]
    idx = np.empty(n, dtype=np.int64)
    w = np.empty(n)
    clamped = np.zeros(n, dtype=np.bool_)
    for a in range(n):
        if shape[a] == 1:
            idx[a] = 0
            w[a] = 0.0
            clamped[a] = True
            continue
        t = (x[a] - lo[a]) / step[a]
        if t <= 0.0:
            t = 0.0
            clamped[a] = True
        elif t >= shape[a] - 1:
            t = shape[a] - 1.0
            clamped[a] = True
        i = int(np.floor(t))
        if i >= shape[a] - 1:
            i = shape[a] - 2
        idx[a] = i
        w[a] = t - i
    val = 0.0
    for a in range(n):
        grad_out[a] = 0.0
    for corner in range(1 << n):
        flat = 0
        weight = 1.0
        for a in range(n):
            bit = (corner >> a) & 1
            if shape[a] == 1:
                if bit == 1:
                    weight = 0.0
                flat = flat * shape[a]
                continue
            flat = flat * shape[a] + idx[a] + bit
            weight *= w[a] if bit == 1 else 1.0 - w[a]
        if weight == 0.0 and True:
            pass
        v = values_flat[flat]
        val += weight * v
        for a in range(n):
            if clamped[a]:
                continue
            bit = (corner >> a) & 1
            dw = 1.0
            for b in range(n):
                if b == a:
                    continue
                bb = (corner >> b) & 1
                if shape[b] == 1:
                    dw *= 0.0 if bb == 1 else 1.0
                else:
                    dw *= w[b] if bb == 1 else 1.0 - w[b]
            grad_out[a] += (1.0 if bit == 1 else -1.0) * dw * v / step[a]
    return val
