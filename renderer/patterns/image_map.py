"""``image_map`` and ``bump_map``: an image's colours on a surface, or its greys as
the heights that bend the normal; POV-Ray 3.7's image_map, bump_map and map_pos
(``source/backend/support/imageutil.cpp``).

A point in the pigment's space goes to the image's pixel coordinates by the map
type (planar 0: x to the right and y up over the unit square; spherical 1,
cylindrical 2 and torus 5 by angles), is wrapped into the image (``once``: off it,
the colour is POV-Ray's clear ``rgbt <1, 1, 1, 1>``) and read there, with
``interpolate`` 2 (bilinear), 3 (bicubic) or 4 (normalized distance) mixing the
pixels around it.  The file's values are decoded as POV-Ray decodes them (the
gamma a PNG's sRGB or gAMA chunk names, else the scene's rule, ``gamma`` over
both) and encoded in the scene's working gamma.  The result is the weights of
the pigment's unit leaves: ``(n, 3)`` rgb, or ``(n, 5)`` rgb, filter, transmit.

A bump map reads the image (as stored, unless ``gamma`` says otherwise) at the
point and at one pixel left and right of the row below it, takes their greys
(or, with ``use_index``, a palette image's indices) times ``bump_size`` as the
heights of a triangle and turns the normal by the triangle's normal.
"""
from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache

import numpy as np

from ddrlang.scene import EPSILON
from renderer.images import read_image
from renderer.vectors import normalize

#: The colour POV-Ray gives a point off the image (image_map: "return clear").
OFF_IMAGE = (1.0, 1.0, 1.0, 0.0, 1.0)
#: The torus map's major radius (ImageData.Gradient[X]).
TORUS_RADIUS = 1.0
#: map_type values.
PLANAR, SPHERICAL, CYLINDRICAL, TORUS = 0, 1, 2, 5
#: POV-Ray's greyscale weights of red, green and blue (base/colour.h).
GREY = (0.297, 0.589, 0.114)


def _srgb_decoded(x: np.ndarray) -> np.ndarray:
    return np.where(x <= 0.04045, x / 12.92, np.power((np.maximum(x, 0.04045) + 0.055) / 1.055,
                                                         2.4))


def _decoded(x: np.ndarray, gamma: float) -> np.ndarray:
    """Stored values in [0, 1] as light: sRGB for gamma 0, else ``x ** gamma``."""
    return _srgb_decoded(x) if gamma == 0.0 else np.power(x, gamma)


def _file_gamma(chunks: dict, params: Mapping) -> float:
    """The gamma that decodes the file (0: sRGB): the scene's ``gamma``, else a PNG's
    sRGB or gAMA chunk (its encoding gamma, in units of 1e-5), else the scene's rule."""
    if params["gamma_override"] or not chunks:
        return float(params["decode_gamma"])
    if b"sRGB" in chunks:
        return 0.0
    if b"gAMA" in chunks:
        return 1.0 / (int.from_bytes(chunks[b"gAMA"][:4], "big") / 100000.0)
    return float(params["decode_gamma"])


@lru_cache(maxsize=16)
def _rgbft(path: str, override: float, decode: float, working: float) -> np.ndarray:
    """The image as POV-Ray holds it: ``(rows, columns, 6)`` rgb in working values
    (float32, as POV-Ray keeps colours), filter 0, transmit ``1 - alpha``, and a
    palette image's index (-1 for other images)."""
    stored = read_image(path)
    values = stored.pixels.astype(np.float64) / stored.top
    channels = values.shape[2]
    colour = values[..., :3] if channels >= 3 else np.repeat(values[..., :1], 3, axis=2)
    gamma = _file_gamma(stored.chunks, {"gamma_override": override, "decode_gamma": decode})
    light = _decoded(colour, gamma)
    if working != 1.0:
        light = np.power(light, 1.0 / working)
    out = np.zeros(values.shape[:2] + (6,))
    out[..., :3] = light.astype(np.float32)
    if channels in (2, 4):
        out[..., 4] = 1.0 - values[..., -1]
    indices = stored.palette_indices()
    out[..., 5] = -1.0 if indices is None else indices
    return out


def image_of(params: Mapping) -> np.ndarray:
    """The decoded image an image_map's parameters name (read once per process)."""
    return _rgbft(str(params["image"]), float(params["gamma_override"]),
                  float(params["decode_gamma"]), float(params["working_gamma"]))


def _angle(x: np.ndarray, z: np.ndarray, length: np.ndarray) -> np.ndarray:
    """The angle from +x in the x-z plane, 0 to 2 pi, as the mappers compute it."""
    theta = np.arccos(np.clip(x / np.where(length == 0.0, 1.0, length), -1.0, 1.0))
    theta = np.where(z < 0.0, 2.0 * np.pi - theta, theta)
    return np.where(z == 0.0, np.where(x > 0.0, 0.0, np.pi), theta)


