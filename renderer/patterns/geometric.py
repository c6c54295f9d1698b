"""The patterns made of coordinates alone: POV-Ray 3.7's ``checker_pattern``,
``hexagon_pattern``, ``brick_pattern``, ``gradient_pattern``, ``radial_pattern``,
``onion_pattern``, ``leopard_pattern``, ``spiral1_pattern``, ``spiral2_pattern``,
``boxed_pattern``, ``cylindrical_pattern``, ``spherical_pattern``,
``planar_pattern``, ``quilted_pattern`` and ``mandel_pattern``
(``source/backend/pattern/pattern.cpp``), with its constants and its order of
operations, so that cell edges fall where POV-Ray puts them.
``average`` has no values of its own: its entries are mixed by weight
(``renderer.patterns.blend``).
"""
from __future__ import annotations

import math

import numpy as np

from renderer.patterns.registry import register

#: POV-Ray's EPSILON: the checker's cells start this far before each integer.
EPSILON = 1e-10
#: The hexagon grid: half a triangle's width, and its height sqrt(3)/2, as POV-Ray writes them.
HEXAGON_X, HEXAGON_Z = 0.5, 0.866025404
#: 6 * sqrt(3)/2, the height of the hexagon grid's repeat (POV-Ray's literal)
HEXAGON_REPEAT = 5.196152424
# hexagon_pattern's tables: the colour of a grid block by its row zm, for the columns
# xm in {0, 5} and {2, 3}, and below / above the diagonal of the columns {1, 4}
_HEX_OUTER = np.array([0, 1, 1, 2, 2, 0])
_HEX_INNER = np.array([2, 2, 0, 0, 1, 1])
_HEX_BELOW = np.array([0, 2, 1, 0, 2, 1])
_HEX_ABOVE = np.array([2, 1, 0, 2, 1, 0])


def clip_density(r: np.ndarray) -> np.ndarray:
    """POV-Ray's CLIP_DENSITY: ``1 - r`` inside [0, 1], 1 below, 0 above."""
    return np.where(r < 0.0, 1.0, np.where(r > 1.0, 0.0, 1.0 - r))


def triangle_wave(value: np.ndarray) -> np.ndarray:
    """POV-Ray's Triangle_Wave: 0 -> 1 -> 0 over each unit."""
    offset = np.where(value >= 0.0, value - np.floor(value),
                      value + 1.0 + np.floor(np.abs(value)))
    return np.where(offset >= 0.5, 2.0 * (1.0 - offset), 2.0 * offset)


def _fraction(value: np.ndarray) -> np.ndarray:
    """``value - (int) value``, moved into [0, 1) (brick_pattern's steps)."""
    fraction = value - np.trunc(value)
    return np.where(fraction < 0.0, fraction + 1.0, fraction)


@register("checker")
def checker(points, params):
    total = (np.floor(points[:, 0] + EPSILON) + np.floor(points[:, 1] + EPSILON)
             + np.floor(points[:, 2] + EPSILON))
    return (total.astype(np.int64) & 1).astype(np.float64)


@register("hexagon")
def hexagon(points, params):
    x = np.abs(points[:, 0])
    z = points[:, 2]
    z = np.where(z < 0.0, HEXAGON_REPEAT - np.abs(z), z)  # no mirror image across x
    xs, zs = x / HEXAGON_X, z / HEXAGON_Z
    xs = xs - np.floor(xs / 6.0) * 6.0
    zs = zs - np.floor(zs / 6.0) * 6.0
    xm = np.fmod(np.floor(xs), 6.0).astype(np.int64)
    zm = np.fmod(np.floor(zs), 6.0).astype(np.int64)
    xl, zl = xs - xm, zs - zm
    xl = np.where((xm + zm) % 2 == 1, 1.0 - xl, xl)  # blocks whose edge slopes down
    xl = np.where(xl == 0.0, 0.0001, xl)
    below = zl / xl < 1.0
    diagonal = np.where(below, _HEX_BELOW[zm], _HEX_ABOVE[zm])
    value = np.where((xm == 0) | (xm == 5), _HEX_OUTER[zm],
                     np.where((xm == 2) | (xm == 3), _HEX_INNER[zm], diagonal))
    return value.astype(np.float64)


