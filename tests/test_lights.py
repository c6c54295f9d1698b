"""Spotlights, cylinder and parallel lights, area lights against POV-Ray 3.7
(docs/povray-shading.md, "Lights"): one scene per light kind and option, at 160x120,
>= 99.9 % of the pixels within renderer.povray.disagreeing's tolerance; evaluate() at
new colours equals a render of the scene with those colours written in, to 1e-9."""
import math
import re

import numpy as np
import pytest

import ddrlang
from ddrlang.errors import DdrTypeError, DdrValueError
from renderer import render
from renderer.drawable import NotDrawnError
from renderer.povray import disagreeing, render_povray

WIDTH, HEIGHT = 160, 120

SCENE = """#version 3.7;
global_settings { assumed_gamma 1.0 }
#declare Lamp = rgb <1, 0.9, 0.8>;
#declare Ball = rgb <0.9, 0.3, 0.2>;
#declare Bulb = union { sphere { 0, 0.3 } cylinder { 0, <0, 0.6, 0>, 0.1 }
                       pigment { rgb <1, 0.8, 0.5> } finish { emission 1 } }
camera { location <0, 4, -8> look_at <0, 0.5, 0> angle 50 }
light_source { <-5, 5, -5> color rgb 0.2 }
plane { y, 0 pigment { color rgb <0.8, 0.8, 0.7> } finish { phong 0.5 } }
sphere { <1, 1, 1>, 1 pigment { color Ball } finish { phong 0.8 specular 0.3 } }
box { <-2.5, 0, -1>, <-1.5, 2, 0> pigment { color rgb <0.2, 0.5, 0.9> } }
%s
"""

def _light_source(body: str) -> str:
    return f"light_source {{ {body} }}"


LAMP_IN_A_UNION = """#declare Fixture = union {
  light_source { <0, 1, 0> color Lamp spotlight point_at <0, 0, 0> radius 30 falloff 40
                 looks_like { sphere { 0, 0.2 pigment { rgb 1 } finish { ambient 1 } } } }
  cylinder { <0, 1.3, 0>, <0, 3, 0>, 0.05 pigment { rgb 0.5 } }
}
object { Fixture translate <0.5, 1.5, -1> rotate <0, 0, 10> }"""

