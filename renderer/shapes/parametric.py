"""``parametric { function { X(u, v) } function { Y } function { Z } <u1, v1>, <u2, v2> }``:
POV-Ray 3.7's subdivision (``source/backend/shape/fpmetric.cpp``), over arrays of rays.

POV-Ray does not solve for the surface: it bounds each function over a rectangle of
``(u, v)`` from its values at the corners and ``max_gradient`` (``Interval``, the
values less ``accuracy``, as fpmetric.cpp subtracts it), turns the three bounds into
the depths where the ray passes the box they make, and drops the rectangle where
those depth ranges miss each other, the container's or a nearer hit's.  The others
are halved along their longer side, the lower half first, until a side or the
depth range is shorter than ``accuracy``; the depth where the ray enters the last
axis's range is then a hit, and the nearest is kept with the rectangle's lower
corner.  ``precompute N, x, y, z`` keeps the bounds of the rectangles of the first N
halvings, each (but the last level) the union of its halves' bounds, which the
search uses instead of its own.  Each ray keeps its own stack of rectangles; a step
takes the top of every ray's, and each function is evaluated once for all of them.

The normal is the cross product of the differences of the functions over
``accuracy`` in u and in v at the hit's ``(u, v)``, carried in the hit's ``part``
(each parameter in 32 bits of its range).  A parametric has no inside and one hit
along a ray.
"""
from __future__ import annotations

import numpy as np

from ddrlang.scene import EPSILON
from renderer.patterns.function import function_at
from renderer.patterns.registry import PatternSettings
from renderer.shapes.base import DEPTH_TOLERANCE, ObjectBox, Shape, Transformed, register
from renderer.shapes.box import slab_depths
from renderer.shapes.isosurface import sphere_container_depths

#: fpmetric.cpp's Max_intNumber: the sector numbers stop growing there.
MOST_SECTOR = 10_000_000
#: The steps of a hit's (u, v) in its part: 32 bits for each.
_STEPS = float(2 ** 32 - 1)


def _interval(span, a, b, max_gradient):
    """fpmetric.cpp's Interval: the least and most a function of gradient
    ``max_gradient`` can reach over ``span`` between the end values ``a``, ``b``."""
    offset = np.maximum(max_gradient * (span - np.abs(a - b) / max_gradient) / 2, 0.0)
    return np.minimum(a, b) - offset, np.maximum(a, b) + offset


