"""The shape interface, its registry, and what the shapes share.

A scene object names its shape by a keyword and a dict of parameters
(:class:`ddrlang.scene.ShapeSpec`); :data:`SHAPES` maps the keyword to the
class that reads those parameters (:meth:`Shape.create`), so neither the
tracer nor this module knows any one shape.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ddrlang.scene import EPSILON
from renderer.vectors import dot, dot_each, normalize, take_rows, times

DEPTH_TOLERANCE = 1e-6
CLOSE_TOLERANCE = 1e-6
CONE_TOLERANCE = 1e-9
MAX_DISTANCE = 1e7
#: POV-Ray's MIN_ISECT_DEPTH: nearer intersections do not count (frame.h).
MIN_ISECT_DEPTH = 1e-4

#: A world axis-aligned box: (lower (3,), upper (3,)).
Bounds = tuple[np.ndarray, np.ndarray]

#: The tests of renderer.shapes._loose_kernel, the compiled twins of these shapes'
#: ``intersect`` (:meth:`Shape.kernel_form`).
KERNEL_SPHERE, KERNEL_BOX, KERNEL_CYLINDER, KERNEL_TRIANGLE = 1, 2, 3, 4


@dataclass(frozen=True)
class KernelForm:
    """A shape as the compiled loose-shape tests take it (renderer.loose): which
    test, its numbers, and how a world ray reaches the shape's space."""

    kind: int  # KERNEL_SPHERE ...
    values: tuple[float, ...]  # the test's numbers (renderer.shapes._loose_kernel)
    #: the rays in the shape's space are ``times(origin, linear) + offset`` and
    #: ``times(direction, linear)`` (``linear`` None: a translation, or with
    #: ``offset`` None too, world rays)
    offset: np.ndarray | None = None
    linear: np.ndarray | None = None
    #: numpy's ``(origin, direction) -> (p, d)`` into the shape's space where
    #: ``linear`` is given, to check the kernel's against
    to_object: Callable | None = None


class Shape(ABC):
    """One primitive in world space, prepared for vectorised ray tests."""

    #: The scene keyword this class renders, set by :func:`register`.
    kind: ClassVar[str]
    #: The most times one line can cross the surface: the bound on the successive
    #: hits a clipped shape (CSG, ``clipped_by``) tests along a ray.
    most_hits: ClassVar[int]

    @classmethod
    @abstractmethod
    def create(cls, params: Mapping, to_world: np.ndarray) -> Shape:
        """The shape from its scene parameters (``ShapeSpec.params``, already
        checked by the evaluator) and its ``4x4`` object-to-world transform."""

    @abstractmethod
    def bounds(self) -> Bounds | None:
        """The world axis-aligned box that holds every point of the shape,
        or None for an unbounded shape (a plane)."""

    @abstractmethod
    def intersect(self, origin: np.ndarray, direction: np.ndarray, t_min: float | np.ndarray,
                  through: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray | None]:
        """For ``n`` rays (``(n,3)`` world origins, unit world directions): the
        nearest hit distance ``t > t_min`` (``inf`` for a miss) and which part
        was hit (``None`` for one-part shapes).  ``t_min``: one for all rays or
        ``(n,)``, one per ray (a clipped shape's next hit after a rejected one).
        ``through``: a point on every ray's line, or None."""

    @abstractmethod
    def normal(self, point: np.ndarray, part: np.ndarray | None) -> np.ndarray:
        """``(n,3)`` unit world normals at world hit points, not flipped
        towards the viewer."""

    @abstractmethod
    def contains(self, point: np.ndarray) -> np.ndarray:
        """``(n,)`` bool: POV-Ray's ``Inside`` at ``(n,3)`` world points, with its
        tolerances, for the shape as written (a plane's inside is the half-space
        its normal points away from; a triangle has none)."""

    def uv(self, point: np.ndarray, part: np.ndarray | None) -> np.ndarray:
        """``(n,2)`` uv coordinates at world hit points (uv_mapping): POV-Ray's
        ObjectBase::UVCoord, the world x and y, unless a shape has its own
        (:data:`renderer.drawable.UV_SHAPES` lists those ddrc has)."""
        return point[:, :2].copy()

    def inside_bounds(self) -> Bounds | None:
        """A world box that holds the shape's inside (:meth:`contains`), or None where
        the inside is unbounded: the box of the surface unless a shape says otherwise."""
        return self.bounds()

    def inside(self, point: np.ndarray, inverted: bool = False) -> np.ndarray:
        """``(n,)`` bool: the CSG inside test, ``inverse`` flipping :meth:`contains`
        (a shape whose inverse is another test, a plane's, overrides this; one
        with no inside keeps none when inverted)."""
        return self.contains(point) != inverted

    def as_region_part(self) -> Shape:
        """The shape as a CSG part or a clipped shape: itself, unless its hits along a
        ray are others there (a julia_fractal reports its first hit only unless it is
        one, as POV-Ray's ``IS_CHILD_OBJECT`` and clip tests decide)."""
        return self

    def kernel_form(self) -> KernelForm | None:
        """The shape for the compiled tests of loose shapes (renderer.loose), which
        give exactly :meth:`intersect`'s depths and parts; None where they have none."""
        return None

    def bounding_sphere(self) -> tuple[np.ndarray, float] | None:
        """World (centre, radius) of the sphere that culls rays before the
        exact test, or None to test every ray.  The default encloses
        :meth:`bounds`; a shape overrides it where a tighter sphere is known."""
        box = self.bounds()
        if box is None:
            return None
        lower, upper = box
        return 0.5 * (lower + upper), float(0.5 * np.linalg.norm(upper - lower))


