"""``image_map`` and ``bump_map`` (issue 21): an image's colours, as constants, on
planes, spheres, cylinders and tori, and its greys bending normals, against POV-Ray's
pictures at 160x120.  The test images are
written here: with OpenImageIO (its PNGs say sRGB, or name a gamma), and, for a
PNG that says nothing of its gamma or holds a palette, byte by byte."""
from __future__ import annotations

import struct
from dataclasses import replace
import zlib

import numpy as np
import pytest

import ddrlang
from ddrlang.errors import DdrError
from renderer import render
from renderer.drawable import undrawn
from renderer.povray import disagreeing, render_povray
from rerender import assert_evaluate_is_rerender

WIDTH, HEIGHT = 160, 120


def image_pixels(channels: int = 3, rows: int = 12, columns: int = 16) -> np.ndarray:
    """A small image with smooth ramps, sharp edges and an alpha that varies."""
    y, x = np.mgrid[0:rows, 0:columns]
    image = np.zeros((rows, columns, channels))
    image[..., 0] = x / (columns - 1)
    image[..., 1 % channels] = np.where((x // 4 + y // 3) % 2 == 0, 0.9, 0.15)
    if channels >= 3:
        image[..., 2] = y / (rows - 1)
    if channels in (2, 4):
        image[..., -1] = np.clip(0.2 + 0.8 * ((x + y) % 5) / 4, 0.0, 1.0)
    return image


def write_oiio(path, pixels: np.ndarray, bits: int = 8, **attributes) -> None:
    import OpenImageIO as oiio

    rows, columns, channels = pixels.shape
    kind = "uint16" if bits == 16 else "uint8"
    spec = oiio.ImageSpec(columns, rows, channels, kind)
    spec.attribute("oiio:UnassociatedAlpha", 1)  # the colours as given, not divided by alpha
    for name, value in attributes.items():
        spec.attribute(name.replace("_", ":", 1), value)
    top = 65535 if bits == 16 else 255
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), spec)
    out.write_image(np.round(pixels * top).astype(np.uint16 if bits == 16 else np.uint8))
    out.close()


def _chunk(kind: bytes, data: bytes) -> bytes:
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def write_bare_png(path, pixels: np.ndarray, palette: np.ndarray | None = None,
                   depth: int = 8) -> None:
    """A PNG with no gamma chunk: rgb, or indices into ``palette``; of 8 bits, or of
    16 (``depth``), whose ``pixels`` are then the stored integers."""
    rows, columns = pixels.shape[:2]
    colour_type = 3 if palette is not None else 2
    if depth == 16:
        data = pixels.astype(">u2")
    else:
        data = (np.round(pixels * 255).astype(np.uint8) if palette is None
                else pixels.astype(np.uint8))
    raw = b"".join(b"\x00" + data[r].tobytes() for r in range(rows))
    text = b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", struct.pack(">IIBBBBB", columns, rows, depth,
                                                              colour_type, 0, 0, 0))
    if palette is not None:
        text += _chunk(b"PLTE", palette.astype(np.uint8).tobytes())
    path.write_bytes(text + _chunk(b"IDAT", zlib.compress(raw)) + _chunk(b"IEND", b""))


def header(version: str = "3.7", settings: str = "assumed_gamma 1.0") -> str:
    return f"""#version {version};
global_settings {{ {settings} }}
camera {{ location <0.5, 0.6, -2.2> look_at <0.5, 0.5, 0> angle 50 }}
light_source {{ <2, 4, -5> rgb 1 }}
#declare Back = rgb <0.2, 0.5, 0.3>;
#declare Lamp = rgb <0.9, 0.8, 0.7>;
background {{ rgb <0.1, 0.15, 0.3> }}
"""


def plane_scene(image_map: str, **header_args) -> str:
    return header(**header_args) + f"""
plane {{ z, 0 pigment {{ image_map {{ {image_map} }} }} finish {{ ambient 0.3 }} }}
"""


BEHIND = """plane { z, 1 pigment { checker Back, Lamp scale 0.25 } }
"""