@register("parametric")
class Parametric(ObjectBox, Transformed, Shape):
    """A parametric surface in its object space."""

    most_hits = 1

    def __init__(self, params, to_world: np.ndarray):
        self._to_world = to_world
        self._set_transform(to_world)
        self.functions = params["functions"]
        self.settings = PatternSettings.of_shape(params)
        self.u_range, self.v_range = params["u_range"], params["v_range"]
        self.accuracy = float(params["accuracy"])
        self.max_gradient = float(params["max_gradient"])
        self.box = params["container"] == "box"
        if self.box:
            self._lower, self._upper = params["corner1"], params["corner2"]
        else:
            self.center, self.radius = params["center"], float(params["radius"])
            self._lower, self._upper = self.center - self.radius, self.center + self.radius
        self.precomputed = self._precompute(int(params["precompute_depth"]),
                                            params["precompute"])

    @classmethod
    def create(cls, params, to_world):
        return cls(params, to_world)

    # ---- the bounds of the functions --------------------------------------------
    def _bounds(self, axis, u_low, u_high, v_low, v_high):
        """Evaluate_Function_Interval_UV of function ``axis`` over the rectangles (its
        four corners in one evaluation)."""
        n = len(u_low)
        corners = np.empty((4 * n, 3))
        corners[:, 0] = np.concatenate([u_low, u_low, u_high, u_high])
        corners[:, 1] = np.concatenate([v_low, v_high, v_low, v_high])
        corners[:, 2] = 0.0
        f00, f01, f10, f11 = np.reshape(function_at(self.functions[axis], corners, self.settings)
                                        - self.accuracy, (4, n))
        min0, max0 = _interval(v_high - v_low, f00, f01, self.max_gradient)
        min1, max1 = _interval(v_high - v_low, f10, f11, self.max_gradient)
        low = _interval(u_high - u_low, min0, min1, self.max_gradient)[0]
        high = _interval(u_high - u_low, max0, max1, self.max_gradient)[1]
        return low, high

    def _precompute(self, depth: int, axes) -> tuple | None:
        """Precompute_Parametric_Values: for each axis (None where not asked), the bounds
        of the rectangles of sectors 1 to ``2^depth - 1`` (a sector's halves are ``2s``
        and ``2s + 1``), the last level evaluated, the others the union of their halves."""
        if depth == 0:
            return None
        size = 1 << depth
        last = 1 << (depth - 1)
        rect = np.zeros((size, 4))  # u_low, u_high, v_low, v_high of each sector
        rect[1] = (*self.u_range, *self.v_range)
        for sector in range(1, last):  # split the longer side, v on a tie of u < v
            u_low, u_high, v_low, v_high = rect[sector]
            lower, upper = rect[sector].copy(), rect[sector].copy()
            if u_high - u_low < v_high - v_low:
                lower[3] = upper[2] = (v_low + v_high) / 2.0
            else:
                lower[1] = upper[0] = (u_low + u_high) / 2.0
            rect[2 * sector], rect[2 * sector + 1] = lower, upper
        tables = []
        for axis, asked in enumerate(axes):
            if not asked:
                tables.append(None)
                continue
            low, high = np.zeros(size), np.zeros(size)
            leaves = np.arange(last, size)
            low[leaves], high[leaves] = self._bounds(axis, *rect[leaves].T)
            for sector in range(last - 1, 0, -1):
                low[sector] = min(low[2 * sector], low[2 * sector + 1])
                high[sector] = max(high[2 * sector], high[2 * sector + 1])
            tables.append((low, high))
        return size, tables

    def _axis_bounds(self, axis, sector, u_low, u_high, v_low, v_high):
        """The bounds of function ``axis`` over the rectangles: precomputed for their
        sectors where there are, else evaluated."""
        tables = self.precomputed
        table = None if tables is None else tables[1][axis]
        if table is None:
            return self._bounds(axis, u_low, u_high, v_low, v_high)
        known = sector < tables[0]
        low, high = np.empty(len(sector)), np.empty(len(sector))
        low[known], high[known] = table[0][sector[known]], table[1][sector[known]]
        if not known.all():
            rest = ~known
            low[rest], high[rest] = self._bounds(axis, u_low[rest], u_high[rest], v_low[rest],
                                                 v_high[rest])
        return low, high

    # ---- the search ---------------------------------------------------------------
    def _container(self, origin, direction, p, d):
        """The depths (along the world ray) where it enters and leaves the container,
        and which rays meet it."""
        if self.box:
            near, far, _, _, miss = slab_depths(p, d, self._lower, self._upper)
            return near, far, ~miss & (far >= DEPTH_TOLERANCE)
        return sphere_container_depths(p, d, self.center, self.radius)

    def _search(self, p, d, depth1, depth2):
        """All_Intersections' subdivision for each ray: the nearest depth (``inf``
        where none) and the (u, v) of its rectangle's lower corner."""
        n = len(p)
        accuracy = self.accuracy
        # a rectangle is halved until its longer side is shorter than the accuracy: the
        # stack holds at most one rectangle per halving, and one more
        levels = 2 + sum(int(np.ceil(np.log2(max((high - low) / accuracy, 1.0))))
                         for low, high in (self.u_range, self.v_range))
        stack = np.zeros((n, levels, 4))  # u_low, u_high, v_low, v_high
        sectors = np.zeros((n, levels), dtype=np.int64)
        stack[:, 0] = (*self.u_range, *self.v_range)
        sectors[:, 0] = 1
        top = np.zeros(n, dtype=np.int64)
        result = np.full(n, np.inf)
        uv = np.zeros((n, 2))
        rows = np.arange(n)
        parallel = np.abs(d) < EPSILON
        while rows.size:
            at = top[rows]
            u_low, u_high, v_low, v_high = stack[rows, at].T
            sector = sectors[rows, at]
            length = u_high - u_low
            split_v = v_high - v_low > length
            length = np.where(split_v, v_high - v_low, length)
            # the three axes' bounds for every rectangle (fpmetric.cpp stops at the
            # first axis that drops it: the same rectangles are dropped)
            low, high = np.empty((3, len(rows))), np.empty((3, len(rows)))
            for axis in range(3):
                low[axis], high[axis] = self._axis_bounds(axis, sector, u_low, u_high, v_low,
                                                          v_high)
            start, step, flat = p[rows].T, d[rows].T, parallel[rows].T
            with np.errstate(divide="ignore", invalid="ignore"):
                first, second = (high - start) / step, (low - start) / step
            enter, leave = np.minimum(first, second), np.maximum(first, second)
            moving = ~flat
            dead = flat & ((high < start) | (low > start))
            dead |= moving & ((enter > depth2[rows]) | (leave < depth1[rows]) |
                              (enter > result[rows]))
            for axis in range(1, 3):  # each axis's depths must overlap the earlier ones'
                for other in range(axis):
                    dead[axis] |= moving[axis] & moving[other] & (
                        (enter[axis] > leave[other]) | (leave[axis] < enter[other]))
            alive = ~dead.any(axis=0)
            # TPotRes: the entry depth of the last axis the ray is not parallel to
            potential = np.where(moving[2], enter[2], np.where(moving[1], enter[1], enter[0]))
            # an axis the ray is parallel to has no depths (inf - inf): it does not count
            t_length = np.subtract(leave, enter, out=np.zeros_like(leave), where=moving).max(axis=0)
            length = np.minimum(length, t_length)
            leaf = alive & (length < accuracy)
            found = leaf & (result[rows] > potential) & (potential > depth1[rows])
            result[rows[found]] = potential[found]
            uv[rows[found]] = np.column_stack([u_low[found], v_low[found]])
            top[rows[~alive | leaf]] -= 1
            halve = np.flatnonzero(alive & ~leaf)
            if halve.size:
                r, at = rows[halve], top[rows[halve]]
                doubled = np.minimum(sectors[r, at] * 2, MOST_SECTOR)
                sectors[r, at + 1] = doubled
                sectors[r, at] = doubled + 1
                rect = stack[r, at].copy()
                v_split = split_v[halve]
                middle = np.where(v_split, (rect[:, 3] + rect[:, 2]) / 2.0,
                                  (rect[:, 1] + rect[:, 0]) / 2.0)
                lower, upper = rect.copy(), rect.copy()
                lower[:, 1] = np.where(v_split, lower[:, 1], middle)
                lower[:, 3] = np.where(v_split, middle, lower[:, 3])
                upper[:, 0] = np.where(v_split, upper[:, 0], middle)
                upper[:, 2] = np.where(v_split, middle, upper[:, 2])
                stack[r, at] = upper
                stack[r, at + 1] = lower
                top[r] = at + 1
            rows = rows[top[rows] >= 0]
        return result, uv

    def intersect(self, origin, direction, t_min, through=None):
        p, d = self._ray_to_object(origin, direction)
        n = len(p)
        t = np.full(n, np.inf)
        part = np.zeros(n, dtype=np.int64)
        depth1, depth2, meets = self._container(origin, direction, p, d)
        depth1 = np.where(depth1 == depth2, 0.0, depth1) + 4 * self.accuracy
        rows = np.flatnonzero(meets & (depth1 <= depth2))
        if not rows.size:
            return t, part
        result, uv = self._search(p[rows], d[rows], depth1[rows], depth2[rows])
        hit = (result < depth2[rows]) & (result > (t_min[rows] if np.ndim(t_min) else t_min))
        t[rows[hit]] = result[hit]
        part[rows[hit]] = self._uv_part(uv[hit])
        return t, part

    def _uv_part(self, uv: np.ndarray) -> np.ndarray:
        """Each (u, v) in 32 bits of its range, as one int64."""
        steps = []
        for column, (low, high) in enumerate((self.u_range, self.v_range)):
            span = high - low
            share = (uv[:, column] - low) / span if span > 0.0 else np.zeros(len(uv))
            steps.append(np.rint(np.clip(share, 0.0, 1.0) * _STEPS).astype(np.int64))
        return (steps[0] << 32) | steps[1]

    def _part_uv(self, part: np.ndarray) -> np.ndarray:
        """The (u, v) a part carries (:meth:`_uv_part`)."""
        part = np.asarray(part, dtype=np.int64)
        shares = ((part >> 32) & 0xFFFFFFFF, part & 0xFFFFFFFF)
        return np.column_stack([low + (high - low) * (share / _STEPS) for share, (low, high)
                                in zip(shares, (self.u_range, self.v_range))])

    def normal(self, point, part):
        uv = self._part_uv(part)
        zeros = np.zeros(len(uv))

        def values(u, v):
            where = np.column_stack([u, v, zeros])
            return np.column_stack([function_at(f, where, self.settings) for f in self.functions])

        here = values(uv[:, 0], uv[:, 1])
        along_u = values(uv[:, 0] + self.accuracy, uv[:, 1]) - here
        along_v = values(uv[:, 0], uv[:, 1] + self.accuracy) - here
        normal = np.cross(along_u, along_v)
        normal[~np.any(normal != 0.0, axis=1)] = (1.0, 0.0, 0.0)  # POV-Ray's would be NaN
        return self._normal_to_world(normal)

    def contains(self, point):
        return np.zeros(len(point), dtype=bool)  # Parametric::Inside
