"""Evaluating pigments, finishes and textures (POV-Ray's defaults in
:class:`~ddrlang.scene.Finish`): a finish block starts from a declared finish or
the object's current one and changes the items it names; a texture block
starts from the default texture."""
from __future__ import annotations

from dataclasses import replace

from lark import Token, Tree

from ddrlang import expressions as ex
from ddrlang.errors import DdrTypeError, DdrValueError
from ddrlang.evaluate_expressions import ExpressionEvaluator, number_text
from ddrlang.expressions import ColorValue
from ddrlang.limits import AMOUNT_LIMIT
from ddrlang.scene import Color, Finish, Texture

DEFAULT_TEXTURE = Texture()
_COLOR_FINISH_ITEMS = ("ambient", "reflection", "emission")
#: Finish items that are powers of a cosine: a negative one is unbounded at grazing light.
_EXPONENTS = ("brilliance", "phong_size", "roughness")


class TextureEvaluator(ExpressionEvaluator):
    def __init__(self, *args):
        super().__init__(*args)
        #: (the largest component, where) of every reflection given: a reflection
        #: above 1 compounds over the bounces (ddrlang.evaluate.Evaluator.scene).
        self.reflections: list[tuple[float, object]] = []

    def size_of(self, value) -> float:
        """The largest component a finish amount (a float or a Color) may have."""
        if isinstance(value, Color):
            return sum(abs(coef) * self.magnitudes[sid] for coef, sid in value.terms)
        return abs(value)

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
                    changes[key] = self.bounded(value, item.children[1], key, AMOUNT_LIMIT)
                else:
                    raise self.error(DdrTypeError, f"{key} needs a float or a colour, found "
                                     f"{ex.type_name(value)}", item.children[1])
                if key == "reflection":
                    self.reflections.append((self.size_of(changes[key]), item.children[1]))
            else:
                value = self.length_of(item.children[1], key, AMOUNT_LIMIT)
                if key in _EXPONENTS and value < 0.0:
                    raise self.error(DdrValueError, f"{key} must not be negative, not "
                                     f"{number_text(value)}", item.children[1])
                if key == "roughness" and value == 0.0:
                    self.warn("roughness 0 makes the specular highlight cover the whole lit "
                              "side (POV-Ray warns 'Zero roughness used.')", item.children[1])
                changes[key] = value
        return replace(base, **changes) if changes else base

    def texture(self, node: Tree) -> Texture:
        children = node.children
        texture = DEFAULT_TEXTURE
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
