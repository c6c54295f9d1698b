"""The compiled ray test of :class:`renderer.shapes.blob.Blob` (numba).

blob.cpp sorts, along each ray, the intervals where each element (sphere,
ellipsoid, cylinder, the cylinder's two hemispheres) has influence, sweeps them
adding and removing each element's quartic in ``t``, and solves the sum minus
the threshold in each interval; a loop per ray, which numba compiles.  The
roots in an interval are found by isolating them between the roots of the
derivatives and bisecting: as accurate as POV-Ray's Sturm sequences.  Imported
only when a scene has a blob.
"""
from __future__ import annotations

import numpy as np

from renderer.compiled import announce_first_compilation  # before numba: its cache folder
from numba import njit  # noqa: E402

announce_first_compilation("_blob_kernel.intersect", "the blob's ray test")

# blob.cpp's and polynomialsolver.cpp's constants
EPSILON = 1e-10
BLOB_DEPTH_TOLERANCE = 1e-2
SMALL_TOLERANCE = 1e-3
SMALL_ENOUGH = 1e-10
ROOT_ELIMINATION = 1e-11
MAX_DISTANCE = 1e7
BOUND_HUGE = 2e10
BISECTIONS = 80

SPHERE, ELLIPSOID, BASE_HEMISPHERE, APEX_HEMISPHERE, CYLINDER = 0, 1, 2, 3, 4


@njit(cache=True, nogil=True, inline="always")
def _to_element(inverse, p, d):
    """A blob-space point and direction in an element's space."""
    pp = np.empty(3)
    dd = np.empty(3)
    for i in range(3):
        pp[i] = inverse[i, 0] * p[0] + inverse[i, 1] * p[1] + inverse[i, 2] * p[2] + inverse[i, 3]
        dd[i] = inverse[i, 0] * d[0] + inverse[i, 1] * d[1] + inverse[i, 2] * d[2]
    return pp, dd


@njit(cache=True, nogil=True)
def _influence(kind, centre, rad2, length, inverse, p, d, mindist):
    """intersect_element: (hit, tmin, tmax) of the element's region along the ray."""
    tmin, tmax = BOUND_HUGE, -BOUND_HUGE
    if kind == SPHERE or kind == ELLIPSOID:
        scale = 1.0
        pp, dd = p, d
        if kind == ELLIPSOID:
            pp, dd = _to_element(inverse, p, d)
            scale = np.sqrt(np.sum(dd * dd))
            dd = dd / scale
        v = pp - centre
        b = np.sum(v * dd)
        disc = b * b - np.sum(v * v) + rad2
        if disc < EPSILON:
            return False, 0.0, 0.0
        disc = np.sqrt(disc)
        tmax = (-b + disc) / scale
        tmin = (-b - disc) / scale
        if tmax < mindist:
            tmax = 0.0
        if tmin < mindist:
            tmin = 0.0
        if tmax == tmin:
            return False, 0.0, 0.0
        if tmax < tmin:
            tmin, tmax = tmax, tmin
        return True, tmin, tmax
    pp, dd = _to_element(inverse, p, d)
    scale = np.sqrt(np.sum(dd * dd))
    dd = dd / scale
    if kind == CYLINDER:
        a = dd[0] * dd[0] + dd[1] * dd[1]
        if a > EPSILON:
            b = pp[0] * dd[0] + pp[1] * dd[1]
            c = pp[0] * pp[0] + pp[1] * pp[1] - rad2
            disc = b * b - a * c
            if disc > EPSILON:
                disc = np.sqrt(disc)
                for t in ((-b + disc) / a, (-b - disc) / a):
                    w = pp[2] + t * dd[2]
                    if 0.0 <= w <= length:
                        tmin = min(tmin, t)
                        tmax = max(tmax, t)
        if abs(dd[2]) > EPSILON:
            for t in (-pp[2] / dd[2], (length - pp[2]) / dd[2]):
                u = pp[0] + t * dd[0]
                v = pp[1] + t * dd[1]
                if u * u + v * v <= rad2:
                    tmin = min(tmin, t)
                    tmax = max(tmax, t)
        tmin /= scale
        tmax /= scale
        if tmin < mindist:
            tmin = 0.0
        if tmax < mindist:
            tmax = 0.0
        return tmin < tmax, tmin, tmax
    # a hemisphere: the base one below z = 0, the apex one above z = length
    apex = kind == APEX_HEMISPHERE
    if apex:
        pp = pp.copy()
        pp[2] -= length
    b = np.sum(pp * dd)
    disc = b * b - np.sum(pp * pp) + rad2
    if disc < EPSILON:
        return False, 0.0, 0.0
    disc = np.sqrt(disc)
    tmax = -b + disc
    tmin = -b - disc
    if tmax < tmin:
        tmin, tmax = tmax, tmin
    z1 = pp[2] + tmin * dd[2]
    z2 = pp[2] + tmax * dd[2]
    # beyond the plane that cuts the sphere: z >= 0 for the base, z <= 0 for the apex
    away1 = z1 <= 0.0 if apex else z1 >= 0.0
    away2 = z2 <= 0.0 if apex else z2 >= 0.0
    if away1 and away2:
        return False, 0.0, 0.0
    if not away1 and not away2:
        return True, tmin / scale, tmax / scale
    t = -pp[2] / dd[2]
    if away1:
        tmin = 0.0 if t < mindist else t
    else:
        tmax = 0.0 if t < mindist else t
    return True, tmin / scale, tmax / scale


