"""``min_extent`` and ``max_extent``: an object's bounding box as POV-Ray 3.7 computes it.

POV-Ray gives the corners of the box it bounds the object with (each shape's
``Compute_BBox`` in ``source/core/shape/``), not the tightest box: a shape's box
in its own space is mapped by the shape's transform corner by corner and the box
of the eight corners taken (``Recompute_BBox``); a union's box is the box of its
children's.  The boxes are stored in single precision (``BBoxScalar``) as a lower
corner and a size, and ``max_extent`` is their sum in single precision, so both
are rounded here the same way.  Infinite shapes (planes) reach +-1e10 on every
axis (POV-Ray's ``BOUND_HUGE / 2``).
"""
from __future__ import annotations

import math

import numpy as np

from ddrlang import fonts
from ddrlang.scene import EPSILON

#: truetype.cpp's TTF_Tolerance: a glyph's box reaches this far beyond its faces.
TTF_TOLERANCE = 1e-6

#: POV-Ray's ``BOUND_HUGE / 2``: the extent of an infinite shape.
HALF_BOUND_HUGE = 1.0e10

#: configbackend.h's CRITICAL_LENGTH: a CSG intersection's box longer than this on an
#: axis is made the huge box.
CRITICAL_LENGTH = 1.0e6


class UnknownExtent(Exception):
    """An object whose box ddrc does not know (a shape it does not model yet)."""

    def __init__(self, kind: str):
        super().__init__(kind)
        self.kind = kind


def _axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """The rotation by ``angle`` radians about ``axis`` (POV-Ray's
    ``Compute_Axis_Rotation_Transform``, the map of ``vaxis_rotate``)."""
    axis = axis / np.linalg.norm(axis)
    c, s = math.cos(angle), math.sin(angle)
    cross = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                      [-axis[1], axis[0], 0.0]])
    return c * np.eye(3) + s * cross + (1.0 - c) * np.outer(axis, axis)