@register("brick")
def brick(points, params):
    mortar = float(params["mortar"])
    width, height, depth = (float(c) for c in params["size"])
    fudge = EPSILON + mortar
    x, y, z = points[:, 0] + fudge, points[:, 1] + fudge, points[:, 2] + fudge
    mortar_x, mortar_y, mortar_z = mortar / width, mortar / height, mortar / depth
    in_layer = _fraction(y / height) <= mortar_y  # the mortar between rows
    row = _fraction((y / height) * 0.5)
    odd = row <= 0.5
    ends = np.where(odd, _fraction(x / width) <= mortar_x,
                    _fraction(x / width + 0.5) <= mortar_x)
    faces = np.where(odd, _fraction(z / depth + 0.5) <= mortar_z,
                     _fraction(z / depth) <= mortar_z)
    return np.where(in_layer | ends | faces, 0.0, 1.0)


@register("gradient")
def gradient(points, params):
    g = params["direction"]
    value = points[:, 0] * g[0] + points[:, 1] * g[1] + points[:, 2] * g[2]
    return np.where(value > 1.0, np.fmod(value, 1.0), value)


@register("radial")
def radial(points, params):
    x, z = points[:, 0], points[:, 2]
    on_axis = (np.abs(x) < 0.001) & (np.abs(z) < 0.001)
    return np.where(on_axis, 0.25, 0.25 + (np.arctan2(x, z) + math.pi) / (2.0 * math.pi))


@register("onion")
def onion(points, params):
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    return np.fmod(np.sqrt(x * x + y * y + z * z), 1.0)


@register("leopard")
def leopard(points, params):
    total = np.sin(points[:, 0]) + np.sin(points[:, 1]) + np.sin(points[:, 2])
    value = total / 3.0
    return value * value


def _spiral_turn(points, arms: float) -> np.ndarray:
    """``z + rad + arms * phi / 2pi``: the spirals' coordinate about the z axis."""
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    rad = np.sqrt(x * x + y * y)
    sine = np.arcsin(np.clip(y / np.where(rad == 0.0, 1.0, rad), -1.0, 1.0))
    phi = np.where(rad == 0.0, 0.0,
                   np.where(x < 0.0, 3.0 * (math.pi / 2) - sine, math.pi / 2 + sine))
    return z + rad + arms * phi / (2.0 * math.pi), rad


@register("spiral1")
def spiral1(points, params):
    return _spiral_turn(points, float(params["arms"]))[0]


@register("spiral2")
def spiral2(points, params):
    turn, rad = _spiral_turn(points, float(params["arms"]))
    return triangle_wave(rad) + triangle_wave(turn)


@register("boxed")
def boxed(points, params):
    return clip_density(np.maximum(np.abs(points[:, 0]),
                                   np.maximum(np.abs(points[:, 1]), np.abs(points[:, 2]))))


@register("cylindrical")
def cylindrical(points, params):
    x, z = points[:, 0], points[:, 2]
    return clip_density(np.sqrt(x * x + z * z))


@register("spherical")
def spherical(points, params):
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    return clip_density(np.sqrt(x * x + y * y + z * z))


@register("planar")
def planar(points, params):
    return clip_density(np.abs(points[:, 1]))


#: POV-Ray's 1/sqrt(3/4), as its pattern.cpp writes it.
INV_SQRT_3_4 = 1.154700538


def quilt_offsets(points: np.ndarray, params) -> np.ndarray:
    """Each point's offset from the centre of its unit cube, scaled by POV-Ray's
    quilt_cubic of its length (``control0``, ``control1``: the cubic's inner
    control values, 1 by default)."""
    offset = points - _povray_floor(points) - 0.5
    t = np.sqrt(offset[:, 0] * offset[:, 0] + offset[:, 1] * offset[:, 1]
                + offset[:, 2] * offset[:, 2])
    p1, p2 = float(params.get("control0", 1.0)), float(params.get("control1", 1.0))
    it = 1.0 - t
    itsqrd, tsqrd = it * it, t * t
    cubic = (t * tsqrd + 3.0 * t * itsqrd * p1 + 3.0 * tsqrd * it * p2) * INV_SQRT_3_4
    return offset * cubic[:, None]


def _povray_floor(value: np.ndarray) -> np.ndarray:
    """POV-Ray's FLOOR macro (texture.h), floor computed from the positive side."""
    return np.where(value >= 0.0, np.floor(value), 0.0 - np.floor(0.0 - value) - 1.0)


@register("quilted")
def quilted(points, params):
    offset = np.abs(quilt_offsets(points, params))
    return (offset[:, 0] + offset[:, 1] + offset[:, 2]) / 3.0


def _fractal_exterior(kind: int, factor: float, iterations: np.ndarray, most: int, a, b):
    """FractalPattern::ExteriorColour: the value where the orbit escapes."""
    if kind == 0:
        return np.full(len(a), factor)
    if kind == 1:
        return iterations / most
    if kind in (7, 8):
        period = int(factor) if kind == 7 else int(1 + factor)
        return (iterations % period) / factor
    return {2: a, 3: b, 4: a * a, 5: b * b, 6: np.sqrt(a * a + b * b)}[kind] * factor


