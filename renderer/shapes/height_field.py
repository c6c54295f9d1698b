"""``height_field { "image" [water_level W] [smooth] }`` and ``height_field {
function W, H { ... } }`` (POV-Ray's heightfield.cpp).

The image's pixels are heights 0..65535 (image_height_at: a palette image's
index times 256, a grey one's value, an 8-bit colour one's red and green as
high and low byte), its rows turned so that the image's bottom is ``z = 0``;
a function's image is its values on a W x H grid over the unit square
(:func:`function_heights`);
the grid, one unit per pixel, is scaled into the unit cube.  Each cell is two
triangles, tested with heightfield.cpp's margins along the cells a ray crosses
(``_height_field_kernel``); ``smooth`` interpolates the corners' normals, as
POV-Ray stores them (in 16-bit integers).
"""
from __future__ import annotations

import numpy as np

from ddrlang.scene import FunctionPigment
from renderer.images import read_image
from renderer.patterns.registry import DEFAULT_SETTINGS, PatternSettings
from renderer.shapes.base import Shape, Transformed, box_bounds, box_sphere, register
from renderer.vectors import GREY

#: heightfield.cpp's margin of its bounding box in height.
HFIELD_OFFSET = 0.001


def image_heights(path: str) -> np.ndarray:
    """``(rows, columns)`` heights as Compute_HField keeps them: row 0 the image's
    bottom row, each an integer 0..65535 (``HF_VAL``)."""
    stored = read_image(path)
    pixels, indices = stored.pixels, stored.palette_indices()
    if indices is not None:
        heights = indices * 256.0
    else:
        top = np.float32(stored.top)
        values = pixels.astype(np.float32) / top
        if pixels.shape[2] < 3:
            heights = np.floor(values[..., 0] * np.float32(65535.0))
        elif pixels.dtype == np.uint16:
            heights = _grey_heights(values[..., :3])
        else:
            heights = np.floor((values[..., 0].astype(np.float64) * 256.0 + values[..., 1])
                               * 255.0)
    return np.ascontiguousarray(heights[::-1], dtype=np.float64)


def function_heights(function, width: int, height: int,
                     settings: PatternSettings = DEFAULT_SETTINGS) -> np.ndarray:
    """``(rows, columns)`` heights of a function's image as Make_Pattern_Image and
    image_height_at make them: pixel ``(j, i)`` is the function at ``x = j/(W-1)``,
    ``y = i/(H-1)``, ``z = 0`` (in a scene of ``settings``: those in effect where the
    height field is read), stored in 16 bits (``T(value * 65535)``, C's conversion:
    truncated, wrapping where out of range); a function of a pigment stores its red,
    green and blue so and gives their grey; row 0 the image's last (``y = 1``)."""
    from renderer.patterns.function import _pigment, function_at
    y, x = np.mgrid[0:height, 0:width]
    x, y = x.ravel() / (width - 1.0), y.ravel() / (height - 1.0)
    if isinstance(function.body, FunctionPigment):
        channels = _pigment(function.body, x, y, np.zeros_like(x), settings)[:, :3]
    else:
        channels = function_at(function, np.stack([x, y, np.zeros_like(x)], axis=1),
                               settings)[:, None]
    stored = _sixteen_bits(channels).astype(np.float32) / np.float32(65535.0)
    heights = (_grey_heights(stored) if stored.shape[1] == 3
               else np.trunc(stored[:, 0] * np.float32(65535.0)))
    return np.ascontiguousarray(heights.reshape(height, width)[::-1], dtype=np.float64)


def _grey_heights(channels: np.ndarray) -> np.ndarray:
    """The heights of 16-bit colours (float32 red, green, blue in the last axis), as
    image_height_at takes them: GREY_SCALE3 in double precision (its weights are
    doubles), times 65535, truncated -- a grey ``g`` of an integer ``k`` may so be
    ``k - 1``."""
    colour = channels.astype(np.float64)
    grey = GREY[0] * colour[..., 0] + GREY[1] * colour[..., 1] + GREY[2] * colour[..., 2]
    return np.trunc(grey * 65535.0)


def _sixteen_bits(values: np.ndarray) -> np.ndarray:
    """``unsigned short(float(value) * 65535.0f)`` as x86 code computes it: truncated
    to an int, then its low 16 bits."""
    scaled = values.astype(np.float32) * np.float32(65535.0)
    whole = np.trunc(np.clip(scaled, -2.0 ** 31, 2.0 ** 31 - 1)).astype(np.int64)
    return whole % 65536


def smooth_normals(heights: np.ndarray) -> np.ndarray:
    """smooth_height_field: at each grid point the sum of its (up to four) corner
    triangles' unit normals, made unit and stored as 16-bit integers
    (``(rows, columns, 3)``)."""
    rows, columns = heights.shape
    total = np.zeros((rows, columns, 3))
    z, x = np.mgrid[0:rows, 0:columns]
    for (ax, az), (bx, bz) in (((1, 0), (0, 1)), ((0, 1), (-1, 0)), ((-1, 0), (0, -1)),
                               ((0, -1), (1, 0))):
        x1, z1, x2, z2 = x + ax, z + az, x + bx, z + bz
        valid = ((x1 >= 0) & (x1 < columns) & (z1 >= 0) & (z1 < rows)
                 & (x2 >= 0) & (x2 < columns) & (z2 >= 0) & (z2 < rows))
        v0 = np.stack([x, heights, z], axis=-1).astype(np.float64)

        def corner(cx, cz):
            cx, cz = np.clip(cx, 0, columns - 1), np.clip(cz, 0, rows - 1)
            return np.stack([cx, heights[cz, cx], cz], axis=-1).astype(np.float64)
        normal = np.cross(corner(x2, z2) - v0, corner(x1, z1) - v0)
        with np.errstate(invalid="ignore"):  # a corner off the grid: left out below
            normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
        normal[normal[..., 1] < 0.0] *= -1.0
        total += np.where(valid[..., None], normal, 0.0)
    total /= np.linalg.norm(total, axis=-1, keepdims=True)
    return np.trunc(32767.0 * total)