def _mapped(points: np.ndarray, map_type: int, once: bool, width: int, height: int
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The mappers: ``(u, v, on)``, u and v in pixel units before the wrap."""
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    on = np.ones(len(points), dtype=bool)
    if map_type == PLANAR:  # Gradient <1, -1, 0>: x gives u, y gives v
        if once:
            on &= (x >= 0.0) & (x <= 1.0) & (y >= 0.0) & (y <= 1.0)
        return np.fmod(x * width, width), np.fmod(y * height, height), on
    if map_type == TORUS:
        length = np.sqrt(x * x + z * z)
        on &= length != 0.0
        theta = -_angle(x, z, length)
        across = length - TORUS_RADIUS
        radius = np.sqrt(across * across + y * y)
        phi = np.arccos(np.clip(-across / np.where(radius == 0.0, 1.0, radius), -1.0, 1.0))
        phi = np.where(y > 0.0, 2.0 * np.pi - phi, phi)
        return -theta / (2.0 * np.pi) * width, phi / (2.0 * np.pi) * height, on
    length = np.sqrt(x * x + y * y + z * z)
    on &= length != 0.0
    safe = np.where(length == 0.0, 1.0, length)
    x, z = x / safe, z / safe
    across = np.sqrt(x * x + z * z)
    theta = _angle(x, z, across) / (2.0 * np.pi)
    if map_type == SPHERICAL:
        phi = 0.5 + np.arcsin(np.clip(y / safe, -1.0, 1.0)) / np.pi
        return np.where(across == 0.0, 0.0, theta) * width, phi * height, on
    # cylindrical
    if once:
        on &= (y >= 0.0) & (y <= 1.0)
    on &= across != 0.0
    return theta * width, np.fmod(y * height, height), on


def _wrap(value: np.ndarray, limit: float) -> np.ndarray:
    """POV-Ray's wrap: into [0, limit)."""
    wrapped = np.fmod(value, limit)
    wrapped = np.where(wrapped < 0.0, wrapped + limit, wrapped)
    return np.where(wrapped >= limit, 0.0, wrapped)


def _pixels(image: np.ndarray, x: np.ndarray, y: np.ndarray, once: bool) -> np.ndarray:
    """no_interpolation: the pixels at ``(x, y)`` (clamped to the edge for ``once``,
    else wrapped)."""
    rows, columns = image.shape[:2]
    if once:
        column = np.clip(np.where(x < 0.0, 0, x), 0, columns - 1).astype(np.int64)
        row = np.clip(np.where(y < 0.0, 0, y), 0, rows - 1).astype(np.int64)
    else:
        column = _wrap(x, float(columns)).astype(np.int64)
        row = _wrap(y, float(rows)).astype(np.int64)
    return image[row, column]


def _corner_factors(kind: int, p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """bilinear or norm_dist: ``(n, 4)`` factors of the corners (x, y), (x-1, y),
    (x, y-1), (x-1, y-1)."""
    if kind == 2:
        return np.stack([p * q, (1 - p) * q, p * (1 - q), (1 - p) * (1 - q)], axis=1)
    squares = np.stack([(1 - p) ** 2 + (1 - q) ** 2, p * p + (1 - q) ** 2,
                        (1 - p) ** 2 + q * q, p * p + q * q], axis=1)
    exact = squares == 0.0  # on a pixel's corner: that pixel alone
    weights = 1.0 / np.where(exact, 1.0, squares)
    weights = np.where(exact.any(axis=1, keepdims=True), exact.astype(np.float64), weights)
    return weights / weights.sum(axis=1, keepdims=True)


def _cubic(fraction: np.ndarray) -> np.ndarray:
    """The bicubic factors of the four pixels around (``cubic``), ``(n, 4)``."""
    p, q = fraction, 1.0 - fraction
    return np.stack([-0.5 * p * q * q, 0.5 * q * (q * (3 * p + 1) + 1),
                     0.5 * p * (p * (3 * q + 1) + 1), -0.5 * q * p * p], axis=1)


def _sampled(image: np.ndarray, x: np.ndarray, y: np.ndarray, kind: int,
             once: bool) -> np.ndarray:
    """image_colour_at: the rgbft at pixel coordinates ``(x, y)`` by ``interpolate``."""
    if kind == 0:
        return _pixels(image, x, y, once)
    x, y = x + 0.5, y + 0.5
    column, row = np.trunc(x), np.trunc(y)
    if kind == 3:
        across, down = _cubic(x - column), _cubic(y - row)
        total = np.zeros((len(x), image.shape[2]))
        for i in range(4):
            for j in range(4):
                total += ((across[:, i] * down[:, j])[:, None]
                          * _pixels(image, column + i - 2, row + j - 2, once))
        return total
    factors = _corner_factors(kind, x - column, y - row)
    total = np.zeros((len(x), image.shape[2]))
    for k, (dx, dy) in enumerate(((0, 0), (-1, 0), (0, -1), (-1, -1))):
        total += factors[:, k:k + 1] * _pixels(image, column + dx, row + dy, once)
    return total


def _image_coordinates(image: np.ndarray, points: np.ndarray, params: Mapping
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """map_pos: the points' pixel coordinates ``(x, y)`` in the image, wrapped, and
    whether each is on it."""
    rows, columns = image.shape[:2]
    once = bool(params["once"])
    u, v, on = _mapped(points, int(params["map_type"]), once, columns, rows)
    x, y = u + EPSILON, v + EPSILON
    if once:
        on &= (x >= 0.0) & (x < columns) & (y >= 0.0) & (y < rows)
    return _wrap(x, float(columns)), _wrap(-y, float(rows)), on


def image_map_weights(points: np.ndarray, params: Mapping, leaves: int) -> np.ndarray:
    """``(n, leaves)`` weights of an image_map's unit leaves at ``points`` (pattern
    space): the image's rgb, and its filter and transmit when ``leaves`` is 5."""
    image = image_of(params)
    x, y, on = _image_coordinates(image, points, params)
    colour = np.empty((len(points), 5))
    colour[:] = OFF_IMAGE
    kept = np.flatnonzero(on)
    colour[kept] = _sampled(image, x[kept], y[kept], int(params["interpolate"]),
                            bool(params["once"]))[:, :5]
    colour[kept, 3] += params["filter_all"]
    colour[kept, 4] += params["transmit_all"]
    return colour[:, :leaves]


def material_map_weights(points: np.ndarray, params: Mapping, textures: int) -> np.ndarray:
    """``(n, textures)`` weights of a material_map's textures at ``points`` (pattern
    space), POV-Ray's material_map: 1 for the texture of the pixel's palette index (an
    image without a palette: its red times 255, truncated), taken modulo their number
    when above it and the last one at it; the first off the image."""
    image = image_of(params)
    x, y, on = _image_coordinates(image, points, params)
    number = np.zeros(len(points), dtype=np.int64)
    kept = np.flatnonzero(on)
    pixel = _pixels(image, x[kept], y[kept], bool(params["once"]))
    number[kept] = np.where(pixel[:, 5] >= 0.0, pixel[:, 5], np.trunc(pixel[:, 0] * 255.0))
    number = np.where(number > textures, number % textures, number)
    weights = np.zeros((len(points), textures))
    weights[np.arange(len(points)), np.minimum(number, textures - 1)] = 1.0
    return weights


def _into(value: np.ndarray, limit: int) -> np.ndarray:
    """One step back into [0, limit) (bump_map's neighbours of a pixel)."""
    return np.where(value < 0.0, value + limit, np.where(value >= limit, value - limit, value))


def bumped_normals(points: np.ndarray, normals: np.ndarray, params: Mapping,
                   amount: float) -> np.ndarray:
    """bump_map: ``normals`` (pattern space) turned by the image's heights at ``points``
    (unchanged off the image)."""
    image = image_of(params)
    rows, columns = image.shape[:2]
    x, y, on = _image_coordinates(image, points, params)
    kept = np.flatnonzero(on)
    x, y = x[kept], y[kept]
    below = _into(y + 1.0, rows)
    samples = [(x, y), (_into(x - 1.0, columns), below)]
    samples.append((_into(samples[1][0] + 2.0, columns), below))
    kind, once = int(params["interpolate"]), bool(params["once"])
    heights = []
    for at_x, at_y in samples:
        colour = _sampled(image, at_x, at_y, kind, once)
        grey = sum(w * colour[:, k] for k, w in enumerate(GREY))
        heights.append((np.trunc(colour[:, 5]), grey))
    # greys unless use_index, and where a sample has no index (not a palette image)
    greys = np.logical_or.reduce([index == -1 for index, _ in heights]) | (
        not params["use_index"])
    h1, h2, h3 = (amount * np.where(greys, grey, index) for index, grey in heights)
    # the triangle (0, h1, 0), (-1, h2, 1), (1, h3, 1): its normal
    edge1 = np.stack([np.ones_like(h1), h1 - h2, -np.ones_like(h1)], axis=1)
    edge2 = np.stack([2.0 * np.ones_like(h1), h3 - h2, np.zeros_like(h1)], axis=1)
    bump = normalize(np.cross(edge2, edge1))
    up = normals[kept]
    across = np.cross(up, np.array([0.0, 1.0, 0.0]))
    length = np.linalg.norm(across, axis=1)
    vertical = length < EPSILON
    if vertical.any():
        upward = np.abs(up[:, 1] - 1.0) < EPSILON
        up = up.copy()
        up[vertical] = np.where(upward[vertical, None], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0])
        across[vertical] = [1.0, 0.0, 0.0]
        length = np.where(vertical, 1.0, length)
    across = across / length[:, None]
    third = normalize(np.cross(across, up))
    out = normals.copy()
    out[kept] = across * bump[:, :1] + up * bump[:, 1:2] - third * bump[:, 2:3]
    return out
