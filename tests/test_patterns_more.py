"""The patterns of the surface and the tilings against POV-Ray 3.7 (docs/patterns.md).

``slope`` reads the normal at the hit (the perturbed one under a ``normal { }`` of
the same texture, the surface's own in a texture pattern), turned towards the ray,
and the point along its ``altitude``; ``tiling N`` fills the X-Z plane with tiles.
Each case's colours include the declared variables A, B and C.  The symbolic render
at the scene's colours must equal ``povray +FE -A`` at 160x120 on at least 99.9% of
the pixels (2e-3 relative + 1e-4 absolute), and ``evaluate()`` at changed colours
must equal a render of the changed scene to 1e-9.
"""
from __future__ import annotations

import numpy as np
import pytest
from ball_and_slab import ball_and_slab, case_tests, header
from rerender import assert_evaluate_is_rerender
from test_image_map import write_bare_png

import ddrlang
from ddrlang.errors import DdrError
from renderer import render
from renderer.drawable import undrawn
from renderer.povray import disagreeing, render_povray

_COLOURS = """#declare A = rgb <0.9, 0.35, 0.1>;
#declare B = rgb <0.2, 0.4, 0.9>;
#declare C = rgb <0.3, 0.8, 0.4>;
"""
_MAP = "color_map { [0 A] [0.5 B] [1 C] }"


def on_ball_and_slab(body: str, declared: str = "") -> str:
    """The ball and the slab of ball_and_slab.py with ``body``, before its floor and
    wall, after A, B, C and the ``declared`` colours."""
    return ball_and_slab(header(_COLOURS + declared), body)


def tiled_floor(pigment: str) -> str:
    """A floor seen from above with the pigment ``pigment``."""
    return f"""#version 3.7;
global_settings {{ assumed_gamma 1.0 }}
camera {{ location <0, 6, -5> look_at <0, 0, 0> angle 50 }}
light_source {{ <4, 10, -5> rgb 1 }}
{_COLOURS}plane {{ y, 0 pigment {{ {pigment} }} }}
"""


_TILE_MAP = "color_map { [0 A] [0.3 B] [0.6 C] [0.9 rgb 1] [1 rgb 0] }"
_MOVED = "scale 0.6 rotate y*20 translate <0.13, 0, 0.07>"
_NEW = {"A": [0.2, 0.3, 0.9], "B": [0.9, 0.9, 0.2]}

