"""``bicubic_patch``: a Bezier patch drawn as POV-Ray 3.7 draws it (bezier.cpp).

POV-Ray does not intersect the cubic surface: it halves the patch (de Casteljau at
the parameter's middle) until a piece is flat enough or the halvings run out, and
intersects each piece as the two triangles between its corners.  A hit's normal is
the interpolation, across the triangle, of the surface's true normals at the
triangle's corners.  Types 0 and 1 make the same pieces (type 1 keeps them in a
tree, type 0 makes them again for every ray), so both are this one tessellation.
The control points are moved into world space first, as POV-Ray's Transform does,
so that flatness is measured there.
"""
from __future__ import annotations

import numpy as np

from ddrlang.scene import EPSILON
from renderer.shapes.base import register
from renderer.shapes.mesh import Mesh
from renderer.vectors import dot

#: bezier.cpp's BEZIER_EPSILON: its tests of degenerate normals and triangles.
BEZIER_EPSILON = 1e-10
_NO_NORMAL = np.array([1.0, 0.0, 0.0])  # bezier.cpp's normal where there is none


def _halves(points: np.ndarray, axis: int) -> tuple[np.ndarray, np.ndarray]:
    """De Casteljau at 1/2 of (k,4,4,3) patches along ``axis`` (1: u, the first index;
    2: v), as bezier_split_left_right and bezier_split_up_down do."""
    p0, p1, p2, p3 = (np.take(points, i, axis=axis) for i in range(4))
    a = 0.5 * (p0 + p1)
    half = 0.5 * (p1 + p2)
    c = 0.5 * (p2 + p3)
    b = 0.5 * (a + half)
    d = 0.5 * (half + c)
    middle = 0.5 * (b + d)
    return (np.stack([p0, a, b, middle], axis=axis), np.stack([middle, d, c, p3], axis=axis))


def _flatness(points: np.ndarray) -> np.ndarray:
    """determine_subpatch_flatness of (k,4,4,3) patches: the largest distance of a
    control point from the plane of three distinct corners, -1 where none are."""
    first, across = points[:, 0, 0], points[:, 3, 0]
    second = points[:, 0, 3]
    close = np.linalg.norm(first - second, axis=1) < EPSILON  # degenerate along v at u = 0
    second = np.where(close[:, None], points[:, 3, 3], second)
    usable = ~(close & (np.linalg.norm(first - second, axis=1) < EPSILON))
    usable &= np.linalg.norm(second - across, axis=1) >= EPSILON
    edge1, edge2 = first - second, across - second
    normal = np.cross(edge1, edge2)
    length2 = dot(normal, normal)
    usable &= length2 > BEZIER_EPSILON * dot(edge1, edge1) * dot(edge2, edge2)
    with np.errstate(invalid="ignore", divide="ignore"):
        normal = normal / np.sqrt(np.where(usable, length2, 1.0))[:, None]
    offset = -dot(normal, first)
    distance = np.abs(np.einsum("kijc,kc->kij", points, normal) + offset[:, None, None])
    return np.where(usable, distance.max(axis=(1, 2)), -1.0)


def pieces(points: np.ndarray, flatness: float, u_steps: int, v_steps: int):
    """bezier_subdivider's flat pieces of the patch ``points`` (4,4,3): their control
    points (k,4,4,3) and parameter boxes (k,4: u0, u1, v0, v1)."""
    patches, boxes = points[None], np.array([[0.0, 1.0, 0.0, 1.0]])
    done_patches, done_boxes = [], []
    depth = 0
    while len(patches):
        measured = _flatness(patches)
        leaf = (measured >= 0.0) & (measured < flatness)
        if depth >= u_steps and depth >= v_steps:
            leaf[:] = True
        done_patches.append(patches[leaf])
        done_boxes.append(boxes[leaf])
        patches, boxes = patches[~leaf], boxes[~leaf]
        if depth < u_steps:
            patches, boxes = _split(patches, boxes, 1)
        if depth < v_steps:
            patches, boxes = _split(patches, boxes, 2)
        depth += 1
    return np.concatenate(done_patches), np.concatenate(done_boxes)


def _split(patches: np.ndarray, boxes: np.ndarray, axis: int):
    """Every patch halved along ``axis`` (1: u, 2: v), with its parameter box."""
    lower, upper = _halves(patches, axis)
    start, end = (0, 1) if axis == 1 else (2, 3)
    middle = 0.5 * (boxes[:, start] + boxes[:, end])
    low_boxes, high_boxes = boxes.copy(), boxes.copy()
    low_boxes[:, end] = middle
    high_boxes[:, start] = middle
    return np.concatenate([lower, upper]), np.concatenate([low_boxes, high_boxes])


