"""A pattern's warps: POV-Ray 3.7's Warp_EPoint (``source/backend/pattern/warps.cpp``).

``PatternPigment.warps`` holds each warp with the transform written before it; the
point, already through ``to_pattern``, goes through each warp and then its
transform, in the list's order (POV-Ray's: the warp written last first).

- ``turbulence``: ``p + DTurbulence(p) * T`` per axis, with the warp's own octaves,
  omega and lambda (the same as classic turbulence, but where it is written);
- ``repeat``: the block of width ``w`` along the axis that holds the point is
  moved back to the first one, every other block mirrored by ``flip`` and each
  moved by the block's number times ``offset``;
- ``black_hole``: a point within ``radius`` of the centre moves towards it (away
  with ``inverse``) by ``min(1, strength ((radius - d) / radius)^falloff)`` of its
  offset; with ``repeat`` there is a centre in each block of that size, moved by
  the block's PatternRands draws times ``turbulence``;
- the mapping warps give a point the coordinates of a mapping, x and y its place on
  the surface, z its distance: ``planar`` (z the offset), ``cylindrical`` (the angle
  around y over 2 pi, y, the distance from y), ``spherical`` (the angle, the
  latitude, the distance from 0), ``toroidal`` (the two angles of a torus of
  ``major_radius``, the distance from its circle), each angle scaled by
  ``distance^dist_exp``, and ``cubic`` (each face of a cube to its place on the
  unfolded cube); an ``orientation`` other than z turns the result.  A point where
  the mapping has no angle (on its axis) stays where it is.
"""
from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from renderer.patterns.noise import EPSILON, hash3d, pattern_randoms, turbulence_warp

TWO_PI = 2.0 * np.pi
#: POV-Ray's bound on each coordinate of a warped point.
COORDINATE_LIMIT = 1.0e17
#: The range of a C int, which POV-Ray's block numbers are.
_INT_RANGE = (-2.0 ** 31, 2.0 ** 31 - 1)


def _turbulence(points: np.ndarray, params: Mapping) -> np.ndarray:
    return turbulence_warp(points, params["turbulence"], int(params["octaves"]),
                           float(params["omega"]), float(params["lambda"]))


def _repeat(points: np.ndarray, params: Mapping) -> np.ndarray:
    axis, width = int(params["axis"]), float(params["width"])
    block = np.floor(points[:, axis] / width).astype(np.float32)
    moved = points.copy()
    # POV-Ray's block number and width are single floats, and so is their product
    moved[:, axis] = points[:, axis] - (block * np.float32(width)).astype(np.float64)
    block = block.astype(np.float64)
    odd = (block.astype(np.int64) & 1) == 1
    flip = np.asarray(params["flip"], dtype=np.float64)
    flipped = moved[odd] * flip
    if flip[axis] < 0.0:
        flipped[:, axis] = width + flipped[:, axis]
    moved[odd] = flipped
    return moved + block[:, None] * np.asarray(params["offset"], dtype=np.float64)


def _black_hole(points: np.ndarray, params: Mapping) -> np.ndarray:
    center = np.broadcast_to(np.asarray(params["center"], dtype=np.float64),
                             points.shape).copy()
    repeat = params["repeat"]
    if repeat is not None:
        blocks = np.zeros(points.shape, dtype=np.int64)
        used = np.flatnonzero(repeat >= EPSILON)
        with np.errstate(invalid="ignore", over="ignore"):
            blocks[:, used] = np.clip(np.floor(points[:, used] / repeat[used]),
                                      *_INT_RANGE).astype(np.int64)
        if params["turbulence"] is not None:
            seed = hash3d(blocks[:, 0], blocks[:, 1], blocks[:, 2])
            center += pattern_randoms()[seed[:, None] + np.arange(3)] * params["turbulence"]
        center += repeat * blocks
    delta = points - center
    length = np.sqrt(delta[:, 0] * delta[:, 0] + delta[:, 1] * delta[:, 1]
                     + delta[:, 2] * delta[:, 2])
    radius = float(params["radius"])
    inside = length < radius
    if params["type"] != 0.0 or not inside.any():
        return points
    share = (radius - length[inside]) / radius
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        strength = np.power(share, float(params["falloff"])) * float(params["strength"])
    strength = np.minimum(np.nan_to_num(strength, nan=0.0), 1.0)  # inf * 0: no move
    moved = points.copy()
    moved[inside] += delta[inside] * (-strength if params["inverse"] else strength)[:, None]
    return moved


