"""The Scene: plain dataclasses that the front end produces and the renderer reads.

Everything here is already evaluated: numbers are floats, vectors are
``numpy`` arrays of shape ``(3,)``, transforms are composed ``4x4`` matrices,
POV-Ray's defaults are filled in, unions and the other CSG are flattened into
their primitives with inherited textures, each primitive with the region of
space where its surface is kept (:data:`Region`).  Colours are never plain numbers: a colour is a
:class:`Color`, a linear combination of :class:`ColorSymbol` entries of the
scene's symbol table, so that every pixel stays a polynomial in the symbols.
"""
from __future__ import annotations

import contextlib
import gc
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Literal, Protocol

import numpy as np

#: POV-Ray's EPSILON (``source/core/math/vector.h``): below it a length, a
#: distance or a cosine counts as zero, in the front end's camera basis and in
#: the renderer's geometry alike.
EPSILON = 1e-10

Role = Literal["pigment", "finish", "light", "ambient_light", "background", "emission", "fog"]
#: Roles whose colour is a reflectance: bounded to ``[0, max(1, original)]``.
REFLECTANCE_ROLES: frozenset[str] = frozenset({"pigment", "finish"})


@dataclass(frozen=True)
class Span:
    """A region of source text: 1-based line and column, 0-based character offsets."""

    filename: str
    line: int
    column: int
    end_line: int
    end_column: int
    start: int  # offset of the first character
    end: int  # offset one past the last character


@dataclass
class ColorSymbol:
    """One colour of the scene's symbol table.

    A ``#declare NAME = rgb ...;`` binding is a *variable* (``name`` set,
    ``declared`` true) that the solver may change; an inline literal is an
    anonymous *constant*.  ``value`` is the colour the declaration denotes,
    multiplier included; ``literal`` is the span of the text the rewriter
    replaces and ``multiplier`` the float written after it (``rgb <..> * 0.4``),
    which the rewriter keeps.
    """

    id: int
    value: np.ndarray  # (3,) float64, linear working-space rgb
    name: str | None = None
    declared: bool = False
    roles: set[str] = field(default_factory=set)
    locked: bool = False
    weight: float = 1.0
    literal: Span | None = None
    multiplier: float = 1.0
    scalar_literal: bool = False  # written as ``rgb f`` (a grey)
    #: for a colour declared in an include file: the ``#include`` in the scene's own
    #: file that read it, after which the rewrite declares its new value
    included_by: Span | None = None
    identifier: str | None = None  # the name as written (``name`` may add its place)
    filter_transmit: tuple[float, float] = (0.0, 0.0)  # never changed by a fit

    @property
    def transparent(self) -> bool:
        return any(self.filter_transmit)

    @property
    def is_variable(self) -> bool:
        """True for an unlocked declared colour: one the solver may change."""
        return self.declared and not self.locked

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-component (lower, upper) bounds from the roles (docs/colours.md, "Bounds")."""
        lower = np.zeros(3)
        upper = np.full(3, np.inf)
        if self.roles & REFLECTANCE_ROLES:
            upper = np.maximum(1.0, self.value)
        return lower, upper


@dataclass(frozen=True)
class Color:
    """A colour expression: ``sum(coef * symbol)`` over symbol ids.

    ``Color(())`` is black.  ``Lamp * 0.4`` is ``Color(((0.4, lamp_id),))``;
    ``rgb 1 - Brand`` is ``Color(((1.0, one_id), (-1.0, brand_id)))``.
    """

    terms: tuple[tuple[float, int], ...] = ()

    def value(self, symbols: list[ColorSymbol]) -> np.ndarray:
        """The rgb value at the symbols' current values."""
        total = np.zeros(3)
        for coef, sid in self.terms:
            total = total + coef * symbols[sid].value
        return total

    def filter_transmit(self, symbols: list[ColorSymbol]) -> tuple[float, float]:
        """Filter and transmit: POV-Ray's colour arithmetic applies to them as to rgb,
        and a fit never changes them."""
        filter_ = sum(coef * symbols[sid].filter_transmit[0] for coef, sid in self.terms)
        transmit = sum(coef * symbols[sid].filter_transmit[1] for coef, sid in self.terms)
        return float(filter_), float(transmit)

    @property
    def is_black(self) -> bool:
        return not self.terms


#: A finish quantity that POV-Ray accepts as a float or a colour.
FloatOrColor = float | Color


