"""Evaluating pigments, finishes and textures (POV-Ray's defaults in
:class:`~ddrlang.scene.Finish`): a finish block starts from a declared finish or
the object's current one and changes the items it names; a texture block
starts from the default texture."""
from __future__ import annotations

from dataclasses import replace

from lark import Token, Tree

from ddrlang import expressions as ex
from ddrlang.errors import DdrTypeError, DdrValueError
from ddrlang.evaluate_expressions import ExpressionEvaluator, first_token, number_text
from ddrlang.expressions import ColorValue, InteriorValue, OtherValue, PigmentValue
from ddrlang.limits import AMOUNT_LIMIT
from ddrlang.scene import Color, Feature, Finish, Interior, Texture

DEFAULT_TEXTURE = Texture()
#: The Feature a declared ``light_source`` is (ddrc reads light sources as statements only).
DECLARED_LIGHT = "a declared light_source"
_COLOR_FINISH_ITEMS = ("ambient", "reflection", "emission")
#: What may follow a pigment's colour in a pigment ddrc does not draw yet.
_PIGMENT_OTHER = frozenset({"OTHER_KEYWORD", "OTHER_BLOCK", "OBJECT", "TRANSLATE", "ROTATE", "SCALE"})
#: Finish items that are powers of a cosine: a negative one is unbounded at grazing light.
_EXPONENTS = ("brilliance", "phong_size", "roughness")


