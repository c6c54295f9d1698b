"""Evaluating expressions: the bottom layer of the evaluator.

:class:`ExpressionEvaluator` holds what every layer above shares — the
declared names, the colour symbol table, the error helpers — and evaluates
float, vector and colour expressions (semantics in :mod:`ddrlang.expressions`).
Positions come from the tree's named tokens (``position``, ``span``).
"""
from __future__ import annotations

import difflib
import math

import numpy as np
from lark import Token, Tree

from ddrlang import expressions as ex
from ddrlang.errors import DdrError, DdrNameError, DdrTypeError, DdrValueError
from ddrlang.expressions import ColorValue, ExpressionError, Literal, PigmentValue
from ddrlang.limits import AMOUNT_LIMIT, COORDINATE_LIMIT
from ddrlang.scene import Color, ColorSymbol, Span

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


class ExpressionEvaluator:
    def __init__(self, text: str, filename: str, width: int, height: int):
        self.text = text
        self.filename = filename
        self.width = width
        self.height = height
        self.env: dict[str, object] = {}
        self.symbols: list[ColorSymbol] = []
        self.colors: dict[str, ColorSymbol] = {}
        self.constants: dict[tuple[float, float, float], int] = {}
        self.magnitudes: list[float] = []  # max |component| of each symbol
        self.warnings: list[str] = []
        self._leaf = {
            "NUMBER": self.number,
            "VECTOR_LITERAL": self.vector_literal,
            "NAME": self.name,
            "X": self.axis,
            "Y": self.axis,
            "Z": self.axis,
            "IMAGE_WIDTH": self.image_size,
            "IMAGE_HEIGHT": self.image_size,
        }
        self._expression = {
            "vector": self.vector,
            "paren": self.paren,
            "add": self.add,
            "sub": self.sub,
            "mul": self.mul,
            "div": self.div,
            "neg": self.neg,
            "rgb": self.rgb,
            "color": self.color,
        }

    # ---- errors -------------------------------------------------------------
    def error(self, cls, message: str, where) -> DdrError:
        line, column = position(where)
        return cls(message, self.filename, line, column, self.text)

    def expression_error(self, err: ExpressionError, where) -> DdrError:
        cls = DdrValueError if err.kind == "value" else DdrTypeError
        return self.error(cls, err.message, where)

    def warn(self, message: str, where) -> None:
        line, column = position(where)
        self.warnings.append(f"{self.filename}:{line}:{column}: warning: {message}")

    def span(self, node: Tree) -> Span:
        first, last = first_token(node), last_token(node)
        return Span(self.filename, first.line, first.column, last.end_line, last.end_column,
                    first.start_pos, last.end_pos)

    # ---- symbols ------------------------------------------------------------
    def constant(self, value) -> int:
        """The id of the constant symbol of ``value`` (identical constants share one)."""
        key = (float(value[0]), float(value[1]), float(value[2]))
        sid = self.constants.get(key)
        if sid is None:
            sid = len(self.symbols)
            self.symbols.append(ColorSymbol(id=sid, value=np.array(key)))
            self.magnitudes.append(max(abs(c) for c in key))
            self.constants[key] = sid
        return sid

    def resolve(self, value: ColorValue, where) -> Color:
        """The scene :class:`Color` of a colour value: pending literals become constants."""
        merged: dict[int, float] = {}
        for coef, key in value.terms:
            if isinstance(key, Literal):
                key = self.constant(key.value)
            merged[key] = merged.get(key, 0.0) + coef
        # A bound on the colour's components, to reject overflow (1e300 * rgb 1e300).
        self.check_color_size(sum(abs(coef) * self.magnitudes[sid]
                                  for sid, coef in merged.items()), where)
        return Color(tuple((coef, sid) for sid, coef in merged.items() if coef != 0.0))

    def check_color_size(self, size: float, where) -> None:
        """A DdrValueError at ``where`` when a colour's components reach beyond
        ddrlang.limits.AMOUNT_LIMIT (or overflow: ``size`` is not finite)."""
        if not size <= AMOUNT_LIMIT:
            raise self.error(DdrValueError, f"the colour's components reach {number_text(size)}, "
                             f"which is too large: at most {number_text(AMOUNT_LIMIT)}", where)

    def color_of(self, node) -> Color:
        value = self.expr(node)
        if isinstance(value, ColorValue):
            return self.resolve(value, node)
        if isinstance(value, PigmentValue):
            return value.color
        if isinstance(value, float):
            raise self.error(DdrTypeError, f"expected a colour, found a float "
                             f"(write rgb {number_text(value)})", node)
        raise self.error(DdrTypeError, f"expected a colour, found {ex.type_name(value)}", node)

    # ---- expressions ----------------------------------------------------------
    def expr(self, node):
        if type(node) is Token:
            return self._leaf[node.type](node)
        try:
            return self._expression[node.data](node)
        except ExpressionError as err:
            raise self.expression_error(err, node) from None

    def float_of(self, node) -> float:
        value = self.expr(node)
        if isinstance(value, float):
            return value
        raise self.error(DdrTypeError, f"expected a float, found {ex.type_name(value)}", node)

    def bounded(self, value, where, what: str, limit: float = COORDINATE_LIMIT):
        """``value`` (a float or a vector), or a DdrValueError at ``where`` when a
        component exceeds ``limit`` in magnitude (ddrlang.limits)."""
        if isinstance(value, tuple):
            if max(abs(c) for c in value) > limit:
                raise self.error(DdrValueError, f"{what} <{', '.join(map(number_text, value))}> "
                                 f"is too large: its components are at most "
                                 f"{number_text(limit)} in magnitude", where)
        elif abs(value) > limit:
            raise self.error(DdrValueError, f"{what} {number_text(value)} is too large: at most "
                             f"{number_text(limit)}", where)
        return value

    def length_of(self, node, what: str, limit: float = COORDINATE_LIMIT) -> float:
        """A float expression that is a size or a distance (or, with ``limit``, an amount)."""
        return self.bounded(self.float_of(node), node, what, limit)

    def point_of(self, node, what: str) -> ex.Vector:
        """A vector expression that is a position or a size."""
        return self.bounded(self.vector_of(node), node, what)

    def vector_of(self, node) -> ex.Vector:
        value = self.expr(node)
        if isinstance(value, tuple):
            return value
        if isinstance(value, float):
            return (value, value, value)
        raise self.error(DdrTypeError, f"expected a vector, found {ex.type_name(value)}", node)

    def number(self, token: Token) -> float:
        return self.parsenumber_text(token, token)

    def parsenumber_text(self, text: str, where) -> float:
        value = float(text)
        if not math.isfinite(value):
            raise self.error(DdrValueError, f"the number {text} is too large "
                             "(not a finite float64)", where)
        return value

    def vector_literal(self, token: Token) -> ex.Vector:
        a, b, c = ("".join(part.split()) for part in token[1:-1].split(","))
        return (self.parsenumber_text(a, token), self.parsenumber_text(b, token),
                self.parsenumber_text(c, token))

    def name(self, token: Token):
        name = token.value
        try:
            return self.env[name]
        except KeyError:
            pass
        close = difflib.get_close_matches(name, list(self.env), n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise self.error(DdrNameError, f"undefined identifier '{name}'{hint}", token) from None

    def vector(self, node: Tree) -> ex.Vector:
        _, a, b, c, _ = node.children
        return (self.float_of(a), self.float_of(b), self.float_of(c))

    def paren(self, node: Tree):
        return self.expr(node.children[1])

    def add(self, node: Tree):
        return ex.add(self.expr(node.children[0]), self.expr(node.children[1]))

    def sub(self, node: Tree):
        return ex.add(self.expr(node.children[0]), self.expr(node.children[1]), -1.0)

    def mul(self, node: Tree):
        return ex.multiply(self.expr(node.children[0]), self.expr(node.children[1]))

    def div(self, node: Tree):
        return ex.divide(self.expr(node.children[0]), self.expr(node.children[1]))

    def neg(self, node: Tree):
        return ex.negate(self.expr(node.children[0]))

    def rgb(self, node: Tree) -> ColorValue:
        """``rgb S``: a literal.  When ``S`` is ``BASE * f / g ...`` with float factors,
        the literal is ``rgb BASE`` and ``f / g ...`` its multiplier, which the
        rewriter keeps (``#declare Lamp = rgb <1, 0.95, 0.9> * 0.5;``)."""
        base, factors = node.children[1], []
        while isinstance(base, Tree) and base.data in ("mul", "div"):
            factors.append(base)
            base, _ = base.children
        multiplier = 1.0
        for factor in reversed(factors):
            value = self.expr(factor.children[1])
            if not isinstance(value, float):  # not a multiplier: the literal is all of S
                base, multiplier = node.children[1], 1.0
                break
            try:
                if factor.data == "div":
                    value = ex.divide(1.0, value)
                multiplier = ex.finite(multiplier * value)
            except ExpressionError as err:
                raise self.expression_error(err, factor.children[1]) from None
        operand = self.expr(base)
        if isinstance(operand, float):
            value, scalar = (operand, operand, operand), True
        elif isinstance(operand, tuple):
            value, scalar = operand, False
        else:
            raise self.error(DdrTypeError, f"rgb needs a float or a vector, found "
                             f"{ex.type_name(operand)}", node.children[1])
        span = self.span(Tree("literal", [node.children[0], base]))
        return ColorValue(((multiplier, Literal(value, span, scalar)),))

    def color(self, node: Tree):
        value = self.expr(node.children[1])
        if isinstance(value, ColorValue):
            return value
        if isinstance(value, float):
            raise self.error(DdrTypeError, f"'{node.children[0]} {number_text(value)}' sets filter "
                             "and transmit too in POV-Ray (a transparent colour); write "
                             f"'{node.children[0]} rgb {number_text(value)}'", node)
        if isinstance(value, tuple):
            raise self.error(DdrTypeError, f"write '{node.children[0]} rgb <...>': ddrc needs "
                             "the rgb keyword before a colour vector", node)
        raise self.error(DdrTypeError, f"expected a colour after '{node.children[0]}', found "
                         f"{ex.type_name(value)}", node.children[1])

    def axis(self, token: Token) -> ex.Vector:
        return _AXES[token.type]

    def image_size(self, token: Token) -> float:
        return float(self.width if token.type == "IMAGE_WIDTH" else self.height)


def position(where) -> tuple[int, int]:
    token = first_token(where) if isinstance(where, Tree) else where
    if isinstance(token, Token):
        return token.line or 0, token.column or 0
    return 0, 0


def first_token(node):
    while isinstance(node, Tree):
        if not node.children:
            return None
        node = node.children[0]
    return node


def last_token(node):
    while isinstance(node, Tree):
        if not node.children:
            return None
        node = node.children[-1]
    return node



def number_text(value: float) -> str:
    return f"{value:g}"