@dataclass(frozen=True)
class Feature:
    """A part of the scene that ddrc reads but does not draw yet (a pattern, a
    normal, a shape, radiosity ...): what it is and where it is written."""

    name: str
    span: Span | None


@dataclass(frozen=True)
class Finish:
    """A POV-Ray finish with its defaults (docs/povray-shading.md)."""

    ambient: FloatOrColor = 0.1
    diffuse: float = 0.6
    #: the diffuse amount for light from behind the surface (``diffuse FRONT, BACK``)
    diffuse_back: float = 0.0
    brilliance: float = 1.0
    phong: float = 0.0
    phong_size: float = 40.0
    specular: float = 0.0
    roughness: float = 0.05
    metallic: float = 0.0
    reflection: FloatOrColor = 0.0
    emission: FloatOrColor = 0.0
    #: ``reflection { MIN, MAX ... }``: the reflection at normal incidence (None: the
    #: same as ``reflection``, which is then the one at grazing incidence), whether it
    #: follows Fresnel's law, the falloff of the blend, and the share of it that takes
    #: the pigment's colour (``metallic``)
    reflection_min: FloatOrColor | None = None
    fresnel: bool = False
    reflection_falloff: float = 1.0
    reflection_metallic: float = 0.0
    #: ``conserve_energy``: what passes through the surface is less by its reflection
    conserve_energy: bool = False
    #: ``irid { amount thickness T turbulence V }``: thin-film interference, which
    #: multiplies each light's contribution channel by channel
    irid: float = 0.0
    irid_thickness: float = 0.0
    irid_turbulence: float = 0.0
    features: tuple[Feature, ...] = ()  # items of it that ddrc does not draw yet


#: A pattern parameter: a float, a ``(3,)`` vector (a gradient's direction) or, for a
#: ``pigment_pattern``, its pigment and the ``(L, 3)`` rgb of its leaf colours.
PatternParam = float | np.ndarray | object


@dataclass(frozen=True)
class Pattern:
    """A pattern function: its keyword and its parameters, evaluated and checked
    by the front end (``{"direction": <(3,) array>}`` for ``gradient``); the
    renderer's function registered under ``kind`` (``renderer.patterns``) reads
    them.  One generic type, as :class:`ShapeSpec` is for shapes."""

    kind: str
    params: Mapping[str, PatternParam] = field(default_factory=dict)


@dataclass(frozen=True)
class Warp:
    """A ``warp { }`` of a pattern: its kind (``turbulence``, ``repeat``) and its
    parameters; the renderer's function of that kind (``renderer.patterns.warps``)
    moves the points."""

    kind: str
    params: Mapping[str, PatternParam] = field(default_factory=dict)


@dataclass(frozen=True)
class FunctionParameter:
    """A parameter of a :class:`Function` (``x``, or the ``index``-th of its list)."""

    index: int
    name: str


@dataclass(frozen=True)
class FunctionCall:
    """One operation of a function's expression on its ``arguments``.

    ``operation`` is an operator (``+ - * / neg < <= > >= = != & |``), one of
    the built-in functions of POV-Ray's function language by name (``sin``,
    ``select``, ``pow`` ...), ``internal`` (functions.inc's ``internal(number)``)
    ``call`` (of the declared function ``callee``) or ``pigment`` (component
    ``number`` of the colour of ``callee``, a function of a pigment: 0 to 4 red,
    green, blue, filter, transmit, 5 its grey).
    """

    operation: str
    arguments: tuple["FunctionTerm", ...]
    callee: "Function | None" = None
    number: int = -1


#: A term of a function: a constant, a parameter, an operation on terms, or a
#: :class:`Feature` where the function holds what ddrc does not evaluate yet.
FunctionTerm = float | FunctionParameter | FunctionCall | Feature


@dataclass(frozen=True, eq=False)
class FunctionPigment:
    """The body of ``function { pigment { ... } }``: the pigment's colour at the
    point, whose components (``F(x, y, z).red``) are numbers of the function
    language.  Its colours are numbers there, not expressions of the symbols (the
    front end locks them): ``leaf_values`` holds each of
    :meth:`PatternPigment.leaves` (one row for a plain colour), rgb, filter and
    transmit."""

    pigment: "Pigment"
    leaf_values: np.ndarray  # (L, 5)


