"""Evaluating objects: shapes, CSG, ``object { Name }`` copies and modifiers.

Objects are immutable while they are built (a declared object can be copied
freely): a :class:`Primitive` carries its composed transform and its own
texture, a :class:`Group` (a union, merge or intersection) its children and
its own texture.  Modifiers apply in order; a transform of a group applies to
every child (and clipping object) after its own.  A ``difference`` is an
intersection whose children after the first are inverted, and ``inverse`` of
a group inverts its children and turns a union or merge into an intersection
and an intersection into a merge, as POV-Ray's parser does (``Parse_CSG``,
``CSGIntersection::Invert``).  :meth:`ObjectEvaluator.flatten` places an
object in the scene: a child without a texture takes the nearest enclosing
group's (POV-Ray's Post_Process: a texture is pigment *and* finish together),
and each primitive gets the region where its surface is kept: inside the
other children of an intersection, outside those of a merge, inside every
``clipped_by`` object on its way (``source/core/shape/csg.cpp``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from lark import Token, Tree

from ddrlang import expressions as ex
from ddrlang import extents, fonts, prisms, transforms
from ddrlang.errors import DdrSyntaxError, DdrTypeError, DdrUnsupportedError, DdrValueError
from ddrlang.evaluate_expressions import first_token, number_text
from ddrlang.evaluate_textures import TextureEvaluator, blend_entry, is_reference
from ddrlang.expressions import MaterialValue
from ddrlang.limits import AMOUNT_LIMIT, COORDINATE_LIMIT, TRANSFORM_LIMIT

#: POV-Ray's MAX_ORDER: the highest order of a poly.
POLY_MAX_ORDER = 35
from ddrlang.scene import (EPSILON, RAY_FLAGS, AllOf, AnyOf, AreaLight, Feature, Interior, Light,
                           FunctionTransform, NoneOf, NotIntersected, Object, Pattern,
                           PatternPigment, RayBound, Region, ShapeSpec, Solid, Span, Texture)

#: The most points a side of a height_field function's grid (a 4096 x 4096 image).
MAX_HF_FUNCTION_SIZE = 4096
#: A mesh2's blocks besides its lists of numbers (held whole by the token stream).
_MESH2_BLOCKS = frozenset({"uv_vectors", "uv_indices", "texture_list"})
#: The rules of an object's modifiers (``?modifier`` in grammar/ddr.lark): where a
#: prism's points end.
MODIFIER_RULES = frozenset("""pigment finish texture transform open interior inverse sturm
clipped_by bounded_by other_modifier material interior_texture""".split())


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
    interior_texture: Texture | None = None  # its own ``interior_texture``, if any
    inverted: bool = False  # ``inverse``: its inside and outside swapped
    clip: tuple = ()  # the objects of its ``clipped_by``
    bounds: tuple = ()  # the objects of its ``bounded_by``
    flags: frozenset = frozenset()  # its RAY_FLAGS and ``double_illuminate``
    #: a mesh's own textures, in its object space (:func:`mesh_texture`)
    textures: tuple = ()
    uv_mapped: bool = False  # ``uv_mapping``: its textures given later are uv_mapped
    type_name = "an object"


@dataclass(frozen=True)
class Group:
    """A union, merge or intersection (``kind``): its children and its own
    texture (or None)."""

    children: tuple
    texture: Texture | None
    features: tuple = ()
    casts_shadow: bool = True
    interior: Interior | None = None  # its own (None: POV-Ray's default, its own too)
    hollow: bool | None = None  # None: as its union (POV-Ray's default: not hollow)
    interior_texture: Texture | None = None  # its own ``interior_texture``, if any
    kind: str = "union"
    clip: tuple = ()
    bounds: tuple = ()
    lights: tuple = ()  # its light sources (ddrlang.scene.Light), moved with it
    flags: frozenset = frozenset()  # its RAY_FLAGS and ``double_illuminate``
    type_name = "an object"


#: The most a light's float item may be in magnitude.
LIGHT_LIMITS = {"fade_distance": COORDINATE_LIMIT, "fade_power": AMOUNT_LIMIT,
                "radius": COORDINATE_LIMIT, "falloff": COORDINATE_LIMIT,
                "tightness": AMOUNT_LIMIT}
#: The Feature of a light item other than a transform on a declared ``light_source``.
DECLARED_LIGHT = "a declared light_source changed by light items"
#: The most halvings of a bicubic_patch, u_steps + v_steps: up to 2^16 flat pieces.
BICUBIC_STEPS_LIMIT = 16

#: The most points along an axis of an area light ddrc samples (each is a shadow ray).
AREA_LIGHT_SIZE_LIMIT = 64

@dataclass(frozen=True)
class LightObject(Group):
    """A light source as an object (POV-Ray's LightSource is one): its light in
    ``lights``, its ``looks_like`` object, if any, its child."""

    type_name = "a light_source"

#: The image types a height_field names (Parse_Image), and those OpenImageIO does
#: not read (POV-Ray's fractal ``pot`` files, Amiga ``iff``, ``sys``: the system's own).
IMAGE_TYPES = frozenset("gif tga iff ppm pgm png jpeg tiff sys exr hdr pot".split())
UNREAD_IMAGE_TYPES = frozenset("pot iff sys".split())

#: What ``inverse`` makes of a group (csg.cpp: the children are inverted too).
_INVERTED_KIND = {"union": "intersection", "merge": "intersection", "intersection": "merge"}

#: POV-Ray's object keywords that ddrc reads but does not draw yet: in a union they
#: are objects, not modifiers.
OBJECT_KINDS = frozenset("""
lemon ovus
polynomial sphere_sweep
light_group
""".split())


#: An isosurface's words of its own that read as modifiers, and what each takes.
_ISO_WORDS = {"accuracy": "one value", "max_gradient": "one value", "max_trace": "one value",
              "all_intersections": "no value", "evaluate": "three values"}
#: POV-Ray's ISO_MAXTRACE: the most intersections an isosurface keeps along a ray
#: (``all_intersections``).
ISOSURFACE_MAX_TRACE = 10

#: A julia_fractal's words of its own that read as modifiers, and how many values each takes.
_JULIA_WORDS = {"quaternion": 0, "hypercomplex": 0, "max_iteration": 1, "precision": 1,
                "pwr": 2} | dict.fromkeys(
    "sqr cube reciprocal exp ln sin asin cos acos tan atan sinh asinh cosh acosh tanh "
    "atanh".split(), 0)
#: The functions of a julia_fractal (Parse_Julia_Fractal's subtypes) that ddrc draws.
JULIA_FUNCTIONS = frozenset({"sqr", "cube", "reciprocal"})
#: The functions quaternions iterate (SetUp_Fractal: "quaternion only supports sqr and cube").
QUATERNION_FUNCTIONS = frozenset({"sqr", "cube"})

#: A parametric's words that read as modifiers.
_PARAMETRIC_WORDS = frozenset({"accuracy", "max_gradient", "precompute"})
#: The deepest precomputation of a parametric's bounds (Precompute_Parametric_Values).
PRECOMPUTE_DEPTH_LIMIT = 20

_IDENTITY3 = np.eye(3)
#: The objects whose placing :meth:`ObjectEvaluator.placed` keeps at once.
PLACED_KEPT = 64
#: The shapes POV-Ray gives no inside (PATCH_OBJECT), which ``inside`` refuses.
PATCH_KINDS = frozenset({"triangle", "bicubic_patch", "parametric"})


class ObjectEvaluator(TextureEvaluator):
    def __init__(self, *args):
        super().__init__(*args)
        self._object = {
            "sphere": self.sphere,
            "plane": self.plane,
            "box": self.box,
            "cylinder": self.cylinder,
            "triangle": self.triangle,
            "cone": self.cone,
            "disc": self.disc,
            "torus": self.torus,
            "quadric": self.quadric,
            "poly": self.poly,
            "csg": self.csg,
            "mesh": self.mesh,
            "polygon": self.polygon,
            "superellipsoid": self.superellipsoid,
            "lathe": self.lathe,
            "sor": self.sor,
            "blob": self.blob,
            "height_field": self.height_field,
            "prism": self.prism,
            "text": self.text,
            "isosurface": self.isosurface,
            "julia_fractal": self.julia_fractal,
            "parametric": self.parametric,
            "bicubic_patch": self.bicubic_patch,
            "object_ref": self.object_ref,
            "other_block": self.other_object,
        }
        #: every distinct texture given to a scene object, as itself (shared_texture)
        self._shared_textures: dict[Texture, Texture] = {}
        #: what trace and inside last made of an object (:meth:`placed`)
        self._placed: dict[tuple[str, int], tuple] = {}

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
        node = _parsed(node)
        if node.children[0].type == "SMOOTH_TRIANGLE":  # drawn as a mesh of one
            return self._mesh_of(node, node.children[7:], [node], single_precision=False)
        c = node.children[1:]
        a, b, d = (np.array(self.point_of(c[i], "the triangle's corner")) for i in range(3))
        if not np.any(np.cross(b - a, d - a)):
            raise self.error(DdrValueError, "the triangle is degenerate (its corners are on "
                             "one line)", node)
        return self.primitive(node, ShapeSpec("triangle", {"a": a, "b": b, "c": d}), 3)

    def cone(self, node: Tree):
        c = node.children[1:]
        base = np.array(self.point_of(c[0], "the cone's base"))
        base_radius = self.length_of(c[1], "the cone's base radius")
        cap = np.array(self.point_of(c[2], "the cone's cap"))
        cap_radius = self.length_of(c[3], "the cone's cap radius")
        if np.linalg.norm(cap - base) < EPSILON:  # cones.cpp: a degenerate cone
            raise self.error(DdrValueError, "the cone's base and cap are the same point", c[2])
        for radius, where in ((base_radius, c[1]), (cap_radius, c[3])):
            if radius < 0.0:
                raise self.error(DdrValueError, f"the cone's radii must not be negative, not "
                                 f"{number_text(radius)}", where)
        if base_radius == cap_radius == 0.0:
            raise self.error(DdrValueError, "the cone's radii are both 0", c[3])
        shape = ShapeSpec("cone", {"base": base, "base_radius": base_radius, "cap": cap,
                                   "cap_radius": cap_radius, "open": False})
        return self.primitive(node, shape, 4)

    def disc(self, node: Tree):
        c = node.children[1:]
        center = np.array(self.point_of(c[0], "the disc's centre"))
        normal = np.array(self.point_of(c[1], "the disc's normal"))
        length = float(np.linalg.norm(normal))
        if length == 0.0:
            raise self.error(DdrValueError, "the disc's normal is the zero vector", c[1])
        radius = self.length_of(c[2], "the disc's radius")
        if radius <= 0.0:
            raise self.error(DdrValueError, f"the disc's radius must be positive, not "
                             f"{number_text(radius)}", c[2])
        arguments = 3
        hole = 0.0
        if len(c) > 3 and isinstance(c[3], Tree) and c[3].data == "disc_hole":
            arguments = 4
            (value,) = c[3].children
            hole = self.length_of(value, "the disc's hole radius")
            if hole < 0.0:
                raise self.error(DdrValueError, f"the disc's hole radius must not be negative, "
                                 f"not {number_text(hole)}", value)
        shape = ShapeSpec("disc", {"center": center, "normal": normal / length,
                                   "radius": radius, "hole": hole})
        return self.primitive(node, shape, arguments)

    def torus(self, node: Tree):
        c = node.children[1:]
        major = self.length_of(c[0], "the torus's major radius")
        minor = self.length_of(c[1], "the torus's minor radius")
        for radius, where in ((major, c[0]), (minor, c[1])):
            if radius <= 0.0:
                raise self.error(DdrValueError, f"the torus's radii must be positive, not "
                                 f"{number_text(radius)}", where)
        prim = self.primitive(node, ShapeSpec("torus", {"major": major, "minor": minor}), 2)
        if major < minor:  # POV-Ray's spindle torus: its inner part and its inside differ
            prim = replace(prim, features=prim.features
                           + (self.feature("a torus whose minor radius exceeds its major", node),))
        return prim

    def quadric(self, node: Tree):
        c = node.children[1:]
        squares, mixed, linear = (np.array(self.vector_of(c[i])) for i in range(3))
        constant = self.float_of(c[3])
        if not (squares.any() or mixed.any() or linear.any()):
            raise self.error(DdrValueError, "the quadric has no term in x, y or z", node)
        shape = ShapeSpec("quadric", {"squares": squares, "mixed": mixed, "linear": linear,
                                      "constant": constant})
        return self.primitive(node, shape, 4)

    def poly(self, node: Tree):
        """``poly { N, <...> }``, ``cubic { <...> }`` (N = 3), ``quartic { <...> }`` (4)."""
        keyword, *c = node.children
        if keyword.type == "POLY":
            order = self.float_of(c[0])
            if not (order == int(order) and 2 <= order <= POLY_MAX_ORDER):
                raise self.error(DdrValueError, f"the poly's order must be a whole number from 2 "
                                 f"to {POLY_MAX_ORDER}, not {number_text(order)}", c[0])
            c = c[1:]
        else:
            order = 3.0 if keyword.type == "CUBIC" else 4.0
        listed = c[0]
        if len(listed.children) == 1:  # a VECTOR_LITERAL
            values = list(self.vector_of(listed.children[0]))
        else:
            values = [self.float_of(value.children[0]) for value in listed.children[1:-1]]
        terms = (int(order) + 1) * (int(order) + 2) * (int(order) + 3) // 6
        if len(values) != terms:
            raise self.error(DdrValueError, f"a {keyword} of order {int(order)} has {terms} "
                             f"coefficients, not {len(values)}", listed)
        if not any(values[:-1]):
            raise self.error(DdrValueError, f"the {keyword} has no term in x, y or z", listed)
        shape = ShapeSpec("poly", {"order": order, "coefficients": np.array(values)})
        return self.primitive(node, shape, 2 if keyword.type == "POLY" else 1)

    def point_list(self, count_node, listed: Tree, what: str, least: int) -> list:
        """The points of a polygon, lathe or sor after their count, checked against it."""
        count = self.float_of(count_node)
        if count != int(count) or count < least:
            raise self.error(DdrValueError, f"the {what} needs a whole number of at least "
                             f"{least} points, not {number_text(count)}", count_node)
        points = [self.point_of(entry, f"the {what}'s point") for entry in listed.children]
        if len(points) != int(count):
            raise self.error(DdrValueError, f"the {what} says {int(count)} points but lists "
                             f"{len(points)}", listed)
        return points

    def polygon(self, node: Tree):
        """``polygon { N, <p1>, ... }``: each sub-polygon closed where a point repeats its
        first one (to within EPSILON), the last closed if it is not, as Parse_Polygon."""
        count_node, listed = node.children[1:3]
        points = np.array(self.point_list(count_node, listed, "polygon", 3))
        closed, start = False, points[0]
        i = 1
        while i < len(points):
            closed = False
            if np.all(np.abs(start - points[i]) < EPSILON):
                points[i] = start
                i += 1
                if i < len(points):
                    start = points[i]
                closed = True
            i += 1
        if not closed:
            self.warn("the polygon is not closed: it is closed (as POV-Ray does)", listed)
            points = np.vstack([points, start])
        return self.primitive(node, ShapeSpec("polygon", {"points": points}), 2)

    def superellipsoid(self, node: Tree):
        """``superellipsoid { <e, n> }``: the powers Parse_Superellipsoid derives."""
        value = node.children[1]
        e, n = self.vector_of(value)[:2]
        for exponent in (e, n):
            if exponent <= 0.0:
                raise self.error(DdrValueError, f"the superellipsoid's exponents must be "
                                 f"positive, not {number_text(exponent)}", value)
        power = np.array([2.0 / e, e / n, 2.0 / n])
        return self.primitive(node, ShapeSpec("superellipsoid", {"power": power}), 1)

    def lathe(self, node: Tree):
        """``lathe { [spline] N, <r, h>, ... }``, with Parse_Lathe's checks of the points."""
        spline, arguments = "linear", 2
        if isinstance(node.children[1], Tree) and node.children[1].data == "lathe_spline":
            spline, arguments = str(node.children[1].children[0]).removesuffix("_spline"), 3
        count_node, listed = node.children[arguments - 1:arguments + 1]
        least = {"linear": 2, "quadratic": 3, "cubic": 4, "bezier": 4}[spline]
        points = np.array(self.point_list(count_node, listed, "lathe", least))[:, :2]
        if spline == "bezier" and len(points) % 4:
            raise self.error(DdrValueError, "a lathe with a bezier_spline has four points per "
                             f"segment, not {len(points)} in all", count_node)
        last = len(points) - 1
        radius_kept = {"linear": lambda i: True, "quadratic": lambda i: i > 0,
                       "cubic": lambda i: 0 < i < last,
                       "bezier": lambda i: i % 4 in (0, 3)}[spline]
        for i, (radius, _) in enumerate(points):
            if radius < 0.0 and radius_kept(i):
                raise self.error(DdrValueError, f"the lathe's point {i + 1} has a negative "
                                 f"radius ({number_text(radius)})", listed.children[i])
        shape = ShapeSpec("lathe", {"spline": spline, "points": points})
        return self.primitive(node, shape, arguments)

    def sor(self, node: Tree):
        """``sor { N, <r, h>, ... [open] }``, with Parse_Sor's checks of the points."""
        count_node, listed = node.children[1:3]
        points = np.array(self.point_list(count_node, listed, "sor", 4))[:, :2]
        for i, (radius, height) in enumerate(points):
            if radius < 0.0 or (1 < i < len(points) - 1 and height <= points[i - 1, 1]):
                raise self.error(DdrValueError, f"the sor's point {i + 1} has a negative radius "
                                 "or is not above the one before it", listed.children[i])
        for i in range(len(points) - 3):
            if (abs(points[i + 2, 1] - points[i, 1]) < EPSILON
                    or abs(points[i + 3, 1] - points[i + 1, 1]) < EPSILON):
                raise self.error(DdrValueError, f"the sor's points {i + 1} to {i + 4} do not "
                                 "rise: they make no segment", listed.children[i])
        shape = ShapeSpec("sor", {"points": points, "open": False})
        return self.primitive(node, shape, 2)

    def blob(self, node: Tree):
        """``blob { threshold T component S, R, C  sphere { C, R, S }  cylinder { B, A, R, S }
        ... }``: each component as Parse_Blob and Parse_Blob_Element_Mods leave it (a
        sphere moved, turned or scaled evenly stays a sphere; otherwise a component
        keeps its own transform into the blob's space)."""
        items = [c for c in node.children[1:] if c.data.startswith("blob_")]
        threshold, components, features = 1.0, [], []
        for item in items:
            if item.data == "blob_threshold":
                threshold = self.float_of(item.children[1])
                continue
            found, component = self._blob_component(item)
            components.append(component)
            features.extend(found)
        if not components:
            raise self.error(DdrValueError, "a blob needs at least one component", node)
        params = {"threshold": threshold}
        for name in components[0]:
            params[name] = np.array([component[name] for component in components])
        prim = self.primitive(node, ShapeSpec("blob", params), len(items))
        return replace(prim, features=tuple(features) + prim.features)

    def isosurface(self, node: Tree):
        """``isosurface { function { ... } contained_by { box | sphere } threshold T
        accuracy A max_gradient G max_trace N | all_intersections open ... }`` with
        Parse_Isosurface's defaults (the box from -1 to 1, accuracy 0.001, max_gradient
        1.1, one intersection); ``evaluate`` (which changes max_gradient as it renders)
        is a feature."""
        block = node.children[1]
        if getattr(block, "bound", None) is None:
            raise self.error(DdrSyntaxError, "an isosurface starts with its function "
                             "{ ... }", block)
        function = self.function_of(block)
        params = {"function": function, "container": "box",
                  "corner1": np.full(3, -1.0), "corner2": np.full(3, 1.0),
                  "center": np.zeros(3), "radius": 1.0,
                  "threshold": 0.0, "accuracy": 0.001, "max_gradient": 1.1, "max_trace": 1,
                  "open": False}
        features, modifiers = list(function.features()), []
        for item in node.children[2:]:
            if item.data == "contained_by":
                params.update(self._container(item.children[1]))
            elif item.data == "iso_threshold":
                params["threshold"] = self.float_of(item.children[1])
            elif item.data == "other_modifier" and str(first_token(item)) in _ISO_WORDS:
                word, *values = item.children[0].children
                word = str(word)
                if len(values) != (0 if word == "all_intersections" else
                                   3 if word == "evaluate" else 1):
                    raise self.error(DdrValueError, f"'{word}' takes "
                                     f"{_ISO_WORDS[word]}", item)
                if word == "evaluate":
                    features.append(self.feature("the isosurface's 'evaluate'", item))
                elif word == "all_intersections":
                    params["max_trace"] = ISOSURFACE_MAX_TRACE
                elif word == "max_trace":
                    count = self.float_of(values[0])
                    if not 1 <= math.trunc(count) <= ISOSURFACE_MAX_TRACE:
                        raise self.error(DdrValueError, "the isosurface's max_trace is 1 to "
                                         f"{ISOSURFACE_MAX_TRACE}, not {number_text(count)}",
                                         values[0])
                    params["max_trace"] = math.trunc(count)
                else:
                    params[word] = self.float_of(values[0])
            else:
                modifiers.append(item)
        for word, default in (("accuracy", 0.001), ("max_gradient", 1.1)):
            if not params[word] > 0.0:  # Parse_Isosurface: a warning, and the default
                self.warn(f"the isosurface's {word} is not positive: "
                          f"{number_text(default)} (the default) is used", node)
                params[word] = default
        params.update(self.pattern_settings_now())
        prim = Primitive(ShapeSpec("isosurface", params), transforms.IDENTITY, None,
                         self.span(node), features=tuple(features))
        return self.modify(prim, modifiers)

    def julia_fractal(self, node: Tree):
        """``julia_fractal { <4D> quaternion | hypercomplex sqr | cube | ... max_iteration N
        precision P slice <4D>, D }`` with Parse_Julia_Fractal's defaults (quaternion sqr,
        20 iterations, precision 20, the slice <0, 0, 0, 1>, 0); ``precision`` is kept as
        its step, ``1 / max(P, 1)``, the slice normalised.  The hypercomplex functions of
        complex analysis (``exp``, ``sin``, ``pwr`` ...) are a feature."""
        params = {"julia": self._vector4(node.children[1], "the julia_fractal's parameter"),
                  "algebra": "quaternion", "function": "sqr", "max_iteration": 20,
                  "precision": 1.0 / 20.0, "slice": np.array([0.0, 0.0, 0.0, 1.0]),
                  "slice_distance": 0.0}
        modifiers, function_node = [], None
        for item in node.children[2:]:
            if item.data == "julia_slice":
                params.update(self._slice(item.children[1], item.children[-1]))
                continue
            if item.data != "other_modifier" or str(first_token(item)) not in _JULIA_WORDS:
                modifiers.append(item)
                continue
            word, *values = item.children[0].children
            word = str(word)
            if len(values) != _JULIA_WORDS[word]:
                count = _JULIA_WORDS[word]
                raise self.error(DdrValueError, f"'{word}' takes "
                                 f"{['no value', 'one value', 'two values'][count]}", item)
            if word in ("quaternion", "hypercomplex"):
                params["algebra"] = word
            elif word == "max_iteration":  # floor, and at least 1
                params["max_iteration"] = max(1, math.floor(
                    self.length_of(values[0], "the julia_fractal's max_iteration")))
            elif word == "precision":
                params["precision"] = 1.0 / max(1.0, self.length_of(
                    values[0], "the julia_fractal's precision"))
            else:
                params["function"], function_node = word, item
        function = params["function"]
        if params["algebra"] == "quaternion" and function not in QUATERNION_FUNCTIONS:
            raise self.error(DdrValueError, f"a quaternion julia_fractal iterates sqr or "
                             f"cube, not {function} (POV-Ray: 'Illegal function: quaternion "
                             "only supports sqr and cube')", function_node)
        features = () if function in JULIA_FUNCTIONS else (
            self.feature(f"the julia_fractal's function '{function}'", function_node),)
        prim = Primitive(ShapeSpec("julia_fractal", params), transforms.IDENTITY, None,
                         self.span(node), features=features)
        return self.modify(prim, modifiers)

    def parametric(self, node: Tree):
        """``parametric { function { X(u, v) } function { Y } function { Z } <u1, v1>,
        <u2, v2> contained_by { box | sphere } accuracy A max_gradient G precompute N, x,
        y, z }`` with Parse_Parametric's defaults (the box from -1 to 1, accuracy 0.001,
        max_gradient 1, nothing precomputed); the corners sorted per parameter."""
        blocks = node.children[1:4]
        for block in blocks:
            if getattr(block, "bound", None) is None or str(block) != "function":
                raise self.error(DdrSyntaxError, "a parametric starts with its three "
                                 "functions { ... }", block)
        functions = tuple(self.function_of(block) for block in blocks)
        low, high = (self.point_of(c, "the parametric's corner") for c in node.children[4:6])
        params = {"functions": functions,
                  "u_range": (min(low[0], high[0]), max(low[0], high[0])),
                  "v_range": (min(low[1], high[1]), max(low[1], high[1])),
                  "container": "box", "corner1": np.full(3, -1.0), "corner2": np.full(3, 1.0),
                  "center": np.zeros(3), "radius": 1.0, "accuracy": 0.001, "max_gradient": 1.0,
                  "precompute_depth": 0, "precompute": (False, False, False)}
        features = [feature for function in functions for feature in function.features()]
        modifiers = []
        for item in node.children[6:]:
            if item.data == "contained_by":
                params.update(self._container(item.children[1]))
            elif item.data == "iso_threshold":
                raise self.error(DdrSyntaxError, "a parametric has no threshold", item)
            elif item.data == "other_modifier" and str(first_token(item)) in _PARAMETRIC_WORDS:
                word, *values = item.children[0].children
                word = str(word)
                if word == "precompute":
                    params.update(self._precompute(values, item))
                elif len(values) != 1:
                    raise self.error(DdrValueError, f"'{word}' takes one value", item)
                else:
                    params[word] = self.float_of(values[0])
                    if not params[word] > 0.0:  # POV-Ray's search would never end
                        raise self.error(DdrValueError, f"the parametric's {word} must be "
                                         f"positive, not {number_text(params[word])}",
                                         values[0])
            else:
                modifiers.append(item)
        params.update(self.pattern_settings_now())
        prim = Primitive(ShapeSpec("parametric", params), transforms.IDENTITY, None,
                         self.span(node), features=tuple(features))
        return self.modify(prim, modifiers)

    def _precompute(self, values: list, item: Tree) -> dict:
        """A parametric's ``precompute N, x, y, z`` (any of the axes): the depth, from
        1 to 20 (POV-Ray: 'Precompute: invalid depth'), and which functions."""
        if not values:
            raise self.error(DdrValueError, "'precompute' takes its depth and axes", item)
        depth = math.trunc(self.float_of(values[0]))
        if not 1 <= depth <= PRECOMPUTE_DEPTH_LIMIT:
            raise self.error(DdrValueError, f"the precompute depth is 1 to "
                             f"{PRECOMPUTE_DEPTH_LIMIT}, not {depth}", values[0])
        axes = [False, False, False]
        for value in values[1:]:
            token = value if isinstance(value, Token) else None
            if token is None or token.type not in ("X", "Y", "Z"):
                raise self.error(DdrSyntaxError, "precompute names its axes: x, y, z", value)
            axes["XYZ".index(token.type)] = True
        return {"precompute_depth": depth, "precompute": tuple(axes)}

    def _vector4(self, node: Tree, what: str) -> np.ndarray:
        """A ``vector4``: ``<x, y, z, t>`` or a float promoted to all four components,
        as Parse_Vector4D reads it."""
        node = node.children[0]
        value = (tuple(self.float_of(c) for c in node.children[1:-1])
                 if isinstance(node, Tree) and node.data == "ft_vector" else self.expr(node))
        if isinstance(value, float):
            value = (value,) * 4
        if not isinstance(value, tuple) or len(value) != 4:
            raise self.error(DdrTypeError, f"{what} is a 4-D vector, not "
                             f"{ex.type_name(value)}", node)
        return np.array(self.bounded(value, node, what))

    def _slice(self, vector: Tree, distance) -> dict:
        """A julia_fractal's ``slice <4D>, D``: the normalised slice and its distance."""
        normal = self._vector4(vector, "the julia_fractal's slice")
        length2 = float(normal @ normal)
        if abs(length2) < EPSILON:
            raise self.error(DdrValueError, "the slice vector is zero (POV-Ray: 'Slice "
                             "vector is zero.')", vector)
        if abs(normal[3]) < EPSILON:
            raise self.error(DdrValueError, "the slice's t component is zero (POV-Ray: "
                             "'Slice t component is zero.')", vector)
        return {"slice": normal / math.sqrt(length2),
                "slice_distance": self.length_of(distance, "the julia_fractal's slice "
                                                 "distance")}

    def _container(self, shape: Tree) -> dict:
        """The parameters of an isosurface's ``contained_by { box { A, B } }`` or
        ``{ sphere { C, R } }`` (their own modifiers are not read, as POV-Ray's)."""
        c = shape.children[1:]
        if shape.data == "box":
            a, b = (np.array(self.point_of(c[i], "the container's corner")) for i in range(2))
            return {"container": "box", "corner1": np.minimum(a, b),
                    "corner2": np.maximum(a, b)}
        radius = self.length_of(c[1], "the container's radius")
        if radius <= 0.0:
            raise self.error(DdrValueError, "the container's radius must be positive, not "
                             f"{number_text(radius)}", c[1])
        return {"container": "sphere", "center": np.array(self.point_of(c[0], "the "
                                                                        "container's centre")),
                "radius": radius}

    def _blob_component(self, item: Tree) -> tuple[list, dict]:
        """A blob component's features and its parameters: ``cylinder`` (bool), ``centre``
        (a sphere's centre, a cylinder's base), ``axis`` and ``length`` (a cylinder's),
        ``radius2``, ``strength`` and ``transform`` (the component's own transforms, after
        a cylinder's frame)."""
        arguments = [c for c in item.children[1:]
                     if not (isinstance(c, Token) and c.type == "STRENGTH")]
        count = {"blob_component": 3, "blob_sphere": 3, "blob_cylinder": 4}[item.data]
        arguments, modifiers = arguments[:count], arguments[count:]
        # read in the text's order: a rand() in one argument advances the stream for the next
        if item.data == "blob_component":
            strength, radius, centre = self.float_of(arguments[0]), arguments[1], arguments[2]
            size = self._blob_radius(radius)
            points = [np.array(self.point_of(centre, "the blob sphere's centre"))]
        else:
            names = (("the blob sphere's centre",) if item.data == "blob_sphere"
                     else ("the blob cylinder's base", "the blob cylinder's apex"))
            points = [np.array(self.point_of(argument, name))
                      for argument, name in zip(arguments, names)]
            size = self._blob_radius(arguments[count - 2])
            strength = self.float_of(arguments[-1])
        component = {"cylinder": item.data == "blob_cylinder", "centre": points[0],
                     "axis": np.zeros(3), "radius2": size * size, "strength": strength,
                     "length": 0.0, "transform": np.eye(4)}
        moved = False  # POV-Ray: a sphere with a transform of its own (an ellipsoid)
        if component["cylinder"]:
            base, apex = points
            length = float(np.linalg.norm(apex - base))
            if length < EPSILON:
                raise self.error(DdrValueError, "the blob cylinder's base and apex are the "
                                 "same point", arguments[1])
            component.update(axis=(apex - base) / length, length=length)
            moved = True
        features = []
        for mod in modifiers:
            if mod.data in ("pigment", "finish", "texture") or (
                    mod.data == "other_modifier" and str(first_token(mod)) == "normal"):
                features.append(self.feature("a blob component's own texture", mod))
                continue
            if mod.data != "transform":
                raise self.error(DdrValueError, "a blob component takes only transforms and "
                                 "a texture", mod)
            matrix = self.transform(mod)
            key = str(mod.children[0])
            linear = matrix[:3, :3]
            even = key == "scale" and np.all(np.diag(linear) == linear[0, 0])
            if not moved and (key in ("translate", "rotate") or even):
                component["centre"] = linear @ component["centre"] + matrix[:3, 3]
                if even:
                    component["radius2"] *= linear[0, 0] ** 2
                continue
            moved = True
            component["transform"] = matrix @ component["transform"]
        return features, component

    def _blob_radius(self, radius: Tree) -> float:
        size = self.length_of(radius, "the blob component's radius")
        if size <= 0.0:
            raise self.error(DdrValueError, f"the blob component's radius must be positive, "
                             f"not {number_text(size)}", radius)
        return size

    def height_field(self, node: Tree):
        """``height_field { [TYPE] "file" [water_level W] [smooth] }``: the image found as an
        include file is (the scene's folder, then the library path); a height field of
        a function is read and not drawn yet."""
        source = node.children[1]
        options = [c for c in node.children[2:] if isinstance(c, Tree) and c.data == "hf_option"]
        modifiers = node.children[2 + len(options):]
        water_level, smooth = 0.0, False
        for option in options:
            if option.children[0].type == "SMOOTH":
                smooth = True
            else:
                water_level = self.float_of(option.children[1])
        if source.data == "hf_function":
            params = self.hf_function(source)
            features = params.pop("features")
            # a function ddrc cannot evaluate leaves the shape without parameters
            shape = ShapeSpec("height_field", {} if features else {
                **params, "smooth": smooth, "water_level": water_level,
                **self.pattern_settings_now()})
            return self.modify(Primitive(shape, transforms.IDENTITY, None, self.span(node),
                                         features), modifiers)
        *kind, name_node = source.children
        if kind and str(kind[0]) not in IMAGE_TYPES:
            raise self.error(DdrValueError, f"'{kind[0]}' is not an image type of POV-Ray's "
                             f"({', '.join(sorted(IMAGE_TYPES))})", kind[0])
        if kind and str(kind[0]) in UNREAD_IMAGE_TYPES:
            prim = Primitive(ShapeSpec("height_field", {}), transforms.IDENTITY, None,
                             self.span(node), (self.feature(f"a height_field of a "
                                                            f"'{kind[0]}' image", source),))
            return self.modify(prim, modifiers)
        name = self.string_value(name_node)
        path = self.stream.find_include(name, self.stream.files[0])
        if path is None:
            raise self.error(DdrValueError, f"the height_field's image '{name}' is in neither "
                             "the scene's folder nor the library path", name_node)
        shape = ShapeSpec("height_field", {"image": str(path), "smooth": smooth,
                                           "water_level": water_level})
        prim = Primitive(shape, transforms.IDENTITY, None, self.span(node))
        return self.modify(prim, modifiers)

    def hf_function(self, source: Tree) -> dict:
        """``function W, H { BODY }`` of a height field (Parse_Image): its function of
        x, y, z, its grid's size (each rounded, at least 2: POV-Ray divides by one less)
        and what in the function ddrc does not draw (``features``)."""
        keyword, width_node, height_node, body = source.children
        if str(keyword) != "function":
            raise self.error(DdrValueError, f"a height_field of '{keyword}': expected an "
                             "image file or 'function'", source)
        size = []
        for where in (width_node, height_node):
            value = int(self.float_of(where) + 0.5)
            if not 2 <= value <= MAX_HF_FUNCTION_SIZE:
                raise self.error(DdrValueError, "a height_field function's grid is 2 to "
                                 f"{MAX_HF_FUNCTION_SIZE} points a side, not {value}", where)
            size.append(value)
        function = self.function_of_body(body.children[0], ("x", "y", "z"), self.span(body))
        if isinstance(function.body, FunctionTransform):
            raise self.error(DdrValueError, "a height_field's function gives a number or a "
                             "pigment's colour, not a transform", body)
        return {"function": function, "size": tuple(size), "features": function.features()}

    def prism(self, node: Tree):
        """``prism { [sweep] [spline] height1, height2, n, <p1>, ..., <pn> [open] ... }``:
        its spline segments as ``Parse_Prism`` and ``Compute_Prism`` make them."""
        kinds = [c for c in node.children[1:] if isinstance(c, Tree) and c.data == "prism_kind"]
        spline, sweep = "linear_spline", "linear_sweep"
        for kind in kinds:
            word = str(kind.children[0])
            if word.endswith("_sweep"):
                sweep = word
            else:
                spline = word
        rest = node.children[1 + len(kinds):]
        arguments = [c for c in rest if not (isinstance(c, Tree) and c.data in MODIFIER_RULES)]
        heights = sorted(self.length_of(c, "the prism's height") for c in arguments[:2])
        count_node = arguments[2]
        count = self.float_of(count_node)
        number = int(count)
        listed = arguments[3:]
        if number != len(listed):
            raise self.error(DdrValueError, f"the prism says {number_text(count)} points but "
                             f"lists {len(listed)}", count_node)
        fewest = prisms.FEWEST_POINTS.get(spline)
        if fewest is not None and number < fewest:
            raise self.error(DdrValueError, f"a prism with a {spline} needs at least {fewest} "
                             f"points, not {number}", count_node)
        if spline == "bezier_spline" and (number == 0 or number % 4):
            raise self.error(DdrValueError, "a prism with a bezier_spline has four points per "
                             f"segment: {number} is not a multiple of 4", count_node)
        points = np.array([self._uv_point(c) for c in listed], dtype=np.float64)
        closed, first = prisms.closure(points, spline)
        degenerate = False
        if not closed:
            if spline == "linear_spline":
                self.warn("the linear prism is not closed: POV-Ray closes it", node)
                points = np.vstack([points, first])
            else:
                self.warn("the prism is not closed: POV-Ray draws nothing of it", node)
                degenerate = True
        try:
            params = prisms.shape_params(points, spline, sweep, *heights, degenerate)
        except ValueError as err:
            raise self.error(DdrValueError, str(err), node) from None
        shape = ShapeSpec("prism", params)
        return self.primitive(node, shape, len(kinds) + 3 + number)

    def _uv_point(self, node) -> tuple[float, float]:
        """A prism's point: a 2-D vector (a float promoted, as Parse_UV_Vect does)."""
        value = self.expr(node)
        if isinstance(value, float):
            value = (value, value)
        if not isinstance(value, tuple):
            raise self.error(DdrTypeError, f"expected a 2-D vector, found "
                             f"{ex.type_name(value)}", node)
        return self.bounded(value[:2], node, "the prism's point")

    def bicubic_patch(self, node: Tree):
        """``bicubic_patch { type T flatness F u_steps U v_steps V, 16 points }`` as
        Parse_Bicubic_Patch reads it: the options in any order (``uv_vectors`` last), or
        before 3.0 the numbers ``T, [F,] U, V`` ahead of the points (F only for the
        types 2 and 3, which are type 1 now, with a warning); without them flatness 0.1.
        The points are row by row, ``P[i][j]`` with ``i`` along u."""
        options = {"type": None, "flatness": 0.0, "u_steps": 0.0, "v_steps": 0.0}
        children = node.children[1:]
        listed = next(child for child in children if child.data == "point_list")
        entries = list(listed.children)
        for option in children[:children.index(listed)]:
            word = str(option.children[0])
            if option.data == "bicubic_option":
                options[word] = self.length_of(option.children[1], f"'{word}'", AMOUNT_LIMIT)
            elif word == "accuracy":  # the step of the surface POV-Ray does not solve
                self.length_of(option.children[1], "'accuracy'", AMOUNT_LIMIT)
            elif word == "uv_vectors":  # its first vector here, the three others listed
                if option is not children[children.index(listed) - 1]:
                    raise self.error(DdrValueError, "uv_vectors ends a bicubic_patch's "
                                     "options (as in POV-Ray)", option)
                corners, entries = [option.children[1], *entries[:3]], entries[3:]
                for corner in corners:  # uv mapping places image maps: not drawn
                    self.vector_of(corner)
            else:
                raise self.error(DdrValueError, f"'{word}' is not an option of a "
                                 "bicubic_patch", option)
        modifiers = children[children.index(listed) + 1:]
        values = [self.expr(entry) for entry in entries]
        if values and isinstance(values[0], float):  # the numbers of the first syntax
            kind = values[0]
            names = ("type", "flatness", "u_steps", "v_steps") if int(kind) in (2, 3) else (
                "type", "u_steps", "v_steps")
            options["flatness"] = 0.1
            for name, value, entry in zip(names, values, entries):
                if not isinstance(value, float):
                    raise self.error(DdrTypeError, f"expected the bicubic_patch's {name}, "
                                     f"found {ex.type_name(value)}", entry)
                options[name] = value
            entries = entries[len(names):]
        if options["type"] is None or int(options["type"]) < 0:
            raise self.error(DdrValueError, "the bicubic_patch needs its type (0 or 1)", node)
        if int(options["type"]) > 1:
            self.warn("bicubic_patch type 2 and 3 are no longer supported: it is type 1 "
                      "(as POV-Ray does)", node)
        steps = [max(int(options[name]), 0) for name in ("u_steps", "v_steps")]
        if sum(steps) > BICUBIC_STEPS_LIMIT:
            raise self.error(DdrValueError, f"ddrc halves a bicubic_patch at most "
                             f"{BICUBIC_STEPS_LIMIT} times: u_steps + v_steps is {sum(steps)}",
                             node)
        if len(entries) != 16:
            raise self.error(DdrValueError, f"a bicubic_patch has 16 control points, not "
                             f"{len(entries)}", listed)
        points = np.array([self.point_of(entry, "a bicubic_patch's control point")
                           for entry in entries]).reshape(4, 4, 3)
        shape = ShapeSpec("bicubic_patch", {"points": points, "flatness": options["flatness"],
                                            "u_steps": steps[0], "v_steps": steps[1]})
        prim = Primitive(shape, transforms.IDENTITY, None, self.span(node))
        return self.modify(prim, modifiers)

    def text(self, node: Tree):
        """``text { ttf "font.ttf" "string" thickness, offset }``: the glyphs laid out as
        POV-Ray's ProcessNewTTF does (ddrlang.fonts), tilted by fonts.TEXT_TILT."""
        font_node, string_node, thickness_node, offset_node = node.children[2:6]
        name = self.string_value(font_node)
        string = self.string_value(string_node)
        thickness = self.length_of(thickness_node, "the text's thickness")
        offset = self.vector_of(offset_node)
        path = self.find_font(name, first_token(font_node))
        try:
            font = fonts.load(path)
        except fonts.FontError as err:
            raise self.error(DdrValueError, f"cannot read the font '{name}': {err}",
                             font_node) from None
        params = fonts.layout(font, string, thickness, np.array(offset[:3], dtype=np.float64))
        prim = Primitive(ShapeSpec("text", params), fonts.tilt_transform(), None,
                         self.span(node))
        return self.modify(prim, node.children[6:])

    def mesh(self, node: Tree):
        """``mesh { triangle { } smooth_triangle { } ... modifiers }``, or a mesh2: one object."""
        if node.children[0].type == "MESH2":
            return self.mesh2(node)
        if is_reference(node.children[1]):  # mesh { Name modifiers }: a copy of a mesh
            base = self.declared(node.children[1], (Primitive,), "a mesh")
            if base.shape.kind != "mesh":
                raise self.error(DdrTypeError, "'mesh { NAME }' needs a declared mesh, not "
                                 f"a {base.shape.kind}", node.children[1])
            return self.modify(base, node.children[2:])
        triangles = [_parsed(c) for c in node.children[1:] if c.data == "triangle"]
        return self._mesh_of(node, node.children[1 + len(triangles):], triangles)

    def _mesh_of(self, node: Tree, modifiers, triangles, single_precision: bool = True):
        """The mesh of ``triangles`` (triangle and smooth_triangle nodes); a lone
        smooth_triangle is its own ``node`` and keeps its modifiers."""
        corners, normals, features, uv, textures = [], [], [], [], []
        for child in triangles:
            smooth = child.children[0].type == "SMOOTH_TRIANGLE"
            args = child.children[1:7 if smooth else 4]
            points = [self.point_of(a, "the triangle's corner") for a in args[::2 if smooth else 1]]
            corners.append(points)
            normals.append([self.vector_of(a) for a in args[1::2]] if smooth else None)
            if child is not node:  # a lone smooth_triangle's are the object's
                corner_uv, own, found = self._mesh_triangle_items(child.children[len(args) + 1:])
                features.extend(found)
                uv.append(corner_uv)
                textures.append(own)
        corners = np.array(corners, dtype=np.float64)
        if not any(uv) and not any(textures):  # most meshes: nothing per triangle
            return self._mesh_object(node, corners, normals, features, modifiers,
                                     single_precision)
        # Mesh_Hash_Texture: each distinct texture once, by identity
        listed = list({id(t): t for own in textures for t in own}.values())
        index = {id(t): k for k, t in enumerate(listed)}
        face_textures = np.array([[index[id(t)] for t in own] + [-1] * (3 - len(own))
                                  for own in textures], dtype=np.int64).reshape(-1, 3)
        uv = np.array([((0.0, 0.0),) * 3 if given is None else given for given in uv],
                      dtype=np.float64) if any(uv) else None
        return self._mesh_object(node, corners, normals, features, modifiers, single_precision,
                                 uv, tuple(listed), face_textures)

    def mesh2(self, node: Tree):
        """``mesh2 { vertex_vectors { } normal_vectors { } uv_vectors { } texture_list { }
        face_indices { } normal_indices { } uv_indices { } ... modifiers }``: the
        triangles that its lists index (Parse_Mesh2), with their uv coordinates and
        their textures."""
        lists, modifiers = {}, []
        for child in node.children[1:]:
            word = (str(child.children[0]) if child.data == "mesh2_list" else
                    str(first_token(child)) if child.data == "other_modifier" else None)
            if child.data == "mesh2_list" or word in _MESH2_BLOCKS:
                if word in lists:
                    raise self.error(DdrValueError, f"a second '{word}' in the mesh2", child)
                lists[word] = child
            else:
                modifiers.append(child)
        if "vertex_vectors" not in lists or "face_indices" not in lists:
            raise self.error(DdrValueError, "a mesh2 needs vertex_vectors and face_indices", node)
        vertices = np.array(self._mesh2_entries(lists["vertex_vectors"], "vertex"), np.float64)
        textures = self._texture_list(lists["texture_list"]) if "texture_list" in lists else ()
        faces, face_textures = self._mesh2_indices(lists["face_indices"], len(vertices),
                                                   "vertex", len(textures))
        uv = self._mesh2_uv(lists, faces, len(vertices))
        normals = None
        if "normal_vectors" in lists:
            normal_table = np.array(self._mesh2_entries(lists["normal_vectors"], "normal"),
                                    np.float64)
            normal_faces, _ = self._mesh2_indices(lists.get("normal_indices",
                                                            lists["face_indices"]),
                                                  len(normal_table), "normal")
            if len(normal_faces) != len(faces):
                raise self.error(DdrValueError, f"the mesh2 has {len(faces)} faces and "
                                 f"{len(normal_faces)} normal_indices", lists["normal_indices"])
            normals = list(normal_table[normal_faces])
        return self._mesh_object(node, vertices[faces], normals or [None] * len(faces), [],
                                 modifiers, uv=uv, textures=textures,
                                 face_textures=face_textures)

    def _texture_list(self, node: Tree) -> tuple[Texture, ...]:
        """A mesh2's ``texture_list { N, texture { }... }``: its N textures."""
        tree = self._held_tree(first_token(node), "texture_list")
        count_node, *textures = tree.children[1:]
        count = self.float_of(count_node)
        if count != len(textures):
            raise self.error(DdrValueError, f"'texture_list' says {number_text(count)} but "
                             f"lists {len(textures)}", count_node)
        return tuple(self.texture(t) for t in textures)

    def _mesh2_uv(self, lists: dict, faces: np.ndarray, n_vertices: int) -> np.ndarray | None:
        """(F,3,2) uv coordinates of the faces' corners, or None where the mesh2 has no
        uv_vectors (Parse_Mesh2: without uv_indices, the face indices index the uv
        vectors when there are as many as vertices, and one uv vector serves all)."""
        if "uv_vectors" not in lists:
            if "uv_indices" in lists:
                raise self.error(DdrValueError, "uv_indices without uv_vectors", lists["uv_indices"])
            return None
        table = np.array([self._uv_vector(value, where) for value, where in
                          self._mesh2_counted(lists["uv_vectors"], "uv vector")], np.float64)
        if "uv_indices" in lists:
            indices, _ = self._mesh2_indices(lists["uv_indices"], len(table), "uv")
            if len(indices) != len(faces):
                raise self.error(DdrValueError, f"the mesh2 has {len(faces)} faces and "
                                 f"{len(indices)} uv_indices", lists["uv_indices"])
        elif len(table) == n_vertices:
            indices = faces
        elif len(table) == 1:
            indices = np.zeros_like(faces)
        else:
            raise self.error(DdrValueError, "the mesh2 needs uv_indices: its uv_vectors are "
                             f"neither one nor one per vertex ({n_vertices})", lists["uv_vectors"])
        return table[indices]

    def _uv_vector(self, value, where) -> tuple[float, float]:
        """A uv vector: two numbers (a float stands for both, as in POV-Ray)."""
        if isinstance(value, float):
            return (value, value)
        if not isinstance(value, tuple) or len(value) < 2:
            raise self.error(DdrTypeError, f"expected a uv vector, found {ex.type_name(value)}",
                             where)
        return self.bounded(value[:2], where, "the mesh2's uv vector")

    def _mesh2_values(self, node: Tree) -> tuple[float, object, list]:
        """A mesh2 list's count, where it is written, and ``(value, where)`` of each entry."""
        if node.data == "other_modifier":  # uv_vectors, uv_indices: held by the stream
            tree = self._held_tree(first_token(node), "mesh2_held_list")
            count_node, *entries = tree.children[1:]
            return self.float_of(count_node), count_node, [(self.expr(e), e) for e in entries]
        listed = node.children[0]
        if listed.type == "NUMBER_LIST":  # read whole by the token stream: numbers only
            (count, count_token), *entries = listed.bound
            return count, count_token, entries
        count_node, *entries = node.children[1:]
        return self.float_of(count_node), count_node, [(self.expr(e), e) for e in entries]

    def _mesh2_counted(self, node: Tree, what: str) -> list:
        """``(value, where)`` of a mesh2 list's entries, checked against its count."""
        count, count_where, entries = self._mesh2_values(node)
        if count != int(count) or count < 0 or int(count) != len(entries):
            raise self.error(DdrValueError, f"'{first_token(node)}' says {number_text(count)} "
                             f"but lists {len(entries)}", count_where)
        return entries

    def _mesh2_entries(self, node: Tree, what: str) -> list:
        """The vectors of a mesh2 list after its count, checked against the count."""
        return [self.bounded(self.vector_value(value, where), where, f"the mesh2's {what}")
                for value, where in self._mesh2_counted(node, what)]

    def _mesh2_indices(self, node: Tree, size: int, what: str, n_textures: int = 0
                       ) -> tuple[np.ndarray, np.ndarray]:
        """(F,3) int indices of a face_indices, normal_indices or uv_indices list, and
        (F,3) each face's texture indices (the one or three numbers after its vector
        in face_indices, indices of the texture_list's ``n_textures``; -1 for none)."""
        count, count_where, entries = self._mesh2_values(node)
        faces, textures = [], []
        for value, entry in entries:
            if isinstance(value, float):
                if not faces or len(textures[-1]) == 3:
                    raise self.error(DdrValueError, "a face has at most three texture "
                                     "indices" if faces else "a face's indices come first",
                                     entry)
                if what != "vertex" or value != int(value) or not 0 <= value < n_textures:
                    raise self.error(DdrValueError, "texture index out of range in mesh2 "
                                     f"(its texture_list has {n_textures})"
                                     if what == "vertex" else
                                     f"the {what} indices take no texture index", entry)
                textures[-1].append(int(value))
                continue
            if not isinstance(value, tuple):
                raise self.error(DdrTypeError, f"expected a vector, found "
                                 f"{ex.type_name(value)}", entry)
            if any(v != int(v) or not 0 <= v < size for v in value):
                raise self.error(DdrValueError, f"the {what} indices "
                                 f"<{', '.join(map(number_text, value))}> are not all whole "
                                 f"numbers from 0 to {size - 1}", entry)
            if textures and len(textures[-1]) == 2:
                raise self.error(DdrValueError, "the face before this one has two texture "
                                 "indices: a face has one texture index or three", entry)
            faces.append([int(v) for v in value])
            textures.append([])
        if count != len(faces):
            raise self.error(DdrValueError, f"'{first_token(node)}' says {number_text(count)} "
                             f"but lists {len(faces)}", count_where)
        if textures and len(textures[-1]) == 2:
            raise self.error(DdrValueError, "a face has one texture index or three",
                             entries[-1][1])
        face_textures = np.full((len(faces), 3), -1, dtype=np.int64)
        for row, indices in enumerate(textures):
            face_textures[row, :len(indices)] = indices
        return np.array(faces, dtype=np.int64).reshape(-1, 3), face_textures

    def _mesh_triangle_items(self, modifiers) -> tuple[tuple, tuple, list]:
        """A mesh triangle's items after its corners (Parse_Three_UVCoords,
        Parse_Mesh_Texture): its corners' uv coordinates (``uv_vectors UV1, UV2,
        UV3``; None without: 0), its textures (``texture { NAME }``, or ``texture_list {
        A, B, C }`` for its corners; none without) and what else it has, which ddrc
        does not draw."""
        uv, textures, found = None, (), []
        for mod in modifiers:
            # a texture's keyword is not in its tree: the rule's name is
            word = str(first_token(mod)) if mod.data in ("other_modifier", "transform") else mod.data
            if word == "uv_vectors" and mod.data == "other_modifier":
                values = mod.children[0].children[1:]
                if len(values) != 3:
                    raise self.error(DdrValueError, "a triangle's uv_vectors are three uv "
                                     "vectors", mod)
                uv = tuple(self._uv_vector(self.expr(v), v) for v in values)
            elif word == "texture" and len(mod.children) == 1 and is_reference(mod.children[0]):
                textures = (self.declared(mod.children[0], Texture, "a texture"),)
            elif word == "texture":
                raise self.error(DdrValueError, "a mesh's triangle takes a declared texture "
                                 "(texture { NAME })", mod)
            elif word == "texture_list" and mod.data == "other_modifier":
                tree = self._held_tree(first_token(mod), "mesh2_held_list")
                names = tree.children[1:]
                if len(names) != 3 or not all(map(is_reference, names)):
                    raise self.error(DdrValueError, "a triangle's texture_list is three "
                                     "declared textures, one a corner", mod)
                textures = tuple(self.declared(n, Texture, "a texture") for n in names)
            else:
                found.append(self.feature(f"'{word}' in a mesh's triangle", mod))
        return uv, textures, found

    def _mesh_object(self, node: Tree, corners: np.ndarray, normals: list, features: list,
                     modifiers: list, single_precision: bool = True, uv: np.ndarray | None = None,
                     textures: tuple = (), face_textures: np.ndarray | None = None):
        """The mesh as one object, POV-Ray's degenerate triangles dropped and its
        smooth triangles' normals made unit (a zero normal made <1,0,0>, as POV-Ray
        does); a triangle whose three normals agree is flat.  ``uv``: (F,3,2) its
        corners' uv coordinates (None: all 0); ``textures``: its own textures, which
        ``face_textures`` (F,3) index per corner (one per face in the first column,
        -1 where a face has none)."""
        keep = np.any(np.cross(corners[:, 0] - corners[:, 1], corners[:, 2] - corners[:, 1]),
                      axis=1) if len(corners) else np.zeros(0, bool)
        vertex_normals = np.zeros_like(corners)
        smooth = np.zeros(len(corners), dtype=bool)
        given = [k for k, n in enumerate(normals) if n is not None]
        if given:  # all at once: a generated mesh has 100,000 triangles
            table = np.array([normals[k] for k in given], dtype=np.float64).reshape(-1, 3, 3)
            zero = np.all(np.abs(table) < EPSILON, axis=2)
            if zero.any():
                self.warn("a mesh's normal vector cannot be zero: it is made <1,0,0> "
                          "(as POV-Ray does)", node)
                table[zero] = (1.0, 0.0, 0.0)
            unit = table / np.linalg.norm(table, axis=2, keepdims=True)
            vertex_normals[given] = unit
            smooth[given] = ((np.sum((unit[:, 0] - unit[:, 1]) ** 2, axis=1) > EPSILON)
                             | (np.sum((unit[:, 0] - unit[:, 2]) ** 2, axis=1) > EPSILON))
        if not keep.any():
            raise self.error(DdrValueError, "the triangle is degenerate (its corners are on one "
                             "line)" if node.data == "triangle" else
                             "the mesh has no triangle that is not degenerate", node)
        params = {"corners": corners[keep], "normals": vertex_normals[keep],
                  "smooth": smooth[keep], "single": single_precision}
        if uv is not None:
            params["uv"] = uv[keep]
        if textures and (face_textures[keep, 0] >= 0).any():
            params["face_textures"] = face_textures[keep]
        else:
            textures = ()  # a texture_list no face uses changes nothing
        prim = Primitive(ShapeSpec("mesh", params), transforms.IDENTITY, None, self.span(node),
                         tuple(features), textures=textures)
        return self.modify(prim, modifiers)

    def other_object(self, node: Tree):
        """An object of a kind ddrc reads but does not draw yet (``quadric { ... }``)."""
        kind = str(node.children[0])
        return Primitive(ShapeSpec(kind, {}), transforms.IDENTITY, None, self.span(node),
                         (self.feature(f"the object '{kind}'", node),))

    def object_function(self, name: str, arguments: list, node: Tree):
        """``min_extent(O)``, ``max_extent(O)``: the corners of the box POV-Ray bounds
        the object with (ddrlang.extents); ``trace(O, A, D, N)``: where the ray from
        ``A`` along ``D`` first meets it; ``inside(O, P)``: 1 where ``P`` is inside it,
        else 0 (both asked of the geometry the front end was given)."""
        if name == "trace":
            return self.trace(arguments, node)
        if name == "inside":
            return self.inside(arguments, node)
        if len(arguments) != 1 or not isinstance(arguments[0], (Primitive, Group)):
            found = (f"{len(arguments)} arguments" if len(arguments) != 1
                     else ex.type_name(arguments[0]))
            raise self.error(DdrTypeError, f"{name} takes one object, found {found}", node)
        try:
            return getattr(extents, name)(arguments[0])
        except extents.UnknownExtent as err:
            raise self.error(DdrUnsupportedError, f"{name} of {err.kind}: ddrc does not "
                             "know its bounding box yet", node) from None

    def trace(self, arguments: list, node: Tree):
        """``trace(O, A, D)`` or ``trace(O, A, D, N)``: the point, and the surface's
        normal there stored in the declared vector ``N``, as POV-Ray's Parse_Trace
        (both ``<0, 0, 0>`` where the ray misses)."""
        if len(arguments) not in (3, 4) or not isinstance(arguments[0], (Primitive, Group)):
            raise self.error(DdrTypeError, "trace takes an object, a start, a direction and "
                             "optionally the name of a vector for the normal", node)
        start, direction = (np.array(self.vector_value(value, where), dtype=np.float64)
                            for value, where in zip(arguments[1:3], node.children[3:5]))
        if not any(direction):
            raise self.error(DdrValueError, "trace's direction is the zero vector", node)
        normal_name = node.children[5] if len(arguments) == 4 else None
        if normal_name is not None and not (isinstance(normal_name, Token)
                                            and normal_name.type == "NAME"
                                            and isinstance(arguments[3], tuple)):
            raise self.error(DdrTypeError, "trace's fourth argument is the name of a declared "
                             "vector, which it sets to the normal", normal_name)
        objects = self.placed(arguments[0], "trace", lambda obj: tuple(self.flatten(obj, None)))
        hit = self.ask_geometry("trace", node, objects, start, direction / np.linalg.norm(direction))
        point, normal = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)) if hit is None else (
            tuple(map(float, vector)) for vector in hit)
        if normal_name is not None:
            self.stream.rebind(str(normal_name), normal)
        return point

    def inside(self, arguments: list, node: Tree) -> float:
        """``inside(O, P)``: 1 where ``P`` is inside the object (POV-Ray's
        Inside_Object: its clipping objects' insides, then its own), else 0."""
        if len(arguments) != 2 or not isinstance(arguments[0], (Primitive, Group)):
            raise self.error(DdrTypeError, "inside takes an object and a point", node)
        kind = arguments[0].shape.kind if isinstance(arguments[0], Primitive) else None
        if kind in PATCH_KINDS:
            raise self.error(DdrTypeError, f"inside needs a solid object, not a {kind} "
                             "(POV-Ray: 'Solid object identifier expected.')", node.children[2])
        if kind == "mesh":
            raise self.error(DdrUnsupportedError, "inside of a mesh: ddrc does not test a "
                             "mesh's inside (POV-Ray casts a ray along its inside_vector, "
                             "and refuses a mesh without one)", node.children[2])
        point = np.array(self.vector_value(arguments[1], node.children[3]), dtype=np.float64)
        region = self.placed(arguments[0], "inside", self.region)
        return 1.0 if self.ask_geometry("inside", node, region, point) else 0.0

    def placed(self, obj, use: str, make):
        """``make(obj)``, kept while ``obj`` (a declared object, traced in a loop say)
        is asked about again: the geometry keeps what it built for the same value."""
        key = (use, id(obj))
        kept = self._placed.get(key)
        if kept is None or kept[0] is not obj:
            if len(self._placed) >= PLACED_KEPT:
                self._placed.clear()
            kept = self._placed[key] = (obj, make(obj))
        return kept[1]

    def ask_geometry(self, name: str, node: Tree, *arguments):
        """The geometry's ``name`` (trace or inside) of ``arguments``; a
        DdrUnsupportedError at the call without a geometry or for a shape it cannot
        intersect."""
        if self.geometry is None:
            raise self.error(DdrUnsupportedError, f"{name} needs ddrc's renderer: the scene "
                             "was read without one (ddrlang.parse(..., geometry=...))", node)
        try:
            return getattr(self.geometry, name)(*arguments)
        except NotIntersected as err:
            raise self.error(DdrUnsupportedError, f"{name} of {err.what}: ddrc does not "
                             "intersect it yet", node) from None

    def is_object(self, node) -> bool:
        """Whether ``node`` (an object or a modifier) is an object."""
        if node.data == "other_modifier":
            block = node.children[0]
            return block.data == "other_block" and str(block.children[0]) in OBJECT_KINDS
        return node.data in self._object

    def csg(self, node: Tree):
        """``union``, ``merge``, ``intersection`` or ``difference``."""
        kind = str(node.children[0])
        children = []
        modifiers = []
        lights = []
        for child in node.children[1:]:
            if child.data in ("light_source", "declared_light"):  # it lights the scene
                light = self.light_object(child)
                if kind == "union":
                    children.append(light)
                    continue
                lights.extend(light.lights)
                if light.children:
                    name = f"a looks_like light in {article(kind)} {kind}"
                    self.features.append(self.feature(name, child))
                continue
            if self.is_object(child):
                child = child.children[0] if child.data == "other_modifier" else child
                children.append(self.object(child))
            else:
                modifiers.append(child)
        if not children and not lights:  # POV-Ray reads it and warns
            self.warn(f"{article(kind)} {kind} with no objects (POV-Ray: "
                      "'Should have at least 2 objects in csg')", node)
        if kind == "difference":
            children[1:] = map(_inverted, children[1:])
            kind = "intersection"
        return self.modify(Group(tuple(children), None, kind=kind, lights=tuple(lights)),
                           modifiers)

    def object_ref(self, node: Tree):
        _, first, *modifiers = node.children
        if is_reference(first):
            base = self.declared(first, (Primitive, Group), "an object")
        else:
            base = self.object(first)
        return self.modify(base, modifiers)

    def is_declared_light(self, reference) -> bool:
        """Whether a declared name or element holds a ``light_source``."""
        return isinstance(self.expr(reference), LightObject)

    def placed_light(self, light: Light) -> Light:
        """``light`` as the scene holds it: its ``projected_through`` object (an object
        being built while the light moves with its groups) made scene objects."""
        if not light.projected_through:
            return light
        objects = tuple(placed for obj in light.projected_through
                        for placed in self.flatten(obj, None))
        self.features.extend(feature for obj in objects for feature in obj.features)
        return replace(light, projected_through=objects)

    def light_object(self, node: Tree) -> LightObject:
        """A ``light_source { ... }``, or ``light_source { Name ... }`` of a declared
        one moved by its transforms (other items on it are not drawn yet)."""
        if node.data == "light_source":
            light, looks_like = self.light_value(node)
            return LightObject(() if looks_like is None else (looks_like,), None,
                               lights=(light,))
        name, *items = node.children
        if not self.is_declared_light(name):
            raise self.error(DdrTypeError, f"'{name}' is {ex.type_name(self.expr(name))}, "
                             "not a light_source", name)
        value = self.expr(name)
        for item in items:
            if item.data == "other_item" and str(item.children[0]) in (
                    "translate", "rotate", "scale", "matrix"):
                value = transformed(value, self.transform(item))
            else:
                self.features.append(self.feature(DECLARED_LIGHT, item))
        return value

    def light_value(self, node: Tree):
        """``light_source { ... }`` read as POV-Ray 3.7's Parse_Light_Source does: its
        items in order (``spotlight`` and ``cylinder`` set their defaults where they
        are written, ``shadowless`` and those two are one setting: the last wins),
        then the direction from the position to ``point_at``.  Returns the Light and
        its ``looks_like`` object (or None)."""
        position_node, color_node, *items = node.children
        position = np.array(self.point_of(position_node, "the light's position"))
        color = self.color_of(color_node, promote=True)
        point_at = np.array([0.0, 0.0, 1.0])
        axes = [np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])]
        kind, parallel = "point", False
        options, area = {}, {}
        looks_like = None  # the object, placed at the light, moved by the transforms after it
        projected = None  # the projected_through object, moved by the transforms after it
        media = {"media_interaction": True, "media_attenuation": False}
        for item in items:
            key = str(item.children[0])
            if item.data == "other_item" and key in ("translate", "rotate", "scale", "matrix"):
                matrix = self.transform(item)
                position = matrix[:3, :3] @ position + matrix[:3, 3]
                point_at = matrix[:3, :3] @ point_at + matrix[:3, 3]
                axes = [matrix[:3, :3] @ axis for axis in axes]
                if looks_like is not None:
                    looks_like = transformed(looks_like, matrix)
                if projected is not None:
                    projected = transformed(projected, matrix)
            elif key == "projected_through":
                if projected is not None:
                    raise self.error(DdrValueError, "only one projected_through is allowed "
                                     "per light_source", item)
                projected = self.object_ref(Tree("object_ref", item.children))
            elif key == "looks_like":
                if looks_like is not None:
                    raise self.error(DdrValueError, "only one looks_like is allowed per "
                                     "light_source", item)
                # Parse_Light_Source places the object, then reads its modifiers
                _, first, *modifiers = item.children
                placed = transformed(self.object_ref(Tree("object_ref", [key, first])),
                                     transforms.translation(position))
                # POV-Ray's no_shadow on it: no light is blocked by it
                looks_like = replace(self.modify(placed, modifiers), casts_shadow=False)
            elif item.data == "other_item":
                if not (key == "jitter" and self.unjittered):
                    self.features.append(self.other_feature(item))
            elif key == "shadowless":
                kind = "shadowless"
            elif key == "spotlight":
                kind = "spot"
                options.update(radius=math.cos(math.radians(30.0)),
                               falloff=math.cos(math.radians(45.0)), tightness=0.0)
            elif key == "cylinder":
                kind, parallel = "cylinder", True
                options.update(radius=0.75, falloff=1.0, tightness=0.0)
            elif key == "parallel":
                parallel = True
            elif key in ("media_interaction", "media_attenuation"):
                # what the light does in media, which ddrc never draws, and (both on)
                # whether fog dims it on its way (ComputeShadowMedia)
                media[key] = len(item.children) < 2 or self.float_of(item.children[1]) > 0.0
            elif key in ("circular", "orient"):
                area[key] = True
            elif key == "point_at":
                if kind not in ("spot", "cylinder") and not parallel:
                    raise self.error(DdrValueError, "'point_at' cannot be used with a "
                                     "standard light source", item)
                point_at = np.array(self.point_of(item.children[1], "'point_at'"))
            elif key in ("radius", "falloff", "tightness"):
                if kind not in ("spot", "cylinder"):
                    raise self.error(DdrValueError, f"'{key}' cannot be used with a "
                                     "standard light source", item)
                value = self.length_of(item.children[1], f"'{key}'", LIGHT_LIMITS[key])
                if key == "tightness" and value < 0.0:  # a power of a cosine near 0: inf
                    raise self.error(DdrValueError, "ddrc reads a tightness from 0, not "
                                     f"{number_text(value)}", item)
                if kind == "spot" and key != "tightness":  # an angle in degrees
                    value = math.cos(math.radians(value))
                options[key] = value
            elif key == "adaptive":
                area["adaptive"] = int(self.length_of(item.children[1], "'adaptive'",
                                                      AMOUNT_LIMIT))
            elif key == "area_light":
                axes = [np.array(self.point_of(axis, "an area_light axis"))
                        for axis in item.children[1:3]]
                area["sizes"] = [self.area_size(size) for size in item.children[3:5]]
            else:
                options[key] = self.length_of(item.children[1], key, LIGHT_LIMITS[key])
        direction = point_at - position
        length = float(np.linalg.norm(direction))
        if length > EPSILON:
            direction = direction / length
        if projected is not None and "sizes" in area:
            self.features.append(self.feature("projected_through on an area light", node))
        light = Light(
            position=position, color=color, shadowless=kind == "shadowless",
            kind="point" if kind == "shadowless" else kind, parallel=parallel,
            point_at=point_at, direction=direction, span=self.span(node),
            area=self.area_light(axes, area, node) if "sizes" in area else None,
            projected_through=() if projected is None else (projected,),
            fogged=media["media_interaction"] and media["media_attenuation"], **options)
        return light, looks_like

    def area_size(self, node) -> int:
        """A number of points along an area light's axis (POV-Ray truncates it)."""
        size = int(self.length_of(node, "an area_light size", AMOUNT_LIMIT))
        if not 1 <= size <= AREA_LIGHT_SIZE_LIMIT:
            raise self.error(DdrValueError, "an area_light size must be from 1 to "
                             f"{AREA_LIGHT_SIZE_LIMIT}", node)
        return size

    def area_light(self, axes, area: dict, node) -> AreaLight:
        """The light's grid.  POV-Ray refuses a circular one with an axis of one point;
        its Post_Process makes an oriented one circular (unless an axis has one point)."""
        (size1, size2) = area.pop("sizes")
        if area.get("circular") and min(size1, size2) <= 1:
            raise self.error(DdrValueError, "a circular area light must have more than 1 "
                             "point per axis", node)
        if area.get("orient") and not area.get("circular"):
            area["circular"] = min(size1, size2) > 1
            self.warn("orient can only be used with circular area lights (POV-Ray makes "
                      "this one circular" + ("" if area["circular"] else ", then not: an "
                                             "axis has one point") + ")", node)
        return AreaLight(axes[0], axes[1], size1, size2, **area)

    def modify(self, obj, modifiers):
        for mod in modifiers:
            kind = mod.data
            if kind == "transform":
                obj = transformed(obj, self.transform(mod))
            elif kind == "interior":
                value = self.interior(mod)
                obj = replace(obj, interior=value.interior,
                              features=obj.features + value.features)
            elif kind == "open":
                if not (isinstance(obj, Primitive) and "open" in obj.shape.params):
                    raise self.error(DdrValueError, "'open' applies only to a cylinder, a cone, "
                                     "a sor, a prism or an isosurface", mod)
                params = {**obj.shape.params, "open": True}
                obj = replace(obj, shape=replace(obj.shape, params=params))
            elif kind == "inverse":
                obj = _inverted(obj)
            elif kind == "sturm":  # another root solver for the same surface
                if not (isinstance(obj, Primitive)
                        and obj.shape.kind in ("torus", "poly", "lathe", "sor", "blob",
                                               "prism")):
                    raise self.error(DdrValueError, "'sturm' applies only to a torus, a poly, "
                                     "a cubic, a quartic, a lathe, a sor, a blob or a prism here",
                                     mod)
            elif (kind == "clipped_by" and isinstance(obj, Primitive)
                  and obj.shape.kind == "bicubic_patch"):
                # POV-Ray 3.7's patch never tests its clip; only its bounding box shrinks
                # to the clip's, which culls rays only when POV-Ray bounds the scene
                obj = replace(obj, features=obj.features + (
                    self.feature("clipped_by on a bicubic_patch", mod),))
            elif kind in ("clipped_by", "bounded_by"):
                # POV-Ray: `bounded_by { clipped_by }` bounds by the clipping objects,
                # `clipped_by { bounded_by }` clips by the bounding ones
                linked = [child for child in mod.children[1:] if isinstance(child, Token)]
                if linked:
                    own, other = ((obj.bounds, obj.clip) if kind == "bounded_by"
                                  else (obj.clip, obj.bounds))
                    if own:  # POV-Ray's parser refuses it
                        raise self.error(DdrValueError, f"'{kind} {{ {linked[0]} }}' after "
                                         f"an earlier {kind}", mod)
                    added = other
                else:
                    added = tuple(self.object(child) for child in mod.children[1:])
                if not added:
                    if linked:  # linked to nothing: POV-Ray adds nothing either
                        continue
                    raise self.error(DdrValueError, f"an empty {kind}", mod)
                features = obj.features + sum(map(_features, added), ())
                obj = (replace(obj, clip=obj.clip + added, features=features)
                       if kind == "clipped_by" else
                       replace(obj, bounds=obj.bounds + added, features=features))
            elif kind == "other_modifier":
                word = str(first_token(mod))
                if word == "no_shadow":
                    obj = replace(obj, casts_shadow=False)
                elif word == "hollow":  # fog reaches inside (media: not drawn)
                    obj = replace(obj, hollow=self.switch(mod))
                elif word in RAY_FLAGS or word == "double_illuminate":
                    obj = _flagged(obj, word, self.switch(mod))
                elif word == "split_union":  # photons only: no pixel changes without them
                    if not (isinstance(obj, Group) and obj.kind == "union"):
                        raise self.error(DdrValueError, "split_union applies only to a "
                                         "union", mod)
                    if len(mod.children[0].children) < 2:  # POV-Ray's Parse_Float
                        raise self.error(DdrValueError, "split_union needs its value (on "
                                         "or off)", mod)
                    self.switch(mod)
                elif word == "uv_mapping" and isinstance(obj, Primitive):
                    if obj.texture is not None:  # POV-Ray's Parse_Object_Mods
                        raise self.error(DdrValueError, "uv_mapping must be specified before "
                                         "texture", mod)
                    obj = replace(obj, uv_mapped=True)
                elif word == "hierarchy" and isinstance(obj, Primitive) and (
                        obj.shape.kind in ("blob", "mesh")):
                    continue  # a bounding tree of the blob's or mesh's own: no pixel changes
                # inside_vector changes only what is inside a mesh: not drawn
                elif word != "inside_vector":
                    obj = replace(obj, features=obj.features + (self.other_feature(mod),))
            elif kind == "interior_texture":  # over the one it has (Link_Textures)
                obj = replace(obj, interior_texture=self.layered(
                    self.texture(mod), obj.interior_texture, mod))
            elif kind == "material":
                value = self.material(mod, MaterialValue(obj.texture, obj.interior_texture,
                                                         obj.interior, obj.features))
                obj = replace(obj, texture=value.texture, interior_texture=value.interior_texture,
                              interior=value.interior, features=value.features)
            elif kind == "texture":  # over the texture the object has (Link_Textures)
                obj = self._with_texture(obj, self.layered(self.texture(mod), obj.texture, mod),
                                       mod)
            else:
                obj = self._with_texture(obj, self.textured(obj.texture or self.default_texture,
                                                          mod), mod)
        return obj

    def _with_texture(self, obj, texture: Texture, where):
        """``obj`` with ``texture``, evaluated at its uv coordinates after its
        ``uv_mapping`` (POV-Ray's UV_FLAG)."""
        if getattr(obj, "uv_mapped", False):
            texture = self.uv_mapped(texture, where)
        return _retextured(obj, texture)

    def switch(self, mod) -> bool:
        """An object flag's ``[BOOL]`` as Allow_Float(1.0) > 0 reads it: on alone."""
        words = mod.children[0]
        return len(words.children) < 2 or self.float_of(words.children[1]) > 0.0

    def flatten(self, obj, inherited: Texture | None, features: tuple = (),
                casts_shadow: bool = True, keep: tuple[Region, ...] = (),
                bounds: tuple[RayBound, ...] = (), interior: Interior | None = None,
                hollow: bool = False, flags: frozenset | None = None,
                interior_texture: Texture | None = None):
        """The scene objects of ``obj``; ``keep``: the regions that its surfaces
        must lie in (from the groups and clips around it); ``bounds``: the
        ``bounded_by`` objects around it; ``flags``: its groups' (None: it is not in
        one).  A child without a texture or an interior of its own takes its group's
        (the same interior, as POV-Ray shares it)."""
        features = features + obj.features
        if flags is not None:
            # POV-Ray's CSG tests its parts' ray flags by rules of each kind of its own
            # (csg.cpp: a union's parts keep no_image for camera rays, an intersection
            # ignores them): drawn where the whole object has the flag
            features = features + tuple(
                Feature(f"'{flag}' on a part of a CSG object", obj.span)
                for flag in RAY_FLAGS if flag in obj.flags and flag not in flags)
        flags = (flags or frozenset()) | obj.flags
        casts_shadow = casts_shadow and obj.casts_shadow
        interior = obj.interior or interior
        interior_texture = obj.interior_texture or interior_texture
        hollow = hollow if obj.hollow is None else obj.hollow
        for clip in obj.clip:  # drawn nowhere, so checked here
            self.check_transforms(clip)
        keep = keep + tuple(self.region(clip) for clip in obj.clip)
        bounds = bounds + tuple(RayBound(tuple(self.flatten(bound, None)), self.region(bound))
                                for bound in obj.bounds)
        if isinstance(obj, Primitive):
            texture = self.shared_texture(obj.texture or inherited or self.default_texture)
            if obj.textures:
                texture = mesh_texture(obj, texture)
            if texture.normal is not None and any(n.pattern is None
                                                  for n in texture.normal.normals()):
                raise self.error_at_span(DdrValueError, "the object's normal has no pattern "
                                         "(POV-Ray: 'No normal type given.')", obj.span)
            if not obj.features:  # a shape ddrc does not draw has no transform to check
                self.check_transform(obj)
            clip = None if not keep else keep[0] if len(keep) == 1 else AllOf(keep)
            return [Object(obj.shape, obj.transform, texture, obj.span, features, casts_shadow,
                           clip, bounds, interior=interior, hollow=hollow, flags=flags,
                           interior_texture=interior_texture, inverted=obj.inverted)]
        texture = obj.texture or inherited
        regions = [self.region(child) for child in obj.children] if obj.kind != "union" else []
        flat = []
        for index, child in enumerate(obj.children):
            others = tuple(regions[:index] + regions[index + 1:])
            if obj.kind == "intersection":
                condition = keep + others
            elif obj.kind == "merge" and others:
                condition = keep + (NoneOf(others),)
            else:
                condition = keep
            flat.extend(self.flatten(child, texture, features, casts_shadow, condition,
                                     bounds, interior, hollow, flags, interior_texture))
        return flat

    def shared_texture(self, texture: Texture) -> Texture:
        """The first equal texture an object of the scene was given, else ``texture``:
        objects of equal textures (one written in a loop's body, say) share one, so the
        renderer makes each distinct material once without comparing the textures of
        every object (docs/renderer.md, "Speed")."""
        try:
            return self._shared_textures.setdefault(texture, texture)
        except TypeError:  # a texture that cannot be a key stays its own
            return texture

    def region(self, obj) -> Region:
        """The inside of ``obj`` as POV-Ray's Inside_Object tests it: its clipping
        objects' insides first, then its own."""
        if isinstance(obj, Primitive):
            inside = Solid(obj.shape, obj.transform, obj.inverted)
        else:
            parts = tuple(self.region(child) for child in obj.children)
            inside = AllOf(parts) if obj.kind == "intersection" else AnyOf(parts)
        if obj.clip:
            return AllOf((*(self.region(clip) for clip in obj.clip), inside))
        return inside


    def check_transforms(self, obj) -> None:
        """:meth:`check_transform` on every primitive of ``obj`` and of its clips."""
        for clip in obj.clip:
            self.check_transforms(clip)
        if isinstance(obj, Group):
            for child in obj.children:
                self.check_transforms(child)
        elif not obj.features:
            self.check_transform(obj)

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