def surface_normals(points: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """bezier_value's unit normals, ``dP/du x dP/dv``, at parameters ``u``, ``v`` (n,)
    of the patch ``points`` (4,4,3); ``<1,0,0>`` where the tangents are parallel."""
    binomial = np.array([1.0, 3.0, 3.0, 1.0])

    def basis(t):
        power = np.stack([t ** i for i in range(4)], axis=1)
        rest = np.stack([(1.0 - t) ** (3 - i) for i in range(4)], axis=1)
        slope = np.stack([i * t ** max(i - 1, 0) * (1.0 - t) ** (3 - i)
                          - (3 - i) * t ** i * (1.0 - t) ** max(2 - i, 0)
                          for i in range(4)], axis=1)
        return binomial * power * rest, binomial * slope
    bu, dbu = basis(u)
    bv, dbv = basis(v)
    along_u = np.einsum("ni,nj,ijc->nc", dbu, bv, points)
    along_v = np.einsum("ni,nj,ijc->nc", bu, dbv, points)
    normal = np.cross(along_u, along_v)
    length2 = dot(normal, normal)
    ok = length2 > BEZIER_EPSILON * dot(along_u, along_u) * dot(along_v, along_v)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = normal / np.sqrt(np.where(ok, length2, 1.0))[:, None]
    return np.where(ok[:, None], unit, _NO_NORMAL)


@register("bicubic_patch")
class BicubicPatch(Mesh):
    """The two triangles of each flat piece (bezier_subpatch_intersect), a mesh in
    double precision whose normals are interpolated from the surface's.  A patch has
    no inside (a NonsolidObject)."""

    @classmethod
    def create(cls, params, to_world):
        points = params["points"] @ to_world[:3, :3].T + to_world[:3, 3]
        patches, boxes = pieces(points, params["flatness"], params["u_steps"],
                                params["v_steps"])
        u0, u1, v0, v1 = boxes.T
        corner00, corner03 = patches[:, 0, 0], patches[:, 0, 3]
        corner33, corner30 = patches[:, 3, 3], patches[:, 3, 0]
        # bezier_subpatch_intersect: <P00, P03, P33> and <P00, P33, P30>
        corners = np.concatenate([np.stack([corner00, corner03, corner33], axis=1),
                                  np.stack([corner00, corner33, corner30], axis=1)])
        u = np.concatenate([np.stack([u0, u0, u1], axis=1), np.stack([u0, u1, u1], axis=1)])
        v = np.concatenate([np.stack([v0, v1, v1], axis=1), np.stack([v0, v1, v0], axis=1)])
        edge1, edge2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
        cross = np.cross(edge1, edge2)
        # intersect_subpatch refuses a degenerate triangle
        keep = dot(cross, cross) > BEZIER_EPSILON * dot(edge1, edge1) * dot(edge2, edge2)
        corners, u, v = corners[keep], u[keep], v[keep]
        normals = surface_normals(points, u.ravel(), v.ravel()).reshape(-1, 3, 3)
        return cls(corners, normals, np.ones(len(corners), dtype=bool), np.eye(4), single=False)

    def normal(self, point, part):
        """intersect_subpatch's normal: the corners' surface normals weighted by the
        point's barycentric coordinates, ``<1,0,0>`` where they cancel."""
        corners = self.corners[part]
        weights = _barycentric(point, corners)
        normals = self.vertex_normals[part]
        blended = sum(weights[:, k, None] * normals[:, k] for k in range(3))
        length2 = dot(blended, blended)
        with np.errstate(invalid="ignore", divide="ignore"):
            unit = blended / np.sqrt(np.where(length2 > BEZIER_EPSILON, length2, 1.0))[:, None]
        return np.where((length2 > BEZIER_EPSILON)[:, None], unit, _NO_NORMAL)


def _barycentric(point: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """(n,3) weights of each triangle's corners (n,3,3) that make ``point`` (n,3)."""
    edge1, edge2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    offset = point - corners[:, 0]
    d11, d12, d22 = dot(edge1, edge1), dot(edge1, edge2), dot(edge2, edge2)
    o1, o2 = dot(offset, edge1), dot(offset, edge2)
    determinant = d11 * d22 - d12 * d12  # positive: degenerate triangles are dropped
    a = (d22 * o1 - d12 * o2) / determinant
    b = (d11 * o2 - d12 * o1) / determinant
    return np.stack([1.0 - a - b, a, b], axis=1)
