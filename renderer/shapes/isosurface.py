"""``isosurface { function { ... } contained_by { box | sphere } ... }``: POV-Ray 3.7's
root finding (``source/core/shape/isosurface.cpp``, R. Suzuki's method 2), over
arrays of rays.

Along a ray inside the container, the surface is where ``f(p) - threshold`` turns
negative.  POV-Ray halves the ray's interval ``[t1, t2]`` while the function's two
end values could still meet zero between them for a function of gradient at most
``max_gradient`` (``f1 + f2 < max_gradient * |D| * (t2 - t1)``), depth first, the
nearer half first, until the interval is shorter than ``accuracy``; the first such
interval whose far end is negative gives the hit, at that end.  Each ray keeps
its own stack of intervals; every step takes the top interval of every ray, and
the function is evaluated once, at the midpoints of all the rays that halve.  A
closed isosurface (not ``open``) is also hit where the container's surface
enters or leaves the inside.  ``max_trace`` hits are found along a ray, each
search starting ``5 * accuracy`` past the last, with the function's sign turned
(POV-Ray's ``Inv3``).

POV-Ray also skips the search of a ray whose interval lies near that of the last
ray that found nothing, when the function's least value there and the gradient
bound say it stays positive (its thread's cache): that shortcut is not taken here
(docs/limits.md).
"""
from __future__ import annotations

import numpy as np

from ddrlang.scene import EPSILON
from renderer.patterns.function import function_at
from renderer.patterns.registry import PatternSettings
from renderer.shapes.base import (DEPTH_TOLERANCE, HitList, ObjectBox, Shape, Transformed,
                                  register)
from renderer.shapes.box import FACE_NORMALS, slab_depths
from renderer.vectors import norm, take_rows

#: POV-Ray's BOUND_HUGE: the farthest depth a search reaches.
BOUND_HUGE = 2.0e10
#: The part of a hit on the function's surface (a container's face is 1 + its side).
SURFACE = 0


def sphere_container_depths(p: np.ndarray, d: np.ndarray, center: np.ndarray, radius: float):
    """Where rays ``p + t d`` enter and leave a ``contained_by`` sphere, and which meet
    it: Sphere::Intersect along the unit direction, its depths back along ``d``."""
    length = norm(d)
    unit = d / length[:, None]
    to_center = center - p
    oc2 = np.einsum("ij,ij->i", to_center, to_center)
    closest = np.einsum("ij,ij->i", to_center, unit)
    half2 = radius ** 2 - oc2 + closest ** 2
    meets = ~((oc2 >= radius ** 2) & (closest < EPSILON)) & (half2 > EPSILON)
    half = np.sqrt(np.where(meets, half2, 0.0))
    return (closest - half) / length, (closest + half) / length, meets


