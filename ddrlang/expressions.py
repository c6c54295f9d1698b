"""Values of .ddr expressions and their arithmetic.

POV-Ray has one expression syntax for floats, vectors and colours and decides
the type from the operands; so does ddrc.  A float is a Python ``float``, a
vector a ``tuple`` of three floats, a colour a :class:`ColorValue` — a linear
combination of colour symbols, so that every pixel stays a polynomial in them.

A colour literal (``rgb <..>``) does not become a symbol as soon as it is read:
``#declare Lamp = rgb <1, 0.95, 0.9> * 0.5;`` makes the literal a *variable*,
while the same literal inside a pigment is a *constant*.  Until the evaluator
knows which, a term of a :class:`ColorValue` may name the :class:`Literal`
itself instead of a symbol id.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ddrlang.scene import Color, Pigment, Span

Vector = tuple[float, float, float]


@dataclass(frozen=True)
class Literal:
    """An ``rgb U`` literal: its value, where it is, and whether ``U`` was a float."""

    value: Vector
    span: Span | None  # None for a float or vector promoted to a colour
    scalar: bool
    #: filter and transmit (``rgbf``, ``rgbt``, ``rgbft``, ``color ... filter f``)
    filter_transmit: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class ColorValue:
    """``sum(coef * key)``: a key is a symbol id or a :class:`Literal` that is
    not a symbol yet (see the module docstring)."""

    terms: tuple[tuple[float, int | Literal], ...] = ()

    def scaled(self, factor: float) -> ColorValue:
        return ColorValue(tuple((finite(coef * factor), key) for coef, key in self.terms))

    @property
    def single_literal(self) -> tuple[float, Literal] | None:
        """``(multiplier, literal)`` when the value is one literal times a float."""
        if len(self.terms) == 1 and isinstance(self.terms[0][1], Literal):
            return self.terms[0]
        return None


@dataclass(frozen=True)
class OtherValue:
    """A declared block ddrc reads but does not model yet (``color_map { ... }``)."""

    feature: object  # ddrlang.scene.Feature

    @property
    def type_name(self) -> str:
        return f"{self.feature.name} (which ddrc does not read yet)"


@dataclass(frozen=True)
class CameraValue:
    """A declared ``camera { ... }``: its items (ddrlang.camera.camera_basis's
    arguments), where each is written, and what of it ddrc does not draw."""

    items: dict
    where: dict
    features: tuple = ()
    type_name = "a camera"


@dataclass(frozen=True, eq=False)
class TransformValue:
    """A declared ``transform { ... }``: its composed 4x4 matrix (column vectors)."""

    matrix: object  # (4, 4) numpy array
    type_name = "a transform"


@dataclass(frozen=True)
class MaterialValue:
    """A declared ``material { ... }``: its texture, interior texture and interior (each
    None where it has none) and what of it ddrc does not draw."""

    texture: object  # ddrlang.scene.Texture | None
    interior_texture: object  # ddrlang.scene.Texture | None
    interior: object  # ddrlang.scene.Interior | None
    features: tuple = ()
    type_name = "a material"


@dataclass(frozen=True)
class InteriorValue:
    """A declared ``interior { ... }``: the interior and what of it ddrc does not draw."""

    interior: object  # ddrlang.scene.Interior
    features: tuple = ()
    type_name = "an interior"


@dataclass(frozen=True)
class PigmentValue:
    """A declared ``pigment { ... }``: a solid colour or a pattern of colours."""

    pigment: Pigment
    features: tuple = ()  # what of it ddrc does not draw yet: ddrlang.scene.Feature
    type_name = "a pigment"


@dataclass(frozen=True)
class NormalValue:
    """A declared ``normal { ... }``: the perturbed normal and what of it ddrc does not draw."""

    normal: object  # ddrlang.scene.Normal
    features: tuple = ()  # ddrlang.scene.Feature
    type_name = "a normal"


@dataclass(frozen=True)
class SkyValue:
    """A declared ``sky_sphere { ... }``: its pigments in order, emission, the
    composed transform of its transforms, and what of it ddrc does not draw."""

    pigments: tuple
    emission: Color | None
    transform: object  # 4x4 numpy array
    features: tuple = ()
    type_name = "a sky_sphere"


@dataclass(frozen=True)
class BlendMapValue:
    """A declared ``color_map``, ``pigment_map``, ``slope_map``, ``normal_map`` or
    ``texture_map``: its ``(value, pigment)``, ``(value, height, slope)``, ``(value,
    normal)`` or ``(value, texture)`` entries."""

    kind: str  # "color_map", "pigment_map", "slope_map", "normal_map" or "texture_map"
    entries: tuple
    features: tuple = ()  # of its pigments or normals, not drawn yet

    @property
    def type_name(self) -> str:
        return _MAP_NAMES[self.kind]


_MAP_NAMES = {"color_map": "a colour map", "pigment_map": "a pigment map",
              "slope_map": "a slope map", "normal_map": "a normal map",
              "texture_map": "a texture map"}


class ExpressionError(Exception):
    """Raised by the arithmetic; the evaluator adds the position.  ``kind`` is
    "type" or "value" (which :class:`~ddrlang.errors.DdrError` subclass to raise)."""

    def __init__(self, message: str, kind: str = "type"):
        super().__init__(message)
        self.message = message
        self.kind = kind


def type_name(value) -> str:
    """The user's word for the type of ``value``."""
    if isinstance(value, float):
        return "a float"
    if isinstance(value, tuple):
        return "a vector"
    if isinstance(value, ColorValue):
        return "a colour"
    if isinstance(value, str):
        return "a string"
    return getattr(value, "type_name", "a " + type(value).__name__.lower())


