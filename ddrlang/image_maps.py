"""Reading ``image_map { [TYPE] "file" [gamma G] options }`` (POV-Ray 3.7's Parse_Image
and Parse_Image_Map, ``source/backend/parser/parstxtr.cpp``) into the parameters of the
renderer's ``image_map`` pattern (``renderer.patterns.image_map``).

The image's colours are constants: the pigment is a pattern pigment whose leaves are
the unit colours red, green and blue (and, where the image can be transparent, a
black filter and a black transmit leaf), weighted at each hit by the image's
rgb(ft) there, so that a pixel stays a polynomial in the scene's other colours.
"""
from __future__ import annotations

from pathlib import Path

from lark import Token, Tree

from ddrlang.errors import DdrValueError
from ddrlang.evaluate_expressions import number_text
from ddrlang.scene import Color

#: The image types POV-Ray names (Parse_Image), and those OpenImageIO does not read
#: (POV-Ray's fractal ``pot`` files, Amiga ``iff``, ``sys``: the system's own).
IMAGE_TYPES = frozenset("gif tga iff ppm pgm png jpeg tiff sys exr hdr pot bmp".split())
UNREAD_IMAGE_TYPES = frozenset("pot iff sys".split())
#: map_type values: planar, spherical, cylindrical, torus (POV-Ray's Parse_Image_Map).
MAP_TYPES = frozenset({0, 1, 2, 5})
#: interpolate values: none, bilinear, bicubic, normalized distance.
INTERPOLATIONS = frozenset({0, 2, 3, 4})
#: Options that take no value, and those of bump maps and image patterns only.
_FLAGS = frozenset({"once", "use_index", "use_color", "use_colour", "use_alpha"})
#: Options ddrc reads but does not draw yet.
_NOT_DRAWN = frozenset({"repeat", "offset", "premultiplied"})
#: The language version from which POV-Ray decodes images by their own gamma.
GAMMA_37 = 3.7


def find_image(evaluator, name_node, what: str) -> Path:
    """The image file a scene names, found as an include file is (the scene's folder,
    then the library path), or a DdrValueError at its name."""
    name = evaluator.string_value(name_node)
    path = evaluator.stream.find_include(name, evaluator.stream.files[0])
    if path is None:
        raise evaluator.error(DdrValueError, f"{what} '{name}' is in neither the scene's "
                              "folder nor the library path", name_node)
    return path


def image_type(evaluator, kind_node) -> str | None:
    """The image type written before the file name (None: none written)."""
    if kind_node is None:
        return None
    word = str(kind_node)
    if word not in IMAGE_TYPES:
        raise evaluator.error(DdrValueError, f"'{word}' is not an image type of POV-Ray's "
                              f"({', '.join(sorted(IMAGE_TYPES))})", kind_node)
    return word


def _channels(path: Path, evaluator, where) -> int:
    """How many channels the image has (its header, read with OpenImageIO)."""
    import OpenImageIO as oiio

    image = oiio.ImageInput.open(str(path))
    if image is None:
        raise evaluator.error(DdrValueError, f"cannot read the image '{path.name}': "
                              f"{oiio.geterror()}", where)
    channels = image.spec().nchannels
    image.close()
    return channels


def gamma_params(evaluator, override: float | None) -> dict:
    """How the image's values become the scene's working values, by POV-Ray's gamma
    mode when it reads the image: ``decode_gamma`` (0: sRGB), whether it overrides
    what the file says (``gamma_override``), and the ``working_gamma`` the decoded
    light is encoded with (``assumed_gamma``)."""
    assumed = evaluator.assumed_gamma
    modern = evaluator.version_set and evaluator.version >= GAMMA_37
    if override is not None:
        working = assumed[0] if assumed is not None else 1.0
        return {"gamma_override": 1.0, "decode_gamma": override, "working_gamma": working}
    if assumed is not None:  # POV-Ray 3.6's rule: a file that says nothing is in G
        decode = 0.0 if evaluator.version >= GAMMA_37 else assumed[0]
        return {"gamma_override": 0.0, "decode_gamma": decode, "working_gamma": assumed[0]}
    if modern:
        return {"gamma_override": 0.0, "decode_gamma": 0.0, "working_gamma": 1.0}
    # gamma correction off: the stored values as they are
    return {"gamma_override": 1.0, "decode_gamma": 1.0, "working_gamma": 1.0}


def image_map_pattern(evaluator, arguments: list, item: Tree):
    """The ``image_map`` pattern's parameters, its leaf colours (``(value, Color)``
    entries) and the features of it ddrc does not draw yet."""
    params, features, override, _ = _image_block(evaluator, arguments, "image_map")
    params |= gamma_params(evaluator, override)
    transparent = (params["once"] or params["filter_all"] or params["transmit_all"]
                   or _channels(Path(params["image"]), evaluator, arguments[0]) in (2, 4))
    return params, image_leaves(evaluator, bool(transparent)), features


def bump_map_pattern(evaluator, arguments: list, item: Tree):
    """The ``bump_map`` normal pattern's parameters, its ``bump_size`` (None: not
    given) and the features of it ddrc does not draw yet.  POV-Ray reads a bump map's
    values as stored unless ``gamma`` says how to decode them (Parse_Image without
    gamma correction)."""
    params, features, override, amount = _image_block(evaluator, arguments, "bump_map")
    params |= {"gamma_override": 1.0, "decode_gamma": 1.0 if override is None else override,
               "working_gamma": 1.0}
    return params, amount, features


