"""``box { c1, c2 }`` (POV-Ray's boxes.cpp, Box::Intersect)."""
from __future__ import annotations

import numpy as np

from renderer.shapes.base import (CLOSE_TOLERANCE, DEPTH_TOLERANCE, EPSILON, KERNEL_BOX, Shape,
                                  Transformed, box_bounds, box_sphere, register)
from renderer.vectors import take_rows

#: Box parts: face index = 2*axis + (1 for the maximum corner's face).
FACE_NORMALS = np.array([[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1]],
                    dtype=np.float64)


def slab_depths(p: np.ndarray, d: np.ndarray, lower: np.ndarray, upper: np.ndarray):
    """POV-Ray's slab test (Box::Intersect) of object-space rays ``p + t d`` against
    the box ``[lower, upper]``: entry and exit depths (the entry 0 for a ray that
    starts inside), their faces (2*axis + 1 for the upper corner's), and which rays
    miss (before the depth tolerance; a box wholly behind a ray has ``t_far < 0``)."""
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
        t_lower = (lower[axis] - pa) / safe
        t_upper = (upper[axis] - pa) / safe
        near, far = np.where(negative, t_upper, t_lower), np.where(negative, t_lower, t_upper)
        near_face = 2 * axis + negative
        far_face = 2 * axis + 1 - negative
        miss |= ~moving & ((pa < lower[axis]) | (pa > upper[axis]))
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
    return t_near, t_far, side_near, side_far, miss


@register("box")
class Box(Transformed, Shape):
    """POV-Ray's slab test in object space.

    Slabs are clipped in the order x, y, z.  For y and z, a face hit within
    ``CLOSE_TOLERANCE`` of the current entry or exit keeps the current depth
    and takes the face only if the ray is steeper along the new axis than
    along the axis of the current face, as POV-Ray does against wrong normals
    at edges.
    """

    most_hits = 2

    def __init__(self, corner1: np.ndarray, corner2: np.ndarray, to_world: np.ndarray):
        self._to_world = to_world
        self._set_transform(to_world)
        self.lower = np.minimum(corner1, corner2).astype(np.float64)
        self.upper = np.maximum(corner1, corner2).astype(np.float64)

    @classmethod
    def create(cls, params, to_world):
        return cls(params["corner1"], params["corner2"], to_world)

    def bounds(self):
        return box_bounds(self._to_world, self.lower, self.upper)

    def bounding_sphere(self):
        return box_sphere(self._to_world, self.lower, self.upper)

    def intersect(self, origin, direction, t_min, through=None):
        p, d = self._ray_to_object(origin, direction)
        t_near, t_far, side_near, side_far, miss = slab_depths(p, d, self.lower, self.upper)
        miss |= t_far < DEPTH_TOLERANCE
        first = ~miss & (t_near > DEPTH_TOLERANCE) & (t_near > t_min)
        second = ~miss & ~first & (t_far > t_min)
        t = np.where(first, t_near, np.where(second, t_far, np.inf))
        part = np.where(first, side_near, side_far).astype(np.int8)
        return t, part

    def kernel_form(self):
        return self._kernel_form(KERNEL_BOX, [*self.lower, *self.upper])

    def contains(self, point):
        local = self._point_to_object(point)
        return np.all((local >= self.lower) & (local <= self.upper), axis=1)

    def uv(self, point, part):
        """Box::UVCoord: the six faces unfolded as a cross, in the box's own space
        with its lower corner at 0 and its sizes 1, none mirrored from outside."""
        x, y, z = ((self._point_to_object(point) - self.lower) / (self.upper - self.lower)).T
        face = np.asarray(part)
        third = 1.0 / 3.0
        u = np.choose(face, [z / 4.0, 0.75 - z / 4.0, 0.25 + x / 4.0, 0.25 + x / 4.0,
                             1.0 - x / 4.0, 0.25 + x / 4.0])
        v = np.choose(face, [third + y / 3.0, third + y / 3.0, z / 3.0, 1.0 - z / 3.0,
                             third + y / 3.0, third + y / 3.0])
        return np.stack([u, v], axis=1)

    def normal(self, point, part):
        return self._normal_to_world(take_rows(FACE_NORMALS, part))
