"""The function language of the front end: a ``function { ... }`` block, as the
token stream holds it, parsed (the grammar's ``function_definition``) and checked
into a :class:`ddrlang.scene.Function`; and a declared function called in the
scene's expressions (``#declare H = F(1, 2, 3);``), evaluated by
:mod:`ddrlang.function_vm`.

As in POV-Ray, a function's own parameters (``x, y, z`` unless it lists others;
``u`` and ``v`` are ``x`` and ``y``) are its variables; any other value in it (a
declared float, ``pi``, ``V.x``) is read when the function is, as a constant.
"""
from __future__ import annotations

import numpy as np
from lark import Token, Tree

from ddrlang import expressions as ex
from ddrlang import function_vm
from ddrlang.errors import DdrNameError, DdrTypeError, DdrUnsupportedError, DdrValueError
from ddrlang.evaluate_expressions import ExpressionEvaluator
from ddrlang.scene import (Feature, Function, FunctionCall, FunctionParameter, FunctionPattern,
                           FunctionPigment, FunctionSpline, FunctionTransform, PatternPigment)
from ddrlang.splines import KINDS, Spline
from ddrlang.stream import feed, feed_end

#: Tree node -> the operation of ddrlang.scene.FunctionCall.
_OPERATORS = {"add": "+", "sub": "-", "mul": "*", "div": "/", "neg": "neg",
              "less": "<", "less_equal": "<=", "greater": ">", "greater_equal": ">=",
              "equal": "=", "not_equal": "!=", "and_": "&", "or_": "|"}
_DEFAULT_PARAMETERS = ("x", "y", "z")
#: The components of a pigment's function, by member name (fncode.cpp; 5: the grey).
_MEMBERS = {"x": 0, "u": 0, "red": 0, "y": 1, "v": 1, "green": 1, "z": 2, "blue": 2,
            "t": 3, "filter": 3, "transmit": 4, "gray": 5, "grey": 5}
#: The names of POV-Ray's registers x, y, z: in a function, ``x`` and ``u`` are the
#: last parameter named either (0 if none is), ``y`` and ``v`` likewise, and ``z``
#: (FNCode::compile_variable and compile_parameters).
_REGISTERS = {"x": ("x", "u"), "u": ("x", "u"), "y": ("y", "v"), "v": ("y", "v"),
              "z": ("z",)}
#: The noise generator of a scene that names none: the original one below #version 3.5.
_ORIGINAL_NOISE_BEFORE = 3.5
_PUNCTUATION = frozenset({"PAREN_OPEN", "PAREN_CLOSE", "QMARK", "COLON", "VEC_OPEN",
                          "VEC_CLOSE", "LESS_EQUAL", "GREATER_EQUAL", "EQUAL", "NOT_EQUAL",
                          "AND", "OR", "NOT"})