def material_map_pattern(evaluator, arguments: list, item: Tree):
    """The ``material_map`` texture pattern's parameters and the features of it ddrc
    does not draw yet.  POV-Ray reads the image as stored (Parse_Image without gamma
    correction) and picks a texture by each pixel's palette index, or its red times
    255 in an image without a palette."""
    params, features, override, _ = _image_block(evaluator, arguments, "material_map")
    if params["interpolate"]:
        features += (evaluator.feature("'interpolate' in a material_map", item),)
    params |= {"gamma_override": 1.0, "decode_gamma": 1.0 if override is None else override,
               "working_gamma": 1.0}
    return params, features


def _image_block(evaluator, arguments: list, keyword: str):
    """An image block's file and options: its parameters, features, ``gamma`` (None:
    not given) and ``bump_size`` (None: not given; bump maps only)."""
    source, *options = arguments
    *kind, name_node = source.children
    file_type = image_type(evaluator, kind[0] if kind else None)
    features: tuple = ()
    if file_type in UNREAD_IMAGE_TYPES:
        features += (evaluator.feature(f"an {keyword} of a '{file_type}' image", source),)
    path = find_image(evaluator, name_node, f"the {keyword}'s image")
    params: dict = {"image": str(path), "map_type": 0.0, "once": 0.0, "interpolate": 0.0,
                    "filter_all": 0.0, "transmit_all": 0.0, "use_index": 0.0}
    override = amount = None
    words = [(str(option.children[0]), option) for option in options]
    for at, (word, option) in enumerate(words):
        values = [c for c in option.children[1:] if not _is_word(c)]
        if word == "gamma":
            override = _gamma_override(evaluator, option, values, words[at + 1:at + 2])
        elif word == "srgb":
            if not (at and words[at - 1][0] == "gamma" and not words[at - 1][1].children[1:]):
                raise evaluator.error(DdrValueError, "'srgb' here must follow 'gamma'", option)
        elif word in ("map_type", "interpolate"):
            params[word] = _choice(evaluator, word, option, values)
        elif word in ("filter", "transmit") and keyword == "image_map":
            every = [str(c) for c in option.children[1:] if _is_word(c)] == ["all"]
            if not every or len(values) != 1:
                features += (evaluator.feature(f"a '{word}' of one palette index of an "
                                               "image_map", option),)
            else:
                params[f"{word}_all"] = evaluator.float_of(values[0])
        elif word == "bump_size" and keyword == "bump_map" and len(values) == 1:
            amount = evaluator.float_of(values[0])
        elif word in _FLAGS and not values:
            if word in ("once", "use_index"):
                params[word] = 1.0
            elif word != "use_alpha":
                params["use_index"] = 0.0
        elif word in _NOT_DRAWN:
            features += (evaluator.feature(f"'{word}' in an {keyword}", option),)
        else:
            allowed = ("filter, transmit" if keyword == "image_map" else "bump_size")
            raise evaluator.error(DdrValueError, f"'{word}' is not an {keyword} option "
                                  f"(once, interpolate, map_type, {allowed}, gamma, "
                                  "use_index, use_color)", option)
    return params, features, override, amount


def _is_word(node) -> bool:
    return isinstance(node, Token) and node.type == "OTHER_KEYWORD"


def _gamma_override(evaluator, option, values, following) -> float:
    """``gamma G`` (a power law, G > 0) or ``gamma srgb`` (0)."""
    if not values:
        if following and following[0][0] == "srgb":
            return 0.0
        raise evaluator.error(DdrValueError, "'gamma' takes a value or 'srgb'", option)
    value = evaluator.float_of(values[0])
    if not value > 0.0:
        raise evaluator.error(DdrValueError, f"gamma must be positive, not {number_text(value)}",
                              values[0])
    return value


def _choice(evaluator, word: str, option, values) -> float:
    allowed = MAP_TYPES if word == "map_type" else INTERPOLATIONS
    if len(values) != 1:
        raise evaluator.error(DdrValueError, f"'{word}' takes one value", option)
    value = int(evaluator.float_of(values[0]))
    if value not in allowed:
        raise evaluator.error(DdrValueError, f"{word} {value} is not one of POV-Ray's "
                              f"({', '.join(map(str, sorted(allowed)))})", values[0])
    return float(value)


def image_leaves(evaluator, transparent: bool) -> tuple:
    """The unit colours an image's rgb weighs, then black filter and transmit leaves
    when it can be transparent (the renderer weighs them by the image's own)."""
    units = [((1.0, 0.0, 0.0), (0.0, 0.0)), ((0.0, 1.0, 0.0), (0.0, 0.0)),
             ((0.0, 0.0, 1.0), (0.0, 0.0))]
    if transparent:
        units += [((0.0, 0.0, 0.0), (1.0, 0.0)), ((0.0, 0.0, 0.0), (0.0, 1.0))]
    return tuple((0.0, Color(((1.0, evaluator.constant(rgb, ft)),))) for rgb, ft in units)
