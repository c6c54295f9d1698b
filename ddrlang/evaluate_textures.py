"""Evaluating pigments, finishes and textures (POV-Ray's defaults in
:class:`~ddrlang.scene.Finish`): a finish block starts from a declared finish or
the object's current one and changes the items it names; a texture block
starts from the default texture."""
from __future__ import annotations

from dataclasses import replace

from lark import Token, Tree

from ddrlang import expressions as ex
from ddrlang.errors import DdrTypeError
from ddrlang.evaluate_expressions import ExpressionEvaluator
from ddrlang.expressions import ColorValue
from ddrlang.scene import Color, Finish, Texture

DEFAULT_TEXTURE = Texture()
_COLOR_FINISH_ITEMS = ("ambient", "reflection", "emission")


class TextureEvaluator(ExpressionEvaluator):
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