@dataclass(frozen=True, eq=False)
class FunctionSpline:
    """The body of a ``spline { ... }`` (declared, or in ``function { spline { ... } }``):
    a function of one parameter whose value is the spline's there (a vector of its
    ``spline.terms`` terms, :class:`ddrlang.splines.Spline`), and whose components
    (``S(t).y``) are numbers of the function language."""

    spline: object


@dataclass(frozen=True, eq=False)
class FunctionTransform:
    """The body of ``function { transform { ... } }``: the point ``(x, y, z)`` moved
    by ``matrix`` (4x4, acting on column vectors), a vector function whose
    components (``F(x, y, z).x``) are numbers of the function language
    (transforms.inc's ``vtransform`` calls one in the scene's expressions)."""

    matrix: np.ndarray


@dataclass(frozen=True, eq=False)
class FunctionPattern:
    """The body of ``function { pattern { ... } }``: the value of ``pattern`` (a
    PatternPigment whose entries do not count) at the point, after its transforms,
    turbulence, frequency, phase and wave, as POV-Ray's f_pattern gives it."""

    pattern: "PatternPigment"


@dataclass(frozen=True, eq=False)
class Function:
    """A function of POV-Ray's function language (``function(x, y, z) { ... }``),
    already checked: its ``parameters`` by name and its ``body``, a
    :class:`FunctionTerm` of floats (evaluated over arrays of points by
    :meth:`evaluate`), the :class:`FunctionPigment` of a function of a pigment
    (whose components its callers take), or the :class:`FunctionPattern` of a
    function of a pattern.  A :class:`Feature` in it is what ddrc
    reads but does not evaluate yet (a function of a pattern ...)."""

    parameters: tuple[str, ...]
    body: "FunctionTerm | FunctionPigment | FunctionPattern"
    span: Span | None = None

    def evaluate(self, arguments, noise_internals=None) -> np.ndarray:
        """This function at ``arguments`` (an array or a float per parameter, broadcast
        together), float64 and finite (``ddrlang.function_vm.evaluate``); the internal
        functions that need POV-Ray's noise, the colours of pigments and the values
        of patterns come from ``noise_internals`` (number, ``"pigment"`` or
        ``"pattern"`` -> function, the renderer's), without which a call of one is an
        error."""
        from ddrlang import function_vm
        internals = function_vm.INTERNALS | dict(noise_internals or {})
        return function_vm.evaluate(self, arguments, internals)

    def features(self) -> tuple["Feature", ...]:
        """What of this function (or of those it calls) ddrc does not evaluate."""
        found, todo = [], [self.body]
        while todo:
            term = todo.pop()
            if isinstance(term, Feature):
                found.append(term)
            elif isinstance(term, FunctionCall):
                todo.extend(term.arguments)
                if term.callee is not None:
                    todo.append(term.callee.body)
        return tuple(found)


@dataclass(frozen=True, eq=False)
class PatternPigment:
    """A pigment whose colour varies over space: POV-Ray's pattern and blend map.

    At a point ``p`` in the space of the pigment's parent (world space for a
    texture's own pigment), the pattern is evaluated at ``to_pattern @ p``; its
    value goes through ``frequency``, ``phase`` and the wave (``wave``,
    ``exponent`` for ``poly``), then picks, or interpolates between, the two
    entries of ``entries`` around it: ``(value, pigment)`` pairs, where a pigment
    is a :class:`Color` or, for a ``pigment_map`` or a list of pigments, another
    PatternPigment evaluated at the same point (a texture pattern's leaves are
    :class:`Texture` entries instead: ``Texture.blend``).  Values, frequency, phase and
    exponent are float32, as POV-Ray stores them.  ``average`` mixes its entries
    with their values as weights instead.  ``warps``: the pattern's warps, each with
    the transform written before it (up to the warp before): the point goes through
    ``to_pattern``, then each warp and its transform in turn, POV-Ray's Warp_EPoint
    (a warp written last moves the point first).
    """

    pattern: Pattern
    entries: tuple[tuple[float, "Pigment"], ...]
    to_pattern: np.ndarray = field(default_factory=lambda: np.eye(4))
    frequency: float = 1.0
    phase: float = 0.0
    wave: str = "ramp"
    exponent: float = 1.0
    span: Span | None = None  # where its pattern keyword is written
    warps: tuple[tuple[Warp, np.ndarray], ...] = ()

    def patterns(self) -> tuple["PatternPigment", ...]:
        """This pigment and the pattern pigments nested in it (a ``pigment_pattern``'s
        pigment too)."""
        found = [self]
        inner = self.pattern.params.get("pigment")
        if isinstance(inner, PatternPigment):
            found.extend(inner.patterns())
        for _, pigment in self.entries:
            if isinstance(pigment, PatternPigment):
                found.extend(pigment.patterns())
        return tuple(found)

    def leaves(self) -> tuple[Color, ...]:
        """The colours this pigment mixes, entry by entry, nested ones flattened
        (the renderer weights them in this order)."""
        found: list[Color] = []
        for _, pigment in self.entries:
            found.extend(pigment.leaves() if isinstance(pigment, PatternPigment) else (pigment,))
        return tuple(found)

    def transformed(self, matrix: np.ndarray) -> "PatternPigment":
        """This pigment moved by the 4x4 object-space transform ``matrix`` (its
        nested pigments move with it: they are evaluated in its space)."""
        return replace(self, to_pattern=self.to_pattern @ np.linalg.inv(matrix))


