"""``cone { b, rb, c, rc [open] }`` (POV-Ray's cones.cpp)."""
from __future__ import annotations

import numpy as np

from renderer.shapes.base import (CONE_TOLERANCE, EPSILON, MAX_DISTANCE, Shape, Transformed,
                                  box_bounds, box_sphere, register)
from renderer.shapes.cylinder import Cylinder, canonical_frame, first_valid
from renderer.vectors import norm

_SIDE, _CAP, _BASE = 0, 1, 2


@register("cone")
class Cone(Transformed, Shape):
    """In POV-Ray's canonical cone space: the side ``x^2 + y^2 = z^2`` for
    ``dist <= z <= 1``, the wide end at ``z = 1``.  A cone whose radii differ by
    less than ``EPSILON`` is a cylinder, as POV-Ray makes it."""

    most_hits = 2

    def __init__(self, base: np.ndarray, base_radius: float, cap: np.ndarray,
                 cap_radius: float, closed: bool, to_world: np.ndarray):
        if cap_radius < base_radius:  # the wider end on top
            base, cap, base_radius, cap_radius = cap, base, cap_radius, base_radius
        length = float(np.linalg.norm(cap - base))
        axis = (cap - base) / length
        below = base_radius * length / (cap_radius - base_radius)  # base to the apex
        total = below + length
        self.dist = below / total
        frame = canonical_frame(base - axis * below, base - axis * below + axis * total,
                                cap_radius)
        self._canonical_to_world = to_world @ frame
        self._set_transform(self._canonical_to_world)
        self.closed = closed
        self._lower = np.array([-1.0, -1.0, self.dist])

    @classmethod
    def create(cls, params, to_world):
        base, cap = params["base"], params["cap"]
        base_radius, cap_radius = params["base_radius"], params["cap_radius"]
        closed = not params["open"]
        wide, narrow = max(base_radius, cap_radius), min(base_radius, cap_radius)
        length = float(np.linalg.norm(cap - base))
        if wide - narrow < EPSILON or (wide - narrow) * length / (
                narrow * length / (wide - narrow) + length) < EPSILON:
            return Cylinder(base, cap, wide, closed, to_world)
        return cls(base, base_radius, cap, cap_radius, closed, to_world)

    def bounds(self):
        return box_bounds(self._canonical_to_world, self._lower, np.ones(3))

    def bounding_sphere(self):
        return box_sphere(self._canonical_to_world, self._lower, np.ones(3))

    def intersect(self, origin, direction, t_min, through=None):
        p, d = self._ray_to_object(origin, direction)
        length = norm(d)
        d = d / length[:, None]
        n = len(p)
        candidates = np.full((n, 4), np.inf)
        a = d[:, 0] ** 2 + d[:, 1] ** 2 - d[:, 2] ** 2
        b = d[:, 0] * p[:, 0] + d[:, 1] * p[:, 1] - d[:, 2] * p[:, 2]
        c = p[:, 0] ** 2 + p[:, 1] ** 2 - p[:, 2] ** 2
        linear = np.abs(a) < EPSILON
        disc = b * b - a * c
        quadratic = ~linear & (disc >= 0.0)
        root = np.sqrt(np.where(quadratic, disc, 0.0))
        safe_a = np.where(quadratic, a, 1.0)
        one_root = linear & (np.abs(b) > EPSILON)
        t_linear = -0.5 * c / np.where(one_root, b, 1.0)
        sides = (np.where(quadratic, (-b - root) / safe_a, np.where(one_root, t_linear, np.inf)),
                 np.where(quadratic, (-b + root) / safe_a, np.inf))
        for column, t in enumerate(sides):
            # no root (inf) along a ray across the axis (d_z 0) would be inf * 0
            z = p[:, 2] + np.where(np.isfinite(t), t, 0.0) * d[:, 2]
            ok = (t > CONE_TOLERANCE) & (t < MAX_DISTANCE) & (z >= self.dist) & (z <= 1.0)
            candidates[:, column] = np.where(ok, t, np.inf)
        if self.closed:
            axial = np.abs(d[:, 2]) > EPSILON
            safe_dz = np.where(axial, d[:, 2], 1.0)
            for column, plane_z in ((2, 1.0), (3, self.dist)):
                t = (plane_z - p[:, 2]) / safe_dz
                x = p[:, 0] + t * d[:, 0]
                y = p[:, 1] + t * d[:, 1]
                ok = (axial & (x * x + y * y <= plane_z * plane_z) & (t > CONE_TOLERANCE)
                      & (t < MAX_DISTANCE))
                candidates[:, column] = np.where(ok, t, np.inf)
        world = candidates / length[:, None]
        world[world <= np.asarray(t_min)[..., None]] = np.inf
        t, column = first_valid(world)
        part = np.array([_SIDE, _SIDE, _CAP, _BASE], dtype=np.int8)[column]
        return t, part

    def normal(self, point, part):
        local = self._point_to_object(point)
        normal = local.copy()
        normal[:, 2] = np.where(part == _CAP, 1.0, np.where(part == _BASE, -1.0, -local[:, 2]))
        side = (part == _SIDE)[:, None]
        normal[:, :2] = np.where(side, local[:, :2], 0.0)
        return self._normal_to_world(normal)

    def contains(self, point):
        local = self._point_to_object(point)
        offset = -EPSILON if self.closed else EPSILON
        z = local[:, 2]
        return ((local[:, 0] ** 2 + local[:, 1] ** 2 <= z * z + offset)
                & (z >= self.dist - offset) & (z <= 1.0 + offset))