@njit(cache=True, nogil=True)
def _value(c, n, t):
    total = 0.0
    for k in range(n + 1):
        total = total * t + c[k]
    return total


@njit(cache=True, nogil=True)
def _roots_between(c, n, lo, hi, out):
    """The real roots in [lo, hi] of the degree-n polynomial ``c`` (highest power
    first, c[0] != 0) into ``out``; their count.  Between consecutive roots of the
    derivative the polynomial is monotonic: one bisection for each sign change."""
    if n == 1:
        t = -c[1] / c[0]
        if lo <= t <= hi:
            out[0] = t
            return 1
        return 0
    derivative = np.empty(n)
    for k in range(n):
        derivative[k] = c[k] * (n - k)
    turns = np.empty(n + 1)
    count = _roots_between(derivative, n - 1, lo, hi, turns[1:])
    turns[0] = lo
    turns[count + 1] = hi
    points = turns[:count + 2]
    points.sort()
    found = 0
    for k in range(count + 1):
        a, b = points[k], points[k + 1]
        fa, fb = _value(c, n, a), _value(c, n, b)
        if fa == 0.0:
            if found == 0 or out[found - 1] != a:
                out[found] = a
                found += 1
            continue
        if fb == 0.0:
            if k == count:  # the last end: a root on it is kept here
                out[found] = b
                found += 1
            continue
        if (fa < 0.0) == (fb < 0.0):
            continue
        for _ in range(BISECTIONS):
            middle = 0.5 * (a + b)
            if middle <= a or middle >= b:
                break
            fm = _value(c, n, middle)
            if (fm < 0.0) == (fa < 0.0):
                a, fa = middle, fm
            else:
                b = middle
        out[found] = 0.5 * (a + b)
        found += 1
    return found


@njit(cache=True, nogil=True)
def _solve(coeffs, lo, hi, out):
    """Solve_Polynomial(4, coeffs, ..., epsilon = 1e-11): the roots in [lo, hi], after
    its small leading coefficients are dropped and its root at 0 eliminated."""
    first = 0
    while first < 4 and abs(coeffs[first]) < SMALL_ENOUGH:
        first += 1
    n = 4 - first
    c = coeffs[first:]
    if n == 0:
        return 0
    if n == 2:  # solve_quadratic, with its double root
        b = -c[1] / c[0]
        cc = c[2] / c[0]
        disc = b * b - 4.0 * cc
        count = 0
        if -SMALL_ENOUGH < disc < SMALL_ENOUGH:
            candidates = (0.5 * b, np.nan)
        elif disc < 0.0:
            return 0
        else:
            root = np.sqrt(disc)
            candidates = (0.5 * (b + root), 0.5 * (b - root))
        for t in candidates:
            if lo <= t <= hi:
                out[count] = t
                count += 1
        return count
    if n >= 3 and c[n - 1] != 0.0 and abs(c[n] / c[n - 1]) < ROOT_ELIMINATION:
        n -= 1  # the root at t = 0 eliminated
        if n == 2:
            return _solve(np.array([0.0, 0.0, c[0], c[1], c[2]]), lo, hi, out)
    return _roots_between(c, n, lo, hi, out)


