"""``sor { N, <r, h>, ... [open] }`` (POV-Ray's sor.cpp).

Each of the N - 3 segments is the cubic ``r^2 = A y^3 + B y^2 + C y + D`` through
its two middle points with the slopes its neighbours give (Compute_Sor's 4x4
system); a ray meets it where a cubic in ``t`` vanishes at a height within the
segment.  Unless ``open``, discs close the base and the cap.
"""
from __future__ import annotations

import numpy as np

from ddrlang.scene import EPSILON
from renderer.shapes.base import register
from renderer.shapes.revolved import REVOLVED_DEPTH_TOLERANCE, Revolved
from renderer.shapes.roots import solve_polynomial


def sor_segments(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Compute_Sor: each segment's ``(A, B, C, D)`` (``(s, 4)``, coefficients below
    EPSILON made 0) and its ``(low, high)`` radius and height (``(s, 2, 2)``)."""
    coefficients, boxes = [], []
    for i in range(len(points) - 3):
        (x0, y0), (x1, y1), (x2, y2), (x3, y3) = points[i:i + 4]
        slope1 = 2.0 * x1 * (x2 - x0) / (y2 - y0)
        slope2 = 2.0 * x2 * (x3 - x1) / (y3 - y1)
        system = np.array([[y1 ** 3, y1 ** 2, y1, 1.0], [y2 ** 3, y2 ** 2, y2, 1.0],
                           [3.0 * y1 ** 2, 2.0 * y1, 1.0, 0.0],
                           [3.0 * y2 ** 2, 2.0 * y2, 1.0, 0.0]])
        abcd = np.linalg.solve(system, [x1 * x1, x2 * x2, slope1, slope2])
        abcd[np.abs(abcd) < EPSILON] = 0.0
        radii = [x1, x2]
        a, b, c, d = abcd
        for y in solve_polynomial(np.array([[3.0 * a, 2.0 * b, c]]))[0]:
            if y1 <= y <= y2:
                value = y * (y * (y * a + b) + c) + d
                if value >= 0.0:
                    radii.append(np.sqrt(value))
        coefficients.append(abcd)
        boxes.append([[min(radii), max(radii)], [y1, y2]])
    return np.array(coefficients), np.array(boxes)


@register("sor")
class Sor(Revolved):
    """The segments turned about the y axis of the sor's space; parts: segment
    ``i`` is ``i``, the base disc ``s``, the cap disc ``s + 1``."""

    def __init__(self, points: np.ndarray, is_open: bool, to_world: np.ndarray):
        self._to_world = to_world
        self._set_transform(to_world)
        self.coefficients, self.segment_box = sor_segments(np.asarray(points, dtype=np.float64))
        self.closed = not is_open
        self.radius = self.segment_box[:, 0, 1].max()
        self.height = (self.segment_box[:, 1, 0].min(), self.segment_box[:, 1, 1].max())
        self.base_radius2 = max(self._radius2(0, self.segment_box[0, 1, 0]), 0.0)
        self.cap_radius2 = max(self._radius2(-1, self.segment_box[-1, 1, 1]), 0.0)
        self.most_hits = 3 * len(self.coefficients) + 2
        self._lower = np.array([-self.radius, self.height[0], -self.radius])
        self._upper = np.array([self.radius, self.height[1], self.radius])

    def _radius2(self, segment, y):
        a, b, c, d = self.coefficients[segment].T
        return y * (y * (y * a + b) + c) + d

    @classmethod
    def create(cls, params, to_world):
        return cls(params["points"], params["open"], to_world)

    def _cap_hits(self, p, d, length):
        if not self.closed:
            return
        steep = np.flatnonzero(np.abs(d[:, 1]) > EPSILON)
        segments = len(self.coefficients)
        for which, height, radius2 in ((segments, self.height[0], self.base_radius2),
                                       (segments + 1, self.height[1], self.cap_radius2)):
            if radius2 <= REVOLVED_DEPTH_TOLERANCE:  # sor.cpp's test: no disc that small
                continue
            k = (height - p[steep, 1]) / d[steep, 1]
            u = p[steep, 0] + k * d[steep, 0]
            v = p[steep, 2] + k * d[steep, 2]
            inside = u * u + v * v <= radius2
            yield steep[inside], k[inside] / length[steep[inside]], which

    def _segment_hits(self, index, p, d, length):
        a, b, c, e = self.coefficients[index]
        low, high = self.segment_box[index, 1]
        py, dy = p[:, 1], d[:, 1]
        across = d[:, 0] ** 2 + d[:, 2] ** 2
        cubic = np.column_stack([
            a * dy ** 3,
            dy * dy * (3.0 * a * py + b) - across,
            dy * (py * (3.0 * a * py + 2.0 * b) + c) - 2.0 * (p[:, 0] * d[:, 0] + p[:, 2] * d[:, 2]),
            py * (py * (a * py + b) + c) + e - p[:, 0] ** 2 - p[:, 2] ** 2])
        k = solve_polynomial(cubic)
        height = py[:, None] + k * dy[:, None]
        return k / length[:, None], (height >= low) & (height <= high)

    def normal(self, point, part):
        local = self._point_to_object(point)
        segments = len(self.coefficients)
        a, b, c, _ = self.coefficients[np.minimum(part, segments - 1)].T
        y = local[:, 1]
        n = np.column_stack([local[:, 0], -0.5 * (y * (3.0 * a * y + 2.0 * b) + c), local[:, 2]])
        n[part == segments] = (0.0, -1.0, 0.0)
        n[part == segments + 1] = (0.0, 1.0, 0.0)
        return self._normal_to_world(n)

    def contains(self, point):
        local = self._point_to_object(point)
        y = local[:, 1]
        r2 = local[:, 0] ** 2 + local[:, 2] ** 2
        within = (y >= self.height[0]) & (y <= self.height[1]) & (r2 <= self.radius ** 2)
        # Sor::Inside: the first segment whose heights hold the point decides
        heights = self.segment_box[:, 1]
        holds = (y[:, None] >= heights[:, 0]) & (y[:, None] <= heights[:, 1])
        segment = np.argmax(holds, axis=1)
        found = within & holds.any(axis=1)
        return found & (r2 <= self._radius2(segment, y))
