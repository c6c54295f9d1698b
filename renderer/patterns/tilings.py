"""POV-Ray 3.7's ``tiling`` pattern: the X-Z plane filled with repeating tiles
(``tiling_pattern`` and its tilings, ``source/backend/pattern/pattern.cpp``), with
its constants and order of operations.  As POV-Ray's comment puts it: with one kind
of tile, 1 is the outside and 0 the most inside; with several kinds, each has its
share of the values.  ddrc draws the tilings 1 (squares), 2 (hexagons), 3 (triangles),
4 (lozenges), 5 (rhombuses), 6 (rectangles), 7 (octagons and squares), 8 (squares and
triangles), 9 (hexagons and triangles) and 10 (offset squares)."""
from __future__ import annotations

import numpy as np

from renderer.patterns.registry import register

#: sqrt(3) and sqrt(3)/2 as POV-Ray writes them
SQRT3 = 1.7320508075688772935274463415059
SQRT3_2 = 0.86602540378443864676372317075294
#: sqrt(2) and sqrt(2)/2 as POV-Ray writes them
SQRT2 = 1.4142135623730950488016887242097
SQRT2_2 = 0.70710678118654752440084436210485
#: tiling_rectangle's moves of each unit cell of its 4x4 repeat (x + 4 z), and whether
#: the rectangle there lies along x (1) or z (0); cells past the repeat (a coordinate
#: rounded up to 4) are not moved
_RECTANGLE_CELLS = np.array([(0, 1, 1), (2, 0, 0), (2, 0, 0), (3, 0, 1), (0, 1, 1),
                             (1, 2, 1), (3, 1, 0), (3, 1, 0), (0, 2, 0), (1, 2, 1),
                             (2, 3, 1), (4, 2, 0), (1, 3, 0), (1, 3, 0), (2, 3, 1),
                             (3, 4, 1)] + [(0, 0, 1)] * 5, dtype=np.float64)
#: tiling_octa_square's floor of the octagons' values ("magic number!", its comment says)
_OCTAGON_FLOOR = 0.500000000001