#: What a texture's pigment is: one colour, or a pattern of them.
Pigment = Color | PatternPigment


@dataclass(frozen=True, eq=False)
class Normal:
    """A perturbed shading normal: POV-Ray's ``normal { PATTERN [bump_size] ... }``.

    It changes only the normal used for shading, never a colour.  Its pattern is
    evaluated, as a pigment's is, at ``to_pattern @ p`` (the space of its parent:
    world space for a texture's own normal, the parent's pattern space for a
    ``normal_map`` entry) with its classic turbulence, frequency, phase and wave.
    ``amount`` is the bump size and ``accuracy`` the step of the numerical
    gradient, both float32 as POV-Ray stores them.  ``slope_map`` entries are
    ``(value, height, slope)``; ``normal_map`` entries ``(value, Normal)``, mixed
    by the pattern as a colour map's colours are.  ``scale_bumps`` is False for
    ``no_bump_scale`` (the normal is then transformed into the pattern's space
    without being made unit).  ``warps``: as a :class:`PatternPigment`'s, moving the
    point (the normal only by their transforms, POV-Ray's Warp_Normal).  ``pattern``
    is None only for a normal that sets defaults (``#default { normal { bump_size 2
    } }``): no object keeps one.
    """

    pattern: Pattern | None
    amount: float = 0.5
    to_pattern: np.ndarray = field(default_factory=lambda: np.eye(4))
    frequency: float = 1.0
    phase: float = 0.0
    wave: str = "ramp"
    exponent: float = 1.0
    accuracy: float = float(np.float32(0.02))
    slope_map: tuple[tuple[float, float, float], ...] = ()
    normal_map: tuple[tuple[float, "Normal"], ...] = ()
    scale_bumps: bool = True
    span: Span | None = None  # where its pattern keyword is written
    warps: tuple[tuple[Warp, np.ndarray], ...] = ()

    def normals(self) -> tuple["Normal", ...]:
        """This normal and the normals of its normal_map, nested ones too."""
        found = [self]
        for _, entry in self.normal_map:
            found.extend(entry.normals())
        return tuple(found)

    def transformed(self, matrix: np.ndarray) -> "Normal":
        """This normal moved by the 4x4 object-space transform ``matrix`` (its map's
        normals move with it: they are evaluated in its space)."""
        return replace(self, to_pattern=self.to_pattern @ np.linalg.inv(matrix))


def pigment_leaves(pigment: Pigment) -> tuple[Color, ...]:
    """The colours of ``pigment``: itself, or a pattern's leaves."""
    return pigment.leaves() if isinstance(pigment, PatternPigment) else (pigment,)


