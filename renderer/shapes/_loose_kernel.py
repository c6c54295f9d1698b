"""The compiled ray tests of the loose shapes (numba): boxes, spheres, cylinders and
triangles tested on every ray, one loop per shape over the rays of a batch.

A scene of few objects tests each of them on every ray (renderer.bvh, "loose"
shapes): in numpy each test is a few dozen passes over the batch, so that the
showroom spends most of its trace there.  These loops are the numpy methods'
twins, operation for operation (``renderer.shapes.box.slab_depths``,
``Box.intersect``, ``sphere_depths``, ``Cylinder.intersect``,
``Triangle.intersect``, ``Transformed._ray_to_object`` and ``Bounded``'s cull),
so that every depth and part is the same to the last bit: the same products and
sums in the same order (``renderer.vectors.dot``'s), nothing contracted into a
fused multiply-add (numba does not contract without fastmath) but where numpy's
own arithmetic is one: the 3x3 product of a shape's transform is OpenBLAS's,
whose kernels accumulate the three products in fused multiply-adds
(:func:`object_rays`; renderer.loose checks that numpy's BLAS rounds so before
it uses these loops for a transformed shape).  Imported only by
:mod:`renderer.loose`, once a scene has tested enough rays to pay for numba.
"""
from __future__ import annotations

import numpy as np

from renderer.compiled import announce_first_compilation  # before numba: its cache folder
from numba import literally, njit, types  # noqa: E402
from numba.extending import intrinsic  # noqa: E402

from renderer.shapes.base import (  # noqa: E402
    CLOSE_TOLERANCE, CONE_TOLERANCE, DEPTH_TOLERANCE, EPSILON, KERNEL_BOX, KERNEL_CYLINDER,
    KERNEL_SPHERE, KERNEL_TRIANGLE, MAX_DISTANCE, Bounded)

announce_first_compilation("_loose_kernel.nearest", "the ray tests of boxes, spheres, "
                           "cylinders and triangles")

#: Bounded's share of candidate rays above which every ray is tested
DENSE = Bounded.DENSE
#: how a shape's rays reach its space: as they are (world space), plus an offset (a
#: translation only), or through a linear map and an offset
WORLD_RAYS, OFFSET_RAYS, LINEAR_RAYS = 0, 1, 2


@intrinsic
def _fused(typingctx, a, b, c):
    """``a * b + c`` rounded once (LLVM's fma)."""
    signature = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, sig, args):
        return builder.fma(*args)
    return signature, codegen


@njit(cache=True, nogil=True, inline="always")
def _times(m, x, y, z, column):
    """Column ``column`` of ``renderer.vectors.times`` of the row ``(x, y, z)`` and
    the matrix ``m``, as OpenBLAS's dgemm makes it: the products accumulated in
    fused multiply-adds from the first, then added to the zeros of its output."""
    return 0.0 + _fused(z, m[2, column], _fused(y, m[1, column], x * m[0, column]))


@njit(cache=True, nogil=True, inline="always")
def _ray(mode, m, offset, origin, direction, i):
    """Ray ``i`` (``origin[:, i]``, ``direction[:, i]``) in a shape's space: world rays as they are (``WORLD_RAYS``), plus
    ``offset`` (``OFFSET_RAYS``), or ``times(origin, m) + offset`` and
    ``times(direction, m)`` (``LINEAR_RAYS``), as ``Transformed._ray_to_object``."""
    ox, oy, oz = origin[0, i], origin[1, i], origin[2, i]
    dx, dy, dz = direction[0, i], direction[1, i], direction[2, i]
    if mode == OFFSET_RAYS:
        return ox + offset[0], oy + offset[1], oz + offset[2], dx, dy, dz
    if mode == LINEAR_RAYS:
        return (_times(m, ox, oy, oz, 0) + offset[0], _times(m, ox, oy, oz, 1) + offset[1],
                _times(m, ox, oy, oz, 2) + offset[2], _times(m, dx, dy, dz, 0),
                _times(m, dx, dy, dz, 1), _times(m, dx, dy, dz, 2))
    return ox, oy, oz, dx, dy, dz


@njit(cache=True, nogil=True)
def object_rays(m, offset, origin, direction):
    """``(p, d)``, both ``(3, n)``: the rays ``origin``, ``direction`` (``(3, n)``) in
    the space of a shape under the linear map ``m`` and ``offset`` (:func:`_ray`'s),
    to be checked against numpy's."""
    p, d = np.empty(origin.shape), np.empty(origin.shape)
    for i in range(origin.shape[1]):
        p[0, i], p[1, i], p[2, i], d[0, i], d[1, i], d[2, i] = _ray(
            LINEAR_RAYS, m, offset, origin, direction, i)
    return p, d


