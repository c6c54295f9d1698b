"""Camera rays: POV-Ray's cameras, pixel centres and regular supersampling.

docs/povray-shading.md ("Rendering headless"): with ``-A`` POV-Ray traces one
ray through each pixel centre, ``x0 = (i+0.5)/W - 0.5``, ``y0 = 0.5 - (j+0.5)/H``,
for the perspective camera in direction ``normalize(D + x0*Right + y0*Up)`` from
the camera location.  ``aa=N`` replaces the centre by an ``N x N`` regular grid of
sub-pixel centres, ``(i + (a+0.5)/N)/W - 0.5``; each sample carries weight
``1/N^2``.  The grid is deterministic (no jitter), so a render is reproducible bit
for bit.  The other cameras map ``(x0, y0)`` to a ray as
``source/backend/render/tracepixel.cpp`` (CreateCameraRay, SetupCamera) does; a
fisheye or omnimax pixel outside its circle traces no ray (black).
"""
from __future__ import annotations

import numpy as np

from ddrlang.scene import EPSILON, Camera
from renderer.patterns.normals import shading_normals
from renderer.patterns.registry import DEFAULT_SETTINGS, PatternSettings
from renderer.vectors import normalize

#: POV-Ray's stand-in for an infinite distance (BOUND_HUGE, configbackend.h).
BOUND_HUGE = 2.0e10


