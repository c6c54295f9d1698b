"""Vectorised ray intersection and surface normals, one class per shape kind.

Every shape has the same small interface (pbrt style):

- ``intersect(origin, direction, t_min, through=None) -> (t, part)``: for
  ``n`` rays (``(n,3)`` world origins, unit world directions) the nearest hit
  distance ``t > t_min`` along the world ray (``inf`` for a miss) and, for
  shapes with several parts (box faces, cylinder side/caps), which part was
  hit (``None`` for one-part shapes).  ``through``, if given, is a point on
  every ray's line (the camera for camera rays, the light for shadow rays):
  a bounded shape then culls the rays with one matrix-vector product, and
  the others ignore it;
- ``normal(point, part) -> (n,3)``: the unit world normal at world hit points,
  not yet flipped towards the viewer (the tracer flips it so that N.D <= 0).

Shapes are intersected in object space through the inverse of their
object-to-world transform; a world normal is the object normal times the
inverse transpose.  Tolerances follow POV-Ray 3.7 (``source/backend/shape/
spheres.cpp``, ``planes.cpp``, ``boxes.cpp``, ``cones.cpp``, ``triangle.cpp``):
``EPSILON = 1e-10`` for degenerate directions, each shape's own minimum depth
(``DEPTH_TOLERANCE = 1e-6``, ``Cone_Tolerance = 1e-9``), ``MAX_DISTANCE = 1e7``.
The caller's ``t_min`` carries POV-Ray's ``MIN_ISECT_DEPTH = 1e-4`` for camera
and reflected rays and ``SHADOW_TOLERANCE = 1e-3`` for shadow rays.  Planes,
triangles and spheres under a similarity (translate, rotate, uniform scale)
are moved into world space once, as POV-Ray does when it applies such a
transform to the primitive itself.
"""
from __future__ import annotations

import numpy as np

from ddrlang.scene import Box, Cylinder, Object, Plane, Sphere, Triangle
from renderer.vectors import dot, norm, normalize, take_rows, times

EPSILON = 1e-10
DEPTH_TOLERANCE = 1e-6
CLOSE_TOLERANCE = 1e-6
CONE_TOLERANCE = 1e-9
MAX_DISTANCE = 1e7


class Transformed:
    """Mixin for shapes intersected in an object space: ray in, normal out."""

    def _set_transform(self, to_world: np.ndarray) -> None:
        inverse = np.linalg.inv(to_world)
        self._inv_linear = np.ascontiguousarray(inverse[:3, :3])
        # matmul with a transposed (non-contiguous) 3x3 is much slower (docs/design.md)
        self._inv_linear_t = np.ascontiguousarray(inverse[:3, :3].T)
        self._inv_offset = inverse[:3, 3].copy()
        self._translation_only = bool(np.array_equal(self._inv_linear, np.eye(3)))

    def _ray_to_object(self, origin, direction):
        """Object-space origin and (unnormalised) direction: t is unchanged."""
        if self._translation_only:
            return origin + self._inv_offset, direction
        return (times(origin, self._inv_linear_t) + self._inv_offset,
                times(direction, self._inv_linear_t))

    def _point_to_object(self, point):
        return times(point, self._inv_linear_t) + self._inv_offset

    def _normal_to_world(self, normal_object):
        """Inverse transpose: ``n_world = Minv^T n_object``, normalised."""
        return normalize(times(normal_object, self._inv_linear))