def finite(value: float) -> float:
    if not math.isfinite(value):
        raise ExpressionError("the result is not a finite number", "value")
    return value


def finite_vector(v: Vector) -> Vector:
    if not (math.isfinite(v[0]) and math.isfinite(v[1]) and math.isfinite(v[2])):
        raise ExpressionError("the result is not a finite number", "value")
    return v


class TwoTerms(tuple):
    """A vector written with two components, ``<u, v>``: a 3-tuple whose ``z`` is 0.
    POV-Ray keeps such a vector at two terms through arithmetic with other two-term
    vectors and floats (express.cpp's Promote_Express adds the zero third term only
    where a three-term vector meets it), so a division of two of them never divides
    their third terms."""

    __slots__ = ()


def _two_terms(a, b) -> bool:
    """Whether ``a`` and ``b`` give a two-term vector: neither has a third term."""
    return (isinstance(a, TwoTerms) or isinstance(b, TwoTerms)) and \
        all(isinstance(x, (TwoTerms, float)) for x in (a, b))


def _kept_terms(a, b, result: Vector) -> Vector:
    """``result`` as a two-term vector where neither operand has a third term."""
    return TwoTerms(result) if _two_terms(a, b) else result


def as_vector(value) -> Vector:
    """A vector, promoting a float ``f`` to ``<f, f, f>`` as POV-Ray does."""
    if isinstance(value, tuple):
        return value
    if isinstance(value, float):
        return (value, value, value)
    raise ExpressionError(f"expected a vector, found {type_name(value)}")


def _colour_operand_error(op: str, other) -> ExpressionError:
    if isinstance(other, (float, tuple)):
        return ExpressionError(
            f"cannot {op} a colour and {type_name(other)} (write the number as a colour: rgb ...)")
    return ExpressionError(f"cannot {op} a colour and {type_name(other)}")


def promoted(value):
    """A float or a vector in a colour expression, as POV-Ray promotes it: a vector
    to its rgb (filter and transmit 0), a float ``f`` to every component, filter
    and transmit too."""
    if isinstance(value, float):
        return ColorValue(((1.0, Literal((value,) * 3, None, True, (value, value))),))
    if isinstance(value, tuple):
        return ColorValue(((1.0, Literal(value, None, False)),))
    return value


def add(a, b, sign: float = 1.0):
    """``a + sign * b``."""
    if isinstance(a, float) and isinstance(b, float):
        return finite(a + sign * b)
    if isinstance(a, ColorValue) or isinstance(b, ColorValue):
        a, b = promoted(a), promoted(b)
        if not (isinstance(a, ColorValue) and isinstance(b, ColorValue)):
            other = b if isinstance(a, ColorValue) else a
            raise _colour_operand_error("add" if sign > 0 else "subtract", other)
        return ColorValue(a.terms + b.scaled(sign).terms)
    if isinstance(a, (float, tuple)) and isinstance(b, (float, tuple)):
        u, v = as_vector(a), as_vector(b)
        return _kept_terms(a, b, finite_vector((u[0] + sign * v[0], u[1] + sign * v[1],
                                                u[2] + sign * v[2])))
    other = a if not isinstance(a, (float, tuple)) else b
    raise ExpressionError(f"cannot do arithmetic with {type_name(other)}")


def multiply(a, b):
    if isinstance(a, float) and isinstance(b, float):
        return finite(a * b)
    if isinstance(a, ColorValue) or isinstance(b, ColorValue):
        colour, other = (a, b) if isinstance(a, ColorValue) else (b, a)
        if isinstance(other, float):
            return colour.scaled(other)
        if isinstance(other, ColorValue):
            raise ExpressionError("cannot multiply two colours (ddrc keeps colours linear: "
                                  "multiply a colour by a float)")
        raise _colour_operand_error("multiply", other)
    if isinstance(a, (float, tuple)) and isinstance(b, (float, tuple)):
        u, v = as_vector(a), as_vector(b)
        return _kept_terms(a, b, finite_vector((u[0] * v[0], u[1] * v[1], u[2] * v[2])))
    other = a if not isinstance(a, (float, tuple)) else b
    raise ExpressionError(f"cannot do arithmetic with {type_name(other)}")


def divide(a, b):
    if isinstance(b, ColorValue):
        raise ExpressionError("cannot divide by a colour")
    if isinstance(b, float) and b == 0.0:
        raise ExpressionError("division by zero", "value")
    if isinstance(a, float) and isinstance(b, float):
        return finite(a / b)
    if isinstance(a, ColorValue):
        if isinstance(b, float):
            return multiply(a, finite(1.0 / b))
        raise _colour_operand_error("divide", b)
    if isinstance(a, (float, tuple)) and isinstance(b, (float, tuple)):
        u, v = as_vector(a), as_vector(b)
        terms = 2 if _two_terms(a, b) else 3
        if 0.0 in v[:terms]:
            raise ExpressionError("division by zero", "value")
        return _kept_terms(a, b, finite_vector(tuple(u[i] / v[i] for i in range(terms))
                                               + (0.0,) * (3 - terms)))
    other = a if not isinstance(a, (float, tuple)) else b
    raise ExpressionError(f"cannot do arithmetic with {type_name(other)}")


def negate(a):
    if isinstance(a, float):
        return -a
    if isinstance(a, tuple):
        return type(a)((-a[0], -a[1], -a[2]))
    if isinstance(a, ColorValue):
        return a.scaled(-1.0)
    raise ExpressionError(f"cannot negate {type_name(a)}")
