"""``quadric { <A,B,C>, <D,E,F>, <G,H,I>, J }`` (POV-Ray's quadric.cpp)."""
from __future__ import annotations

import numpy as np

from renderer.shapes.base import DEPTH_TOLERANCE, MAX_DISTANCE, Shape, register
from renderer.vectors import dot, normalize


@register("quadric")
class Quadric(Shape):
    """The world surface ``[p 1] Q [p 1]^T = 0`` (``Q`` symmetric 4x4): POV-Ray
    moves the coefficients, not the rays, through the transform.  Unbounded in
    general, so never culled."""

    most_hits = 2

    def __init__(self, squares, mixed, linear, constant: float, to_world: np.ndarray):
        a, b, c = squares
        d, e, f = mixed  # xy, xz, yz
        g, h, i = linear
        local = np.array([[a, d / 2, e / 2, g / 2],
                          [d / 2, b, f / 2, h / 2],
                          [e / 2, f / 2, c, i / 2],
                          [g / 2, h / 2, i / 2, constant]])
        inverse = np.linalg.inv(to_world)
        self.q = inverse.T @ local @ inverse
        self._square = np.ascontiguousarray(self.q[:3, :3])
        self._linear = self.q[:3, 3].copy()
        self._constant = float(self.q[3, 3])

    @classmethod
    def create(cls, params, to_world):
        return cls(params["squares"], params["mixed"], params["linear"], params["constant"],
                   to_world)

    def bounds(self):
        return None

    def bounding_sphere(self):
        return None

    def _value(self, point):
        return dot(point @ self._square, point) + 2.0 * point @ self._linear + self._constant

    def intersect(self, origin, direction, t_min, through=None):
        d_q = direction @ self._square
        a = dot(d_q, direction)
        b = dot(d_q, origin) + direction @ self._linear
        c = self._value(origin)
        quadratic = a != 0.0
        disc = b * b - a * c
        hit = np.where(quadratic, disc > 0.0, b != 0.0)
        root = np.sqrt(np.where(quadratic & hit, disc, 0.0))
        safe_a = np.where(quadratic, a, 1.0)
        safe_b = np.where(hit & ~quadratic, b, 1.0)
        first = np.where(quadratic, (-b + root) / safe_a, -0.5 * c / safe_b)
        second = np.where(quadratic, (-b - root) / safe_a, np.inf)
        t = np.full(len(origin), np.inf)
        for depth in (first, second):
            valid = hit & (depth > DEPTH_TOLERANCE) & (depth < MAX_DISTANCE) & (depth > t_min)
            t = np.where(valid & (depth < t), depth, t)
        return t, None

    def normal(self, point, part):
        gradient = point @ self._square + self._linear
        flat = np.all(gradient == 0.0, axis=1)  # quadric.cpp: any direction where undefined
        gradient[flat] = (1.0, 0.0, 0.0)
        return normalize(gradient)

    def contains(self, point):
        return self._value(point) <= 0.0
