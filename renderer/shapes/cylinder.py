"""``cylinder { b, c, r [open] }`` (POV-Ray's cones.cpp)."""
from __future__ import annotations

import numpy as np

from renderer.shapes.base import (CONE_TOLERANCE, EPSILON, KERNEL_CYLINDER, MAX_DISTANCE, Shape,
                                  Transformed, box_bounds, box_sphere, register)
from renderer.vectors import norm

_SIDE, _CAP, _BASE = 0, 1, 2
#: The canonical cylinder (radius 1, z in [0,1]) inside this box.
_LOWER, _UPPER = np.array([-1.0, -1.0, 0.0]), np.ones(3)


def canonical_frame(base: np.ndarray, cap: np.ndarray, radius: float) -> np.ndarray:
    """Canonical cylinder to object space, as cones.cpp."""
    axis = np.asarray(cap, dtype=np.float64) - base
    length = float(np.linalg.norm(axis))
    a = axis / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(a, helper)
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    frame = np.eye(4)
    frame[:3, 0] = radius * u
    frame[:3, 1] = radius * v
    frame[:3, 2] = length * a
    frame[:3, 3] = base
    return frame


def first_valid(candidates: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nearest of ``(n,k)`` candidate depths (``inf`` = invalid) and its column."""
    column = np.argmin(candidates, axis=1)
    return candidates[np.arange(len(candidates)), column], column


@register("cylinder")
class Cylinder(Transformed, Shape):
    """Intersected in POV-Ray's canonical cylinder space."""

    most_hits = 2

    def __init__(self, base: np.ndarray, cap: np.ndarray, radius: float, closed: bool,
                 to_world: np.ndarray):
        self._canonical_to_world = to_world @ canonical_frame(base, cap, radius)
        self._set_transform(self._canonical_to_world)
        self.closed = closed

    @classmethod
    def create(cls, params, to_world):
        return cls(params["base"], params["cap"], params["radius"], not params["open"], to_world)

    def bounds(self):
        return box_bounds(self._canonical_to_world, _LOWER, _UPPER)

    def bounding_sphere(self):
        return box_sphere(self._canonical_to_world, _LOWER, _UPPER)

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
        world[world <= np.asarray(t_min)[..., None]] = np.inf
        t, column = first_valid(world)
        part = np.array([_SIDE, _SIDE, _CAP, _BASE], dtype=np.int8)[column]
        return t, part

    def kernel_form(self):
        return self._kernel_form(KERNEL_CYLINDER, [self.closed])

    def contains(self, point):
        """Within ``EPSILON`` of the canonical cylinder: inside it for a closed one,
        up to that far outside for an open one (cones.cpp)."""
        local = self._point_to_object(point)
        offset = -EPSILON if self.closed else EPSILON
        z = local[:, 2]
        return ((local[:, 0] ** 2 + local[:, 1] ** 2 <= 1.0 + offset)
                & (z >= -offset) & (z <= 1.0 + offset))

    def normal(self, point, part):
        local = self._point_to_object(point)
        side = (part == _SIDE)[:, None]
        normal = np.where(side, local, 0.0)  # the side's (x, y, 0); the caps' (0, 0, +-1)
        normal[:, 2] = np.where(part == _CAP, 1.0, np.where(part == _BASE, -1.0, 0.0))
        return self._normal_to_world(normal)
