"""A bounding volume hierarchy over the scene's shapes: nearest hits and shadow tests
whose cost grows with the logarithm of the object count.

Two stages.  A compiled traversal (numba, :mod:`renderer.bvh_kernel`) walks the
hierarchy ray by ray, nearest box first, and keeps the *candidates*: the
(ray, primitive) pairs that may hold the ray's nearest hit.  It prunes with its
own estimate of sphere and triangle hits, made conservative by margins far
above rounding, so that it never drops a pair whose exact hit could be the
nearest.  Then the shapes' own arithmetic computes the exact hit of every
candidate (numpy's :func:`renderer.shapes.sphere.sphere_depths`, a mesh's
compiled ``triangle_depths``, any other shape's ``intersect``), and each ray keeps the
smallest ``t``, the lower object index on a tie: the same ``t``, object and part
as testing every shape in scene order.

Unbounded shapes (planes) stay outside the hierarchy and are tested on every
ray, as are all shapes of a scene with fewer than :data:`HIERARCHY_MIN_SHAPES`
bounded ones, where the loop is faster (docs/renderer.md, "Speed").
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from renderer.loose import LooseShapes
from renderer.shapes import Bounded
from renderer.shapes.base import Shape
from renderer.shapes.clipped import SceneShapes
from renderer.shapes.sphere import Sphere, sphere_depths
from renderer.vectors import _column_major, take_rows

#: Below this many bounded shapes the tracer tests every shape on every ray, which
#: is faster there (measured: docs/renderer.md, "Speed").
HIERARCHY_MIN_SHAPES = 48
#: Primitives per leaf of the hierarchy.
LEAF_SIZE = 4
#: Kinds of primitive the traversal estimates a hit for; any other is a candidate
#: wherever the ray crosses its box.
GENERIC, SPHERE, TRIANGLE = 0, 1, 2


@dataclass
class Primitives:
    """What the traversal knows of ``P`` primitives: boxes, kind, estimate data,
    and which object (and part of it) each one is."""

    lower: np.ndarray  # (P,3)
    upper: np.ndarray  # (P,3)
    kind: np.ndarray  # (P,) int8: GENERIC, SPHERE or TRIANGLE
    data: np.ndarray  # (P,12): centre and radius^2, or a triangle's plane and corners
    obj: np.ndarray  # (P,) int64: index into the shape list
    part: np.ndarray  # (P,) int64: the triangle of a mesh, else 0

    @classmethod
    def concatenate(cls, pieces: list[Primitives]) -> Primitives:
        if len(pieces) == 1:  # spheres alone, or one mesh alone: no copy
            return pieces[0]
        return cls(*(np.concatenate([getattr(p, name) for p in pieces])
                     for name in ("lower", "upper", "kind", "data", "obj", "part")))


def triangle_primitives(normal, distance, u_axis, v_axis, corners, obj: int) -> Primitives:
    """Primitives for triangles given as POV-Ray keeps them: unit ``normal`` (T,3),
    plane ``distance`` (T,), the two axes of the plane the edge tests use, and the
    ``corners`` (T,3,3) in edge-test order."""
    from renderer.bvh_kernel import triangle_rows
    n = len(distance)
    lower, upper, data = triangle_rows(
        np.asarray(normal, np.float64), np.asarray(distance, np.float64),
        np.asarray(u_axis, np.int64), np.asarray(v_axis, np.int64), np.asarray(corners, np.float64))
    return Primitives(lower, upper, np.full(n, TRIANGLE, np.int8),
                      data, np.full(n, obj, np.int64), np.arange(n, dtype=np.int64))


def _shape_primitives(shape, obj: int) -> Primitives:
    """The primitives a bounded shape other than a world sphere contributes: its
    triangles for a mesh, its estimate for a triangle, else its box."""
    inner = shape.shape if isinstance(shape, Bounded) else shape
    own = getattr(inner, "primitives", None)
    if own is not None:
        return own(obj)
    lower, upper = inner.bounds()
    return Primitives(np.asarray(lower, dtype=np.float64)[None], np.asarray(upper, np.float64)[None],
                      np.array([GENERIC], np.int8), np.zeros((1, 12)), np.array([obj]),
                      np.zeros(1, np.int64))


class Hierarchy:
    """A binary tree of boxes over primitives, built once: primitives sorted along
    a Morton curve of their box centres, ``LEAF_SIZE`` to a leaf, leaves paired
    upwards.  Boxes are widened far beyond rounding so that the traversal's box
    test never misses a hit the exact test finds."""

    def __init__(self, prims: Primitives):
        self.prims = prims
        from renderer.bvh_kernel import build_tree, morton_codes, widened_boxes
        codes = morton_codes(prims.lower, prims.upper)
        self.order = np.argsort(codes, kind="stable")
        # np.take for the gathers: fancy indexing is several times slower (docs/design.md)
        sorted_lower = np.take(prims.lower, self.order, axis=0)
        sorted_upper = np.take(prims.upper, self.order, axis=0)
        lower, upper, children, first, count = build_tree(
            np.take(codes, self.order), sorted_lower, sorted_upper, LEAF_SIZE)
        #: each node's box: lower corner then upper, one row (one cache line) a node
        self.node_box = widened_boxes(lower, upper)
        self.children, self.first, self.count = children, first, count
        self.root = 0
        self.kind = np.take(prims.kind, self.order)
        self.data = np.take(prims.data, self.order, axis=0)
        #: the spheres' centres and squared radii apart from ``data``: four doubles a
        #: sphere where the traversal reads them
        self.spheres = np.ascontiguousarray(self.data[:, :4])
        self.prim_box = widened_boxes(sorted_lower, sorted_upper)

    def candidates(self, origin, direction, t_min, t_max=None, any_hit: bool = False):
        """(ray, primitive) pairs that may hold each ray's nearest hit in
        ``(t_min, t_max)`` (or, with ``any_hit``, some hit there): two int64 arrays.
        ``t_min``: one for all rays or one per ray (a clipped mesh's next hit)."""
        from renderer.bvh_kernel import traverse
        n = len(origin)
        limit = np.full(n, np.inf) if t_max is None else np.asarray(t_max, dtype=np.float64)
        floor = np.ascontiguousarray(np.broadcast_to(np.asarray(t_min, dtype=np.float64), (n,)))
        rays, slots = traverse(self.node_box, self.children, self.first, self.count, self.root,
                               self.kind, self.spheres, self.data, self.prim_box,
                               np.ascontiguousarray(origin),
                               np.ascontiguousarray(direction), floor, limit, any_hit)
        return rays, self.order[slots]


class ShapeSet:
    """The shapes one kind of ray tests (all of them, or the shadow casters), with
    a hierarchy over the bounded ones when there are enough of them.

    ``index[k]`` is the scene object index of ``shapes[k]``: results name objects
    by it, and ties go to the lower one.
    """

    def __init__(self, shapes: Sequence, index: Sequence[int] | None = None):
        """``shapes``: a :class:`~renderer.shapes.clipped.SceneShapes` (its column
        spheres are taken as columns) or any sequence of shapes."""
        self.shapes = shapes if isinstance(shapes, SceneShapes) else SceneShapes.of_shapes(shapes)
        n = len(self.shapes)
        self.index = np.arange(n) if index is None else np.asarray(index, np.int64)
        made = self.shapes.made()
        inner = {k: s.shape if isinstance(s, Bounded) else s for k, s in made.items()}
        # world spheres are solved and shaded together, from arrays
        self._is_sphere = self.shapes.world_sphere.copy()
        self._sphere_center = self.shapes.sphere_center.copy()
        self._sphere_radius = self.shapes.sphere_radius.copy()
        for k, shape in inner.items():
            if isinstance(shape, Sphere) and not shape.ellipsoid:
                self._is_sphere[k] = True
                self._sphere_center[k] = shape.center
                self._sphere_radius[k] = shape.radius
        spheres = np.flatnonzero(self._is_sphere)
        self._sphere_radius2 = self._sphere_radius ** 2
        others = [k for k in sorted(inner) if not self._is_sphere[k]]
        bounded_others = [k for k in others if inner[k].bounds() is not None]
        self.hierarchy = None
        if spheres.size + len(bounded_others) >= HIERARCHY_MIN_SHAPES:
            pieces = [_shape_primitives(self.shapes[k], k) for k in bounded_others]
            if spheres.size:
                center, radius = self._sphere_center[spheres], self._sphere_radius[spheres]
                data = np.zeros((spheres.size, 12))
                data[:, :3], data[:, 3] = center, self._sphere_radius2[spheres]
                pieces.append(Primitives(center - radius[:, None], center + radius[:, None],
                                         np.full(spheres.size, SPHERE, np.int8), data,
                                         spheres.astype(np.int64),
                                         np.zeros(spheres.size, np.int64)))
            self.hierarchy = Hierarchy(Primitives.concatenate(pieces))
            self.loose = sorted(set(others) - set(bounded_others))
        else:
            self.loose = list(range(n))
        #: the shapes tested on every ray
        self.loose_shapes = LooseShapes([self.shapes[k] for k in self.loose],
                                        self.index[self.loose])

    def __len__(self):
        return len(self.shapes)

    def expect(self, rays: int) -> None:
        """These shapes will be asked about at least ``rays`` rays (renderer.loose)."""
        self.loose_shapes.expect(rays)

    def nearest(self, origin, direction, t_min: float, through=None):
        """Nearest shape along each ray beyond ``t_min``: (t, object index or -1, part)."""
        n = len(origin)
        best = np.full(n, np.inf)
        obj = np.full(n, -1, dtype=np.int64)
        part = np.zeros(n, dtype=np.int64)
        # the loose shapes first: their hits (a floor's) bound the hierarchy's search
        self.loose_shapes.nearest(origin, direction, t_min, through, best, obj, part)
        if self.hierarchy is not None and n:
            rays, t, k, p = self._hierarchy_hits(origin, direction, t_min, best, False, through)
            closer = (t < best[rays]) | ((t == best[rays]) & (k < obj[rays]))
            rays = rays[closer]
            best[rays], obj[rays], part[rays] = t[closer], k[closer], p[closer]
        return best, obj, part

    def normals(self, point: np.ndarray, obj: np.ndarray, part: np.ndarray) -> np.ndarray:
        """(n,3) unit normals at hit points of the shapes ``obj`` (indices into
        ``shapes``), as each shape's ``normal`` gives them."""
        normal = np.empty_like(point)
        sphere = np.flatnonzero(self._is_sphere[obj])
        if sphere.size:
            k = obj[sphere]
            normal[sphere] = ((take_rows(point, sphere) - take_rows(self._sphere_center, k))
                              / self._sphere_radius[k][:, None])
        other = np.flatnonzero(~self._is_sphere[obj])
        if other.size:
            by_shape = other[np.argsort(obj[other], kind="stable")]
            keys = obj[by_shape]
            starts = np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])
            for start, end in zip(starts, np.r_[starts[1:], len(keys)]):
                mine = by_shape[start:end]  # indices: faster than a mask on (n, 3) arrays
                normal[mine] = self.shapes[int(keys[start])].normal(take_rows(point, mine),
                                                                     part[mine])
        return normal

    def uv_points(self, point: np.ndarray, obj: np.ndarray, part: np.ndarray) -> np.ndarray:
        """(n,3) points ``(u, v, 0)``: each hit's uv coordinates on its shape ``obj``
        (indices into ``shapes``), as the shape's ``uv`` gives them (uv_mapping)."""
        uv = np.zeros_like(point)
        for k in np.unique(obj).tolist():
            mine = np.flatnonzero(obj == k)
            shape = self.shapes[k]
            while not isinstance(shape, Shape):  # behind its bounding sphere, clip or bound
                shape = shape.shape
            uv[mine, :2] = shape.uv(take_rows(point, mine), part[mine])
        return uv

    def blocked_rays(self, origin, direction, t_min: float, reach: np.ndarray, through=None):
        """Bool (n,): rays that some shape hits at ``t_min < t < reach``.  Each
        loose shape is tested only on the rays still open."""
        blocked = np.zeros(len(origin), dtype=bool)
        if self.hierarchy is not None and len(origin):
            rays, t, _, _ = self._hierarchy_hits(origin, direction, t_min, reach, True, through)
            blocked[rays] = t < reach[rays]
        self.loose_shapes.block(origin, direction, t_min, reach, through, blocked)
        return blocked

    def _hierarchy_hits(self, origin, direction, t_min, limit, any_hit: bool, through):
        """The hierarchy's nearest hits nearer than ``limit`` (per ray; with
        ``any_hit``, some hit nearer if there is one): (rays, t, object, part) of
        the rays it hits."""
        rays, prims = self.hierarchy.candidates(origin, direction, t_min, limit, any_hit)
        if rays.size == 0:
            return rays, np.empty(0), rays, rays
        meta = self.hierarchy.prims
        shape_of = meta.obj[prims]
        t = np.full(len(rays), np.inf)
        hit_part = meta.part[prims]
        o, d = take_rows(origin, rays), take_rows(direction, rays)
        sphere = np.flatnonzero(self._is_sphere[shape_of])
        if sphere.size:
            k = shape_of[sphere]
            o_sphere = take_rows(o, sphere)
            # in the rays' memory layout: einsum's sums differ in the last bit between layouts
            center = take_rows(self._sphere_center, k)
            center = np.asfortranarray(center) if _column_major(o_sphere) else center
            t[sphere] = sphere_depths(center, self._sphere_radius2[k], o_sphere,
                                      take_rows(d, sphere), t_min)
        other = np.flatnonzero(~self._is_sphere[shape_of])
        if other.size:
            by_shape = other[np.argsort(shape_of[other], kind="stable")]
            keys = shape_of[by_shape]
            starts = np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])
            for start, end in zip(starts, np.r_[starts[1:], len(keys)]):
                pairs = by_shape[start:end]
                shape = self.shapes[int(keys[start])]
                sub_o, sub_d = take_rows(o, pairs), take_rows(d, pairs)
                inner = shape.shape if isinstance(shape, Bounded) else shape
                pair_depths = getattr(inner, "triangle_depths", None)
                if pair_depths is not None:
                    t[pairs] = pair_depths(hit_part[pairs], sub_o, sub_d, t_min)
                else:
                    t_shape, p = shape.intersect(sub_o, sub_d, t_min, through)
                    t[pairs] = t_shape
                    if p is not None:
                        hit_part[pairs] = p
        scene_obj = self.index[shape_of]
        first = nearest_pairs(rays, t, scene_obj)
        return rays[first], t[first], scene_obj[first], hit_part[first]


def nearest_pairs(rays: np.ndarray, t: np.ndarray, tie: np.ndarray) -> np.ndarray:
    """Indices of the pairs that are their ray's nearest hit: smallest finite ``t``,
    then smallest ``tie`` (the object's index)."""
    order = np.lexsort((tie, t, rays))
    first = order[np.r_[True, rays[order][1:] != rays[order][:-1]]]
    return first[np.isfinite(t[first])]