@register("isosurface")
class Isosurface(HitList, ObjectBox, Transformed, Shape):
    """An isosurface of a ``ddrlang.scene.Function`` of x, y, z in its object space."""

    most_hits = 12  # max_trace (at most 10) and the container's entry and exit

    def __init__(self, params, to_world: np.ndarray):
        self._to_world = to_world
        self._set_transform(to_world)
        self.function = params["function"]
        self.settings = PatternSettings.of_shape(params)
        self.threshold = float(params["threshold"])
        self.accuracy = float(params["accuracy"])
        self.max_gradient = float(params["max_gradient"])
        self.max_trace = int(params["max_trace"])
        self.closed = not params["open"]
        self.box = params["container"] == "box"
        if self.box:
            self._lower, self._upper = params["corner1"], params["corner2"]
        else:
            self.center, self.radius = params["center"], float(params["radius"])
            self._lower, self._upper = self.center - self.radius, self.center + self.radius

    @classmethod
    def create(cls, params, to_world):
        return cls(params, to_world)

    # ---- the function ---------------------------------------------------------
    def _polarized(self, points: np.ndarray) -> np.ndarray:
        """``f(p) - threshold`` at object-space points (EvaluatePolarized)."""
        return function_at(self.function, points, self.settings) - self.threshold

    def _container(self, p, d):
        """Entry and exit depths of the container along object-space rays, their
        parts (1 + the box's face; 1 for the sphere), and which rays meet it."""
        if self.box:
            near, far, side_near, side_far, miss = slab_depths(p, d, self._lower, self._upper)
            return near, far, side_near + 1, side_far + 1, ~miss & (far >= DEPTH_TOLERANCE)
        near, far, meets = sphere_container_depths(p, d, self.center, self.radius)
        side = np.ones(len(p), dtype=np.int64)
        return near, far, side, side, meets

    # ---- the search -----------------------------------------------------------
    def _find_roots(self, p, d, t1, t2, sign):
        """Function_Find_Root for each ray: whether a root is found in ``[t1, t2]``,
        its depth, and the ray's sign after the search (an open isosurface turns
        it where the search starts outside)."""
        accuracy = self.accuracy
        f1 = sign * self._polarized(p + t1[:, None] * d)
        if not self.closed:
            turned = f1 < 0.0
            sign = np.where(turned, -sign, sign)
            f1 = np.where(turned, -f1, f1)
        f2 = sign * self._polarized(p + t2[:, None] * d)
        span = t2 - t1
        bound = self.max_gradient * norm(d) * span
        n = len(p)
        levels = int(np.ceil(np.log2(max(float(span.max(initial=0.0)) / accuracy, 1.0)))) + 3
        # each ray's stack of intervals (t1, f1, t2, f2, halvings), the top last
        stack = np.empty((n, levels, 5))
        stack[:, 0] = np.stack([t1, f1, t2, f2, np.zeros(n)], axis=1)
        size = np.ones(n, dtype=np.int64)
        found = np.zeros(n, dtype=bool)
        depth = np.full(n, np.inf)
        rows = np.arange(n)
        while rows.size:
            top = size[rows] - 1
            a_t, a_f, b_t, b_f, level = stack[rows, top].T
            size[rows] = top
            scale = np.ldexp(1.0, -level.astype(np.int64))  # POV-Ray halves t21 and dt
            width = span[rows] * scale
            short = width < accuracy
            hit = short & (b_f < 0.0)
            if hit.any():
                found[rows[hit]] = True
                depth[rows[hit]] = b_t[hit]
                size[rows[hit]] = 0
            halve = ~short & (a_f + b_f - bound[rows] * scale < 0.0)
            if halve.any():
                chosen = rows[halve]
                mid_t = a_t[halve] + width[halve] * 0.5
                mid_f = sign[chosen] * self._polarized(p[chosen] + mid_t[:, None] * d[chosen])
                below = size[chosen]
                next_level = level[halve] + 1.0
                # the far half under the near one, which is searched first
                stack[chosen, below] = np.stack([mid_t, mid_f, b_t[halve], b_f[halve],
                                                 next_level], axis=1)
                stack[chosen, below + 1] = np.stack([a_t[halve], a_f[halve], mid_t, mid_f,
                                                     next_level], axis=1)
                size[chosen] = below + 2
            rows = rows[size[rows] > 0]
        return found, depth, sign

    def _hits(self, origin, direction):
        """All_Intersections of each ray: ``(n, most_hits)`` depths (``inf`` where
        there are fewer) and their parts."""
        p, d = self._ray_to_object(origin, direction)
        n = len(p)
        depths = np.full((n, self.most_hits), np.inf)
        parts = np.zeros((n, self.most_hits), dtype=np.int8)
        count = np.zeros(n, dtype=np.int64)
        near, far, side_near, side_far, meets = self._container(p, d)
        rows = np.flatnonzero(meets)
        if not rows.size:
            return depths, parts
        p, d = p[rows], d[rows]
        near, far = np.maximum(near[rows], 0.0), far[rows]
        side_near, side_far = side_near[rows], side_far[rows]
        accuracy, close = self.accuracy, self.max_gradient * self.accuracy * 4.0
        sign = np.ones(len(rows))
        traced = np.zeros(len(rows), dtype=np.int64)

        def record(which, t, part):
            slots = count[rows[which]]
            depths[rows[which], slots] = t[which]
            parts[rows[which], slots] = part if np.ndim(part) == 0 else part[which]
            count[rows[which]] += 1

        def inside(t):
            return self._polarized(p + t[:, None] * d) < 0.0

        if self.closed:
            at_entry = self._polarized(p + near[:, None] * d)
            ahead = near > accuracy
            entered = ahead & (at_entry < 0.0)  # the container's face is the surface
            record(entered, near, side_near)
            traced += entered
            sign = np.where(entered, -1.0, sign)
            starts = ~ahead & (at_entry < close)
            stepped = np.where(starts, accuracy * 5.0, near)
            sign = np.where(starts & inside(stepped), -1.0, sign)
            near = stepped
            record(~ahead & inside(far), far, side_far)
        far = np.minimum(far, BOUND_HUGE)
        near = np.minimum(far, near)
        empty = far - near < accuracy
        last = np.maximum(count[rows] - 1, 0)
        undone = empty & (count[rows] > 0)
        depths[rows[undone], last[undone]] = np.inf  # POV-Ray pops its last one
        count[rows[undone]] -= 1
        start = near.copy()
        on_surface = ~empty & (near < accuracy) & (sign == 1.0)
        if on_surface.any():
            level = np.abs(self._polarized(p + start[:, None] * d))
            moved = on_surface & (level < close)
            start = np.where(moved, accuracy * 5.0, start)
            sign = np.where(moved & inside(start), -1.0, sign)
        searching = ~empty & (traced < self.max_trace)
        while searching.any():
            chosen = np.flatnonzero(searching)
            found, t, turned = self._find_roots(p[chosen], d[chosen], start[chosen],
                                                far[chosen], sign[chosen])
            sign[chosen] = turned
            hit = np.zeros(len(rows), dtype=bool)
            hit[chosen[found]] = True
            record(hit, _scatter(len(rows), chosen, t), SURFACE)
            start[chosen[found]] = t[found] + accuracy * 5.0
            traced[chosen[found]] += 1
            searching = hit & (far - start >= accuracy) & (traced < self.max_trace)
            sign[searching] *= -1.0
        return depths, parts

    def contains(self, point):
        local = self._point_to_object(point)
        if self.box:
            held = np.all((local >= self._lower) & (local <= self._upper), axis=1)
        else:
            offset = self.center - local
            held = np.einsum("ij,ij->i", offset, offset) <= self.radius ** 2
        return held & (self._polarized(local) < 0.0)

    def normal(self, point, part):
        local = self._point_to_object(point)
        normal = np.empty_like(local)
        surface = part == SURFACE
        if surface.any():
            at = local[surface]
            value = function_at(self.function, at, self.settings)
            steps = [function_at(self.function, at + self.accuracy * axis, self.settings) - value
                     for axis in np.eye(3)]
            gradient = np.stack(steps, axis=1)
            flat = ~np.any(gradient != 0.0, axis=1)
            gradient[flat] = (1.0, 0.0, 0.0)
            normal[surface] = gradient
        container = ~surface
        if container.any():
            if self.box:
                normal[container] = take_rows(FACE_NORMALS, part[container].astype(np.int64) - 1)
            else:
                normal[container] = local[container] - self.center
        return self._normal_to_world(normal)


def _scatter(n: int, rows: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``values`` of the ``rows`` among ``n`` (0 elsewhere, and for a value not found)."""
    out = np.zeros(n)
    out[rows] = np.where(np.isfinite(values), values, 0.0)
    return out