@register("height_field")
class HeightField(Transformed, Shape):
    """The grid of heights in its own space (x: columns, z: rows, y: 0..65535),
    mapped into the unit cube before the object's transform."""

    def __init__(self, heights: np.ndarray, smooth: bool, water_level: float,
                 to_world: np.ndarray):
        rows, columns = heights.shape
        self.heights = heights
        grid = np.diag([1.0 / (columns - 1), 1.0 / 65536.0, 1.0 / (rows - 1), 1.0])
        self._to_world = to_world @ grid
        self._set_transform(self._to_world)
        self.most_hits = 2 * (rows - 1) * (columns - 1)
        self.lower = np.array([0.0, max(heights.min(), 65536.0 * water_level) - HFIELD_OFFSET,
                               0.0])
        self.upper = np.array([columns - 1.0, heights.max() + HFIELD_OFFSET, rows - 1.0])
        self.water = self.lower[1]
        self.normals = smooth_normals(heights) if smooth else None

    @classmethod
    def create(cls, params, to_world):
        if "function" in params:
            heights = function_heights(params["function"], *params["size"],
                                       PatternSettings.of_shape(params))
        else:
            heights = image_heights(params["image"])
        return cls(heights, params["smooth"], params["water_level"], to_world)

    def bounds(self):
        return box_bounds(self._to_world, self.lower, self.upper)

    def bounding_sphere(self):
        return box_sphere(self._to_world, self.lower, self.upper)

    def inside_bounds(self):
        """None: everything under the grid below its lowest point is inside."""
        return None

    def intersect(self, origin, direction, t_min, through=None):
        from renderer.shapes import _height_field_kernel
        p, d = self._ray_to_object(origin, direction)
        floor = np.broadcast_to(np.asarray(t_min, dtype=np.float64), (len(p),))
        return _height_field_kernel.intersect(np.ascontiguousarray(p), np.ascontiguousarray(d),
                                              np.ascontiguousarray(floor), self.heights,
                                              self.lower, self.upper)

    def normal(self, point, part):
        rows, columns = self.heights.shape
        if self.normals is None:  # the normal of the triangle hit
            cell, triangle = np.divmod(part, 2)
            z, x = np.divmod(cell, columns - 1)
            h = self.heights
            y1, y2, y3, y4 = h[z, x], h[z, x + 1], h[z + 1, x], h[z + 1, x + 1]
            first = triangle == 0
            n = np.column_stack([np.where(first, y1 - y2, y3 - y4), np.ones(len(part)),
                                 np.where(first, y1 - y3, y2 - y4)])
            return self._normal_to_world(n)
        local = self._point_to_object(point)
        x = np.minimum(local[:, 0].astype(np.int64), columns - 2)
        z = np.minimum(local[:, 2].astype(np.int64), rows - 2)
        fx, fz = local[:, 0] - x, local[:, 2] - z
        corners = [self._normal_to_world(self.normals[z + dz, x + dx])
                   for dz, dx in ((0, 0), (0, 1), (1, 0), (1, 1))]
        u, v = (1.0 - fx)[:, None], (1.0 - fz)[:, None]
        blend = (v * (u * corners[0] + fx[:, None] * corners[1])
                 + fz[:, None] * (u * corners[2] + fx[:, None] * corners[3]))
        return blend / np.linalg.norm(blend, axis=1)[:, None]

    def contains(self, point):
        local = self._point_to_object(point)
        rows, columns = self.heights.shape
        x, y, z = local[:, 0], local[:, 1], local[:, 2]
        within = (x >= 0.0) & (x < self.upper[0]) & (z >= 0.0) & (z < self.upper[2])
        below_top = y < self.upper[1]
        px = np.clip(np.nan_to_num(x).astype(np.int64), 0, columns - 2)
        pz = np.clip(np.nan_to_num(z).astype(np.int64), 0, rows - 2)
        fx, fz = x - px, z - pz
        h = np.maximum(self.heights, self.water)
        lower_triangle = fx + fz < 1.0
        y1 = np.where(lower_triangle, h[pz, px], h[pz + 1, px + 1])
        y2 = np.where(lower_triangle, h[pz, px + 1], h[pz + 1, px])
        y3 = np.where(lower_triangle, h[pz + 1, px], h[pz, px + 1])
        ox = np.where(lower_triangle, px, px + 1)
        oz = np.where(lower_triangle, pz, pz + 1)
        nx = np.where(lower_triangle, y1 - y2, y2 - y1)
        nz = np.where(lower_triangle, y1 - y3, y3 - y1)
        under = nx * (x - ox) + (y - y1) + nz * (z - oz) < 0.0
        return within & below_top & ((y < self.water) | under)