def _angle_around_y(x: np.ndarray, z: np.ndarray, length: np.ndarray) -> np.ndarray:
    """The angle of ``(x, z)`` from +x towards +z, 0 to 2 pi (0 or pi on the x axis),
    ``length`` its distance from 0 (not 0)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        theta = np.arccos(x / length)
    theta = np.where(z < 0.0, TWO_PI - theta, theta)
    return np.where(z == 0.0, np.where(x > 0.0, 0.0, np.pi), theta)


def _scaled_by_distance(angles: np.ndarray, distance: np.ndarray, exponent: float) -> np.ndarray:
    if exponent == 1.0:
        return angles * distance
    if exponent != 0.0:
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            return angles * np.power(distance, exponent)
    return angles


def _oriented(x: np.ndarray, y: np.ndarray, z: np.ndarray, params: Mapping) -> np.ndarray:
    """The mapped coordinates, turned by the warp's orientation unless it is z."""
    ox, oy, oz = (float(c) for c in params["orientation"])
    if (ox, oy, oz) == (0.0, 0.0, 1.0):
        return np.stack([x, y, z], axis=1)
    return np.stack([ox * z + oy * x + oz * x, ox * y + oy * -z + oz * y,
                     ox * -x + oy * y + oz * z], axis=1)


def _planar(points: np.ndarray, params: Mapping) -> np.ndarray:
    return _oriented(points[:, 0], points[:, 1], np.full(len(points), float(params["offset"])),
                     params)


def _cylindrical(points: np.ndarray, params: Mapping) -> np.ndarray:
    x, y, z = points.T
    length = np.sqrt(x * x + z * z)
    theta = _scaled_by_distance(_angle_around_y(x, z, length) / TWO_PI, length,
                                float(params["dist_exp"]))
    return np.where((length == 0.0)[:, None], points, _oriented(theta, y, length, params))


def _spherical(points: np.ndarray, params: Mapping) -> np.ndarray:
    x, y, z = points.T
    distance = np.sqrt(x * x + y * y + z * z)
    with np.errstate(invalid="ignore", divide="ignore"):
        x, y, z = x / distance, y / distance, z / distance
        phi = 0.5 + np.arcsin(np.clip(y, -1.0, 1.0)) / np.pi
    length = np.sqrt(x * x + z * z)
    theta = np.where(length == 0.0, 0.0, _angle_around_y(x, z, length) / TWO_PI)
    exponent = float(params["dist_exp"])
    theta = _scaled_by_distance(theta, distance, exponent)
    phi = _scaled_by_distance(phi, distance, exponent)
    return np.where((distance == 0.0)[:, None], points, _oriented(theta, phi, distance, params))


def _toroidal(points: np.ndarray, params: Mapping) -> np.ndarray:
    x, y, z = points.T
    length = np.sqrt(x * x + z * z)
    theta = (0.0 - _angle_around_y(x, z, length)) / -TWO_PI
    across = length - float(params["major_radius"])
    tube = np.sqrt(across * across + y * y)
    with np.errstate(invalid="ignore", divide="ignore"):
        phi = np.arccos(np.clip(-across / tube, -1.0, 1.0))
    phi = np.where(tube == 0.0, 0.0, phi)  # on the torus's circle (POV-Ray's NaN)
    phi = np.where(y > 0.0, TWO_PI - phi, phi) / TWO_PI
    exponent = float(params["dist_exp"])
    theta = _scaled_by_distance(theta, tube, exponent)
    phi = _scaled_by_distance(phi, tube, exponent)
    return np.where((length == 0.0)[:, None], points, _oriented(theta, phi, tube, params))