#: id -> (image file writer, scene text).  Each names the image "image.png".
CASES: dict[str, tuple] = {
    "planar_srgb": ("srgb", plane_scene('png "image.png"')),
    "planar_interpolate_2": ("srgb", plane_scene('png "image.png" interpolate 2')),
    "planar_interpolate_3": ("srgb", plane_scene('png "image.png" interpolate 3')),
    "planar_interpolate_4": ("srgb", plane_scene('png "image.png" interpolate 4')),
    "planar_transformed_turbulence": ("srgb", header() + """
plane { z, 0 pigment { image_map { png "image.png" interpolate 2 } scale <0.6, 0.4, 1>
        rotate z*20 translate <0.2, 0.1, 0> turbulence 0.1 } finish { ambient 0.3 } }
"""),
    "planar_once": ("srgb", header() + BEHIND + """
plane { z, 0 pigment { image_map { png "image.png" once } scale 0.6 translate 0.2 } }
"""),
    "spherical": ("srgb", header() + """
sphere { <0.5, 0.5, 0.3>, 0.6 pigment { image_map { png "image.png" map_type 1
         interpolate 2 } rotate y*60 } }
"""),
    "cylindrical_once": ("srgb", header() + BEHIND + """
cylinder { 0, y, 0.4 open pigment { image_map { png "image.png" map_type 2 once } }
           rotate y*-30 translate <0.5, 0, 0.2> }
"""),
    "torus": ("srgb", header() + """
torus { 1, 0.4 pigment { image_map { png "image.png" map_type 5 interpolate 4 } }
        scale 0.4 rotate x*-60 translate <0.5, 0.5, 0.3> }
"""),
    "gamma_override": ("srgb", plane_scene('png "image.png" gamma 2.2')),
    "gamma_srgb_on_a_gama_file": ("gamma_1_8", plane_scene('png "image.png" gamma srgb')),
    "gama_chunk": ("gamma_1_8", plane_scene('png "image.png"')),
    "no_chunk_is_srgb": ("bare", plane_scene('"image.png"')),
    "version_3_6_assumed_gamma_2_2": ("bare", plane_scene(
        'png "image.png"', version="3.6", settings="assumed_gamma 2.2")),
    "srgb_chunk_in_working_gamma_2_2": ("srgb", plane_scene(
        'png "image.png"', settings="assumed_gamma 2.2")),
    "gamma_correction_off": ("bare", plane_scene('png "image.png"', version="3.6",
                                                 settings="max_trace_level 5")),
    "sixteen_bits": ("sixteen_bits", plane_scene('png "image.png" interpolate 2')),
    "palette": ("palette", plane_scene('png "image.png"')),
    "filter_and_transmit_all": ("srgb", header() + BEHIND + """
plane { z, 0 pigment { image_map { png "image.png" filter all 0.5 transmit all 0.2 } } }
"""),
    "alpha": ("alpha", header() + BEHIND + """
plane { z, 0 pigment { image_map { png "image.png" interpolate 2 } } }
"""),
    "in_a_pigment_map": ("srgb", header() + """
plane { z, 0 pigment { gradient x pigment_map { [0.3 image_map { png "image.png" }]
        [0.7 Lamp] } } }
"""),
    # bump_map: the image's greys (or palette indices) as heights that bend the normal
    "bump_map": ("srgb", header() + """
plane { z, 0 pigment { Back } normal { bump_map { png "image.png" bump_size 3 } }
        finish { phong 0.6 } }
"""),
    "bump_map_interpolate_2_rotated": ("sixteen_bits", header() + """
plane { z, 0 pigment { Lamp } normal { bump_map { png "image.png" interpolate 2 bump_size 2 }
        scale 0.7 rotate z*15 } finish { specular 0.5 } }
"""),
    "bump_map_use_index": ("palette", header() + """
plane { z, 0 pigment { Back } normal { bump_map { png "image.png" use_index } bump_size 0.3 }
        finish { phong 0.5 } }
"""),
    "bump_map_spherical_once_gamma": ("srgb", header() + BEHIND + """
sphere { <0.5, 0.5, 0.3>, 0.6 pigment { Lamp } finish { phong 0.8 }
         normal { bump_map { png "image.png" gamma 2.2 map_type 1 once interpolate 4
                  bump_size 4 } rotate y*40 } }
"""),
}