@dataclass(frozen=True)
class Texture:
    """Pigment, finish and normal.  No pigment means black.

    A layered texture (``texture {A} texture {B}``: B over A) is its top layer with
    the layers under it in ``below``, the nearest first, each without layers of its
    own.  Layers under one that is opaque everywhere never show (POV-Ray stops at
    it), so the front end leaves them out.

    A texture pattern (``checker texture {A} texture {B}``, ``PATTERN texture_map
    {...}``, ``average``) has ``blend``: a :class:`PatternPigment` whose leaves are
    the textures it mixes (a nested texture pattern is a nested PatternPigment),
    each evaluated in its parent's pattern space as a nested pigment is (POV-Ray's
    ComputeOneTextureColour); its own pigment, finish and normal are unused.
    """

    pigment: Pigment = Color()
    finish: Finish = Finish()
    features: tuple[Feature, ...] = ()  # a pattern, a normal ...: not drawn yet
    normal: Normal | None = None  # the perturbed shading normal, if any
    below: tuple["Texture", ...] = ()
    blend: PatternPigment | None = None  # a texture pattern: the textures it mixes

    def layers(self) -> tuple["Texture", ...]:
        """The layers, top first, each without layers under it."""
        if not self.below:
            return (self,)
        return (replace(self, below=()),) + self.below

    def undrawn(self) -> tuple[Feature, ...]:
        """What of it ddrc does not draw yet, the textures of a texture pattern's included."""
        own = sum((layer.features + layer.finish.features for layer in self.layers()), ())
        if self.blend is None:
            return own
        return own + sum((leaf.undrawn() for leaf in self.blend.leaves()), ())

    def transformed(self, matrix: np.ndarray) -> "Texture":
        """This texture moved by the 4x4 object-space transform ``matrix``: its patterns
        and normals move, in every layer (a plain colour is the same everywhere, so
        POV-Ray drops the transforms of a plain pigment); a texture pattern moves its
        pattern, and the textures it mixes, evaluated in its space, with it."""
        if self.blend is not None:
            return replace(self, blend=self.blend.transformed(matrix))
        if self.below:
            return replace(replace(self, below=()).transformed(matrix),
                           below=tuple(layer.transformed(matrix) for layer in self.below))
        texture = self
        if isinstance(texture.pigment, PatternPigment):
            texture = replace(texture, pigment=texture.pigment.transformed(matrix))
        if texture.normal is not None:
            texture = replace(texture, normal=texture.normal.transformed(matrix))
        return texture

    def blended(self) -> tuple["Texture", ...]:
        """The textures a texture pattern mixes, in the order of ``blend.leaves()``, each
        moved from the pattern space it is evaluated in to world space (empty for a
        texture that is no texture pattern)."""
        if self.blend is None:
            return ()

        def world(pattern: PatternPigment, outer: np.ndarray) -> list["Texture"]:
            space = pattern.to_pattern @ outer  # world -> this pattern's space
            found = []
            for _, entry in pattern.entries:
                found.extend(world(entry, space) if isinstance(entry, PatternPigment)
                             else [entry.transformed(np.linalg.inv(space))])
            return found
        return tuple(world(self.blend, np.eye(4)))


#: A shape parameter: a float, a ``(3,)`` vector or a flag (a cylinder's ``open``).
ShapeParam = float | bool | np.ndarray


@dataclass(frozen=True)
class ShapeSpec:
    """A primitive's shape in object space: its keyword and its parameters.

    ``kind`` is the shape's keyword (``"sphere"``), ``params`` its arguments by
    name (``{"center": <(3,) array>, "radius": 1.2}``), evaluated and checked by
    the evaluator's entry for that shape; the renderer's class registered under
    ``kind`` reads them.  One generic type, so that a new shape changes
    nothing here (docs/design.md, "Adding a shape").
    """

    kind: str
    params: Mapping[str, ShapeParam]

    def __getitem__(self, name: str) -> ShapeParam:
        return self.params[name]


#: ``fade_power`` from which an interior's fade is exponential (ComputeLightedTexture).
EXPONENTIAL_FADE_POWER = 1000.0


@dataclass(frozen=True)
class Interior:
    """An object's ``interior``: its index of refraction and the fade of light
    travelling inside it, with POV-Ray's defaults (``source/backend/interior``).
    ``fade_distance`` 0 means no fade; ``fade_power`` 1000 or more is exponential;
    ``fade_color`` is the rgb the fade tends to far inside (None: black)."""

    ior: float = 1.0
    fade_distance: float = 0.0
    fade_power: float = 0.0
    fade_color: Color | None = None


@dataclass(frozen=True, eq=False)
class Solid:
    """The inside of one primitive, as CSG tests it (POV-Ray's ``Inside``):
    its shape, object-to-world ``transform`` and ``inverse`` flag."""

    shape: ShapeSpec
    transform: np.ndarray
    inverted: bool = False


@dataclass(frozen=True)
class AllOf:
    """Inside every region (an intersection; the clip objects of ``clipped_by``)."""

    regions: tuple[Region, ...]


@dataclass(frozen=True)
class AnyOf:
    """Inside at least one region (a union or a merge)."""

    regions: tuple[Region, ...]


@dataclass(frozen=True)
class NoneOf:
    """Inside none of the regions (where a merge keeps a child's surface)."""

    regions: tuple[Region, ...]


