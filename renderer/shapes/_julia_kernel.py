"""The compiled ray march of :class:`renderer.shapes.julia_fractal.JuliaFractal` (numba).

fractal.cpp marches each ray through the fractal's bounding sphere by steps of a
distance estimate (never shorter than the precision), each step an iteration of the
point, until the point's side (inside the set or not) changes, then halves the
last step to ``Fractal_Tolerance``; a loop per ray of data-dependent length, which
numpy cannot vectorise and numba compiles.  The arithmetic is that of quatern.cpp
and hcmplx.cpp term by term (the same sums in the same order), so that the march
takes POV-Ray's steps.  Imported only when a scene has a julia_fractal
(renderer.bvh_kernel sets numba's cache folder).
"""
from __future__ import annotations

import math

import numpy as np

from renderer.compiled import announce_first_compilation  # before numba: its cache folder
from numba import njit, prange  # noqa: E402

announce_first_compilation("_julia_kernel.march", "the julia_fractal's ray march")

#: The iteration rules (fractal.cpp's SetUp_Fractal): quaternion z^2 + c and z^3 + c;
#: hypercomplex z^2 + c, its ``cube`` (which hcmplx.cpp iterates as z^2 + c in its own
#: terms) and 1/z + c.
QUATERNION_SQR, QUATERNION_CUBE, HYPERCOMPLEX_SQR, HYPERCOMPLEX_CUBE, HYPERCOMPLEX_RECIPROCAL \
    = range(5)
#: fractal.cpp's Fractal_Tolerance (the march) and hcmplx.cpp's (its step's slope).
FRACTAL_TOLERANCE = 1e-7
HYPERCOMPLEX_TOLERANCE = 1e-8
#: sphere.cpp's EPSILON in Sphere::Intersect.
EPSILON = 1e-10


@njit(cache=True, nogil=True)
def _start(x, y, z, stack, slice_, slice_distance):
    """The first row of the iteration stack: the point and its w on the slice."""
    stack[0, 0] = x
    stack[1, 0] = y
    stack[2, 0] = z
    w = (slice_distance - slice_[0] * x - slice_[1] * y - slice_[2] * z) / slice_[3]
    stack[3, 0] = w
    return w


@njit(cache=True, nogil=True)
def _reciprocal(x, y, z, w):
    """hcmplx.cpp's HReciprocal (zero where its determinant is, which POV-Ray leaves
    unset)."""
    det = ((x - w) * (x - w) + (y + z) * (y + z)) * ((x + w) * (x + w) + (y - z) * (y - z))
    if det == 0.0:
        return 0.0, 0.0, 0.0, 0.0
    mod = x * x + y * y + z * z + w * w
    xt_minus_yz = x * w - y * z
    return ((x * mod - 2 * w * xt_minus_yz) / det, (-y * mod - 2 * z * xt_minus_yz) / det,
            (-z * mod - 2 * y * xt_minus_yz) / det, (w * mod - 2 * x * xt_minus_yz) / det)


@njit(cache=True, nogil=True)
def iterate(rule, x, y, z, stack, c, slice_, slice_distance, iterations, exit_value):
    """The iterations of the point, kept in ``stack`` (4, iterations + 1): how many
    were made before it escaped (``iterations + 1``: it did not: it is inside), and
    its squared norm where it escaped."""
    w = _start(x, y, z, stack, slice_, slice_distance)
    for i in range(1, iterations + 1):
        if rule == QUATERNION_SQR or rule == QUATERNION_CUBE:
            d = y * y + z * z + w * w
            x2 = x * x
            norm = d + x2
        elif rule == HYPERCOMPLEX_SQR:
            yz = y * y + z * z
            xw = x * x + w * w
            norm = xw + yz
        else:
            norm = x * x + y * y + z * z + w * w
        if norm > exit_value:
            return i, norm
        if rule == QUATERNION_SQR:
            x *= 2.0
            y = x * y + c[1]
            z = x * z + c[2]
            w = x * w + c[3]
            x = x2 - d + c[0]
        elif rule == QUATERNION_CUBE:
            tmp = 3.0 * x2 - d
            x = x * (x2 - 3.0 * d) + c[0]
            y = y * tmp + c[1]
            z = z * tmp + c[2]
            w = w * tmp + c[3]
        elif rule == HYPERCOMPLEX_SQR:
            nx = xw - yz + c[0]
            ny = 2.0 * (x * y - z * w) + c[1]
            nz = 2.0 * (x * z - w * y) + c[2]
            w = 2.0 * (x * w + y * z) + c[3]
            x, y, z = nx, ny, nz
        elif rule == HYPERCOMPLEX_CUBE:  # HSqr
            nx = x * x - y * y - z * z + w * w + c[0]
            ny = 2.0 * (x * y - z * w) + c[1]
            nz = 2.0 * (z * x - w * y) + c[2]
            w = 2.0 * (w * x + z * y) + c[3]
            x, y, z = nx, ny, nz
        else:
            rx, ry, rz, rw = _reciprocal(x, y, z, w)
            x, y, z, w = rx + c[0], ry + c[1], rz + c[2], rw + c[3]
        stack[0, i] = x
        stack[1, i] = y
        stack[2, i] = z
        stack[3, i] = w
    return iterations + 1, 0.0