@njit(cache=True, nogil=True, error_model="numpy")
def intersect(origins, directions, t_min, threshold, kinds, centres, rad2, lengths, coefficients,
              inverses):
    """For blob-space rays (unnormalised directions): the nearest world depth ``>
    t_min`` (inf: none), as Blob::All_Intersections finds them."""
    n = origins.shape[0]
    elements = kinds.shape[0]
    result = np.full(n, np.inf)
    bounds = np.empty(2 * elements)
    owner = np.empty(2 * elements, dtype=np.int64)
    entering = np.empty(2 * elements, dtype=np.bool_)
    element_coeffs = np.empty((elements, 5))
    coeffs = np.empty(5)
    shifted = np.empty(5)
    roots = np.empty(8)
    for r in range(n):
        p = origins[r].copy()
        length = np.sqrt(np.sum(directions[r] ** 2))
        d = directions[r] / length
        floor = max(BLOB_DEPTH_TOLERANCE, t_min[r])
        count = 0
        for e in range(elements):  # determine_influences, each hit sorted in (insert_hit)
            hit, t0, t1 = _influence(kinds[e], centres[e], rad2[e], lengths[e], inverses[e],
                                     p, d, BLOB_DEPTH_TOLERANCE)
            if not hit:
                continue
            k = 0
            while k < count and t0 > bounds[k]:
                k += 1
            bounds[k + 1:count + 1] = bounds[k:count].copy()
            owner[k + 1:count + 1] = owner[k:count].copy()
            entering[k + 1:count + 1] = entering[k:count].copy()
            bounds[k], owner[k], entering[k] = t0, e, True
            count += 1
            k += 1
            while k < count and t1 > bounds[k]:
                k += 1
            bounds[k + 1:count + 1] = bounds[k:count].copy()
            owner[k + 1:count + 1] = owner[k:count].copy()
            entering[k + 1:count + 1] = entering[k:count].copy()
            bounds[k], owner[k], entering[k] = t1, e, False
            count += 1
        if count == 0:
            continue
        start = bounds[0] if bounds[0] >= SMALL_TOLERANCE else 0.0
        for i in range(count):
            bounds[i] -= start
        p = p + start * d
        widest = bounds[0]
        for i in range(count):
            widest = max(widest, bounds[i])
        if widest != 0.0:
            d = d * widest
            for i in range(count):
                bounds[i] /= widest
        else:
            widest = 1.0
        coeffs[:4] = 0.0
        coeffs[4] = -threshold
        active = 0
        for i in range(count):
            e = owner[i]
            if entering[i]:
                active += 1
                kind = kinds[e]
                if kind == SPHERE:
                    v = p - centres[e]
                    t0 = np.sum(v * v)
                    t1 = np.sum(v * d)
                    t2 = widest * widest
                else:
                    pp, dd = _to_element(inverses[e], p, d)
                    if kind == ELLIPSOID:
                        pp = pp - centres[e]
                    elif kind == APEX_HEMISPHERE:
                        pp[2] -= lengths[e]
                    if kind == CYLINDER:
                        t0 = pp[0] * pp[0] + pp[1] * pp[1]
                        t1 = pp[0] * dd[0] + pp[1] * dd[1]
                        t2 = dd[0] * dd[0] + dd[1] * dd[1]
                    else:
                        t0 = np.sum(pp * pp)
                        t1 = np.sum(pp * dd)
                        t2 = np.sum(dd * dd)
                c0, c1, c2 = coefficients[e, 0], coefficients[e, 1], coefficients[e, 2]
                element_coeffs[e, 0] = c0 * t2 * t2
                element_coeffs[e, 1] = 4.0 * c0 * t1 * t2
                element_coeffs[e, 2] = 2.0 * c0 * (2.0 * t1 * t1 + t0 * t2) + c1 * t2
                element_coeffs[e, 3] = 2.0 * t1 * (2.0 * c0 * t0 + c1)
                element_coeffs[e, 4] = t0 * (c0 * t0 + c1) + c2
                coeffs += element_coeffs[e]
            else:
                coeffs -= element_coeffs[e]
                active -= 1
                if active == 0:
                    continue
            if i + 1 < count and abs(bounds[i] - bounds[i + 1]) < EPSILON:
                continue
            low, width = bounds[i], bounds[i + 1] - bounds[i]
            # the interval moved to [0, 1]: no root where its Bernstein coefficients
            # all have one sign (the convex hull test)
            a0, a1, a2, a3, a4 = coeffs
            shifted[0] = a0 * width ** 4
            shifted[1] = (a1 + 4.0 * a0 * low) * width ** 3
            shifted[2] = (3.0 * low * (2.0 * a0 * low + a1) + a2) * width * width
            shifted[3] = (2.0 * low * (2.0 * low * (a0 * low + 0.75 * a1) + a2) + a3) * width
            shifted[4] = low * (low * (low * (a0 * low + a1) + a2) + a3) + a4
            k0 = shifted[4]
            k1 = shifted[4] + 0.25 * shifted[3]
            k2 = shifted[4] + 0.5 * (shifted[3] + shifted[2] / 3.0)
            k3 = shifted[4] + 0.5 * (1.5 * shifted[3] + shifted[2] + 0.5 * shifted[1])
            k4 = shifted[4] + shifted[3] + shifted[2] + shifted[1] + shifted[0]
            if ((k0 >= 0.0 and k1 >= 0.0 and k2 >= 0.0 and k3 >= 0.0 and k4 >= 0.0)
                    or (k0 <= 0.0 and k1 <= 0.0 and k2 <= 0.0 and k3 <= 0.0 and k4 <= 0.0)):
                continue
            found = _solve(coeffs, bounds[i], bounds[i + 1], roots)
            best = np.inf
            for j in range(found):
                depth = (roots[j] * widest + start) / length
                if floor < depth < MAX_DISTANCE and depth < best:
                    best = depth
            if best < np.inf:
                result[r] = best
                break
    return result
