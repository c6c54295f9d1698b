"""The renderer's :class:`ddrlang.scene.Geometry`: POV-Ray's ``trace`` and ``inside``,
evaluated while a scene is read, through the tracer's own intersectors.

``trace`` is POV-Ray's Find_Intersection of one ray (``source/core/scene/object.cpp``):
the nearest hit at ``MIN_ISECT_DEPTH`` or beyond among the object's flattened parts,
each a :func:`~renderer.shapes.make_shape` (CSG and ``clipped_by`` as its region keeps
the surface, ``bounded_by`` as ``Ray_In_Bound``).  The normal is the part's own
(:meth:`~renderer.shapes.base.Shape.normal`, not turned towards the ray), turned round
where the part is inverted, as Parse_Trace does for a solid (``INVERTED_FLAG``; a plane
inverts its equation instead, which turns the normal the same way; :data:`UNTURNED_KINDS`
keep theirs).  ``inside`` is the region's test
(:func:`~renderer.shapes.clipped.region_test`), each shape's POV-Ray ``Inside``.
"""
from __future__ import annotations

import numpy as np

from ddrlang.scene import NotIntersected, Object, Region, ShapeSpec
from renderer.patterns.registry import PatternSettings
from renderer.render import ARITHMETIC_ERRORS
from renderer.shapes import MIN_ISECT_DEPTH, SHAPES, make_shape
from renderer.shapes.clipped import region_test

#: The shapes whose traced normal ``inverse`` leaves as it is: those whose inverse POV-Ray
#: ignores (NonsolidObject::Invert), and the quadric, which 3.7 inverts twice (its
#: equation and its flag).
UNTURNED_KINDS = frozenset({"triangle", "polygon", "bicubic_patch", "quadric"})
#: How many objects' intersectors (and regions' tests) are kept for the next call:
#: a scene traces one declared object in a loop, often thousands of times.
KEPT = 64


class ShapeGeometry:
    """``trace`` and ``inside`` by the renderer's shapes, the intersectors of the
    objects last asked about kept (by the identity of what the front end passes)."""

    def __init__(self):
        self._intersectors: dict[int, tuple] = {}
        self._tests: dict[int, tuple] = {}

    def function_internals(self, number_of_waves: int, noise_generator: int):
        """The renderer's noise, pigments and patterns (ddrlang.scene.Geometry)."""
        from renderer.patterns.function import function_internals
        return function_internals(PatternSettings(number_of_waves, noise_generator))

    def trace(self, objects: tuple[Object, ...], start: np.ndarray,
              direction: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """(point, unit normal) of the nearest hit, or None (ddrlang.scene.Geometry)."""
        parts = _kept(self._intersectors, objects, lambda: [make_shape(obj) for obj in
                                                            map(_intersectable, objects)])
        origin, ray = start.reshape(1, 3), direction.reshape(1, 3)
        nearest, hit = np.inf, None
        with np.errstate(**ARITHMETIC_ERRORS):
            for obj, shape in zip(objects, parts):
                t, part = shape.intersect(origin, ray, MIN_ISECT_DEPTH)
                if t[0] < nearest:
                    nearest, hit = float(t[0]), (obj, shape, part)
            if hit is None:
                return None
            obj, shape, part = hit
            point = start + nearest * direction
            normal = shape.normal(point.reshape(1, 3), part)[0]
        if obj.inverted and obj.shape.kind not in UNTURNED_KINDS:
            normal = -normal
        return point, np.array(normal, dtype=np.float64)

    def inside(self, region: Region, point: np.ndarray) -> bool:
        """Whether ``point`` is in ``region`` (ddrlang.scene.Geometry)."""
        test = _kept(self._tests, region, lambda: region_test(_intersectable_region(region)))
        with np.errstate(**ARITHMETIC_ERRORS):
            return bool(test(point.reshape(1, 3))[0])


def _kept(table: dict, key_object, make):
    """What ``make()`` gives for ``key_object``, made once while it is kept."""
    kept = table.get(id(key_object))
    if kept is None or kept[0] is not key_object:
        if len(table) >= KEPT:
            table.clear()
        kept = table[id(key_object)] = (key_object, make())
    return kept[1]


def _intersectable(obj: Object) -> Object:
    """``obj``, NotIntersected where the renderer has no shape of its kind, of its
    clipping objects' or of its bounding objects'."""
    _check_kind(obj.shape, obj.features)
    if obj.clip is not None:
        _intersectable_region(obj.clip)
    for bound in obj.bounds:
        _intersectable_region(bound.inside)
        for surface in bound.surfaces:
            _intersectable(surface)
    return obj


def _intersectable_region(region: Region) -> Region:
    """``region``, NotIntersected where one of its shapes is of a kind the renderer lacks."""
    parts = getattr(region, "regions", None)
    if parts is None:
        _check_kind(region.shape)
    else:
        for part in parts:
            _intersectable_region(part)
    return region


def _check_kind(shape: ShapeSpec, features=()) -> None:
    """NotIntersected for a shape the renderer lacks, or one the front end read and
    left without parameters, named by its ddrlang.scene.Feature where ``features``
    hold it ("a height_field of a function")."""
    if shape.kind not in SHAPES:
        raise NotIntersected(f"the object '{shape.kind}'")
    if not shape.params:
        named = [feature.name for feature in features if shape.kind in feature.name]
        raise NotIntersected(named[0] if named else f"a {shape.kind} ddrc does not draw")