#: Shape classes by scene keyword (``ShapeSpec.kind``), filled by :func:`register`.
SHAPES: dict[str, type[Shape]] = {}


def register(kind: str):
    """Class decorator: render scene shapes of keyword ``kind`` with this class."""
    def add(cls: type[Shape]) -> type[Shape]:
        if kind in SHAPES:
            raise ValueError(f"two shape classes for {kind!r}: {SHAPES[kind].__name__} "
                             f"and {cls.__name__}")
        cls.kind = kind
        SHAPES[kind] = cls
        return cls
    return add


class Transformed:
    """Mixin for shapes intersected in an object space: ray in, normal out."""

    def _set_transform(self, to_world: np.ndarray) -> None:
        inverse = np.linalg.inv(to_world)
        self._inv_linear = np.ascontiguousarray(inverse[:3, :3])
        # matmul with a transposed (non-contiguous) 3x3 is much slower (docs/design.md)
        self._inv_linear_t = np.ascontiguousarray(inverse[:3, :3].T)
        self._inv_offset = inverse[:3, 3].copy()
        self._translation_only = bool(np.array_equal(self._inv_linear, np.eye(3)))

    def _kernel_form(self, kind: int, values) -> KernelForm:
        """The kernel form of test ``kind`` with ``values``, the rays in object space."""
        values = tuple(float(value) for value in values)
        if self._translation_only:
            return KernelForm(kind, values, offset=self._inv_offset)
        return KernelForm(kind, values, self._inv_offset, self._inv_linear_t,
                          self._ray_to_object)

    def _ray_to_object(self, origin, direction):
        """Object-space origin and (unnormalised) direction: t is unchanged."""
        if self._translation_only:
            return origin + self._inv_offset, direction
        return (times(origin, self._inv_linear_t) + self._inv_offset,
                times(direction, self._inv_linear_t))

    def _point_to_object(self, point):
        return times(point, self._inv_linear_t) + self._inv_offset

    def _normal_to_world(self, normal_object):
        """Inverse transpose: ``n_world = Minv^T n_object``, normalised."""
        return normalize(times(normal_object, self._inv_linear))


class HitList:
    """Mixin for shapes that find all their hits along a ray at once (``_hits``:
    ``(n, most_hits)`` depths, ``inf`` where there are fewer, and their parts): the
    nearest beyond ``t_min`` is the hit, and the hits of the last rays asked are kept,
    since a clipped shape asks again along the rays whose hit its region rejected
    (``renderer.shapes.clipped``), and POV-Ray's list of hits is the same."""

    _last = None  # the rays of the last search, sorted, and their hits

    def _known_hits(self, origin, direction):
        """:meth:`_hits`, or, for rays all among those of the last search, its hits."""
        rays = np.ascontiguousarray(np.hstack([origin, direction]))
        keys = rays.view(np.dtype((np.void, rays.dtype.itemsize * 6))).ravel()
        last = self._last
        if last is not None and len(keys) and len(last[0]):
            known_keys, order, depths, parts = last
            at = np.minimum(np.searchsorted(known_keys, keys), len(known_keys) - 1)
            if np.all(known_keys[at] == keys):
                rows = order[at]
                return depths[rows], parts[rows]
        depths, parts = self._hits(origin, direction)
        order = np.argsort(keys)
        self._last = (keys[order], order, depths, parts)
        return depths, parts

    def intersect(self, origin, direction, t_min, through=None):
        depths, parts = self._known_hits(origin, direction)
        floor = np.reshape(t_min, (-1, 1)) if np.ndim(t_min) else t_min
        later = np.where(depths > floor, depths, np.inf)
        nearest = np.argmin(later, axis=1)
        rows = np.arange(len(origin))
        return later[rows, nearest], parts[rows, nearest]


