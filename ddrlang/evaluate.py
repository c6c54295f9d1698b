"""The evaluator: a lark parse tree of ``ddr.lark`` -> :class:`~ddrlang.scene.Scene`.

One pass over the statements in source order, as POV-Ray reads a scene: a
``#declare`` binds its name before the next statement; top-level objects are
flattened into the scene's primitives; roles are given to the colours the
placed objects, lights and settings use.  The layers below, one concern each:
:mod:`ddrlang.evaluate_expressions` (names, symbols, expressions),
:mod:`ddrlang.evaluate_textures`, :mod:`ddrlang.evaluate_objects`.
"""
from __future__ import annotations

import math

import numpy as np
from lark import Token, Tree

from ddrlang.camera import CameraError, camera_basis
from ddrlang.errors import DdrNameError, DdrValueError
from ddrlang.evaluate_expressions import number_text
from ddrlang.evaluate_objects import ObjectEvaluator
from ddrlang.expressions import ColorValue, PigmentValue
from ddrlang.limits import AMOUNT_LIMIT, COORDINATE_LIMIT, REFLECTION_PRODUCT_LIMIT
from ddrlang.scene import Camera, Color, ColorSymbol, Finish, Light, Object, Scene, Settings


#: The most a light's float item may be in magnitude.
LIGHT_LIMITS = {"fade_distance": COORDINATE_LIMIT, "fade_power": AMOUNT_LIMIT}


class Evaluator(ObjectEvaluator):
    def __init__(self, text: str, filename: str, width: int, height: int):
        super().__init__(text, filename, width, height)
        self.declared_at: dict[str, int] = {}
        self.objects: list[Object] = []
        self.lights: list[Light] = []
        self.background = Color()
        self.settings: dict[str, object] = {}
        self.camera: Camera | None = None
        self.camera_line = 0
        self.version_seen = False
        self._statement = {
            "declare_expr": self.declare_expr,
            "declare_block": self.declare_block,
            "version": self.version,
            "global_settings": self.global_settings,
            "camera": self.camera_statement,
            "light_source": self.light_source,
            "background": self.background_statement,
        }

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
        self.check_reflections(settings.max_trace_level)
        camera = self.camera if self.camera is not None else camera_basis()
        scene = Scene(camera=camera, lights=self.lights, objects=self.objects,
                      background=self.background, settings=settings, symbols=self.symbols,
                      colors=self.colors, width=self.width, height=self.height,
                      filename=self.filename, warnings=self.warnings)
        self.assign_roles(scene)
        return scene

    def check_reflections(self, max_trace_level: int) -> None:
        """A DdrValueError at a reflection whose product over ``max_trace_level``
        bounces passes ddrlang.limits.REFLECTION_PRODUCT_LIMIT."""
        for size, where in self.reflections:
            if size > 1.0 and max_trace_level * math.log10(size) > math.log10(
                    REFLECTION_PRODUCT_LIMIT):
                raise self.error(DdrValueError, f"reflection {number_text(size)} compounds "
                                 f"over max_trace_level {max_trace_level} bounces beyond "
                                 f"{number_text(REFLECTION_PRODUCT_LIMIT)}: lower the reflection "
                                 "or max_trace_level", where)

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

    # ---- statements ---------------------------------------------------------
    def declare_expr(self, node: Tree) -> None:
        name_token, value_node = node.children
        value = self.expr(value_node)
        if isinstance(value, ColorValue):
            single = value.single_literal
            if single is not None and single[0] != 0.0:
                multiplier, literal = single
                self.check_color_size(max(abs(c * multiplier) for c in literal.value),
                                      value_node)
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
                             f"'#version 3.7;', not {number_text(value)}", node.children[0])
        self.version_seen = True

    def global_settings(self, node: Tree) -> None:
        for item in node.children:
            key, value_node = item.children
            key = str(key)
            if key == "assumed_gamma":
                gamma = self.float_of(value_node)
                if gamma != 1.0:
                    raise self.error(
                        DdrValueError, f"assumed_gamma must be 1.0, not {number_text(gamma)}: ddrc "
                        "works in linear light, so colours are linear rgb numbers and the "
                        "output is not gamma-encoded", value_node)
            elif key == "ambient_light":
                self.settings["ambient_light"] = self.color_of(value_node)
            elif key == "max_trace_level":
                level = self.float_of(value_node)
                if level < 1 or level > 256 or level != int(level):
                    raise self.error(DdrValueError, "max_trace_level must be a whole number "
                                     f"from 1 to 256, not {number_text(level)}", value_node)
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
                items[key] = self.point_of(value_node, f"the camera's {key}")
            where[key] = item
        try:
            self.camera = camera_basis(**items)
        except CameraError as err:
            raise self.error(DdrValueError, err.message, where.get(err.item, node)) from None
        self.camera_line = node.children[0].line

    def light_source(self, node: Tree) -> None:
        position_node, color_node, *items = node.children
        position = np.array(self.point_of(position_node, "the light's position"))
        color = self.color_of(color_node)
        options = {}
        for item in items:
            key = str(item.children[0])
            if key == "shadowless":
                options["shadowless"] = True
            else:
                options[key] = self.length_of(item.children[1], key, LIGHT_LIMITS[key])
        self.lights.append(Light(position=position, color=color, **options))

    def background_statement(self, node: Tree) -> None:
        self.background = self.color_of(node.children[0])
