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
from dataclasses import replace
from pathlib import Path

import numpy as np
from lark import Token, Tree

from ddrlang import transforms
from ddrlang.camera import CameraError, camera_basis
from ddrlang.errors import DdrNameError, DdrValueError
from ddrlang.evaluate_expressions import first_token, number_text, position
from ddrlang.evaluate_objects import OBJECT_KINDS, ObjectEvaluator, lights_of
from ddrlang.evaluate_textures import is_reference
from ddrlang.included import declaration_of
from ddrlang.expressions import (CameraValue, ColorValue, MaterialValue, OtherValue,
                                 PigmentValue, SkyValue, TransformValue)
from ddrlang.functions import RandomStream
from ddrlang.limits import AMOUNT_LIMIT, REFLECTION_PRODUCT_LIMIT
from ddrlang.scene import (EPSILON, Camera, Color, ColorSymbol, Feature, Fog, Gamma,
                           Geometry, Light, Object, Pattern, PatternPigment, Rainbow, Scene,
                           Settings, SkySphere, Span, pigment_leaves)


_IDENTITY4 = np.eye(4)



#: The items of a fog's turbulence (POV-Ray's Parse_Fog).
_FOG_TURBULENCE = frozenset({"turbulence", "octaves", "omega", "lambda", "turb_depth"})
#: The most wave sources ddrc sums (each costs a pass over the points).
MAX_WAVES = 10000
#: global_settings items that change nothing ddrc draws.
_NO_EFFECT_SETTINGS = frozenset({"charset", "hf_gray_16", "max_intersections", "mm_per_unit"})