def box_corners(to_world: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """``(8,3)`` world corners of the object-space box ``[lower, upper]``."""
    corners = np.array([[x, y, z] for x in (lower[0], upper[0]) for y in (lower[1], upper[1])
                        for z in (lower[2], upper[2])])
    return corners @ to_world[:3, :3].T + to_world[:3, 3]


def box_bounds(to_world: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> Bounds:
    """World axis-aligned box around the object-space box ``[lower, upper]``."""
    corners = box_corners(to_world, lower, upper)
    return corners.min(axis=0), corners.max(axis=0)


def box_sphere(to_world: np.ndarray, lower: np.ndarray, upper: np.ndarray):
    """World bounding sphere of the object-space box ``[lower, upper]``."""
    centre = to_world[:3, :3] @ (0.5 * (lower + upper)) + to_world[:3, 3]
    half = 0.5 * (upper - lower)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    radius = np.max(np.linalg.norm((signs * half) @ to_world[:3, :3].T, axis=1))
    return centre, float(radius)


class ObjectBox:
    """Mixin for shapes that hold their object-space box ``[_lower, _upper]`` and
    their object-to-world ``_to_world``: the world box and bounding sphere of it."""

    _to_world: np.ndarray
    _lower: np.ndarray
    _upper: np.ndarray

    def bounds(self) -> Bounds:
        return box_bounds(self._to_world, self._lower, self._upper)

    def bounding_sphere(self) -> tuple[np.ndarray, float]:
        return box_sphere(self._to_world, self._lower, self._upper)


class Bounded:
    """A finite shape behind a bounding sphere: only rays that pass near it are
    intersected exactly (POV-Ray bounds objects with boxes for the same reason)."""

    #: Above this share of candidate rays, the exact test on all rays is cheaper.
    DENSE = 0.6

    def __init__(self, shape: Shape, centre: np.ndarray, radius: float):
        self.shape = shape
        self.centre = centre
        self.radius2 = (radius * (1.0 + 1e-9) + 1e-9) ** 2

    def candidates(self, origin, direction, through=None):
        """(n,) bool: the rays whose line passes within the bounding sphere and
        which do not start beyond it (only tested without ``through``)."""
        if through is not None:
            to_centre = self.centre - through
            along = dot_each(direction, to_centre)
            return to_centre @ to_centre - along * along <= self.radius2
        to_centre = self.centre[None, :] - origin
        along = dot(to_centre, direction)
        miss2 = dot(to_centre, to_centre) - along ** 2
        return (miss2 <= self.radius2) & (along * np.abs(along) > -self.radius2)

    def bounds(self) -> Bounds | None:
        return self.shape.bounds()

    def intersect(self, origin, direction, t_min, through=None):
        near = self.candidates(origin, direction, through)
        count = int(near.sum())
        if count > self.DENSE * len(origin):
            return self.shape.intersect(origin, direction, t_min)
        return intersect_rows(self.shape, origin, direction, t_min, np.flatnonzero(near))

    def normal(self, point, part):
        return self.shape.normal(point, part)


def intersect_rows(shape: Shape, origin, direction, t_min, rows: np.ndarray):
    """``shape.intersect`` of the rays ``rows`` only, scattered back: ``inf`` and
    part 0 for the others (the rays a bounding sphere or a bound lets pass)."""
    t = np.full(len(origin), np.inf)
    part = None
    if rows.size:
        floor = t_min[rows] if np.ndim(t_min) else t_min
        t_rows, part_rows = shape.intersect(take_rows(origin, rows), take_rows(direction, rows),
                                            floor)
        t[rows] = t_rows
        if part_rows is not None:
            part = np.zeros(len(origin), dtype=part_rows.dtype)
            part[rows] = part_rows
    return t, part