@njit(cache=True, nogil=True)
def _hmult(x1, y1, z1, w1, x2, y2, z2, w2):
    """hcmplx.cpp's HMult."""
    return (x1 * x2 - y1 * y2 - z1 * z2 + w1 * w2, y1 * x2 + x1 * y2 - w1 * z2 - z1 * w2,
            z1 * x2 - w1 * y2 + x1 * z2 - y1 * w2, w1 * x2 + z1 * y2 + y1 * z2 + x1 * w2)


@njit(cache=True, nogil=True)
def normal(rule, n_max, stack):
    """CalcNormal of the rule from the first ``n_max`` iterations in ``stack``: the
    gradient of the iterate's norm, up to its length."""
    if rule == QUATERNION_SQR or rule == QUATERNION_CUBE:
        m = np.eye(3, 4)
        for i in range(1, n_max + 1):
            x, y, z, w = stack[0, i - 1], stack[1, i - 1], stack[2, i - 1], stack[3, i - 1]
            if rule == QUATERNION_SQR:
                for r in range(3):
                    n1, n2, n3, n4 = m[r, 0], m[r, 1], m[r, 2], m[r, 3]
                    tmp = n1 * x - n2 * y - n3 * z - n4 * w
                    m[r, 1] = n1 * y + x * n2
                    m[r, 2] = n1 * z + x * n3
                    m[r, 3] = n1 * w + x * n4
                    m[r, 0] = tmp
            else:
                tmp = y * y + z * z + w * w
                x2 = x * x
                x3 = x2 - tmp
                x4 = 3.0 * x2 - tmp
                for r in range(3):
                    n1, n2, n3, n4 = m[r, 0], m[r, 1], m[r, 2], m[r, 3]
                    dtmp = 2.0 * (n2 * y + n3 * z + n4 * w)
                    dtmp2 = 6.0 * x * n1 - dtmp
                    m[r, 0] = (n1 * x3 - x * dtmp) * 3.0
                    m[r, 1] = n2 * x4 + y * dtmp2
                    m[r, 2] = n3 * x4 + z * dtmp2
                    m[r, 3] = n4 * x4 + w * dtmp2
        x, y, z, w = stack[0, n_max], stack[1, n_max], stack[2, n_max], stack[3, n_max]
        return (m[0, 0] * x + m[0, 1] * y + m[0, 2] * z + m[0, 3] * w,
                m[1, 0] * x + m[1, 1] * y + m[1, 2] * z + m[1, 3] * w,
                m[2, 0] * x + m[2, 1] * y + m[2, 2] * z + m[2, 3] * w)
    x, y, z, w = stack[0, 0], stack[1, 0], stack[2, 0], stack[3, 0]
    power = 2.0
    for i in range(1, n_max):
        sx, sy, sz, sw = stack[0, i], stack[1, i], stack[2, i], stack[3, i]
        if rule == HYPERCOMPLEX_RECIPROCAL:
            rx, ry, rz, rw = _reciprocal(sx, sy, sz, sw)
            qx = rx * rx - ry * ry - rz * rz + rw * rw
            qy = 2.0 * (rx * ry - rz * rw)
            qz = 2.0 * (rz * rx - rw * ry)
            qw = 2.0 * (rw * rx + rz * ry)
            x, y, z, w = _hmult(x, y, z, w, -qx, -qy, -qz, -qw)
        else:
            x, y, z, w = _hmult(sx, sy, sz, sw, x, y, z, w)
        power *= 2.0
    scale = power if rule == HYPERCOMPLEX_SQR else 1.0
    n1, n2 = stack[0, n_max] * scale, stack[1, n_max] * scale
    n3, n4 = stack[2, n_max] * scale, stack[3, n_max] * scale
    return (x * n1 + y * n2 + z * n3 + w * n4, -y * n1 + x * n2 - w * n3 + z * n4,
            -z * n1 - w * n2 + x * n3 + y * n4)