@njit(cache=True, nogil=True)
def _sphere(v, px, py, pz, dx, dy, dz, t_min):
    """Sphere.intersect (sphere_depths) of one ray: (t, 0); the centre ``v[0:3]``,
    squared radius ``v[3]``; ``v[4]`` 1 for an ellipsoid, whose rays come in object
    space, their direction not yet unit (in world space ``length`` is 1, by which
    the division is exact)."""
    length = 1.0
    if v[4] != 0.0:
        length = np.sqrt(dx * dx + dy * dy + dz * dz)
        dx, dy, dz = dx / length, dy / length, dz / length
    tx, ty, tz = v[0] - px, v[1] - py, v[2] - pz
    oc2 = tx * tx + ty * ty + tz * tz
    closest = tx * dx + ty * dy + tz * dz
    radius2 = v[3]
    half_chord2 = radius2 - oc2 + closest * closest
    if (oc2 >= radius2 and closest < EPSILON) or not half_chord2 > EPSILON:
        return np.inf, 0
    half_chord = np.sqrt(half_chord2)
    near = closest - half_chord
    world = near / length
    if near > DEPTH_TOLERANCE and near < MAX_DISTANCE and world > t_min:
        return world, 0
    far = closest + half_chord
    world = far / length
    if far > DEPTH_TOLERANCE and far < MAX_DISTANCE and world > t_min:
        return world, 0
    return np.inf, 0


@njit(cache=True, nogil=True)
def _box(v, px, py, pz, dx, dy, dz, t_min):
    """slab_depths and Box.intersect of one object-space ray: (t, face); the box
    ``v[0:3]`` to ``v[3:6]``."""
    t_near, t_far = 0.0, np.inf
    side_near, side_far = 0, 0
    slope_near = slope_far = abs(dx)
    miss = False
    for axis in range(3):
        if axis == 0:
            da, pa = dx, px
        elif axis == 1:
            da, pa = dy, py
        else:
            da, pa = dz, pz
        lower, upper = v[axis], v[3 + axis]
        slope = abs(da)
        if not slope > EPSILON:
            if pa < lower or pa > upper:
                miss = True
            continue
        negative = da < 0
        t_lower = (lower - pa) / da
        t_upper = (upper - pa) / da
        if negative:
            near, far = t_upper, t_lower
        else:
            near, far = t_lower, t_upper
        near_face = 2 * axis + (1 if negative else 0)
        far_face = 2 * axis + (0 if negative else 1)
        tol = 0.0 if axis == 0 else CLOSE_TOLERANCE
        # exit face
        if far < t_near:
            miss = True
        clear = far <= t_far - tol
        take = clear or (axis > 0 and far <= t_far + tol and slope > slope_far)
        if clear:
            t_far = far
        if take:
            side_far = far_face
            slope_far = slope
        # entry face
        clear = near >= t_near + tol
        if clear and near > t_far:
            miss = True
        take = clear or (axis > 0 and near >= t_near - tol and slope > slope_near)
        if clear:
            t_near = near
        if take:
            side_near = near_face
            slope_near = slope
    if miss or t_far < DEPTH_TOLERANCE:
        return np.inf, side_far
    if t_near > DEPTH_TOLERANCE and t_near > t_min:
        return t_near, side_near
    if t_far > t_min:
        return t_far, side_far
    return np.inf, side_far


@njit(cache=True, nogil=True)
def _cylinder(v, px, py, pz, ex, ey, ez, t_min):
    """Cylinder.intersect of one ray in canonical cylinder space (direction ``e`` not
    yet unit): (t, part: 0 side, 1 cap, 2 base); ``v[0]`` 1 for a closed one."""
    length = np.sqrt(ex * ex + ey * ey + ez * ez)
    dx, dy, dz = ex / length, ey / length, ez / length
    best, part = np.inf, 0
    a = dx * dx + dy * dy
    b = px * dx + py * dy
    c = px * px + py * py - 1.0
    disc = b * b - a * c
    if a > EPSILON and disc >= 0.0:
        root = np.sqrt(disc)
        for t in ((-b + root) / a, (-b - root) / a):
            z = pz + t * dz
            if t > CONE_TOLERANCE and t < MAX_DISTANCE and z >= 0.0 and z <= 1.0:
                world = t / length
                if world > t_min and world < best:
                    best = world
    if v[0] != 0.0 and abs(dz) > EPSILON:
        for plane_z, plane_part in ((1.0, 1), (0.0, 2)):
            t = (plane_z - pz) / dz
            x = px + t * dx
            y = py + t * dy
            if x * x + y * y <= 1.0 and t > CONE_TOLERANCE and t < MAX_DISTANCE:
                world = t / length
                if world > t_min and world < best:
                    best, part = world, plane_part
    return best, part