class FunctionEvaluator(ExpressionEvaluator):
    """Functions of POV-Ray's function language, read and called."""

    def pattern_settings_now(self) -> dict[str, int]:
        """The scene's ``number_of_waves`` and ``noise_generator`` as POV-Ray has them
        at this point of the reading: global_settings' so far, else the defaults of the
        ``#version`` in effect.  A function evaluated while the scene is read (a call
        in its expressions, a height_field's image) takes these; the renderer, the
        last ones."""
        return {"number_of_waves": int(self.settings.get("number_of_waves", 10)),
                "noise_generator": int(self.settings.get(
                    "noise_generator", 1 if self.version < _ORIGINAL_NOISE_BEFORE else 2))}

    def function_of(self, block: Token) -> Function:
        """The Function of a ``function`` or ``spline`` OTHER_BLOCK (its tokens held by
        the stream)."""
        if block.value == "spline":
            return self.spline_of(block)
        tree = self._held_tree(block, "function_definition")
        parameters = _DEFAULT_PARAMETERS
        body = tree.children[-1]
        body = body if body.data == "function_transform" else body.children[0]
        for child in tree.children[1:-1]:
            if isinstance(child, Tree) and child.data == "function_parameters":
                parameters = tuple(str(t) for t in child.children
                                   if t.type not in ("PAREN_OPEN", "PAREN_CLOSE"))
        return self.function_of_body(body, parameters, self.span(Tree("at", [block])))

    def function_of_body(self, body, parameters: tuple, span) -> Function:
        """The Function of a function's body (``function_body``'s child) of
        ``parameters``, written at ``span``."""
        if isinstance(body, Tree) and body.data == "function_transform":
            return Function(parameters, FunctionTransform(self.transform_value(body.children[1])),
                            span)
        if isinstance(body, Tree) and body.data in ("pigment", "other_pigment"):
            return Function(parameters, self._function_pigment(body, span), span)
        if isinstance(body, Token) and body.value == "spline":
            return self.spline_of(body)
        if isinstance(body, Token) and body.type == "OTHER_BLOCK" and \
                getattr(body, "bound", None) is not None:  # `pattern { ... }`
            return Function(parameters, self._function_pattern(body, span), span)
        if isinstance(body, Token) and body.type == "OTHER_BLOCK":
            return Function(parameters, Feature(f"a function of a {body}", span), span)
        internal = self._internal_body(body)
        if internal is not None:
            return internal
        return Function(parameters, self.function_term(body, parameters), span)

    def spline_of(self, block: Token) -> Function:
        """``spline { [Spline] [kind] T, V ... }`` as POV-Ray's Parse_Spline reads it: a
        function of one parameter, the spline's value there."""
        tokens = list(block.bound)
        base = getattr(tokens[2], "bound", None) if len(tokens) > 3 else None
        if isinstance(base, Function) and isinstance(base.body, FunctionSpline):
            del tokens[2]  # the spline it starts from
            spline = base.body.spline
        else:
            spline = Spline("linear", np.zeros(0), np.zeros((0, 5)), 2)
        tree = self._parsed_tokens(tokens, "spline_definition")
        for child in tree.children[1:]:
            if child.data == "spline_kind":
                spline = Spline(KINDS[str(child.children[0])], spline.parameters, spline.values,
                                spline.terms)
            elif child.data == "spline_entry":
                where, value_node = child.children[0], child.children[1]
                parameter = self.float_of(where)
                value = self.expr(value_node)
                if isinstance(value, float):
                    value, terms = (value,) * 5, 1
                elif isinstance(value, tuple):
                    terms = 2 if isinstance(value, ex.TwoTerms) else 3
                else:
                    raise self.error(DdrTypeError, "a spline's entry is a parameter and a "
                                     f"vector, not {ex.type_name(value)}", value_node)
                spline = spline.with_entry(parameter, value, terms)
        if not len(spline.parameters):
            raise self.error(DdrValueError, "a spline needs at least one entry", block)
        return Function(("t",), FunctionSpline(spline), self.span(Tree("at", [block])))

    def _held_tree(self, block: Token, start: str) -> Tree:
        """The tree of a block whose tokens the stream holds, parsed from ``start``."""
        return self._parsed_tokens(block.bound, start)

    def _parsed_tokens(self, tokens: list, start: str) -> Tree:
        """The tree of ``tokens``, parsed from ``start``."""
        interactive = self.stream.parser.parse_interactive(start=start)
        for token in tokens:
            feed(interactive, token)
        return feed_end(interactive, tokens[-1])

    def _function_pattern(self, block: Token, span):
        """The FunctionPattern of ``function { pattern { ... } }``, read as a pigment's
        pattern and modifiers are (or the feature of what in it ddrc does not draw)."""
        tree = self._held_tree(block, "pattern_definition")
        value = self.pigment_body(tree.children[1:], tree)
        if value.features:
            return Feature("a function of a pattern with " + value.features[0].name, span)
        if not isinstance(value.pigment, PatternPigment):
            raise self.error(DdrValueError, "a function's pattern names its pattern "
                             "(pattern { bozo })", block)
        return FunctionPattern(value.pigment)

    def _function_pigment(self, node: Tree, span):
        """The FunctionPigment of ``function { pigment { ... } }`` (or the feature of
        what in it ddrc does not draw).  A function's value is a number, not an
        expression of colours: the colours of the pigment are locked (``// ddr:
        lock``), so that a fit never moves what the function reads."""
        value = self.pigment(node)
        if value.features:
            return Feature("a function of a pigment with " + value.features[0].name, span)
        pigment = value.pigment
        if isinstance(pigment, PatternPigment) and any(p.pattern.kind == "uv_mapping"
                                                       for p in pigment.patterns()):
            return Feature("a function of a uv_mapped pigment", span)  # no surface there
        leaves = pigment.leaves() if isinstance(pigment, PatternPigment) else (pigment,)
        for leaf in leaves:
            for _, sid in leaf.terms:
                self.symbols[sid].locked = True
        rows = [np.concatenate([leaf.value(self.symbols), leaf.filter_transmit(self.symbols)])
                for leaf in leaves]
        return FunctionPigment(pigment, np.array(rows, dtype=np.float64).reshape(-1, 5))

    def _internal_body(self, body) -> Function | None:
        """``function { internal(N) }`` (functions.inc's declarations): N's function,
        with N's parameters after x, y, z; None for any other body."""
        if not (isinstance(body, Tree) and body.data == "call" and
                str(body.children[0]) == "internal"):
            return None
        arguments = _arguments(body)
        number = self.float_of(arguments[0]) if len(arguments) == 1 else None
        if number is None or number not in function_vm.INTERNAL_NAMES:
            raise self.error(DdrValueError, "internal takes the number of one of POV-Ray's "
                             f"internal functions, 0 to {len(function_vm.INTERNAL_NAMES) - 1}",
                             body)
        name, count = function_vm.INTERNAL_NAMES[int(number)]
        parameters = _DEFAULT_PARAMETERS + tuple(f"P{i}" for i in range(count))
        span = self.span(body)
        if int(number) not in function_vm.INTERNALS and \
                int(number) not in function_vm.NOISE_INTERNALS:
            return Function(parameters, Feature(f"the internal function '{name}'", span), span)
        call = FunctionCall("internal", tuple(FunctionParameter(i, p)
                                              for i, p in enumerate(parameters)),
                            number=int(number))
        return Function(parameters, call, span)

    def function_term(self, node, parameters: tuple[str, ...]):
        """The FunctionTerm of the expression ``node`` of a function with ``parameters``."""
        if isinstance(node, Token):
            name = node.value if node.type in ("NAME", "X", "Y", "Z", "U", "V") else None
            if name in _REGISTERS:
                return _register(name, parameters)
            if name in parameters:
                return FunctionParameter(parameters.index(name), name)
            return self._constant(node)
        kind = node.data
        if kind == "paren":
            return self.function_term(node.children[1], parameters)
        if kind in _OPERATORS:
            operands = tuple(self.function_term(child, parameters) for child in node.children
                             if isinstance(child, Tree) or child.type not in _PUNCTUATION)
            return _folded(FunctionCall(_OPERATORS[kind], operands))
        if kind == "call":
            return self._function_call(node, parameters)
        if kind in ("not_", "conditional"):
            raise self.error(DdrValueError, "POV-Ray's functions have no "
                             f"'{'!' if kind == 'not_' else '? :'}' (select() chooses)", node)
        if kind == "dot_item" and not (isinstance(node.children[0], Tree) and
                                       node.children[0].data == "call"):
            raise self.error(DdrTypeError, "a function's values are floats: POV-Ray reads no "
                             "vector in a function", node)
        if not _uses(node, parameters):
            return self._constant(node)
        if kind == "dot_item":  # a component of a pigment's function
            return self._component(node, parameters)
        raise self.error(DdrTypeError, "a function's values are floats: this is not one of "
                         "its operations", node)

    def _component(self, node: Tree, parameters: tuple[str, ...]):
        """``F(x, y, z).red``: a component of a function of a pigment (fncode.cpp's
        member names)."""
        call, word = node.children[0], str(node.children[-1].children[0])
        callee = getattr(call.children[0], "bound", None)
        if isinstance(callee, Function) and isinstance(callee.body, FunctionTransform):
            return self._transform_component(node, callee, word, parameters)
        if isinstance(callee, Function) and isinstance(callee.body, FunctionSpline):
            return self._spline_component(node, callee, word, parameters)
        if not isinstance(callee, Function) or not isinstance(callee.body, FunctionPigment):
            if isinstance(callee, Function) and isinstance(callee.body, Feature):
                return callee.body
            raise self.error(DdrTypeError, f"'.{word}' is a component of a colour: "
                             f"{call.children[0]} is not a function of a pigment", node)
        if word not in _MEMBERS:
            raise self.error(DdrValueError, f"a colour has no component '.{word}' (its "
                             "components: x, y, z, t, u, v, red, green, blue, filter, "
                             "transmit, gray)", node)
        arguments = tuple(self.function_term(a, parameters) for a in _arguments(call))
        if len(arguments) != len(callee.parameters):
            raise self.error(DdrValueError, f"{call.children[0]} takes "
                             f"{len(callee.parameters)} argument(s), not {len(arguments)}", call)
        return FunctionCall("pigment", arguments, callee=callee, number=_MEMBERS[word])

    def _transform_component(self, node: Tree, callee: Function, word: str,
                             parameters: tuple[str, ...]):
        """``F(a, b, c).x`` of a function of a transform: a row of its matrix times the
        point, written out as the function's own sums and products."""
        call = node.children[0]
        row = {"x": 0, "u": 0, "y": 1, "v": 1, "z": 2}.get(word)
        if row is None:
            raise self.error(DdrValueError, f"a vector has no component '.{word}' (its "
                             "components: x, y, z, u, v)", node)
        arguments = tuple(self.function_term(a, parameters) for a in _arguments(call))
        if len(arguments) != 3:
            raise self.error(DdrValueError, f"{call.children[0]} takes 3 argument(s), not "
                             f"{len(arguments)}", call)
        coefficients = callee.body.matrix[row]
        term = float(coefficients[3])
        for coefficient, argument in zip(coefficients[:3], arguments):
            term = _folded(FunctionCall("+", (term, _folded(FunctionCall(
                "*", (float(coefficient), argument))))))
        return term

    def _spline_component(self, node: Tree, callee: Function, word: str,
                          parameters: tuple[str, ...]):
        """``S(t).y`` of a spline: a component of its value at ``t``."""
        call = node.children[0]
        number = _MEMBERS.get(word, 5)
        if number >= callee.body.spline.terms:
            raise self.error(DdrValueError, f"this spline's values have "
                             f"{callee.body.spline.terms} components: no '.{word}'", node)
        arguments = tuple(self.function_term(a, parameters) for a in _arguments(call))
        if len(arguments) != 1:
            raise self.error(DdrValueError, f"{call.children[0]} takes 1 argument(s), not "
                             f"{len(arguments)}", call)
        return FunctionCall("spline", arguments, callee=callee, number=number)

    def _constant(self, node) -> float:
        value = self.expr(node)
        if not isinstance(value, float):
            raise self.error(DdrTypeError, f"a function's values are floats, not "
                             f"{ex.type_name(value)}", node)
        return value

    def _function_call(self, node: Tree, parameters: tuple[str, ...]):
        name = node.children[0]
        arguments = tuple(self.function_term(a, parameters) for a in _arguments(node))
        callee = getattr(name, "bound", None)
        callee = callee if isinstance(callee, Function) else None
        if callee is not None:
            if isinstance(callee.body, Feature):  # a function of a spline ...: its own calls
                return callee.body
            if isinstance(callee.body, FunctionPigment):
                raise self.error(DdrTypeError, f"{name} gives a colour: a function takes one "
                                 "of its components (.red, .gray ...)", node)
            if isinstance(callee.body, (FunctionTransform, FunctionSpline)):
                raise self.error(DdrTypeError, f"{name} gives a vector: a function takes one "
                                 "of its components (.x, .y, .z)", node)
            if len(arguments) != len(callee.parameters):
                raise self.error(DdrValueError, f"{name} takes {len(callee.parameters)} "
                                 f"argument(s), not {len(arguments)}", node)
            return FunctionCall("call", arguments, callee=callee)
        counts = function_vm.OPERATIONS.get(name.value, (None, None))[0]
        if name.value not in function_vm.OPERATIONS:
            raise self.error(DdrNameError, f"'{name}' is not a function of POV-Ray's function "
                             "language", name)
        if counts is not None and len(arguments) not in counts or not arguments:
            raise self.error(DdrValueError, f"{name} does not take {len(arguments)} "
                             "argument(s)", node)
        return _folded(FunctionCall(name.value, arguments))

    def _pigment_value(self, function: Function, node: Tree) -> ex.ColorValue:
        """``P(x, y, z)`` of a function of a pigment: its colour there, by the
        renderer's pigments, in single precision as POV-Ray's colours are (a constant:
        the pigment's colours are locked)."""
        if self.geometry is None:
            raise self.error(DdrValueError, f"{node.children[0]} is a function of a pigment, "
                             "which ddrc evaluates in the scene's expressions only with its "
                             "renderer (ddrlang.parse(..., geometry=...))", node)
        arguments = [self.float_of(a) for a in _arguments(node)]
        if len(arguments) != len(function.parameters):
            raise self.error(DdrValueError, f"{node.children[0]} takes "
                             f"{len(function.parameters)} argument(s), not {len(arguments)}", node)
        pigment = self.geometry.function_internals(**self.pattern_settings_now())["pigment"]
        channels = np.asarray(pigment(function.body, *arguments[:3]), dtype=np.float32).reshape(5)
        return ex.ColorValue(((1.0, ex.Literal(tuple(float(c) for c in channels[:3]), None, False,
                                               (float(channels[3]), float(channels[4])))),))

    def vturbulence(self, arguments: list, node: Tree) -> ex.Vector:
        """``vturbulence(lambda, omega, octaves, P)``: POV-Ray's vector turbulence at
        ``P`` (DTurbulence, the octaves cut to 1..10 as its parser does), by the
        renderer's noise."""
        if len(arguments) != 4:
            raise self.error(DdrTypeError, "vturbulence takes lambda, omega, octaves and a "
                             f"point, not {len(arguments)} argument(s)", node)
        places = _arguments(node)
        lambda_, omega, octaves = (self.float_value(value, where)
                                   for value, where in zip(arguments[:3], places))
        point = self.vector_value(arguments[3], places[3])
        if self.geometry is None:
            raise self.error(DdrUnsupportedError, "vturbulence needs ddrc's renderer (its "
                             "noise): the scene was read without one "
                             "(ddrlang.parse(..., geometry=...))", node)
        turbulence = self.geometry.function_internals(**self.pattern_settings_now())["vturbulence"]
        value = turbulence(lambda_, omega, min(max(int(octaves), 1), 10), point)
        try:
            return ex.finite_vector(tuple(float(c) for c in value))
        except ex.ExpressionError as err:
            raise self.expression_error(err, node) from None

    def _spline_value(self, function: Function, node: Tree):
        """``S(t)``: the spline's value at ``t``, a vector of its terms."""
        arguments = [self.float_of(a) for a in _arguments(node)]
        if len(arguments) != 1:
            raise self.error(DdrValueError, f"{node.children[0]} takes 1 argument(s), not "
                             f"{len(arguments)}", node)
        spline = function.body.spline
        if spline.terms > 3:
            raise self.error(DdrUnsupportedError, f"a spline of {spline.terms} components: "
                             "ddrc's vectors have 2 or 3", node)
        value = spline.evaluate(arguments[0])
        try:
            vector = ex.finite_vector(tuple(float(c) for c in value[:3]))
        except ex.ExpressionError as err:
            raise self.expression_error(err, node) from None
        return ex.TwoTerms(vector[:2] + (0.0,)) if spline.terms == 2 else vector

    def call(self, node: Tree):
        """A call in the scene's expressions: of a declared function, evaluated here,
        else of a built-in one."""
        name = node.children[0]
        if not isinstance(getattr(name, "bound", None), Function):
            if name.value == "internal":
                raise self.error(DdrNameError, f"'{name}' is a word of functions only "
                                 "(function { ... })", name)
            return super().call(node)
        function = name.bound
        if isinstance(function.body, FunctionSpline):
            return self._spline_value(function, node)
        if isinstance(function.body, FunctionTransform):
            arguments = [self.float_of(a) for a in _arguments(node)]
            if len(arguments) != 3:
                raise self.error(DdrValueError, f"{name} takes 3 argument(s), not "
                                 f"{len(arguments)}", node)
            moved = function.body.matrix @ np.array(arguments + [1.0])
            try:
                return ex.finite_vector(tuple(float(c) for c in moved[:3]))
            except ex.ExpressionError as err:
                raise self.expression_error(err, node) from None
        if isinstance(function.body, FunctionPigment):
            return self._pigment_value(function, node)
        missing = function.features()[0].name if function.features() else None
        renderers = {}
        if missing is None:
            missing = function_vm.evaluable(function)
            if missing is not None and self.geometry is not None:  # the renderer's noise ...
                renderers = self.geometry.function_internals(**self.pattern_settings_now())
                missing = function_vm.evaluable(function, function_vm.INTERNALS | renderers)
        if missing is not None:
            raise self.error(DdrValueError, f"{name} calls {missing}, which ddrc does not "
                             "evaluate in the scene's expressions yet", node)
        arguments = [self.float_of(a) for a in _arguments(node)]
        if len(arguments) != len(function.parameters):
            raise self.error(DdrValueError, f"{name} takes {len(function.parameters)} "
                             f"argument(s), not {len(arguments)}", node)
        return float(function.evaluate(arguments, renderers))