#: A region of space built from primitives' insides: where CSG keeps a surface.
Region = Solid | AllOf | AnyOf | NoneOf


@dataclass(frozen=True, eq=False)
class RayBound:
    """One ``bounded_by`` object, as POV-Ray uses it (``Ray_In_Bound``): a ray
    that neither hits one of its ``surfaces`` nor starts ``inside`` it sees
    nothing of the object it bounds."""

    surfaces: tuple[Object, ...]
    inside: Region


#: The object flags that hide an object from kinds of rays (POV-Ray's Test_Ray_Flags):
#: ``no_image`` from the rays with no reflection on their way, ``no_reflection`` from
#: those with one.  A group passes them to its children (Post_Process).
RAY_FLAGS = ("no_image", "no_reflection")


@dataclass
class Object:
    """One primitive in world space: its shape in object space, the composed
    object-to-world ``transform`` (4x4, column vectors: ``p_world = T @ [p, 1]``)
    and its texture (inherited from enclosing unions where it had none)."""

    shape: ShapeSpec
    transform: np.ndarray
    texture: Texture
    span: Span | None = None
    features: tuple[Feature, ...] = ()  # its modifiers that ddrc does not draw yet
    casts_shadow: bool = True  # False for ``no_shadow``
    #: where the surface is kept (CSG, ``clipped_by``), or None: kept everywhere
    clip: Region | None = None
    #: the ``bounded_by`` objects of it and of the groups around it
    bounds: tuple[RayBound, ...] = ()
    #: None: POV-Ray's default interior, the object's own; objects of one union
    #: that has an interior share that one (the same instance)
    interior: Interior | None = None
    hollow: bool = False  # fog reaches inside it (``hollow``)
    #: the texture of its inside faces (``interior_texture``): a ray that meets the
    #: surface from inside sees it, and a shadow ray that leaves through it
    interior_texture: Texture | None = None
    #: ``no_image``, ``no_reflection`` (its groups' too), ``double_illuminate``
    flags: frozenset[str] = frozenset()
    #: ``inverse`` (its own and its groups'): the inside is in ``clip`` and its
    #: regions; this says only that POV-Ray's ``trace`` turns the normal round
    inverted: bool = False


class NotIntersected(Exception):
    """A :class:`Geometry` cannot intersect a shape: ``what`` names it ("the object
    'julia_fractal'")."""

    def __init__(self, what: str):
        super().__init__(what)
        self.what = what