def transformed(obj, matrix: np.ndarray):
    """``obj`` moved by ``matrix``, with the textures it has (POV-Ray's Transform_Object:
    a texture given later is not moved by the transforms before it)."""
    texture = None if obj.texture is None else obj.texture.transformed(matrix)
    inside = None if obj.interior_texture is None else obj.interior_texture.transformed(matrix)
    clip = tuple(transformed(c, matrix) for c in obj.clip)
    bounds = tuple(transformed(c, matrix) for c in obj.bounds)
    if isinstance(obj, Primitive):
        return replace(obj, transform=matrix @ obj.transform, clip=clip, bounds=bounds,
                       texture=texture, interior_texture=inside)
    return replace(obj, children=tuple(transformed(c, matrix) for c in obj.children),
                   clip=clip, bounds=bounds, texture=texture, interior_texture=inside,
                   lights=tuple(moved_light(light, matrix) for light in obj.lights))


def mesh_texture(mesh: Primitive, own: Texture) -> Texture:
    """The texture of a mesh with textures of its own (a mesh2's texture_list): a texture
    pattern whose leaves are those textures, each face's mixed by Mesh::Determine_Textures
    (renderer.patterns.blend), in the mesh's object space, where its textures move with
    it (Mesh::Transform); the faces without one show ``own``, the object's texture."""
    faces = mesh.shape["face_textures"]
    entries = [(float(k), blend_entry(texture)) for k, texture in enumerate(mesh.textures)]
    to_object = np.linalg.inv(mesh.transform)
    bare = faces[:, 0] < 0
    if bare.any():
        faces = np.where(bare[:, None], np.array([len(entries), -1, -1]), faces)
        entries.append((float(len(entries)), blend_entry(own.transformed(to_object))))
    corners = np.asarray(mesh.shape["corners"], np.float32).astype(np.float64)
    pattern = Pattern("mesh_textures", {"corners": corners, "textures": faces})
    return Texture(blend=PatternPigment(pattern, tuple(entries), to_object))


