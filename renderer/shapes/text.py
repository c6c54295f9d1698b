"""``text { ttf ... }`` (POV-Ray's truetype.cpp): glyph outlines swept along z.

ddrlang.fonts lays the glyphs out (em units, x and y); each glyph is a solid
from z = 0 to the thickness, its walls the outline's straight and quadratic
segments, its faces the planes z = 0 and z = thickness where the point is
inside the glyph.  As ``GlyphIntersect`` does: a wall is met where the ray's
projection crosses the segment, a quadratic's parameter from truetype.cpp's
own ``solve_quad`` (no root for a discriminant below 1e-10); depths beyond
1e-6 count.  The inside is ``Inside_Glyph``'s: the parity of the crossings of
a ray along +x over all of the glyph's contours, with its rules at segment
ends; the text is the union of its glyphs.

The hit's ``part`` is 0 for the face z = 0, 1 for the face z = thickness, and
for a wall ``2 + segment * 2^31 + round(s * 2^30)``: a quadratic's normal
needs its parameter ``s``, kept to 1e-9.
"""
from __future__ import annotations

import numpy as np

from renderer.shapes.base import EPSILON, Shape, Transformed, box_corners, register
from renderer.vectors import take_rows

#: truetype.cpp's TTF_Tolerance (the least depth of a hit) and COEFF_LIMIT.
TTF_TOLERANCE = 1e-6
COEFF_LIMIT = 1e-20
_SEGMENT = 2 ** 31
_FRACTION = 2 ** 30
#: Point-segment pairs computed at once (memory: about 500 bytes each).
_PAIRS = 100_000


