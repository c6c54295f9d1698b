"""``text { ttf ... }`` against POV-Ray 3.7: fonts, kerning, offsets, thickness, CSG.

Each scene is rendered by POV-Ray and by ``renderer.render`` at 160x120; at least
99.9% of the pixels must agree within 2e-3 relative + 1e-4 absolute.  The fonts
are POV-Ray's own (found on the library path); the strings hold kerned pairs
(timrom's and cyrvetic's 'kern' tables), quadratic and straight contours,
holes (even-odd inside), spaces and a character the font lacks.
"""
from pathlib import Path

import numpy as np
import pytest
from povray_extents import extents_of, povray_extents_of
from povray_match import assert_matches_povray

import ddrlang
from ddrlang import fonts
from ddrlang.errors import DdrNameError, DdrValueError
from rerender import assert_evaluate_is_rerender

INCLUDE = Path("/usr/share/povray-3.7/include")

HEAD = """#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <1.6, 1.8, -4.5> look_at <1.6, 0.3, 0> angle 50 }
light_source { <4, 8, -5> color rgb 1 }
light_source { <-6, 3, -2> color rgb 0.4 }
background { color rgb <0.2, 0.25, 0.3> }
plane { y, -0.5 pigment { color rgb 0.7 } }
"""

#: name -> the objects of a scene (after HEAD).
SCENES = {
    "timrom_kerned": """text { ttf "timrom.ttf" "AVATAR Wo" 0.3, 0 pigment { rgb <0.9, 0.3, 0.2> }
        finish { phong 0.5 } scale 0.8 }""",
    "timrom_lower": """text { ttf "timrom.ttf" "gaps&{8}" 0.5, 0 pigment { rgb <0.3, 0.8, 0.4> }
        rotate y*-25 }""",
    "cyrvetic_offset": """text { ttf "cyrvetic.ttf" "To be, or" 0.2, <0.05, -0.1, 0.3>
        pigment { rgb <0.9, 0.7, 0.2> } scale 0.75 }""",
    "crystal": """text { ttf "crystal.ttf" "Quartz 42" 0.4, 0 pigment { rgb <0.4, 0.6, 0.9> }
        scale 0.8 rotate x*-20 }""",
    "povlogo": """text { ttf "povlogo.ttf" "P" 1, 0 pigment { rgb <0.9, 0.5, 0.9> }
        scale 2 translate <0.8, -0.4, 0> }""",
    "missing_character": """text { ttf "crystal.ttf" "a~b" 0.3, 0 pigment { rgb 0.9 } }""",
    "behind_and_below": """text { ttf "timrom.ttf" "ReB" 0.6, 0 pigment { rgb <0.8, 0.4, 0.2> }
        rotate <60, 150, 0> translate <2.2, 0.7, 0> }""",
    "stretched": """text { ttf "cyrvetic.ttf" "SOS" 2, 0.1*x pigment { rgb <0.2, 0.8, 0.8> }
        scale <1.2, 0.7, 0.3> rotate <-10, 30, 5> }""",
    "difference": """difference { box { <-0.1, -0.3, 0>, <3.2, 1, 0.3> }
        text { ttf "timrom.ttf" "CUT" 1, 0 scale 1.1 translate <0.1, -0.1, -0.5> }
        pigment { rgb <0.9, 0.8, 0.6> } rotate y*-15 }""",
    "intersection": """intersection { text { ttf "cyrvetic.ttf" "Orb" 0.8, 0 scale 1.4 }
        sphere { <1, 0.5, 0>, 0.9 } pigment { rgb <0.6, 0.3, 0.9> } }""",
    "merge_shadows": """merge { text { ttf "timrom.ttf" "Hi" 0.2, 0 }
        text { ttf "timrom.ttf" "Hi" 0.2, 0 rotate y*90 translate x*0.5 }
        pigment { rgb <0.9, 0.9, 0.4> } translate <0.8, 0.2, 0> }""",
    # 60 letters and prisms: through the bounding hierarchy (48 bounded shapes on)
    "hierarchy": """#declare I = 0;
#while (I < 60)
  #if (mod(I, 2) = 0)
    text { ttf "timrom.ttf" chr(65 + I) 0.2, 0 scale 0.35 translate <mod(I, 10) * 0.36, div(I, 10) * 0.3 - 0.4, div(I, 10) * 0.2> pigment { rgb <0.9, 0.3 + I / 100, 0.2> } }
  #else
    prism { cubic_spline 0, 0.1, 8, <0, 1.2>, <1.2, 0.6>, <0.8, -0.8>, <-0.6, -1>, <-1.2, 0.3>, <0, 1.2>, <1.2, 0.6>, <0.8, -0.8> rotate x*-90 scale 0.12 translate <mod(I, 10) * 0.36 + 0.1, div(I, 10) * 0.3 - 0.3, div(I, 10) * 0.2> pigment { rgb <0.2, 0.5, 0.3 + I / 100> } }
  #end
  #declare I = I + 1;
#end""",
}


