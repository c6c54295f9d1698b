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
from ddrlang import expressions as ex
from ddrlang.errors import DdrTypeError, DdrValueError
from ddrlang.evaluate_expressions import first_token, number_text
from ddrlang.evaluate_textures import TextureEvaluator, is_reference
from ddrlang.limits import SMALLEST_SCALE, TRANSFORM_LIMIT
from ddrlang.scene import EPSILON, Object, ShapeSpec, Span, Texture


@dataclass(frozen=True)
class Primitive:
    """An object being built: shape in object space, transform, own texture (or None)."""

    shape: ShapeSpec
    transform: np.ndarray
    texture: Texture | None
    span: Span
    features: tuple = ()  # modifiers ddrc does not draw yet (ddrlang.scene.Feature)
    casts_shadow: bool = True
    type_name = "an object"


@dataclass(frozen=True)
class Group:
    """A ``union``: its children and its own texture (or None)."""

    children: tuple
    texture: Texture | None
    features: tuple = ()
    casts_shadow: bool = True
    type_name = "an object"


#: POV-Ray's object keywords that ddrc reads but does not draw yet: in a union they
#: are objects, not modifiers.
OBJECT_KINDS = frozenset("""
bicubic_patch blob cone cubic difference disc height_field intersection isosurface
julia_fractal lathe lemon merge ovus parametric poly polygon polynomial prism
quadric quartic sor sphere_sweep superellipsoid text torus light_group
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
            "mesh": self.mesh,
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
        if node.children[0].type == "SMOOTH_TRIANGLE":  # drawn as a mesh of one
            return self._mesh_of(node, node.children[7:], [node], single_precision=False)
        c = node.children[1:]
        a, b, d = (np.array(self.point_of(c[i], "the triangle's corner")) for i in range(3))
        if not np.any(np.cross(b - a, d - a)):
            raise self.error(DdrValueError, "the triangle is degenerate (its corners are on "
                             "one line)", node)
        return self.primitive(node, ShapeSpec("triangle", {"a": a, "b": b, "c": d}), 3)

    def mesh(self, node: Tree):
        """``mesh { triangle { } smooth_triangle { } ... modifiers }``, or a mesh2: one object."""
        if node.children[0].type == "MESH2":
            return self.mesh2(node)
        triangles = [c for c in node.children[1:] if c.data == "triangle"]
        return self._mesh_of(node, node.children[1 + len(triangles):], triangles)

    def _mesh_of(self, node: Tree, modifiers, triangles, single_precision: bool = True):
        """The mesh of ``triangles`` (triangle and smooth_triangle nodes); a lone
        smooth_triangle is its own ``node`` and keeps its modifiers."""
        corners, normals, features = [], [], []
        for child in triangles:
            smooth = child.children[0].type == "SMOOTH_TRIANGLE"
            args = child.children[1:7 if smooth else 4]
            points = [self.point_of(a, "the triangle's corner") for a in args[::2 if smooth else 1]]
            corners.append(points)
            normals.append([self.vector_of(a) for a in args[1::2]] if smooth else None)
            if child is not node:
                features.extend(self._mesh_triangle_features(child.children[len(args) + 1:]))
        return self._mesh_object(node, np.array(corners, dtype=np.float64), normals, features,
                                 modifiers, single_precision)

    def mesh2(self, node: Tree):
        """``mesh2 { vertex_vectors { } normal_vectors { } face_indices { }
        normal_indices { } ... modifiers }``: the triangles that its lists index."""
        lists, modifiers, features = {}, [], []
        for child in node.children[1:]:
            if child.data == "mesh2_list":
                keyword = str(child.children[0])
                if keyword in lists:
                    raise self.error(DdrValueError, f"a second '{keyword}' in the mesh2", child)
                lists[keyword] = child
            elif child.data == "other_modifier" and str(first_token(child)) == "texture_list":
                features.append(self.feature("a mesh2's texture_list", child))
            elif child.data == "other_modifier" and str(first_token(child)) in ("uv_vectors",
                                                                              "uv_indices"):
                continue  # uv coordinates place image maps, which ddrc does not draw
            else:
                modifiers.append(child)
        if "vertex_vectors" not in lists or "face_indices" not in lists:
            raise self.error(DdrValueError, "a mesh2 needs vertex_vectors and face_indices", node)
        vertices = np.array(self._mesh2_entries(lists["vertex_vectors"], "vertex"), np.float64)
        faces = self._mesh2_indices(lists["face_indices"], len(vertices), "vertex")
        normals = None
        if "normal_vectors" in lists:
            normal_table = np.array(self._mesh2_entries(lists["normal_vectors"], "normal"),
                                    np.float64)
            normal_faces = self._mesh2_indices(lists.get("normal_indices", lists["face_indices"]),
                                               len(normal_table), "normal")
            if len(normal_faces) != len(faces):
                raise self.error(DdrValueError, f"the mesh2 has {len(faces)} faces and "
                                 f"{len(normal_faces)} normal_indices", lists["normal_indices"])
            normals = list(normal_table[normal_faces])
        return self._mesh_object(node, vertices[faces], normals or [None] * len(faces),
                                 features, modifiers)

    def _mesh2_entries(self, node: Tree, what: str) -> list:
        """The vectors of a mesh2 list after its count, checked against the count."""
        count_node, *entries = node.children[1:]
        count = self.float_of(count_node)
        if count != int(count) or count < 0 or int(count) != len(entries):
            raise self.error(DdrValueError, f"'{node.children[0]}' says {number_text(count)} "
                             f"but lists {len(entries)}", count_node)
        return [self.point_of(entry, f"the mesh2's {what}") for entry in entries]

    def _mesh2_indices(self, node: Tree, size: int, what: str) -> np.ndarray:
        """(F,3) int indices of a face_indices or normal_indices list; a face's
        texture indices (the floats after its vector) are left to the texture_list."""
        count_node, *entries = node.children[1:]
        faces = []
        for entry in entries:
            value = self.expr(entry)
            if isinstance(value, float):
                continue
            if not isinstance(value, tuple):
                raise self.error(DdrTypeError, f"expected a vector, found "
                                 f"{ex.type_name(value)}", entry)
            if any(v != int(v) or not 0 <= v < size for v in value):
                raise self.error(DdrValueError, f"the {what} indices "
                                 f"<{', '.join(map(number_text, value))}> are not all whole "
                                 f"numbers from 0 to {size - 1}", entry)
            faces.append([int(v) for v in value])
        count = self.float_of(count_node)
        if count != len(faces):
            raise self.error(DdrValueError, f"'{node.children[0]}' says {number_text(count)} "
                             f"but lists {len(faces)}", count_node)
        return np.array(faces, dtype=np.int64).reshape(-1, 3)

    def _mesh_triangle_features(self, modifiers) -> list:
        """What a mesh's triangle carries that ddrc does not draw (its own texture)."""
        found = []
        for mod in modifiers:
            # a texture's keyword is not in its tree: the rule's name is
            word = str(first_token(mod)) if mod.data in ("other_modifier", "transform") else mod.data
            if mod.data == "other_modifier" and word == "uv_vectors":
                continue  # uv coordinates place image maps, which ddrc does not draw
            found.append(self.feature(f"'{word}' in a mesh's triangle", mod))
        return found

    def _mesh_object(self, node: Tree, corners: np.ndarray, normals: list, features: list,
                     modifiers: list, single_precision: bool = True):
        """The mesh as one object, POV-Ray's degenerate triangles dropped and its
        smooth triangles' normals made unit (a zero normal made <1,0,0>, as POV-Ray
        does); a triangle whose three normals agree is flat."""
        keep = np.any(np.cross(corners[:, 0] - corners[:, 1], corners[:, 2] - corners[:, 1]),
                      axis=1) if len(corners) else np.zeros(0, bool)
        vertex_normals = np.zeros_like(corners)
        smooth = np.zeros(len(corners), dtype=bool)
        for k, given in enumerate(normals):
            if given is None:
                continue
            unit = []
            for n in given:
                n = np.array(n, dtype=np.float64)
                if np.all(np.abs(n) < EPSILON):
                    self.warn("a mesh's normal vector cannot be zero: it is made <1,0,0> "
                              "(as POV-Ray does)", node)
                    n = np.array([1.0, 0.0, 0.0])
                unit.append(n / np.linalg.norm(n))
            vertex_normals[k] = unit
            smooth[k] = (np.sum((unit[0] - unit[1]) ** 2) > EPSILON
                         or np.sum((unit[0] - unit[2]) ** 2) > EPSILON)
        if not keep.any():
            raise self.error(DdrValueError, "the triangle is degenerate (its corners are on one "
                             "line)" if node.data == "triangle" else
                             "the mesh has no triangle that is not degenerate", node)
        shape = ShapeSpec("mesh", {"corners": corners[keep], "normals": vertex_normals[keep],
                                   "smooth": smooth[keep], "single": single_precision})
        prim = Primitive(shape, transforms.IDENTITY, None, self.span(node), tuple(features))
        return self.modify(prim, modifiers)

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
            elif kind == "open":
                if not (isinstance(obj, Primitive) and "open" in obj.shape.params):
                    raise self.error(DdrValueError, "'open' applies only to a cylinder", mod)
                params = {**obj.shape.params, "open": True}
                obj = replace(obj, shape=replace(obj.shape, params=params))
            elif kind == "other_modifier":
                word = str(first_token(mod))
                if word == "no_shadow":
                    obj = replace(obj, casts_shadow=False)
                # hollow changes only media and fog inside, inside_vector only what is
                # inside a mesh: neither is drawn
                elif word not in ("hollow", "inside_vector"):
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
                casts_shadow: bool = True):
        features = features + obj.features
        casts_shadow = casts_shadow and obj.casts_shadow
        if isinstance(obj, Primitive):
            texture = obj.texture or inherited or self.default_texture
            if not obj.features:  # a shape ddrc does not draw has no transform to check
                self.check_transform(obj)
            return [Object(obj.shape, obj.transform, texture, obj.span, features, casts_shadow)]
        texture = obj.texture or inherited
        flat = []
        for child in obj.children:
            flat.extend(self.flatten(child, texture, features, casts_shadow))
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