def _fractal_interior(kind: int, factor: float, a, b, least2):
    """FractalPattern::InteriorColour: the value where the orbit stays (type 6 is
    POV-Ray's ``a*a+b*b * factor``, as written)."""
    if kind == 0:
        return np.full(len(a), factor)
    if kind == 6:
        return a * a + b * b * factor
    return {1: np.sqrt(least2), 2: a, 3: b, 4: a * a, 5: b * b}[kind] * factor


def _mandel_step(a, b, x, y):
    """z -> z^2 + c (Mandel2Pattern)."""
    return a * a - b * b + x, 2.0 * a * b + y


def _magnet_square(a, b, numerator_r, numerator_i, denominator_r, denominator_i):
    """The square of the quotient of two complex numbers, as the magnet patterns
    compute it."""
    size = denominator_r * denominator_r + denominator_i * denominator_i
    a = (numerator_r * denominator_r + numerator_i * denominator_i) / size
    b = (numerator_i * denominator_r - numerator_r * denominator_i) / size
    b2 = b * b
    return a * a - b2, 2 * a * b


def _magnet1_step(a, b, x, y):
    """z -> ((z^2 + c - 1) / (2z + c - 2))^2 (Magnet1MPattern)."""
    return _magnet_square(a, b, a * a - b * b + x - 1, 2 * a * b + y, 2 * a + x - 2, 2 * b + y)


def _magnet2_step(a, b, x, y):
    """Magnet2MPattern's step: the square of (z^3 + 3(c-1)z + (c-1)(c-2)) over
    (3z^2 + 3(c-2)z + (c-1)(c-2) + 1)."""
    c1r, c2r = x - 1, x - 2
    c1c2r, c1c2i = c1r * c2r - y * y, (c1r + c2r) * y
    a2, b2 = a * a, b * b
    return _magnet_square(a, b, a2 * a - 3 * a * b2 + 3 * (a * c1r - b * y) + c1c2r,
                          3 * a2 * b - b2 * b + 3 * (a * y + b * c1r) + c1c2i,
                          3 * (a2 - b2) + 3 * (a * c2r - b * y) + c1c2r + 1,
                          6 * a * b + 3 * (a * y + b * c2r) + c1c2i)


def _mandel_escapes(a, b, dist2):
    return dist2 > 4.0


def _magnet_escapes(a, b, dist2):
    """Far out, or near the fixed point 1."""
    return (dist2 > 10000.0) | ((a - 1) * (a - 1) + b * b < 1 / 10000.0)


#: fractal -> (its step, its escape test, whether the orbit starts at the point
#: (else at 0, its least distance 10000)).
_FRACTALS = {"mandel": (_mandel_step, _mandel_escapes, True),
             "magnet1_mandel": (_magnet1_step, _magnet_escapes, False),
             "magnet2_mandel": (_magnet2_step, _magnet_escapes, False)}


def _fractal(kind: str):
    step, escapes, from_point = _FRACTALS[kind]

    def pattern(points: np.ndarray, params) -> np.ndarray:
        most = int(params["iterations"])
        x, y = points[:, 0], points[:, 1]
        if from_point:
            a, b = x.copy(), y.copy()
            least2 = a * a + b * b
        else:
            a, b, least2 = np.zeros(len(x)), np.zeros(len(x)), np.full(len(x), 10000.0)
        value = np.empty(len(points))
        rows = np.arange(len(points))
        for iteration in range(most):
            a, b = step(a, b, x[rows], y[rows])
            dist2 = a * a + b * b
            least2 = np.minimum(least2, dist2)
            out = escapes(a, b, dist2)
            if out.any():
                value[rows[out]] = _fractal_exterior(
                    int(params["exterior_type"]), params["exterior_factor"],
                    np.full(out.sum(), float(iteration)), most, a[out], b[out])
                keep = ~out
                rows, a, b, least2 = rows[keep], a[keep], b[keep], least2[keep]
            if not rows.size:
                return value
        value[rows] = _fractal_interior(int(params["interior_type"]),
                                        params["interior_factor"], a, b, least2)
        return value

    pattern.__doc__ = (f"POV-Ray's {kind} pattern: the orbit of the point's x + iy for at "
                       "most ``iterations`` steps; the exterior value where it escapes, "
                       "the interior value where it never does.")
    return pattern


for _kind in _FRACTALS:
    register(_kind)(_fractal(_kind))
