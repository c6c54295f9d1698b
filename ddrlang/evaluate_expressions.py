"""Evaluating expressions: the bottom layer of the evaluator.

:class:`ExpressionEvaluator` holds what every layer above shares — the
declared names, the colour symbol table, the error helpers — and evaluates
float, vector and colour expressions (semantics in :mod:`ddrlang.expressions`).
Positions come from the tree's named tokens (``position``, ``span``).
"""
from __future__ import annotations

import difflib
from pathlib import Path
import re
import math

import numpy as np
from lark import Token, Tree

from ddrlang import expressions as ex
from ddrlang import functions
from ddrlang.arrays import ARRAY_ELEMENT_LIMIT, UNSET, ArrayValue, checked_index, checked_size
from ddrlang.errors import DdrError, DdrNameError, DdrTypeError, DdrValueError
from ddrlang.expressions import ColorValue, ExpressionError, Literal, PigmentValue
from ddrlang.function_vm import GRAY_WEIGHTS
from ddrlang.lexer import UNBOUND
from ddrlang.limits import AMOUNT_LIMIT, COORDINATE_LIMIT
from ddrlang.scene import Color, ColorSymbol, Span
from ddrlang.stream import at_token

_ESCAPES = {"n": "\n", "t": "\t", "r": "\r", "\\": "\\", '"': '"', "'": "'", "a": "\a",
            "b": "\b", "f": "\f", "v": "\v"}
#: A number of a VECTOR_LITERAL token, its sign included.
_NUMBER = re.compile(r"(-[ \t]*)?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")
_ARITHMETIC = {"add": ex.add, "sub": lambda a, b: ex.add(a, b, -1.0), "mul": ex.multiply,
               "div": ex.divide}
#: A colour literal's text that has no name in it: ``rgb <0.5, 1/3, 0>``, ``color red 1``.
_NUMBERS_ONLY = re.compile(r"(rgb|color|colour|red|green|blue|[\s\d.eE+\-*/<>(),])*")
_COMPONENTS = ("red", "green", "blue", "filter", "transmit")
_DOT_VECTOR = {"x": 0, "y": 1, "z": 2, "u": 0, "v": 1}
_DOT_COLOUR = {"red": 0, "green": 1, "blue": 2, "x": 0, "y": 1, "z": 2}
#: Functions of arrays, which ddrlang.functions does not know of.
ARRAY_FUNCTIONS = frozenset({"dimensions", "dimension_size"})
#: Functions of objects (ddrlang.evaluate_objects.ObjectEvaluator.object_function).
OBJECT_FUNCTIONS = frozenset({"min_extent", "max_extent", "trace", "inside"})
_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0),
         "U": ex.TwoTerms((1.0, 0.0, 0.0)), "V": ex.TwoTerms((0.0, 1.0, 0.0))}


