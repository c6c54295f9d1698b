"""Textures made of textures against POV-Ray 3.7 (docs/textures.md, "Texture patterns").

``checker texture {A} texture {B}``, ``hexagon``/``brick`` lists, ``PATTERN
texture_map { [v T] ... }`` and ``average``: POV-Ray's ComputeOneTextureColour
shades every texture the pattern mixes at a hit on its own (pigment, finish, normal,
layers, reflection and the ray through it) and sums the results by the pattern's
weights; the textures are evaluated in the pattern's space.  Every case is a small
scene of a ball, a slab and a floor; its colours include the declared variables A,
B and C.  The symbolic render at the scene's colours must equal ``povray +FE -A`` at
160x120 on at least 99.9% of the pixels (2e-3 relative + 1e-4 absolute), and
``evaluate()`` at changed colours must equal a render of the changed scene to 1e-9.
"""
from __future__ import annotations

import numpy as np
import pytest
from ball_and_slab import CAMERA_AND_LIGHTS, THREE_TEXTURES, ball_and_slab, case_tests

from ddrlang.errors import DdrError
from renderer.drawable import undrawn

HEADER = CAMERA_AND_LIGHTS + THREE_TEXTURES


def scene_text(texture: str, header: str = "", floor: str = "pigment { rgb 0.7 }") -> str:
    """A ball and a slab with ``texture``, over a floor."""
    return ball_and_slab(HEADER + header + f"plane {{ y, -0.05 {floor} }}\n", texture)


_INCLUDES = '#include "colors.inc"\n#include "textures.inc"\n#include "stones.inc"\n'

