"""The evaluator: a lark parse tree of ``ddr.lark`` -> :class:`~ddrlang.scene.Scene`.

One pass over the statements in source order, as POV-Ray reads a scene: a
``#declare`` binds its name before the next statement; objects are built with
their modifiers applied in order; top-level objects are flattened into the
scene's primitives with inherited textures.  Expression semantics are in
:mod:`ddrlang.expressions`, transforms in :mod:`ddrlang.transforms`, the
camera in :mod:`ddrlang.camera`.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, replace

import numpy as np
from lark import Token, Tree

from ddrlang import expressions as ex
from ddrlang import transforms
from ddrlang.camera import CameraError, camera_basis
from ddrlang.errors import DdrError, DdrNameError, DdrTypeError, DdrValueError
from ddrlang.expressions import ColorValue, ExpressionError, Literal
from ddrlang.scene import (Box, Camera, Color, ColorSymbol, Cylinder, Finish, Light, Object,
                           Plane, Scene, Settings, Span, Sphere, Texture, Triangle)

_DEFAULT_TEXTURE = Texture()
_HUGE = 1e300  # colours beyond this are treated as overflow
_COLOR_FINISH_ITEMS = ("ambient", "reflection", "emission")


@dataclass(frozen=True)
class PigmentValue:
    """A declared ``pigment { ... }``: a solid colour."""

    color: Color
    type_name = "a pigment"


@dataclass(frozen=True)
class Primitive:
    """An object being built: shape in object space, transform, own texture (or None)."""

    shape: object
    transform: np.ndarray
    texture: Texture | None
    span: Span
    type_name = "an object"


@dataclass(frozen=True)
class Group:
    """A ``union``: its children and its own texture, which children without a
    texture inherit when the union is placed in the scene (POV-Ray's Post_Process)."""

    children: tuple
    texture: Texture | None
    type_name = "an object"


class Evaluator:
    def __init__(self, text: str, filename: str, width: int, height: int):
        self.text = text
        self.filename = filename
        self.width = width
        self.height = height
        self.env: dict[str, object] = {}
        self.declared_at: dict[str, int] = {}
        self.symbols: list[ColorSymbol] = []
        self.colors: dict[str, ColorSymbol] = {}
        self.constants: dict[tuple[float, float, float], int] = {}
        self.magnitudes: list[float] = []  # max |component| of each symbol
        self.objects: list[Object] = []
        self.lights: list[Light] = []
        self.background = Color()
        self.settings: dict[str, object] = {}
        self.camera: Camera | None = None
        self.camera_line = 0
        self.version_seen = False
        self.warnings: list[str] = []
        self._statement = {
            "declare_expr": self.declare_expr,
            "declare_block": self.declare_block,
            "version": self.version,
            "global_settings": self.global_settings,
            "camera": self.camera_statement,
            "light_source": self.light_source,
            "background": self.background_statement,
        }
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
        self._object = {
            "sphere": self.sphere,
            "plane": self.plane,
            "box": self.box,
            "cylinder": self.cylinder,
            "triangle": self.triangle,
            "union": self.union,
            "object_ref": self.object_ref,
        }

    # ---- errors -------------------------------------------------------------
    def error(self, cls, message: str, where) -> DdrError:
        line, column = _position(where)
        return cls(message, self.filename, line, column, self.text)

    def expression_error(self, err: ExpressionError, where) -> DdrError:
        cls = DdrValueError if err.kind == "value" else DdrTypeError
        return self.error(cls, err.message, where)

    def warn(self, message: str, where) -> None:
        line, column = _position(where)
        self.warnings.append(f"{self.filename}:{line}:{column}: warning: {message}")

    # ---- the scene ----------------------------------------------------------
    def scene(self, tree: Tree) -> Scene:
        for statement in tree.children:
            handler = self._statement.get(statement.data)
            if handler is not None:
                handler(statement)
            else:
                self.objects.extend(self.flatten(self.object(statement), None))
        ambient = self.settings.get("ambient_light")
        if ambient is None:
            ambient = Color(((1.0, self.constant((1.0, 1.0, 1.0))),))
        settings = Settings(ambient_light=ambient,
                            max_trace_level=self.settings.get("max_trace_level", 5),
                            adc_bailout=self.settings.get("adc_bailout", 1.0 / 255.0))
        camera = self.camera if self.camera is not None else camera_basis()
        scene = Scene(camera=camera, lights=self.lights, objects=self.objects,
                      background=self.background, settings=settings, symbols=self.symbols,
                      colors=self.colors, width=self.width, height=self.height,
                      filename=self.filename, warnings=self.warnings)
        self.assign_roles(scene)
        return scene

    def assign_roles(self, scene: Scene) -> None:
        symbols = self.symbols

        def mark(color, role):
            if isinstance(color, Color):
                for _, sid in color.terms:
                    symbols[sid].roles.add(role)

        seen = set()
        for obj in scene.objects:
            texture = obj.texture
            if id(texture) in seen:
                continue
            seen.add(id(texture))
            mark(texture.pigment, "pigment")
            mark(texture.finish.ambient, "finish")
            mark(texture.finish.reflection, "finish")
            mark(texture.finish.emission, "emission")
        for light in scene.lights:
            mark(light.color, "light")
        mark(scene.background, "background")
        mark(scene.settings.ambient_light, "ambient_light")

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
        size = sum(abs(coef) * self.magnitudes[sid] for sid, coef in merged.items())
        if not size < _HUGE:
            raise self.error(DdrValueError, "the colour is not finite", where)
        return Color(tuple((coef, sid) for sid, coef in merged.items() if coef != 0.0))

    def color_of(self, node) -> Color:
        value = self.expr(node)
        if isinstance(value, ColorValue):
            return self.resolve(value, node)
        if isinstance(value, PigmentValue):
            return value.color
        if isinstance(value, float):
            raise self.error(DdrTypeError, f"expected a colour, found a float "
                             f"(write rgb {_number(value)})", node)
        raise self.error(DdrTypeError, f"expected a colour, found {ex.type_name(value)}", node)

    # ---- statements ---------------------------------------------------------
    def declare_expr(self, node: Tree) -> None:
        name_token, value_node = node.children
        value = self.expr(value_node)
        if isinstance(value, ColorValue):
            single = value.single_literal
            if single is not None and single[0] != 0.0:
                multiplier, literal = single
                if not all(math.isfinite(c * multiplier) for c in literal.value):
                    raise self.error(DdrValueError, "the colour is not finite", value_node)
                sid = len(self.symbols)
                symbol = ColorSymbol(id=sid, value=np.array(literal.value) * multiplier,
                                     name=str(name_token), declared=True, literal=literal.span,
                                     multiplier=multiplier, scalar_literal=literal.scalar)
                self.symbols.append(symbol)
                self.magnitudes.append(float(np.max(np.abs(symbol.value))))
                self.colors[symbol.name] = symbol
                value = ColorValue(((1.0, sid),))
            else:
                value = ColorValue(self.resolve(value, value_node).terms)
        self.bind(name_token, value)

    def declare_block(self, node: Tree) -> None:
        name_token, block = node.children
        kind = block.data
        if kind == "pigment":
            value = PigmentValue(self.pigment(block))
        elif kind == "finish":
            value = self.finish(block, Finish())
        elif kind == "texture":
            value = self.texture(block)
        else:
            value = self.object(block)
        self.bind(name_token, value)

    def bind(self, name_token: Token, value) -> None:
        name = str(name_token)
        if name in self.env:
            raise self.error(DdrNameError, f"'{name}' is declared twice (first on line "
                             f"{self.declared_at[name]}); ddrc needs one declaration per name",
                             name_token)
        self.env[name] = value
        self.declared_at[name] = name_token.line

    def version(self, node: Tree) -> None:
        value = self.float_of(node.children[0])
        if abs(value - 3.7) > 1e-9:
            raise self.error(DdrValueError, f"ddrc reads POV-Ray 3.7 scenes: write "
                             f"'#version 3.7;', not {_number(value)}", node.children[0])
        self.version_seen = True

    def global_settings(self, node: Tree) -> None:
        for item in node.children:
            key, value_node = item.children
            key = str(key)
            if key == "assumed_gamma":
                gamma = self.float_of(value_node)
                if gamma != 1.0:
                    raise self.error(
                        DdrValueError, f"assumed_gamma must be 1.0, not {_number(gamma)}: ddrc "
                        "works in linear light, so colours are linear rgb numbers and the "
                        "output is not gamma-encoded", value_node)
            elif key == "ambient_light":
                self.settings["ambient_light"] = self.color_of(value_node)
            elif key == "max_trace_level":
                level = self.float_of(value_node)
                if level < 1 or level > 256 or level != int(level):
                    raise self.error(DdrValueError, "max_trace_level must be a whole number "
                                     f"from 1 to 256, not {_number(level)}", value_node)
                self.settings["max_trace_level"] = int(level)
            else:  # adc_bailout
                bailout = self.float_of(value_node)
                if bailout < 0.0:
                    raise self.error(DdrValueError, "adc_bailout must not be negative",
                                     value_node)
                self.settings["adc_bailout"] = bailout

    def camera_statement(self, node: Tree) -> None:
        if self.camera is not None:
            raise self.error(DdrValueError, f"a second camera (the first is on line "
                             f"{self.camera_line}); a scene has one camera", node)
        items: dict[str, object] = {}
        where: dict[str, object] = {"look_at": node}
        for item in node.children[1:]:
            key = str(item.children[0])
            if key == "perspective":
                continue
            value_node = item.children[1]
            if key == "angle":
                items[key] = self.float_of(value_node)
            else:
                items[key] = self.vector_of(value_node)
            where[key] = item
        try:
            self.camera = camera_basis(**items)
        except CameraError as err:
            raise self.error(DdrValueError, err.message, where.get(err.item, node)) from None
        self.camera_line = node.children[0].line

    def light_source(self, node: Tree) -> None:
        position_node, color_node, *items = node.children
        position = np.array(self.vector_of(position_node))
        color = self.color_of(color_node)
        options = {}
        for item in items:
            key = str(item.children[0])
            if key == "shadowless":
                options["shadowless"] = True
            else:
                options[key] = self.float_of(item.children[1])
        self.lights.append(Light(position=position, color=color, **options))

    def background_statement(self, node: Tree) -> None:
        self.background = self.color_of(node.children[0])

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

    def vector_of(self, node) -> ex.Vector:
        value = self.expr(node)
        if isinstance(value, tuple):
            return value
        if isinstance(value, float):
            return (value, value, value)
        raise self.error(DdrTypeError, f"expected a vector, found {ex.type_name(value)}", node)

    def number(self, token: Token) -> float:
        return self.parse_number(token, token)

    def parse_number(self, text: str, where) -> float:
        value = float(text)
        if not math.isfinite(value):
            raise self.error(DdrValueError, f"the number {text} is too large "
                             "(not a finite float64)", where)
        return value

    def vector_literal(self, token: Token) -> ex.Vector:
        a, b, c = ("".join(part.split()) for part in token[1:-1].split(","))
        return (self.parse_number(a, token), self.parse_number(b, token),
                self.parse_number(c, token))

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
        operand = self.expr(node.children[1])
        if isinstance(operand, float):
            value, scalar = (operand, operand, operand), True
        elif isinstance(operand, tuple):
            value, scalar = operand, False
        else:
            raise self.error(DdrTypeError, f"rgb needs a float or a vector, found "
                             f"{ex.type_name(operand)}", node.children[1])
        return ColorValue(((1.0, Literal(value, self.span(node), scalar)),))

    def color(self, node: Tree):
        value = self.expr(node.children[1])
        if isinstance(value, ColorValue):
            return value
        if isinstance(value, float):
            raise self.error(DdrTypeError, f"'{node.children[0]} {_number(value)}' sets filter "
                             "and transmit too in POV-Ray (a transparent colour); write "
                             f"'{node.children[0]} rgb {_number(value)}'", node)
        if isinstance(value, tuple):
            raise self.error(DdrTypeError, f"write '{node.children[0]} rgb <...>': ddrc needs "
                             "the rgb keyword before a colour vector", node)
        raise self.error(DdrTypeError, f"expected a colour after '{node.children[0]}', found "
                         f"{ex.type_name(value)}", node.children[1])

    def axis(self, token: Token) -> ex.Vector:
        return _AXES[token.type]

    def image_size(self, token: Token) -> float:
        return float(self.width if token.type == "IMAGE_WIDTH" else self.height)

    # ---- textures -------------------------------------------------------------
    def pigment(self, node: Tree) -> Color:
        if not node.children:
            return Color()
        return self.color_of(node.children[0])

    def finish(self, node: Tree, base: Finish) -> Finish:
        children = node.children
        if children and isinstance(children[0], Token):
            base = self.declared(children[0], Finish, "a finish")
            children = children[1:]
        changes = {}
        for item in children:
            key = item.children[0].value
            if len(item.children) == 1:  # bare `metallic`
                changes[key] = 1.0
            elif key in _COLOR_FINISH_ITEMS:
                value = self.expr(item.children[1])
                if isinstance(value, ColorValue):
                    changes[key] = self.resolve(value, item.children[1])
                elif isinstance(value, float):
                    changes[key] = value
                else:
                    raise self.error(DdrTypeError, f"{key} needs a float or a colour, found "
                                     f"{ex.type_name(value)}", item.children[1])
            else:
                changes[key] = self.float_of(item.children[1])
        return replace(base, **changes) if changes else base

    def texture(self, node: Tree) -> Texture:
        children = node.children
        texture = _DEFAULT_TEXTURE
        if children and isinstance(children[0], Token):
            texture = self.declared(children[0], Texture, "a texture")
            children = children[1:]
        for item in children:
            if item.data == "pigment":
                texture = Texture(self.pigment(item), texture.finish)
            else:
                texture = Texture(texture.pigment, self.finish(item, texture.finish))
        return texture

    def declared(self, token: Token, cls, what: str):
        value = self.name(token)
        if not isinstance(value, cls):
            raise self.error(DdrTypeError, f"'{token}' is {ex.type_name(value)}, not {what}",
                             token)
        return value

    # ---- objects --------------------------------------------------------------
    def object(self, node: Tree):
        return self._object[node.data](node)

    def span(self, node: Tree) -> Span:
        first, last = _first_token(node), _last_token(node)
        return Span(self.filename, first.line, first.column, last.end_line, last.end_column,
                    first.start_pos, last.end_pos)

    def primitive(self, node: Tree, shape, n_args: int):
        prim = Primitive(shape, transforms.IDENTITY, None, self.span(node))
        return self.modify(prim, node.children[1 + n_args:])

    def sphere(self, node: Tree):
        c = node.children[1:]
        center = self.vector_of(c[0])
        radius = self.float_of(c[1])
        if radius <= 0.0:
            raise self.error(DdrValueError, f"the sphere's radius must be positive, not "
                             f"{_number(radius)}", c[1])
        return self.primitive(node, Sphere(np.array(center), radius), 2)

    def plane(self, node: Tree):
        c = node.children[1:]
        normal = np.array(self.vector_of(c[0]))
        length = float(np.linalg.norm(normal))
        if length == 0.0:
            raise self.error(DdrValueError, "the plane's normal is the zero vector", c[0])
        return self.primitive(node, Plane(normal / length, self.float_of(c[1])), 2)

    def box(self, node: Tree):
        c = node.children[1:]
        a, b = np.array(self.vector_of(c[0])), np.array(self.vector_of(c[1]))
        return self.primitive(node, Box(np.minimum(a, b), np.maximum(a, b)), 2)

    def cylinder(self, node: Tree):
        c = node.children[1:]
        base, cap = np.array(self.vector_of(c[0])), np.array(self.vector_of(c[1]))
        radius = self.float_of(c[2])
        if np.array_equal(base, cap):
            raise self.error(DdrValueError, "the cylinder's base and cap are the same point",
                             c[1])
        if radius <= 0.0:
            raise self.error(DdrValueError, f"the cylinder's radius must be positive, not "
                             f"{_number(radius)}", c[2])
        return self.primitive(node, Cylinder(base, cap, radius), 3)

    def triangle(self, node: Tree):
        c = node.children[1:]
        a, b, d = (np.array(self.vector_of(c[i])) for i in range(3))
        if not np.any(np.cross(b - a, d - a)):
            raise self.error(DdrValueError, "the triangle is degenerate (its corners are on "
                             "one line)", node)
        return self.primitive(node, Triangle(a, b, d), 3)

    def union(self, node: Tree):
        children = []
        modifiers = []
        for child in node.children[1:]:
            if child.data in self._object:
                children.append(self.object(child))
            else:
                modifiers.append(child)
        if not children:
            raise self.error(DdrValueError, "an empty union", node)
        return self.modify(Group(tuple(children), None), modifiers)

    def object_ref(self, node: Tree):
        _, first, *modifiers = node.children
        if isinstance(first, Token):
            base = self.declared(first, (Primitive, Group), "an object")
        else:
            base = self.object(first)
        return self.modify(base, modifiers)

    def modify(self, obj, modifiers):
        for mod in modifiers:
            kind = mod.data
            if kind == "transform":
                obj = _transformed(obj, self.transform(mod))
                continue
            elif kind == "open":
                if not (isinstance(obj, Primitive) and isinstance(obj.shape, Cylinder)):
                    raise self.error(DdrValueError, "'open' applies only to a cylinder", mod)
                obj = replace(obj, shape=replace(obj.shape, open=True))
            else:
                texture = obj.texture or _DEFAULT_TEXTURE
                if kind == "pigment":
                    texture = Texture(self.pigment(mod), texture.finish)
                elif kind == "finish":
                    texture = Texture(texture.pigment, self.finish(mod, texture.finish))
                else:
                    texture = self.texture(mod)
                obj = _retextured(obj, texture)
        return obj

    def transform(self, node: Tree) -> np.ndarray:
        key, value_node = node.children
        v = self.vector_of(value_node)
        if key.type == "TRANSLATE":
            return transforms.translation(v)
        if key.type == "ROTATE":
            return transforms.rotation(v)
        if 0.0 in v:
            self.warn("a scale component of 0 is replaced by 1 (as POV-Ray does)", node)
            v = tuple(1.0 if c == 0.0 else c for c in v)
        return transforms.scaling(v)

    def flatten(self, obj, inherited: Texture | None):
        if isinstance(obj, Primitive):
            texture = obj.texture or inherited or _DEFAULT_TEXTURE
            return [Object(obj.shape, obj.transform, texture, obj.span)]
        texture = obj.texture or inherited
        flat = []
        for child in obj.children:
            flat.extend(self.flatten(child, texture))
        return flat


_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


def _transformed(obj, matrix: np.ndarray):
    if isinstance(obj, Primitive):
        return Primitive(obj.shape, matrix @ obj.transform, obj.texture, obj.span)
    return Group(tuple(_transformed(c, matrix) for c in obj.children), obj.texture)


def _retextured(obj, texture: Texture):
    if isinstance(obj, Primitive):
        return Primitive(obj.shape, obj.transform, texture, obj.span)
    return Group(obj.children, texture)


def _position(where) -> tuple[int, int]:
    token = _first_token(where) if isinstance(where, Tree) else where
    if isinstance(token, Token):
        return token.line or 0, token.column or 0
    return 0, 0


def _first_token(node):
    while isinstance(node, Tree):
        if not node.children:
            return None
        node = node.children[0]
    return node


def _last_token(node):
    while isinstance(node, Tree):
        if not node.children:
            return None
        node = node.children[-1]
    return node


def _number(value: float) -> str:
    return f"{value:g}"