def article(word: str) -> str:
    """"a" or "an" before ``word``."""
    return "an" if word[0] in "aeiou" else "a"


def moved_light(light: Light, matrix: np.ndarray) -> Light:
    """``light`` moved by ``matrix`` (LightSource::Transform: its position and
    ``point_at`` as points, its direction and area axes as directions)."""
    linear, shift = matrix[:3, :3], matrix[:3, 3]
    direction = linear @ light.direction
    length = float(np.linalg.norm(direction))
    area = light.area
    if area is not None:
        area = replace(area, axis1=linear @ area.axis1, axis2=linear @ area.axis2)
    return replace(light, position=linear @ light.position + shift,
                   point_at=linear @ light.point_at + shift,
                   direction=direction / length if length > EPSILON else direction, area=area,
                   projected_through=tuple(transformed(obj, matrix)
                                           for obj in light.projected_through))


def lights_of(obj) -> list[Light]:
    """The light sources in ``obj`` and in the groups in it."""
    if isinstance(obj, Primitive):
        return []
    return list(obj.lights) + [light for child in obj.children for light in lights_of(child)]


def _parsed(triangle: Tree) -> Tree:
    """A triangle node's tree: its own, or the one the token stream parsed for it."""
    first = triangle.children[0]
    return first.bound if first.type == "PARSED_TRIANGLE" else triangle


def _inverted(obj):
    """``obj`` with ``inverse`` applied (a group's clipping objects stay as they are)."""
    if isinstance(obj, Primitive):
        return replace(obj, inverted=not obj.inverted)
    return replace(obj, kind=_INVERTED_KIND[obj.kind],
                   children=tuple(_inverted(c) for c in obj.children))


def _features(obj) -> tuple:
    """Every feature of ``obj`` and of what it is made of."""
    found = obj.features + sum((_features(c) for c in obj.clip + obj.bounds), ())
    if isinstance(obj, Group):
        found += sum((_features(c) for c in obj.children), ())
    return found


def _retextured(obj, texture: Texture):
    return replace(obj, texture=texture)


def _flagged(obj, flag: str, on: bool):
    """``obj`` with ``flag`` set or cleared; ``double_illuminate`` on a group sets every
    part below it the same way, as Set_CSG_Tree_Flag does where it is read."""
    flags = obj.flags | {flag} if on else obj.flags - {flag}
    if flag == "double_illuminate" and isinstance(obj, Group):
        return replace(obj, flags=flags, children=tuple(_flagged(child, flag, on)
                                                          for child in obj.children))
    return replace(obj, flags=flags)