#: id -> (scene text, colours changed for the evaluate() test)
CASES: dict[str, tuple[str, dict]] = {
    # the simple syntax: the angle of the normal to y
    "slope_simple": (on_ball_and_slab(f"pigment {{ slope y {_MAP} }}"), _NEW),
    # a slope range, and an altitude with its range: their shares by the vectors' lengths
    "slope_ranges_and_altitude": (on_ball_and_slab(
        f"pigment {{ slope {{ -x*3, 0.2, 0.8 altitude y, 0.1, 1.5 }} {_MAP} }}"), _NEW),
    # point_at: the angle of the normal to the direction from the hit to the point
    "slope_point_at": (on_ball_and_slab(
        f"pigment {{ slope {{ point_at <3, 5, -4> }} {_MAP} scale 2 }}"), _NEW),
    # a texture pattern, its altitude measured in its scaled space
    "slope_texture_map": (on_ball_and_slab(
        "texture { slope { <1, 2, 0.5> altitude z } texture_map { [0.3 pigment { A }] "
        "[0.6 pigment { B } finish { phong 1 }] [0.8 pigment { C }] } scale 0.5 }"),
        {"A": [0.2, 0.9, 0.9], "C": [0.9, 0.1, 0.5]}),
    # under a normal of the same texture the slope is the perturbed normal's
    "slope_under_a_normal": (on_ball_and_slab(
        f"pigment {{ slope y {_MAP} }} normal {{ bumps 0.8 scale 0.2 }}"), _NEW),
    # a layer's normal { } is what the slope of a layer under it reads (PNormal)
    "slope_under_a_bumpy_layer": (on_ball_and_slab(
        f"texture {{ pigment {{ slope y {_MAP} }} }} texture {{ pigment {{ rgbt <1, 1, 1, 0.7> }} "
        "normal { bumps 1.5 scale 0.15 } } texture { pigment { rgbt <1, 0.5, 1, 0.8> } }"),
        _NEW),
    # in a texture_map POV-Ray shades the entry above the value first: the slope of
    # the entry below then reads the normal its textures' normal { } left (slopemt_37.pov)
    "slope_after_a_bumpy_texture": (on_ball_and_slab(
        "texture { gradient y texture_map { [0.1 Sloped] [0.9 Sloped] } scale 2 }",
        "#declare Sloped = texture { slope y texture_map { [0.4 pigment { A } normal { "
        "bumps 1.2 scale 0.1 }] [0.6 pigment { B }] [0.8 pigment { C }] } }\n"), _NEW),
    # a pigment_pattern's pigment reads the surface too, as a pigment and as a normal
    "slope_in_a_pigment_pattern": (on_ball_and_slab(
        f"pigment {{ pigment_pattern {{ slope {{ y, 0.2, 0.9 }} }} {_MAP} }} "
        "normal { pigment_pattern { slope { x altitude y } } 0.7 scale 0.4 }"), _NEW),
    # slope as a normal: the slope is the same at the gradient's four corners, the
    # altitude bends the normal
    "slope_as_a_normal": (on_ball_and_slab(
        "pigment { A } normal { slope { y, 0, 1 altitude x } 0.6 scale 0.3 }"),
        {"A": [0.2, 0.9, 0.3]}),
    # a see-through slope: the floor through it and its shadows (the normal at each
    # crossing turned against the shadow ray)
    "slope_transparent": (on_ball_and_slab(
        "pigment { slope { y, 0.3, 0.9 } color_map { [0 F] [1 T] } }",
        "#declare F = rgbf <0.9, 0.35, 0.1, 0.8>;\n#declare T = rgbt <0.3, 0.8, 0.4, 0.6>;\n"),
        {"F": [0.9, 0.9, 0.2], "T": [0.2, 0.2, 0.9]}),
    # without a surface (a sky) slope is 0
    "slope_in_the_sky": (on_ball_and_slab("pigment { C }")
                         + f"sky_sphere {{ pigment {{ slope y {_MAP} }} }}\n",
                         {"A": [0.1, 0.9, 0.1], "C": [0.9, 0.5, 0.5]}),
}
CASES |= {f"tiling_{n}": (tiled_floor(f"tiling {n} {_TILE_MAP} {_MOVED}"), _NEW)
          for n in range(1, 11)}
CASES["tiling_texture_map"] = (tiled_floor("C").replace(
    "pigment { C }", "texture { tiling 3 texture_map { [0.2 pigment { A }] [0.5 pigment { B }] "
    "[0.8 pigment { C } finish { phong 1 }] } scale 0.5 }"), _NEW)
CASES |= {
    # tiles: a checker of the first texture (1) and the one after tile2 (0), each with
    # its finish and normal, moved by the transforms after it
    "tiles": (on_ball_and_slab(
        "texture { tiles { texture { pigment { A } finish { phong 1 } } tile2 texture { "
        "pigment { B } normal { bumps 0.5 scale 0.1 } } } scale 0.5 rotate y*30 }"), _NEW),
    # the textures of a tile are layers, the later over the earlier; a tile may be a
    # texture pattern
    "tiles_layered": (on_ball_and_slab(
        "texture { tiles { texture { pigment { C } } texture { pigment { checker "
        "rgbt <1, 1, 1, 1>, rgb <0.9, 0.9, 0.2> scale 0.1 } } tile2 texture { gradient y "
        "texture_map { [0.2 pigment { A }] [0.8 pigment { B } finish { specular 0.5 }] } } "
        "} scale 0.7 }"), {"A": [0.2, 0.9, 0.9], "C": [0.9, 0.1, 0.5]}),
}

(parse, test_case_matches_povray,
 test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene) = case_tests(
    CASES, "patterns_more.pov")


#: the material_map cases: (image writer, texture) on the ball and slab
_TEXTURES = ("texture { pigment { A } finish { phong 1 } } "
             "texture { pigment { B } normal { ripples 0.8 frequency 5 } } "
             "texture { pigment { gradient y color_map { [0 C] [1 A] } } finish { reflection 0.3 } }")