#: id -> (scene text, colours changed for the evaluate() test)
CASES: dict[str, tuple[str, dict]] = {
    # two textures listed after checker, each with its own finish; moved as a whole
    "checker_of_textures": (scene_text(
        "texture { checker texture { TA } texture { TB } scale 0.4 rotate <20, 30, 0> }",
        floor="texture { checker texture { TC } texture { TA } translate x*0.3 }"),
        {"A": [0.2, 0.3, 0.9], "B": [0.9, 0.9, 0.2]}),
    # a texture_map whose textures have patterns and transforms of their own, inside a
    # transformed pattern, on a transformed object
    "texture_map_transformed": (scene_text(
        "texture { gradient x texture_map { [0.2 TA] [0.45 TB scale 2] [0.6 pigment { "
        "radial frequency 6 color_map { [0 C] [1 B] } } finish { phong 1 } rotate x*90] "
        "[0.85 TC] } scale 1.3 rotate z*30 translate x*0.2 }"),
        {"B": [0.9, 0.5, 0.2], "C": [0.1, 0.1, 0.8]}),
    # classic turbulence moves the point of a pattern of plain textures; marble's own
    # turbulence is part of its pattern, so its textures may have patterns
    "turbulence": (scene_text(
        "texture { bozo turbulence 0.6 octaves 4 texture_map { [0.3 TA] [0.7 TC] } scale 0.5 }",
        floor="texture { marble turbulence 0.8 texture_map { [0.2 TB] [0.8 TC] } scale 2 }"),
        {"A": [0.5, 0.9, 0.9], "C": [0.9, 0.2, 0.6]}),
    # average: the textures weighted by their values
    "average": (scene_text(
        "texture { average texture_map { [1 TA] [2 TB] [0.5 TC] } }"),
        {"A": [0.1, 0.9, 0.3], "B": [0.8, 0.8, 0.1]}),
    # a texture pattern inside a texture_map (its textures are evaluated in the outer
    # pattern's space), a declared texture_map and a declared texture pattern changed
    "nested_and_declared": (HEADER + """
#declare Inner = texture { checker texture { TA } texture { TC } scale 0.2 }
#declare Map = texture_map { [0.3 Inner] [0.6 TB] }
#declare Outer = texture { onion texture_map { Map } scale 0.8 }
plane { y, -0.05 texture { Outer scale 3 } }
sphere { <-0.7, 1, 0>, 1 texture { Outer } }
box { <0.55, 0.05, -0.8>, <1.95, 1.6, -0.6> texture { spherical texture_map { [0.2 TC]
  [0.8 Inner rotate y*45] } scale 0.6 } rotate y*-20 }
""", {"A": [0.3, 0.3, 0.9], "C": [0.9, 0.3, 0.1]}),
    # hexagon's three textures, brick's two
    "hexagon_and_brick": (scene_text(
        "texture { brick texture { TB } texture { TA } brick_size <0.4, 0.2, 0.3> "
        "mortar 0.05 }",
        floor="texture { hexagon texture { TA } texture { TB } texture { TC } scale 0.3 }"),
        {"A": [0.6, 0.9, 0.2], "B": [0.9, 0.2, 0.2]}),
    # each texture shades with its own normal
    "normals_of_textures": (scene_text(
        "texture { gradient y texture_map { [0.3 TA normal { bumps 0.6 scale 0.1 }] "
        "[0.7 TC normal { dents 0.8 scale 0.2 }] } scale 1.5 }"),
        {"A": [0.2, 0.6, 0.9], "C": [0.8, 0.8, 0.2]}),
    # transparent textures: the floor seen through them, and their shadows, filtered by
    # the textures' mix (ComputeShadowColour)
    "transparent_textures": (HEADER + """
#declare TF = texture { pigment { B filter 0.7 } finish { phong 0.5 } }
#declare TT = texture { pigment { C transmit 0.5 } }
plane { y, -0.05 pigment { checker rgb 0.8, A } }
sphere { <-0.7, 1, 0>, 1 texture { checker texture { TF } texture { TT } scale 0.4 }
  interior { ior 1.3 } }
box { <0.55, 0.05, -0.8>, <1.95, 1.6, -0.6> texture { gradient y texture_map { [0.2 TA]
  [0.8 TF] } } rotate y*-20 }
""", {"A": [0.2, 0.2, 0.9], "B": [0.9, 0.6, 0.1], "C": [0.9, 0.1, 0.9]}),
    # the texture_map of the corpus's txtrmap.pov: textures.inc's Jade and DMFWood4
    "textures_inc_texture_map": (scene_text("""texture { wood texture_map {
  [0.2 pigment { Jade } finish { ambient 0.2 }]
  [0.4 pigment { radial frequency 10 } finish { phong 1 } rotate x*90]
  [0.6 pigment { radial frequency 10 } finish { phong 1 } rotate x*90]
  [0.8 pigment { DMFWood4 } scale 3 rotate x*80] } scale 0.5 }""", header=_INCLUDES,
        floor="texture { checker texture { TA } texture { TB } }"),
        {"A": [0.2, 0.5, 0.9], "B": [0.8, 0.2, 0.2]}),
    # stones.inc's layered stones in a checker, as the corpus's floors have them
    "stones_inc_checker": (scene_text(
        "texture { checker texture { T_Stone1 } texture { T_Stone5 } scale 0.5 }",
        header=_INCLUDES, floor="texture { checker texture { TA } texture { T_Stone23 } }"),
        {"A": [0.2, 0.8, 0.5]}),
    # average's entries may leave their value out (1), as txtravg.pov's do
    "average_unvalued": (scene_text(
        "texture { average texture_map { [pigment { A } finish { phong 1 }] [TB] [2 TC] } }"),
        {"A": [0.9, 0.9, 0.2], "C": [0.1, 0.2, 0.9]}),
    # material: a declared one (texture and interior), and one laying a texture over
    # another, moved by the material's transforms
    "material": (HEADER + """
#declare M = material { texture { pigment { A filter 0.6 } finish { phong 0.8 } }
                        interior { ior 1.4 } }
plane { y, -0.05 pigment { checker rgb 0.9, B } }
sphere { <-0.7, 1, 0>, 1 material { M } }
box { <0.55, 0.05, -0.8>, <1.95, 1.6, -0.6> material { texture { TC }
  texture { pigment { checker rgbt 1, A scale 0.3 } } scale 2 } rotate y*-20 }
""", {"A": [0.2, 0.9, 0.6], "B": [0.9, 0.3, 0.3]}),
    # interior_texture: the inside of a cut ball, and of a clear box seen through it
    # (a texture pattern inside), and the box's shadow, filtered by the interior texture
    # where the light leaves it
    "interior_texture": (HEADER + """
plane { y, -0.05 pigment { checker rgb 0.9, B } }
sphere { <-0.7, 1, 0>, 1 texture { TC } interior_texture { pigment { A }
  normal { bumps 0.7 scale 0.15 } } clipped_by { box { <-2, 0.9, -2>, <2, 1.4, 2> inverse } } }
box { <0.55, 0.05, -0.8>, <1.95, 1.6, -0.6> texture { pigment { rgbf <1, 1, 1, 0.9> } }
  interior_texture { checker texture { TA } texture { pigment { B filter 0.5 } } scale 0.2 }
  rotate y*-20 }
""", {"A": [0.2, 0.3, 0.9], "B": [0.9, 0.3, 0.3]}),
    # transform { }: declared, inline, with inverse, on a camera, a pigment, an object
    # and a texture pattern (camera/shear.pov's shearing camera)
    "transform_blocks": (HEADER.replace("camera {", "#declare Shear = transform { matrix "
                                        "< 1, 0, 0, 0, 1, -0.3, 0, 0, 1, 0, 0, 0 > }\n"
                                        "camera { transform Shear") + """
#declare R = transform { rotate y*30 translate x*0.5 }
plane { y, -0.05 pigment { checker rgb 0.9, B transform { R scale 0.5 } } }
sphere { <-0.7, 1, 0>, 1 pigment { gradient x color_map { [0 C] [1 A] } } transform { R inverse } }
box { <0.55, 0.05, -0.8>, <1.95, 1.6, -0.6> texture { checker texture { TA } texture { TB }
  transform R scale 0.3 } rotate y*-20 }
""", {"A": [0.2, 0.3, 0.9], "B": [0.9, 0.3, 0.3]}),
    # POV-Ray 3.1's `default { }` statement, as incdemo/colors.pov writes it
    "default_statement": (HEADER + "default { finish { ambient 0.3 diffuse 0.5 phong 0.5 } }\n"
                          + scene_text("pigment { A }", floor="pigment { checker rgb 0.9, B }"
                                       )[len(HEADER):],
                          {"A": [0.2, 0.3, 0.9], "B": [0.9, 0.3, 0.3]}),
    # pigment_pattern: the grey of a pigment as a pigment's pattern and as a normal's
    # (textures/patterns/brick.pov's mortar)
    "pigment_pattern": (scene_text(
        "texture { pigment { rgb 0.9 } normal { pigment_pattern { brick color rgb <1, 1, 1> "
        "color rgb <0.5, 0.1, 0> scale 0.1 }, 0.5 } finish { phong 0.8 phong_size 200 } }",
        floor="pigment { pigment_pattern { checker rgb 1, rgb <0.5, 0.1, 0> scale 0.5 } "
              "color_map { [0 B] [1 A] } }"),
        {"A": [0.2, 0.9, 0.6], "B": [0.9, 0.3, 0.3]}),
}