@njit(cache=True, nogil=True)
def _iterate_distance(rule, x, y, z, dx, dy, dz, stack, c, slice_, slice_distance,
                      iterations, exit_value, precision):
    """The D_Iteration of the rule: whether the point is inside, and the step to take
    from it (the precision inside; outside, quatern.cpp's distance estimate or
    hcmplx.cpp's step along the norm's slope)."""
    count, norm = iterate(rule, x, y, z, stack, c, slice_, slice_distance, iterations,
                          exit_value)
    if count > iterations:
        return True, precision
    if rule == QUATERNION_SQR or rule == QUATERNION_CUBE:
        px, py, pz, pw = stack[0, 0], stack[1, 0], stack[2, 0], stack[3, 0]
        power = 1.0 / 2.0 if rule == QUATERNION_SQR else 1.0 / 3.0
        for j in range(1, count):
            sx, sy, sz, sw = stack[0, j], stack[1, j], stack[2, j], stack[3, j]
            if rule == QUATERNION_SQR:
                xx = px * sx - py * sy - pz * sz - pw * sw
                yy = px * sy + py * sx + pw * sz - pz * sw
                zz = px * sz + pz * sx + py * sw - pw * sy
                pw = px * sw + pw * sx + pz * sy - py * sz
                power /= 2.0
            else:
                xx = px * sx - py * sy - pz * sz - pw * sw
                yy = px * sy + py * sx - pz * sw + pw * sz
                zz = px * sz + py * sw + pz * sx - pw * sy
                pw = px * sw - py * sz + pz * sy + pw * sx
                power /= 3.0
            px, py, pz = xx, yy, zz
        return False, power * math.sqrt(norm / (px * px + py * py + pz * pz + pw * pw)) \
            * math.log(norm)
    hx, hy, hz = normal(rule, count - 1, stack)
    step = hx * dx + hy * dy + hz * dz
    if step < -HYPERCOMPLEX_TOLERANCE:
        step = -2.0 * step
        if norm > precision * step and norm < 30 * precision * step:
            return False, norm / step
    return False, precision