class Geometry(Protocol):
    """What the front end asks of a renderer while a scene is read: POV-Ray's
    ``trace(Object, Start, Direction)`` and ``inside(Object, Point)`` are evaluated as
    the scene is parsed (``ddrlang.parse(..., geometry=...)``), and so are the
    functions its expressions call, which may read noise, pigments and patterns.  The object is given as
    the scene would hold it: its :class:`Object` records (CSG flattened, each with its
    clip region and ``bounded_by``) for ``trace``, its inside as a :data:`Region` for
    ``inside``."""

    def trace(self, objects: tuple[Object, ...], start: np.ndarray,
              direction: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """(point, unit normal) where the ray ``start + t * direction`` (``direction``
        unit) first meets the objects' kept surfaces at ``t >= 1e-4`` (POV-Ray's
        MIN_ISECT_DEPTH), the normal the surface's own (not turned towards the ray;
        turned round for an inverted solid, as Parse_Trace does); None for a miss.
        :class:`NotIntersected` for a shape it cannot intersect."""

    def inside(self, region: Region, point: np.ndarray) -> bool:
        """Whether ``point`` lies in ``region``, by each shape's POV-Ray Inside test."""

    def function_internals(self, number_of_waves: int, noise_generator: int) -> Mapping:
        """The internal functions a function called in the scene's expressions may
        need of the renderer (POV-Ray's noise, the colours of pigments, the values of
        patterns), as :meth:`Function.evaluate` takes them, in a scene of those
        ``global_settings``."""


#: The camera kinds ddrc draws (POV-Ray's camera types).
CAMERA_KINDS = ("perspective", "orthographic", "fisheye", "ultra_wide_angle", "omnimax",
                "panoramic", "cylinder 1", "cylinder 2", "cylinder 3", "cylinder 4", "spherical",
                "mesh")


@dataclass(frozen=True)
class Camera:
    """A camera, its basis already computed as POV-Ray does (``look_at``, ``angle``,
    ``sky``, transforms): for the perspective camera a pixel's ray is
    ``normalize(direction + x0 * right + y0 * up)`` from ``location``; the other
    kinds (renderer.camera) map the pixel to a ray in the same basis, ``angle`` (in
    degrees, POV-Ray's 90 by default) the field of view of those that have one (the
    spherical camera's horizontal one, 360 by default, and ``vertical_angle``)."""

    location: np.ndarray
    direction: np.ndarray
    right: np.ndarray
    up: np.ndarray
    kind: str = "perspective"
    angle: float = 90.0
    vertical_angle: float = 180.0
    #: a perspective camera's ``normal { }``: it bends each ray's direction as a
    #: surface normal, the pattern evaluated at the ray's ``(x0, y0, 0)``
    normal: "Normal | None" = None
    #: a ``mesh_camera``'s meshes (kind "mesh"): each one's triangles' corners (T,3,3)
    #: in object space, as POV-Ray keeps them (single precision), and its transform
    meshes: tuple = ()
    #: a mesh camera's rays per pixel: pixel ``p``'s k-th ray leaves mesh k's face ``p``
    rays_per_pixel: int = 1


@dataclass(frozen=True)
class AreaLight:
    """The grid of an ``area_light``: ``size1 x size2`` points spread over ``axis1``
    and ``axis2`` around the light's position (unjittered), ``circular`` and
    ``orient`` as POV-Ray 3.7 reads them, ``adaptive`` the depth to which the grid
    is subdivided whatever the samples show (POV-Ray's 100 when not given)."""

    axis1: np.ndarray
    axis2: np.ndarray
    size1: int
    size2: int
    circular: bool = False
    orient: bool = False
    adaptive: int = 100


@dataclass(frozen=True)
class Light:
    """A light source as POV-Ray 3.7 keeps it (``LightSource``): ``kind`` "point",
    "spot" or "cylinder"; ``direction`` the unit vector from the position to
    ``point_at``; ``radius`` and ``falloff`` are cosines of the cone's half-angles
    for a spotlight, distances from the axis for a cylinder; ``tightness`` is
    POV-Ray's ``Coeff``.  ``parallel`` lights shine along ``-direction``."""

    position: np.ndarray
    color: Color
    fade_distance: float = 0.0
    fade_power: float = 0.0
    shadowless: bool = False
    kind: str = "point"
    parallel: bool = False
    point_at: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    direction: np.ndarray = field(default_factory=lambda: np.zeros(3))
    radius: float = 0.0
    falloff: float = 0.0
    tightness: float = 0.0
    area: AreaLight | None = None
    span: Span | None = None  # where it is written
    #: ``projected_through``: the objects the light shines through only (none: ())
    projected_through: tuple = ()
    #: ``media_attenuation`` (with ``media_interaction``): fog dims the light on its way
    fogged: bool = False


@dataclass(frozen=True)
class SkySphere:
    """A ``sky_sphere``: what a ray that hits nothing sees, its pigments evaluated at
    the ray's direction (a pattern's ``to_pattern`` includes the sky's own
    transforms), in the order written: the last is on top, and the background shows
    where they let it through (renderer.sky).  ``legacy``: the scene's language
    version is below 3.7 (or it has no ``#version``), under which POV-Ray composes
    transparent layers as 3.6 did."""

    pigments: tuple[Pigment, ...]
    emission: Color
    legacy: bool = False


@dataclass(frozen=True)
class Fog:
    """A ``fog``: its colour (filter and transmit included), the distance at which it
    lets through ``1/e`` of the light, and for ground fog (``fog_type 2``) the height
    ``offset`` below which it is dense, the height ``alt`` over which it thins, and
    the unit ``up`` direction of heights.  ``turbulence`` (a vector, None for none)
    thins the fog by POV-Ray's turbulence (``octaves``, ``omega``, ``lambda_``) at
    each ray's middle, at most by ``turb_depth``."""

    color: Color
    distance: float
    ground: bool = False
    offset: float = 0.0
    alt: float = 0.0
    up: np.ndarray = field(default_factory=lambda: np.array([0.0, 1.0, 0.0]))
    turbulence: np.ndarray | None = None
    octaves: int = 6
    omega: float = 0.5
    lambda_: float = 2.0
    turb_depth: float = 0.5


@dataclass(frozen=True)
class Gamma:
    """How POV-Ray turns a pixel's shaded value ``v`` into the linear light it writes
    (docs/povray-shading.md, "Gamma"), per channel.

    ``"power"``: ``max(v, 0) ** exponent`` (``assumed_gamma exponent``; 1 is linear
    light, the value as shaded).  ``"srgb"``: the sRGB decoding of ``v`` (a scene
    POV-Ray renders with gamma correction off: no ``assumed_gamma`` and a
    language version below 3.7).  ``reason`` says which rule gave it, for reports.
    """

    curve: str = "power"
    exponent: float = 1.0
    reason: str = "assumed_gamma 1"

    @property
    def is_linear(self) -> bool:
        """The shaded value is the linear light (no transfer)."""
        return self.curve == "power" and self.exponent == 1.0


@dataclass(frozen=True)
class Settings:
    """``global_settings`` with POV-Ray's defaults."""

    ambient_light: Color = Color()  # the parser sets rgb 1 (a constant symbol)
    max_trace_level: int = 5
    adc_bailout: float = 1.0 / 255.0
    gamma: Gamma = Gamma()
    number_of_waves: int = 10  # the wave sources of ripples and waves
    noise_generator: int = 2  # of the patterns and fogs that name none of their own
    irid_wavelength: tuple[float, float, float] = (0.70, 0.52, 0.48)
    #: the unit colours red, green and blue as constants, by which the renderer splits
    #: an iridescent light term, or an exponential fade to a colour, into its channels
    #: (empty when no finish has irid and no interior a fade_color)
    channels: tuple[Color, ...] = ()


@dataclass(frozen=True)
class Rainbow:
    """A ``rainbow`` (Parse_Rainbow): its colour map as a pigment over ``gradient x``,
    looked up at ``(index, 0, 0)``; ``angle`` (less half the width) and ``width`` in
    radians; the ``antisolar`` direction and the ``up`` and ``right`` unit vectors
    perpendicular to it; half the arc angle and the falloff angle in radians, and
    the width of the falloff between them."""

    pigment: PatternPigment
    angle: float
    width: float
    distance: float
    antisolar: np.ndarray
    up: np.ndarray
    right: np.ndarray
    arc_angle: float
    falloff_angle: float
    falloff_width: float


@dataclass
class Scene:
    """An evaluated scene and its colour symbol table."""

    camera: Camera
    lights: list[Light]
    objects: list[Object]
    background: Color
    settings: Settings
    symbols: list[ColorSymbol]  # indexed by ColorSymbol.id
    colors: dict[str, ColorSymbol]  # declared colour variables by name
    working_space: str = "srgb"
    sky: SkySphere | None = None  # hides the background where it is given
    width: int = 320
    height: int = 240
    filename: str = "<string>"
    #: What the scene has that ddrc does not draw yet, outside its objects (radiosity,
    #: fog, a camera of another kind)
    features: list[Feature] = field(default_factory=list)
    #: The fogs, in reading order
    fogs: list[Fog] = field(default_factory=list)
    #: The rainbows, in reading order
    rainbows: list[Rainbow] = field(default_factory=list)
    #: The text of every file read, by name (for messages about a place in one)
    sources: dict[str, str] = field(default_factory=dict)
    #: What include files declare, in reading order (ddrlang.included.IncludedDeclaration):
    #: the rewrite declares again what a changed colour of theirs was computed into
    included_declarations: list = field(default_factory=list)
    #: Messages about things POV-Ray accepts but that are probably mistakes
    #: (``scale 0``, a missing ``#version 3.7``), as ``file:line:column: text``.
    warnings: list[str] = field(default_factory=list)

    def symbol_values(self) -> np.ndarray:
        """``(len(symbols), 3)`` array of the symbols' current values."""
        if not self.symbols:
            return np.zeros((0, 3))
        return np.array([s.value for s in self.symbols], dtype=np.float64)


@contextlib.contextmanager
def collector_paused():
    """Python's cyclic garbage collector paused (as it was after) while a scene is read
    or a render sets up: both make objects by the hundred thousand (tokens, tree nodes,
    the lists and tuples of a scene's columns) that hold no cycles, and each collection
    they set off would walk them again as they accumulate.  When it resumes, what was
    made meanwhile joins the oldest generation (a freeze and an unfreeze move the lists
    without walking them): the first allocation after would otherwise walk all of it at
    once, as the youngest generation."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.freeze()
            gc.unfreeze()
            gc.enable()