def _folded(call: FunctionCall):
    """``call``, or its value where its arguments are all constants."""
    if all(isinstance(argument, float) for argument in call.arguments):
        return float(Function((), call).evaluate(()))
    return call


def _register(name: str, parameters: tuple[str, ...]):
    """The term of ``x``, ``y``, ``z``, ``u`` or ``v`` in a function of ``parameters``."""
    named = [i for i, parameter in enumerate(parameters) if parameter in _REGISTERS[name]]
    return FunctionParameter(named[-1], parameters[named[-1]]) if named else 0.0


def _arguments(call: Tree) -> list:
    return [c for c in call.children[1:]
            if not (isinstance(c, Token) and c.type in ("PAREN_OPEN", "PAREN_CLOSE"))]


def _uses(node, parameters: tuple[str, ...]) -> bool:
    """Whether ``node`` reads a parameter (or x, y, z, which are parameters only) or
    calls a declared function (which the renderer may have to evaluate)."""
    todo = [node]
    while todo:
        item = todo.pop()
        if isinstance(item, Tree):
            if item.data != "dot_word":  # `V.x`: a component, not the register
                todo.extend(item.children)
        elif item.type in ("X", "Y", "Z", "U", "V") or item.type == "NAME" and (
                item.value in parameters or item.value in _REGISTERS) or (
                isinstance(getattr(item, "bound", None), Function)):  # the renderer's to call
            return True
    return False