def _square(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Tiling 1: squares, their distance from the centre along x or z."""
    def across(c):
        c = np.abs(c)
        c = c - np.floor(c)
        return 2.0 * np.abs(c - 0.5)
    return np.maximum(across(x), across(z))


def _in_repeat(x: np.ndarray, z: np.ndarray, width: float, shift: float):
    """x (moved by ``shift``) and z taken into their repeat, [0, width) x [0, sqrt 3)
    (``x - width floor(x / width)`` is POV-Ray's ``x - floor(x)`` for width 1)."""
    x = x + shift
    return x - width * np.floor(x / width), z - SQRT3 * np.floor(z / SQRT3)


def _hexagon(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Tiling 2: hexagons."""
    x, z = _in_repeat(x, z, 3.0, 0.5)
    z = np.where(z > SQRT3_2, SQRT3 - z, z)
    right = x > 1.5
    x, z = np.where(right, x - 1.5, x), np.where(right, SQRT3_2 - z, z)
    corner = (SQRT3 * x + z) < SQRT3_2
    x, z = np.where(corner, 0.5 - x, x), np.where(corner, SQRT3_2 - z, z)
    x = np.where(x > 1.0, 2.0 - x, x)
    dist1 = 1.0 - (z / SQRT3_2)
    dist2 = 1.0 - ((SQRT3 * x + z - SQRT3_2) / SQRT3)
    return np.maximum(0.0, np.minimum(1.0, np.maximum(dist1, dist2)))


def _steep(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Where ``z / x > sqrt 3`` (x not 0)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return (x != 0.0) & (np.divide(z, np.where(x != 0.0, x, 1.0)) > SQRT3)


def _triangle(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Tiling 3: triangles, pointing up (values to 1/2) and down (from 1/2)."""
    x, z = _in_repeat(x, z, 1.0, 0.0)
    upper = z > SQRT3_2
    z = np.where(upper, SQRT3 - z, z)
    delta = upper.astype(np.float64)
    x = np.where(x > 0.5, 1.0 - x, x)
    turned = _steep(x, z)
    delta = np.where(turned, 1.0 - delta, delta)
    on_axis = x == 0.0
    z = np.where(turned | on_axis, SQRT3_2 - z, z)
    x = np.where(turned, 0.5 - x, np.where(on_axis, 0.5, x))
    dist1 = 1.0 - (z * 2 * SQRT3)
    dist2 = 1.0 - ((SQRT3 * x - z) * SQRT3)
    return delta / 2.0 + 0.5 * np.maximum(dist1, dist2)


def _lozenge_value(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The lozenge's value in the lower half of its repeat (POV-Ray's rhombus ends
    the same way, "in fact, IT IS")."""
    folded = (2.0 * z) > SQRT3_2
    x, z = np.where(folded, 1.5 - x, x), np.where(folded, SQRT3_2 - z, z)
    x = np.where(x > 0.75, x - 1.0, x)
    turned = _steep(x, z)
    x, z = np.where(turned, 0.5 - x, x), np.where(turned, SQRT3_2 - z, z)
    dist1 = 1.0 - (z * 4.0 * SQRT3 / 3.0)
    dist2 = 1.0 - (np.abs(SQRT3 * x - z) * SQRT3 * 2.0 / 3.0)
    return np.maximum(dist1, dist2)


def _lozenge(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Tiling 4: lozenges."""
    x, z = _in_repeat(x, z, 1.0, 0.0)
    upper = z > SQRT3_2
    return _lozenge_value(np.where(upper, x + 0.5, x), np.where(upper, z - SQRT3_2, z))


def _rhombus(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Tiling 5: rhombuses of three orientations, a third of the values each."""
    x, z = _in_repeat(x, z, 3.0, 0.5)
    upper = z > SQRT3_2
    z = np.where(upper, SQRT3 - z, z)
    delta = np.where(upper, 2.0, 0.0)
    right = x > 1.5
    x, z = np.where(right, x - 1.5, x), np.where(right, SQRT3_2 - z, z)
    delta = np.where(right, 2.0 - delta, delta)
    left = x < 0.5
    x = np.where(left, 1.0 - x, x)
    delta = np.where(left, 2.0 - delta, delta)
    x = x - 0.5
    turned = _steep(x, z) | (x == 0.0)  # the vertical turned onto the horizontal
    x, z = (np.where(turned, (x / 2.0) + (z * SQRT3_2), x),
            np.where(turned, (z / 2.0) - (x * SQRT3_2), z))
    delta = np.where(turned, 1.0, delta)
    answer = _lozenge_value(x, z) / 3.0 + delta / 3.0
    return np.maximum(0.0, np.minimum(1.0, answer))


def _rectangle(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Tiling 6: 2x1 rectangles, along x (values from 1/2) and along z (to 1/2)."""
    x = x - 4.0 * np.floor(x / 4.0)
    z = z - 4.0 * np.floor(z / 4.0)
    cell = _RECTANGLE_CELLS[np.trunc(x).astype(np.int64) + np.trunc(z).astype(np.int64) * 4]
    x, z, delta = x - cell[:, 0], z - cell[:, 1], cell[:, 2]
    along = delta == 1.0
    x, z = (np.where(along, 2 * np.abs(x - 0.5), 2 * (np.maximum(np.abs(x), 0.5) - 0.5)),
            np.where(along, 2 * (np.maximum(np.abs(z), 0.5) - 0.5), 2 * np.abs(z - 0.5)))
    return np.abs(np.maximum(x, z) / 2.0 + delta / 2)


def _octa_square(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Tiling 7: octagons (values above 1/2) and the squares between them."""
    def folded(c):
        c = c - (SQRT2 + 1.0) * np.floor(c / (SQRT2 + 1.0))
        return np.abs(c - (SQRT2_2 + 0.5))
    x, z = folded(x), folded(z)
    x, z = np.maximum(x, z), np.minimum(x, z)
    dist1 = 1.0 - z
    dist2 = (SQRT2 + SQRT2_2 - (x + z)) / SQRT2
    return np.where((x + z) < SQRT2_2, (x + z) / SQRT2,
                    np.maximum(_OCTAGON_FLOOR, np.maximum(dist1, dist2)))


def _square_triangle(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Tiling 8: rows of squares (values from 2/3) between rows of triangles."""
    x = x - np.floor(x)
    z = z - (2.0 + SQRT3) * np.floor(z / (SQRT3 + 2.0))
    upper = z > SQRT3_2 + 1.0
    z = np.where(upper, z - (SQRT3_2 + 1.0), z)
    x = np.where(upper, x + np.where(x > 0.5, -0.5, 0.5), x)
    x = np.where(x > 0.5, 1.0 - x, x)
    z = z - 1.0
    turned = _steep(x, z) | (x == 0.0)
    tz = np.where(turned, SQRT3_2 - z, z)
    tx = np.where(turned, np.where(x == 0.0, 0.5, 0.5 - x), x)
    dist1 = 1.0 - (2 * tz * SQRT3)
    dist2 = 1.0 - ((SQRT3 * tx - tz) * SQRT3)
    triangle = (turned.astype(np.float64) + np.maximum(dist1, dist2)) / 3.0
    sz = np.where(z < -0.5, -1.0 - z, z)
    sx = np.where(x > 0.5, 1.0 - x, x)
    across = np.minimum(2 + 2 * SQRT3 * np.abs(sx), 3.0)
    down = np.minimum(2 + 2 * SQRT3 * np.abs(sz), 3.0)
    square = (5.0000001 - np.minimum(across, down)) / 3.0  # POV-Ray's "magic number"
    return np.where(z > 0.0, triangle, square)


def _hexa_triangle(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Tiling 9: hexagons (values from 2/3) and the triangles between them."""
    x = x + 0.5
    x = x - 2.0 * np.floor(x / 2.0)
    z = z - 2.0 * SQRT3 * np.floor(z / (SQRT3 * 2.0))
    upper = z > SQRT3
    z = np.where(upper, z - SQRT3, z)
    x = np.where(upper, x + np.where(x < 1.0, 1.0, -1.0), x)
    mirrored = z > SQRT3_2
    z = np.where(mirrored, SQRT3 - z, z)
    delta = mirrored.astype(np.float64)
    x = np.where(x > 1.0, 2.0 - x, x)
    dist1 = 1.0 - (z * 2 * SQRT3)
    dist2 = 1.0 + ((SQRT3 * x + z) - SQRT3_2) * SQRT3
    triangle = (delta + np.maximum(dist1, dist2)) / 3.0
    dist1 = 2 + 2 * (z * SQRT3)
    dist2 = 2 + 2 * (SQRT3 * x + z - SQRT3_2) * SQRT3_2
    hexagon = np.maximum(5.0 - np.minimum(dist1, dist2), 2.0000001) / 3.0
    return np.where((SQRT3 * x + z) < SQRT3_2, triangle, hexagon)


def _square_offset(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Tiling 10: squares, every other row moved by half a square."""
    z = z - 2.0 * np.floor(z / 2.0)
    moved = z > 1.0
    x, z = np.where(moved, x + 0.5, x), np.where(moved, z - 1.0, z)
    x = x - np.floor(x)
    return np.maximum(2 * np.abs(x - 0.5), 2 * np.abs(z - 0.5))


#: the tilings ddrc draws, by number
TILINGS = {1: _square, 2: _hexagon, 3: _triangle, 4: _lozenge, 5: _rhombus, 6: _rectangle,
           7: _octa_square, 8: _square_triangle, 9: _hexa_triangle, 10: _square_offset}


@register("tiling")
def tiling(points: np.ndarray, params) -> np.ndarray:
    """``tiling N``: tiling ``N`` (``params["tiling"]``) at the points' x and z."""
    return TILINGS[int(params["tiling"])](points[:, 0], points[:, 2])