WRITERS = {
    "srgb": lambda path: write_oiio(path, image_pixels()),
    "gamma_1_8": lambda path: write_oiio(path, image_pixels(), oiio_ColorSpace="GammaCorrected1.8",
                                         oiio_Gamma=1.8),
    "bare": lambda path: write_bare_png(path, image_pixels()),
    "sixteen_bits": lambda path: write_oiio(path, image_pixels(), bits=16),
    "alpha": lambda path: write_oiio(path, image_pixels(4)),
    "palette": lambda path: write_bare_png(
        path, (np.arange(12 * 16).reshape(12, 16) // 7) % 5,
        palette=np.array([[250, 20, 30], [20, 200, 40], [10, 30, 220], [240, 240, 10],
                          [90, 90, 90]])),
}


def _scene(case: str, tmp_path, width: int = WIDTH, height: int = HEIGHT):
    writer, text = CASES[case]
    WRITERS[writer](tmp_path / "image.png")
    return text, lambda: ddrlang.parse(text, str(tmp_path / "scene.pov"), width, height)


@pytest.mark.povray
@pytest.mark.parametrize("case", list(CASES))
def test_image_map_matches_povray(case, tmp_path):
    text, parse = _scene(case, tmp_path)
    scene = parse()
    assert not undrawn(scene)
    image = render(scene).evaluate()
    reference = render_povray(text, WIDTH, HEIGHT, include_dirs=(str(tmp_path),)).image
    bad = disagreeing(image, reference)
    assert bad.sum() <= 0.001 * WIDTH * HEIGHT, f"{bad.sum()} pixels differ from povray"


@pytest.mark.parametrize("case", ["gamma_override", "gama_chunk", "no_chunk_is_srgb",
                                  "version_3_6_assumed_gamma_2_2", "gamma_correction_off"])
def test_each_gamma_rule_changes_the_picture(case, tmp_path):
    """Each gamma case differs from the same image decoded as sRGB (``gamma srgb``) on
    most pixels, beyond the tolerance of the comparisons with POV-Ray (so those tell
    the rules apart); a PNG that says nothing is sRGB."""
    text, parse = _scene(case, tmp_path, 80, 60)
    image = render(parse()).evaluate()
    as_srgb = text.replace(" gamma 2.2", "").replace('"image.png"', '"image.png" gamma srgb')
    (tmp_path / "srgb.pov").write_text(as_srgb)
    other = render(ddrlang.parse(as_srgb, str(tmp_path / "srgb.pov"), 80, 60)).evaluate()
    if case == "no_chunk_is_srgb":
        np.testing.assert_allclose(image, other, atol=1e-12)
    else:
        assert disagreeing(image, other).mean() > 0.5  # beyond the povray tests' tolerance


@pytest.mark.parametrize("case", ["filter_and_transmit_all", "alpha", "in_a_pigment_map",
                                  "bump_map"])
def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene(case, tmp_path):
    _, parse = _scene(case, tmp_path, 80, 60)
    assert_evaluate_is_rerender(parse, {"Back": [0.9, 0.1, 0.6], "Lamp": [0.1, 0.9, 0.2]})


def test_the_image_colours_are_constants(tmp_path):
    """The image's unit leaves are constant symbols: no fit can change them."""
    _, parse = _scene("alpha", tmp_path, 8, 6)
    scene = parse()
    pigment = scene.objects[-1].texture.pigment
    ids = {sid for leaf in pigment.leaves() for _, sid in leaf.terms}
    assert len(ids) == 5
    assert not ids & {symbol.id for symbol in scene.colors.values()}


@pytest.mark.parametrize("image_map, message", [
    ('png "missing.png"', "neither the scene's folder nor the library path"),
    ('png "image.png" map_type 3', "map_type 3 is not one of POV-Ray's"),
    ('png "image.png" interpolate 1', "interpolate 1 is not one of POV-Ray's"),
    ('png "image.png" gamma -1', "gamma must be positive"),
    ('png "image.png" once 3', "not an image_map option"),
    ('png "image.png" quilted', "not an image_map option"),
    ('df3 "image.png"', "'df3' is not an image type"),
])
def test_a_bad_image_map_is_an_error_at_its_place(image_map, message, tmp_path):
    WRITERS["srgb"](tmp_path / "image.png")
    with pytest.raises(DdrError, match=message) as caught:
        ddrlang.parse(plane_scene(image_map), str(tmp_path / "scene.pov"), 8, 6)
    assert caught.value.line == 9


def test_a_colour_map_after_an_image_map_is_an_error(tmp_path):
    WRITERS["srgb"](tmp_path / "image.png")
    text = plane_scene('png "image.png" } color_map { [0 Back] [1 Lamp]')
    with pytest.raises(DdrError, match="cannot be used with 'image_map'"):
        ddrlang.parse(text, str(tmp_path / "scene.pov"), 8, 6)


def test_what_is_not_drawn_yet_is_a_feature_by_name(tmp_path):
    write_bare_png(tmp_path / "image.png", np.zeros((2, 2)), palette=np.zeros((2, 3)))
    scene = ddrlang.parse(plane_scene('png "image.png" filter 1, 0.5 repeat <2, 2>'),
                          str(tmp_path / "scene.pov"), 8, 6)
    assert [f.name for f in undrawn(scene)] == [
        "a 'filter' of one palette index of an image_map", "'repeat' in an image_map"]


@pytest.mark.parametrize("case", [c for c in CASES if c.startswith("bump_map")])
def test_the_bump_maps_bend_the_normals(case, tmp_path):
    """Without its normal each bump_map case differs on 5% of its pixels at least."""
    _, parse = _scene(case, tmp_path, 80, 60)
    image = render(parse()).evaluate()
    plain = parse()
    for obj in plain.objects:
        obj.texture = replace(obj.texture, normal=None)
    changed = disagreeing(image, render(plain).evaluate()).mean()
    assert changed > 0.05, f"{changed:.1%} of the pixels show the normal"