#: The unfolded cube's coordinates of a point on each face, POV-Ray's order of faces
#: (the first that holds the point: +x, +y, +z, -x, -y, -z), from the point's
#: coordinates with the face's axis made positive.
_THIRD = 1.0 / 3.0
_CUBE_FACES = (
    lambda x, y, z: (0.75 - 0.25 * (z / x + 1.0) / 2.0, _THIRD + _THIRD * (y / x + 1.0) / 2.0, x),
    lambda x, y, z: (0.25 + 0.25 * (x / y + 1.0) / 2.0, 1.0 - _THIRD * (z / y + 1.0) / 2.0, y),
    lambda x, y, z: (0.25 + 0.25 * (x / z + 1.0) / 2.0, _THIRD + _THIRD * (y / z + 1.0) / 2.0, z),
    lambda x, y, z: (0.25 * (z / x + 1.0) / 2.0, _THIRD + _THIRD * (y / x + 1.0) / 2.0, x),
    lambda x, y, z: (0.25 + 0.25 * (x / y + 1.0) / 2.0, _THIRD * (z / y + 1.0) / 2.0, y),
    lambda x, y, z: (1.0 - 0.25 * (x / z + 1.0) / 2.0, _THIRD + _THIRD * (y / z + 1.0) / 2.0, z),
)


def _cubic(points: np.ndarray, params: Mapping) -> np.ndarray:
    x, y, z = points.T
    ax, ay, az = np.abs(points).T
    face = np.select([(x >= 0) & (x >= ay) & (x >= az), (y >= 0) & (y >= ax) & (y >= az),
                      (z >= 0) & (z >= ax) & (z >= ay), (x < 0) & (x <= -ay) & (x <= -az),
                      (y < 0) & (y <= -ax) & (y <= -az)], np.arange(5), 5)
    moved = np.empty_like(points)
    for number, mapped in enumerate(_CUBE_FACES):
        on_face = face == number
        if on_face.any():
            fx, fy, fz = points[on_face].T
            axis = number % 3
            if number >= 3:  # the face's own coordinate made positive, as POV-Ray does
                fx, fy, fz = [-c if i == axis else c for i, c in enumerate((fx, fy, fz))]
            with np.errstate(invalid="ignore", divide="ignore"):
                moved[on_face] = np.stack(mapped(fx, fy, fz), axis=1)
    return moved


#: warp kind -> ``f(points, params) -> points``
WARPS = {"turbulence": _turbulence, "repeat": _repeat, "black_hole": _black_hole,
         "planar": _planar, "cylindrical": _cylindrical, "spherical": _spherical,
         "toroidal": _toroidal, "cubic": _cubic}


def warped_linear(linear: np.ndarray, warps) -> np.ndarray:
    """The 3x3 ``linear`` part of a pattern's transform followed by its warps'
    transforms: what a normal goes through (Warp_Normal skips the warps themselves)."""
    for _, matrix in warps:
        linear = matrix[:3, :3] @ linear
    return linear


def warped(points: np.ndarray, warps) -> np.ndarray:
    """``points`` through each ``(Warp, transform)`` of a pattern's warps in turn."""
    with np.errstate(invalid="ignore", over="ignore"):
        for warp, matrix in warps:
            points = WARPS[warp.kind](points, warp.params)
            points = points @ matrix[:3, :3].T + matrix[:3, 3]
    # POV-Ray's bound on the warped point; a point a mapping has no coordinates for
    # (0 / 0 at its centre, where POV-Ray's are NaN) goes to 0
    return np.clip(np.nan_to_num(points, nan=0.0), -COORDINATE_LIMIT, COORDINATE_LIMIT)
