"""``triangle { a, b, c }`` (POV-Ray's triangle.cpp)."""
from __future__ import annotations

import numpy as np

from renderer.shapes.base import (DEPTH_TOLERANCE, EPSILON, KERNEL_TRIANGLE, MAX_DISTANCE,
                                  KernelForm, Shape, register)
from renderer.vectors import dot_each, norm


def _max3_coordinate(x: float, y: float, z: float) -> int:
    """POV-Ray's ``max3_coordinate``: the index of the largest, ties to the later."""
    if x > y:
        return 0 if x > z else 2
    return 1 if y > z else 2


@register("triangle")
class Triangle(Shape):
    """In world space, as triangle.cpp: the plane hit, then three edge tests in
    the plane of the two non-dominant axes (points on an edge are inside)."""

    most_hits = 1

    def __init__(self, a: np.ndarray, b: np.ndarray, c: np.ndarray, to_world: np.ndarray):
        def world(p):
            return to_world[:3, :3] @ p + to_world[:3, 3]
        p1, p2, p3 = world(a), world(b), world(c)
        self.vertices = np.array([p1, p2, p3])
        normal = np.cross(p1 - p2, p3 - p2)
        self.normal_vector = normal / np.linalg.norm(normal)
        self.distance = -float(self.normal_vector @ p1)
        dominant = _max3_coordinate(*np.abs(self.normal_vector))
        self.u, self.v = [axis for axis in range(3) if axis != dominant]
        u, v = self.u, self.v
        if (p2[u] - p3[u]) * (p2[v] - p1[v]) < (p2[v] - p3[v]) * (p2[u] - p1[u]):
            p1, p2 = p2, p1
        self.corners = np.array([p1, p2, p3])  # in the edge tests' order
        self.edges = [(p2, p1), (p3, p2), (p1, p3)]

    @classmethod
    def create(cls, params, to_world):
        return cls(params["a"], params["b"], params["c"], to_world)

    def bounds(self):
        return self.vertices.min(axis=0), self.vertices.max(axis=0)

    def bounding_sphere(self):
        centre = self.vertices.mean(axis=0)
        return centre, float(np.max(norm(self.vertices - centre)))

    def primitives(self, obj: int):
        """This triangle as the hierarchy's traversal estimates it (renderer.bvh)."""
        from renderer.bvh import triangle_primitives
        return triangle_primitives(self.normal_vector[None], np.array([self.distance]),
                                   np.array([self.u]), np.array([self.v]), self.corners[None], obj)

    def intersect(self, origin, direction, t_min, through=None):
        n_dot_d = dot_each(direction, self.normal_vector)
        parallel = np.abs(n_dot_d) < EPSILON
        depth = -(self.distance + dot_each(origin, self.normal_vector)) / np.where(parallel, 1.0, n_dot_d)
        valid = ~parallel & (depth >= DEPTH_TOLERANCE) & (depth <= MAX_DISTANCE) & (depth > t_min)
        s = origin[:, self.u] + depth * direction[:, self.u]
        t = origin[:, self.v] + depth * direction[:, self.v]
        for a, b in self.edges:
            valid &= ~((a[self.u] - s) * (a[self.v] - b[self.v])
                       < (a[self.v] - t) * (a[self.u] - b[self.u]))
        return np.where(valid, depth, np.inf), None

    def kernel_form(self):
        u, v = self.u, self.v
        edges = [(a[u], a[v], a[v] - b[v], a[u] - b[u]) for a, b in self.edges]
        return KernelForm(KERNEL_TRIANGLE, tuple(float(value) for value in (
            *self.normal_vector, self.distance, u, v, *(x for edge in edges for x in edge))))

    def contains(self, point):
        return np.zeros(len(point), dtype=bool)

    def inside(self, point, inverted=False):
        """A triangle has no inside, inverted or not (triangle.cpp)."""
        return self.contains(point)

    def normal(self, point, part):
        return np.broadcast_to(self.normal_vector, point.shape)