(_parse, test_case_matches_povray,
 test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene) = case_tests(
    CASES, "texture_maps.pov")


def test_textures_are_leaves_in_world_space():
    """A texture pattern keeps its textures in its pattern space; ``blended()`` gives
    them moved to world space, in the order of the pattern's leaves."""
    scene = _parse(scene_text("texture { checker texture { TB } texture { TA } scale 2 }"))
    ball = scene.objects[1].texture
    first, second = ball.blended()
    assert second.finish.phong == pytest.approx(0.6)
    # TB's checker (scale 0.25) inside the pattern's scale 2: 0.5 in world space
    np.testing.assert_allclose(first.pigment.to_pattern[:3, :3], np.eye(3) / 0.5)


@pytest.mark.parametrize("texture, message", [
    ("texture { gradient x }", "needs its texture_map"),
    ("texture { checker texture { TA } texture { TB } texture { TC } }", "at most 2 textures"),
    ("texture { gradient x texture { TA } }", "takes a texture_map"),
    ("texture { checker texture_map { [0 TA] [1 TB] } }", "cannot be used with 'checker'"),
    ("texture { gradient x texture_map { [0 TA] } pigment { A } }", "takes no pigment"),
    ("texture { gradient x color_map { [0 A] [1 B] } }", "belongs in a pigment"),
])
def test_bad_texture_patterns_are_errors_with_places(texture, message):
    with pytest.raises(DdrError, match=message) as raised:
        _parse(scene_text(texture))
    assert raised.value.line is not None


@pytest.mark.parametrize("texture, feature", [
    # the textures of a classic-turbulence pattern are evaluated at the moved point
    ("texture { gradient x turbulence 0.3 texture_map { [0 TA] [1 TB] } }",
     "turbulence in a texture pattern of patterned textures"),
    ("texture { checker texture { TA } texture { TB } } finish { phong 1 }",
     "a finish given to a texture pattern"),
])
def test_what_is_not_drawn_is_named(texture, feature):
    names = [f.name for f in undrawn(_parse(scene_text(texture)))]
    assert feature in names


def test_colours_that_shape_a_pigment_pattern_are_kept():
    """A pigment_pattern's colours act as geometry (its grey bends the normal): a fit
    must not change them, so their symbols are locked, with a warning for a variable."""
    scene = _parse(scene_text("texture { pigment { A } normal { pigment_pattern { "
                              "gradient x color_map { [0 C] [1 rgb 1] } } } }"))
    assert scene.colors["C"].locked and not scene.colors["A"].locked
    assert any("'C' shapes a pigment_pattern" in w for w in scene.warnings)
