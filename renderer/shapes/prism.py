"""``prism { ... }`` (POV-Ray's prism.cpp): a closed 2-D spline swept along y.

The spline's segments (made by ddrlang.prisms, with their bounding rectangles) are cubics ``(fx(w), fz(w))`` in the x-z
plane.  A linear sweep keeps the curve between the two heights; a conic sweep
scales it by the height, from the apex at the origin.  A ray meets a segment's
wall where the cubic in ``w`` of prism.cpp is zero (POV-Ray's Solve_Polynomial:
its degree drops with leading coefficients below 1e-10, its quadratic formula
takes a discriminant within 1e-10 of 0 as a double root, its cubic Cardano's or
the trigonometric one), ``w`` in [0, 1] and the height between the two; the caps
are the planes at the heights where the point is inside the curve, which counts
the crossings of a ray along +x (``in_curve``: even-odd, over every sub-polygon).
``open`` drops the caps.

The hit's ``part`` is 0 for the base, 1 for the cap, and for a wall
``2 + segment * 2^31 + round(w * 2^30)``: the normal needs ``w``, kept to 1e-9.
"""
from __future__ import annotations

import numpy as np

from renderer.shapes.base import EPSILON, MAX_DISTANCE, ObjectBox, Shape, Transformed, register
from renderer.shapes.roots import solve_polynomial

#: prism.cpp's minimal intersection depth.
PRISM_DEPTH_TOLERANCE = 1e-4
_SEGMENT = 2 ** 31
_FRACTION = 2 ** 30
#: Ray-segment pairs computed at once (memory: about 1 KB each).
_PAIRS = 100_000


def _cubic_value(coefficients, w):
    """``(A w^3 + B w^2 + C w + D)`` per pair: coefficients ``(..., 4)``, ``w`` ``(...)``."""
    return ((coefficients[..., 0] * w + coefficients[..., 1]) * w
            + coefficients[..., 2]) * w + coefficients[..., 3]


