"""The compiled ray test of :class:`renderer.shapes.superellipsoid.Superellipsoid` (numba).

superellipsoid.cpp walks each ray through the pieces that nine planes and the
bounding box cut it into and looks for a sign change of the surface's function
in each, with a search of its own when there is none; that walk is a loop per
ray, which numpy cannot vectorise and numba compiles.  Imported only when a
scene has a superellipsoid (renderer.compiled sets numba's cache folder).
"""
from __future__ import annotations

import numpy as np

from renderer.compiled import announce_first_compilation  # before numba: its cache folder
from numba import njit  # noqa: E402

announce_first_compilation("_superellipsoid_kernel.intersect", "the superellipsoid's ray test")

# superellipsoid.cpp's constants
EPSILON = 1e-10
DEPTH_TOLERANCE = 1e-4
ZERO_TOLERANCE = 1e-10
MIN_VALUE = -1.01
MAX_VALUE = 1.01
MAX_ITERATIONS = 20
MAX_DISTANCE = 1e7
BOUND_HUGE = 2e10
PLANES = np.array([[1.0, 1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 0.0, 1.0], [1.0, 0.0, -1.0],
                   [0.0, 1.0, 1.0], [0.0, 1.0, -1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0],
                   [0.0, 0.0, 1.0]])


@njit(cache=True, nogil=True, inline="always")
def _power(x, e):
    """superellipsoid.cpp's power: small whole powers by products, others by pow."""
    i = int(e)
    if e == float(i):
        if i == 0:
            return 1.0
        if i == 1:
            return x
        if i == 2:
            return x * x
        if i == 3:
            return x * x * x
        if i == 4:
            b = x * x
            return b * b
        if i == 5:
            b = x * x
            return b * b * x
        if i == 6:
            b = x * x
            return b * b * b
    return x ** e


@njit(cache=True, nogil=True, inline="always")
def _g(x, y, e):
    g = 0.0
    if x > y:
        g = 1.0 + _power(y / x, e)
        if g != 1.0:
            g = _power(g, 1.0 / e)
        g *= x
    elif y != 0.0:
        g = 1.0 + _power(x / y, e)
        if g != 1.0:
            g = _power(g, 1.0 / e)
        g *= y
    return g


@njit(cache=True, nogil=True)
def value(px, py, pz, power):
    """The surface's function at an object-space point: 0 on it, negative inside."""
    return _g(_g(abs(px), abs(py), power[0]), abs(pz), power[2]) - 1.0


@njit(cache=True, nogil=True, inline="always")
def _slab(p, d, t_low, t_high):
    """One axis of intersect_box: the new (low, high, hit) of the interval."""
    if abs(d) > EPSILON:
        if d > EPSILON:
            low = (MIN_VALUE - p) / d
            high = (MAX_VALUE - p) / d
        else:
            high = (MIN_VALUE - p) / d
            low = (MAX_VALUE - p) / d
        if high < t_high:
            if high < EPSILON:
                return t_low, t_high, False
            if low > t_low:
                if low > high:
                    return t_low, t_high, False
                t_low = low
            elif t_low > high:
                return t_low, t_high, False
            t_high = high
        elif low > t_low:
            if low > t_high:
                return t_low, t_high, False
            t_low = low
    elif p < MIN_VALUE or p > MAX_VALUE:
        return t_low, t_high, False
    return t_low, t_high, True


@njit(cache=True, nogil=True)
def _solve_hit1(v0, p0, v1, p1, power):
    """The root between two points of opposite sign: chord and midpoint together."""
    p0 = p0.copy()
    p1 = p1.copy()
    for _ in range(MAX_ITERATIONS):
        if abs(v0) < ZERO_TOLERANCE:
            return p0
        if abs(v1) < ZERO_TOLERANCE:
            return p1
        x = abs(v0) / abs(v1 - v0)
        p2 = p0 + x * (p1 - p0)
        v2 = value(p2[0], p2[1], p2[2], power)
        p3 = p0 + 0.5 * (p1 - p0)
        v3 = value(p3[0], p3[1], p3[2], power)
        if v2 * v3 < 0.0:
            v0, p0, v1, p1 = v2, p2, v3, p3
        elif abs(v2) < abs(v3):
            if v0 * v2 < 0.0:
                v1, p1 = v2, p2
            else:
                v0, p0 = v2, p2
        else:
            if v0 * v3 < 0.0:
                v1, p1 = v3, p3
            else:
                v0, p0 = v3, p3
    return p0 if abs(v0) < abs(v1) else p1