def _palette_image(path):
    """Indices 0 to 5 of a palette in blocks: 3, 4 and 5 are past the three textures."""
    y, x = np.mgrid[0:12, 0:16]
    palette = np.array([[200, 0, 0], [0, 200, 0], [0, 0, 200], [90, 90, 90], [9, 9, 9],
                        [250, 250, 250]])
    write_bare_png(path, (x // 3 + 2 * (y // 4)) % 6, palette)


def _rgb_image(path):
    """No palette: the red channel times 255 is the index (0, 1, 2, 4)."""
    y, x = np.mgrid[0:12, 0:16]
    pixels = np.zeros((12, 16, 3))
    pixels[..., 0] = np.array([0, 1, 2, 4])[(x // 4 + y // 3) % 4] / 255.0
    pixels[..., 1] = 0.8
    write_bare_png(path, pixels)


MATERIAL_MAPS = {
    "palette_planar": (_palette_image, f"material_map {{ png \"map.png\" {_TEXTURES} }} "
                       "scale 1.6 translate <-1.2, 0.1, 0>"),
    "rgb_spherical_once": (_rgb_image, f"material_map {{ \"map.png\" map_type 1 once "
                           f"{_TEXTURES} }} rotate y*40"),
}


@pytest.mark.povray
@pytest.mark.parametrize("case", sorted(MATERIAL_MAPS))
def test_material_map_matches_povray(case, tmp_path):
    writer, texture = MATERIAL_MAPS[case]
    writer(tmp_path / "map.png")
    text = on_ball_and_slab(f"texture {{ {texture} }}")
    parse = lambda width, height: ddrlang.parse(text, str(tmp_path / "scene.pov"), width,
                                                height)
    image = render(parse(160, 120)).evaluate()
    reference = render_povray(text, 160, 120, include_dirs=(str(tmp_path),)).image
    bad = disagreeing(image, reference)
    assert bad.mean() <= 0.001, f"{int(bad.sum())} pixels differ"
    assert_evaluate_is_rerender(lambda: parse(80, 60), _NEW)


@pytest.mark.parametrize("pigment, message", [
    ("slope { point_at <1, 2, 3> altitude y }", "'altitude' cannot be used with 'point_at'"),
    ("slope { 0 altitude 0 }", "needs a slope or an altitude vector of non-zero length"),
    ("slope { y, 0, 1, 2 }", "at most two floats"),
    ("tiling 300", "the tiling number must be 1 to 27"),
    ("tiling", "'tiling' takes the number of its tiling"),
])
def test_bad_patterns_are_errors_with_places(pigment, message):
    text = f"sphere {{ 0, 1 pigment {{ {pigment} }} }}"
    with pytest.raises(DdrError, match=message) as raised:
        ddrlang.parse(text, "bad.pov", 8, 6)
    assert raised.value.line == 1 and raised.value.column > 1


def test_tilings_not_drawn_yet_are_named():
    scene = ddrlang.parse("plane { y, 0 pigment { tiling 11 } }", "t.pov", 8, 6)
    assert [f.name for f in undrawn(scene)] == ["the tiling pattern 11"]


@pytest.mark.parametrize("texture, message", [
    ("tiles { tile2 texture { pigment { rgb 1 } } }", "'tiles' needs a texture before 'tile2'"),
    ("tiles { texture { pigment { rgb 1 } } tile2 }", "'tiles' needs a texture after 'tile2'"),
    ("tiles { texture { } tile2 texture { } } pigment { rgb 1 }",
     "after 'tiles' a texture takes only transforms"),
    ("pigment { rgb 1 } tiles { texture { } tile2 texture { } }",
     "'tiles' must come first in its texture"),
])
def test_bad_texture_lists_are_errors_with_places(texture, message):
    text = f"sphere {{ 0, 1 texture {{ {texture} }} }}"
    with pytest.raises(DdrError, match=message) as raised:
        ddrlang.parse(text, "bad.pov", 8, 6)
    assert raised.value.line == 1 and raised.value.column > 1