class ExpressionEvaluator:
    def __init__(self, source, width: int, height: int):
        self.source = source  # the scene's own file (ddrlang.stream.SourceFile)
        self.filename = source.name
        self.width = width
        self.height = height
        self.stream = None  # the TokenStream reading the scene (names, notes)
        #: inline colour literals are variables (``vary_literals``, ``// ddr: vary literals``)
        self.vary_literals = False
        #: area lights are read without their ``jitter`` (``// ddr: ignore jitter``)
        self.unjittered = False
        self.version = 3.7  # the #version in effect
        self.settings: dict[str, object] = {}  # global_settings' items read so far
        self.symbols: list[ColorSymbol] = []
        self.colors: dict[str, ColorSymbol] = {}
        self.constants: dict[tuple[float, float, float], int] = {}
        self.magnitudes: list[float] = []  # max |component| of each symbol
        self.warnings: list[str] = []
        self._leaf = {
            "NUMBER": self.number,
            "VECTOR_LITERAL": self.vector_literal,
            "NAME": self.name,
            "VERSION": self.version_value,
            "CONSTANT": self.named_constant,
            "STRING": self.string_of,
            **{word: self.boolean for word in ("TRUE", "FALSE", "ON", "OFF", "YES", "NO")},
            "X": self.axis,
            "Y": self.axis,
            "Z": self.axis,
            "U": self.axis,
            "V": self.axis,
            "IMAGE_WIDTH": self.image_size,
            "IMAGE_HEIGHT": self.image_size,
        }
        self._expression = {
            "vector": self.vector,
            "paren": self.paren,
            **{operation: self.arithmetic for operation in _ARITHMETIC},
            "neg": self.neg,
            "rgb": self.rgb,
            "color": self.color,
            "color_components": self.color_components,
            "color_modified": self.color_modified,
            "rgb_ft": self.rgb_ft,
            "call": self.call,
            "dot_item": self.dot_item,
            "element": self.element,
            "defined": self.defined,
            "array_value": self.array_value,
            "less": self.comparison, "less_equal": self.comparison,
            "greater": self.comparison, "greater_equal": self.comparison,
            "equal": self.comparison, "not_equal": self.comparison,
            "and_": self.logic, "or_": self.logic, "not_": self.negation,
            "conditional": self.conditional,
        }

    # ---- errors -------------------------------------------------------------
    def error(self, cls, message: str, where) -> DdrError:
        token = first_token(where) if isinstance(where, Tree) else where
        if getattr(token, "source", None) is None:
            line, column = position(where)
            return cls(message, self.filename, line, column, self.source.text)
        return at_token(cls, message, token)

    def error_at_span(self, cls, message: str, span: Span | None) -> DdrError:
        """A ``cls`` error where ``span`` starts, in its own file."""
        if span is None:
            return cls(message, self.filename)
        files = self.stream.files if self.stream is not None else [self.source]
        text = next((f.text for f in files if f.name == span.filename), None)
        return cls(message, span.filename, span.line, span.column, text)

    def located(self, cls, message: str, where) -> DdrError:
        return self.error(cls, message, where)

    def expression_error(self, err: ExpressionError, where) -> DdrError:
        cls = DdrValueError if err.kind == "value" else DdrTypeError
        return self.error(cls, err.message, where)

    def warn(self, message: str, where) -> None:
        line, column = position(where)
        token = first_token(where) if isinstance(where, Tree) else where
        name = getattr(getattr(token, "source", None), "name", self.filename)
        self.warnings.append(f"{name}:{line}:{column}: warning: {message}")

    def span(self, node: Tree) -> Span:
        first, last = first_token(node), last_token(node)
        name = getattr(getattr(first, "source", None), "name", self.filename)
        return Span(name, first.line, first.column, last.end_line, last.end_column,
                    first.start_pos, last.end_pos)

    # ---- symbols ------------------------------------------------------------
    def varies(self, literal: Literal) -> bool:
        """Whether ``literal`` is a colour variable of its own (``vary literals``): an
        opaque colour written with numbers only, in the scene's own file."""
        if literal.span is None or literal.span.filename != self.source.name:
            return False
        if any(literal.filter_transmit):
            return False
        if not self.vary_literals:
            return False
        text = self.source.text[literal.span.start:literal.span.end]
        return _NUMBERS_ONLY.fullmatch(text) is not None

    def literal_variable(self, literal: Literal) -> int:
        """The colour variable of an inline literal, named by its place (a literal read
        many times, in a loop or a macro, is one variable)."""
        name = f"{Path(literal.span.filename).name}:{literal.span.line}:{literal.span.column}"
        symbol = self.colors.get(name)
        if symbol is None:
            symbol = ColorSymbol(id=len(self.symbols), value=np.array(literal.value), name=name,
                                 declared=True, literal=literal.span,
                                 scalar_literal=literal.scalar)
            self.symbols.append(symbol)
            self.magnitudes.append(float(np.max(np.abs(symbol.value))))
            self.colors[name] = symbol
        return symbol.id

    def constant(self, value, filter_transmit=(0.0, 0.0), literal: Span | None = None) -> int:
        """The id of the constant symbol of ``value`` (identical constants share one)."""
        rgb = (float(value[0]), float(value[1]), float(value[2]))
        key = rgb + tuple(filter_transmit)
        sid = self.constants.get(key)
        if sid is None:
            sid = len(self.symbols)
            self.symbols.append(ColorSymbol(id=sid, value=np.array(rgb), literal=literal,
                                            filter_transmit=tuple(filter_transmit)))
            self.magnitudes.append(max(abs(c) for c in rgb))
            self.constants[key] = sid
        return sid

    def resolve(self, value: ColorValue, where) -> Color:
        """The scene :class:`Color` of a colour value: pending literals become constants."""
        merged: dict[int, float] = {}
        for coef, key in value.terms:
            if isinstance(key, Literal):
                key = (self.literal_variable(key) if self.varies(key) else
                       self.constant(key.value, key.filter_transmit, key.span))
            merged[key] = merged.get(key, 0.0) + coef
        # A bound on the colour's components, to reject overflow (1e300 * rgb 1e300).
        self.check_color_size(sum(abs(coef) * self.magnitudes[sid]
                                  for sid, coef in merged.items()), where)
        return Color(tuple((coef, sid) for sid, coef in merged.items() if coef != 0.0))

    def rgb_literal(self, value, node) -> ColorValue:
        """A float or a vector at ``node`` as the colour ``rgb value``."""
        rgb = (value,) * 3 if isinstance(value, float) else value
        return ColorValue(((1.0, Literal(rgb, self.span(node), isinstance(value, float))),))

    def check_color_size(self, size: float, where) -> None:
        """A DdrValueError at ``where`` when a colour's components reach beyond
        ddrlang.limits.AMOUNT_LIMIT (or overflow: ``size`` is not finite)."""
        if not size <= AMOUNT_LIMIT:
            raise self.error(DdrValueError, f"the colour's components reach {number_text(size)}, "
                             f"which is too large: at most {number_text(AMOUNT_LIMIT)}", where)

    def color_of(self, node, promote: bool = False) -> Color:
        """The colour ``node`` gives.  With ``promote``, where POV-Ray reads a colour
        of which only the rgb part counts (a light's colour, ``ambient_light``), a
        float or a vector is promoted to one, as POV-Ray does (``light_source
        { p, 1 }``)."""
        value = self.expr(node)
        if promote and isinstance(value, (float, tuple)):
            value = self.rgb_literal(value, node)
        if isinstance(value, ColorValue):
            return self.resolve(value, node)
        if isinstance(value, PigmentValue) and isinstance(value.pigment, Color):
            return value.pigment
        if isinstance(value, PigmentValue):
            raise self.error(DdrTypeError, "expected a colour, found a pigment with a pattern",
                             node)
        if isinstance(value, float):
            raise self.error(DdrTypeError, f"expected a colour, found a float "
                             f"(write rgb {number_text(value)})", node)
        raise self.error(DdrTypeError, f"expected a colour, found {ex.type_name(value)}", node)

    # ---- expressions ----------------------------------------------------------
    def expr(self, node):
        if isinstance(node, Token):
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
        return self.vector_value(self.expr(node), node)

    def vector_value(self, value, where) -> ex.Vector:
        """``value`` as a vector (a float promoted), or a DdrTypeError at ``where``."""
        if isinstance(value, tuple):
            return value
        if isinstance(value, float):
            return (value, value, value)
        raise self.error(DdrTypeError, f"expected a vector, found {ex.type_name(value)}", where)

    def number(self, token: Token) -> float:
        return self.parsenumber_text(token, token)

    def parsenumber_text(self, text: str, where) -> float:
        value = float(text)
        if not math.isfinite(value):
            raise self.error(DdrValueError, f"the number {text} is too large "
                             "(not a finite float64)", where)
        return value

    def vector_literal(self, token: Token) -> ex.Vector:
        a, b, c = ("".join(match.group().split()) for match in _NUMBER.finditer(token[1:-1]))
        return (self.parsenumber_text(a, token), self.parsenumber_text(b, token),
                self.parsenumber_text(c, token))

    def name(self, token: Token):
        value = getattr(token, "bound", UNBOUND)
        if value is not UNBOUND:
            return value
        known = self.stream.names() if self.stream is not None else []
        close = difflib.get_close_matches(token.value, known, n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise self.error(DdrNameError, f"undefined identifier '{token.value}'{hint}", token)

    def dot_item(self, node: Tree) -> float:
        """``V.x``, ``C.red``: a component, at its value now (a colour's component
        is a number from then on, not an expression of the colour)."""
        value = self.expr(node.children[0])
        word = str(node.children[2].children[0])
        if isinstance(value, ColorValue):
            rgb = self.resolve(value, node).value(self.symbols)
            index = _DOT_COLOUR.get(word)
            if index is None:
                if word in ("filter", "transmit", "t"):  # .t is the 4th item: the filter
                    return 0.0 if not value.terms else float(sum(
                        coef * (self.symbols[sid].filter_transmit[word == "transmit"])
                        for coef, sid in self.resolve(value, node).terms))
                if word in ("gray", "grey"):
                    return float(GRAY_WEIGHTS @ rgb)
                raise self.error(DdrTypeError, f"a colour has no component '.{word}'", node)
            return float(rgb[index])
        if isinstance(value, float):
            value = (value, value, value)
        if isinstance(value, tuple) and word in _DOT_VECTOR:
            return float(value[_DOT_VECTOR[word]])
        raise self.error(DdrTypeError, f"{ex.type_name(value)} has no component '.{word}'", node)

    # ---- arrays (ddrlang.arrays) ------------------------------------------------
    # ``A[i]`` reads the element when the statement is evaluated, not when its
    # tokens are read: the name's token carries the array itself (``bound``, as any
    # name's), the indices are expressions of names bound when read.  The evaluator
    # evaluates a top-level statement as soon as its last token is read and a
    # #declare's value before the next token, so no directive runs between the
    # reading and the evaluation and the element is the one a plain name would see:
    # a #while that fills A[I] and reads A[I - 1] reads each value in its turn.
    # Inside a block (``union { ... }``), which is evaluated when it closes, an
    # element given a new value by a #declare in the block reads the new value in
    # the block's earlier statements too, where POV-Ray reads the old one: to read
    # the old one the tokens would have to carry the array as it was.
    def element(self, node: Tree):
        array, offset, written = self.element_place(node)
        value = array.elements[offset]
        if value is UNSET:
            raise self.error(DdrValueError, f"the element {written} has no value yet (it "
                             "was never given one)", node)
        return value

    def element_place(self, node: Tree) -> tuple[ArrayValue, int, str]:
        """The array and the place in it of the element ``NAME[i]...`` (and its
        indices written out, for messages).  An element that is an array takes the
        indices after its own (``A[i][j]`` of an array of arrays)."""
        token, *indices = node.children
        array, written, used = self.name(token), str(token), 0
        while True:
            if not isinstance(array, ArrayValue):
                what = f"'{token}'" if used == 0 else f"the element {written}"
                raise self.error(DdrTypeError, f"{what} is {ex.type_name(array)}, not an "
                                 "array: it takes no index", indices[used])
            count = len(array.sizes)
            group = indices[used:used + count]
            if len(group) < count:
                raise self.error(DdrValueError, f"{written} has {count} dimensions: an "
                                 f"element needs {count} indices", node)
            places = []
            for dimension, (size, index) in enumerate(zip(array.sizes, group)):
                value = self.float_of(index.children[1])
                try:
                    places.append(checked_index(value, size, dimension, count))
                except ExpressionError as err:
                    raise self.expression_error(err, index) from None
            written += "".join(f"[{place}]" for place in places)
            offset = array.offset(places)
            used += count
            if used == len(indices):
                return array, offset, written
            array = array.elements[offset]
            if array is UNSET:
                raise self.error(DdrValueError, f"the element {written} has no value yet (it "
                                 "was never given one)", indices[used])

    def defined(self, node: Tree) -> float:
        """``defined(Name)``, ``defined(A[i])``: 1 when it has a value (an index out of
        range is an error, as in POV-Ray)."""
        target = node.children[2]
        if isinstance(target, Token):
            return 0.0 if getattr(target, "bound", UNBOUND) is UNBOUND else 1.0
        array, offset, _ = self.element_place(target)
        return 0.0 if array.elements[offset] is UNSET else 1.0

    def array_value(self, node: Tree) -> ArrayValue:
        """``array[N]...`` with its initialiser, if any, a new array."""
        _, *rest = node.children
        sizes = []
        for index in rest:
            if index.data != "index":
                break
            try:
                sizes.append(checked_size(self.float_of(index.children[1])))
            except ExpressionError as err:
                raise self.expression_error(err, index) from None
        count = math.prod(sizes)
        if count > ARRAY_ELEMENT_LIMIT:
            raise self.error(DdrValueError, f"an array of {count:,} elements is too large: at "
                             f"most {ARRAY_ELEMENT_LIMIT:,}", node)
        array = ArrayValue(tuple(sizes))
        if rest[-1].data == "array_initialiser":
            self.initialise(array, rest[-1], 0, 0, node)
        return array

    def initialise(self, array: ArrayValue, node: Tree, dimension: int, offset: int,
                   outer: Tree) -> None:
        """Fill ``array`` from ``node``, the initialiser of its dimension
        ``dimension`` starting at ``offset``: as many items as its size, each
        nested one more deep but the last dimension's, which are values.  ``outer``
        holds ``node``: an empty initialiser has no place of its own."""
        size, last = array.sizes[dimension], dimension == len(array.sizes) - 1
        items = node.children
        if len(items) != size:
            which = f" in dimension {dimension + 1}" if len(array.sizes) > 1 else ""
            raise self.error(DdrValueError, f"the array's size{which} is {size}: its "
                             f"initialiser gives {len(items)} item(s)", node if items else outer)
        stride = math.prod(array.sizes[dimension + 1:])
        for place, item in enumerate(items):
            nested = isinstance(item, Tree) and item.data == "array_initialiser"
            if nested == last:
                raise self.error(DdrValueError, f"the array has {len(array.sizes)} "
                                 f"dimension(s): its initialiser's braces nest "
                                 f"{len(array.sizes)} deep, one item between them for each "
                                 "element", item)
            if nested:
                self.initialise(array, item, dimension + 1, offset + place * stride, node)
            else:
                self.set_element(array, offset + place, self.element_value(item), item)

    def element_value(self, node):
        """An element's value from its expression: an array is copied, as ``#declare`` does."""
        value = self.value_of(node)
        if isinstance(value, ArrayValue) and getattr(node, "data", None) != "array_value":
            return value.copy()
        return value

    def set_element(self, array: ArrayValue, offset: int, value, where) -> None:
        try:
            array.set(offset, value)
        except ExpressionError as err:
            raise self.expression_error(err, where) from None

    def array_function(self, name: str, arguments: list, node: Tree) -> float:
        """``dimensions(A)``; ``dimension_size(A, k)``: the size of dimension ``k``
        (from 1, truncated; 0 outside the array's dimensions, as in POV-Ray)."""
        array = arguments[0] if arguments else None
        count = 1 if name == "dimensions" else 2
        if len(arguments) != count:
            raise self.error(DdrValueError, f"{name} takes {count} argument(s), not "
                             f"{len(arguments)}", node)
        if not isinstance(array, ArrayValue):
            raise self.error(DdrTypeError, f"{name} needs an array, found "
                             f"{ex.type_name(array)}", node.children[2])
        if name == "dimensions":
            return float(len(array.sizes))
        dimension = arguments[1]
        if not isinstance(dimension, float):
            raise self.error(DdrTypeError, f"dimension_size's dimension is a float, not "
                             f"{ex.type_name(dimension)}", node)
        dimension = math.trunc(dimension) if math.isfinite(dimension) else 0
        return float(array.sizes[dimension - 1]) if 1 <= dimension <= len(array.sizes) else 0.0

    def named_constant(self, token: Token) -> float:
        return functions.CONSTANTS[token.value]

    def call(self, node: Tree):
        name, *rest = node.children
        arguments = [self.expr(child) for child in rest
                     if not (isinstance(child, Token) and child.type in ("PAREN_OPEN", "PAREN_CLOSE"))]
        if name.value in ARRAY_FUNCTIONS:
            return self.array_function(name.value, arguments, node)
        if name.value in OBJECT_FUNCTIONS:
            return self.object_function(name.value, arguments, node)
        if name.value == "vturbulence":
            return self.vturbulence(arguments, node)
        return functions.call(name.value, arguments)

    def version_value(self, token: Token) -> float:
        return float(self.version)

    def boolean(self, token: Token) -> float:
        return 1.0 if token.value in ("true", "on", "yes") else 0.0

    def comparison(self, node: Tree) -> float:
        """A comparison of two floats, or of two strings (by their characters' codes,
        as POV-Ray's strcmp)."""
        left, right = self.expr(node.children[0]), self.expr(node.children[2])
        if not (isinstance(left, str) and isinstance(right, str)):
            left, right = (self.float_value(left, node.children[0]),
                           self.float_value(right, node.children[2]))
        test = {"less": left < right, "less_equal": left <= right, "greater": left > right,
                "greater_equal": left >= right, "equal": left == right,
                "not_equal": left != right}[node.data]
        return 1.0 if test else 0.0

    def logic(self, node: Tree) -> float:
        left, right = self.float_of(node.children[0]) != 0.0, self.float_of(node.children[2]) != 0.0
        return 1.0 if (left and right if node.data == "and_" else left or right) else 0.0

    def conditional(self, node: Tree):
        """``C ? A : B``.  POV-Ray evaluates both values as it reads them (a ``rand`` in
        either advances its stream), then takes one."""
        condition, _, if_true, _, if_false = node.children
        chosen = self.truth(condition)
        values = self.expr(if_true), self.expr(if_false)
        return values[0] if chosen else values[1]

    def negation(self, node: Tree) -> float:
        return 0.0 if self.float_of(node.children[1]) != 0.0 else 1.0

    def string_value(self, node) -> str:
        value = self.expr(node)
        if isinstance(value, str):
            return value
        raise self.error(DdrTypeError, f"expected a string, found {ex.type_name(value)}", node)

    def truth(self, node) -> bool:
        return self.float_of(node) != 0.0

    def float_value(self, value, where) -> float:
        if isinstance(value, float):
            return value
        raise self.error(DdrTypeError, f"expected a float, found {ex.type_name(value)}", where)

    def string_of(self, token: Token) -> str:
        """A STRING token's text, POV-Ray's escapes (``\\n``, ``\\"`` ...) read."""
        body, out, i = token.value[1:-1], [], 0
        while i < len(body):
            char = body[i]
            if char == "\\" and i + 1 < len(body):
                i += 1
                char = _ESCAPES.get(body[i], body[i])
            out.append(char)
            i += 1
        return "".join(out)

    def vector(self, node: Tree) -> ex.Vector:
        components = [self.float_of(c) for c in node.children[1:-1]]
        if len(components) == 2:
            return ex.TwoTerms(components + [0.0])
        return tuple(components + [0.0] * (3 - len(components)))

    def paren(self, node: Tree):
        return self.expr(node.children[1])

    def arithmetic(self, node: Tree):
        """``a + b - c * d ...``: the operations down the tree's left side, applied left
        to right without recursion, so that a flat sum of 50,000 terms (POV-Ray reads
        them) is no deeper for Python than one of two."""
        steps = []
        while isinstance(node, Tree) and node.data in _ARITHMETIC:
            steps.append(node)
            node = node.children[0]
        value = self.expr(node)
        for step in reversed(steps):
            operand = self.expr(step.children[1])
            try:
                value = _ARITHMETIC[step.data](value, operand)
            except ExpressionError as err:
                raise self.expression_error(err, step) from None
        return value

    def neg(self, node: Tree):
        return ex.negate(self.expr(node.children[0]))

    def literal_factors(self, node) -> tuple[object, float]:
        """``BASE * f / g ...`` with float factors: ``(BASE, f / g ...)``; when a factor is
        not a float, the whole of ``node`` is the base and the multiplier 1."""
        base, factors = node, []
        while isinstance(base, Tree) and base.data in ("mul", "div"):
            factors.append(base)
            base, _ = base.children
        multiplier = 1.0
        for factor in reversed(factors):
            value = self.expr(factor.children[1])
            if not isinstance(value, float):  # not a multiplier: the literal is all of node
                return node, 1.0
            try:
                if factor.data == "div":
                    value = ex.divide(1.0, value)
                multiplier = ex.finite(multiplier * value)
            except ExpressionError as err:
                raise self.expression_error(err, factor.children[1]) from None
        return base, multiplier

    def rgb(self, node: Tree) -> ColorValue:
        """``rgb S``: a literal.  When ``S`` is ``BASE * f / g ...`` with float factors,
        the literal is ``rgb BASE`` and ``f / g ...`` its multiplier, which the
        rewriter keeps (``#declare Lamp = rgb <1, 0.95, 0.9> * 0.5;``)."""
        base, multiplier = self.literal_factors(node.children[1])
        operand = self.expr(base)
        if isinstance(operand, ColorValue) and multiplier == 1.0:  # rgb of a colour: itself
            return operand
        if isinstance(operand, float):
            value, scalar = (operand, operand, operand), True
        elif isinstance(operand, tuple):
            value, scalar = operand, False
        else:
            raise self.error(DdrTypeError, f"rgb needs a float or a vector, found "
                             f"{ex.type_name(operand)}", node.children[1])
        span = self.span(Tree("literal", [node.children[0], base]))
        return ColorValue(((multiplier, Literal(value, span, scalar)),))

    def color_components(self, node: Tree) -> ColorValue:
        """``color red 1 green 0.5``: a literal of the named components (others 0)."""
        value = [0.0] * 5
        for item in node.children:
            keyword, amount = item.children
            value[_COMPONENTS.index(keyword.value)] = self.float_of(amount)
        return ColorValue(((1.0, Literal(tuple(value[:3]), self.span(node), False,
                                         (value[3], value[4]))),))

    def rgb_ft(self, node: Tree) -> ColorValue:
        """``rgbf``, ``rgbt``, ``rgbft``: a colour with filter and/or transmit; float
        factors after a vector of all components scale them all, as in POV-Ray."""
        keyword, operand_node = node.children
        kind = keyword.type
        count = {"RGBF": 4, "RGBT": 4, "RGBFT": 5}[kind]
        base, multiplier = self.literal_factors(operand_node)
        vector = operand_node
        while isinstance(vector, Tree) and vector.data in ("mul", "div"):
            vector = vector.children[0]
        if isinstance(vector, Tree) and vector.data == "ft_vector":
            if base is not vector:
                raise self.error(DdrTypeError, f"the components of {keyword} can only be "
                                 f"multiplied or divided by floats", operand_node)
            components = [self.float_of(p) for p in base.children if isinstance(p, Tree)
                          or p.type not in ("VEC_OPEN", "VEC_CLOSE")]
            scalar = False
            if len(components) != count:
                raise self.error(DdrValueError, f"{keyword} takes {count} components, not "
                                 f"{len(components)}", node)
        else:  # one float or vector for all components
            base, multiplier = operand_node, 1.0
            operand = self.expr(base)
            if isinstance(operand, float):
                components, scalar = [operand] * count, True
            elif isinstance(operand, tuple):
                components, scalar = list(operand) + [0.0] * (count - 3), False
            else:
                raise self.error(DdrTypeError, f"{keyword} needs a float or a vector, found "
                                 f"{ex.type_name(operand)}", base)
        extra = components[3:]
        if kind == "RGBF":
            filter_transmit = (extra[0], 0.0)
        elif kind == "RGBT":
            filter_transmit = (0.0, extra[0])
        else:
            filter_transmit = (extra[0], extra[1])
        span = self.span(Tree("literal", [keyword, base]))
        return ColorValue(((multiplier, Literal(tuple(components[:3]), span, scalar,
                                                filter_transmit)),))

    def color(self, node: Tree):
        body = node.children[1]
        if isinstance(body, Tree) and body.data in ("color_components", "color_modified"):
            return self.expr(body)
        return self.colour_of_value(body, f"after '{node.children[0]}'")

    def colour_of_value(self, node, where: str) -> ColorValue:
        """The colour of expression ``node``, a vector or a float promoted as POV-Ray
        promotes them: a vector to rgb, a float to all five components."""
        value = self.expr(node)
        if isinstance(value, ColorValue):
            return value
        if isinstance(value, float):
            literal = Literal((value,) * 3, self.span(node), True, (value, value))
            return ColorValue(((1.0, literal),))
        if isinstance(value, tuple):
            return ColorValue(((1.0, Literal(value, self.span(node), False)),))
        raise self.error(DdrTypeError, f"expected a colour {where}, found "
                         f"{ex.type_name(value)}", node)

    def color_modified(self, node: Tree) -> ColorValue:
        """``White filter 0.7``, ``rgb <1, 0, 0> transmit 0.5``: a colour with components
        set.  A literal's own components change (the literal then spans the whole text,
        which a rewrite replaces); of a colour expression only filter and transmit can
        be set: a black constant carries the difference, so its colours stay symbols."""
        base, *items = node.children
        value = self.colour_of_value(base, "before its components")
        single = value.single_literal
        if single is not None and single[0] == 1.0:
            components = list(single[1].value) + list(single[1].filter_transmit)
            for item in items:
                keyword, amount = item.children
                components[_COMPONENTS.index(keyword.value)] = self.float_of(amount)
            literal = Literal(tuple(components[:3]), self.span(node), single[1].scalar and
                              components[0] == components[1] == components[2],
                              (components[3], components[4]))
            return ColorValue(((1.0, literal),))
        current = [0.0, 0.0]
        for coef, key in value.terms:
            key_ft = key.filter_transmit if isinstance(key, Literal) else \
                self.symbols[key].filter_transmit
            current = [current[0] + coef * key_ft[0], current[1] + coef * key_ft[1]]
        wanted = list(current)
        for item in items:
            keyword, amount = item.children
            index = _COMPONENTS.index(keyword.value)
            if index < 3:
                raise self.error(DdrValueError, f"ddrc sets '{keyword}' only in a colour "
                                 "literal (rgb <...> red 1), not of a colour expression", item)
            wanted[index - 3] = self.float_of(amount)
        difference = (wanted[0] - current[0], wanted[1] - current[1])
        if difference == (0.0, 0.0):
            return value
        return ColorValue(value.terms + ((1.0, Literal((0.0, 0.0, 0.0), None, False,
                                                       difference)),))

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
    """The first token of ``node`` (None for a tree without one), past empty
    subtrees such as an empty ``finish { }``."""
    if not isinstance(node, Tree):
        return node
    for child in node.children:
        token = first_token(child)
        if token is not None:
            return token
    return None


def last_token(node):
    """The last token of ``node`` (None for a tree without one), past empty subtrees."""
    if not isinstance(node, Tree):
        return node
    for child in reversed(node.children):
        token = last_token(child)
        if token is not None:
            return token
    return None



def number_text(value: float) -> str:
    return f"{value:g}"
