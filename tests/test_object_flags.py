"""Object flags against POV-Ray 3.7: ``no_image``, ``no_reflection``, ``double_illuminate``
(and ``no_shadow`` with them), ``split_union``.

Each scene is rendered by ``povray +FE -A`` and by ``renderer.render`` at 160x120; at
least 99.9% of the pixels must agree within 2e-3 relative + 1e-4 absolute.  The scenes
hide objects from camera rays and from reflected ones (a mirror shows what the camera
does not), on primitives and on unions (whose parts take the flag), through glass
(a transmitted camera ray is an image ray, POV-Ray's ``IsImageRay``), with the shadows
the hidden objects still cast, and light a thin disc and a transparent union from
behind.
"""
import re

import pytest
from povray_match import assert_matches_povray
from test_csg import HEAD

import ddrlang
from ddrlang import errors
from renderer import render
from renderer.povray import disagreeing
from rerender import assert_evaluate_is_rerender

#: the mirror behind the objects, where reflection rays see them
MIRROR = "plane { z, 2 pigment { rgb 0.3 } finish { reflection 0.6 } }\n"

#: name -> the objects of a scene (after HEAD).
SCENES = {
    "no_image": MIRROR + """sphere { <-1, 0.2, 0>, 0.7 pigment { rgb <0.9, 0.3, 0.2> }
        no_image }
        box { <0.4, -0.5, -0.5>, <1.4, 0.5, 0.5> pigment { rgb <0.2, 0.8, 0.3> } }""",
    "no_reflection": MIRROR + """sphere { <-1, 0.2, 0>, 0.7 pigment { rgb <0.9, 0.3, 0.2> }
        no_reflection }
        box { <0.4, -0.5, -0.5>, <1.4, 0.5, 0.5> pigment { rgb <0.2, 0.8, 0.3> } }""",
    "flags_of_a_union": MIRROR + """union { sphere { <-1, 0.2, 0>, 0.7 }
        cylinder { <-1, -1, 0>, <-1, 1, 0>, 0.2 } pigment { rgb <0.9, 0.3, 0.2> } no_image }
        union { box { <0.4, -0.5, -0.5>, <1.4, 0.5, 0.5> } sphere { <0.9, 0.7, 0>, 0.4 }
        pigment { rgb <0.2, 0.8, 0.3> } no_reflection }
        sphere { <0, 1.2, -1>, 0.3 pigment { rgb <0.3, 0.4, 0.9> }
        no_image no_reflection no_image off }""",
    "through_glass": """sphere { <-0.3, 0.2, -1.5>, 0.6 pigment { rgbf <1, 1, 1, 0.9> }
        interior { ior 1.3 } finish { reflection 0.2 } }
        sphere { <-0.3, 0.2, 0.5>, 0.7 pigment { rgb <0.9, 0.3, 0.2> } no_image }
        box { <0.6, -0.5, -0.5>, <1.6, 0.5, 0.5> pigment { rgb <0.2, 0.8, 0.3> } no_reflection }
        """ + MIRROR,
    "double_illuminate": """light_source { <0, 2, 8> color rgb <1, 0.8, 0.6> }
        disc { <-1, 0, 0>, <0, 0, -1>, 0.8 pigment { rgb 0.8 } double_illuminate }
        disc { <1, 0, 0>, <0, 0, -1>, 0.8 pigment { rgb 0.8 } finish { phong 0.5 specular 0.3 } }
        union { triangle { <-0.5, 0.9, 0>, <0.5, 0.9, 0>, <0, 1.5, 0> }
        box { <-0.2, -1, -0.1>, <0.2, -0.6, 0.1> }
        pigment { rgbf <0.6, 0.8, 0.9, 0.5> } finish { phong 0.5 metallic } double_illuminate }""",
    "shadows_of_hidden_objects": MIRROR + """sphere { <-1, 0.2, 0>, 0.7
        pigment { rgb <0.9, 0.3, 0.2> } no_image }
        sphere { <1, 0.2, 0>, 0.7 pigment { rgb <0.2, 0.3, 0.9> } no_reflection }
        sphere { <0, -0.6, -0.8>, 0.4 pigment { rgb <0.9, 0.9, 0.2> } no_image no_shadow }""",
}


