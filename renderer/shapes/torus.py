"""``torus { R, r }`` (POV-Ray's torus.cpp, ``sturm`` off: polynomialsolver.cpp)."""
from __future__ import annotations

import numpy as np

from renderer.shapes.base import (EPSILON, MAX_DISTANCE, Shape, Transformed, box_bounds,
                                  box_sphere, register)
from renderer.vectors import dot, norm

#: torus.cpp's own minimum depth and the root elimination threshold it hands the
#: polynomial solver.
TORUS_DEPTH_TOLERANCE = 1e-4
ROOT_TOLERANCE = 1e-4
#: A complex root pair closer than this (relative) to the real axis is a double
#: real root: the ray grazes the surface.
_GRAZING = 1e-7
_NEWTON_STEPS = 2


def positive_roots(coefficients: np.ndarray) -> np.ndarray:
    """``(m, k)`` real roots (``nan`` where there are fewer) of the monic
    polynomials ``t^k + c[0] t^(k-1) + ... + c[k-1]``, row by row, found for the
    rows that may have a positive one (the only roots a ray takes): by
    Descartes' rule of signs, coefficients that never change sign have none."""
    signs = np.sign(np.concatenate([np.ones((len(coefficients), 1)), coefficients], axis=1))
    changes = np.zeros(len(coefficients), dtype=bool)
    last = signs[:, 0]
    for column in signs.T[1:]:
        changes |= column * last < 0.0
        last = np.where(column != 0.0, column, last)
    roots = np.full(coefficients.shape, np.nan)
    rows = np.flatnonzero(changes)
    if rows.size:
        roots[rows] = real_roots(coefficients[rows])
    return roots


def real_roots(coefficients: np.ndarray) -> np.ndarray:
    """``(m, k)`` real roots (``nan`` where there are fewer) of the monic
    polynomials ``t^k + c[0] t^(k-1) + ... + c[k-1]``, row by row: the
    eigenvalues of their companion matrices (LAPACK's QR iteration: backward
    stable, so no root is lost to cancellation), each polished by Newton steps."""
    m, k = coefficients.shape
    companion = np.zeros((m, k, k))
    companion[:, 0, :] = -coefficients
    companion[:, np.arange(1, k), np.arange(k - 1)] = 1.0
    roots = np.linalg.eigvals(companion) if m else np.zeros((0, k), dtype=complex)
    real = roots.real
    t = np.where(np.abs(roots.imag) <= _GRAZING * (1.0 + np.abs(real)), real, np.nan)
    for _ in range(_NEWTON_STEPS):
        value = np.ones_like(t)
        slope = np.zeros_like(t)
        for c in coefficients.T:  # Horner's scheme for the value and the derivative
            slope = slope * t + value
            value = value * t + c[:, None]
        step = np.where(slope != 0.0, value / np.where(slope != 0.0, slope, 1.0), 0.0)
        t = t - step
    return t


@register("torus")
class Torus(Transformed, Shape):
    """The torus around the y axis, major radius ``R``, minor ``r``, in its space."""

    most_hits = 4

    def __init__(self, major: float, minor: float, to_world: np.ndarray):
        self._to_world = to_world
        self._set_transform(to_world)
        self.major = float(major)
        self.minor = float(minor)
        reach = self.major + self.minor
        self._upper = np.array([reach, self.minor, reach])

    @classmethod
    def create(cls, params, to_world):
        return cls(params["major"], params["minor"], to_world)

    def bounds(self):
        return box_bounds(self._to_world, -self._upper, self._upper)

    def bounding_sphere(self):
        return box_sphere(self._to_world, -self._upper, self._upper)

    def intersect(self, origin, direction, t_min, through=None):
        p, d = self._ray_to_object(origin, direction)
        length = norm(d)
        d = d / length[:, None]
        # start near the torus, as torus.cpp does, for precise roots
        far = self.major + 2.0 * self.minor
        distance = norm(p)
        closer = np.where(distance > far, distance - far, 0.0)
        p = p + closer[:, None] * d
        major2, minor2 = self.major ** 2, self.minor ** 2
        k1 = dot(p, p) - major2 - minor2
        k2 = dot(p, d)
        py, dy = p[:, 1], d[:, 1]
        c = np.stack([4.0 * k2,
                      2.0 * (k1 + 2.0 * (k2 * k2 + major2 * dy * dy)),
                      4.0 * (k2 * k1 + 2.0 * major2 * py * dy),
                      k1 * k1 + 4.0 * major2 * (py * py - minor2)], axis=1)
        roots = np.full((len(p), 4), np.nan)
        # polynomialsolver.cpp: a constant term tiny beside the linear one is a
        # root at the ray's start, dropped by solving the cubic instead
        cubic = (c[:, 2] != 0.0) & (np.abs(c[:, 3] / np.where(c[:, 2] != 0.0, c[:, 2], 1.0))
                                    < ROOT_TOLERANCE)
        for rows, degree in ((np.flatnonzero(~cubic), 4), (np.flatnonzero(cubic), 3)):
            if rows.size:
                roots[rows, :degree] = positive_roots(c[rows, :degree])
        with np.errstate(invalid="ignore"):
            depth = (roots + closer[:, None]) / length[:, None]
            valid = ((depth > TORUS_DEPTH_TOLERANCE) & (depth < MAX_DISTANCE)
                     & (depth > np.asarray(t_min)[..., None]))
        return np.min(np.where(valid, depth, np.inf), axis=1), None

    def uv(self, point, part):
        """Torus::CalcUV: u the angle about y (from -x, clockwise seen from +y), v the
        angle around the tube, both over [0, 1], in the torus's own space."""
        x, y, z = self._point_to_object(point).T
        u = 1.0 - (np.arctan2(z, x) + np.pi) / (2.0 * np.pi)
        v = (np.arctan2(y, np.sqrt(x * x + z * z) - self.major) + np.pi) / (2.0 * np.pi)
        return np.stack([u, v], axis=1)

    def normal(self, point, part):
        local = self._point_to_object(point)
        across = np.sqrt(local[:, 0] ** 2 + local[:, 2] ** 2)
        scale = np.where(across > EPSILON, self.major / np.where(across > EPSILON, across, 1.0),
                         0.0)
        centre = local * scale[:, None]
        centre[:, 1] = 0.0
        return self._normal_to_world(local - centre)

    def contains(self, point):
        local = self._point_to_object(point)
        across = np.sqrt(local[:, 0] ** 2 + local[:, 2] ** 2)
        return local[:, 1] ** 2 + (across - self.major) ** 2 <= self.minor ** 2
