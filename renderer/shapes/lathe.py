"""``lathe { [linear|quadratic|cubic|bezier]_spline N, <r, h>, ... }`` (POV-Ray's lathe.cpp).

Each segment of the spline is a cubic ``(x(w), y(w))``, ``0 <= w <= 1`` (A, B, C, D
as Compute_Lathe makes them); a ray meets the surface it sweeps about the y
axis where ``x(w)^2 = |p + t d|_xz^2`` and ``y(w) = p_y + t d_y``: lathe.cpp's
polynomial in ``w`` of degree 2, 4 or 6, solved by Solve_Polynomial
(renderer.shapes.roots).  Its inside counts the crossings of the curve at the
point's height outside the point's radius, as Lathe::Inside does.
"""
from __future__ import annotations

import numpy as np

from ddrlang.scene import EPSILON
from renderer.shapes.base import register
from renderer.shapes.revolved import Revolved
from renderer.shapes.roots import quadratic_roots, solve_polynomial


def spline_segments(spline: str, points: np.ndarray) -> np.ndarray:
    """``(s, 4, 2)``: each segment's A, B, C, D (x and y), as Compute_Lathe makes them."""
    p = points
    if spline == "linear":
        return np.array([[0 * p[i], 0 * p[i], p[i + 1] - p[i], p[i]] for i in range(len(p) - 1)])
    if spline == "quadratic":
        return np.array([[0 * p[i], 0.5 * p[i] - p[i + 1] + 0.5 * p[i + 2],
                          -0.5 * p[i] + 0.5 * p[i + 2], p[i + 1]] for i in range(len(p) - 2)])
    if spline == "cubic":
        return np.array([[-0.5 * p[i] + 1.5 * p[i + 1] - 1.5 * p[i + 2] + 0.5 * p[i + 3],
                          p[i] - 2.5 * p[i + 1] + 2.0 * p[i + 2] - 0.5 * p[i + 3],
                          -0.5 * p[i] + 0.5 * p[i + 2], p[i + 1]] for i in range(len(p) - 3)])
    return np.array([[p[i + 3] - 3.0 * p[i + 2] + 3.0 * p[i + 1] - p[i],
                      3.0 * p[i + 2] - 6.0 * p[i + 1] + 3.0 * p[i], 3.0 * p[i + 1] - 3.0 * p[i],
                      p[i]] for i in range(0, len(p), 4)])


def _cubic(coefficients: np.ndarray, w: np.ndarray) -> np.ndarray:
    a, b, c, d = coefficients
    return w * (w * (w * a + b) + c) + d