@pytest.mark.povray
@pytest.mark.parametrize("name", SCENES)
def test_object_flags_match_povray(name):
    assert_matches_povray(HEAD + SCENES[name], name)


@pytest.mark.parametrize("name,flags", [
    ("no_image", ["no_image"]), ("no_reflection", ["no_reflection"]),
    ("flags_of_a_union", ["no_image", "no_reflection"]), ("through_glass", ["no_image"]),
    ("double_illuminate", ["double_illuminate"]),
])
def test_each_flag_changes_its_scene(name, flags):
    """Without its flags each scene's picture differs: the scenes above test them."""
    def picture(text):
        return render(ddrlang.parse(HEAD + text, width=40, height=30)).evaluate()
    plain = re.sub(rf" ({'|'.join(flags)})( off)?\b", "", SCENES[name])
    assert disagreeing(picture(SCENES[name]), picture(plain)).sum() > 20


def _flags(text: str) -> list:
    return [set(obj.flags) for obj in ddrlang.parse(text).objects]


def test_a_group_passes_its_flags_to_its_parts():
    assert _flags("union { sphere { 0, 1 } box { 0, 1 } no_image no_reflection }") == [
        {"no_image", "no_reflection"}] * 2
    assert _flags("sphere { 0, 1 no_image no_image off no_reflection 1 }") == [{"no_reflection"}]


def test_double_illuminate_on_a_group_sets_its_parts_either_way():
    """Set_CSG_Tree_Flag: the group's setting, on or off, replaces its parts' own."""
    assert _flags("union { sphere { 0, 1 } box { 0, 1 double_illuminate } "
                  "double_illuminate off }") == [set(), set()]
    assert _flags("union { sphere { 0, 1 } double_illuminate } ") == [{"double_illuminate"}]


def test_a_ray_flag_on_a_part_of_csg_alone_is_named():
    """csg.cpp tests its parts' ray flags by rules of each CSG kind (a union keeps a
    no_image part for camera rays): ddrc draws the flags of whole objects."""
    (first, second) = ddrlang.parse("union { sphere { 0, 1 no_image } box { 0, 1 } }").objects
    assert [f.name for f in first.features] == ["'no_image' on a part of a CSG object"]
    assert second.features == ()


def test_split_union_changes_nothing_without_photons():
    scene = ddrlang.parse("union { sphere { 0, 1 } box { 0, 1 } split_union off }")
    assert all(obj.features == () for obj in scene.objects)


@pytest.mark.parametrize("text,words,column", [
    ("sphere { 0, 1 split_union off }", "split_union applies only to a union", 15),
    ("union { sphere { 0, 1 } split_union }", "split_union needs its value", 25),
])
def test_bad_flags_are_errors_at_their_place(text, words, column):
    with pytest.raises(errors.DdrError) as caught:
        ddrlang.parse(text)
    assert words in caught.value.message
    assert (caught.value.line, caught.value.column) == (1, column)


COLOURED = """#declare Red = rgb <0.9, 0.2, 0.1>;
#declare Leaf = rgb <0.2, 0.8, 0.3>;
#declare Lamp = rgb <1, 0.95, 0.9>;
light_source { <0, 2, 8> color Lamp }
plane { z, 2 pigment { rgb 0.3 } finish { reflection 0.6 } }
sphere { <-1, 0.2, 0>, 0.7 pigment { color Red } no_image }
box { <0.4, -0.5, -0.5>, <1.4, 0.5, 0.5> pigment { color Leaf } no_reflection }
disc { <0, 1.2, 0>, <0, 0, -1>, 0.5 pigment { color Leaf } double_illuminate }
"""


def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene():
    new = {"Red": [0.3, 0.9, 0.2], "Leaf": [0.9, 0.8, 0.1], "Lamp": [0.5, 1.5, 0.8]}
    assert_evaluate_is_rerender(lambda: ddrlang.parse(HEAD + COLOURED, width=40, height=30),
                                new)
