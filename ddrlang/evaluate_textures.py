"""Evaluating pigments, finishes and textures (POV-Ray's defaults in
:class:`~ddrlang.scene.Finish`): a finish block starts from a declared finish or
the object's current one and changes the items it names; a texture block
starts from the default texture."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from lark import Token, Tree

from ddrlang import expressions as ex
from ddrlang import transforms
from ddrlang.errors import DdrTypeError, DdrValueError
from ddrlang.evaluate_expressions import first_token, number_text
from ddrlang.evaluate_functions import FunctionEvaluator
from ddrlang.image_maps import bump_map_pattern, image_map_pattern, material_map_pattern
from ddrlang.expressions import (BlendMapValue, ColorValue, InteriorValue, MaterialValue,
                                 NormalValue, OtherValue, PigmentValue, TransformValue)
from ddrlang.limits import AMOUNT_LIMIT, SMALLEST_SCALE
from ddrlang.scene import (EPSILON, EXPONENTIAL_FADE_POWER, Color, Feature, Finish,
                           Interior, Normal, Pattern, PatternPigment, Pigment, Texture, Warp,
                           pigment_leaves)

DEFAULT_TEXTURE = Texture()
_COLOR_FINISH_ITEMS = ("ambient", "reflection", "emission")
#: What may follow a pigment's colour in a pigment ddrc does not draw yet.
_PIGMENT_OTHER = frozenset({"OBJECT", "FILTER", "TRANSMIT"})
#: Finish items that are powers of a cosine: a negative one is unbounded at grazing light.
_EXPONENTS = ("brilliance", "phong_size", "roughness")


class TextureEvaluator(FunctionEvaluator):
    def __init__(self, *args):
        super().__init__(*args)
        #: (the largest component, where) of every reflection given: a reflection
        #: above 1 compounds over the bounces (ddrlang.evaluate.Evaluator.scene).
        self.reflections: list[tuple[float, object]] = []
        #: what an object without a texture of its own gets (``#default``)
        self.default_texture = DEFAULT_TEXTURE
        #: whether some finish has irid (the scene then names the unit colours)
        self.iridescent = False
        #: an interior has a fade_color (its exponential fade takes the unit colours)
        self.fades_to_colour = False

    def set_default(self, node: Tree) -> None:
        """``#default { pigment {...} finish {...} texture {...} }``: the texture of
        the objects read after it that have none of their own."""
        texture = self.default_texture
        for item in node.children:
            texture = self.texture(item) if item.data == "texture" else self.textured(texture, item)
        self.default_texture = texture

    def layered(self, top: Texture, under: Texture | None, where: Tree) -> Texture:
        """``top`` laid over ``under`` (POV-Ray's Link_Textures; None: nothing under it),
        without the layers under the first one that is opaque everywhere."""
        if under is None or top.blend is not None:  # a texture pattern shows no layer under it
            return top
        if any(layer.blend is not None for layer in under.layers()):
            return replace(top, features=top.features + (self.feature(
                "a texture pattern under a layer", where),))
        layers = []
        for layer in top.layers() + under.layers():
            layers.append(layer)
            if not any(any(leaf.filter_transmit(self.symbols))
                       for leaf in pigment_leaves(layer.pigment)):
                break
        if len(layers) == 1:
            return layers[0]
        if self.version <= 3.1:  # POV-Ray 3.1 and older turn filter into transmit in layers
            layers[0] = replace(layers[0], features=layers[0].features + (self.feature(
                "a layered texture under #version 3.1 or older", where),))
        return replace(layers[0], below=tuple(layers[1:]))

    def textured(self, texture: Texture, item: Tree) -> Texture:
        """``texture`` with a ``pigment``, ``finish`` or other item of it applied (to its
        top layer)."""
        if item.data in _TEXTURE_LISTS:
            raise self.error(DdrValueError, f"'{item.data}' must come first in its texture",
                             item)
        if texture.blend is not None:
            return replace(texture, features=texture.features + (self.feature(
                f"a {item.data} given to a texture pattern", item),))
        if item.data in ("pigment", "other_pigment"):
            pigment = self.pigment(item)
            return replace(texture, pigment=pigment.pigment,
                           features=texture.features + pigment.features)
        if item.data == "normal":
            normal = self.normal(item, texture.normal)
            return replace(texture, normal=normal.normal,
                           features=texture.features + normal.features)
        if item.data == "finish":
            return replace(texture, finish=self.finish(item, texture.finish))
        if item.data == "warp":  # POV-Ray's Parse_Texture: "No matching } in 'texture'"
            raise self.error(DdrValueError, "a plain texture takes no warp: a pigment, a "
                             "normal or a texture pattern does", item)
        return replace(texture, features=texture.features + (self.other_feature(item),))

    def normal(self, node: Tree, base: Normal | None = None) -> NormalValue:
        """A ``normal`` block, read as POV-Ray's Parse_Tnormal reads it: a declared
        normal, else the one it changes (a texture's, or the ``#default`` one),
        then the pattern and its modifiers."""
        return self.normal_body(node.children[1:], node, base)

    def normal_body(self, children: list, node, base: Normal | None = None) -> NormalValue:
        """A normal's declared name, pattern and modifiers (also a normal_map entry's)."""
        items = list(children)
        reading = _NormalReading()
        if items and is_reference(items[0]):
            value = self.declared(items.pop(0), NormalValue, "a normal")
            reading.start_from_normal(value.normal, value.features)
        elif base is not None or self.default_texture.normal is not None:
            reading.start_from_normal(base or self.default_texture.normal, ())
        for item in items:
            self.normal_item(reading, item)
        return reading.normal_value(self, node)

    def normal_item(self, reading: "_NormalReading", item: Tree) -> None:
        """One pattern keyword, bump size, map or modifier of a normal (Parse_Pattern
        with TPat_Type NORMAL_TYPE)."""
        kind = item.data
        if kind == "slope_map":
            reading.slope_map = self.slope_map(item).entries
            reading.normal_map = ()
            return
        if kind == "normal_map":
            blend = self.normal_map(item, reading.kind)
            reading.normal_map, reading.features = blend.entries, reading.features + blend.features
            reading.slope_map = ()
            return
        if kind == "pattern":
            keyword, *arguments = item.children
            word = str(keyword)
            if arguments and isinstance(arguments[-1], Tree) and arguments[-1].data == "bump_size":
                reading.amount = _single(self.float_of(arguments.pop().children[-1]))
            if word in _LISTED:
                self.listed_normals(reading, word, arguments, item)
            else:
                self.pattern_keyword(reading, word, arguments, item)
            return
        if kind == "other_pattern_item":
            word = str(item.children[0])
            arguments = list(item.children[1:])
            if arguments and isinstance(arguments[-1], Tree) and arguments[-1].data == "bump_size":
                reading.amount = _single(self.float_of(arguments.pop().children[-1]))
            if word in FUNCTION_PATTERNS:
                self.pattern_keyword(reading, word, [], item)
                if arguments:
                    reading.amount = _single(self.float_of(arguments[0]))
                return
            if word in ("bump_size", "accuracy"):
                if len(arguments) != 1:
                    raise self.error(DdrValueError, f"'{word}' takes one value", item)
                amount = _single(self.float_of(arguments[0]))
                if word == "accuracy" and amount == 0.0:
                    raise self.error(DdrValueError, "accuracy must not be 0 (it divides the "
                                     "bump size)", arguments[0])
                setattr(reading, "amount" if word == "bump_size" else "accuracy", amount)
                return
            if word == "no_bump_scale":
                reading.scale_bumps = False
                return
            if word == "mandel" and len(arguments) == 2:  # `mandel N BUMP_SIZE`
                self.fractal_item(reading, word, Tree(item.data, item.children[:2]))
                reading.amount = _single(self.float_of(arguments[1]))
                return
            if word == "tiling" and len(arguments) == 2:  # `tiling N BUMP_SIZE`
                self.tiling(reading, arguments[:1], item)
                reading.amount = _single(self.float_of(arguments[1]))
                return
            if word in NOT_DRAWN_PATTERNS or word in _NORMAL_ONLY_NOT_DRAWN:
                reading.kind, reading.params, reading.span = word, {}, self.span(item)
                reading.features += (self.feature(f"the normal pattern '{word}'", item),)
                return
            if word in _QUICK_COLOUR:
                raise self.error(DdrValueError, f"'{word}' belongs in a pigment, not in a "
                                 "normal", item)
        self.pigment_item(reading, item)

    def listed_normals(self, reading: "_NormalReading", word: str, arguments: list,
                       item: Tree) -> None:
        """The normals listed after ``checker``, ``hexagon`` or ``brick``: a normal map
        of entries 0, 1, 2 (Parse_Blend_List); with none listed, the pattern's own
        values bend the normal (its gradient), as POV-Ray draws it."""
        reading.kind, reading.span, reading.frequency = word, self.span(item), 0.0
        reading.params = _brick_params() if word == "brick" else {}
        reading.slope_map = ()
        reading.normal_map = tuple((float(i), self.normal(node).normal)
                                   for i, node in enumerate(arguments))
        count = _LISTED[word][0]
        if reading.normal_map and len(reading.normal_map) < count:
            reading.features += (self.feature(f"'{word}' with fewer than {count} normals", item),)

    def slope_map(self, node: Tree) -> BlendMapValue:
        """``slope_map { [value <height, slope>] ... }`` or a declared one: entries
        ``(value, height, slope)``, the value float32 as POV-Ray stores it."""
        _, *entries = node.children
        if entries and is_reference(entries[0]):
            return self.declared_map(entries[0], "slope_map")
        found = []
        for entry in entries:
            value_node, point_node = [c for c in entry.children if isinstance(c, Tree)
                                      or c.type not in ("LSQB", "RSQB")]
            point = self.expr(point_node)
            if isinstance(point, float):
                point = (point, point)
            if not (isinstance(point, tuple) and len(point) >= 2):
                raise self.error(DdrTypeError, "a slope_map entry needs <height, slope>, found "
                                 f"{ex.type_name(point)}", point_node)
            found.append((self.map_value(value_node), float(point[0]), float(point[1])))
        self.check_map_size(found, node)
        return BlendMapValue("slope_map", tuple(found))

    def normal_map(self, node: Tree, kind: str | None = None) -> BlendMapValue:
        """``normal_map { [value normal-body] ... }`` or a declared one: entries
        ``(value, Normal)``; each entry starts from the ``#default`` normal.  In the
        map of an ``average`` (``kind``) an entry's value may be left out: 1."""
        _, *entries = node.children
        if entries and is_reference(entries[0]):
            return self.declared_map(entries[0], "normal_map")
        found, features = [], ()
        for entry in entries:
            inside = [c for c in entry.children
                      if isinstance(c, Tree) or c.type not in ("LSQB", "RSQB")]
            if entry.data == "unvalued_entry":
                if kind != "average":
                    raise self.error(DdrValueError, "a normal_map entry starts with its "
                                     "value (only average's may leave it out)", entry)
                value_of = 1.0
            else:
                value_node, *inside = inside
                value_of = self.map_value(value_node)
            value = self.normal_body(inside, entry)
            found.append((value_of, value.normal))
            features += value.features
        self.check_map_size(found, node)
        return BlendMapValue("normal_map", tuple(found), features)

    def check_map_size(self, entries: list, node) -> None:
        """POV-Ray's limits of a map: one entry at least, MAX_MAP_ENTRIES at most."""
        if not entries:
            raise self.error(DdrValueError, f"'{first_token(node)}' needs at least one entry",
                             node)
        if len(entries) > MAX_MAP_ENTRIES:
            raise self.error(DdrValueError, f"a map has at most {MAX_MAP_ENTRIES} entries", node)

    def size_of(self, value) -> float:
        """The largest component a finish amount (a float or a Color) may have."""
        if isinstance(value, Color):
            return sum(abs(coef) * self.magnitudes[sid] for coef, sid in value.terms)
        return abs(value)

    def pigment(self, node: Tree) -> PigmentValue:
        """A pigment block: a colour or a pattern of colours, and what it has besides
        that ddrc does not draw yet."""
        children = node.children
        other = None
        if node.data == "other_pigment":
            other = next(c for c in children if isinstance(c, Token)
                         and c.type in _PIGMENT_OTHER)
            children = children[:children.index(other)]
        value = self.pigment_body(children, node)
        if other is not None:
            value = replace(value, features=value.features
                            + (self.feature(_pigment_feature(other), node),))
        return value

    def pigment_body(self, children: list, node) -> PigmentValue:
        """A pigment's colour or declared pigment, then its pattern and modifiers,
        read as POV-Ray's Parse_Pattern reads them (``source/backend/parser/parstxtr.cpp``)."""
        reading = _PatternReading()
        items = list(children)
        if items and not (isinstance(items[0], Tree) and items[0].data in _PIGMENT_ITEMS):
            first = items.pop(0)
            value = self.expr(first)
            if isinstance(value, PigmentValue):
                reading.start_from(value)
            else:
                reading.pigment = self.color_of(first)
        for index, item in enumerate(items):
            if _is_word(item, "uv_mapping"):  # the rest is its pigment (Parse_Pattern)
                inner = self.pigment_body(items[index + 1:], node)
                pigment = PatternPigment(Pattern("uv_mapping", {}), ((0.0, inner.pigment),),
                                         span=self.span(item))
                return PigmentValue(pigment, reading.features + inner.features)
            self.pigment_item(reading, item)
        return reading.value(self, node)

    def pigment_item(self, reading: "_PatternReading", item: Tree) -> None:
        """One pattern keyword or modifier of a pigment, applied to ``reading``."""
        kind = item.data
        if kind in ("color_map", "pigment_map"):
            blend = self.blend_map(item)
            if reading.kind in _LISTED or reading.kind == "image_map":
                raise self.error(DdrValueError, f"'{first_token(item)}' cannot be used with "
                                 f"'{reading.kind}' (its colours are "
                                 f"{'the image' if reading.kind == 'image_map' else 'listed after it'})",
                                 item)
            reading.entries, reading.features = blend.entries, reading.features + blend.features
            return
        if kind == "warp":
            self.warp(reading, item)
            return
        if kind == "other_pattern_item":
            word = str(item.children[0])
            if getattr(item.children[0], "bound", None) is not None:  # function { ... }
                self.function_pattern(reading, item)
                return
            if word in FUNCTION_PATTERNS:  # a pattern of one keyword: the renderer's to draw
                self.pattern_keyword(reading, word, [], item)
                return
            if word == "tiling":
                self.tiling(reading, item.children[1:], item)
                return
            if word in ("mandel", "magnet") or word in _FRACTAL_ITEMS and (
                    reading.kind in _FRACTAL_KINDS):
                self.fractal_item(reading, word, item)
                return
            if word in _QUICK_COLOUR:  # POV-Ray shows it only at +Q5 and below, not +Q9
                return
            if word in _NOISE_ITEMS:
                self.noise_item(reading, word, item)
                return
            if word in _CRACKLE_ITEMS:
                self.crackle_item(reading, word, item)
                return
            if word in ("control0", "control1"):
                if reading.kind != "quilted" or len(item.children) != 2:
                    raise self.error(DdrValueError, f"'{word}' applies only to quilted, with "
                                     "one value", item)
                reading.params[word] = self.float_of(item.children[1])
                return
            name = (f"the pigment pattern '{word}'" if word in NOT_DRAWN_PATTERNS
                    else f"'{word}' in a pigment")
            reading.features += (self.feature(name, item),)
            return
        keyword, *arguments = item.children
        word = str(keyword)
        if kind == "pattern":
            self.pattern_keyword(reading, word, arguments, item)
        elif kind == "pattern_transform":
            matrix = self.transform(Tree("transform", [keyword, arguments[0]]))
            reading.to_pattern = reading.to_pattern @ np.linalg.inv(matrix)
        elif word in _WAVES:
            reading.wave = _WAVES[word]
            if arguments:
                reading.exponent = _single(self.float_of(arguments[0]))
        elif word in ("frequency", "phase"):
            setattr(reading, word, _single(self.float_of(arguments[0])))
        elif word in ("brick_size", "mortar"):
            if reading.kind != "brick":
                raise self.error(DdrValueError, f"'{word}' applies only to the brick pattern",
                                 keyword)
            if word == "mortar":  # POV-Ray keeps it a little below the amount given
                reading.params["mortar"] = _single(self.float_of(arguments[0]) - 2.0 * EPSILON)
            else:
                size = np.array(self.point_of(arguments[0], "the brick size"))
                if np.any(size <= 0.0):
                    raise self.error(DdrValueError, "the brick size must be positive",
                                     arguments[0])
                reading.params["size"] = size

    def crackle_item(self, reading: "_PatternReading", word: str, item: Tree) -> None:
        """crackle's ``metric M`` (a vector of which POV-Ray uses x), ``form <f1, f2,
        f3>``, ``offset O`` and ``solid`` (Parse_Pattern; renderer.patterns.noisy's
        crackle reads them as POV-Ray stores them, in doubles)."""
        arguments = item.children[1:]
        if reading.kind != "crackle":
            raise self.error(DdrValueError, f"'{word}' applies only to crackle", item)
        if len(arguments) != (0 if word == "solid" else 1):
            raise self.error(DdrValueError, f"crackle's '{word}' takes "
                             f"{'no value' if word == 'solid' else 'one value'}", item)
        if word == "solid":
            reading.params["solid"] = True
        elif word == "metric":
            reading.params["metric"] = self.vector_of(arguments[0])[0]
        elif word == "form":
            reading.params["form"] = np.array(self.point_of(arguments[0], "crackle's form"))
        else:
            reading.params["offset"] = self.float_of(arguments[0])

    def fractal_item(self, reading: "_PatternReading", word: str, item: Tree) -> None:
        """``mandel N`` (at most N iterations), ``magnet 1 mandel N``, ``magnet 2 mandel
        N``, and their ``exponent E``, ``interior T, F`` and ``exterior T, F``
        (ParseMandelPattern, ParseMagnetPattern; the defaults of FractalPattern)."""
        arguments = [self.float_of(a) for a in item.children[1:]]
        if word == "magnet":  # its type; `mandel N` follows (`julia` is not drawn yet)
            if arguments not in ([1.0], [2.0]):
                raise self.error(DdrValueError, "magnet takes its type, 1 or 2", item)
            reading.kind, reading.span = "magnet", self.span(item)
            reading.params = {"magnet": arguments[0]}
            return
        if word == "mandel":
            if len(arguments) != 1 or arguments[0] < 1.0:
                raise self.error(DdrValueError, "mandel takes its number of iterations, at "
                                 "least 1", item)
            kind = (f"magnet{int(reading.params['magnet'])}_mandel"
                    if reading.kind == "magnet" and "magnet" in reading.params else "mandel")
            reading.kind, reading.span = kind, self.span(item)
            reading.params = {"iterations": float(int(arguments[0])), "interior_type": 0.0,
                              "interior_factor": 1.0, "exterior_type": 1.0,
                              "exterior_factor": 1.0}
            return
        if word == "exponent":
            if arguments != [2.0] or reading.kind != "mandel":  # Mandel3Pattern ...
                reading.features += (self.feature("the mandel pattern's 'exponent' other "
                                                  "than 2", item),)
            return
        if len(arguments) != 2 or not 0 <= arguments[0] <= _FRACTAL_TYPES[word]:
            raise self.error(DdrValueError, f"'{word}' takes its type (0 to "
                             f"{_FRACTAL_TYPES[word]}) and its factor", item)
        reading.params[f"{word}_type"] = float(int(arguments[0]))
        reading.params[f"{word}_factor"] = arguments[1]

    def warp(self, reading: "_PatternReading", item: Tree) -> None:
        """``warp { TYPE items }`` (Parse_Warp): turbulence, repeat, black_hole or a
        mapping warp (planar, cylindrical, spherical, toroidal, cubic).  The warp, with
        the transforms written before it, goes first in the pigment's (or normal's)
        list."""
        items = [(str(i.children[0]), i.children[1:], i) for i in item.children[1:]]
        if not items:
            raise self.error(DdrValueError, "a warp needs a type (turbulence, repeat ...)",
                             item)
        kind = items[0][0]
        if kind not in _WARP_ITEMS:  # POV-Ray's Parse_Warp: "warp type expected"
            raise self.error(DdrValueError, f"'{kind}' is not a warp type (a warp is one of "
                             f"{', '.join(_WARP_ITEMS)})", items[0][2])
        for word, values, node in items[1:]:
            if word not in _WARP_ITEMS[kind]:
                items_named = ", ".join(_WARP_ITEMS[kind]) or "none"
                raise self.error(DdrValueError, f"'{word}' is not an item of a {kind} warp "
                                 f"(its items: {items_named})", node)
            if len(values) != (0 if word == "inverse" else 1):
                raise self.error(DdrValueError, f"the {kind} warp's '{word}' takes "
                                 f"{'no value' if word == 'inverse' else 'one value'}", node)
        if kind == "turbulence":
            params = self.turbulence_warp(items)
        elif kind == "repeat":
            params = self.repeat_warp(items)
        elif kind == "black_hole":
            params = self.black_hole_warp(items)
        else:
            params = self.mapping_warp(kind, items)
        reading.warps = ((Warp(kind, params), reading.to_pattern),) + reading.warps
        reading.to_pattern = np.eye(4)

    def turbulence_warp(self, items: list) -> dict:
        """A turbulence warp's amounts, as POV-Ray stores them (float32; octaves 1 to 10)."""
        word, values, node = items[0]
        if len(values) != 1:
            raise self.error(DdrValueError, "a turbulence warp takes its amount, one "
                             "vector", node)
        params = {"octaves": 6.0, "omega": _single(0.5), "lambda": _single(2.0),
                  "turbulence": np.array([_single(c) for c in
                                          self.point_of(values[0], "the turbulence")])}
        for word, values, node in items[1:]:
            if word == "octaves":
                params[word] = float(min(10, max(1, int(self.float_of(values[0])))))
            else:
                params[word] = _single(self.float_of(values[0]))
        return params

    def repeat_warp(self, items: list) -> dict:
        """A repeat warp: its axis and width (one component of its vector, float32 as
        POV-Ray stores it), and the offset and flip of every other block."""
        params = {"offset": np.zeros(3), "flip": np.ones(3)}
        for word, values, node in items:
            if len(values) != 1:
                raise self.error(DdrValueError, f"the repeat warp's '{word}' takes one "
                                 "vector", node)
            vector = np.array(self.point_of(values[0], f"the repeat warp's {word}"))
            if word == "repeat":
                axes = np.flatnonzero(vector)
                if len(axes) != 1:
                    raise self.error(DdrValueError, "a repeat warp repeats along one axis: "
                                     "give one component", values[0])
                params["axis"], params["width"] = float(axes[0]), _single(vector[axes[0]])
            elif word == "offset":
                params["offset"] = vector
            else:
                params["flip"] = np.where(vector != 0.0, -1.0, 1.0)
        return params

    def black_hole_warp(self, items: list) -> dict:
        """``black_hole <centre>, radius [strength S falloff F inverse type T repeat V
        turbulence V]``: POV-Ray's defaults, and its Check_BH_Parameters after each
        ``repeat`` and ``turbulence`` (which may move the centre and widen the repeat)."""
        word, values, node = items[0]
        if len(values) != 2:
            raise self.error(DdrValueError, "a black_hole warp takes its centre and its "
                             "radius", node)
        params = {"center": np.array(self.point_of(values[0], "the black hole's centre")),
                  "radius": self.length_of(values[1], "the black hole's radius"),
                  "strength": 1.0, "falloff": 2.0, "inverse": False, "type": 0.0,
                  "repeat": None, "turbulence": None}
        for word, values, node in items[1:]:
            if word == "inverse":
                params["inverse"] = True
            elif word in ("repeat", "turbulence"):
                params[word] = np.array(self.point_of(values[0], f"the black hole's {word}"))
                _checked_black_hole(params)
            else:
                params[word] = float(int(self.float_of(values[0]))) if word == "type" else (
                    self.float_of(values[0]))
        return params

    def mapping_warp(self, kind: str, items: list) -> dict:
        """``planar [<orientation>, offset]``, ``cylindrical``, ``spherical``, ``toroidal``
        (``orientation V dist_exp D``, toroidal ``major_radius R``) and ``cubic``: the
        orientation made unit, as POV-Ray's parser stores it."""
        word, values, node = items[0]
        params = {"orientation": np.array([0.0, 0.0, 1.0]), "dist_exp": 0.0,
                  "major_radius": 1.0, "offset": 0.0}
        if kind == "planar" and values:
            if len(values) != 2:
                raise self.error(DdrValueError, "a planar warp takes its orientation and "
                                 "its offset, or neither", node)
            params["orientation"] = self.unit_orientation(values[0])
            params["offset"] = self.float_of(values[1])
        elif values:
            raise self.error(DdrValueError, f"a {kind} warp takes no value after its type "
                             f"(its items: {', '.join(_WARP_ITEMS[kind]) or 'none'})", node)
        for word, values, node in items[1:]:
            params[word] = (self.unit_orientation(values[0]) if word == "orientation"
                            else self.float_of(values[0]))
        return params

    def unit_orientation(self, node) -> np.ndarray:
        """A mapping warp's orientation vector, made unit (VNormalizeEq)."""
        vector = np.array(self.point_of(node, "the warp's orientation"))
        length = math.sqrt(float(vector @ vector))
        if length == 0.0:
            raise self.error(DdrValueError, "the warp's orientation is the zero vector", node)
        return vector * (1.0 / length)

    def noise_item(self, reading: "_PatternReading", word: str, item: Tree) -> None:
        """``turbulence``, ``octaves``, ``omega``, ``lambda``, ``noise_generator`` or
        ``agate_turb``: the pattern's classic turbulence and noise, as POV-Ray stores
        them (octaves 1 to 10, the others float32)."""
        arguments = item.children[1:]
        if len(arguments) != 1:
            raise self.error(DdrValueError, f"'{word}' takes one value", item)
        argument = arguments[0]
        if word == "turbulence":
            reading.noise["turbulence"] = np.array(
                [_single(c) for c in self.point_of(argument, "the turbulence")])
        elif word == "octaves":
            reading.noise["octaves"] = float(min(10, max(1, int(self.float_of(argument)))))
        elif word == "noise_generator":
            generator = int(self.float_of(argument))
            if not 0 <= generator <= 3:
                raise self.error(DdrValueError, "noise_generator must be 0, 1, 2 or 3",
                                 argument)
            if generator:  # 0: the scene's (POV-Ray's default 2)
                reading.noise["noise_generator"] = float(generator)
        else:
            if word == "agate_turb" and reading.kind != "agate":
                raise self.error(DdrValueError, "'agate_turb' applies only to agate", item)
            reading.noise[word] = _single(self.float_of(argument))

    def tiling(self, reading: "_PatternReading", arguments: list, item: Tree) -> None:
        """``tiling N``: POV-Ray's tiling N (1 to 27, stored as a byte: any other number
        is tiling 1); ddrc draws tilings 1 to 10 (renderer.patterns.tilings)."""
        if len(arguments) != 1:
            raise self.error(DdrValueError, "'tiling' takes the number of its tiling", item)
        number = math.trunc(self.float_of(arguments[0]))
        if not 0 <= number <= 255:
            raise self.error(DdrValueError, f"the tiling number must be 1 to 27, not {number}",
                             arguments[0])
        number = number if 1 <= number <= 27 else 1
        reading.kind, reading.span = "tiling", self.span(item)
        reading.params = {"tiling": float(number)}
        if number not in _DRAWN_TILINGS:
            reading.features += (self.feature(f"the tiling pattern {number}", item),)

    def function_pattern(self, reading: "_PatternReading", item: Tree) -> None:
        """``function { ... }`` as a pattern: its value at the point (POV-Ray's
        FunctionPattern; the renderer's ``function`` pattern)."""
        function = self.function_of(item.children[0])
        reading.kind, reading.span = "function", self.span(item)
        reading.params = {"function": function}
        reading.features += function.features()

    def pattern_keyword(self, reading: "_PatternReading", word: str, arguments: list,
                        item: Tree) -> None:
        """A pattern keyword (``checker``, ``gradient x``, ``spiral1 3``...): the
        pattern and the defaults it brings (POV-Ray's Parse_Pattern)."""
        reading.kind = word
        reading.params = {}
        reading.span = self.span(item)
        if word in _LISTED:
            count, defaults = _LISTED[word]
            if len(arguments) > count:
                raise self.error(DdrValueError, f"'{word}' takes at most {count} colours or "
                                 f"pigments, not {len(arguments)}", arguments[count])
            listed = [self.list_entry(a) for a in arguments]
            kinds = {isinstance(a, Tree) and a.data in ("pigment", "other_pigment")
                     for a in arguments}
            if len(kinds) > 1:
                raise self.error(DdrValueError, f"'{word}' lists colours or pigments, not "
                                 "both", item)
            for pigment, features in listed:
                reading.features += features
            pigments = [p for p, _ in listed]
            pigments += [self.default_color(c) if not kinds or kinds == {False}
                         else self.default_texture.pigment for c in defaults[len(pigments):]]
            reading.entries = tuple((float(i), p) for i, p in enumerate(pigments))
            reading.frequency = 0.0
            if word == "brick":
                reading.params = _brick_params()
        elif word == "gradient":
            direction = np.array(self.point_of(arguments[0], "the gradient's direction"))
            length = float(np.linalg.norm(direction))
            if length == 0.0:
                raise self.error(DdrValueError, "the gradient's direction is the zero vector",
                                 arguments[0])
            reading.params = {"direction": direction / length}
        elif word in ("spiral1", "spiral2"):
            reading.params = {"arms": float(math.trunc(self.length_of(arguments[0],
                                                                       "the number of arms")))}
            reading.wave = "triangle"
        elif word == "pigment_pattern":
            value = self.pigment_body(arguments, item)
            reading.features += value.features
            reading.params = {"pigment": value.pigment,
                              "values": self.constant_leaves(value.pigment, item)}
        elif word in _TRIANGLE_WAVE_PATTERNS:
            reading.wave = "triangle"
        elif word == "quilted":  # POV-Ray's parser: no frequency unless one is given
            reading.frequency = 0.0
        elif word == "image_map":
            reading.params, reading.entries, features = image_map_pattern(self, arguments, item)
            reading.features += features
        elif word == "slope":
            reading.params = self.slope_params(arguments[0])
        elif word == "bump_map":
            reading.params, amount, features = bump_map_pattern(self, arguments, item)
            reading.features += features
            if amount is not None:
                reading.amount = _single(amount)

    def slope_params(self, body: Tree) -> dict:
        """``slope V`` or ``slope { [point_at] V [, LOW, HIGH] [altitude A [, LOW, HIGH]] }``
        as POV-Ray's Parse_Pattern stores it: each direction unit with its share of their
        total length (``*_len``), each range as its low end and its span (0: none);
        ``point_at``: V is the point the surface's normal is compared with the direction
        to."""
        children = list(body.children)
        point_at = bool(children) and isinstance(children[0], Token) and (
            children[0].type == "POINT_AT")
        if point_at:
            children.pop(0)
        split = next((i for i, c in enumerate(children)
                      if isinstance(c, Token) and c.type == "ALTITUDE"), len(children))
        parts = (("slope", children[:split]), ("altitude", children[split + 1:]))
        if point_at and split < len(children):
            raise self.error(DdrValueError, "'altitude' cannot be used with 'point_at' in "
                             "the slope pattern", children[split])
        params = {"point_at": float(point_at)}
        for name, values in parts:
            if len(values) > 3:
                raise self.error(DdrValueError, f"the {name} of a slope takes a vector and "
                                 "at most two floats (its low and high values)", values[3])
            vector = (np.array(self.point_of(values[0], f"the {name} vector"))
                      if values else np.zeros(3))
            low, high = ([self.float_of(v) for v in values[1:]] + [0.0, 0.0])[:2]
            if high != 0.0 and high == low:  # POV-Ray: "Zero slope range, ignoring."
                low = high = 0.0
            params |= {name: vector, f"{name}_low": low, f"{name}_span": high - low}
        if point_at:
            params |= {"slope_len": 1.0, "altitude_len": 0.0}
            return params
        lengths = {}
        for name in ("slope", "altitude"):
            vector = params[name]
            length = math.sqrt(vector[0] * vector[0] + vector[1] * vector[1]
                               + vector[2] * vector[2])
            if length != 0.0:
                params[name] = vector * (1.0 / length)
            lengths[name] = length
        total = lengths["slope"] + lengths["altitude"]
        if total == 0.0:
            raise self.error(DdrValueError, "the slope pattern needs a slope or an altitude "
                             "vector of non-zero length", body)
        params["slope_len"] = lengths["slope"] / total
        params["altitude_len"] = 1.0 - params["slope_len"]
        return params

    def constant_leaves(self, pigment: Pigment, where) -> np.ndarray:
        """``(L, 3)`` rgb of the leaf colours of a ``pigment_pattern``'s pigment, which
        shape the pattern as geometry does: their symbols are locked, so that a fit
        keeps them (a warning names a declared colour locked so)."""
        for leaf in pigment_leaves(pigment):
            self.lock_colour(leaf, "shapes a pigment_pattern", where)
        return np.array([leaf.value(self.symbols) for leaf in pigment_leaves(pigment)])

    def list_entry(self, node) -> tuple[Pigment, tuple]:
        """A colour or a ``pigment { }`` of checker's, hexagon's or brick's list."""
        if isinstance(node, Tree) and node.data in ("pigment", "other_pigment"):
            value = self.pigment(node)
            return value.pigment, value.features
        return self.color_of(node), ()

    def default_color(self, rgb: tuple[float, float, float]) -> Color:
        """One of POV-Ray's default map colours, as a constant."""
        return Color(((1.0, self.constant(rgb)),))

    def blend_map(self, node: Tree) -> BlendMapValue:
        """A ``color_map``/``colour_map`` or ``pigment_map``: declared, or its entries
        (at most 256, values float32 as POV-Ray stores them)."""
        keyword, *entries = node.children
        kind = "pigment_map" if keyword.type == "PIGMENT_MAP" else "color_map"
        if entries and is_reference(entries[0]):
            return self.declared_map(entries[0], kind)
        found: list[tuple[float, Pigment]] = []
        features: tuple = ()
        for entry in entries:
            inside = [c for c in entry.children
                      if not (isinstance(c, Token) and c.type in ("LSQB", "RSQB"))]
            if entry.data == "unvalued_entry":  # average's weight 1 (POV-Ray's Allow_Float)
                value = self.pigment_body(inside, entry)
                found.append((1.0, value.pigment))
                features += value.features
                continue
            value_node, *rest = inside
            if kind == "color_map":
                values = [value_node]
                if len(rest) == 3:  # [a b colour colour]: two entries, b read as a colour's place
                    second, *rest = rest
                    if second.data != "map_colour" or len(second.children) != 1:
                        raise self.error(DdrTypeError, "expected the second value of "
                                         "[a b colour colour]", second)
                    values.append(second.children[0])
                for value_of, colour in zip(values, rest):
                    color, colour_features = self.map_colour(colour)
                    found.append((self.map_value(value_of), color))
                    features += colour_features
            else:
                value = self.pigment_body(rest, entry)
                found.append((self.map_value(value_node), value.pigment))
                features += value.features
            if len(found) > MAX_MAP_ENTRIES:
                raise self.error(DdrValueError, f"a map has at most {MAX_MAP_ENTRIES} entries",
                                 entry)
        if not found:
            raise self.error(DdrValueError, f"'{keyword}' needs at least one entry", node)
        return BlendMapValue(kind, tuple(found), features)

    def declared_map(self, reference, kind: str) -> BlendMapValue:
        """The declared map ``reference`` names, which must be a ``kind`` map."""
        wanted = ex.type_name(BlendMapValue(kind, ()))
        value = self.declared(reference, BlendMapValue, wanted)
        if value.kind != kind:
            raise self.error(DdrTypeError, f"'{first_token(reference)}' is "
                             f"{value.type_name}, not {wanted}", reference)
        return value

    def map_colour(self, node) -> tuple[Color, tuple]:
        """A colour map entry's colour, and what of it ddrc does not draw: components
        written after a colour (``color White transmit 0.3``) change it where POV-Ray
        reads them, which ddrc does not model yet."""
        if node.data != "map_colour":
            return self.color_of(node), ()
        first, *components = node.children
        if isinstance(first, Tree) and first.data == "color_component":
            return self.color_of(Tree("color_components", node.children)), ()
        if isinstance(first, Token) and first.type in _COMPONENTS:  # a bare `blue 0.4`
            return self.color_of(Tree("color_components", node.children)), ()
        features = tuple(self.feature("a colour component after a colour in a map", c)
                         for c in components)
        return self.color_of(first), features

    def map_value(self, node) -> float:
        """A map entry's value, float32 as POV-Ray stores it."""
        return _single(self.bounded(self.float_of(node), node, "a map entry's value"))

    def transform(self, node: Tree) -> np.ndarray:
        """The 4x4 matrix of one transform: ``translate``, ``rotate``, ``scale``,
        ``matrix`` or ``transform``."""
        key, value_node = node.children
        if key.type == "MATRIX":
            return self.matrix(value_node)
        if key.type == "TRANSFORM":
            return self.transform_value(value_node)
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

    def transform_value(self, node: Tree) -> np.ndarray:
        """``transform Name`` or ``transform { [Name] items [inverse] }`` as POV-Ray's
        Parse_Transform_Block composes it: each item applied after those before it,
        and ``inverse`` (anywhere) inverting the whole."""
        matrix, inverse = np.eye(4), False
        for item in node.children:
            if is_reference(item):
                matrix = self.declared(item, TransformValue, "a transform").matrix @ matrix
            elif item.data == "inverse":
                inverse = True
            else:
                matrix = self.transform(item) @ matrix
        return np.linalg.inv(matrix) if inverse else matrix

    def matrix(self, node: Tree) -> np.ndarray:
        """``matrix <a, ..., l>``: POV-Ray's rows act on row vectors (``x' = a x + d y +
        g z + j``).  A column of zeros gets a 1 on the diagonal, with POV-Ray's warning;
        a map still without an inverse is an error (POV-Ray draws garbage)."""
        values = [self.length_of(child, "a matrix entry") for child in node.children
                  if isinstance(child, Tree) or child.type not in ("VEC_OPEN", "VEC_CLOSE")]
        rows = np.array(values).reshape(4, 3)
        for column in range(3):
            if np.all(np.abs(rows[:3, column]) < EPSILON):
                self.warn("a matrix column of zeros scales by 0: its diagonal entry is "
                          "taken as 1 (as POV-Ray does)", node)
                rows[column, column] = 1.0
        matrix = np.eye(4)
        matrix[:3, :3] = rows[:3].T
        matrix[:3, 3] = rows[3]
        if abs(np.linalg.det(matrix[:3, :3])) < EPSILON:
            raise self.error(DdrValueError, "the matrix is singular (POV-Ray: 'Singular "
                             "matrix')", node)
        return matrix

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
        albedo: set[str] = set()  # the amounts given as albedos (scaled at the block's end)
        for item in children:
            if item.data in ("diffuse_item", "albedo_item"):
                changes.update(self.albedo_item(item, albedo))
                continue
            if item.data == "other_item":
                if str(first_token(item)) == "conserve_energy" and len(item.children) == 1:
                    changes["conserve_energy"] = True
                else:
                    features = features + (self.other_feature(item),)
                continue
            if item.data == "irid_block":
                changes.update(self.irid_block(item))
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
        finish = replace(base, **changes) if changes else base
        return _scaled_albedos(finish, albedo) if albedo else finish

    def albedo_item(self, node: Tree, albedo: set[str]) -> dict:
        """``diffuse [albedo] FRONT [, BACK]``, ``phong [albedo] A`` or ``specular
        [albedo] A`` (Parse_Finish): the amounts; a later item without ``albedo`` keeps
        the scaling an earlier one asked for, as POV-Ray's flag does."""
        word, *rest = node.children
        key = str(word)
        if rest and isinstance(rest[0], Token) and rest[0].type == "ALBEDO":
            albedo.add(key)
            rest = rest[1:]
        changes = {key: self.length_of(rest[0], key, AMOUNT_LIMIT)}
        if key == "diffuse":  # a diffuse without a back value has none (Allow_Float(0.0))
            changes["diffuse_back"] = (self.length_of(rest[1], "diffuse", AMOUNT_LIMIT)
                                       if len(rest) > 1 else 0.0)
        return changes

    def irid_block(self, node: Tree) -> dict:
        """``irid { amount [thickness T] [turbulence V] }`` (Parse_Finish): the amount, the
        film's thickness and the x of the turbulence vector."""
        _, amount, *options = node.children
        changes = {"irid": self.length_of(amount, "irid", AMOUNT_LIMIT)}
        for word, value in zip(options[::2], options[1::2]):
            if str(word) == "thickness":
                changes["irid_thickness"] = self.length_of(value, "thickness", AMOUNT_LIMIT)
            elif str(word) == "turbulence":
                changes["irid_turbulence"] = self.point_of(value, "the irid turbulence")[0]
            else:
                raise self.error(DdrValueError, f"'{word}' is not an item of irid (thickness, "
                                 "turbulence)", word)
        if changes["irid"]:
            self.iridescent = True
        return changes

    def interior(self, node: Tree) -> InteriorValue:
        """An ``interior`` block over the declared interior it names first: the
        interior and the items of it that ddrc does not draw yet (``caustics``,
        ``media`` ...).  ``ior 0`` is the atmosphere's 1, as POV-Ray's Post_Process
        makes it."""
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
            if key in ("fade_color", "fade_colour"):  # only its rgb counts (Parse_Interior)
                changes["fade_color"] = self.color_of(item.children[1], promote=True)
                self.fades_to_colour = True
                continue
            value = self.length_of(item.children[1], key, AMOUNT_LIMIT)
            if key == "ior" and value < 0.0:
                raise self.error(DdrValueError, f"ior must not be negative, not "
                                 f"{number_text(value)}", item.children[1])
            changes[key] = 1.0 if key == "ior" and value == 0.0 else value
        interior = replace(interior, **changes)
        if interior.fade_color is not None and interior.fade_power >= EXPONENTIAL_FADE_POWER:
            # exp(-(1 - F) d / fade_distance) is no polynomial in F: a fit must keep F
            self.lock_colour(interior.fade_color, "is the fade_color of an exponential fade "
                             "(fade_power 1000 or more)", node)
        return InteriorValue(interior, features)

    def lock_colour(self, color: Color, role: str, where) -> None:
        """Lock the symbols of ``color``, which the scene uses where a fit must not move
        it; a warning names each declared colour locked so, by its ``role``."""
        for _, sid in color.terms:
            symbol = self.symbols[sid]
            if symbol.is_variable:
                self.warn(f"'{symbol.name}' {role}: ddrc keeps it as it is", where)
            symbol.locked = True

    def reflection_amount(self, node):
        """A reflection: a float or a colour (ddrlang.scene.FloatOrColor)."""
        value = self.expr(node)
        if isinstance(value, tuple):  # POV-Ray reads a vector as a colour here
            value = self.rgb_literal(value, node)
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
        """A texture block (or a texture_map entry's body, ``node``'s children after
        its value): over a declared texture or the ``#default`` one, its pigment,
        normal, finish and transforms; or a texture pattern (POV-Ray's Parse_Texture)."""
        return self.texture_body(node.children, node)

    def texture_body(self, children: list, node) -> Texture:
        """The items of a texture (see :meth:`texture`)."""
        texture = self.default_texture
        if children and isinstance(children[0], Tree) and children[0].data in _TEXTURE_LISTS:
            return self.texture_of_textures(children, node)
        if children and is_reference(children[0]):
            texture = self.declared(children[0], Texture, "a texture")
            children = children[1:]
        for index, item in enumerate(children):
            if _is_word(item, "uv_mapping", "other_word"):  # the rest is its texture
                return self.uv_mapped(self.texture_body(children[index + 1:], node), item)
        if texture.blend is not None or any(_starts_texture_pattern(c) for c in children):
            return self.texture_pattern(texture, children, node)
        items = iter(children)
        for item in items:
            if isinstance(item, Token):  # a transform: the next child is its vector
                texture = texture.transformed(
                    self.transform(Tree("transform", [item, next(items)])))
            else:
                texture = self.textured(texture, item)
        return texture

    def uv_mapped(self, texture: Texture, where) -> Texture:
        """``texture`` evaluated at the uv coordinates of the hits (``texture {
        uv_mapping ... }``, an object's ``uv_mapping``): each layer's pigment in a
        uv_mapping pigment.  A texture pattern or a normal there is a feature (POV-Ray
        evaluates them at the uv coordinates too)."""
        if texture.blend is not None:
            return Texture(features=(self.feature("a uv_mapped texture pattern", where),))
        features = tuple(self.feature("a normal in a uv_mapped texture", where)
                         for layer in texture.layers() if layer.normal is not None)[:1]

        def mapped(layer: Texture) -> Texture:
            pigment = layer.pigment
            if isinstance(pigment, PatternPigment) and pigment.pattern.kind != "uv_mapping":
                pigment = PatternPigment(Pattern("uv_mapping", {}), ((0.0, pigment),),
                                         span=self.span(where))
            return replace(layer, pigment=pigment)
        return replace(mapped(texture), below=tuple(map(mapped, texture.below)),
                       features=texture.features + features)

    def texture_of_textures(self, children: list, node) -> Texture:
        """``tiles { ... }`` or ``material_map { ... }`` and the transforms after it (POV-Ray's
        Parse_Texture_Transform): a texture pattern of the textures it lists, each
        ``texture`` laid over the one before it in ``tiles``."""
        first, *rest = children
        reading = _PatternReading()
        reading.span = self.span(first)
        if first.data == "tiles":
            split = next(i for i, c in enumerate(first.children)
                         if isinstance(c, Token) and c.type == "TILE2")
            tiles = []
            for part in (first.children[split + 1:], first.children[1:split]):
                texture = None
                for item in part:
                    texture = self.layered(self.texture(item), texture, item)
                if texture is None:
                    which = "after 'tile2'" if not tiles else "before 'tile2'"
                    raise self.error(DdrValueError, f"'tiles' needs a texture {which}", first)
                tiles.append(texture)
            # the first tile is the checker's 1, the second its 0 (POV-Ray's Parse_Tiles)
            reading.kind, reading.entries = "checker", ((0.0, tiles[0]), (1.0, tiles[1]))
        else:
            _, source, *more = first.children
            options = [c for c in more if c.data == "image_option"]
            reading.params, reading.features = material_map_pattern(
                self, [source, *options], first)
            reading.kind = "material_map"
            reading.entries = tuple((float(i), self.texture(t)) for i, t in
                                    enumerate(c for c in more if c.data == "texture"))
        reading.entries = tuple((v, blend_entry(t)) for v, t in reading.entries)
        value = reading.value(self, node)
        texture = Texture(features=value.features, blend=value.pigment)
        items = iter(rest)
        for item in items:
            if not isinstance(item, Token):
                raise self.error(DdrValueError, f"after '{first.data}' a texture takes only "
                                 "transforms", item)
            texture = texture.transformed(self.transform(Tree("transform", [item, next(items)])))
        return texture

    def texture_pattern(self, base: Texture, children: list, node) -> Texture:
        """A texture made of textures: a pattern, its modifiers and its textures (listed
        after checker, hexagon or brick, or a ``texture_map``), as POV-Ray's
        Parse_Pattern reads them for a texture; ``base``: the declared texture pattern
        it changes, or the default texture."""
        reading = _PatternReading()
        if base.blend is not None:
            reading.start_from(PigmentValue(base.blend, base.features))
        listed: list[Texture] = []
        items = iter(children)
        for item in items:
            if isinstance(item, Token):  # a transform: it moves the pattern (Transform_Tpattern)
                matrix = self.transform(Tree("transform", [item, next(items)]))
                reading.to_pattern = reading.to_pattern @ np.linalg.inv(matrix)
            elif item.data == "texture":
                listed.append(self.texture(item))
            elif item.data == "texture_map":
                if reading.kind in _LISTED:
                    raise self.error(DdrValueError, f"'texture_map' cannot be used with "
                                     f"'{reading.kind}' (its textures are listed after it)",
                                     item)
                blend = self.texture_map(item)
                reading.entries = blend.entries
            elif item.data == "texture_pattern":
                pattern_item = item.children[0]
                if pattern_item.data in ("color_map", "pigment_map"):
                    raise self.error(DdrValueError, f"'{first_token(pattern_item)}' belongs in "
                                     "a pigment; a texture pattern takes a texture_map", item)
                self.pigment_item(reading, pattern_item)
            elif item.data in ("other_word", "other_block"):
                self.pigment_item(reading, Tree("other_pattern_item", item.children))
            elif item.data == "warp":
                self.pigment_item(reading, item)
            elif item.data == "object_pattern":
                reading.features += (self.feature("the texture pattern 'object'", item),)
            else:
                raise self.error(DdrValueError, f"a texture pattern takes no {item.data} (its "
                                 "textures have their own)", item)
        if reading.kind is None or reading.kind in NOT_DRAWN_PATTERNS:
            if reading.features:  # a pattern ddrc reads whole (object, slope ...): not drawn
                return Texture(features=reading.features)
            raise self.error(DdrValueError, "a texture pattern needs its pattern", node)
        if reading.kind in _LISTED:
            count = _LISTED[reading.kind][0]
            if len(listed) > count:
                raise self.error(DdrValueError, f"'{reading.kind}' takes at most {count} "
                                 f"textures, not {len(listed)}", node)
            if listed or reading.entries is None:  # those not listed: the default texture
                listed += [self.default_texture] * (count - len(listed))
                reading.entries = tuple((float(i), t) for i, t in enumerate(listed))
        elif listed:
            raise self.error(DdrValueError, f"'{reading.kind}' takes a texture_map, not a list "
                             "of textures", node)
        if reading.entries is None:
            raise self.error(DdrValueError, "a texture pattern needs its texture_map (POV-Ray: "
                             "'Patterned texture must have texture_map.')", node)
        value = reading.value(self, node)
        return Texture(features=value.features, blend=value.pigment)

    def texture_map(self, node: Tree) -> BlendMapValue:
        """``texture_map { [value texture-body] ... }`` or a declared one: entries
        ``(value, texture)``, a texture pattern's entry its pattern (a nested one)."""
        _, *entries = node.children
        if entries and is_reference(entries[0]):
            return self.declared_map(entries[0], "texture_map")
        found = []
        for entry in entries:
            inside = [c for c in entry.children
                      if not (isinstance(c, Token) and c.type in ("LSQB", "RSQB"))]
            if entry.data == "unvalued_entry" or (  # average's weight 1 (Allow_Float)
                    is_reference(inside[0]) and isinstance(self.expr(inside[0]), Texture)):
                found.append((1.0, self.texture_body(inside, entry)))
                continue
            value_node, *inside = inside
            found.append((self.map_value(value_node), self.texture_body(inside, entry)))
        self.check_map_size(found, node)
        return BlendMapValue("texture_map", tuple((value, blend_entry(texture))
                                                  for value, texture in found))

    def material(self, node: Tree, current: MaterialValue) -> MaterialValue:
        """A ``material`` block over ``current`` (an object's texture, interior texture
        and interior), as POV-Ray's Parse_Material reads it: a declared material's
        textures, then each texture laid over the one before (Link_Textures), the
        interior, and transforms, which move the texture (not the interior texture)."""
        children = node.children
        texture, inside, interior = current.texture, current.interior_texture, current.interior
        features = current.features
        if children and is_reference(children[0]):
            declared = self.declared(children[0], MaterialValue, "a material")
            if declared.texture is not None:
                texture = self.layered(declared.texture, texture, children[0])
            if declared.interior_texture is not None:
                inside = self.layered(declared.interior_texture, inside, children[0])
            interior, features = declared.interior, features + declared.features
            children = children[1:]
        items = iter(children)
        for item in items:
            if isinstance(item, Token):  # a transform: the next child is its vector
                if texture is not None:
                    texture = texture.transformed(
                        self.transform(Tree("transform", [item, next(items)])))
                else:
                    next(items)
            elif item.data == "texture":
                texture = self.layered(self.texture(item), texture, item)
            elif item.data == "interior_texture":
                inside = self.layered(self.texture(item), inside, item)
            elif item.data == "interior":
                value = self.interior(item)
                interior, features = value.interior, features + value.features
            else:
                features = features + (self.other_feature(item),)
        return MaterialValue(texture, inside, interior, features)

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


def _starts_texture_pattern(item) -> bool:
    """Whether a texture's item makes it a texture pattern: a pattern keyword, a listed
    or mapped texture, or a pattern of one word (``granite``)."""
    if isinstance(item, Token):
        return False
    if item.data in ("texture", "texture_pattern", "texture_map", "object_pattern"):
        return True
    word = str(first_token(item)) if item.data in ("other_word", "other_block") else ""
    return word != "uv_mapping" and (word in FUNCTION_PATTERNS or word in NOT_DRAWN_PATTERNS
                                     or word == "tiling")


def _is_word(item, word: str, rule: str = "other_pattern_item") -> bool:
    """Whether a pigment's item (a texture's: ``rule`` other_word) is the keyword
    ``word`` alone."""
    return (isinstance(item, Tree) and item.data == rule
            and len(item.children) == 1 and str(item.children[0]) == word)


def blend_entry(texture: Texture):
    """A texture as an entry of a texture pattern: a texture pattern enters as its
    pattern, so that its textures are leaves of the outer one."""
    return texture.blend if texture.blend is not None else texture


def _single(value: float) -> float:
    """``value`` rounded to float32, as POV-Ray stores map values, frequency, phase,
    a poly_wave's exponent and the mortar."""
    return float(np.float32(value))


def _brick_params() -> dict:
    """POV-Ray's brick: its size, and its mortar a little below 0.5."""
    return {"size": np.array([8.0, 3.0, 4.5]), "mortar": _single(0.5 - 2.0 * EPSILON)}


class _PatternReading:
    """A pigment while its items are read: POV-Ray's TPATTERN fields."""

    def __init__(self):
        self.pigment: Pigment = Color()  # the plain colour, when no pattern is given
        self.kind: str | None = None
        self.params: dict = {}
        self.entries: tuple | None = None
        self.to_pattern = np.eye(4)
        self.frequency, self.phase, self.wave, self.exponent = 1.0, 0.0, "ramp", 1.0
        self.features: tuple = ()
        self.span = None
        #: classic turbulence and noise settings, kept when the pattern changes
        self.noise: dict = {}
        self.warps: tuple = ()  # PatternPigment.warps

    def start_from(self, value: PigmentValue) -> None:
        """Begin with a declared pigment (``pigment { Name ... }``)."""
        self.features = value.features
        pigment = value.pigment
        if isinstance(pigment, PatternPigment):
            self.kind, self.params = pigment.pattern.kind, dict(pigment.pattern.params)
            self.entries, self.to_pattern = pigment.entries, pigment.to_pattern
            self.warps = pigment.warps
            self.frequency, self.phase = pigment.frequency, pigment.phase
            self.wave, self.exponent = pigment.wave, pigment.exponent
            self.span = pigment.span
            self.noise = {k: v for k, v in pigment.pattern.params.items() if k in _NOISE_ITEMS}
            self.params = {k: v for k, v in self.params.items() if k not in _NOISE_ITEMS}
        else:
            self.pigment = pigment

    def value(self, evaluator: "TextureEvaluator", node) -> PigmentValue:
        """The pigment read: a plain colour, or the pattern with its map (POV-Ray's
        default map for the pattern when none is given)."""
        if self.kind is None:
            return PigmentValue(self.pigment, self.features)
        entries = self.entries
        if entries is None:
            entries = tuple((_single(v), evaluator.default_color(rgb))
                            for v, rgb in _DEFAULT_MAPS.get(self.kind, _GREY_MAP))
        if self.kind == "average" and self.entries is None:
            raise evaluator.error(DdrValueError, "'average' needs a pigment_map", node)
        params = {**self.params, **self.noise}
        if self.kind in _WAVE_SOURCES:  # ripples and waves read them inside the pattern too
            params |= {"frequency": self.frequency, "phase": self.phase}
        features = self.features
        if self.kind in ("spiral1", "spiral2") and "turbulence" in self.noise:
            # POV-Ray adds the turbulence inside the spirals as well as to the point
            features += (evaluator.feature("'turbulence' in a spiral", node),)
        pattern = Pattern(self.kind, params)
        return PigmentValue(PatternPigment(pattern, entries, self.to_pattern, self.frequency,
                                           self.phase, self.wave, self.exponent, self.span,
                                           self.warps),
                            features)


class _NormalReading(_PatternReading):
    """A normal while its items are read: POV-Ray's TNORMAL fields."""

    def __init__(self):
        super().__init__()
        self.amount = _single(0.5)
        self.accuracy = _single(0.02)
        self.slope_map: tuple = ()
        self.normal_map: tuple = ()
        self.scale_bumps = True

    def start_from_normal(self, normal: Normal, features: tuple) -> None:
        """Begin with a declared or an earlier normal (``normal { Name ... }``)."""
        self.span, self.features = normal.span, features
        if normal.pattern is not None:
            params = normal.pattern.params
            self.kind = normal.pattern.kind
            self.params = {k: v for k, v in params.items() if k not in _NOISE_ITEMS}
            self.noise = {k: v for k, v in params.items() if k in _NOISE_ITEMS}
        self.to_pattern, self.warps = normal.to_pattern, normal.warps
        self.frequency, self.phase = normal.frequency, normal.phase
        self.wave, self.exponent = normal.wave, normal.exponent
        self.amount, self.accuracy = normal.amount, normal.accuracy
        self.slope_map, self.normal_map = normal.slope_map, normal.normal_map
        self.scale_bumps = normal.scale_bumps

    def normal_value(self, evaluator: "TextureEvaluator", node) -> NormalValue:
        """The normal read; without a pattern (``#default { normal { bump_size 2 } }``)
        its pattern is None, which an object may not keep (POV-Ray: 'No normal type
        given.')."""
        if self.kind == "average" and not self.normal_map:
            raise evaluator.error(DdrValueError, "'average' needs a normal_map", node)
        params = {**self.params, **self.noise}
        features = self.features
        if self.kind in ("spiral1", "spiral2") and "turbulence" in self.noise:
            features += (evaluator.feature("'turbulence' in a spiral", node),)
        pattern = None if self.kind is None else Pattern(self.kind, params)
        return NormalValue(Normal(pattern, self.amount, self.to_pattern,
                                  self.frequency, self.phase, self.wave, self.exponent,
                                  self.accuracy, self.slope_map, self.normal_map,
                                  self.scale_bumps, self.span, self.warps), features)


#: crackle's own modifiers (renderer.patterns.noisy's crackle parameters).
_CRACKLE_ITEMS = frozenset({"metric", "form", "offset", "solid"})
#: Each warp drawn, and the items that may follow its type (Parse_Warp).
_WARP_ITEMS = {
    "turbulence": ("octaves", "omega", "lambda"),
    "repeat": ("offset", "flip"),
    "black_hole": ("strength", "falloff", "inverse", "type", "repeat", "turbulence"),
    "planar": (),
    "cylindrical": ("orientation", "dist_exp"),
    "spherical": ("orientation", "dist_exp"),
    "toroidal": ("orientation", "dist_exp", "major_radius"),
    "cubic": (),
}


def _checked_black_hole(params: dict) -> None:
    """POV-Ray's Check_BH_Parameters on a black hole's ``params``, in place: along each
    axis it repeats on, the centre at least one radius from 0 and the repeat at least
    the centre plus the radius plus the turbulence (a repeat below EPSILON ignored)."""
    if params["repeat"] is None:
        return
    repeat, center = params["repeat"].copy(), params["center"].copy()
    uncertainty = params["turbulence"] if params["turbulence"] is not None else np.zeros(3)
    radius = params["radius"]
    for axis in range(3):
        if repeat[axis] > 0.0:
            center[axis] = max(center[axis], radius)
            repeat[axis] = max(repeat[axis], center[axis] + radius + uncertainty[axis])
            if repeat[axis] < EPSILON:
                repeat[axis] = 0.0
    params["repeat"], params["center"] = repeat, center


#: Normal patterns of POV-Ray's that ddrc reads but does not draw yet.
_NORMAL_ONLY_NOT_DRAWN = frozenset({"facets"})
#: The modifiers of a fractal pattern, and the highest type of each.
_FRACTAL_TYPES = {"interior": 6, "exterior": 8}
_FRACTAL_ITEMS = frozenset({"exponent", *_FRACTAL_TYPES})
#: The fractal patterns drawn (renderer.patterns.geometric).
_FRACTAL_KINDS = frozenset({"mandel", "magnet1_mandel", "magnet2_mandel"})
#: The items of a pigment after its colour (grammar rule ``pigment_item``).
_PIGMENT_ITEMS = frozenset({"pattern", "pattern_setting", "pattern_transform",
                            "other_pattern_item", "color_map", "pigment_map"})
_COMPONENTS = frozenset({"RED", "GREEN", "BLUE", "FILTER", "TRANSMIT"})
#: A pattern's classic turbulence and noise settings (renderer.patterns.noisy's params).
_NOISE_ITEMS = frozenset({"turbulence", "octaves", "omega", "lambda", "noise_generator",
                          "agate_turb"})
#: Patterns that use frequency and phase inside as well as after (POV-Ray's ripples, waves).
_WAVE_SOURCES = frozenset({"ripples", "waves"})
#: Patterns whose wave is triangle_wave unless another is given (POV-Ray's parser).
_TRIANGLE_WAVE_PATTERNS = frozenset({"marble", "wood"})
#: The colour POV-Ray draws a pigment with in its quick previews (quality 5 and below).
_QUICK_COLOUR = frozenset({"quick_color", "quick_colour"})
#: POV-Ray's largest map (MAX_BLEND_MAP_ENTRIES).
MAX_MAP_ENTRIES = 256
#: Wave keywords -> the renderer's wave names.
_WAVES = {"ramp_wave": "ramp", "triangle_wave": "triangle", "sine_wave": "sine",
          "scallop_wave": "scallop", "cubic_wave": "cubic", "poly_wave": "poly"}
#: Pattern keywords of one word, read as patterns (ddrlang.scene.Pattern) whose
#: functions are the renderer's (renderer.patterns.PATTERNS): the renderer names those
#: it does not have yet.  Their modifiers (turbulence, crackle's form ...) are features.
FUNCTION_PATTERNS = frozenset("""
agate bozo bumps cells crackle dents granite marble quilted ripples spotted waves wood wrinkles
""".split())
#: Pattern keywords that ddrc reads but does not model yet (arguments or a syntax of
#: their own): each is a feature.
NOT_DRAWN_PATTERNS = frozenset("""
aoi cubic density_file facets function image_pattern julia object pavement
square triangular uv_mapping
""".split())
#: The texture patterns of listed textures that a texture block starts with.
_TEXTURE_LISTS = frozenset({"tiles", "material_map"})
#: The tilings the renderer draws (renderer.patterns.tilings): 1 to 10.
_DRAWN_TILINGS = range(1, 11)
#: POV-Ray's default maps (``source/backend/texture/pigment.cpp``): (value, rgb) entries.
_GREY_MAP = ((0.0, (0.0, 0.0, 0.0)), (1.0, (1.0, 1.0, 1.0)))
_DEFAULT_MAPS = {
    "radial": ((0.0, (0.0, 1.0, 1.0)), (0.333, (1.0, 1.0, 0.0)), (0.666, (1.0, 0.0, 1.0)),
               (1.0, (0.0, 1.0, 1.0))),
    "mandel": ((0.001, (0.0, 0.0, 0.0)), (0.001, (0.0, 1.0, 1.0)), (0.012, (1.0, 1.0, 0.0)),
               (0.015, (1.0, 0.0, 1.0)), (0.1, (0.0, 1.0, 1.0))),
    "bozo": ((0.4, (1.0, 1.0, 1.0)), (0.4, (0.0, 1.0, 0.0)), (0.6, (0.0, 1.0, 0.0)),
             (0.6, (0.0, 0.0, 1.0)), (0.8, (0.0, 0.0, 1.0)), (0.8, (1.0, 0.0, 0.0))),
    "wood": ((0.6, (0.666, 0.312, 0.2)), (0.6, (0.4, 0.1333, 0.066))),
    "agate": ((0.0, (1.0, 1.0, 1.0)), (0.5, (0.95, 0.75, 0.5)), (0.5, (0.9, 0.7, 0.5)),
              (0.6, (0.9, 0.7, 0.4)), (0.6, (1.0, 0.7, 0.4)), (1.0, (0.6, 0.3, 0.0))),
    "marble": ((0.0, (0.9, 0.8, 0.8)), (0.9, (0.9, 0.08, 0.08)), (0.9, (0.0, 0.0, 0.0))),
}
#: checker, hexagon and brick: how many colours they list, and POV-Ray's defaults.
_LISTED = {
    "checker": (2, ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0))),
    "hexagon": (3, ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0))),
    "brick": (2, ((0.5, 0.5, 0.5), (0.6, 0.15, 0.15))),
}


def _pigment_feature(token: Token) -> str:
    if token.type in ("FILTER", "TRANSMIT"):
        return "a transparent pigment"
    return f"the pigment pattern '{token}'"


def _scaled_albedos(finish: Finish, albedo: set[str]) -> Finish:
    """``finish`` with the amounts named in ``albedo`` turned from albedos into POV-Ray's
    factors, by the block's final exponents (Parse_Finish's end: an albedo of 1 scatters
    all the light back)."""
    changes = {}
    if "diffuse" in albedo:
        scale = (finish.brilliance + 1.0) / 2.0
        changes.update(diffuse=finish.diffuse * scale, diffuse_back=finish.diffuse_back * scale)
    if "phong" in albedo:
        changes["phong"] = finish.phong * (finish.phong_size + 1.0) / 2.0
    if "specular" in albedo:
        exponent = 1.0 / finish.roughness if finish.roughness != 0.0 else 0.0
        changes["specular"] = finish.specular * (exponent + 2.0) / (
            4.0 * (2.0 - 2.0 ** (-exponent / 2.0)))
    return replace(finish, **changes)