@register("prism")
class Prism(ObjectBox, Transformed, Shape):
    """The prism in its own space: the spline in x-z, swept over y in [h1, h2]."""

    def __init__(self, params, to_world: np.ndarray):
        self._to_world = to_world
        self._set_transform(to_world)
        self.conic = params["sweep"] == "conic_sweep"
        self.h1, self.h2 = float(params["height1"]), float(params["height2"])
        self.closed = not params["open"]
        self.degenerate = bool(params["degenerate"])
        coefficients = np.asarray(params["segments"], dtype=np.float64)
        self._x = np.ascontiguousarray(coefficients[:, :, 0])  # (m, 4): A..D of fx
        self._z = np.ascontiguousarray(coefficients[:, :, 1])
        rect = np.asarray(params["rectangles"], dtype=np.float64)
        self._rect = rect  # x1, x2, z1, z2 of each segment, unscaled
        self._outline = (rect[:, 0].min(), rect[:, 1].max(), rect[:, 2].min(), rect[:, 3].max())
        self._lower, self._upper = params["lower"], params["upper"]
        self.most_hits = 3 * len(coefficients) + 2  # a cubic's three roots, two caps

    @classmethod
    def create(cls, params, to_world):
        return cls(params, to_world)

    # ---- the curve -------------------------------------------------------------
    def in_curve(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """(n,) bool: whether points of the x-z plane are inside the curve, by the
        parity of the segments' crossings of the ray from the point along +x."""
        x1, x2, z1, z2 = self._outline
        inside = np.zeros(len(u), dtype=bool)
        rows = np.flatnonzero((u >= x1) & (u <= x2) & (v >= z1) & (v <= z2))
        step = max(1, _PAIRS // max(1, len(self._x)))
        for start in range(0, rows.size, step):
            chunk = rows[start:start + step]
            uu, vv = u[chunk, None], v[chunk, None]
            near = (vv >= self._rect[:, 2]) & (vv <= self._rect[:, 3]) & (uu <= self._rect[:, 1])
            c = np.broadcast_to(self._z, (len(chunk),) + self._z.shape).copy()
            c[..., 3] -= vv
            w = solve_polynomial(c, closed_form_cubic=True)  # (k, m, 3)
            with np.errstate(invalid="ignore"):
                along = _cubic_value(self._x[None, :, None, :], w) - uu[..., None]
                crossing = (w >= 0.0) & (w <= 1.0) & (along >= 0.0) & near[..., None]
            inside[chunk] = (crossing.sum(axis=(1, 2)) & 1).astype(bool)
        return inside

    # ---- rays ------------------------------------------------------------------
    def intersect(self, origin, direction, t_min, through=None):
        n = len(origin)
        t = np.full(n, np.inf)
        part = np.zeros(n, dtype=np.int64)
        if self.degenerate or n == 0:
            return t, part
        p, d = self._ray_to_object(origin, direction)
        length = np.sqrt(np.einsum("ij,ij->i", d, d))
        d = d / length[:, None]
        floor = np.broadcast_to(np.asarray(t_min, dtype=np.float64), (n,))
        flat = np.abs(d[:, 1]) < EPSILON
        alive = ~(flat & ((p[:, 1] < self.h1) | (p[:, 1] > self.h2)))
        if self.closed:
            for height, which in ((self.h1, 0), (self.h2, 1)):
                self._cap(p, d, length, floor, alive & ~flat, height, which, t, part)
        if not self.conic:  # a ray along the sweep meets no wall of a linear one
            alive &= (np.abs(d[:, 0]) > EPSILON) | (np.abs(d[:, 2]) > EPSILON)
        self._walls(p, d, length, floor, np.flatnonzero(alive), t, part)
        return t, part

    def _cap(self, p, d, length, floor, rows, height, which, t, part):
        rows = np.flatnonzero(rows)
        if self.conic and abs(height) <= EPSILON:
            return
        k = (height - p[rows, 1]) / d[rows, 1]
        keep = (k > PRISM_DEPTH_TOLERANCE) & (k < MAX_DISTANCE)
        rows, k = rows[keep], k[keep]
        u = p[rows, 0] + k * d[rows, 0]
        v = p[rows, 2] + k * d[rows, 2]
        if self.conic:
            u, v = u / height, v / height
        distance = k / length[rows]
        keep = ((distance > PRISM_DEPTH_TOLERANCE) & (distance < MAX_DISTANCE)
                & (distance > floor[rows]) & (distance < t[rows]))
        rows, u, v, distance = rows[keep], u[keep], v[keep], distance[keep]
        inside = self.in_curve(u, v)
        rows, distance = rows[inside], distance[inside]
        t[rows] = distance
        part[rows] = which

    def _walls(self, p, d, length, floor, rows, t, part):
        m = len(self._x)
        step = max(1, _PAIRS // max(1, m))
        for start in range(0, rows.size, step):
            chunk = rows[start:start + step]
            pc, dc = p[chunk], d[chunk]
            if self.conic:
                k1 = pc[:, 2] * dc[:, 1] - pc[:, 1] * dc[:, 2]
                k2 = pc[:, 1] * dc[:, 0] - pc[:, 0] * dc[:, 1]
                k3 = pc[:, 0] * dc[:, 2] - pc[:, 2] * dc[:, 0]
                c = self._x[None] * k1[:, None, None] + self._z[None] * k2[:, None, None]
                c[..., 3] += k3[:, None]
            else:
                c = self._x[None] * dc[:, None, None, 2] - self._z[None] * dc[:, None, None, 0]
                c[..., 3] -= (pc[:, None, 0] * dc[:, None, 2] - pc[:, None, 2] * dc[:, None, 0])
            w = solve_polynomial(c, closed_form_cubic=True)  # (k, m, 3)
            with np.errstate(all="ignore"):
                fx = _cubic_value(self._x[None, :, None, :], w)
                fz = _cubic_value(self._z[None, :, None, :], w)
                px, py, pz = (pc[:, None, None, i] for i in range(3))
                dx, dy, dz = (dc[:, None, None, i] for i in range(3))
                if self.conic:
                    hx = dx - fx * dy
                    hz = dz - fz * dy
                    use_x = np.abs(hx) > EPSILON
                    k = np.where(use_x, (fx * py - px) / hx, (fz * py - pz) / hz)
                    valid = use_x | (np.abs(hz) > EPSILON)
                else:
                    use_x = np.abs(dx) > EPSILON
                    k = np.where(use_x, (fx - px) / dx, (fz - pz) / dz)
                    valid = True
                h = py + k * dy
                distance = k / length[chunk, None, None]
                good = (valid & (w >= 0.0) & (w <= 1.0) & (h >= self.h1) & (h <= self.h2)
                        & (distance > PRISM_DEPTH_TOLERANCE) & (distance < MAX_DISTANCE)
                        & (distance > floor[chunk, None, None]))
            distance = np.where(good, distance, np.inf).reshape(len(chunk), -1)
            best = np.argmin(distance, axis=1)
            nearest = distance[np.arange(len(chunk)), best]
            closer = nearest < t[chunk]
            rows_hit = chunk[closer]
            t[rows_hit] = nearest[closer]
            segment = best[closer] // 3
            fraction = w.reshape(len(chunk), -1)[np.flatnonzero(closer), best[closer]]
            part[rows_hit] = 2 + segment * _SEGMENT + np.rint(fraction * _FRACTION).astype(np.int64)

    def normal(self, point, part):
        n = len(point)
        normal = np.zeros((n, 3))
        # POV-Ray 3.7's Prism::Normal: +y on the base as on the cap (what trace() gives
        # and what decides which face a ray meets from inside)
        normal[part <= 1, 1] = 1.0
        wall = np.flatnonzero(part >= 2)
        if wall.size:
            segment, fraction = np.divmod(part[wall] - 2, _SEGMENT)
            w = fraction / _FRACTION
            x, z = self._x[segment], self._z[segment]
            normal[wall, 0] = (3.0 * z[:, 0] * w + 2.0 * z[:, 1]) * w + z[:, 2]
            normal[wall, 2] = -((3.0 * x[:, 0] * w + 2.0 * x[:, 1]) * w + x[:, 2])
            if self.conic:
                local = self._point_to_object(point[wall])
                tall = np.abs(local[:, 1]) > EPSILON
                with np.errstate(all="ignore"):
                    normal[wall, 1] = np.where(
                        tall, -(local[:, 0] * normal[wall, 0] + local[:, 2] * normal[wall, 2])
                        / np.where(tall, local[:, 1], 1.0), 0.0)
        return self._normal_to_world(normal)

    def contains(self, point):
        local = self._point_to_object(point)
        u, y, v = local[:, 0], local[:, 1], local[:, 2]
        between = (y >= self.h1) & (y < self.h2)
        if self.conic:
            tall = np.abs(y) > EPSILON
            with np.errstate(all="ignore"):
                u = np.where(tall, u / np.where(tall, y, 1.0), np.inf)
                v = np.where(tall, v / np.where(tall, y, 1.0), np.inf)
        inside = np.zeros(len(point), dtype=bool)
        rows = np.flatnonzero(between)
        inside[rows] = self.in_curve(u[rows], v[rows])
        return inside