@pytest.mark.povray
@pytest.mark.parametrize("name", SCENES)
def test_text_matches_povray(name):
    text = HEAD + SCENES[name]
    reference = assert_matches_povray(text, name)
    seen = np.abs(reference - reference[0, 0]).max(axis=2) > 0.02
    assert seen.sum() > 200  # the text is in the picture


def test_the_strings_are_kerned():
    """The pairs of the scenes above are in their fonts' kerning tables, so the
    POV-Ray comparisons check the kerning."""
    for font_name, pair in (("timrom.ttf", "AV"), ("timrom.ttf", "Wo"), ("cyrvetic.ttf", "To")):
        font = fonts.load(INCLUDE / font_name)
        left, right = (font.glyph(c).index for c in pair)
        assert font.kern(left, right)[0] < 0, (font_name, pair)


TEXT_EXTENTS = """#declare T1 = text { ttf "timrom.ttf" "Hello, World " 0.4, <0.02, 0.1, 0> scale 1.3 }
#declare T2 = text { ttf "cyrvetic.ttf" "AV o" 1, 0 }
#declare T3 = text { ttf "crystal.ttf" "|Crystal|" 1, 0.05*x scale <0.7, 0.7, 1> translate <1, 2, 3> }
#declare T4 = text { ttf "timrom.ttf" "x" 0.3, 0 rotate <10, 20, 30> }
"""


@pytest.mark.povray
def test_extents_are_povrays():
    """min_extent and max_extent of text (shapes.inc's Text_Width and Circle_Text
    measure strings so): the union of the glyphs' boxes, tilted, then moved."""
    names = ("T1", "T2", "T3", "T4")
    np.testing.assert_allclose(extents_of(TEXT_EXTENTS, names),
                               povray_extents_of(TEXT_EXTENTS, names), rtol=1e-6, atol=1e-7)


def test_a_missing_font_is_named_where_the_text_asks_for_it():
    with pytest.raises(DdrNameError) as info:
        ddrlang.parse('#version 3.7;\nsphere { 0, 1 }\n  text { ttf "nofont.ttf" "A" 1, 0 }\n',
                      "scene.pov")
    assert "cannot find the font file 'nofont.ttf'" in info.value.message
    assert (info.value.line, info.value.column) == (3, 14)


def test_a_file_that_is_no_font_is_said_to_be_one(tmp_path):
    (tmp_path / "broken.ttf").write_bytes(b"not a font at all")
    scene = tmp_path / "scene.pov"
    scene.write_text('text { ttf "broken.ttf" "A" 1, 0 }\n')
    with pytest.raises(DdrValueError) as info:
        ddrlang.load(scene)
    assert "cannot read the font 'broken.ttf'" in info.value.message
    assert info.value.line == 1


def test_fonts_are_found_in_the_scene_folder_first(tmp_path):
    (tmp_path / "timrom.ttf").write_bytes((INCLUDE / "crystal.ttf").read_bytes())
    scene = tmp_path / "scene.pov"
    scene.write_text('text { ttf "timrom.ttf" "Q" 1, 0 }\n')
    mine = ddrlang.load(scene).objects[0].shape.params
    library = ddrlang.parse('text { ttf "crystal.ttf" "Q" 1, 0 }').objects[0].shape.params
    np.testing.assert_array_equal(mine["starts"], library["starts"])


COLOURED = """#declare Ink = rgb <0.9, 0.2, 0.1>;
#declare Paper = rgb <0.8, 0.8, 0.6>;
#declare Lamp = rgb <1, 0.95, 0.9>;
light_source { <-3, 5, -6> color Lamp }
difference { box { <-0.1, -0.3, 0>, <3.2, 1, 0.3> }
  text { ttf "timrom.ttf" "ddr" 1, 0 scale 1.1 translate <0.1, -0.1, -0.5> pigment { color Ink } }
  pigment { color Paper } finish { reflection 0.2 } rotate y*-15 }
text { ttf "cyrvetic.ttf" "Go" 0.3, 0 pigment { color Ink } translate <0.5, 1.1, -0.5> }
prism { cubic_spline 0, 0.5, 8, <0, 1.2>, <1.2, 0.6>, <0.8, -0.8>, <-0.6, -1>, <-1.2, 0.3>,
  <0, 1.2>, <1.2, 0.6>, <0.8, -0.8> scale 0.5 translate <2.8, -0.5, -1> pigment { color Ink } }
"""


def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene():
    new = {"Ink": [0.3, 0.9, 0.2], "Paper": [0.9, 0.3, 0.1], "Lamp": [0.5, 1.5, 0.8]}
    assert_evaluate_is_rerender(lambda: ddrlang.parse(HEAD + COLOURED, width=40, height=30),
                                new, least_change=1e-3)