def primary_rays(camera: Camera, width: int, height: int, rows: range, aa: int = 1,
                 pattern_settings: PatternSettings = DEFAULT_SETTINGS
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rays through the pixels of image ``rows`` (j from the top).

    Returns ``(origin (n,3), direction (n,3) unit, pixel (n,))`` where ``pixel``
    is ``j*width + i`` and the ``aa*aa`` samples of a pixel are consecutive
    (row-major in the pixel); ``pattern_settings`` are the scene's, for a camera's
    ``normal``.  ``x0`` depends only on the column and ``y0``
    only on the row, so each is computed once per column or row and each
    coordinate of the directions is one broadcast sum.
    """
    if camera.kind == "mesh":
        return _mesh_rays(camera, width, rows)
    if camera.kind != "perspective":
        return _projected_rays(camera, width, height, rows, aa)
    centres = (np.arange(aa) + 0.5) / aa  # sub-pixel sample positions in [0, 1)
    x0 = (np.arange(width)[:, None] + centres) / width - 0.5  # (column, sample column)
    y0 = 0.5 - (np.arange(rows.start, rows.stop)[:, None] + centres) / height  # (row, sample row)
    # column-major (renderer/vectors.py), one coordinate at a time over the axes
    # row, column, sample row, sample column, which beats a broadcast over xyz
    # (docs/design.md, "Measured speed ratios")
    direction = np.empty((len(rows) * width * aa * aa, 3), order="F")
    for k in range(3):
        coordinate = direction[:, k].reshape(len(rows), width, aa, aa)  # a view: contiguous
        np.add(x0[None, :, None, :] * camera.right[k], y0[:, None, :, None] * camera.up[k],
               out=coordinate)
        coordinate += camera.direction[k]
    direction = normalize(direction)
    if camera.normal is not None:  # CreateCameraRay: the normal bends each ray at (x0, y0, 0)
        screen = np.zeros((len(direction), 3))
        screen[:, 0] = np.broadcast_to(x0[None, :, None, :], (len(rows), width, aa, aa)).ravel()
        screen[:, 1] = np.broadcast_to(y0[:, None, :, None], (len(rows), width, aa, aa)).ravel()
        direction = shading_normals(camera.normal, screen, direction, pattern_settings)
    origin = np.empty_like(direction)
    origin[...] = camera.location
    pixel = np.repeat(np.arange(rows.start * width, rows.stop * width), aa * aa)
    return origin, direction, pixel


def shares_origin(camera: Camera) -> bool:
    """Whether every camera ray starts at the camera's location."""
    return camera.kind not in ("orthographic", "cylinder 3", "cylinder 4", "mesh")


def _mesh_rays(camera: Camera, width: int, rows: range):
    """A mesh camera's rays (CreateCameraRay, distribution 0): pixel ``(i, j)``'s k-th
    ray leaves the centroid of face ``max(j - 1, 0) * width + i`` of mesh k (POV-Ray
    moves the pixel's y by -0.5 and clips it at 0 before it truncates it) along the
    face's normal, first moved ``location.z`` along it, reversed where ``direction.z``
    is below -EPSILON, then through the mesh's transform.  A pixel whose face a mesh
    lacks has one ray fewer (none: black); ``aa`` does not apply."""
    columns = np.arange(width)
    face = (np.maximum(np.arange(rows.start, rows.stop) - 1, 0)[:, None] * width
            + columns[None, :]).ravel()
    pixel = (np.arange(rows.start, rows.stop)[:, None] * width + columns[None, :]).ravel()
    origins, directions, pixels, order = [], [], [], []
    for k, (corners, transform) in enumerate(camera.meshes[:camera.rays_per_pixel]):
        mine = np.flatnonzero(face < len(corners))
        p1, p2, p3 = (corners[face[mine], n] for n in range(3))
        centroid = (p1 + p2 + p3) / 3.0
        normal = np.cross(p3 - p1, p2 - p1)  # Compute_Mesh_Triangle, kept in single precision
        normal = (normal / np.linalg.norm(normal, axis=1, keepdims=True)
                  ).astype(np.float32).astype(np.float64)
        centroid = centroid + camera.location[2] * normal
        if camera.direction[2] < -EPSILON:
            normal = -normal
        linear = transform[:3, :3]
        origins.append(centroid @ linear.T + transform[:3, 3])
        directions.append(normalize(normal @ np.linalg.inv(linear)))  # MTransNormal
        pixels.append(pixel[mine])
        order.append(mine * camera.rays_per_pixel + k)  # a pixel's rays together
    rank = np.argsort(np.concatenate(order), kind="stable")
    return (np.concatenate(origins)[rank], np.ascontiguousarray(np.concatenate(directions)[rank]),
            np.concatenate(pixels)[rank])


#: Camera kinds whose right, up and direction POV-Ray normalises (SetupCamera).
_NORMALISED = ("fisheye", "omnimax", "ultra_wide_angle", "cylinder 1", "cylinder 2",
               "cylinder 3", "cylinder 4")
#: The widest omnimax aspect ratio before its picture is stretched.
_OMNIMAX_ASPECT = 1.283458


def _projected_rays(camera: Camera, width: int, height: int, rows: range, aa: int):
    """:func:`primary_rays` of the cameras other than the perspective one."""
    centres = (np.arange(aa) + 0.5) / aa
    u = (np.arange(width)[:, None] + centres) / width  # (column, sample column) in (0, 1)
    v = 1.0 - (np.arange(rows.start, rows.stop)[:, None] + centres) / height
    shape = (len(rows), width, aa, aa)
    u = np.broadcast_to(u[None, :, None, :], shape).ravel()
    v = np.broadcast_to(v[:, None, :, None], shape).ravel()
    pixel = np.repeat(np.arange(rows.start * width, rows.stop * width), aa * aa)
    right, up, direction = camera.right, camera.up, camera.direction
    right_length, up_length = float(np.linalg.norm(right)), float(np.linalg.norm(up))
    if camera.kind in _NORMALISED:
        right, up = right / right_length, up / up_length
        direction = direction / np.linalg.norm(direction)
    origin = np.broadcast_to(camera.location, (len(u), 3))
    keep = None
    radians = np.radians(camera.angle)
    kind = camera.kind
    if kind == "orthographic":
        origin = camera.location + _combine((u - 0.5, right), (v - 0.5, up))
        rays = np.broadcast_to(direction, (len(u), 3))
    elif kind in ("fisheye", "omnimax"):
        x0, y0 = 2.0 * u - 1.0, 2.0 * v - 1.0
        if kind == "fisheye":
            x0, y0 = x0 * right_length, y0 * up_length
        else:
            x0, y0 = _omnimax_stretch(x0, y0, right_length / up_length)
        radius = np.hypot(x0, y0)
        keep = radius <= 1.0
        with np.errstate(invalid="ignore", divide="ignore"):
            phi = np.where(radius == 0.0, 0.0, np.arcsin(np.clip(y0 / np.where(
                radius == 0.0, 1.0, radius), -1.0, 1.0)))
        phi = np.where((radius != 0.0) & (x0 < 0.0), np.pi - phi, phi)
        if kind == "fisheye":
            theta = radius * radians / 2.0
        else:
            theta = 1.411269 * radius - 0.09439 * radius ** 3 + 0.25674 * radius ** 5
        cx, sx, cy, sy = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)
        if kind == "omnimax":  # nothing below 45 degrees under the projection axis
            keep &= ~(sx * sy < np.tan(np.radians(135.0)) * cy)
        rays = _combine((cx * sy, right), (sx * sy, up), (cy, direction))
    elif kind == "panoramic":
        x0, y0 = (1.0 - u) * np.pi, np.pi / 2.0 * (2.0 * v - 1.0)
        with np.errstate(over="ignore"):
            ty = np.where(np.abs(np.pi / 2.0 - np.abs(y0)) < EPSILON,
                          np.sign(y0) * BOUND_HUGE, np.tan(y0))
        rays = _combine((np.cos(x0), right), (ty, up), (np.sin(x0), direction))
    elif kind == "spherical":  # latitude about right, then longitude about up
        latitude = _rotated(np.broadcast_to(direction, (len(u), 3)), right,
                            -(v - 0.5) * np.radians(camera.vertical_angle))
        rays = _rotated(latitude, up, (u - 0.5) * radians)
    elif kind == "ultra_wide_angle":
        x0 = (u - 0.5) * radians
        y0 = (v - 0.5) * radians * (up_length / right_length)
        rays = _combine((np.sin(x0), right), (np.sin(y0), up),
                        (np.cos(x0) * np.cos(y0), direction))
    else:  # cylinder 1 to 4: the axis along up (1, 3) or right (2, 4)
        number = int(kind[-1])
        x0, y0 = u - 0.5, v - 0.5
        if number in (1, 3):
            x0, y0 = x0 * radians, y0 * up_length
            side = _combine((np.sin(x0), right), (np.cos(x0), direction))
            if number == 1:
                rays = side + _combine((y0, up))
            else:
                rays, origin = side, camera.location + _combine((y0, up))
        else:
            x0, y0 = x0 * right_length, y0 * radians
            side = _combine((np.sin(y0), up), (np.cos(y0), direction))
            if number == 2:
                rays = side + _combine((x0, right))
            else:
                rays, origin = side, camera.location + _combine((x0, right))
    if keep is not None:
        keep = np.flatnonzero(keep)
        rays, origin, pixel = rays[keep], origin[keep], pixel[keep]
    direction = np.asfortranarray(normalize(np.asarray(rays, dtype=np.float64)))
    return np.asfortranarray(origin, dtype=np.float64), direction, pixel


def _combine(*terms) -> np.ndarray:
    """``sum(scalars[:, None] * vector)`` over ``(scalars (n,), vector (3,))`` terms."""
    return sum(np.asarray(scalars)[:, None] * vector for scalars, vector in terms)


def _rotated(vectors: np.ndarray, axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Each vector turned by its ``angle`` about ``axis`` (Rodrigues, right-handed, as
    Compute_Axis_Rotation_Transform)."""
    k = axis / np.linalg.norm(axis)
    cos, sin = np.cos(angle)[:, None], np.sin(angle)[:, None]
    return (vectors * cos + np.cross(k, vectors) * sin
            + (vectors @ k)[:, None] * k * (1.0 - cos))


def _omnimax_stretch(x0, y0, aspect: float):
    """The omnimax camera's fit of its circle into the picture (CreateCameraRay)."""
    if aspect > 1.0:
        if aspect > _OMNIMAX_ASPECT:
            return x0 * aspect / _OMNIMAX_ASPECT, (y0 - 1.0) / _OMNIMAX_ASPECT + 1.0
        return x0, (y0 - 1.0) / aspect + 1.0
    return x0, y0 / aspect
