"""``mesh`` and ``mesh2``: many triangles as one object (POV-Ray's mesh.cpp).

POV-Ray keeps a mesh's vertices and normals in single precision; so does this
shape, before it moves them into world space once.  Each triangle is tested as
mesh.cpp's ``intersect_mesh_triangle`` does (the plane, then three edge tests
in the plane of the two axes other than the normal's dominant one), and a
smooth triangle's normal is ``Smooth_Mesh_Normal``'s interpolation of its
vertex normals.  The triangles sit in a bounding hierarchy of their own
(renderer.bvh) when the mesh is tested alone, and in the scene's when the scene
has one.
"""
from __future__ import annotations

import threading

import numpy as np

from renderer.shapes.base import EPSILON, Shape, register
from renderer.vectors import dot, take_rows


def _max3_coordinate(values: np.ndarray) -> np.ndarray:
    """POV-Ray's ``max3_coordinate`` of each row (n,3): the largest's index, ties to the later."""
    x, y, z = values[:, 0], values[:, 1], values[:, 2]
    return np.where(x > y, np.where(x > z, 0, 2), np.where(y > z, 1, 2))


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


@register("mesh")
class Mesh(Shape):
    """The triangles of a mesh in world space, each kept as mesh.cpp keeps it.

    A mesh has no inside (ddrc reads ``inside_vector`` and leaves it), so in CSG it
    is a surface only, as a triangle is; a line crosses it at most once per triangle."""

    most_hits = 1  # per triangle: __init__ sets the mesh's own

    def __init__(self, corners: np.ndarray, normals: np.ndarray, smooth: np.ndarray,
                 to_world: np.ndarray, single: bool = True):
        linear, offset = to_world[:3, :3], to_world[:3, 3]
        precision = np.float32 if single else np.float64  # a lone smooth_triangle: double
        corners = np.asarray(corners, dtype=precision).astype(np.float64)
        p1, p2, p3 = (corners[:, k] @ linear.T + offset for k in range(3))
        normal = _unit(np.cross(p3 - p1, p2 - p1))
        self.most_hits = max(1, len(p1))
        self.normal_vector = normal
        self.distance = -dot(normal, p1)
        dominant = _max3_coordinate(np.abs(normal))
        self.u_axis = np.where(dominant == 0, 1, 0)
        self.v_axis = np.where(dominant == 2, 1, 2)
        rows = np.arange(len(p1))
        u, v = self.u_axis, self.v_axis

        def at(p, axis):
            return p[rows, axis]
        swap = ((at(p2, u) - at(p3, u)) * (at(p2, v) - at(p1, v))
                < (at(p2, v) - at(p3, v)) * (at(p2, u) - at(p1, u)))
        p1, p2 = np.where(swap[:, None], p2, p1), np.where(swap[:, None], p1, p2)
        self.corners = np.stack([p1, p2, p3], axis=1)  # in the edge tests' order
        self.smooth = np.asarray(smooth, dtype=bool)
        if self.smooth.any():  # a flat mesh needs no vertex normals (a third of the set-up)
            # a normal moves with the inverse transpose; unit later, after interpolation
            vertex_normals = np.asarray(normals, dtype=precision).astype(np.float64)
            vertex_normals = vertex_normals @ np.linalg.inv(linear)
            n1, n2, n3 = (vertex_normals[:, k] for k in range(3))
            n1, n2 = np.where(swap[:, None], n2, n1), np.where(swap[:, None], n1, n2)
            self.vertex_normals = np.stack([n1, n2, n3], axis=1)
            # compute_smooth_triangle: u runs from 0 at p1 to 1 on the edge p2-p3
            self.v_coordinate = _max3_coordinate(np.abs(p3 - p2))
            towards = _unit(p2 - p3)
            from_p3 = p1 - p3
            perp = _unit(towards * dot(from_p3, towards)[:, None] - from_p3)
            self.perp = perp / -dot(from_p3, perp)[:, None]
        self._index = None
        self._bounds = None
        self._index_lock = threading.Lock()  # the tracing threads build the index once

    @classmethod
    def create(cls, params, to_world):
        return cls(params["corners"], params["normals"], params["smooth"], to_world,
                   params["single"])

    def bounds(self):
        if self._bounds is None:  # asked for by the set-up and the bounding sphere alike
            # a coordinate at a time: 10x faster than a reduction over axes (0, 1)
            every_corner = self.corners.reshape(-1, 3)
            self._bounds = (np.array([every_corner[:, k].min() for k in range(3)]),
                            np.array([every_corner[:, k].max() for k in range(3)]))
        return self._bounds

    def primitives(self, obj: int):
        """The triangles as the hierarchy's traversal estimates them (renderer.bvh)."""
        from renderer.bvh import triangle_primitives
        return triangle_primitives(self.normal_vector, self.distance, self.u_axis, self.v_axis,
                                   self.corners, obj)

    def triangle_depths(self, triangle: np.ndarray, origin: np.ndarray, direction: np.ndarray,
                        t_min: float | np.ndarray) -> np.ndarray:
        """Hit distances ``t > t_min`` of each ray with its ``triangle`` (inf: a miss),
        compiled (renderer.shapes._mesh_kernel)."""
        from renderer.shapes._mesh_kernel import pair_depths
        floor = np.ascontiguousarray(np.broadcast_to(np.asarray(t_min, np.float64),
                                                     (len(triangle),)))
        return pair_depths(self.normal_vector, self.distance, self.u_axis, self.v_axis,
                           self.corners, triangle, origin, direction, floor)

    def intersect(self, origin, direction, t_min, through=None):
        from renderer.bvh import Hierarchy, nearest_pairs
        with self._index_lock:
            if self._index is None:
                self._index = Hierarchy(self.primitives(0))
        t = np.full(len(origin), np.inf)
        part = np.zeros(len(origin), dtype=np.int64)
        rays, triangles = self._index.candidates(origin, direction, t_min)
        if rays.size:
            floor = t_min[rays] if np.ndim(t_min) else t_min
            depth = self.triangle_depths(triangles, take_rows(origin, rays),
                                         take_rows(direction, rays), floor)
            first = nearest_pairs(rays, depth, triangles)
            t[rays[first]] = depth[first]
            part[rays[first]] = triangles[first]
        return t, part

    def contains(self, point):
        return np.zeros(len(point), dtype=bool)

    def inside(self, point, inverted=False):
        """No inside, inverted or not (like a triangle)."""
        return self.contains(point)

    def normal(self, point, part):
        result = take_rows(self.normal_vector, part)
        smooth = np.flatnonzero(self.smooth[part])
        if smooth.size:
            tri = part[smooth]
            n1, n2, n3 = (self.vertex_normals[tri, k] for k in range(3))
            from_p1 = take_rows(point, smooth) - self.corners[tri, 0]
            u = dot(from_p1, self.perp[tri])
            rows = np.arange(len(tri))
            axis = self.v_coordinate[tri]
            k1, k2, k3 = (self.corners[tri, k][rows, axis] for k in range(3))
            safe_u = np.where(u < EPSILON, 1.0, u)
            v = (from_p1[rows, axis] / safe_u + k1 - k2) / (k3 - k2)
            interpolated = n1 + u[:, None] * (n2 - n1 + v[:, None] * (n3 - n2))
            result[smooth] = _unit(np.where((u < EPSILON)[:, None], n1, interpolated))
        return result
