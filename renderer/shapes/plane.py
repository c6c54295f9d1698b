"""``plane { n, d }`` (POV-Ray's planes.cpp)."""
from __future__ import annotations

import numpy as np

from renderer.shapes.base import DEPTH_TOLERANCE, EPSILON, MAX_DISTANCE, Shape, register


@register("plane")
class Plane(Shape):
    """The world surface ``n.p = d`` after the transform; unbounded, so never culled."""

    most_hits = 1

    def __init__(self, normal: np.ndarray, distance: float, to_world: np.ndarray):
        inverse = np.linalg.inv(to_world)
        world_normal = inverse[:3, :3].T @ normal
        point = to_world[:3, :3] @ (normal * distance) + to_world[:3, 3]
        self.normal_vector = world_normal / np.linalg.norm(world_normal)
        self.distance = float(self.normal_vector @ point)

    @classmethod
    def create(cls, params, to_world):
        return cls(params["normal"], params["distance"], to_world)

    def bounds(self):
        return None

    def intersect(self, origin, direction, t_min, through=None):
        n_dot_d = direction @ self.normal_vector
        n_dot_o = origin @ self.normal_vector
        parallel = np.abs(n_dot_d) < EPSILON
        t = (self.distance - n_dot_o) / np.where(parallel, 1.0, n_dot_d)
        valid = ~parallel & (t >= DEPTH_TOLERANCE) & (t <= MAX_DISTANCE) & (t > t_min)
        return np.where(valid, t, np.inf), None

    def contains(self, point):
        return self.inside(point)

    def inside(self, point, inverted=False):
        """The half-space ``n.p - d < EPSILON``; ``inverse`` negates ``n`` and ``d``
        (planes.cpp), so both sides take the band ``|n.p - d| < EPSILON``."""
        height = point @ self.normal_vector - self.distance
        return (-height if inverted else height) < EPSILON

    def normal(self, point, part):
        return np.broadcast_to(self.normal_vector, point.shape)