#: light kind or option -> the light (its colour is Lamp)
LIGHTS = {name: _light_source(body) for name, body in {
    "spotlight": "<0, 6, 0> color Lamp spotlight point_at <1, 0, 1> radius 15 falloff 30 "
                 "tightness 10",
    "spotlight_defaults": "<0, 6, -1> color Lamp spotlight point_at <0, 0, 0>",
    "spotlight_media_off": "<0, 6, -1> color Lamp spotlight point_at <0, 0, 0> "
                           "media_interaction off media_attenuation on",
    "spotlight_fade_translate": "<0, 5, -2> color Lamp*2 spotlight point_at <0, 0, 1> "
                                "radius 20 falloff 40 fade_distance 3 fade_power 2 "
                                "translate <0.5, 0, 0>",
    "spotlight_then_shadowless": "<0, 6, -1> color Lamp spotlight point_at <0, 0, 0> shadowless",
    "shadowless_then_spotlight": "<0, 6, -1> color Lamp shadowless spotlight point_at <0, 0, 0>",
    "parallel": "<3, 8, -4> color Lamp parallel point_at <0, 0, 0>",
    "parallel_spotlight": "<3, 8, -4> color Lamp spotlight parallel point_at <0, 0, 0> "
                          "radius 10 falloff 20",
    "cylinder": "<2, 6, -2> color Lamp cylinder point_at <0, 0, 0> radius 1.5 falloff 3 "
                "tightness 2",
    "cylinder_defaults": "<2, 6, -2> color Lamp cylinder point_at <0, 0, 0>",
    "area_light": "<2, 6, -3> color Lamp area_light <2, 0, 0>, <0, 0, 2>, 5, 5",
    "area_light_circular": "<2, 6, -3> color Lamp area_light <2, 0, 0>, <0, 0, 2>, 4, 6 circular",
    "area_light_circular_orient": "<2, 4, -3> color Lamp area_light <2, 0, 0>, <0, 2, 0>, 5, 5 "
                                  "circular orient",
    "area_light_orient": "<2, 4, -3> color Lamp area_light <2, 0, 0>, <0, 2, 0>, 5, 5 orient",
    "area_light_adaptive": "<2, 6, -3> color Lamp area_light <3, 0, 0>, <0, 0, 3>, 9, 9 "
                           "adaptive 1",
    "area_spotlight": "<1, 6, -1> color Lamp spotlight point_at <0, 0, 0> radius 25 falloff 35 "
                      "area_light <2, 0, 0>, <0, 0, 2>, 3, 2 adaptive 0",
    "area_parallel": "<3, 8, -4> color Lamp parallel point_at <0, 0, 0> "
                     "area_light <1, 0, 0>, <0, 1, 0>, 4, 4 rotate <0, 20, 0>",
    "looks_like": "<0, 2.5, -1> color Lamp looks_like { sphere { 0, 0.4 pigment { rgb 1 } "
                  "finish { ambient 1 diffuse 0 } } } translate <0.5, 0, 0>",
    "looks_like_declared_then_scaled": "<0, 2.5, -1> color Lamp looks_like { Bulb scale 1.5 } "
                                       "rotate <0, 0, 20>",
    # lit only through the box (not in the scene), shadowed only by what is nearer
    "projected_through": "<0, 6, -2> color Lamp*1.5 projected_through { box { <-1.5, 2.8, -2>, "
                         "<1.5, 3.2, 1> } } translate <0.5, 0, 0>",
    "projected_through_shadowless_spotlight": "<1, 5, -3> color Lamp spotlight point_at <0, 0, 0> "
                                              "radius 40 falloff 50 shadowless "
                                              "projected_through { Bulb scale 4 translate y }",
}.items()} | {
    # the object the light shines through is in the scene too: it does not shadow itself
    "projected_through_a_scene_object": """#declare Ring = torus { 0.8, 0.3 rotate 70*x
  translate <0.5, 3, -1> }
object { Ring pigment { rgb <0.9, 0.8, 0.2> } }
""" + _light_source("<0.5, 6, -1.5> color Lamp*2 projected_through { Ring }"),
    "lamp_in_a_union": LAMP_IN_A_UNION,
    "declared_light_placed_three_ways": """#declare Tube = light_source { 0 color Lamp
  looks_like { cylinder { -x, x, 0.1 pigment { rgb 1 } finish { ambient 1 diffuse 0 } } }
  translate <0, 2.5, -1> rotate 35*y }
object { Tube translate <0.3, 0, 0> }
light_source { Tube translate <-1, 1, -1> }
union { object { Tube } sphere { <0, 2.5, -1>, 0.05 } translate <1, 0.5, 0> }""",
    "area_light_through_glass": """#declare Glass = rgbf <0.3, 0.9, 0.5, 0.8>;
sphere { <-0.5, 1.2, -1.5>, 0.7 pigment { Glass } interior { fade_distance 1 fade_power 2 } }
box { <0.3, 2.5, -1>, <1.5, 2.6, 0> pigment { rgbt <1, 0.5, 0.5, 0.6> } }
""" + _light_source("<2, 6, -3> color Lamp area_light <2, 0, 0>, <0, 0, 2>, 5, 5"),
    "light_in_a_difference": "difference { box { <-0.5, 2.5, -2>, <0.5, 2.7, -1> } "
                             + _light_source("<0, 4, -1.5> color Lamp")
                             + " sphere { <0, 2.6, -1.5>, 0.2 } pigment { rgb <0.3, 0.9, 0.3> } }",
}