@njit(cache=True, nogil=True)
def _check_hit2(p, d, t0, p0, v0, t1, power):
    """check_hit2: a root the samples' signs hide, sought by secant steps from t0;
    (found, distance)."""
    dt0 = t0
    dt1 = t0 + 0.0001 * (t1 - t0)
    maxdelta = t1 - t0
    deltat = 0.0
    i = 0
    while dt0 < t1 and i < MAX_ITERATIONS:
        p1 = p + dt1 * d
        v1 = value(p1[0], p1[1], p1[2], power)
        if v0 * v1 < 0.0:
            q = _solve_hit1(v0, p0, v1, p1, power)
            return True, np.sqrt(np.sum((q - p) ** 2))
        if abs(v1) < ZERO_TOLERANCE:
            return True, dt1
        if (v0 > 0.0 and v1 > v0) or (v0 < 0.0 and v1 < v0):
            break
        if v1 == v0:
            break
        deltat = v1 * (dt1 - dt0) / (v1 - v0)
        if abs(deltat) > maxdelta:
            break
        v0 = v1
        dt0 = dt1
        dt1 -= deltat
        i += 1
    return False, 0.0


@njit(cache=True, nogil=True, error_model="numpy")
def intersect(origins, directions, t_min, power):
    """For object-space rays (unnormalised directions): the nearest world depth
    ``> t_min`` (inf: none), as Superellipsoid::Intersect finds them in order."""
    n = origins.shape[0]
    result = np.full(n, np.inf)
    dists = np.empty(11)
    for r in range(n):
        p = origins[r]
        length = np.sqrt(np.sum(directions[r] ** 2))
        d = directions[r] / length
        floor = max(DEPTH_TOLERANCE, t_min[r])
        # intersect_box: the first axis sets the interval, the others narrow it
        if abs(d[0]) > EPSILON:
            if d[0] > EPSILON:
                t1 = (MIN_VALUE - p[0]) / d[0]
                t2 = (MAX_VALUE - p[0]) / d[0]
            else:
                t2 = (MIN_VALUE - p[0]) / d[0]
                t1 = (MAX_VALUE - p[0]) / d[0]
            hit = t2 >= EPSILON and t1 <= t2
        else:
            t1, t2 = -BOUND_HUGE, BOUND_HUGE
            hit = MIN_VALUE <= p[0] <= MAX_VALUE
        if hit:
            t1, t2, hit = _slab(p[1], d[1], t1, t2)
        if hit:
            t1, t2, hit = _slab(p[2], d[2], t1, t2)
        if not hit or t2 < DEPTH_TOLERANCE:
            continue
        if t1 < DEPTH_TOLERANCE:
            t1 = DEPTH_TOLERANCE
        dists[0] = t1
        dists[1] = t2
        count = 2
        margin = EPSILON * (t2 - t1)
        for k in range(PLANES.shape[0]):
            along = d[0] * PLANES[k, 0] + d[1] * PLANES[k, 1] + d[2] * PLANES[k, 2]
            if abs(along) < EPSILON:
                continue
            t = -(p[0] * PLANES[k, 0] + p[1] * PLANES[k, 1] + p[2] * PLANES[k, 2]) / along
            if t1 - margin <= t <= t2 + margin:
                dists[count] = t
                count += 1
        cuts = np.sort(dists[:count])
        p0 = p + cuts[0] * d
        v0 = value(p0[0], p0[1], p0[2], power)
        if abs(v0) < ZERO_TOLERANCE:
            depth = cuts[0] / length
            if floor < depth < MAX_DISTANCE:
                result[r] = depth
                continue
        for i in range(1, count):
            p1 = p + cuts[i] * d
            v1 = value(p1[0], p1[1], p1[2], power)
            found = False
            depth = 0.0
            if abs(v1) < ZERO_TOLERANCE:
                found, depth = True, cuts[i] / length
            elif v0 * v1 < 0.0:
                q = _solve_hit1(v0, p0, v1, p1, power)
                found, depth = True, np.sqrt(np.sum((q - p) ** 2)) / length
            else:
                hidden, t = _check_hit2(p, d, cuts[i - 1], p0, v0, cuts[i], power)
                if hidden:
                    depth = t / length
                    if not DEPTH_TOLERANCE < depth < MAX_DISTANCE:
                        break  # superellipsoid.cpp gives up on the ray here
                    found = True
            if found and floor < depth < MAX_DISTANCE:
                result[r] = depth
                break
            v0 = v1
            p0 = p1
    return result