def _first_valid(candidates: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nearest of ``(n,k)`` candidate depths (``inf`` = invalid) and its column."""
    column = np.argmin(candidates, axis=1)
    return candidates[np.arange(len(candidates)), column], column


class SphereShape(Transformed):
    """``sphere { c, r }``; a world sphere unless the transform is not a similarity."""

    def __init__(self, sphere: Sphere, to_world: np.ndarray):
        linear = to_world[:3, :3]
        gram = linear @ linear.T
        scale2 = gram[0, 0]
        self.ellipsoid = not np.allclose(gram, scale2 * np.eye(3), rtol=1e-12, atol=1e-14)
        if self.ellipsoid:
            self._set_transform(to_world)
            self.center = np.asarray(sphere.center, dtype=np.float64)
            self.radius = float(sphere.radius)
        else:
            self.center = linear @ sphere.center + to_world[:3, 3]
            self.radius = float(sphere.radius) * float(np.sqrt(scale2))

    def intersect(self, origin, direction, t_min, through=None):
        if self.ellipsoid:
            origin, direction = self._ray_to_object(origin, direction)
            length = norm(direction)
            direction = direction / length[:, None]
        else:
            length = None
        radius2 = self.radius ** 2
        to_center = self.center[None, :] - origin
        oc2 = dot(to_center, to_center)
        closest = dot(to_center, direction)
        half_chord2 = radius2 - oc2 + closest ** 2
        hit = ~((oc2 >= radius2) & (closest < EPSILON)) & (half_chord2 > EPSILON)
        half_chord = np.sqrt(np.where(hit, half_chord2, 0.0))
        t = np.full(len(origin), np.inf)
        # the far root first, so that the near one, where valid, overwrites it
        for depth in (closest + half_chord, closest - half_chord):
            world = depth if length is None else depth / length
            valid = hit & (depth > DEPTH_TOLERANCE) & (depth < MAX_DISTANCE) & (world > t_min)
            t = np.where(valid, world, t)
        return t, None

    def normal(self, point, part):
        if self.ellipsoid:
            return self._normal_to_world(self._point_to_object(point) - self.center)
        return (point - self.center) / self.radius


class PlaneShape:
    """``plane { n, d }``: the world surface ``n.p = d`` after the transform."""

    def __init__(self, plane: Plane, to_world: np.ndarray):
        inverse = np.linalg.inv(to_world)
        normal = inverse[:3, :3].T @ plane.normal
        point = to_world[:3, :3] @ (plane.normal * plane.distance) + to_world[:3, 3]
        self.normal_vector = normal / np.linalg.norm(normal)
        self.distance = float(self.normal_vector @ point)

    def intersect(self, origin, direction, t_min, through=None):
        n_dot_d = direction @ self.normal_vector
        n_dot_o = origin @ self.normal_vector
        parallel = np.abs(n_dot_d) < EPSILON
        t = (self.distance - n_dot_o) / np.where(parallel, 1.0, n_dot_d)
        valid = ~parallel & (t >= DEPTH_TOLERANCE) & (t <= MAX_DISTANCE) & (t > t_min)
        return np.where(valid, t, np.inf), None

    def normal(self, point, part):
        return np.broadcast_to(self.normal_vector, point.shape)


#: Box parts: face index = 2*axis + (1 for the maximum corner's face).
_BOX_NORMALS = np.array([[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1]],
                        dtype=np.float64)


class BoxShape(Transformed):
    """``box { c1, c2 }``: POV-Ray's slab test in object space (boxes.cpp, Box::Intersect).

    Slabs are clipped in the order x, y, z.  For y and z, a face hit within
    ``CLOSE_TOLERANCE`` of the current entry or exit keeps the current depth
    and takes the face only if the ray is steeper along the new axis than
    along the axis of the current face, as POV-Ray does against wrong normals
    at edges.
    """

    def __init__(self, box: Box, to_world: np.ndarray):
        self._set_transform(to_world)
        self.lower = np.minimum(box.corner1, box.corner2).astype(np.float64)
        self.upper = np.maximum(box.corner1, box.corner2).astype(np.float64)

    def intersect(self, origin, direction, t_min, through=None):
        p, d = self._ray_to_object(origin, direction)
        n = len(p)
        t_near, t_far = np.zeros(n), np.full(n, np.inf)
        side_near = np.zeros(n, dtype=np.int64)
        side_far = np.zeros(n, dtype=np.int64)
        # |D| along the axis of the current entry / exit face (side 0 is on x)
        slope_near = slope_far = np.abs(d[:, 0])
        miss = np.zeros(n, dtype=bool)
        for axis in range(3):
            da, pa = d[:, axis], p[:, axis]
            slope = np.abs(da)
            moving = slope > EPSILON
            negative = da < 0
            safe = np.where(moving, da, 1.0)
            t_lower = (self.lower[axis] - pa) / safe
            t_upper = (self.upper[axis] - pa) / safe
            near, far = np.where(negative, t_upper, t_lower), np.where(negative, t_lower, t_upper)
            near_face = 2 * axis + negative
            far_face = 2 * axis + 1 - negative
            miss |= ~moving & ((pa < self.lower[axis]) | (pa > self.upper[axis]))
            tol = 0.0 if axis == 0 else CLOSE_TOLERANCE
            # exit face
            miss |= moving & (far < t_near)
            clear = moving & (far <= t_far - tol)
            take = clear | (moving & ~clear & (far <= t_far + tol) & (slope > slope_far)) \
                if axis else clear
            t_far = np.where(clear, far, t_far)
            side_far = np.where(take, far_face, side_far)
            slope_far = np.where(take, slope, slope_far)
            # entry face
            clear = moving & (near >= t_near + tol)
            miss |= clear & (near > t_far)
            take = clear | (moving & ~clear & (near >= t_near - tol) & (slope > slope_near)) \
                if axis else clear
            t_near = np.where(clear, near, t_near)
            side_near = np.where(take, near_face, side_near)
            slope_near = np.where(take, slope, slope_near)
        miss |= t_far < DEPTH_TOLERANCE
        first = ~miss & (t_near > DEPTH_TOLERANCE) & (t_near > t_min)
        second = ~miss & ~first & (t_far > t_min)
        t = np.where(first, t_near, np.where(second, t_far, np.inf))
        part = np.where(first, side_near, side_far).astype(np.int8)
        return t, part

    def normal(self, point, part):
        return self._normal_to_world(take_rows(_BOX_NORMALS, part))


def _cylinder_frame(cylinder: Cylinder) -> np.ndarray:
    """Canonical cylinder (radius 1, z in [0,1]) to object space, as cones.cpp."""
    axis = np.asarray(cylinder.cap, dtype=np.float64) - cylinder.base
    length = float(np.linalg.norm(axis))
    a = axis / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(a, helper)
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    frame = np.eye(4)
    frame[:3, 0] = cylinder.radius * u
    frame[:3, 1] = cylinder.radius * v
    frame[:3, 2] = length * a
    frame[:3, 3] = cylinder.base
    return frame


_SIDE, _CAP, _BASE = 0, 1, 2


class CylinderShape(Transformed):
    """``cylinder { b, c, r [open] }`` in POV-Ray's canonical cylinder space."""

    def __init__(self, cylinder: Cylinder, to_world: np.ndarray):
        self._set_transform(to_world @ _cylinder_frame(cylinder))
        self.closed = not cylinder.open

    def intersect(self, origin, direction, t_min, through=None):
        p, d = self._ray_to_object(origin, direction)
        length = norm(d)
        d = d / length[:, None]
        n = len(p)
        candidates = np.full((n, 4), np.inf)
        a = d[:, 0] ** 2 + d[:, 1] ** 2
        b = p[:, 0] * d[:, 0] + p[:, 1] * d[:, 1]
        c = p[:, 0] ** 2 + p[:, 1] ** 2 - 1.0
        disc = b * b - a * c
        side = (a > EPSILON) & (disc >= 0.0)
        root = np.sqrt(np.where(side, disc, 0.0))
        safe_a = np.where(side, a, 1.0)
        for column, t in enumerate(((-b + root) / safe_a, (-b - root) / safe_a)):
            z = p[:, 2] + t * d[:, 2]
            ok = side & (t > CONE_TOLERANCE) & (t < MAX_DISTANCE) & (z >= 0.0) & (z <= 1.0)
            candidates[:, column] = np.where(ok, t, np.inf)
        if self.closed:
            axial = np.abs(d[:, 2]) > EPSILON
            safe_dz = np.where(axial, d[:, 2], 1.0)
            for column, plane_z in ((2, 1.0), (3, 0.0)):
                t = (plane_z - p[:, 2]) / safe_dz
                x = p[:, 0] + t * d[:, 0]
                y = p[:, 1] + t * d[:, 1]
                ok = axial & (x * x + y * y <= 1.0) & (t > CONE_TOLERANCE) & (t < MAX_DISTANCE)
                candidates[:, column] = np.where(ok, t, np.inf)
        world = candidates / length[:, None]
        world[world <= t_min] = np.inf
        t, column = _first_valid(world)
        part = np.array([_SIDE, _SIDE, _CAP, _BASE], dtype=np.int8)[column]
        return t, part

    def normal(self, point, part):
        local = self._point_to_object(point)
        side = (part == _SIDE)[:, None]
        normal = np.where(side, local, 0.0)  # the side's (x, y, 0); the caps' (0, 0, +-1)
        normal[:, 2] = np.where(part == _CAP, 1.0, np.where(part == _BASE, -1.0, 0.0))
        return self._normal_to_world(normal)


def _max3_coordinate(x: float, y: float, z: float) -> int:
    """POV-Ray's ``max3_coordinate``: the index of the largest, ties to the later."""
    if x > y:
        return 0 if x > z else 2
    return 1 if y > z else 2


class TriangleShape:
    """``triangle { a, b, c }`` in world space, as triangle.cpp: the plane hit,
    then three edge tests in the plane of the two non-dominant axes (points on
    an edge are inside)."""

    def __init__(self, triangle: Triangle, to_world: np.ndarray):
        def world(p):
            return to_world[:3, :3] @ p + to_world[:3, 3]
        p1, p2, p3 = world(triangle.a), world(triangle.b), world(triangle.c)
        self.vertices = np.array([p1, p2, p3])
        normal = np.cross(p1 - p2, p3 - p2)
        self.normal_vector = normal / np.linalg.norm(normal)
        self.distance = -float(self.normal_vector @ p1)
        dominant = _max3_coordinate(*np.abs(self.normal_vector))
        self.u, self.v = [axis for axis in range(3) if axis != dominant]
        u, v = self.u, self.v
        if (p2[u] - p3[u]) * (p2[v] - p1[v]) < (p2[v] - p3[v]) * (p2[u] - p1[u]):
            p1, p2 = p2, p1
        self.edges = [(p2, p1), (p3, p2), (p1, p3)]

    def intersect(self, origin, direction, t_min, through=None):
        n_dot_d = direction @ self.normal_vector
        parallel = np.abs(n_dot_d) < EPSILON
        depth = -(self.distance + origin @ self.normal_vector) / np.where(parallel, 1.0, n_dot_d)
        valid = ~parallel & (depth >= DEPTH_TOLERANCE) & (depth <= MAX_DISTANCE) & (depth > t_min)
        s = origin[:, self.u] + depth * direction[:, self.u]
        t = origin[:, self.v] + depth * direction[:, self.v]
        for a, b in self.edges:
            valid &= ~((a[self.u] - s) * (a[self.v] - b[self.v])
                       < (a[self.v] - t) * (a[self.u] - b[self.u]))
        return np.where(valid, depth, np.inf), None

    def normal(self, point, part):
        return np.broadcast_to(self.normal_vector, point.shape)


def _box_bound(to_world: np.ndarray, lower: np.ndarray, upper: np.ndarray):
    """World bounding sphere of the object-space box ``[lower, upper]``."""
    centre = to_world[:3, :3] @ (0.5 * (lower + upper)) + to_world[:3, 3]
    half = 0.5 * (upper - lower)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    radius = np.max(np.linalg.norm((signs * half) @ to_world[:3, :3].T, axis=1))
    return centre, float(radius)


class Bounded:
    """A finite shape behind a bounding sphere: only rays that pass near it are
    intersected exactly (POV-Ray bounds objects with boxes for the same reason)."""

    #: Above this share of candidate rays, the exact test on all rays is cheaper.
    DENSE = 0.6

    def __init__(self, shape, centre: np.ndarray, radius: float):
        self.shape = shape
        self.centre = centre
        self.radius2 = (radius * (1.0 + 1e-9) + 1e-9) ** 2

    def candidates(self, origin, direction, through=None):
        """(n,) bool: the rays whose line passes within the bounding sphere and
        which do not start beyond it (only tested without ``through``)."""
        if through is not None:
            to_centre = self.centre - through
            along = direction @ to_centre
            return to_centre @ to_centre - along * along <= self.radius2
        to_centre = self.centre[None, :] - origin
        along = dot(to_centre, direction)
        miss2 = dot(to_centre, to_centre) - along ** 2
        return (miss2 <= self.radius2) & (along * np.abs(along) > -self.radius2)

    def intersect(self, origin, direction, t_min, through=None):
        near = self.candidates(origin, direction, through)
        count = int(near.sum())
        if count > self.DENSE * len(origin):
            return self.shape.intersect(origin, direction, t_min)
        t = np.full(len(origin), np.inf)
        part = None
        if count:
            index = np.flatnonzero(near)
            t_near, part_near = self.shape.intersect(take_rows(origin, index),
                                                     take_rows(direction, index), t_min)
            t[index] = t_near
            if part_near is not None:
                part = np.zeros(len(origin), dtype=np.int8)
                part[index] = part_near
        return t, part

    def normal(self, point, part):
        return self.shape.normal(point, part)


_KINDS = {Sphere: SphereShape, Plane: PlaneShape, Box: BoxShape, Cylinder: CylinderShape,
          Triangle: TriangleShape}


def make_shape(obj: Object):
    """The intersector for one scene object (its shape and transform), bounded
    where a bounding sphere is cheaper than the exact test."""
    to_world = np.asarray(obj.transform, dtype=np.float64)
    shape = _KINDS[type(obj.shape)](obj.shape, to_world)
    if isinstance(shape, SphereShape):
        # its own bound: with ``through`` one product culls what misses it
        if not shape.ellipsoid:
            return Bounded(shape, shape.center, shape.radius)
        extent = np.full(3, shape.radius)
        return Bounded(shape, *_box_bound(to_world, shape.center - extent, shape.center + extent))
    if isinstance(shape, BoxShape):
        return Bounded(shape, *_box_bound(to_world, shape.lower, shape.upper))
    if isinstance(shape, CylinderShape):
        frame = to_world @ _cylinder_frame(obj.shape)
        return Bounded(shape, *_box_bound(frame, np.array([-1.0, -1.0, 0.0]), np.ones(3)))
    if isinstance(shape, TriangleShape):
        centre = shape.vertices.mean(axis=0)
        return Bounded(shape, centre, float(np.max(norm(shape.vertices - centre))))
    return shape
