"""Compiled interpolation of a turbulent full field (:meth:`loads.turbulence.FullField.at`).

One loop over the points: the frozen-turbulence time of each point, its grid cell and the
eight-neighbour weights (linear in time, bilinear over y-z, the edges held), and the weighted
sum, with no temporary arrays. The numpy code of :meth:`FullField.at` stays the reference and
the fallback; tests/test_turbulence.py checks the two against each other to 1e-12.

numba is the optional ``fast`` extra (:mod:`turbines.compiled`); without it :data:`AVAILABLE`
is False and the numpy code runs.
"""
from __future__ import annotations

import math

import numpy as np

from turbines.compiled import AVAILABLE, compile_loops

__all__ = ["AVAILABLE", "gather"]
_LOOPS = ("_cell", "_gather")


def _cell(grid, x, uniform):
    """Cell index and weight of ``x`` on an ascending grid, as FullField._axis: uniform grids
    by arithmetic, others as numpy's searchsorted (side 'left'); the weight clipped to [0, 1]."""
    n = grid.shape[0]
    if uniform:
        d = (grid[n - 1] - grid[0]) / (n - 1)
        u = (x - grid[0]) / d
        i = min(max(int(math.floor(u)), 0), n - 2)
        w = u - i
    else:
        lo, hi = 0, n                     # first index with grid[k] >= x
        while lo < hi:
            mid = (lo + hi) // 2
            if grid[mid] < x:
                lo = mid + 1
            else:
                hi = mid
        i = min(max(lo - 1, 0), n - 2)
        w = (x - grid[i]) / (grid[i + 1] - grid[i])
    return i, min(max(w, 0.0), 1.0)


def _gather(flat, nt, ny, nz, y, z, uniform_y, uniform_z, periodic, dt, mean_speed, x_ref,
            t, points, out):
    """Fill ``out`` (n, 3) with the field at ``points`` (n, 3) and time ``t``."""
    for k in range(points.shape[0]):
        s = (t - (points[k, 0] - x_ref) / mean_speed) / dt
        if periodic:
            s = s % nt
            fl = math.floor(s)
            i0 = int(fl) % nt
            i1 = (i0 + 1) % nt
            wt = s - fl
        else:
            s = min(max(s, 0.0), nt - 1.0)
            i0 = min(int(math.floor(s)), nt - 2)
            i1 = i0 + 1
            wt = s - i0
        iy, wy = _cell(y, points[k, 1], uniform_y)
        iz, wz = _cell(z, points[k, 2], uniform_z)
        cell = iy * nz + iz
        w00, w01 = (1.0 - wy) * (1.0 - wz), (1.0 - wy) * wz
        w10, w11 = wy * (1.0 - wz), wy * wz
        a = i0 * ny * nz + cell
        b = i1 * ny * nz + cell
        for c in range(3):
            out[k, c] = ((1.0 - wt) * (w00 * flat[a, c] + w01 * flat[a + 1, c]
                                       + w10 * flat[a + nz, c] + w11 * flat[a + nz + 1, c])
                         + wt * (w00 * flat[b, c] + w01 * flat[b + 1, c]
                                 + w10 * flat[b + nz, c] + w11 * flat[b + nz + 1, c]))


def gather(flat, shape, y, z, uniform, periodic, dt, mean_speed, x_ref, t, points):
    """The field (flattened ``flat`` (nt ny nz, 3) of ``shape`` (nt, ny, nz)) at ``points``
    (n, 3) [m] and time ``t`` [s]: (n, 3) [m/s]. Compiles the loop at the first call."""
    compile_loops(globals(), _LOOPS)
    nt, ny, nz = shape
    out = np.empty((points.shape[0], 3))
    _gather(flat, nt, ny, nz, y, z, uniform[0], uniform[1], periodic, float(dt),
            float(mean_speed), float(x_ref), float(t), np.ascontiguousarray(points, float), out)
    return out
