"""The compiled ray test of :class:`renderer.shapes.height_field.HeightField` (numba).

heightfield.cpp walks a ray through the grid's cells in order (a DDA) and tests
each cell's two triangles, stopping at the first cell with a hit; a loop per
ray, which numba compiles.  Imported only when a scene has a height field.
"""
from __future__ import annotations

import numpy as np

from renderer.compiled import announce_first_compilation  # before numba: its cache folder
from numba import njit  # noqa: E402

announce_first_compilation("_height_field_kernel.intersect", "the height field's ray test")

EPSILON = 1e-10
HFIELD_TOLERANCE = 1e-6
MAX_DISTANCE = 1e7
#: intersect_pixel's margin on a triangle's edges.
EDGE = 1e-4


@njit(cache=True, nogil=True)
def _box(p, d, lower, upper):
    """The ray's (entry, exit) depths of the box, or (inf, -inf)."""
    near, far = -np.inf, np.inf
    for axis in range(3):
        if abs(d[axis]) < EPSILON:
            if p[axis] < lower[axis] or p[axis] > upper[axis]:
                return np.inf, -np.inf
            continue
        a = (lower[axis] - p[axis]) / d[axis]
        b = (upper[axis] - p[axis]) / d[axis]
        if a > b:
            a, b = b, a
        near = max(near, a)
        far = min(far, b)
    return near, far


@njit(cache=True, nogil=True)
def _cell(heights, x, z, p, d, mindist, after, maxdist):
    """intersect_pixel: the nearest hit of the cell's two triangles at a depth from
    ``mindist`` to ``maxdist`` and beyond ``after`` (inf: none), and which (0: the
    one at (x, z), 1: the one at (x+1, z+1))."""
    y1, y2 = heights[z, x], heights[z, x + 1]
    y3, y4 = heights[z + 1, x], heights[z + 1, x + 1]
    best, which = np.inf, 0
    for triangle in range(2):
        if triangle == 0:
            ox, oy, oz = float(x), y1, float(z)
            nx, ny, nz = y1 - y2, 1.0, y1 - y3
        else:
            ox, oy, oz = float(x + 1), y4, float(z + 1)
            nx, ny, nz = y3 - y4, 1.0, y2 - y4
        along = nx * d[0] + ny * d[1] + nz * d[2]
        if abs(along) <= EPSILON:
            continue
        depth = (nx * (ox - p[0]) + ny * (oy - p[1]) + nz * (oz - p[2])) / along
        if not (mindist <= depth <= maxdist) or depth <= after:
            continue
        s = p[0] + depth * d[0] - x
        t = p[2] + depth * d[2] - z
        if triangle == 0:
            inside = s >= -EDGE and t >= -EDGE and s + t <= 1.0 + EDGE
        else:
            inside = s <= 1.0 + EDGE and t <= 1.0 + EDGE and s + t >= 1.0 - EDGE
        if inside and depth < best:
            best, which = depth, triangle
    return best, which


@njit(cache=True, nogil=True, error_model="numpy")
def intersect(origins, directions, t_min, heights, lower, upper):
    """For height-field-space rays (unnormalised: depths are the world's): the first
    cell's nearest hit ``> t_min`` along each (inf: none) and its part (cell * 2 +
    triangle)."""
    n = origins.shape[0]
    rows, columns = heights.shape
    last_x, last_z = columns - 2, rows - 2
    result = np.full(n, np.inf)
    part = np.zeros(n, dtype=np.int64)
    for r in range(n):
        p, d = origins[r], directions[r]
        near, far = _box(p, d, lower, upper)
        if near > far or far < HFIELD_TOLERANCE:
            continue
        near = max(near, HFIELD_TOLERANCE)
        start = p + near * d
        x = min(max(int(np.floor(start[0])), 0), last_x)
        z = min(max(int(np.floor(start[2])), 0), last_z)
        step_x = 1 if d[0] > 0.0 else -1
        step_z = 1 if d[2] > 0.0 else -1
        # the depths at which the ray leaves the current cell's column in x and in z
        next_x = ((x + (step_x > 0)) - p[0]) / d[0] if abs(d[0]) > EPSILON else np.inf
        next_z = ((z + (step_z > 0)) - p[2]) / d[2] if abs(d[2]) > EPSILON else np.inf
        delta_x = abs(1.0 / d[0]) if abs(d[0]) > EPSILON else np.inf
        delta_z = abs(1.0 / d[2]) if abs(d[2]) > EPSILON else np.inf
        while 0 <= x <= last_x and 0 <= z <= last_z:
            depth, which = _cell(heights, x, z, p, d, near, t_min[r], min(far, MAX_DISTANCE))
            if depth < np.inf:
                result[r] = depth
                part[r] = 2 * (z * (last_x + 1) + x) + which
                break
            if min(next_x, next_z) > far:
                break
            if next_x < next_z:
                x += step_x
                next_x += delta_x
            else:
                z += step_z
                next_z += delta_z
    return result, part