def _chunks(rows: np.ndarray, width: int):
    """``rows`` in pieces of at most ``_PAIRS / width`` (pairs with ``width`` segments)."""
    step = max(1, _PAIRS // max(1, width))
    for start in range(0, rows.size, step):
        yield rows[start:start + step]


def solve_quad(a, b, c):
    """``(..., 2)`` roots in [0, 1] (nan for none) of ``a s^2 + b s + c``, as
    truetype.cpp's ``solve_quad`` finds them."""
    with np.errstate(all="ignore"):
        flat = np.abs(a) < COEFF_LIMIT
        single = np.where(np.abs(b) < COEFF_LIMIT, np.nan, -c / b)
        d = b * b - 4.0 * a * c
        root = np.sqrt(np.where(d < EPSILON, np.nan, d))
        first = np.where(flat, single, (-b + root) / (2.0 * a))
        second = np.where(flat, np.nan, (-b - root) / (2.0 * a))
        roots = np.stack([first, second], axis=-1)
        return np.where((roots >= 0.0) & (roots <= 1.0), roots, np.nan)


@register("text")
class Text(Transformed, Shape):
    """The text in its own space: the glyphs in x-y, from z = 0 to the thickness."""

    def __init__(self, params, to_world: np.ndarray):
        self._to_world = to_world
        self._set_transform(to_world)
        self.depth = float(params["thickness"])
        start, control, end = (np.asarray(params[k], dtype=np.float64)
                               for k in ("starts", "controls", "ends"))
        self._line = np.asarray(params["lines"], dtype=bool)
        self._start, self._control, self._end = start, control, end
        # a quadratic as s^2 q2 + s q1 + q0 (truetype.cpp's xt2, xt1, xt0)
        self._q2 = start - 2.0 * control + end
        self._q1 = 2.0 * (control - start)
        owner = np.asarray(params["glyph"], dtype=np.int64)
        boxes = np.asarray(params["boxes"], dtype=np.float64).reshape(-1, 4)
        # each glyph's segments and its box in x-y (a glyph with none has no surface)
        self._glyphs = [(np.flatnonzero(owner == k), boxes[k]) for k in range(len(boxes))
                        if np.any(owner == k)]
        self.most_hits = 2 * len(owner) + 2 * len(self._glyphs)
        self._boxes = np.array([box for _, box in self._glyphs]).reshape(-1, 4)

    @classmethod
    def create(cls, params, to_world):
        return cls(params, to_world)

    def bounds(self):
        if not self._glyphs:
            return None
        corners = np.concatenate([box_corners(self._to_world,
                                              np.array([b[0], b[1], -TTF_TOLERANCE]),
                                              np.array([b[2], b[3], self.depth + TTF_TOLERANCE]))
                                  for b in self._boxes])
        return corners.min(axis=0), corners.max(axis=0)

    def bounding_sphere(self):
        box = self.bounds()
        if box is None:  # no glyph has an outline: nothing to hit
            return np.zeros(3), 0.0
        lower, upper = box
        return 0.5 * (lower + upper), float(0.5 * np.linalg.norm(upper - lower))

    # ---- the outline -------------------------------------------------------------
    def inside_glyphs(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """(n,) bool: whether points of the x-y plane are inside some glyph."""
        inside = np.zeros(len(x), dtype=bool)
        for segments, box in self._glyphs:
            rows = np.flatnonzero((x >= box[0]) & (x <= box[2]) & (y >= box[1]) & (y <= box[3])
                                  & ~inside)
            for chunk in _chunks(rows, len(segments)):
                inside[chunk] = self._odd_crossings(x[chunk], y[chunk], segments)
        return inside

    def _odd_crossings(self, x, y, segments):
        """Inside_Glyph for one glyph: the parity of the crossings of the rays from
        the points along +x with its segments."""
        x, y = x[:, None], y[:, None]
        x0, y0 = self._start[segments, 0], self._start[segments, 1]
        x1, y1 = self._control[segments, 0], self._control[segments, 1]
        x2, y2 = self._end[segments, 0], self._end[segments, 1]
        line = self._line[segments]
        # straight segments: from (x0, y0) to (x2, y2)
        with np.errstate(all="ignore"):
            spans = (y0 != y2) & ((y0 < y) != (y2 < y))
            right0, right2 = x0 > x, x2 > x
            slope = (y2 - y0) / (x2 - x0)
            beyond = ((y2 - y) - slope * (x2 - x)) / slope < EPSILON
            line_crossings = spans & ((right0 & right2) | ((right0 != right2) & beyond))
        count = np.where(line, line_crossings, 0).sum(axis=1)
        quadratic = np.flatnonzero(~line)
        if quadratic.size:
            qy0, qy1, qy2 = y0[quadratic], y1[quadratic], y2[quadratic]
            apart = ~(((qy0 < y) & (qy1 < y) & (qy2 < y)) | ((qy0 > y) & (qy1 > y) & (qy2 > y)))
            s = solve_quad(np.broadcast_to(self._q2[segments[quadratic], 1], apart.shape),
                           np.broadcast_to(self._q1[segments[quadratic], 1], apart.shape),
                           qy0 - y)
            yy = y[..., None]
            near_start = s <= EPSILON
            near_end = ~near_start & (s >= 1.0 - EPSILON)
            qy0, qy1, qy2 = qy0[:, None], qy1[:, None], qy2[:, None]
            drop_start = ((yy <= qy0) & (yy < qy1)) | ((yy >= qy0) & (yy > qy1))
            drop_end = ((yy < qy2) & (yy < qy1)) | ((yy > qy2) & (yy > qy1))
            keep = ~(near_start & drop_start) & ~(near_end & drop_end) & apart[..., None]
            xs = ((self._q2[segments[quadratic], 0][:, None] * s
                   + self._q1[segments[quadratic], 0][:, None]) * s
                  + x0[quadratic][:, None])
            with np.errstate(invalid="ignore"):
                count += (keep & (xs > x[..., None])).sum(axis=(1, 2))
        return (count & 1).astype(bool)

    # ---- rays ------------------------------------------------------------------
    def intersect(self, origin, direction, t_min, through=None):
        n = len(origin)
        t = np.full(n, np.inf)
        part = np.zeros(n, dtype=np.int64)
        if not self._glyphs or n == 0:
            return t, part
        p, d = self._ray_to_object(origin, direction)
        floor = np.maximum(np.broadcast_to(np.asarray(t_min, dtype=np.float64), (n,)),
                           TTF_TOLERANCE)
        self._faces(p, d, floor, t, part)
        walls = (np.abs(d[:, 0]) >= EPSILON) | (np.abs(d[:, 1]) >= EPSILON)
        with np.errstate(all="ignore"):
            # where the ray is between the faces: only there can it meet a wall
            z_near = np.where(np.abs(d[:, 2]) > 0.0, -p[:, 2] / d[:, 2], -np.inf)
            z_far = np.where(np.abs(d[:, 2]) > 0.0, (self.depth - p[:, 2]) / d[:, 2], np.inf)
            enter, leave = np.minimum(z_near, z_far), np.maximum(z_near, z_far)
            level = (p[:, 2] >= 0.0) & (p[:, 2] <= self.depth)
            enter = np.where(d[:, 2] == 0.0, np.where(level, -np.inf, np.inf), enter)
            leave = np.where(d[:, 2] == 0.0, np.where(level, np.inf, -np.inf), leave)
        for segments, box in self._glyphs:
            with np.errstate(all="ignore"):
                near, far = enter.copy(), leave.copy()
                for axis, low, high in ((0, box[0], box[2]), (1, box[1], box[3])):
                    a = (low - p[:, axis]) / d[:, axis]
                    b = (high - p[:, axis]) / d[:, axis]
                    still = d[:, axis] == 0.0
                    inside = (p[:, axis] >= low) & (p[:, axis] <= high)
                    a = np.where(still, np.where(inside, -np.inf, np.inf), a)
                    b = np.where(still, np.where(inside, np.inf, -np.inf), b)
                    near = np.maximum(near, np.minimum(a, b))
                    far = np.minimum(far, np.maximum(a, b))
            margin = 1e-9 * (1.0 + np.abs(far))
            rows = np.flatnonzero(walls & (near <= far + margin) & (far + margin > floor)
                                  & (near - margin < t))
            for chunk in _chunks(rows, len(segments)):
                self._walls(take_rows(p, chunk), take_rows(d, chunk), floor[chunk], chunk,
                            segments, t, part)
        return t, part

    def _faces(self, p, d, floor, t, part):
        """GetZeroOneHits: the faces z = 0 and z = thickness where inside a glyph."""
        rows = np.flatnonzero(np.abs(d[:, 2]) >= EPSILON)
        start = -p[rows, 2] / d[rows, 2]
        for which, depth in ((0, start), (1, start + self.depth / d[rows, 2])):
            keep = (depth > floor[rows]) & (depth < t[rows])
            chosen, depth = rows[keep], depth[keep]
            x = p[chosen, 0] + depth * d[chosen, 0]
            y = p[chosen, 1] + depth * d[chosen, 1]
            hit = self.inside_glyphs(x, y)
            t[chosen[hit]] = depth[hit]
            part[chosen[hit]] = which

    def _walls(self, p, d, floor, rows, segments, t, part):
        """The nearest wall of one glyph's segments along each of the rays ``rows``."""
        px, py, pz = p[:, 0:1], p[:, 1:2], p[:, 2:3]
        dx, dy, dz = d[:, 0:1], d[:, 1:2], d[:, 2:3]
        by_x = np.abs(dx) >= EPSILON
        x0, y0 = self._start[segments, 0], self._start[segments, 1]
        line = self._line[segments]
        with np.errstate(all="ignore"):
            # straight segments
            run_x, run_y = self._end[segments, 0] - x0, self._end[segments, 1] - y0
            across = run_y * dx - run_x * dy
            s_line = (dx * (py - y0) - dy * (px - x0)) / across
            s_line = np.where((np.abs(across) >= EPSILON) & (s_line >= 0.0) & (s_line <= 1.0)
                              & line, s_line, np.nan)
            # quadratics: a x(s) + b y(s) + c = 0 with a = Dy, b = -Dx
            q2, q1 = self._q2[segments], self._q1[segments]
            s_quad = solve_quad(dy * q2[:, 0] - dx * q2[:, 1], dy * q1[:, 0] - dx * q1[:, 1],
                                dy * x0 - dx * y0 + (py * dx - px * dy))
            s_quad = np.where(line[:, None], np.nan, s_quad)
            s = np.concatenate([s_line[..., None], s_quad], axis=2)  # (k, m, 3)
            sx = (q2[:, 0][:, None] * s + q1[:, 0][:, None]) * s + x0[:, None]
            sy = (q2[:, 1][:, None] * s + q1[:, 1][:, None]) * s + y0[:, None]
            depth = np.where(by_x[..., None], (sx - px[..., None]) / dx[..., None],
                             (sy - py[..., None]) / dy[..., None])
            z = pz[..., None] + depth * dz[..., None]
            good = (z >= 0.0) & (z <= self.depth) & (depth > floor[:, None, None])
        depth = np.where(good, depth, np.inf).reshape(len(rows), -1)
        best = np.argmin(depth, axis=1)
        nearest = depth[np.arange(len(rows)), best]
        closer = nearest < t[rows]
        segment = segments[best[closer] // 3]
        fraction = s.reshape(len(rows), -1)[np.flatnonzero(closer), best[closer]]
        t[rows[closer]] = nearest[closer]
        part[rows[closer]] = 2 + segment * _SEGMENT + np.rint(fraction * _FRACTION).astype(np.int64)

    def normal(self, point, part):
        normal = np.zeros((len(point), 3))
        normal[part == 0, 2] = -1.0
        normal[part == 1, 2] = 1.0
        wall = np.flatnonzero(part >= 2)
        if wall.size:
            segment, fraction = np.divmod(part[wall] - 2, _SEGMENT)
            s = (fraction / _FRACTION)[:, None]
            line = self._line[segment]
            run = self._end[segment] - self._start[segment]
            tangent = np.where(line[:, None], run, 2.0 * self._q2[segment] * s + self._q1[segment])
            # TrueType::Intersect's (d1, -d0) to the contour's direction: inwards on a
            # font's clockwise outlines, as trace() gives it
            normal[wall, 0] = tangent[:, 1]
            normal[wall, 1] = -tangent[:, 0]
        return self._normal_to_world(normal)

    def contains(self, point):
        local = self._point_to_object(point)
        inside = np.zeros(len(point), dtype=bool)
        rows = np.flatnonzero((local[:, 2] >= 0.0) & (local[:, 2] <= self.depth))
        inside[rows] = self.inside_glyphs(local[rows, 0], local[rows, 1])
        return inside