@pytest.mark.povray
@pytest.mark.parametrize("name", LIGHTS)
def test_light_matches_povray(name):
    text = SCENE % LIGHTS[name]
    image = render(ddrlang.parse(text, f"{name}.pov", WIDTH, HEIGHT)).evaluate()
    reference = render_povray(text, WIDTH, HEIGHT).image
    assert disagreeing(image, reference).sum() <= 0.001 * WIDTH * HEIGHT
    assert reference.max() > 0.5  # the light lights the scene


@pytest.mark.parametrize("name", LIGHTS)
def test_evaluate_at_new_colours_equals_a_render_of_the_new_scene(name):
    text = SCENE % LIGHTS[name]
    scene = ddrlang.parse(text, f"{name}.pov", WIDTH // 2, HEIGHT // 2)
    expressions = render(scene)
    new = {"Lamp": np.array([0.6, 1.2, 0.7]), "Ball": np.array([0.2, 0.8, 0.5])}
    if "Glass" in text:  # a filter colour the light passes
        new["Glass"] = np.array([0.9, 0.4, 0.6])
    rewritten = ddrlang.parse(ddrlang.rewrite(text, scene, new), f"{name}.pov",
                              WIDTH // 2, HEIGHT // 2)
    predicted = expressions.evaluate(rewritten.symbol_values()[expressions.symbol_ids])
    assert np.abs(predicted - render(rewritten).evaluate()).max() <= 1e-9
    assert np.abs(predicted - expressions.evaluate()).max() > 0.05  # the light's colour counts


@pytest.mark.parametrize("name", [name for name in LIGHTS if "projected_through" in name])
def test_projected_through_changes_the_picture(name):
    """Without its projected_through object the light lights far more of the scene."""
    text = SCENE % LIGHTS[name]
    plain = re.sub(r"projected_through \{ [^{}]*(\{[^{}]*\}[^{}]*)*\}", "", text)
    assert plain != text
    pictures = [render(ddrlang.parse(t, width=40, height=30)).evaluate() for t in (text, plain)]
    assert disagreeing(*pictures).sum() > 300


def test_only_one_projected_through_per_light():
    with pytest.raises(DdrValueError, match="only one projected_through") as caught:
        ddrlang.parse("light_source { 0, 1 projected_through { sphere { 0, 1 } }\n"
                      "  projected_through { sphere { 0, 2 } } }")
    assert (caught.value.line, caught.value.column) == (2, 3)


@pytest.mark.parametrize("items,fogged", [
    ("", False), ("media_attenuation", True), ("media_attenuation on media_interaction off",
                                               False), ("media_attenuation -1", False),
])
def test_fog_dims_a_light_only_with_media_attenuation_and_interaction(items, fogged):
    """Allow_Float(1.0) > 0 for each; ComputeShadowMedia runs only with both."""
    assert _light(f"<0, 5, 0>, 1 {items}").fogged == fogged


def _light(body: str):
    return ddrlang.parse(f"light_source {{ {body} }}").lights[0]


def test_povray_defaults_and_conversions():
    spot = _light("<0, 5, 0>, 1 spotlight point_at <0, 0, 0>")
    assert (spot.kind, spot.radius, spot.falloff, spot.tightness) == (
        "spot", pytest.approx(math.cos(math.radians(30))),
        pytest.approx(math.cos(math.radians(45))), 0.0)
    assert np.allclose(spot.direction, [0, -1, 0])
    cylinder = _light("<0, 5, 0>, 1 cylinder point_at <0, 0, 0> radius 2")
    assert (cylinder.kind, cylinder.parallel, cylinder.radius, cylinder.falloff) == (
        "cylinder", True, 2.0, 1.0)
    area = _light("<0, 5, 0>, 1 area_light <1, 0, 0>, <0, 0, 1>, 3.9, 2 rotate <0, 90, 0>").area
    assert (area.size1, area.size2, area.adaptive) == (3, 2, 100)
    assert np.allclose(area.axis1, [0, 0, -1])  # the axes turn with the light
    assert _light("<0, 5, 0>, 1").area is None
    assert _light("<0, 5, 0>, 1 area_light x, y, 3, 3 orient").area.circular  # as Post_Process


def test_a_light_in_an_object_moves_with_it():
    scene = ddrlang.parse("#declare L = union { light_source { <1, 0, 0>, 1 spotlight "
                          "point_at <2, 0, 0> } sphere { 0, 1 } }\n"
                          "object { L rotate <0, 0, 90> translate <0, 0, 5> }")
    (light,) = scene.lights
    assert np.allclose(light.position, [0, 1, 5]) and np.allclose(light.direction, [0, 1, 0])
    assert len(scene.objects) == 1


def test_light_items_on_a_declared_light_are_named():
    scene = ddrlang.parse("#declare L = light_source { 0, 1 }\nlight_source { L shadowless }")
    assert [f.name for f in scene.features] == ["a declared light_source changed by light items"]
    with pytest.raises(DdrTypeError, match="'S' is a pigment, not a light_source"):
        ddrlang.parse("#declare S = pigment { rgb 1 }\nlight_source { S }")


def test_a_looks_like_light_in_csg_other_than_a_union_is_named():
    scene = ddrlang.parse("intersection { sphere { 0, 1 } light_source { 0, 1 looks_like { "
                          "sphere { 0, 0.1 } } } }")
    assert [f.name for f in scene.features] == ["a looks_like light in an intersection"]


@pytest.mark.parametrize("body,message", [
    ("<0, 5, 0>, 1 radius 3", "'radius' cannot be used with a standard light source"),
    ("<0, 5, 0>, 1 point_at <0, 0, 0>", "'point_at' cannot be used"),
    ("<0, 5, 0>, 1 spotlight tightness -2", "a tightness from 0, not -2"),
    ("<0, 5, 0>, 1 area_light <1, 0, 0>, <0, 0, 1>, 0, 2", "an area_light size must be"),
    ("<0, 5, 0>, 1 area_light <1, 0, 0>, <0, 0, 1>, 1, 2 circular", "more than 1 point"),
])
def test_bad_lights_are_errors_at_their_place(body, message):
    with pytest.raises(DdrValueError, match=message) as caught:
        ddrlang.parse(f"\nlight_source {{ {body} }}")
    assert caught.value.line == 2 and caught.value.column > 1


JITTERED = SCENE % _light_source("<2, 6, -3> color Lamp area_light <2, 0, 0>, <0, 0, 2>, 5, 5 "
                                 "adaptive 1 jitter")


def test_a_jittered_area_light_is_named_as_not_reproducible():
    """The message names the directive that draws the scene anyway."""
    scene = ddrlang.parse(JITTERED, width=8, height=6)
    with pytest.raises(NotDrawnError, match="'jitter' is not drawn by ddrc: it is random, so "
                       "ddrc cannot reproduce it; '// ddr: ignore jitter' in the scene draws"):
        render(scene)


@pytest.mark.povray
def test_ignore_jitter_draws_povray_s_picture_without_jitter():
    """``// ddr: ignore jitter``: the scene is drawn as POV-Ray draws it without ``jitter``
    (POV-Ray's own jittered picture changes from run to run of its random numbers)."""
    image = render(ddrlang.parse("// ddr: ignore jitter\n" + JITTERED, width=WIDTH,
                                 height=HEIGHT)).evaluate()
    reference = render_povray(JITTERED.replace(" jitter", ""), WIDTH, HEIGHT).image
    bad = disagreeing(image, reference)
    assert bad.sum() <= 0.001 * WIDTH * HEIGHT, f"{bad.sum()} pixels differ from povray"


def test_ignore_jitter_is_one_word():
    with pytest.raises(ddrlang.DdrError,
                       match="'ignore' takes one word: // ddr: ignore jitter") as caught:
        ddrlang.parse("// ddr: ignore crand\nsphere { 0, 1 }")
    assert (caught.value.line, caught.value.column) == (1, 9)

