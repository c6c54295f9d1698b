"""Evaluating objects: shapes, unions, ``object { Name }`` copies and modifiers.

Objects are immutable while they are built (a declared object can be copied
freely): a :class:`Primitive` carries its composed transform and its own
texture, a :class:`Group` (a union) its children and its own texture.
Modifiers apply in order; a transform of a union applies to every child after
its own.  :meth:`ObjectEvaluator.flatten` places an object in the scene: a
child without a texture takes the nearest enclosing union's (POV-Ray's
Post_Process: a texture is pigment *and* finish together).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from lark import Token, Tree

from ddrlang import transforms
from ddrlang.errors import DdrValueError
from ddrlang.evaluate_expressions import first_token, number_text
from ddrlang.evaluate_textures import TextureEvaluator, is_reference
from ddrlang.limits import SMALLEST_SCALE, TRANSFORM_LIMIT
from ddrlang.scene import EPSILON, Interior, Object, ShapeSpec, Span, Texture


@dataclass(frozen=True)
class Primitive:
    """An object being built: shape in object space, transform, own texture (or None)."""

    shape: ShapeSpec
    transform: np.ndarray
    texture: Texture | None
    span: Span
    features: tuple = ()  # modifiers ddrc does not draw yet (ddrlang.scene.Feature)
    casts_shadow: bool = True
    interior: Interior | None = None  # its own (None: POV-Ray's default, its own too)
    hollow: bool | None = None  # None: as its union (POV-Ray's default: not hollow)
    type_name = "an object"


@dataclass(frozen=True)
class Group:
    """A ``union``: its children and its own texture (or None)."""

    children: tuple
    texture: Texture | None
    features: tuple = ()
    casts_shadow: bool = True
    interior: Interior | None = None  # its own (None: POV-Ray's default, its own too)
    hollow: bool | None = None  # None: as its union (POV-Ray's default: not hollow)
    type_name = "an object"


#: POV-Ray's object keywords that ddrc reads but does not draw yet: in a union they
#: are objects, not modifiers.
OBJECT_KINDS = frozenset("""
bicubic_patch blob cone cubic difference disc height_field intersection isosurface
julia_fractal lathe lemon merge mesh mesh2 ovus parametric poly polygon polynomial prism
quadric quartic smooth_triangle sor sphere_sweep superellipsoid text torus light_group
""".split())


_IDENTITY3 = np.eye(3)


class ObjectEvaluator(TextureEvaluator):
    def __init__(self, *args):
        super().__init__(*args)
        self._object = {
            "sphere": self.sphere,
            "plane": self.plane,
            "box": self.box,
            "cylinder": self.cylinder,
            "triangle": self.triangle,
            "union": self.union,
            "object_ref": self.object_ref,
            "other_block": self.other_object,
        }

    def object(self, node: Tree):
        return self._object[node.data](node)

    def primitive(self, node: Tree, shape, n_args: int):
        prim = Primitive(shape, transforms.IDENTITY, None, self.span(node))
        return self.modify(prim, node.children[1 + n_args:])

    def sphere(self, node: Tree):
        c = node.children[1:]
        center = self.point_of(c[0], "the sphere's centre")
        radius = self.length_of(c[1], "the sphere's radius")
        if radius <= 0.0:
            raise self.error(DdrValueError, f"the sphere's radius must be positive, not "
                             f"{number_text(radius)}", c[1])
        return self.primitive(node, ShapeSpec("sphere", {"center": np.array(center),
                                                         "radius": radius}), 2)

    def plane(self, node: Tree):
        c = node.children[1:]
        normal = np.array(self.point_of(c[0], "the plane's normal"))
        length = float(np.linalg.norm(normal))
        if length == 0.0:
            raise self.error(DdrValueError, "the plane's normal is the zero vector", c[0])
        return self.primitive(node, ShapeSpec("plane", {"normal": normal / length,
                                                        "distance": self.length_of(
                                                            c[1], "the plane's distance")}), 2)

    def box(self, node: Tree):
        c = node.children[1:]
        a, b = (np.array(self.point_of(c[i], "the box's corner")) for i in range(2))
        return self.primitive(node, ShapeSpec("box", {"corner1": np.minimum(a, b),
                                                      "corner2": np.maximum(a, b)}), 2)

    def cylinder(self, node: Tree):
        c = node.children[1:]
        base = np.array(self.point_of(c[0], "the cylinder's base"))
        cap = np.array(self.point_of(c[1], "the cylinder's cap"))
        radius = self.length_of(c[2], "the cylinder's radius")
        if np.linalg.norm(cap - base) < EPSILON:  # POV-Ray's test: a degenerate cylinder
            raise self.error(DdrValueError, "the cylinder's base and cap are the same point",
                             c[1])
        if radius <= 0.0:
            raise self.error(DdrValueError, f"the cylinder's radius must be positive, not "
                             f"{number_text(radius)}", c[2])
        # ``open`` is a parameter from the start: the ``open`` modifier accepts
        # the shapes that have one
        shape = ShapeSpec("cylinder", {"base": base, "cap": cap, "radius": radius, "open": False})
        return self.primitive(node, shape, 3)

    def triangle(self, node: Tree):
        c = node.children[1:]
        a, b, d = (np.array(self.point_of(c[i], "the triangle's corner")) for i in range(3))
        if not np.any(np.cross(b - a, d - a)):
            raise self.error(DdrValueError, "the triangle is degenerate (its corners are on "
                             "one line)", node)
        return self.primitive(node, ShapeSpec("triangle", {"a": a, "b": b, "c": d}), 3)

    def other_object(self, node: Tree):
        """An object of a kind ddrc reads but does not draw yet (``quadric { ... }``)."""
        kind = str(node.children[0])
        return Primitive(ShapeSpec(kind, {}), transforms.IDENTITY, None, self.span(node),
                         (self.feature(f"the object '{kind}'", node),))

    def is_object(self, node) -> bool:
        """Whether ``node`` (an object or a modifier) is an object."""
        if node.data == "other_modifier":
            block = node.children[0]
            return block.data == "other_block" and str(block.children[0]) in OBJECT_KINDS
        return node.data in self._object

    def union(self, node: Tree):
        children = []
        modifiers = []
        for child in node.children[1:]:
            if child.data == "light_source":
                self.features.append(self.feature("a light_source inside an object", child))
                continue
            if self.is_object(child):
                child = child.children[0] if child.data == "other_modifier" else child
                children.append(self.object(child))
            else:
                modifiers.append(child)
        if not children:
            raise self.error(DdrValueError, "an empty union", node)
        return self.modify(Group(tuple(children), None), modifiers)

    def object_ref(self, node: Tree):
        _, first, *modifiers = node.children
        if is_reference(first):
            base = self.declared(first, (Primitive, Group), "an object")
        else:
            base = self.object(first)
        return self.modify(base, modifiers)

    def modify(self, obj, modifiers):
        textures = 0
        for mod in modifiers:
            kind = mod.data
            if kind == "texture":
                textures += 1
                if textures == 2:  # texture after texture: POV-Ray's layered texture
                    obj = replace(obj, features=obj.features
                                  + (self.feature("a layered texture", mod),))
            if kind == "transform":
                obj = _transformed(obj, self.transform(mod))
            elif kind == "interior":
                value = self.interior(mod)
                obj = replace(obj, interior=value.interior,
                              features=obj.features + value.features)
            elif kind == "open":
                if not (isinstance(obj, Primitive) and "open" in obj.shape.params):
                    raise self.error(DdrValueError, "'open' applies only to a cylinder", mod)
                params = {**obj.shape.params, "open": True}
                obj = replace(obj, shape=replace(obj.shape, params=params))
            elif kind == "other_modifier":
                word = str(first_token(mod))
                if word == "no_shadow":
                    obj = replace(obj, casts_shadow=False)
                elif word == "hollow":  # fog reaches inside (media: not drawn)
                    words = mod.children[0]
                    obj = replace(obj, hollow=len(words.children) < 2
                                  or self.float_of(words.children[1]) != 0.0)
                else:
                    obj = replace(obj, features=obj.features + (self.other_feature(mod),))
            else:
                texture = obj.texture or self.default_texture
                texture = self.texture(mod) if kind == "texture" else self.textured(texture, mod)
                obj = _retextured(obj, texture)
        return obj

    def transform(self, node: Tree) -> np.ndarray:
        key, value_node = node.children
        if key.type == "ROTATE":
            return transforms.rotation(self.vector_of(value_node))
        v = self.point_of(value_node, f"'{key}'")
        if key.type == "TRANSLATE":
            return transforms.translation(v)
        if 0.0 in v:
            self.warn("a scale component of 0 is replaced by 1 (as POV-Ray does)", node)
            v = tuple(1.0 if c == 0.0 else c for c in v)
        if min(abs(c) for c in v) < SMALLEST_SCALE:
            raise self.error(DdrValueError, f"'scale <{', '.join(map(number_text, v))}>' is too "
                             f"small: a factor other than 0 is at least "
                             f"{number_text(SMALLEST_SCALE)} in magnitude", value_node)
        return transforms.scaling(v)

    def flatten(self, obj, inherited: Texture | None, features: tuple = (),
                casts_shadow: bool = True, interior: Interior | None = None,
                hollow: bool = False):
        """The scene's primitives of ``obj``: a child without a texture or an interior
        of its own takes its union's (the same interior, as POV-Ray shares it)."""
        features = features + obj.features
        casts_shadow = casts_shadow and obj.casts_shadow
        interior = obj.interior or interior
        hollow = hollow if obj.hollow is None else obj.hollow
        if isinstance(obj, Primitive):
            texture = obj.texture or inherited or self.default_texture
            if not obj.features:  # a shape ddrc does not draw has no transform to check
                self.check_transform(obj)
            return [Object(obj.shape, obj.transform, texture, obj.span, features, casts_shadow,
                           interior, hollow)]
        texture = obj.texture or inherited
        flat = []
        for child in obj.children:
            flat.extend(self.flatten(child, texture, features, casts_shadow, interior, hollow))
        return flat


    def check_transform(self, obj: Primitive) -> None:
        """A DdrValueError at the object when its transforms compose to a map that
        stretches or shrinks beyond ddrlang.limits.TRANSFORM_LIMIT."""
        linear = obj.transform[:3, :3]
        largest = float(np.max(np.abs(obj.transform)))
        # a translation or a rotation has an inverse of the same size: no inverse to take
        if np.abs(linear @ linear.T - _IDENTITY3).max() > 1e-12:
            largest = max(largest, float(np.max(np.abs(np.linalg.inv(obj.transform)))))
        if not largest <= TRANSFORM_LIMIT:
            raise self.error_at_span(DdrValueError, f"the object's transforms compose to a "
                                     f"factor of {number_text(largest)}, which is too large: at "
                                     f"most {number_text(TRANSFORM_LIMIT)}", obj.span)


def _transformed(obj, matrix: np.ndarray):
    if isinstance(obj, Primitive):
        return replace(obj, transform=matrix @ obj.transform)
    return replace(obj, children=tuple(_transformed(c, matrix) for c in obj.children))


def _retextured(obj, texture: Texture):
    return replace(obj, texture=texture)