class TextureEvaluator(ExpressionEvaluator):
    def __init__(self, *args):
        super().__init__(*args)
        #: (the largest component, where) of every reflection given: a reflection
        #: above 1 compounds over the bounces (ddrlang.evaluate.Evaluator.scene).
        self.reflections: list[tuple[float, object]] = []
        #: what an object without a texture of its own gets (``#default``)
        self.default_texture = DEFAULT_TEXTURE

    def set_default(self, node: Tree) -> None:
        """``#default { pigment {...} finish {...} texture {...} }``: the texture of
        the objects read after it that have none of their own."""
        texture = self.default_texture
        for item in node.children:
            texture = self.texture(item) if item.data == "texture" else self.textured(texture, item)
        self.default_texture = texture

    def textured(self, texture: Texture, item: Tree) -> Texture:
        """``texture`` with a ``pigment``, ``finish`` or other item of it applied."""
        if item.data in ("pigment", "other_pigment"):
            pigment = self.pigment(item)
            return Texture(pigment.color, texture.finish, texture.features + pigment.features)
        if item.data == "finish":
            return replace(texture, finish=self.finish(item, texture.finish))
        return replace(texture, features=texture.features + (self.other_feature(item),))

    def size_of(self, value) -> float:
        """The largest component a finish amount (a float or a Color) may have."""
        if isinstance(value, Color):
            return sum(abs(coef) * self.magnitudes[sid] for coef, sid in value.terms)
        return abs(value)

    def pigment(self, node: Tree) -> PigmentValue:
        """A pigment block: its solid colour and what it has besides, not drawn yet."""
        children = node.children
        other = None
        if node.data == "other_pigment":
            other = next(c for c in children if isinstance(c, Token)
                         and c.type in _PIGMENT_OTHER)
            children = children[:children.index(other)]
        color, features = Color(), ()
        if children:
            value = self.expr(children[0])
            if isinstance(value, PigmentValue):
                color, features = value.color, value.features
            else:
                color = self.color_of(children[0])
        if other is not None:
            features = features + (self.feature(_pigment_feature(other), node),)
        return PigmentValue(color, features)

    def feature(self, name: str, node) -> Feature:
        """A part of the scene at ``node`` that ddrc does not draw yet."""
        return Feature(name, self.span(node) if isinstance(node, Tree) else
                       self.span(Tree("at", [node])))

    def other_feature(self, node) -> Feature:
        """The feature of an ``other_block``, ``other_word`` or ``other_item``."""
        first = first_token(node)
        return self.feature(f"'{first}'", node)

    def finish(self, node: Tree, base: Finish) -> Finish:
        children = node.children
        if children and is_reference(children[0]):
            base = self.declared(children[0], Finish, "a finish")
            children = children[1:]
        changes = {}
        features = base.features
        for item in children:
            if item.data == "other_item":
                features = features + (self.other_feature(item),)
                continue
            if item.data == "reflection_block":
                changes.update(self.reflection_block(item))
                low = changes["reflection_min"]
                self.reflections.append((max(self.size_of(changes["reflection"]),
                                             0.0 if low is None else self.size_of(low)), item))
                features = features + changes.pop("features", ())
                continue
            key = item.children[0].value
            if len(item.children) == 1:  # bare `metallic`
                changes[key] = 1.0
            elif key in _COLOR_FINISH_ITEMS:
                value = self.expr(item.children[1])
                if isinstance(value, tuple):  # POV-Ray reads a vector as a colour here
                    value = self.rgb_literal(value, item.children[1])
                if isinstance(value, ColorValue):
                    changes[key] = self.resolve(value, item.children[1])
                elif isinstance(value, float):
                    changes[key] = self.bounded(value, item.children[1], key, AMOUNT_LIMIT)
                else:
                    raise self.error(DdrTypeError, f"{key} needs a float or a colour, found "
                                     f"{ex.type_name(value)}", item.children[1])
                if key == "reflection":  # the old syntax: one reflection at every angle
                    self.reflections.append((self.size_of(changes[key]), item.children[1]))
                    changes.update(reflection_min=None, fresnel=False, reflection_falloff=1.0)
            else:
                value = self.length_of(item.children[1], key, AMOUNT_LIMIT)
                if key in _EXPONENTS and value < 0.0:
                    raise self.error(DdrValueError, f"{key} must not be negative, not "
                                     f"{number_text(value)}", item.children[1])
                if key == "roughness" and value == 0.0:
                    self.warn("roughness 0 makes the specular highlight cover the whole lit "
                              "side (POV-Ray warns 'Zero roughness used.')", item.children[1])
                changes[key] = value
        if features != base.features:
            changes["features"] = features
        return replace(base, **changes) if changes else base

    def interior(self, node: Tree) -> InteriorValue:
        """An ``interior`` block over the declared interior it names first: the
        interior and the items of it that ddrc does not draw yet (``fade_color``,
        ``caustics``, ``media`` ...).  ``ior 0`` is the atmosphere's 1, as POV-Ray's
        Post_Process makes it."""
        children = node.children[1:]
        interior, features = Interior(), ()
        if children and is_reference(children[0]):
            declared = self.declared(children[0], InteriorValue, "an interior")
            interior, features = declared.interior, declared.features
            children = children[1:]
        changes = {}
        for item in children:
            if item.data == "other_item":
                features = features + (self.other_feature(item),)
                continue
            key = str(item.children[0])
            value = self.length_of(item.children[1], key, AMOUNT_LIMIT)
            if key == "ior" and value < 0.0:
                raise self.error(DdrValueError, f"ior must not be negative, not "
                                 f"{number_text(value)}", item.children[1])
            changes[key] = 1.0 if key == "ior" and value == 0.0 else value
        return InteriorValue(replace(interior, **changes), features)

    def reflection_amount(self, node):
        """A reflection: a float or a colour (ddrlang.scene.FloatOrColor)."""
        value = self.expr(node)
        if isinstance(value, ColorValue):
            return self.resolve(value, node)
        if isinstance(value, float):
            return self.bounded(value, node, "reflection", AMOUNT_LIMIT)
        raise self.error(DdrTypeError, f"reflection needs a float or a colour, found "
                         f"{ex.type_name(value)}", node)

    def reflection_block(self, node: Tree) -> dict:
        """``reflection { [MIN,] MAX fresnel falloff F exponent E metallic M }`` as
        POV-Ray's Parse_Finish reads it: one amount is both; with ``fresnel`` and one
        amount, the amount at normal incidence is 0.  An exponent other than 1 is not
        drawn (it takes a power of the reflected colour)."""
        _, first, *rest = node.children
        options = [c for c in rest if getattr(c, "data", None) == "reflection_option"]
        amounts = [first] + [c for c in rest if c not in options]
        low = self.reflection_amount(amounts[0])
        high = self.reflection_amount(amounts[1]) if len(amounts) > 1 else low
        changes = {"reflection": high, "reflection_min": low, "fresnel": False,
                   "reflection_falloff": 1.0}
        features = ()
        for option in options:
            word = str(option.children[0])
            amount = (self.length_of(option.children[1], word, AMOUNT_LIMIT)
                      if len(option.children) > 1 else 1.0)
            if word == "fresnel":
                if amount not in (0.0, 1.0):
                    raise self.error(DdrValueError, "fresnel must be true or false", option)
                changes["fresnel"] = amount == 1.0
            elif word == "falloff":
                changes["reflection_falloff"] = amount
            elif word == "metallic":
                changes["reflection_metallic"] = amount
            elif word == "exponent" and amount == 1.0:
                continue
            else:
                features = features + (self.other_feature(option),)
        if changes["fresnel"] and len(amounts) == 1:
            changes["reflection_min"] = 0.0
        if changes["reflection_min"] is changes["reflection"] and not changes["fresnel"]:
            changes["reflection_min"] = None  # one amount at every angle
        if features:
            changes["features"] = features
        return changes

    def texture(self, node: Tree) -> Texture:
        children = node.children
        texture = self.default_texture
        if children and is_reference(children[0]):
            texture = self.declared(children[0], Texture, "a texture")
            children = children[1:]
        items = iter(children)
        for item in items:
            if isinstance(item, Tree) and item.data in ("texture", "object_pattern"):
                what = ("a texture pattern (a texture made of textures)" if item.data == "texture"
                        else "the texture pattern 'object'")
                texture = replace(texture, features=texture.features + (self.feature(what, item),))
            elif isinstance(item, Token):  # a transform: the next child is its vector
                next(items)
                texture = replace(texture, features=texture.features
                                  + (self.feature("a transformed texture", item),))
            else:
                texture = self.textured(texture, item)
        return texture

    def is_declared_light(self, reference) -> bool:
        """Whether a declared name or element holds a ``light_source``."""
        value = self.expr(reference)
        return isinstance(value, OtherValue) and value.feature.name == DECLARED_LIGHT

    def declared(self, reference, cls, what: str):
        """The value of a declared name or an array's element (``is_reference``)."""
        value = self.expr(reference)
        if not isinstance(value, cls):
            written = reference if isinstance(reference, Token) else first_token(reference)
            whose = "" if isinstance(reference, Token) else "an element of "
            raise self.error(DdrTypeError, f"{whose}'{written}' is {ex.type_name(value)}, "
                             f"not {what}", reference)
        return value


def is_reference(node) -> bool:
    """Whether ``node`` is a declared name or an array's element (``A[i]``)."""
    return (node.type == "NAME" if isinstance(node, Token)
            else node.data == "element")


def _pigment_feature(token: Token) -> str:
    if token.type in ("TRANSLATE", "ROTATE", "SCALE"):
        return "a transformed pigment"
    return f"the pigment pattern '{token}'"
