"""The evaluation of POV-Ray's function language (``ddrlang.scene.Function``) over
numpy arrays: every parameter an array of the same shape, every operation one
numpy call over all of them at once, in float64 as POV-Ray's function VM
(``source/vm/fnpovfpu.cpp``) computes.

The built-in functions are those of POV-Ray's function VM; functions.inc's
``internal(N)`` functions are the numbered ones of ``source/vm/fnintern.cpp``,
written here from their formulas.  Those that need POV-Ray's noise come from the
caller (``internals``: the renderer has the noise), so the front end can check a
call of any of them and evaluate the others in a scene's expressions.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from ddrlang.scene import Function, FunctionCall, FunctionParameter, FunctionPattern

#: The largest magnitude a function gives: an infinity or an overflow is this, with
#: its sign; a value not defined (``sqrt(-1)``, ``0/0``) is 0.
LARGEST = 1e300

#: POV-Ray's grey of a colour (kRedIntensity, kGreenIntensity, kBlueIntensity).
GRAY_WEIGHTS = np.array([0.297, 0.589, 0.114])

#: ``f(*arrays) -> array`` for one internal function: the point's x, y, z, then its
#: parameters (arrays or floats broadcast with them).
Internal = Callable[..., np.ndarray]


def _select(condition, negative, zero_or_positive, positive=None):
    """POV-Ray's ``select(A, B, C)`` (B where A < 0, else C) and ``select(A, B, C, D)``
    (B where A < 0, C where A = 0, D where A > 0)."""
    if positive is None:
        return np.where(condition < 0.0, negative, zero_or_positive)
    return np.where(condition < 0.0, negative, np.where(condition == 0.0, zero_or_positive,
                                                        positive))


def _truth(value) -> np.ndarray:
    return np.asarray(value, dtype=float)


def _maximum(*values):
    result = values[0]
    for value in values[1:]:
        result = np.maximum(result, value)
    return result


def _minimum(*values):
    result = values[0]
    for value in values[1:]:
        result = np.minimum(result, value)
    return result


#: operation -> (argument counts it takes, its numpy form)
OPERATIONS: dict[str, tuple[tuple[int, ...] | None, Callable]] = {
    "+": ((2,), np.add), "-": ((2,), np.subtract), "*": ((2,), np.multiply),
    "/": ((2,), np.divide), "neg": ((1,), np.negative),
    "<": ((2,), lambda a, b: _truth(np.less(a, b))),
    "<=": ((2,), lambda a, b: _truth(np.less_equal(a, b))),
    ">": ((2,), lambda a, b: _truth(np.greater(a, b))),
    ">=": ((2,), lambda a, b: _truth(np.greater_equal(a, b))),
    "=": ((2,), lambda a, b: _truth(np.equal(a, b))),
    "!=": ((2,), lambda a, b: _truth(np.not_equal(a, b))),
    "&": ((2,), lambda a, b: _truth((a != 0.0) & (b != 0.0))),
    "|": ((2,), lambda a, b: _truth((a != 0.0) | (b != 0.0))),
    "abs": ((1,), np.abs), "acos": ((1,), np.arccos), "acosh": ((1,), np.arccosh),
    "asin": ((1,), np.arcsin), "asinh": ((1,), np.arcsinh), "atan": ((1,), np.arctan),
    "atan2": ((2,), np.arctan2), "atanh": ((1,), np.arctanh), "ceil": ((1,), np.ceil),
    "cos": ((1,), np.cos), "cosh": ((1,), np.cosh), "degrees": ((1,), np.degrees),
    "exp": ((1,), np.exp), "floor": ((1,), np.floor), "int": ((1,), np.trunc),
    "ln": ((1,), np.log), "log": ((1,), np.log10), "mod": ((2,), np.fmod),
    "pow": ((2,), np.power), "radians": ((1,), np.radians), "sin": ((1,), np.sin),
    "sinh": ((1,), np.sinh), "sqrt": ((1,), np.sqrt),
    "tan": ((1,), np.tan), "tanh": ((1,), np.tanh), "select": ((3, 4), _select),
    "max": (None, _maximum), "min": (None, _minimum),
}


def _radius(x, y, z):
    return np.sqrt(x * x + y * y + z * z)


def _rounded_box(x, y, z, radius, width, height, depth):
    """f_rounded_box: the distance to a box of half sizes ``width, height, depth``
    whose edges are rounded by ``radius``, less the radius (and 1e-6)."""
    gaps = [np.maximum(np.maximum(value - (half - radius), 0.0),
                       np.maximum((radius - half) - value, 0.0))
            for value, half in ((x, width), (y, height), (z, depth))]
    return -radius + _radius(*gaps) - 1e-6


def _superellipsoid(x, y, z, east_west, north_south):
    p, n = 2.0 / east_west, 1.0 / north_south
    inner = np.power(np.abs(x), p) + np.power(np.abs(y), p)
    return 1.0 - np.power(np.power(inner, east_west * n) + np.power(np.abs(z), 2.0 * n),
                          north_south * 0.5)


def _torus(x, y, z, major, minor):
    ring = np.sqrt(x * x + z * z) - major
    return -minor + np.sqrt(ring * ring + y * y)


#: number -> (functions.inc's name, its parameters after x, y, z); POV-Ray's table
#: (``POVFPU_TrapTable``), so that a call is checked for every internal function.
INTERNAL_NAMES: dict[int, tuple[str, int]] = dict(enumerate((
    ("f_algbr_cyl1", 5), ("f_algbr_cyl2", 5), ("f_algbr_cyl3", 5), ("f_algbr_cyl4", 5),
    ("f_bicorn", 2), ("f_bifolia", 2), ("f_blob", 5), ("f_blob2", 4), ("f_boy_surface", 2),
    ("f_comma", 1), ("f_cross_ellipsoids", 4), ("f_crossed_trough", 1), ("f_cubic_saddle", 1),
    ("f_cushion", 1), ("f_devils_curve", 1), ("f_devils_curve_2d", 6), ("f_dupin_cyclid", 6),
    ("f_ellipsoid", 3), ("f_enneper", 1), ("f_flange_cover", 4), ("f_folium_surface", 3),
    ("f_folium_surface_2d", 6), ("f_glob", 1), ("f_heart", 1), ("f_helical_torus", 10),
    ("f_helix1", 7), ("f_helix2", 7), ("f_hex_x", 1), ("f_hex_y", 1), ("f_hetero_mf", 6),
    ("f_hunt_surface", 1), ("f_hyperbolic_torus", 3), ("f_isect_ellipsoids", 4),
    ("f_kampyle_of_eudoxus", 3), ("f_kampyle_of_eudoxus_2d", 6), ("f_klein_bottle", 1),
    ("f_kummer_surface_v1", 1), ("f_kummer_surface_v2", 4), ("f_lemniscate_of_gerono", 1),
    ("f_lemniscate_of_gerono_2d", 6), ("f_mesh1", 5), ("f_mitre", 1), ("f_nodal_cubic", 1),
    ("f_odd", 1), ("f_ovals_of_cassini", 4), ("f_paraboloid", 1), ("f_parabolic_torus", 3),
    ("f_ph", 0), ("f_pillow", 1), ("f_piriform", 1), ("f_piriform_2d", 7), ("f_poly4", 5),
    ("f_polytubes", 6), ("f_quantum", 1), ("f_quartic_paraboloid", 1),
    ("f_quartic_saddle", 1), ("f_quartic_cylinder", 3), ("f_r", 0), ("f_ridge", 6),
    ("f_ridged_mf", 6), ("f_rounded_box", 4), ("f_sphere", 1), ("f_spikes", 5),
    ("f_spikes_2d", 4), ("f_spiral", 6), ("f_steiners_roman", 1), ("f_strophoid", 4),
    ("f_strophoid_2d", 7), ("f_superellipsoid", 2), ("f_th", 0), ("f_torus", 2),
    ("f_torus2", 3), ("f_torus_gumdrop", 1), ("f_umbrella", 1), ("f_witch_of_agnesi", 2),
    ("f_witch_of_agnesi_2d", 6), ("f_noise3d", 0), ("f_pattern", 0),
    ("f_noise_generator", 1))))

#: The internal functions evaluated here, by number.
INTERNALS: dict[int, Internal] = {
    47: lambda x, y, z: np.arctan2(np.sqrt(x * x + z * z), y),  # f_ph
    57: _radius,  # f_r
    60: _rounded_box,
    61: lambda x, y, z, radius: _radius(x, y, z) - radius,  # f_sphere
    68: _superellipsoid,
    69: lambda x, y, z: np.arctan2(x, z),  # f_th
    70: _torus,
}

#: The internal functions whose evaluation needs POV-Ray's noise, by number: the
#: renderer gives them (``internals`` of :func:`evaluate`).
NOISE_INTERNALS = frozenset({59, 76, 78})


def evaluate(function: Function, arguments: Sequence, internals: Mapping = INTERNALS
             ) -> np.ndarray:
    """``function`` at ``arguments`` (one array or float per parameter, broadcast
    together): float64, finite (see :data:`LARGEST`)."""
    with np.errstate(all="ignore"):
        value = np.asarray(_term(function.body, arguments, internals), dtype=float)
        if np.isfinite(value).all():
            return value
        return np.nan_to_num(value, nan=0.0, posinf=LARGEST, neginf=-LARGEST)


def _term(term, arguments: Sequence, internals: Mapping[int, Internal]):
    if isinstance(term, float):
        return term
    if isinstance(term, FunctionParameter):
        return arguments[term.index]
    if isinstance(term, FunctionPattern):
        return internals["pattern"](term, *arguments[:3])
    values = [_term(argument, arguments, internals) for argument in term.arguments]
    if term.operation == "call":
        return _term(term.callee.body, values, internals)
    if term.operation == "pigment":
        channels = internals["pigment"](term.callee.body, *values)
        return channels[..., :3] @ GRAY_WEIGHTS if term.number == 5 else channels[...,
                                                                                  term.number]
    if term.operation == "internal":
        return internals[term.number](*values)
    if term.operation == "spline":
        return term.callee.body.spline.evaluate(values[0])[..., term.number]
    return OPERATIONS[term.operation][1](*values)


def evaluable(function: Function, internals: Mapping = INTERNALS) -> str | None:
    """None if :func:`evaluate` can evaluate ``function`` with ``internals``, else
    the name of what it calls that it cannot."""
    todo = [function.body]
    while todo:
        term = todo.pop()
        if isinstance(term, FunctionPattern) and "pattern" not in internals:
            return "a function of a pattern"
        if isinstance(term, FunctionCall):
            if term.operation == "internal" and term.number not in internals:
                return INTERNAL_NAMES[term.number][0]
            if term.operation == "pigment" and "pigment" not in internals:
                return "a function of a pigment"
            todo.extend(term.arguments)
            if term.callee is not None:
                todo.append(term.callee.body)
    return None
