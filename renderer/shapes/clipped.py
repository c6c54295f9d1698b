"""CSG and ``clipped_by``: a primitive whose surface is kept only inside a region.

The front end flattens ``intersection``, ``difference``, ``merge`` and
``clipped_by`` into primitives, each with the :data:`ddrlang.scene.Region` where
its surface is kept, as POV-Ray's ``CSGIntersection::All_Intersections`` and
``CSGMerge::All_Intersections`` keep a child's hit only where the other
children's ``Inside`` tests allow it (``source/core/shape/csg.cpp``).  A
:class:`Clipped` shape takes the primitive's nearest hit and, where the region
rejects it, the next one after it, at most the primitive's ``most_hits`` times.
Shadow rays see the same surfaces, so clipped surfaces cast no shadow.

``bounded_by`` is no hint in POV-Ray: a ray that neither hits a bounding object
nor starts inside it does not see the bounded one at all (``Ray_In_Bound``),
which cuts unbounded shapes such as a quartic; :class:`RayFiltered` does the
same.  :func:`make_shape` builds the tracer's intersector for a scene object.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from itertools import compress
from operator import itemgetter

import numpy as np

from ddrlang.scene import AllOf, AnyOf, NoneOf, Object, RayBound, Region, Solid
from renderer.scene_columns import ObjectColumns, distinct_by_identity
from renderer.shapes.base import (MIN_ISECT_DEPTH, SHAPES, Bounded, Bounds, Shape, box_sphere,
                                  intersect_rows)
from renderer.vectors import take_rows

#: ``(n,3)`` world points -> ``(n,)`` bool.
PointTest = Callable[[np.ndarray], np.ndarray]

#: Slack on a region's box: POV-Ray's inside tests reach ``EPSILON`` beyond a surface.
_BOX_SLACK = 1e-6


def region_test(region: Region) -> PointTest:
    """The test of whether world points lie in ``region``."""
    if isinstance(region, Solid):
        shape = SHAPES[region.shape.kind].create(region.shape.params,
                                                 np.asarray(region.transform, dtype=np.float64))
        return lambda point: shape.inside(point, region.inverted)
    tests = [region_test(part) for part in region.regions]
    if isinstance(region, AllOf):
        return lambda point: _fold(tests, point, stop_at=False)
    inside_any = lambda point: _fold(tests, point, stop_at=True)  # noqa: E731
    if isinstance(region, AnyOf):
        return inside_any
    assert isinstance(region, NoneOf)
    return lambda point: ~inside_any(point)


def _fold(tests: list[PointTest], point: np.ndarray, stop_at: bool) -> np.ndarray:
    """All of ``tests`` (``stop_at`` False) or any of them (True), each test run
    only on the points still undecided."""
    result = np.full(len(point), not stop_at)
    open_rows = np.arange(len(point))
    for test in tests:
        if open_rows.size == 0:
            break
        decided = test(take_rows(point, open_rows)) == stop_at
        result[open_rows[decided]] = stop_at
        open_rows = open_rows[~decided]
    return result


def region_bounds(region: Region) -> Bounds | None:
    """A world box that holds ``region``, or None where it is unbounded."""
    if isinstance(region, Solid):
        if region.inverted:
            return None
        shape = SHAPES[region.shape.kind].create(region.shape.params,
                                                 np.asarray(region.transform, dtype=np.float64))
        box = shape.inside_bounds()  # a triangle's inside is empty: any box holds it
        if box is None:
            return None
        lower, upper = box
        slack = _BOX_SLACK * (1.0 + np.abs(lower) + np.abs(upper))
        return lower - slack, upper + slack
    if isinstance(region, NoneOf):
        return None
    boxes = [region_bounds(part) for part in region.regions]
    if isinstance(region, AllOf):
        return _overlap([box for box in boxes if box is not None])
    if any(box is None for box in boxes):
        return None
    return (np.min([lower for lower, _ in boxes], axis=0),
            np.max([upper for _, upper in boxes], axis=0))


def _overlap(boxes: list[Bounds]) -> Bounds | None:
    if not boxes:
        return None
    return (np.max([lower for lower, _ in boxes], axis=0),
            np.min([upper for _, upper in boxes], axis=0))


class Clipped:
    """A primitive's surface kept only where the region's test holds (the
    tracer's view of a Shape: bounds, intersect, normal)."""

    def __init__(self, shape: Shape, region: Region):
        self.shape = shape = shape.as_region_part()
        self.most_hits = shape.most_hits
        self.keeps = region_test(region)
        box = _overlap([box for box in (shape.bounds(), region_bounds(region))
                        if box is not None])
        # a region that excludes the shape's whole box leaves nothing to draw
        self._bounds = box if box is None or np.all(box[0] <= box[1]) else None
        self.empty = box is not None and self._bounds is None

    def bounds(self):
        return self._bounds

    def bounding_sphere(self):
        if self._bounds is None:
            return None
        return box_sphere(np.eye(4), *self._bounds)

    def intersect(self, origin, direction, t_min, through=None):
        n = len(origin)
        t_kept = np.full(n, np.inf)
        part_kept = None
        if self.empty:
            return t_kept, part_kept
        rays = np.arange(n)
        floor = t_min
        for _ in range(self.most_hits):
            t, part = self.shape.intersect(origin, direction, floor)
            hit = np.flatnonzero(np.isfinite(t))
            point = take_rows(origin, hit) + t[hit, None] * take_rows(direction, hit)
            kept = self.keeps(point)
            done = hit[kept]
            t_kept[rays[done]] = t[done]
            if part is not None:
                if part_kept is None:
                    part_kept = np.zeros(n, dtype=part.dtype)
                part_kept[rays[done]] = part[done]
            again = hit[~kept]  # the rays whose hit was clipped look further along
            if again.size == 0:
                break
            rays, floor = rays[again], t[again]
            origin, direction = take_rows(origin, again), take_rows(direction, again)
        return t_kept, part_kept

    def normal(self, point, part):
        return self.shape.normal(point, part)


class RayFiltered:
    """A shape seen only along the rays that pass every bounding object: hit
    it (at ``MIN_ISECT_DEPTH`` or beyond) or start inside it.  The hits of a
    ray that passes are all the shape's, inside the bound or not, so the
    bounds stay the shape's; the bound's own box gives the sphere that culls
    rays."""

    def __init__(self, shape, bounds: tuple[RayBound, ...]):
        self.shape = shape
        self.most_hits = shape.most_hits
        self.bounds_by = [([make_shape(surface) for surface in bound.surfaces],
                           region_test(bound.inside)) for bound in bounds]
        self._cull = None
        for bound, (surfaces, _) in zip(bounds, self.bounds_by):
            boxes = [surface.bounds() for surface in surfaces] + [region_bounds(bound.inside)]
            if all(box is not None for box in boxes):
                self._cull = (np.min([lower for lower, _ in boxes], axis=0),
                              np.max([upper for _, upper in boxes], axis=0))
                break

    def bounds(self):
        return self.shape.bounds()

    def bounding_sphere(self):
        if self._cull is None:
            return self.shape.bounding_sphere()
        return box_sphere(np.eye(4), *self._cull)

    def passing(self, origin, direction) -> np.ndarray:
        """``(n,)`` bool: the rays that pass every bounding object."""
        passes = np.ones(len(origin), dtype=bool)
        for surfaces, inside in self.bounds_by:
            through = inside(origin)
            for surface in surfaces:
                through |= np.isfinite(surface.intersect(origin, direction, MIN_ISECT_DEPTH)[0])
            passes &= through
        return passes

    def intersect(self, origin, direction, t_min, through=None):
        return intersect_rows(self.shape, origin, direction, t_min,
                              np.flatnonzero(self.passing(origin, direction)))

    def normal(self, point, part):
        return self.shape.normal(point, part)


def make_shape(obj: Object) -> Shape | Clipped | RayFiltered | Bounded:
    """The intersector for one scene object (its shape and transform), clipped
    to its region (CSG, ``clipped_by``) if it has one, behind the bounding
    sphere it asks for if there is one."""
    cls = SHAPES.get(obj.shape.kind)
    if cls is None:
        raise ValueError(f"the renderer has no shape {obj.shape.kind!r} "
                         f"(it has {', '.join(sorted(SHAPES))})")
    shape = cls.create(obj.shape.params, np.asarray(obj.transform, dtype=np.float64))
    if obj.clip is not None:
        shape = Clipped(shape, obj.clip)
    if obj.bounds:
        shape = RayFiltered(shape, obj.bounds)
    sphere = shape.bounding_sphere()
    return shape if sphere is None else Bounded(shape, *sphere)


class SceneShapes(Sequence):
    """The intersector of every scene object, in object order (``shapes[k]`` is
    :func:`make_shape` of object ``k``).

    The spheres that are only translated, as a scene of thousands usually places
    them, are columns: ``world_sphere`` marks them, ``sphere_center`` and
    ``sphere_radius`` hold them (rows of other objects are unused), and their
    :class:`Sphere` is made only when one is asked for, so that a scene of many
    spheres costs a few array operations, not a Python object each.
    """

    def __init__(self, objects: Sequence[Object], world_sphere: np.ndarray,
                 sphere_center: np.ndarray, sphere_radius: np.ndarray, made: dict[int, object]):
        self._objects = objects
        self.world_sphere = world_sphere
        self.sphere_center = sphere_center
        self.sphere_radius = sphere_radius
        self._made = made

    @classmethod
    def of_shapes(cls, shapes: Sequence) -> "SceneShapes":
        """Shapes made already, as they are (no columns)."""
        n = len(shapes)
        return cls([None] * n, np.zeros(n, dtype=bool), np.zeros((n, 3)), np.ones(n),
                   dict(enumerate(shapes)))

    def __len__(self) -> int:
        return len(self.world_sphere)

    def __getitem__(self, k):
        shape = self._made.get(k)
        if shape is None:  # a column sphere, made when first asked for
            from renderer.shapes.sphere import Sphere
            sphere = Sphere.untransformed(self.sphere_center[k], float(self.sphere_radius[k]),
                                          np.asarray(self._objects[k].transform, np.float64))
            shape = self._made[k] = Bounded(sphere, sphere.center, sphere.radius)
        return shape

    def containing(self, point: np.ndarray) -> np.ndarray:
        """The positions, in order, of the objects whose inside holds ``point`` (3,):
        the column spheres tested together, the others one by one.  The parts of CSG
        and clipped objects are left out: a part's surface does not tell whether its
        solid is inverted (docs/limits.md)."""
        offset = self.sphere_center - point
        inside = self.world_sphere & (np.einsum("ij,ij->i", offset, offset)
                                      < self.sphere_radius ** 2)
        for k, shape in self.made().items():
            if self._objects[k].clip is not None:
                continue
            while not isinstance(shape, Shape):  # behind its bounding sphere or bounded_by
                shape = shape.shape
            inside[k] = bool(shape.contains(point[None, :])[0])
        return np.flatnonzero(inside)

    def made(self) -> dict[int, object]:
        """The shapes that are not column spheres, by position."""
        return {k: shape for k, shape in self._made.items() if not self.world_sphere[k]}

    def taken(self, index: np.ndarray) -> "SceneShapes":
        """The shapes at positions ``index``, in that order."""
        index = np.asarray(index, dtype=np.int64)
        position = {int(k): p for p, k in enumerate(index.tolist())} if self._made else {}
        return SceneShapes([self._objects[k] for k in index.tolist()], self.world_sphere[index],
                           self.sphere_center[index], self.sphere_radius[index],
                           {position[k]: shape for k, shape in self._made.items()
                            if k in position})


def make_shapes(objects: Sequence[Object], columns: ObjectColumns | None = None) -> SceneShapes:
    """:func:`make_shape` of every object; the spheres that are only translated are
    columns of centres and radii (:class:`SceneShapes`), made without the per-object
    cost of their transforms.  ``columns``: the objects' (read here if None)."""
    if columns is None:
        columns = ObjectColumns.of(objects)
    n = len(objects)
    sphere = np.fromiter(map("sphere".__eq__, columns.kinds), dtype=bool, count=n)
    # clipped and bounded spheres are made one by one
    for limit in (columns.clips, columns.bounds):
        if sphere.any() and any(limit):
            sphere &= ~np.fromiter(map(bool, limit), bool, count=n)
    world_sphere = np.zeros(n, dtype=bool)
    sphere_center, sphere_radius = np.zeros((n, 3)), np.ones(n)
    plain = np.flatnonzero(sphere)
    if plain.size:
        params = list(compress(columns.params, sphere))
        # objects share their transform often (the identity of all untransformed ones)
        transforms, which = distinct_by_identity(list(compress(columns.transforms, sphere)))
        to_world = np.array(transforms, dtype=np.float64).reshape(len(transforms), 4, 4)
        translated = np.all(to_world[:, :3, :3] == np.eye(3), axis=(1, 2))[which]
        rows = plain[translated]
        world_sphere[rows] = True
        # the centre plus the translation: what the identity's products give, exactly
        sphere_center[rows] = (np.array(list(map(itemgetter("center"), params)), np.float64)
                               + to_world[which, :3, 3])[translated]
        sphere_radius[rows] = np.fromiter(map(itemgetter("radius"), params), np.float64,
                                          count=len(params))[translated]
    made = {k: make_shape(objects[k]) for k in np.flatnonzero(~world_sphere).tolist()}
    return SceneShapes(objects, world_sphere, sphere_center, sphere_radius, made)
