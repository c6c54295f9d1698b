"""``sphere { c, r }`` (POV-Ray's spheres.cpp)."""
from __future__ import annotations

import numpy as np

from renderer.shapes.base import (DEPTH_TOLERANCE, EPSILON, KERNEL_SPHERE, MAX_DISTANCE, KernelForm,
                                  Shape, Transformed, box_sphere, register)
from renderer.vectors import dot, norm


_IDENTITY = np.eye(3)


def sphere_depths(center, radius2, origin, direction, t_min, length=None) -> np.ndarray:
    """Nearest hit distances ``t > t_min`` of rays (unit ``direction``) with spheres
    (``center`` (1,3) for one sphere or (n,3), one per ray; ``radius2`` likewise),
    inf for a miss.  ``length``: the length of each object-space direction before it
    was made unit (an ellipsoid's), which turns object depths into world ones."""
    to_center = center - origin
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
    return t


@register("sphere")
class Sphere(Transformed, Shape):
    """A world sphere unless the transform is not a similarity (an ellipsoid)."""

    most_hits = 2

    def __init__(self, center: np.ndarray, radius: float, to_world: np.ndarray):
        linear = to_world[:3, :3]
        gram = linear @ linear.T
        scale2 = gram[0, 0]
        # np.allclose(gram, scale2 * I, rtol=1e-12, atol=1e-14), at a tenth of its cost
        similar = scale2 * _IDENTITY
        self.ellipsoid = not bool((np.abs(gram - similar) <= 1e-14 + 1e-12 * np.abs(similar)).all())
        self._to_world = to_world
        if self.ellipsoid:
            self._set_transform(to_world)
            self.center = np.asarray(center, dtype=np.float64)
            self.radius = float(radius)
        else:
            self.center = linear @ center + to_world[:3, 3]
            self.radius = float(radius) * float(np.sqrt(scale2))

    @classmethod
    def create(cls, params, to_world):
        return cls(params["center"], params["radius"], to_world)

    @classmethod
    def untransformed(cls, world_center: np.ndarray, radius: float, to_world: np.ndarray
                      ) -> Sphere:
        """The sphere ``cls(center, radius, to_world)`` for a ``to_world`` that only
        translates, given its ``world_center`` (the centre plus the translation:
        the same numbers, as the identity's products are exact)."""
        sphere = cls.__new__(cls)
        sphere.ellipsoid = False
        sphere._to_world = to_world
        sphere.center = world_center
        sphere.radius = float(radius)
        return sphere

    def bounds(self):
        if not self.ellipsoid:
            return self.center - self.radius, self.center + self.radius
        # each world axis reaches r times the length of that row of the linear part
        linear = self._to_world[:3, :3]
        centre = linear @ self.center + self._to_world[:3, 3]
        half = self.radius * np.linalg.norm(linear, axis=1)
        return centre - half, centre + half

    def bounding_sphere(self):
        if not self.ellipsoid:
            return self.center, self.radius
        extent = np.full(3, self.radius)
        return box_sphere(self._to_world, self.center - extent, self.center + extent)

    def intersect(self, origin, direction, t_min, through=None):
        if self.ellipsoid:
            origin, direction = self._ray_to_object(origin, direction)
            length = norm(direction)
            direction = direction / length[:, None]
        else:
            length = None
        return sphere_depths(self.center[None, :], self.radius ** 2, origin, direction, t_min,
                             length), None

    def kernel_form(self):
        values = [*self.center, self.radius ** 2, self.ellipsoid]
        if self.ellipsoid:
            return self._kernel_form(KERNEL_SPHERE, values)
        return KernelForm(KERNEL_SPHERE, tuple(float(value) for value in values))

    def contains(self, point):
        if self.ellipsoid:
            point = self._point_to_object(point)
        offset = point - self.center
        return dot(offset, offset) < self.radius ** 2

    def uv(self, point, part):
        """Sphere::UVCoord: u the angle about y from +x towards +z, v the height
        angle, both over [0, 1], of the hit's direction from the centre in the
        sphere's own space (the pole: u 0; the centre: 0, 0)."""
        if self.ellipsoid:
            offset = self._point_to_object(point) - self.center
        else:  # POV-Ray's rotations of a sphere: the linear part's, its scale aside
            offset = (point - self.center) @ np.linalg.inv(self._to_world[:3, :3]).T
        length = norm(offset)
        with np.errstate(divide="ignore", invalid="ignore"):
            x, y, z = (offset / np.where(length == 0.0, 1.0, length)[:, None]).T
            v = 0.5 + np.arcsin(np.clip(y, -1.0, 1.0)) / np.pi
            across = x * x + z * z
            angle = np.arccos(np.clip(x / np.sqrt(np.where(across > 0.0, across, 1.0)),
                                      -1.0, 1.0))
        angle = np.where(z < 0.0, 2.0 * np.pi - angle, angle)
        angle = np.where(z == 0.0, np.where(x > 0.0, 0.0, np.pi), angle)
        u = np.where(across > EPSILON, angle / (2.0 * np.pi), 0.0)
        return np.where((length == 0.0)[:, None], 0.0, np.stack([u, v], axis=1))

    def normal(self, point, part):
        if self.ellipsoid:
            return self._normal_to_world(self._point_to_object(point) - self.center)
        return (point - self.center) / self.radius