@njit(cache=True, nogil=True)
def _triangle(v, ox, oy, oz, dx, dy, dz, t_min):
    """Triangle.intersect of one world ray, (t, 0): the plane (normal ``v[0:3]``, distance
    ``v[3]``), then the edge tests on the axes ``v[4]``, ``v[5]``, each edge four
    numbers from ``v[6]``: ``a_u, a_v, a_v - b_v, a_u - b_u``."""
    n_dot_d = dx * v[0] + dy * v[1] + dz * v[2]
    if abs(n_dot_d) < EPSILON:
        return np.inf, 0
    depth = -(v[3] + (ox * v[0] + oy * v[1] + oz * v[2])) / n_dot_d
    if not (depth >= DEPTH_TOLERANCE and depth <= MAX_DISTANCE and depth > t_min):
        return np.inf, 0
    u, w = int(v[4]), int(v[5])
    ou = ox if u == 0 else (oy if u == 1 else oz)
    du = dx if u == 0 else (dy if u == 1 else dz)
    ow = ox if w == 0 else (oy if w == 1 else oz)
    dw = dx if w == 0 else (dy if w == 1 else dz)
    s = ou + depth * du
    t = ow + depth * dw
    for edge in range(3):
        e = 6 + 4 * edge
        if (v[e] - s) * v[e + 2] < (v[e + 1] - t) * v[e + 3]:
            return np.inf, 0
    return depth, 0


@njit(cache=True, nogil=True)
def _test(kind, v, px, py, pz, dx, dy, dz, t_min):
    """(t, part) of one ray with a shape of ``kind`` (a literal: the loops that call
    this are compiled once per kind, each with its one test)."""
    if kind == KERNEL_BOX:
        return _box(v, px, py, pz, dx, dy, dz, t_min)
    if kind == KERNEL_CYLINDER:
        return _cylinder(v, px, py, pz, dx, dy, dz, t_min)
    if kind == KERNEL_TRIANGLE:
        return _triangle(v, px, py, pz, dx, dy, dz, t_min)
    return _sphere(v, px, py, pz, dx, dy, dz, t_min)


@njit(cache=True, nogil=True, inline="always")
def _candidate(centre, radius2, through, ox, oy, oz, dx, dy, dz):
    """Bounded.candidates of one ray: its line passes within the bounding sphere
    (``centre``, ``radius2``) and does not start beyond it (the second only tested
    where the rays' lines pass one point: then ``through`` is the centre less that
    point and its squared length, numpy's; else ``through[3]`` is negative)."""
    if through[3] >= 0.0:
        along = dx * through[0] + dy * through[1] + dz * through[2]
        return through[3] - along * along <= radius2
    tx, ty, tz = centre[0] - ox, centre[1] - oy, centre[2] - oz
    along = tx * dx + ty * dy + tz * dz
    miss2 = tx * tx + ty * ty + tz * tz - along * along
    # both tests, not a branch: the loop over rays then runs several rays at a time
    return (miss2 <= radius2) & (along * abs(along) > -radius2)


@njit(cache=True, nogil=True, inline="always")
def _tested(shape, rows, count, origin, direction, near):
    """Whether a shape is tested on every ray of ``rows[:count]`` (None: the first
    ``count`` rays), Bounded's dense case; else ``near[j]`` says whether it is
    tested on ray ``rows[j]``.  ``shape``: (bounded, centre, radius2, through)."""
    bounded, centre, radius2, through = shape
    if not bounded:
        return True
    candidates = 0
    for j in range(count):
        i = j if rows is None else rows[j]
        near[j] = _candidate(centre, radius2, through, origin[0, i], origin[1, i],
                             origin[2, i], direction[0, i], direction[1, i], direction[2, i])
        candidates += near[j]
    return candidates > DENSE * count


@njit(cache=True, nogil=True)
def _fold_nearest(kind, shape, rays):
    """Fold the hits of one shape of ``kind`` with the rays into ``best``, ``obj`` and
    ``part``: on every ray where Bounded would test every ray, else on the
    candidates.  ``shape``: (its numbers, object index, rays' mode, map, offset,
    and :func:`_tested`'s); ``rays``: (origin, direction, t_min, best, obj, part,
    and a scratch array)."""
    literally(kind)
    v, k, mode, m, offset, cull = shape
    origin, direction, t_min, best, obj, part, near = rays
    dense = _tested(cull, None, best.shape[0], origin, direction, near)
    for i in range(best.shape[0]):
        if dense or near[i]:
            px, py, pz, dx, dy, dz = _ray(mode, m, offset, origin, direction, i)
            t, p = _test(kind, v, px, py, pz, dx, dy, dz, t_min)
            if t < best[i] or (t == best[i] and k < obj[i]):
                best[i], obj[i], part[i] = t, k, p


