"""What the lathe and the sor share: a curve turned about the y axis, cut into
segments that each sit in a bounding "thick cylinder" (radius ``r1..r2``, height
``h1..h2``), through which POV-Ray's bcyl.cpp lets a ray reach a segment, and
the search of the segments for a ray's nearest hit."""
from __future__ import annotations

import numpy as np

from ddrlang.scene import EPSILON
from renderer.shapes.base import MAX_DISTANCE, ObjectBox, Shape, Transformed
from renderer.vectors import norm

#: lathe.cpp's and sor.cpp's minimum depth (world space).
REVOLVED_DEPTH_TOLERANCE = 1e-4


def bounding_cylinder_rays(p: np.ndarray, d: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """``(n, s)`` bool: which segments each object-space ray (unit ``d``) is tested
    against, as Intersect_BCyl decides: the ray's crossings with the segment's
    thick cylinder (its base and cap rings, its inner and outer walls, a wall of
    radius^2 <= EPSILON left out) are counted; none, or two or four all behind
    the ray's start, and the segment is skipped.  ``boxes``: ``(s, 2, 2)``, each
    segment's (low, high) radius and height."""
    n = len(p)
    a = d[:, 0] ** 2 + d[:, 2] ** 2
    b = p[:, 0] * d[:, 0] + p[:, 2] * d[:, 2]
    c = p[:, 0] ** 2 + p[:, 2] ** 2
    steep = np.abs(d[:, 1]) > EPSILON
    dy = np.where(steep, d[:, 1], 1.0)
    segments = len(boxes)
    crossings = [[] for _ in range(segments)]  # (distance, counted) pairs per segment
    with np.errstate(invalid="ignore", divide="ignore"):
        for index, ((r1, r2), (h1, h2)) in enumerate(boxes):
            inner2, outer2 = r1 * r1, r2 * r2
            for height in (h2, h1):  # the cap ring, then the base ring
                k = (height - p[:, 1]) / dy
                w = k * (a * k + 2.0 * b) + c
                crossings[index].append((k, steep & (w >= inner2) & (w <= outer2)))
            for radius2 in (inner2, outer2):
                if radius2 <= EPSILON:
                    continue
                root = b * b - a * (c - radius2)
                meets = root > 0.0
                root = np.sqrt(np.where(meets, root, 0.0))
                for k in ((-b + root) / a, (-b - root) / a):
                    h = p[:, 1] + k * d[:, 1]
                    crossings[index].append((k, meets & (h >= h1) & (h <= h2)))
    tested = np.zeros((n, segments), dtype=bool)
    for index, found in enumerate(crossings):
        count = sum(counted.astype(np.int64) for _, counted in found)
        ahead = np.zeros(n, dtype=bool)
        for k, counted in found:
            ahead |= counted & (k > EPSILON)
        tested[:, index] = np.where((count == 2) | (count == 4), ahead, count > 0)
    return tested


class Revolved(ObjectBox, Transformed, Shape):
    """A shape of segments turned about the y axis of its space, each bounded by
    ``segment_box`` (``(s, 2, 2)``: (low, high) radius and height).  Its hit on a
    ray is the nearest of the hits :meth:`_segment_hits` finds on the segments the
    ray's thick cylinders let it reach, and of the :meth:`_cap_hits` before them;
    the hit's part is the segment's index, or the cap's."""

    segment_box: np.ndarray

    def _cap_hits(self, p, d, length):
        """``(rows, depths, part)`` of each cap the shape closes with, in the order
        they are tested: the rays that meet it and at which world depth (``(r,)``).
        None without caps."""
        return ()

    def _segment_hits(self, index, p, d, length):
        """``(depths, counted)``, both ``(r, k)``: world depths of segment ``index``
        on object-space rays ``p + t d`` (unit ``d``, ``length``: the world length of
        it), and which of them are on the segment (nan may stand where not)."""
        raise NotImplementedError

    def intersect(self, origin, direction, t_min, through=None):
        p, d = self._ray_to_object(origin, direction)
        length = norm(d)
        d = d / length[:, None]
        n = len(p)
        best = np.full(n, np.inf)
        part = np.zeros(n, dtype=np.int64)
        floor = np.maximum(np.broadcast_to(t_min, (n,)), REVOLVED_DEPTH_TOLERANCE)

        def keep(rows, depths, counted, which):
            with np.errstate(invalid="ignore"):
                valid = counted & (depths > floor[rows, None]) & (depths < MAX_DISTANCE)
            nearest = np.min(np.where(valid, depths, np.inf), axis=1)
            closer = nearest < best[rows]
            best[rows[closer]] = nearest[closer]
            part[rows[closer]] = which

        for rows, depths, which in self._cap_hits(p, d, length):
            keep(rows, depths[:, None], np.True_, which)
        tested = bounding_cylinder_rays(p, d, self.segment_box)
        for index in range(len(self.segment_box)):
            rows = np.flatnonzero(tested[:, index])
            if rows.size:
                with np.errstate(invalid="ignore", divide="ignore"):
                    depths, counted = self._segment_hits(index, p[rows], d[rows], length[rows])
                keep(rows, depths, counted, index)
        return best, part