@njit(cache=True, nogil=True)
def _march(rule, ox, oy, oz, dx, dy, dz, stack, c, slice_, slice_distance, iterations,
           exit_value, precision, radius2, every_hit, depths):
    """Fractal::All_Intersections of one object-space ray (unit direction): the depths
    of its hits along it in ``depths`` (all of them with ``every_hit``, as for a CSG
    child or a clipped fractal, else the first), how many."""
    # Sphere::Intersect around the origin
    oc2 = ox * ox + oy * oy + oz * oz
    closest = -ox * dx - oy * dy - oz * dz
    if oc2 >= radius2 and closest < EPSILON:
        return 0
    half2 = radius2 - oc2 + closest * closest
    if not half2 > EPSILON:
        return 0
    half = math.sqrt(half2)
    depth, depth_max = closest - half, closest + half
    if depth_max < FRACTAL_TOLERANCE:
        return 0
    if depth < FRACTAL_TOLERANCE:
        depth = FRACTAL_TOLERANCE
    found = 0
    # POV-Ray's depth after a hit stays the hit's while the march goes on from the
    # point past it: ``lag`` is how far the points are ahead of that depth
    lag = 0.0
    nx, ny, nz = ox + dx * depth, oy + dy * depth, oz + dz * depth
    in_set, dist = _iterate_distance(rule, nx, ny, nz, dx, dy, dz, stack, c, slice_,
                                     slice_distance, iterations, exit_value, precision)
    if in_set:  # a ray that starts inside (a shadow ray from the surface)
        nx += (2.0 * FRACTAL_TOLERANCE) * dx
        ny += (2.0 * FRACTAL_TOLERANCE) * dy
        nz += (2.0 * FRACTAL_TOLERANCE) * dz
        depth += 2.0 * FRACTAL_TOLERANCE
        if depth > depth_max:
            return 0
        in_set, dist = _iterate_distance(rule, nx, ny, nz, dx, dy, dz, stack, c, slice_,
                                         slice_distance, iterations, exit_value, precision)
    next_in_set, dist_next = in_set, dist
    while depth < depth_max:
        while True:  # steps to where the side changes
            if dist < precision:
                dist = precision
            depth += dist
            if depth > depth_max:
                return found
            ix, iy, iz = nx, ny, nz
            nx += dist * dx
            ny += dist * dy
            nz += dist * dz
            next_in_set, dist_next = _iterate_distance(
                rule, nx, ny, nz, dx, dy, dz, stack, c, slice_, slice_distance, iterations,
                exit_value, precision)
            if next_in_set != in_set:
                depth -= dist
                break
            dist = dist_next
        ahead = depth + dist  # the depth of the point past the change
        while dist > FRACTAL_TOLERANCE:  # halving the step
            dist *= 0.5
            mx, my, mz = ix + dist * dx, iy + dist * dy, iz + dist * dz
            count, _ = iterate(rule, mx, my, mz, stack, c, slice_, slice_distance,
                               iterations, exit_value)
            if (count > iterations) == in_set:
                ix, iy, iz = mx, my, mz
                depth += dist
                if depth > depth_max:
                    return found
        if not in_set:
            depth += dist
        depths[found] = depth + lag
        found += 1
        if not every_hit or found == len(depths):
            return found
        lag += ahead - depth
        dist, in_set = dist_next, next_in_set
    return found


@njit(cache=True, nogil=True, parallel=True)
def march(rule, origin, direction, c, slice_, slice_distance, iterations, exit_value,
          precision, radius2, every_hit, most_hits):
    """The march of every object-space ray (``origin``, ``direction``: ``(n, 3)``, the
    direction not unit): ``(n, most_hits)`` depths along the ray's own direction
    (``inf`` past its hits)."""
    n = len(origin)
    depths = np.full((n, most_hits), np.inf)
    for k in prange(n):
        dx, dy, dz = direction[k, 0], direction[k, 1], direction[k, 2]
        length2 = dx * dx + dy * dy + dz * dz
        if length2 == 0.0:
            continue
        inverse = 1.0
        if length2 != 1.0:
            inverse = 1.0 / math.sqrt(length2)
            dx, dy, dz = dx * inverse, dy * inverse, dz * inverse
        stack = np.empty((4, iterations + 1))
        found = _march(rule, origin[k, 0], origin[k, 1], origin[k, 2], dx, dy, dz, stack, c,
                       slice_, slice_distance, iterations, exit_value, precision, radius2,
                       every_hit, depths[k])
        for h in range(found):
            depths[k, h] *= inverse
    return depths


@njit(cache=True, nogil=True, parallel=True)
def contains(rule, points, c, slice_, slice_distance, iterations, exit_value):
    """``(n,)`` bool: whether the iteration of each object-space point stays bounded."""
    n = len(points)
    result = np.zeros(n, dtype=np.bool_)
    for k in prange(n):
        stack = np.empty((4, iterations + 1))
        count, _ = iterate(rule, points[k, 0], points[k, 1], points[k, 2], stack, c, slice_,
                           slice_distance, iterations, exit_value)
        result[k] = count > iterations
    return result


@njit(cache=True, nogil=True, parallel=True)
def normals(rule, points, c, slice_, slice_distance, iterations, exit_value):
    """``(n, 3)`` object-space normals (not unit) at points on the surface: CalcNormal
    of the iterations that stay bounded (all of them at a point inside, as the
    march's hit points are)."""
    n = len(points)
    result = np.empty((n, 3))
    for k in prange(n):
        stack = np.empty((4, iterations + 1))
        count, _ = iterate(rule, points[k, 0], points[k, 1], points[k, 2], stack, c, slice_,
                           slice_distance, iterations, exit_value)
        result[k, 0], result[k, 1], result[k, 2] = normal(rule, min(count - 1, iterations),
                                                          stack)
    return result