def _cylinder_frame(params: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The cylinder's own box, the unit one POV-Ray places with
    ``Compute_Coordinate_Transform``: (lower, upper, 4x4 map to object space)."""
    return _axis_frame(params["base"], params["cap"] - params["base"], params["radius"],
                       "a cylinder")


def _cone_frame(params: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The cone's own box as cone.cpp's Compute_Cone_Data makes it: the wider end at
    the top, the frame's origin at the apex the sides meet in, the box's bottom at
    the narrow end's height ``dist`` (equal ends: a cylinder's box)."""
    base, cap = params["base"], params["cap"]
    base_radius, cap_radius = params["base_radius"], params["cap_radius"]
    if abs(cap_radius - base_radius) < EPSILON:
        return _axis_frame(base, cap - base, base_radius, "a cone")
    if cap_radius < base_radius:  # the bigger end at the top
        base, cap, base_radius, cap_radius = cap, base, cap_radius, base_radius
    length = float(np.linalg.norm(cap - base))
    below = base_radius * length / (cap_radius - base_radius)
    total = below + length
    if (cap_radius - base_radius) * length / total < EPSILON:
        return _axis_frame(base, cap - base, base_radius, "a cone")
    axis = (cap - base) / length
    lower, upper, frame = _axis_frame(base - axis * below, axis * total, cap_radius, "a cone")
    return np.array([-1.0, -1.0, below / total]), upper, frame


def _axis_frame(origin, axis, radius: float, what: str):
    """The unit box (-1, -1, 0)-(1, 1, 1) placed along ``axis`` from ``origin`` with
    ``radius`` across, as ``Compute_Coordinate_Transform`` places it."""
    if np.count_nonzero(axis) != 1:
        # POV-Ray's box of an oblique cylinder is turned about the axis in a way the
        # frame below does not reproduce (measured: <1,-3,1> is off by 37 degrees)
        raise UnknownExtent(f"{what} whose axis is not along x, y or z")
    base = origin
    length = float(np.linalg.norm(axis))
    up = axis / length
    if abs(up[2]) > 1.0 - EPSILON:
        rotation = _axis_rotation(np.array([1.0, 0.0, 0.0]), 0.0 if up[2] > 0.0 else math.pi)
    else:
        rotation = _axis_rotation(np.array([-up[1], up[0], 0.0]), math.acos(up[2]))
    frame = np.eye(4)
    frame[:3, :3] = rotation @ np.diag([radius, radius, length])
    frame[:3, 3] = base
    return np.array([-1.0, -1.0, 0.0]), np.array([1.0, 1.0, 1.0]), frame


def _local_box(shape) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(lower, upper, map to object space) of a shape's own box; None if infinite."""
    params = shape.params
    if shape.kind == "sphere":
        r = params["radius"]
        return params["center"] - r, params["center"] + r, np.eye(4)
    if shape.kind == "box":
        return params["corner1"], params["corner2"], np.eye(4)
    if shape.kind == "cylinder":
        return _cylinder_frame(params)
    if shape.kind == "cone":
        return _cone_frame(params)
    if shape.kind == "triangle":
        corners = np.array([params["a"], params["b"], params["c"]])
        return corners.min(axis=0) - EPSILON, corners.max(axis=0) + EPSILON, np.eye(4)
    if shape.kind == "superellipsoid":  # superellipsoid.cpp's box, whatever the exponents
        return np.full(3, -1.0001), np.full(3, 1.0001), np.eye(4)
    if shape.kind == "plane":
        return None
    if shape.kind == "torus":  # torus.cpp: the ring in the xz plane, minor radius high
        outer, minor = params["major"] + params["minor"], params["minor"]
        return np.array([-outer, -minor, -outer]), np.array([outer, minor, outer]), np.eye(4)
    if shape.kind == "prism":
        return params["lower"], params["upper"], np.eye(4)
    if shape.kind == "blob":
        return _blob_box(params)
    raise UnknownExtent(f"the object '{shape.kind}'")


def _blob_box(params) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """blob.cpp's Compute_BBox: the box of the bounding spheres of the components of
    positive strength, each a sphere's own (a cylinder's or a transformed
    component's sphere is not reproduced)."""
    positive = params["strength"] > 0.0
    if not positive.any():
        raise UnknownExtent("a blob with no component of positive strength")
    moved = params["cylinder"][positive] | np.array(
        [not np.array_equal(t, np.eye(4)) for t in params["transform"][positive]])
    if moved.any():
        raise UnknownExtent("a blob with a cylinder or a component of its own transform")
    centres = params["centre"][positive]
    radii = np.sqrt(params["radius2"][positive])[:, None]
    return (centres - radii).min(axis=0), (centres + radii).max(axis=0), np.eye(4)


def _is_similarity(linear: np.ndarray) -> bool:
    gram = linear.T @ linear
    return bool(np.allclose(gram, gram[0, 0] * np.eye(3), rtol=1e-12, atol=1e-15))


def _mapped_box(lower, upper, transform) -> tuple[np.ndarray, np.ndarray]:
    """The box of the eight corners of ``[lower, upper]`` mapped by ``transform``."""
    linear = transform[:3, :3]
    corners = np.array([[(upper if i & bit else lower)[k] for k, bit in enumerate((1, 2, 4))]
                        for i in range(8)])
    mapped = corners @ linear.T + transform[:3, 3]
    return (np.maximum(mapped.min(axis=0), -HALF_BOUND_HUGE),
            np.minimum(mapped.max(axis=0), HALF_BOUND_HUGE))


def _text_box(primitive) -> tuple[np.ndarray, np.ndarray]:
    """A text's box: POV-Ray makes each glyph an object of a union (a space's box
    is the point where it stands), bounds the union by their boxes, and maps that
    box by each transform after (the tilt, then the scene's: composed here into
    one, which is exact for scales and translations)."""
    depth = primitive.shape.params["thickness"]
    glyphs = primitive.shape.params["boxes"]
    if not len(glyphs):
        raise UnknownExtent("a text with no characters")
    lowers, sizes = _stored(
        np.column_stack([glyphs[:, 0], glyphs[:, 1], np.full(len(glyphs), -TTF_TOLERANCE)]),
        np.column_stack([glyphs[:, 2], glyphs[:, 3], np.full(len(glyphs), depth + TTF_TOLERANCE)]))
    lower = lowers.min(axis=0).astype(np.float64)
    upper = (lowers + sizes).max(axis=0).astype(np.float64)
    tilt = fonts.tilt_transform()
    lower, size = _stored(*_mapped_box(*_stored_corners(lower, upper), tilt))
    return _mapped_box(lower.astype(np.float64), (lower + size).astype(np.float64),
                       primitive.transform @ np.linalg.inv(tilt))


def _stored_corners(lower, upper):
    stored, size = _stored(lower, upper)
    return stored.astype(np.float64), (stored + size).astype(np.float64)


def _primitive_box(primitive) -> tuple[np.ndarray, np.ndarray]:
    if primitive.shape.kind == "text":
        return _text_box(primitive)
    if primitive.shape.kind == "bicubic_patch":  # bezier.cpp: its moved control points' box
        points = (primitive.shape.params["points"].reshape(-1, 3) @ primitive.transform[:3, :3].T
                  + primitive.transform[:3, 3])
        return points.min(axis=0), points.max(axis=0)
    box = _local_box(primitive.shape)
    if box is None:
        return np.full(3, -HALF_BOUND_HUGE), np.full(3, HALF_BOUND_HUGE)
    lower, upper, frame = box
    transform = primitive.transform @ frame
    linear = transform[:3, :3]
    if primitive.shape.kind == "sphere" and _is_similarity(linear):
        # POV-Ray moves a sphere's centre and scales its radius until it is
        # scaled unevenly: its box stays the tight one
        center = linear @ primitive.shape.params["center"] + transform[:3, 3]
        radius = primitive.shape.params["radius"] * abs(np.linalg.det(linear)) ** (1 / 3)
        return center - radius, center + radius
    return _mapped_box(lower, upper, transform)


def _stored(lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The box as POV-Ray stores it: lower corner and size in single precision."""
    return lower.astype(np.float32), (upper - lower).astype(np.float32)


def bounding_box(obj) -> tuple[np.ndarray, np.ndarray]:
    """The (lower corner, size) POV-Ray stores for ``obj`` (a ddrlang.evaluate_objects
    Primitive or Group), both float32."""
    if obj.clip or getattr(obj, "inverted", False):
        raise UnknownExtent("an inverted or clipped object")
    children = getattr(obj, "children", None)
    if children is None:
        return _stored(*_primitive_box(obj))
    if obj.kind == "intersection":
        return _intersection_box(children)
    if not children:
        raise UnknownExtent("a union with no objects")
    boxes = [bounding_box(child) for child in children]
    lower = np.min([b[0] for b in boxes], axis=0).astype(np.float64)
    upper = np.max([b[0] + b[1] for b in boxes], axis=0).astype(np.float64)
    return _stored(lower, upper)


def _intersection_box(children) -> tuple[np.ndarray, np.ndarray]:
    """csg.cpp's box of an intersection (or a difference): the common part of its
    children's boxes, those of inverted children and height fields left out, a
    plane's the half-space it bounds along an axis (Compute_Plane_Min_Max); empty,
    or longer than CRITICAL_LENGTH on an axis, the huge box."""
    lower, upper = np.full(3, -2 * HALF_BOUND_HUGE), np.full(3, 2 * HALF_BOUND_HUGE)
    for child in children:
        kind = getattr(getattr(child, "shape", None), "kind", None)
        if getattr(child, "inverted", False) or kind == "height_field":
            continue
        if kind == "quadric":
            raise UnknownExtent("a quadric in a CSG intersection")
        if kind == "plane":
            low, high = _plane_half_space(child)
        else:
            stored, size = bounding_box(child)
            low, high = stored.astype(np.float64), (stored + size).astype(np.float64)
        lower, upper = np.maximum(lower, low), np.minimum(upper, high)
    if np.any(lower > upper) or np.any(upper - lower > CRITICAL_LENGTH):
        # no common part: the box stays the huge one it was made with
        return _stored(np.full(3, -HALF_BOUND_HUGE), np.full(3, HALF_BOUND_HUGE))
    return _stored(lower, upper)


def _plane_half_space(plane) -> tuple[np.ndarray, np.ndarray]:
    """Compute_Plane_Min_Max: huge on every axis but the one the plane's normal lies
    along (POV-Ray moves a plane's normal and distance by its translations,
    rotations and scales: the plane in the scene's space)."""
    linear, offset = plane.transform[:3, :3], plane.transform[:3, 3]
    normal = np.linalg.inv(linear).T @ plane.shape.params["normal"]
    normal /= np.linalg.norm(normal)
    point = linear @ (plane.shape.params["normal"] * plane.shape.params["distance"]) + offset
    distance = float(normal @ point)
    lower, upper = np.full(3, -HALF_BOUND_HUGE), np.full(3, HALF_BOUND_HUGE)
    for axis in range(3):
        if all(abs(normal[other]) < EPSILON for other in range(3) if other != axis):
            if normal[axis] > 0.0:
                upper[axis] = distance
            else:
                lower[axis] = -distance
    return lower, upper


def min_extent(obj) -> tuple[float, float, float]:
    lower, _ = bounding_box(obj)
    return tuple(float(c) for c in lower)


def max_extent(obj) -> tuple[float, float, float]:
    lower, size = bounding_box(obj)
    return tuple(float(c) for c in lower + size)
