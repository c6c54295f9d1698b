"""Layered textures (``texture {A} texture {B}``: B over A) against POV-Ray 3.7
(docs/textures.md, "Layered textures").

POV-Ray's ComputeLightedTexture goes through the layers top first: each shows its
own finish (ambient, diffuse, highlights, with its own opacity) times the filCol of
the layers above it, while ``min(1, |grey(filCol)|)`` exceeds ``adc_bailout``; each
layer's reflection is added unfiltered; each layer shades with its own normal; the
ray through the bottom layer and the shadows are filtered by every layer.  Every case is a small scene of a ball, a slab
and a checkered floor and wall with the layered texture under test; its colours
include the declared variables A, B (transparent) and C.  The symbolic render at the
scene's colours must equal ``povray +FE -A`` at 160x120 on at least 99.9% of the
pixels (2e-3 relative + 1e-4 absolute), and ``evaluate()`` at changed colours must
equal a render of the changed scene to 1e-9.
"""
from __future__ import annotations

from ball_and_slab import ball_and_slab, case_tests, header

HEADER = header("""#declare A = rgb <0.9, 0.35, 0.1>;
#declare B = rgbt <0.2, 0.4, 0.9, 0.6>;
#declare C = rgb <0.3, 0.8, 0.4>;
""")


def scene_text(textures: str, header: str = "", interior: str = "") -> str:
    """A ball and a slab with the layers ``textures``."""
    return ball_and_slab(HEADER + header, f"{textures} {interior}")


#: id -> (scene text, colours changed for the evaluate() test)
CASES: dict[str, tuple[str, dict]] = {
    # spots of colour over a plain opaque layer, where the leaf transmits all
    "checker_over_plain": (scene_text("texture { pigment { A } finish { phong 0.4 } } "
                                      "texture { pigment { checker C, rgbt 1 scale 0.3 } }"),
                           {"A": [0.2, 0.3, 0.9], "C": [0.9, 0.9, 0.2]}),
    # three layers with filter and transmit, each with its own finish; the light through
    # all of them to the floor
    "three_layers": (scene_text(
        "texture { pigment { B } finish { reflection 0.3 } } "
        "texture { pigment { gradient y color_map { [0 rgbf <0.1, 0.2, 0.9, 0.9>]"
        "[1 rgbt <1, 1, 0, 0.3>] } scale 0.3 } finish { phong 0.5 reflection 0.2 } } "
        "texture { pigment { checker rgbf <0.1, 0.9, 0.2, 0.4>, rgbt 1 scale 0.5 } "
        "finish { specular 0.5 ambient 0.3 } }"),
        {"B": [0.9, 0.8, 0.3]}),
    # a transparent colour variable over a transparent one: the floor seen through both
    "filter_over_transmit": (scene_text("texture { pigment { B } } texture { pigment "
                                        "{ C filter 0.7 } finish { diffuse 0.3 } }"),
                             {"B": [0.6, 0.9, 0.1], "C": [0.8, 0.2, 0.9]}),
    # a declared layered texture, moved as a whole, and a layer laid over a declared
    # object's texture (Link_Textures)
    "declared_and_object_layers": (HEADER + """
#declare Layers = texture { pigment { A } } texture { pigment { radial color_map {
  [0.3 rgbt <0.9, 0.9, 0.9, 1>][0.7 C] } frequency 6 } finish { specular 0.6 } }
#declare Ball = sphere { <-0.7, 1, 0>, 1 texture { Layers rotate x*70 } }
object { Ball texture { pigment { gradient x color_map { [0.5 rgbt 1][0.5 B] } scale 0.4 } } }
box { <0.55, 0.05, -0.8>, <1.95, 1.6, -0.6> texture { Layers scale 0.5 } rotate y*-20 }
""", {"A": [0.3, 0.3, 0.9], "B": [0.9, 0.3, 0.1]}),
    # the top layer's pigment and finish changed by the object's modifiers
    "modifiers_change_the_top_layer": (HEADER + """
#declare Layers = texture { pigment { A } } texture { pigment { checker B, rgbt 1 } }
sphere { <-0.7, 1, 0>, 1 texture { Layers } finish { phong 0.8 } }
box { <0.55, 0.05, -0.8>, <1.95, 1.6, -0.6> texture { Layers pigment { onion color_map {
  [0 B][1 rgbt <1, 0, 0, 0.8>] } scale 0.3 } } rotate y*-20 }
""", {"A": [0.2, 0.8, 0.8], "B": [0.9, 0.5, 0.2]}),
    # a metallic reflection in the top layer over a reflecting bottom one
    "reflections_of_layers": (scene_text(
        "texture { pigment { A } finish { reflection { 0.2, 0.6 } } } "
        "texture { pigment { hexagon rgbt <1, 1, 1, 0.7>, C, B scale 0.4 } "
        "finish { reflection 0.3 metallic } }"),
        {"A": [0.4, 0.4, 0.9], "C": [0.9, 0.4, 0.4]}),
    # each layer shades and reflects with its own normal; the ray through them refracts
    # with the top layer's
    "a_normal_in_each_layer": (scene_text(
        "texture { pigment { A } finish { phong 0.5 } normal { bumps 0.8 scale 0.1 } } "
        "texture { pigment { checker rgbt 1, rgbf <0.2, 0.5, 1, 0.5> scale 0.3 } "
        "finish { phong 1 reflection 0.3 } normal { dents 1 scale 0.2 } } "
        "texture { pigment { gradient y color_map { [0 rgbt 1] [1 B] } } "
        "normal { wrinkles 1 scale 0.3 } finish { specular 0.8 } }"),
        {"A": [0.2, 0.3, 0.9], "B": [0.9, 0.9, 0.2]}),
    # textures.inc and stones1.inc: a bozo under a granite with transmit, and stones of
    # granites and marbles under translucent ones
    "textures_inc_pink_alabaster": (scene_text("texture { PinkAlabaster }",
                                               header='#include "textures.inc"\n'),
                                    {"D": [0.7, 0.2, 0.2]}),
    "stones_inc_T_Stone5": (scene_text("texture { T_Stone5 scale 0.5 }",
                                       header='#include "colors.inc"\n#include "stones.inc"\n'),
                            {"D": [0.7, 0.2, 0.2]}),
    "stones_inc_T_Stone23": (scene_text("texture { T_Stone23 }",
                                        header='#include "colors.inc"\n#include "stones.inc"\n'),
                             {"D": [0.7, 0.2, 0.2]}),
}


(_parse, test_case_matches_povray,
 test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene) = case_tests(CASES, "layered.pov")


def test_layers_under_an_opaque_one_are_left_out():
    """POV-Ray stops at a layer that lets nothing through: the front end drops those
    under it, so the texture is the one layer."""
    scene = _parse(scene_text("texture { pigment { A } } texture { pigment { checker C, B } }"
                              "texture { pigment { C } finish { phong 1 } }"))
    ball = scene.objects[2].texture  # after the floor and the wall
    assert ball.layers() == (ball,) and ball.finish.phong == 1.0
    kept = _parse(scene_text("texture { pigment { A } } texture { pigment { checker C, B } }"))
    assert len(kept.objects[2].texture.layers()) == 2