def segment_bounds(spline: str, points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """``(s, 2, 2)``: each segment's (lowest, highest) radius and height, as
    Compute_Lathe bounds it: the ends, the extremes between them (quadratic and cubic
    splines), all four control points (bezier)."""
    bounds = []
    for index, abcd in enumerate(segments):
        if spline == "bezier":
            samples = points[4 * index:4 * index + 4]
        else:
            start = {"linear": index, "quadratic": index + 1, "cubic": index + 1}[spline]
            samples = [points[start], points[start + 1]]
            if spline != "linear":
                for axis in range(2):
                    a, b, c, _ = abcd[:, axis]
                    roots = solve_polynomial(np.array([[3.0 * a, 2.0 * b, c]]))[0]
                    for w in roots[(roots >= 0.0) & (roots <= 1.0)]:
                        samples.append(_cubic(abcd, w))
        samples = np.array(samples)
        bounds.append([samples.min(axis=0), samples.max(axis=0)])
    return np.array(bounds).transpose(0, 2, 1)  # (segment, axis, low/high)


@register("lathe")
class Lathe(Revolved):
    """The spline's segments turned about the y axis of the lathe's space."""

    def __init__(self, spline: str, points: np.ndarray, to_world: np.ndarray):
        self._to_world = to_world
        self._set_transform(to_world)
        self.spline = spline
        self.segments = spline_segments(spline, np.asarray(points, dtype=np.float64))
        self.segment_box = segment_bounds(spline, points, self.segments)
        self.radius = (self.segment_box[:, 0, 0].min(), self.segment_box[:, 0, 1].max())
        self.height = (self.segment_box[:, 1, 0].min(), self.segment_box[:, 1, 1].max())
        self.most_hits = 6 * len(self.segments)
        reach = self.radius[1]
        self._lower = np.array([-reach, self.height[0], -reach])
        self._upper = np.array([reach, self.height[1], reach])

    @classmethod
    def create(cls, params, to_world):
        return cls(params["spline"], params["points"], to_world)

    def _sweep_polynomial(self, abcd, p, d, r, m, dy2):
        """``(n, 7)``: lathe.cpp's polynomial in ``w`` of one segment on each ray,
        ``x(w)^2 d_y^2 = |(p + t d)_xz|^2 d_y^2`` with ``t = (y(w) - p_y) / d_y``,
        highest power first (zeros above the spline's degree)."""
        (ax, ay), (bx, by), (cx, cy), (dx, dy_) = abcd
        h = dy_ - p[:, 1]
        return np.stack([
            ay * ay * r - ax * ax * dy2,
            2.0 * (ay * by * r - ax * bx * dy2),
            (2.0 * ay * cy + by * by) * r - (2.0 * ax * cx + bx * bx) * dy2,
            2.0 * ((ay * dy_ + by * cy - ay * p[:, 1]) * r + ay * d[:, 1] * m
                   - (ax * dx + bx * cx) * dy2),
            (2.0 * by * h + cy * cy) * r + 2.0 * by * d[:, 1] * m - (2.0 * bx * dx + cx * cx) * dy2,
            2.0 * (cy * (h * r + d[:, 1] * m) - cx * dx * dy2),
            h * (h * r + 2.0 * d[:, 1] * m) + dy2 * (p[:, 0] ** 2 + p[:, 2] ** 2 - dx * dx),
        ], axis=1)

    def _segment_hits(self, index, p, d, length):
        abcd = self.segments[index]
        degree = {"linear": 2, "quadratic": 4}.get(self.spline, 6)
        r = d[:, 0] ** 2 + d[:, 2] ** 2
        m = d[:, 0] * p[:, 0] + d[:, 2] * p[:, 2]
        dy2 = d[:, 1] ** 2
        coefficients = self._sweep_polynomial(abcd, p, d, r, m, dy2)[:, 6 - degree:]
        level = np.abs(d[:, 1]) <= EPSILON
        if degree > 2 and level.any():
            # a level ray's polynomial is r (y(w) - p_y)^2, whose double roots the
            # eigenvalues lose where POV-Ray's Sturm sequences find them: solve
            # y(w) = p_y itself (lathe.cpp then meets the circle each root turns in)
            height = np.zeros((int(level.sum()), degree + 1))
            height[:, -4:] = abcd[:, 1]
            height[:, -1] -= p[level, 1]
            coefficients[level] = height
        return self._depths(abcd, p, d, length, r, m, solve_polynomial(coefficients))

    @staticmethod
    def _depths(abcd, p, d, length, r, m, w):
        """World depths of the curve points ``w`` on each ray, and which count (``w`` in
        [0, 1]): where the ray reaches the point's height, or, for a level ray, both
        crossings of the circle the point turns in (lathe.cpp's two cases).  Columns:
        one per root for rays that climb, two per root for level rays."""
        k = w.shape[1]
        on_curve = (w >= 0.0) & (w <= 1.0)
        depth = np.full((len(p), 3 * k), np.nan)
        steep = np.abs(d[:, 1]) > EPSILON
        rise = _cubic(abcd[:, 1], w) - p[:, 1:2]
        depth[steep, :k] = (rise / (d[:, 1:2] * length[:, None]))[steep]
        level = np.flatnonzero(~steep)
        if level.size:
            radius = _cubic(abcd[:, 0], w[level])
            offset = p[level, 0] ** 2 + p[level, 2] ** 2
            for j in range(k):
                roots = quadratic_roots(r[level], 2.0 * m[level], offset - radius[:, j] ** 2)
                depth[level, k + 2 * j:k + 2 * j + 2] = roots / length[level, None]
        return depth, np.concatenate([on_curve, np.repeat(on_curve, 2, axis=1)], axis=1)

    def _on_curve(self, local: np.ndarray, part: np.ndarray) -> np.ndarray:
        """The curve's parameter ``w`` at object-space points of segments ``part``: of
        the ``w`` in [0, 1] where the curve meets the point's radius or height, the
        one whose curve point is nearest the point's (r, y)."""
        abcd = self.segments[part]  # (n, 4, 2)
        r = np.sqrt(local[:, 0] ** 2 + local[:, 2] ** 2)
        target = np.column_stack([r, local[:, 1]])
        candidates = []
        for axis in range(2):
            equation = abcd[:, :, axis].copy()
            equation[:, 3] -= target[:, axis]
            candidates.append(solve_polynomial(equation))
        w = np.clip(np.concatenate(candidates, axis=1), 0.0, 1.0)
        with np.errstate(invalid="ignore"):
            gap = sum((w * (w * (w * abcd[:, 0, k, None] + abcd[:, 1, k, None])
                            + abcd[:, 2, k, None]) + abcd[:, 3, k, None] - target[:, k, None]) ** 2
                      for k in range(2))
        gap = np.where(np.isnan(gap), np.inf, gap)
        return w[np.arange(len(w)), np.argmin(gap, axis=1)]

    def normal(self, point, part):
        local = self._point_to_object(point)
        w = self._on_curve(local, part)
        a, b, c, _ = (self.segments[part, k] for k in range(4))
        slope = w[:, None] * (3.0 * a * w[:, None] + 2.0 * b) + c  # (dx/dw, dy/dw)
        r2 = local[:, 0] ** 2 + local[:, 2] ** 2
        r = np.sqrt(r2)
        n = np.column_stack([slope[:, 1] * local[:, 0], -slope[:, 0] * r,
                             slope[:, 1] * local[:, 2]])
        n[r2 <= EPSILON] = (0.0, 1.0, 0.0)
        return self._normal_to_world(n)

    def contains(self, point):
        local = self._point_to_object(point)
        y = local[:, 1]
        r = np.sqrt(local[:, 0] ** 2 + local[:, 2] ** 2)
        crossings = np.zeros(len(local), dtype=np.int64)
        within = ((y >= self.height[0]) & (y <= self.height[1])
                  & (r >= self.radius[0]) & (r <= self.radius[1]))
        for index, abcd in enumerate(self.segments):
            low, high = self.segment_box[index, 1]
            rows = np.flatnonzero(within & (y >= low - EPSILON) & (y <= high + EPSILON))
            if rows.size == 0:
                continue
            equation = np.tile(abcd[:, 1], (rows.size, 1))
            equation[:, 3] -= y[rows]
            w = solve_polynomial(equation)
            with np.errstate(invalid="ignore"):
                outside = (w >= 0.0) & (w <= 1.0) & (_cubic(abcd[:, 0], w) - r[rows, None] >= 0.0)
            crossings[rows] += outside.sum(axis=1)
        return crossings % 2 == 1