@njit(cache=True, nogil=True)
def _block(kind, shape, rays):
    """The shadow test of one shape of ``kind`` (``shape`` as :func:`_fold_nearest`'s)
    on the rays ``open_rays[:count]``: those it hits nearer than ``reach`` are set in
    ``hit``, the others kept in order at the front of ``open_rays``; returns how
    many those are.  ``rays``: (origin, direction, t_min, reach, open_rays, count,
    hit, and a scratch array)."""
    literally(kind)
    v, _, mode, m, offset, cull = shape
    origin, direction, t_min, reach, open_rays, count, hit, near = rays
    dense = _tested(cull, open_rays, count, origin, direction, near)
    still = 0
    for j in range(count):
        i = open_rays[j]
        if dense or near[j]:
            px, py, pz, dx, dy, dz = _ray(mode, m, offset, origin, direction, i)
            t, _ = _test(kind, v, px, py, pz, dx, dy, dz, t_min)
            if t < reach[i]:
                hit[i] = True
                continue
        open_rays[still] = i
        still += 1
    return still


@njit(cache=True, nogil=True)
def _shape(s, values, index, mode, linear, offset, bounded, centre, radius2, through):
    """Shape ``s`` of the tables, as the loops take it."""
    return (values[s], index[s], mode[s], linear[s], offset[s],
            (bounded[s], centre[s], radius2[s], through[s]))


@njit(cache=True, nogil=True, error_model="numpy")
def nearest(kind, index, values, mode, linear, offset, bounded, centre, radius2, through,
            origin, direction, t_min, best, obj, part):
    """The nearest hit beyond ``t_min`` of every ray with the shapes, folded into
    ``best``, ``obj`` and ``part`` (a smaller ``t``, or the same with a lower
    object ``index``, wins), as ``ShapeSet.nearest`` folds numpy's.  The rays:
    ``origin``, ``direction``, both ``(3, n)``.  Per shape:
    its test's ``kind`` and ``values``, how its rays reach its space (``mode``,
    ``linear``, ``offset``), its bounding sphere (``bounded``, ``centre``,
    ``radius2``) and, for rays through one point, ``through``."""
    near = np.empty(origin.shape[1], dtype=np.bool_)
    for s in range(kind.shape[0]):
        shape = _shape(s, values, index, mode, linear, offset, bounded, centre, radius2,
                       through)
        args = (origin, direction, t_min, best, obj, part, near)
        if kind[s] == KERNEL_BOX:
            _fold_nearest(KERNEL_BOX, shape, args)
        elif kind[s] == KERNEL_CYLINDER:
            _fold_nearest(KERNEL_CYLINDER, shape, args)
        elif kind[s] == KERNEL_TRIANGLE:
            _fold_nearest(KERNEL_TRIANGLE, shape, args)
        else:
            _fold_nearest(KERNEL_SPHERE, shape, args)


@njit(cache=True, nogil=True, error_model="numpy")
def blocked(kind, index, values, mode, linear, offset, bounded, centre, radius2, through,
            origin, direction, t_min, reach, open_rays, count, hit):
    """Shadow tests: the shapes (the tables of :func:`nearest`) in order, each on
    the rays ``open_rays[:count]`` no shape before it blocked; a ray a shape hits
    nearer than its ``reach`` is set in ``hit`` and leaves the open rays, which are
    kept in order at the front of ``open_rays``.  Returns how many are open."""
    near = np.empty(count, dtype=np.bool_)
    for s in range(kind.shape[0]):
        if count == 0:
            break
        shape = _shape(s, values, index, mode, linear, offset, bounded, centre, radius2,
                       through)
        args = (origin, direction, t_min, reach, open_rays, count, hit, near)
        if kind[s] == KERNEL_BOX:
            count = _block(KERNEL_BOX, shape, args)
        elif kind[s] == KERNEL_CYLINDER:
            count = _block(KERNEL_CYLINDER, shape, args)
        elif kind[s] == KERNEL_TRIANGLE:
            count = _block(KERNEL_TRIANGLE, shape, args)
        else:
            count = _block(KERNEL_SPHERE, shape, args)
    return count