class Evaluator(ObjectEvaluator):
    def __init__(self, source, width: int, height: int, vary_literals: bool = False,
                 geometry: Geometry | None = None):
        super().__init__(source, width, height)
        self.geometry = geometry  # trace, inside and the renderer's functions (None: none)
        self.vary_literals = vary_literals
        self.declared_any = False
        self.included_declarations: list = []  # ddrlang.included.IncludedDeclaration
        self.statements = 0
        self.features: list = []  # ddrlang.scene.Feature: what is not drawn yet
        self.assumed_gamma = None  # (value, where) from global_settings
        self.objects: list[Object] = []
        self.lights: list[Light] = []
        self.background = Color()
        self.sky: SkyValue | None = None
        self.camera: Camera | None = None
        self.camera_line = 0
        self.version_seen = False
        self.version_set = False  # a #version ran, in the scene or an include file
        self._statement = {
            "global_settings": self.global_settings,
            "camera": self.camera_statement,
            "light_source": self.light_source,
            "declared_light": self.light_source,
            "background": self.background_statement,
            "sky_sphere": self.sky_statement,
            "fog": self.fog_statement,
            "rainbow": self.rainbow_statement,
            "default_statement": lambda node: self.set_default(node.children[0]),
        }
        self.fogs: list[Fog] = []
        self.rainbows: list[Rainbow] = []

    # ---- the scene ----------------------------------------------------------
    def statement(self, node: Tree) -> None:
        """Carry out one top-level statement, as soon as it is read (the directives
        after it have not happened yet: a #default applies to what follows it)."""
        self.statements += 1
        handler = self._statement.get(node.data)
        if handler is not None:
            handler(node)
        elif node.data == "other_block" and str(node.children[0]) not in OBJECT_KINDS:
            self.features.append(self.other_feature(node))  # fog, sky_sphere, media ...
        else:
            obj = self.object(node)
            self.objects.extend(self.flatten(obj, None))
            self.lights.extend(map(self.placed_light, lights_of(obj)))

    def scene(self) -> Scene:
        """The Scene of the statements read."""
        ambient = self.settings.get("ambient_light")
        if ambient is None:
            ambient = Color(((1.0, self.constant((1.0, 1.0, 1.0))),))
        settings = Settings(ambient_light=ambient,
                            max_trace_level=self.settings.get("max_trace_level", 5),
                            adc_bailout=self.settings.get("adc_bailout", 1.0 / 255.0),
                            **self.pattern_settings_now(),
                            gamma=self.gamma(),
                            irid_wavelength=self.settings.get("irid_wavelength",
                                                              Settings.irid_wavelength),
                            channels=self.unit_colours()
                            if self.iridescent or self.fades_to_colour else ())
        self.check_reflections(settings.max_trace_level)
        camera = self.camera if self.camera is not None else camera_basis()
        scene = Scene(camera=camera, lights=self.lights, objects=self.objects,
                      background=self.background, sky=self.sky_sphere(),
                      settings=settings, symbols=self.symbols,
                      colors=self.colors, width=self.width, height=self.height,
                      filename=self.filename, warnings=self.warnings,
                      features=self.features, fogs=self.fogs, rainbows=self.rainbows,
                      included_declarations=self.included_declarations,
                      sources={f.name: f.text for f in self.stream.files}
                      if self.stream is not None else {self.filename: self.source.text})
        self.assign_roles(scene)
        return scene

    def gamma(self) -> Gamma:
        """POV-Ray 3.7's rule for the light it writes (docs/povray-shading.md, "Gamma"):
        the first ``assumed_gamma`` G decodes every channel as ``v ** G``; without one,
        a scene whose language version at the end is 3.7 or later is linear, and one
        that never ran a ``#version`` (in it or in an include file) or ended below 3.7
        has gamma correction off: its values are decoded as sRGB (POV-Ray's default
        ``Display_Gamma``)."""
        if self.assumed_gamma is not None:
            exponent = self.assumed_gamma[0]
            return Gamma("power", exponent, f"assumed_gamma {number_text(exponent)}")
        if not self.before_3_7():
            return Gamma("power", 1.0, f"#version {number_text(self.version)} without "
                                       "assumed_gamma")
        version = f"#version {number_text(self.version)}" if self.version_set else "no #version"
        return Gamma("srgb", 1.0, f"{version} and no assumed_gamma: gamma correction off")

    def before_3_7(self) -> bool:
        """Whether POV-Ray 3.7 treats the scene as an older one where the two differ
        (its EffectiveLanguageVersion): the language version at the end is below 3.7,
        or no ``#version`` ran (in it or in an include file)."""
        return not (self.version_set and self.version >= 3.7)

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
            for layer in texture.layers():
                for leaf in pigment_leaves(layer.pigment):
                    mark(leaf, "pigment")
                mark(layer.finish.ambient, "finish")
                mark(layer.finish.reflection, "finish")
                mark(layer.finish.emission, "emission")
        for light in scene.lights:
            mark(light.color, "light")
        mark(scene.background, "background")
        if scene.sky is not None:
            for leaf in [*(leaf for pigment in scene.sky.pigments
                           for leaf in pigment_leaves(pigment)), scene.sky.emission]:
                mark(leaf, "background")
        for fog in scene.fogs:
            mark(fog.color, "fog")
        for rainbow in scene.rainbows:
            for leaf in rainbow.pigment.leaves():
                mark(leaf, "background")
        mark(scene.settings.ambient_light, "ambient_light")

    # ---- directives (the token stream calls these as it reads them) -------------
    def assign_element(self, element: Tree, value) -> None:
        """``#declare A[i] = value``: the element takes the value (of the elements' type)."""
        array, offset, _ = self.element_place(element)
        self.set_element(array, offset, value, element)

    def defined_element(self, name_token: Token, indices: Tree) -> bool:
        """``#ifdef (A[i])``: whether that element has a value (an index out of range
        is an error, as in POV-Ray)."""
        return self.defined(Tree("defined", [None, None, Tree("element",
                                                              [name_token, *indices.children])]))

    def needs_semicolon(self, value) -> bool:
        """POV-Ray ends a float, vector or colour #declare with ';' (objects need none);
        a random stream is a float there (the stream's number)."""
        return isinstance(value, (float, tuple, ColorValue, RandomStream))

    def declare(self, name_token: Token, node, local: bool = False):
        """The value ``#declare NAME = node`` (or ``#local``) binds.  A colour that is
        one literal (times a float) is a colour variable of its own: a declaration of
        a name declared before is a new variable, named by its place.  An array is
        copied unless it is a new one (``#declare B = A`` copies A, as POV-Ray does)."""
        self.declared_any = True
        value = self.element_value(node)
        variable = None
        if isinstance(value, ColorValue):
            single = value.single_literal
            if single is not None and single[0] != 0.0 and single[1].span is not None:
                value = self._colour_variable(name_token, value, single, node)
                variable = next(reversed(self.colors))
            else:
                value = ColorValue(self.resolve(value, node).terms)
        record = declaration_of(self, name_token, value, variable, local)
        if record is not None:  # what the rewrite needs to re-declare it (ddrlang.included)
            self.included_declarations.append(record)
        return value

    def _colour_variable(self, name_token: Token, value, single, node) -> ColorValue:
        multiplier, literal = single
        self.check_color_size(max(abs(c * multiplier) for c in literal.value), node)
        sid = len(self.symbols)
        name = str(name_token)
        if name in self.colors:
            source = name_token.source
            place = (f"line {name_token.line}" if source is self.source
                     else f"{Path(source.name).name}:{name_token.line}")
            name = f"{name} ({place})"
        include = name_token.source.outermost_include if name_token.source else None
        symbol = ColorSymbol(id=sid, value=np.array(literal.value) * multiplier,
                             name=name, declared=True, literal=literal.span,
                             multiplier=multiplier, scalar_literal=literal.scalar,
                             included_by=self.span_of_token(include) if include else None,
                             identifier=str(name_token),
                             filter_transmit=tuple(multiplier * x
                                                   for x in literal.filter_transmit))
        self.symbols.append(symbol)
        self.magnitudes.append(float(np.max(np.abs(symbol.value))))
        self.colors[symbol.name] = symbol
        return ColorValue(((1.0, sid),))

    def value_of(self, node):
        """Any value a #declare or a macro argument may hold."""
        kind = getattr(node, "data", None)
        if kind in ("pigment", "other_pigment"):
            return self.pigment(node)
        if kind in ("color_map", "pigment_map"):
            return self.blend_map(node)
        if kind == "normal":
            return self.normal(node)
        if kind == "slope_map":
            return self.slope_map(node)
        if kind == "normal_map":
            return self.normal_map(node)
        if kind == "texture_map":
            return self.texture_map(node)
        if kind == "material":
            return self.material(node, MaterialValue(None, None, None))
        if kind == "transform":
            return TransformValue(self.transform(node))
        if kind == "sky_sphere":
            return self.sky_value(node)
        if kind == "camera":
            return self.camera_value(node)
        if kind == "light_source":
            return self.light_object(node)
        if kind == "layered_texture":
            texture = None
            for layer in node.children:
                texture = self.layered(self.texture(layer), texture, layer)
            return texture
        if kind == "other_block" and node.children[0].bound is not None:
            return self.function_of(node.children[0])  # a function's tokens, held
        if kind == "other_block" and str(node.children[0]) not in OBJECT_KINDS:
            return OtherValue(self.other_feature(node))
        if kind == "finish":  # Parse_Declare: from the #default texture's finish
            return self.finish(node, self.default_texture.finish)
        if kind == "interior":
            return self.interior(node)
        if kind == "texture":
            return self.texture(node)
        if kind in self._object:
            return self.object(node)
        return self.expr(node)

    def set_assumed_gamma(self, node) -> None:
        """The first ``assumed_gamma`` holds; POV-Ray ignores later ones (with a warning)."""
        value = self.float_of(node)
        if not value > 0.0:
            raise self.error(DdrValueError, f"assumed_gamma must be positive, not "
                             f"{number_text(value)}", node)
        if self.assumed_gamma is not None:
            first = self.assumed_gamma[1]
            self.warn(f"assumed_gamma is already {number_text(self.assumed_gamma[0])} (line "
                      f"{position(first)[0]}): POV-Ray ignores this one", node)
            return
        self.assumed_gamma = (value, node)

    def set_version(self, node) -> None:
        value = self.float_of(node)
        if not 3.0 <= value < 4.0:
            raise self.error(DdrValueError, f"ddrc reads POV-Ray 3 scenes: #version "
                             f"{number_text(value)} is not one", node)
        in_scene_file = getattr(first_token(node), "source", self.source) is self.source
        self.version = value
        self.version_set = True
        if in_scene_file:
            self.version_seen = True

    def read_include(self, path, where) -> str:
        """An include file's text: UTF-8, or else Latin-1 (as older include files are)."""
        try:
            data = Path(path).read_bytes()
        except OSError as err:
            raise self.error(DdrNameError, f"cannot read the include file '{path}': "
                             f"{(err.strerror or str(err)).lower()}", where) from None
        try:
            return data.decode("utf-8")
        except UnicodeDecodeError:
            return data.decode("latin-1")

    def find_font(self, name: str, where) -> Path:
        """The font file ``name`` as POV-Ray finds it: in the scene's folder, then on
        the library path (``--library-path``), as written or with ``.ttf`` added,
        or a DdrNameError at ``where``."""
        folders = [self.source.path.parent if self.source.path is not None else Path.cwd()]
        folders += self.stream.search_path if self.stream is not None else []
        for folder in folders:
            for candidate in (folder / name, folder / f"{name}.ttf"):
                if candidate.is_file():
                    return candidate
        raise self.error(DdrNameError, f"cannot find the font file '{name}' (looked in "
                         f"{', '.join(map(str, folders))}; add folders with --library-path)",
                         where)

    def span_of_token(self, token) -> Span:
        return Span(token.source.name, token.line, token.column, token.end_line,
                    token.end_column, token.start_pos, token.end_pos)

    def global_settings(self, node: Tree) -> None:
        for item in node.children:
            if item.data == "other_item":
                word = str(first_token(item))
                if word == "number_of_waves" and len(item.children) == 2:
                    self.settings[word] = self.wave_count(item.children[1])
                elif word == "noise_generator" and len(item.children) == 2:
                    self.settings[word] = self.noise_generator(item.children[1])
                elif word == "irid_wavelength" and len(item.children) == 2:
                    wavelength = self.color_of(item.children[1], promote=True)
                    self.settings[word] = tuple(float(c) for c in wavelength.value(self.symbols))
                elif word not in _NO_EFFECT_SETTINGS:
                    self.features.append(self.other_feature(item))
                continue
            key, value_node = item.children
            key = str(key)
            if key == "assumed_gamma":
                self.set_assumed_gamma(value_node)
            elif key == "ambient_light":
                self.settings["ambient_light"] = self.color_of(value_node, promote=True)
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

    def wave_count(self, node) -> int:
        """``number_of_waves``: how many wave sources ripples and waves sum (POV-Ray
        keeps the whole part; at least 1)."""
        count = self.float_of(node)
        if not 1 <= count <= MAX_WAVES:
            raise self.error(DdrValueError, f"number_of_waves must be from 1 to {MAX_WAVES}, "
                             f"not {number_text(count)}", node)
        return int(count)

    def unit_colours(self) -> tuple[Color, Color, Color]:
        """Red, green and blue as constant colours."""
        return tuple(Color(((1.0, self.constant(unit)),))
                     for unit in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)))

    def noise_generator(self, node) -> int:
        """global_settings' ``noise_generator``: 1, 2 or 3 (POV-Ray keeps the whole part)."""
        generator = self.float_of(node)
        if not 1 <= generator < 4:
            raise self.error(DdrValueError, "noise_generator in global_settings must be 1, 2 "
                             f"or 3, not {number_text(generator)}", node)
        return int(generator)

    def camera_value(self, node: Tree) -> CameraValue:
        """A camera block's items, over those of the declared camera it names first."""
        children = node.children[1:]
        value = CameraValue({}, {"look_at": node})
        if children and isinstance(children[0], Token):
            value = self.declared(children[0], CameraValue, "a camera")
            children = children[1:]
        items, where, features = dict(value.items), dict(value.where), list(value.features)
        for item in children:
            if item.data == "other_item":
                features.append(self.other_feature(item))
                continue
            if item.data == "camera_normal":  # Parse_Tnormal over the camera's own
                normal = self.normal(item.children[0], items.get("normal"))
                items["normal"], where["normal"] = normal.normal, item
                features.extend(normal.features)
                continue
            if item.data == "mesh_camera":
                rays, meshes, missing = self.mesh_camera(item)
                items["mesh_camera"], where["mesh_camera"] = (rays, meshes), item
                features.extend(missing)
                continue
            if item.data == "transform":  # applied after the rest, in order (Camera::Transform)
                items["transform"] = self.transform(item) @ items.get("transform", _IDENTITY4)
                where["transform"] = item
                continue
            key = str(item.children[0])
            if item.data == "camera_kind":
                items["kind"] = key
                if key == "cylinder":
                    number = self.float_of(item.children[1])
                    if number not in (1.0, 2.0, 3.0, 4.0):
                        raise self.error(DdrValueError, f"a cylinder camera is of type 1, 2, 3 "
                                         f"or 4, not {number_text(number)}", item.children[1])
                    items["kind"] = f"cylinder {int(number)}"
                where["kind"] = item
                continue
            value_node = item.children[1]
            if item.data == "camera_angles":  # spherical: horizontal, vertical
                if items.get("kind") != "spherical":
                    raise self.error(DdrValueError, "only a spherical camera has two angles "
                                     "(and 'spherical' comes first)", item)
                items["angle"] = self.float_of(value_node)
                items["vertical_angle"] = self.float_of(item.children[2])
            elif key == "angle":
                items[key] = self.float_of(value_node)
                if items.get("kind") == "spherical":  # POV-Ray's vertical default: half
                    items["vertical_angle"] = items[key] / 2.0
            else:
                items[key] = self.point_of(value_node, f"the camera's {key}")
            where[key] = item
        return CameraValue(items, where, tuple(features))

    def mesh_camera(self, node: Tree) -> tuple[int, tuple, list]:
        """``mesh_camera { RAYS, DISTRIBUTION [, LONGEST] MESHES... [smooth] }`` as
        Parse_Mesh_Camera reads it: (rays per pixel, the mesh objects, what ddrc does
        not draw of it).  ddrc draws distribution 0 (pixel p's k-th ray leaves face p
        of mesh k) with no longest ray."""
        _, rays_node, distribution_node, *rest = node.children
        rays, distribution = (int(self.length_of(n, what, AMOUNT_LIMIT))
                              for n, what in ((rays_node, "the rays per pixel"),
                                              (distribution_node, "the distribution")))
        meshes = [child for child in rest if isinstance(child, Tree) and child.data == "mesh"]
        longest = rest[0] if rest and rest[0] is not meshes[0] else None
        if rays <= 0:
            raise self.error(DdrValueError, "a mesh_camera's rays per pixel may not be 0 "
                             "(as in POV-Ray)", rays_node)
        if not 0 <= distribution <= 3:
            raise self.error(DdrValueError, "a mesh_camera's distribution is 0, 1, 2 or 3",
                             distribution_node)
        if rest[-1] is not meshes[-1] and distribution != 3:  # `smooth`
            raise self.error(DdrValueError, "smooth can only be used with distribution "
                             "method #3 (as in POV-Ray)", rest[-1])
        if distribution == 0 and rays > len(meshes):
            raise self.error(DdrValueError, "rays per pixel must be at most the number of "
                             "meshes for distribution method #0 (as in POV-Ray)", rays_node)
        features = []
        if distribution != 0:
            features.append(self.feature(f"mesh_camera distribution {distribution}", node))
        if longest is not None and self.float_of(longest) != 0.0:
            features.append(self.feature("a mesh_camera's longest ray", longest))
        return rays, tuple(self.object(mesh) for mesh in meshes), features

    def camera_statement(self, node: Tree) -> None:
        value = self.camera_value(node)
        self.features.extend(value.features)
        if "normal" in value.items and value.items.get("kind", "perspective") != "perspective":
            self.features.append(self.feature(f"a normal on a {value.items['kind']} camera",
                                              value.where["normal"]))
        warnings = []
        items = dict(value.items)
        mesh_camera = items.pop("mesh_camera", None)
        try:
            self.camera = camera_basis(**items, warnings=warnings)
            if mesh_camera is not None:
                self.camera = replace(self.camera, kind="mesh",
                                      rays_per_pixel=mesh_camera[0],
                                      meshes=tuple(_camera_mesh(mesh)
                                                   for mesh in mesh_camera[1]))
            for message, item in warnings:
                self.warn(message, value.where.get(item, node))
        except CameraError as err:
            if not value.features:  # a camera ddrc does not draw need not be a perspective one
                raise self.error(DdrValueError, err.message,
                                 value.where.get(err.item, node)) from None
            self.camera = camera_basis()
        self.camera_line = node.children[0].line

    def light_source(self, node: Tree) -> None:
        """``light_source { ... }`` (or of a declared one): its light and its
        ``looks_like`` object."""
        light = self.light_object(node)
        self.lights.extend(map(self.placed_light, light.lights))
        self.objects.extend(self.flatten(light, None))

    def background_statement(self, node: Tree) -> None:
        self.background = self.color_of(node.children[0])

    def sky_statement(self, node: Tree) -> None:
        """``sky_sphere { ... }``: the sky the scene has (a later one replaces it)."""
        self.sky = self.sky_value(node)
        self.features.extend(self.sky.features)

    def sky_value(self, node: Tree) -> SkyValue:
        """A sky_sphere block: from a declared one, its pigments, emission and
        transforms in order (POV-Ray's Parse_Skysphere)."""
        items = node.children[1:]
        sky = SkyValue((), None, transforms.IDENTITY)
        if items and is_reference(items[0]):
            sky = self.declared(items[0], SkyValue, "a sky_sphere")
            items = items[1:]
        for item in items:
            first = item.children[0]
            if item.data == "other_item":
                sky = replace(sky, features=sky.features + (self.other_feature(item),))
            elif isinstance(first, Tree):  # a pigment
                pigment = self.pigment(first)
                sky = replace(sky, pigments=sky.pigments + (pigment.pigment,),
                              features=sky.features + pigment.features)
            elif first.type == "EMISSION":
                sky = replace(sky, emission=self.color_of(item.children[1]))
            else:
                sky = replace(sky, transform=self.transform(item) @ sky.transform)
        if not sky.pigments:
            raise self.error(DdrValueError, "a sky_sphere needs a pigment (POV-Ray: 'Empty "
                             "sky_sphere statement')", node)
        return sky

    def sky_sphere(self) -> SkySphere | None:
        """The scene's SkySphere: its pigments moved by the sky's transforms."""
        if self.sky is None:
            return None
        pigments = tuple(pigment.transformed(self.sky.transform)
                         if isinstance(pigment, PatternPigment) else pigment
                         for pigment in self.sky.pigments)
        emission = self.sky.emission or Color(((1.0, self.constant((1.0, 1.0, 1.0))),))
        return SkySphere(pigments, emission, self.before_3_7())

    def fog_statement(self, node: Tree) -> None:
        """A ``fog`` block (Parse_Fog): its colour, distance, type and ground fog
        heights; rotate and scale turn its up vector.  A fog of distance 0 is none."""
        items = {"color": Color(), "distance": 0.0, "fog_type": 1.0, "fog_offset": 0.0,
                 "fog_alt": 0.0}
        up = np.array([0.0, 1.0, 0.0])
        turbulence: dict = {}
        for item in node.children[1:]:
            first = item.children[0]
            if item.data == "other_item" and str(first) in _FOG_TURBULENCE:
                turbulence[str(first)] = self.fog_turbulence_item(item)
            elif item.data == "other_item":
                self.features.append(self.other_feature(item))
            elif item.data == "transform":
                if first.type == "TRANSLATE":
                    self.warn("a fog's up vector cannot be translated (POV-Ray ignores it)", item)
                else:
                    up = self.transform(item)[:3, :3] @ up
            elif len(item.children) == 1:  # its colour (a name, rgb ..., color ...)
                items["color"] = self.color_of(first)
            elif first.type == "UP":
                up = np.array(self.point_of(item.children[1], "the fog's up"))
            else:
                key = str(first)
                items[key] = self.length_of(item.children[1], key)
        length = float(np.linalg.norm(up))
        if length < EPSILON:
            raise self.error(DdrValueError, "the fog's up vector has zero length", node)
        ground = items["fog_type"] == 2.0
        if ground and items["fog_alt"] == 0.0:
            raise self.error(DdrValueError, "ground fog (fog_type 2) needs a fog_alt other "
                             "than 0", node)
        if abs(items["distance"]) > EPSILON:  # POV-Ray's ComputeFog skips the others
            turbulent = any(key != "turb_depth" for key in turbulence)
            self.fogs.append(Fog(color=items["color"], distance=items["distance"], ground=ground,
                                 offset=items["fog_offset"], alt=items["fog_alt"],
                                 up=up / length,
                                 turbulence=(turbulence.get("turbulence", np.zeros(3))
                                             if turbulent else None),
                                 octaves=int(turbulence.get("octaves", 6)),
                                 omega=turbulence.get("omega", 0.5),
                                 lambda_=turbulence.get("lambda", 2.0),
                                 turb_depth=turbulence.get("turb_depth", 0.5)))

    def rainbow_statement(self, node: Tree) -> None:
        """A ``rainbow`` block (Parse_Rainbow): its colour map over ``gradient x``, and
        its angles turned into POV-Ray's radians, its direction and up made
        perpendicular unit vectors.  One of width 0, distance 0 or no colour map is
        none (ComputeRainbow skips it); ``jitter`` is random, a feature (left out
        under ``// ddr: ignore jitter``)."""
        items = {"angle": 0.0, "width": 0.0, "distance": 1.0e7, "jitter": 0.0}
        antisolar, up, pigment = np.zeros(3), np.array([0.0, 1.0, 0.0]), None
        angles: dict[str, float] = {}
        for item in node.children[1:]:
            first = item.children[0]
            if isinstance(first, Tree):  # its colour_map
                entries = self.blend_map(first)
                self.features.extend(entries.features)
                pigment = PatternPigment(Pattern("gradient", {"direction": np.array([1.0, 0, 0])}),
                                         entries.entries, span=self.span(first))
                continue
            word = str(first).lower()
            if item.data == "other_item" and word not in ("jitter", "width", "arc_angle",
                                                          "falloff_angle"):
                self.features.append(self.other_feature(item))
            elif len(item.children) != 2:
                raise self.error(DdrValueError, f"'{word}' takes one value", item)
            elif word in ("direction", "up"):
                vector = np.array(self.point_of(item.children[1], f"the rainbow's {word}"))
                antisolar, up = (vector, up) if word == "direction" else (antisolar, vector)
            elif word in ("arc_angle", "falloff_angle"):
                value = self.float_of(item.children[1])
                if not 0.0 <= value <= 360.0:
                    raise self.error(DdrValueError, f"the rainbow's {word} must be from 0 to "
                                     f"360 degrees, not {number_text(value)}", item)
                angles[word] = value * np.pi / 360.0
            else:
                items[word] = self.float_of(item.children[1])
                if word == "jitter" and items[word] > 0.0 and not self.unjittered:
                    self.features.append(self.feature("'jitter'", item))
        # Create_Rainbow's defaults are 180 unconverted: no bound on the angle
        arc = angles.get("arc_angle", 180.0)
        falloff = angles.get("falloff_angle", arc if "arc_angle" in angles else 180.0)
        if arc < falloff:
            raise self.error(DdrValueError, "the rainbow's arc_angle is smaller than its "
                             "falloff_angle", node)
        for name, vector in (("direction", antisolar), ("up", up)):
            if float(vector @ vector) < EPSILON:
                raise self.error(DdrValueError, f"the rainbow's {name} vector is zero", node)
        antisolar, up = antisolar / np.linalg.norm(antisolar), up / np.linalg.norm(up)
        if abs(1.0 - abs(float(up @ antisolar))) < EPSILON:
            raise self.error(DdrValueError, "the rainbow's up and direction vectors are "
                             "co-linear", node)
        right = np.cross(up, antisolar)
        up = np.cross(antisolar, right)
        if pigment is None or items["distance"] == 0.0 or items["width"] == 0.0:
            return
        width = items["width"] * np.pi / 180.0
        self.rainbows.append(Rainbow(
            pigment, (items["angle"] - 0.5 * items["width"]) * np.pi / 180.0, width,
            items["distance"], antisolar, up / np.linalg.norm(up),
            right / np.linalg.norm(right), arc, falloff, arc - falloff))

    def fog_turbulence_item(self, item: Tree):
        """A fog's ``turbulence`` (a vector; a float is the same on each axis),
        ``octaves`` (kept in 1..10), ``omega``, ``lambda`` or ``turb_depth`` (float32,
        as POV-Ray stores it)."""
        word = str(item.children[0])
        if len(item.children) != 2:
            raise self.error(DdrValueError, f"'{word}' takes one value", item)
        value_node = item.children[1]
        if word == "turbulence":
            return np.array(self.point_of(value_node, "the fog's turbulence"))
        value = self.float_of(value_node)
        if word == "octaves":
            return float(min(10, max(1, int(value))))
        return float(np.float32(value)) if word == "turb_depth" else value


def _camera_mesh(mesh) -> tuple[np.ndarray, np.ndarray]:
    """A mesh camera's mesh as POV-Ray keeps it: its corners in single precision, and
    its transform."""
    corners = np.asarray(mesh.shape.params["corners"], dtype=np.float32).astype(np.float64)
    return corners, mesh.transform
