"""``disc { c, n, r [, hole] }`` (POV-Ray's disc.cpp)."""
from __future__ import annotations

import numpy as np

from renderer.shapes.base import (DEPTH_TOLERANCE, EPSILON, MAX_DISTANCE, Shape, Transformed,
                                  box_bounds, box_sphere, register)
from renderer.shapes.cylinder import canonical_frame
from renderer.vectors import norm


@register("disc")
class Disc(Transformed, Shape):
    """In disc space, where the disc lies in ``z = 0`` around the origin: the
    ring ``hole^2 <= x^2 + y^2 <= r^2``; its inside is the half-space ``z < 0``,
    behind its normal."""

    most_hits = 1

    def __init__(self, center: np.ndarray, normal: np.ndarray, radius: float, hole: float,
                 to_world: np.ndarray):
        self._canonical_to_world = to_world @ canonical_frame(center, center + normal, 1.0)
        self._set_transform(self._canonical_to_world)
        self.outer2 = radius * radius
        self.inner2 = hole * hole
        self._upper = np.array([radius, radius, 0.0])

    @classmethod
    def create(cls, params, to_world):
        return cls(params["center"], params["normal"], params["radius"], params["hole"],
                   to_world)

    def bounds(self):
        return box_bounds(self._canonical_to_world, -self._upper, self._upper)

    def bounding_sphere(self):
        return box_sphere(self._canonical_to_world, -self._upper, self._upper)

    def intersect(self, origin, direction, t_min, through=None):
        p, d = self._ray_to_object(origin, direction)
        length = norm(d)
        d = d / length[:, None]
        crossing = np.abs(d[:, 2]) > EPSILON
        t = -p[:, 2] / np.where(crossing, d[:, 2], 1.0)
        u = p[:, 0] + t * d[:, 0]
        v = p[:, 1] + t * d[:, 1]
        r2 = u * u + v * v
        depth = t / length
        valid = (crossing & (t >= 0.0) & (r2 >= self.inner2) & (r2 <= self.outer2)
                 & (depth > DEPTH_TOLERANCE) & (depth < MAX_DISTANCE) & (depth > t_min))
        return np.where(valid, depth, np.inf), None

    def normal(self, point, part):
        return self._normal_to_world(np.broadcast_to([0.0, 0.0, 1.0], point.shape))

    def contains(self, point):
        return self._point_to_object(point)[:, 2] < 0.0
