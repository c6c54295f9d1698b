"""Perturbed shading normals (docs/patterns.md, "Normals") against POV-Ray 3.7.

Every case is a small scene: a floor and a ball, their pigments the declared colours
A and B, under the normal being tested.  The symbolic render at the scene's own
colours must equal ``povray +FE -A`` at 160x120 on at least 99.9% of the pixels
within 2e-3 relative + 1e-4 absolute; ``evaluate()`` at other colours must equal a
render of the scene with those colours to 1e-9 (a normal changes only geometry).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import ddrlang
from renderer import render
from renderer.drawable import undrawn
from renderer.povray import disagreeing, render_povray
from rerender import assert_evaluate_is_rerender
from texture_cases import on_a_sphere, parse_error, undrawn_names

WIDTH, HEIGHT = 160, 120

HEADER = """#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0.3, 2.2, -6> look_at <0, 0.2, 0> }
light_source { <4, 6, -5> rgb 1 }
#declare A = rgb <0.9, 0.25, 0.1>;
#declare B = rgb <0.1, 0.35, 0.85>;
"""


def scene_text(normal: str, finish: str = "finish { phong 0.6 specular 0.3 }") -> str:
    return (HEADER + f"plane {{ y, -1.05 pigment {{ A }} normal {{ {normal} }} {finish} }}\n"
            f"sphere {{ <0, 0.3, 0>, 1.3 pigment {{ B }} normal {{ {normal} }} {finish} }}\n")


#: id -> scene text: one normal pattern, map and modifier at a time.
CASES: dict[str, str] = {
    # the normal-only patterns and their own formulas
    "bumps": scene_text("bumps 0.8 scale 0.3"),
    "dents": scene_text("dents 1.5 scale 0.4"),
    "wrinkles": scene_text("wrinkles 0.9 scale 0.5"),
    "ripples": scene_text("ripples 0.8 scale 0.4"),
    "waves_frequency_phase": scene_text("waves 0.8 frequency 3 phase 0.2 scale 0.5"),
    "bumps_bump_size": scene_text("bumps scale 0.3 bump_size 1.2"),
    "bumps_default_size": scene_text("bumps scale 0.2"),
    "bumps_rotated": scene_text("bumps 1 scale <0.2, 0.6, 0.3> rotate <30, 20, 10>"),
    "bumps_no_bump_scale": scene_text("bumps 1 scale <0.2, 0.6, 0.3> no_bump_scale"),
    "bumps_turbulence": scene_text("bumps 0.7 turbulence 0.5 scale 0.4"),
    "dents_generator_1": scene_text("dents 1 noise_generator 1 scale 0.3"),
    # the other patterns: their numerical gradient, `accuracy` apart
    "granite": scene_text("granite 0.6"),
    "agate": scene_text("agate 0.8 scale 0.5"),
    "marble": scene_text("marble 1 turbulence 0.6 scale 0.6"),
    "wood": scene_text("wood 0.8 scale 0.3"),
    "gradient": scene_text("gradient x, 2 scale 0.3"),
    "gradient_sine_wave": scene_text("gradient y 1.5 sine_wave scale 0.4 rotate z*30"),
    "leopard": scene_text("leopard 1 scale 0.2"),
    "onion_accuracy": scene_text("onion 0.7 scale 0.3 accuracy 0.05"),
    "radial_frequency": scene_text("radial 0.6 frequency 10"),
    "spiral1": scene_text("spiral1 3, 0.8 scale 0.5"),
    "spotted": scene_text("spotted 0.8 scale 0.2"),
    "bozo_turbulence": scene_text("bozo 0.8 turbulence 0.4 scale 0.3"),
    "crackle": scene_text("crackle 0.6 scale 0.4"),
    "crackle_metric_offset_form": scene_text("crackle 0.6 metric 1 offset 0.4 "
                                             "form <0.5, 0.5, -0.6> scale 0.4"),
    "crackle_solid": scene_text("crackle 0.8 solid scale 0.4"),
    "cells": scene_text("cells 0.4 scale 0.5"),
    # quilted: its own formula (a normal), its values (a pigment), control0 and control1
    "quilted": scene_text("quilted 0.8 control0 0.2 control1 0.9 scale 0.4").replace(
        "pigment { A }", "pigment { quilted color_map { [0 A][0.5 B] } scale 0.3 }"),
    # checker, hexagon and brick: their values' gradient, or the normals they list
    "hexagon": scene_text("hexagon 1.6 scale 0.12"),
    "brick": scene_text("brick 0.8 scale 0.05"),
    "checker_normals": scene_text("checker normal { bumps 0.8 scale 0.2 }, normal { ripples 1 }"
                                  " scale 0.6"),
    # slope_map: Hermite cubics of heights and slopes between its entries
    "slope_map": scene_text("gradient x, 1 slope_map { [0 <0, 1>] [0.5 <1, 0>] [1 <0, -1>] }"
                            " scale 0.4"),
    "slope_map_granite": scene_text("granite 0.8 slope_map { [0 <0, 0>] [0.4 <0.5, 2>] "
                                    "[0.6 <1, 0>] [1 <1, 0>] } scale 2"),
    # normal_map: the pattern mixes its entries' normals; average weighs them
    "normal_map": scene_text("bozo 0.5 normal_map { [0.3 bumps 0.8 scale 0.2] "
                             "[0.7 ripples 0.9 scale 0.5] } scale 0.8"),
    "average": scene_text("average normal_map { [1 bumps 0.6 scale 0.2] "
                          "[2 gradient x, 0.7 scale 0.3] }"),
    # a normal under the finish terms that use the normal: reflection (kept above the
    # surface where the bumps would send it below), a varying reflection, metallic
    "reflection": scene_text("wrinkles 1.5 scale 0.5",
                             finish="finish { reflection 0.5 phong 0.5 }"),
    "fresnel_metallic": scene_text("bumps 0.6 scale 0.3", finish="finish { reflection "
                                   "{ 0.1, 0.6 falloff 2 } phong 0.7 metallic }"),
    "declared_normal": HEADER + """
#declare Bumpy = normal { bumps 0.8 scale 0.3 }
#declare Tex = texture { pigment { B } normal { Bumpy rotate y*30 } finish { phong 0.5 } }
plane { y, -1.05 pigment { A } normal { Bumpy } }
sphere { <0, 0.3, 0>, 1.3 texture { Tex normal { scale 1.5 } } }
""",
    # object transforms after a texture move its normal; the pattern pigment shares it
    "transformed_object": HEADER + """
plane { y, -1.05 pigment { checker A, B } normal { ripples 0.7 } scale 0.7 }
sphere { 0, 1.3 texture { pigment { A } normal { leopard 1 scale 0.3 } } scale <1, 0.8, 1>
         rotate z*20 translate y*0.3 }
""",
    # global_settings' number_of_waves: the wave sources of normals and pigments alike
    "number_of_waves": scene_text("waves 0.9 scale 0.4").replace(
        "assumed_gamma 1.0", "assumed_gamma 1.0 number_of_waves 2").replace(
        "pigment { B }", "pigment { ripples color_map { [0 A][1 B] } scale 0.3 }"),
    # a perspective camera's normal bends its rays (at each ray's x0, y0 on the screen)
    "camera_crackle": HEADER.replace("look_at <0, 0.2, 0>", "look_at <0, 0.2, 0> "
                                     "normal { crackle 0.1 }") + scene_text("bumps 0.2")[len(HEADER):],
    "camera_ripples_transformed": HEADER.replace(
        "look_at <0, 0.2, 0>", "look_at <0, 0.2, 0> angle 50 normal { ripples 0.5 scale 0.1 } "
        "rotate y*10") + scene_text("granite 0.3")[len(HEADER):],
    # a transparent ball refracts about its perturbed normal
    "refraction": HEADER + """
plane { z, 4 pigment { checker A, B scale 0.5 } }
plane { y, -1.05 pigment { A } normal { ripples 0.5 } }
sphere { <0, 0.3, 0>, 1.3 pigment { rgbf <0.9, 0.95, 1, 0.9> } finish { phong 0.8 }
         interior { ior 1.5 } normal { bumps 0.3 scale 0.3 } }
""",
}


def _render_both(text: str):
    scene = ddrlang.parse(text, "normal.pov", WIDTH, HEIGHT)
    return render(scene), render_povray(text, WIDTH, HEIGHT).image


@pytest.mark.povray
@pytest.mark.parametrize("case", list(CASES))
def test_normal_matches_povray(case):
    expressions, reference = _render_both(CASES[case])
    bad = disagreeing(expressions.evaluate(), reference)
    assert bad.sum() <= 0.001 * WIDTH * HEIGHT, f"{bad.sum()} pixels differ from povray"


def test_the_cases_show_their_normals():
    """A normal that changed nothing would prove nothing: each case differs from the
    same scene without its normals on 2% of its pixels at least (cells, hexagon, brick,
    flat inside each cell, bend the normal only at their walls)."""
    for case, text in CASES.items():
        image = render(ddrlang.parse(text, "normal.pov", 80, 60)).evaluate()
        plain_scene = ddrlang.parse(text, "normal.pov", 80, 60)
        for obj in plain_scene.objects:
            obj.texture = replace(obj.texture, normal=None)
        plain = render(plain_scene).evaluate()
        changed = (np.abs(image - plain).sum(axis=2) > 0.01).mean()
        assert changed > 0.02, f"{case}: {changed:.1%} of the pixels show the normal"


NEW_VALUES = {"A": [0.3, 0.9, 0.6], "B": [0.95, 0.9, 0.05]}


@pytest.mark.parametrize("case", ["bumps", "slope_map", "normal_map", "reflection",
                                  "fresnel_metallic", "refraction", "transformed_object"])
def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene(case):
    assert_evaluate_is_rerender(lambda: ddrlang.parse(CASES[case], "normal.pov", 80, 60),
                                NEW_VALUES)


def test_bump_size_and_accuracy_are_float32_as_povray_stores_them():
    scene = ddrlang.parse(HEADER + "sphere { 0, 1 normal { granite 0.3 accuracy 0.01 } }")
    normal = scene.objects[0].texture.normal
    assert (normal.amount, normal.accuracy) == (float(np.float32(0.3)),
                                                float(np.float32(0.01)))


def test_a_normal_block_changes_the_normal_it_follows():
    """POV-Ray's Parse_Tnormal: a second normal block changes the first (its pattern
    and bump size stay), and a texture's normal starts from a declared texture's."""
    scene = ddrlang.parse(HEADER + """
#declare T = texture { normal { bumps 0.7 } }
sphere { 0, 1 normal { ripples 0.4 } normal { scale 2 } }
sphere { 0, 1 texture { T normal { turbulence 0.3 } } }
""")
    first, second = (obj.texture.normal for obj in scene.objects)
    assert (first.pattern.kind, first.amount, first.to_pattern[0, 0]) == (
        "ripples", float(np.float32(0.4)), 0.5)
    assert (second.pattern.kind, second.amount) == ("bumps", float(np.float32(0.7)))
    assert "turbulence" in second.pattern.params


#: Normals ddrc reads but does not draw yet: kept as features by name.
NOT_DRAWN = [
    ("facets 0.5", "the normal pattern 'facets'"),
    ("hexagon normal { bumps }", "'hexagon' with fewer than 3 normals"),
    ("pigment_pattern { julia <0.3, 0.2>, 50 }", "the pigment pattern 'julia'"),
]


@pytest.mark.parametrize("normal,name", NOT_DRAWN, ids=[n for _, n in NOT_DRAWN])
def test_what_is_not_drawn_yet_is_a_feature_by_name(normal, name):
    assert name in undrawn_names(on_a_sphere(HEADER, "normal", normal))


#: Bad normals: the error and its column (line 7 is the sphere after HEADER).
ERRORS = [
    ("scale 2", "the object's normal has no pattern", 1),
    ("bumps normal_map { [bumps] }", "a normal_map entry starts with its value", 43),
    ("bumps control0 0.5", "'control0' applies only to quilted", 30),
    ("bumps color_map { [0 A][1 B] }", "unexpected 'color_map'", 30),
    ("granite accuracy 0", "accuracy must not be 0", 41),
    ("average", "'average' needs a normal_map", 15),
    ("A", "'A' is a colour, not a normal", 24),
    ("gradient x slope_map { }", "'slope_map' needs at least one entry", 35),
    ("gradient x slope_map { [0 B] }", "a slope_map entry needs <height, slope>", 50),
    ("bumps normal_map { A }", "'A' is a colour, not a normal map", 43),
]


@pytest.mark.parametrize("normal,message,column", ERRORS, ids=[m for _, m, _ in ERRORS])
def test_a_bad_normal_is_an_error_at_its_place(normal, message, column):
    error = parse_error(on_a_sphere(HEADER, "normal", normal))
    assert message in str(error)
    assert (error.line, error.column) == (7, column)


def test_a_default_normal_without_a_pattern_sets_what_the_normals_after_it_start_from():
    scene = ddrlang.parse(HEADER + """
#default { normal { bump_size 1.5 } }
sphere { 0, 1 normal { bumps } }
sphere { 0, 1 normal { average normal_map { [gradient x, 0.4] [1 bumps] } } }
""")
    first, second = (obj.texture.normal for obj in scene.objects)
    assert first.amount == 1.5
    assert [(value, n.amount) for value, n in second.normal_map] == [
        (1.0, float(np.float32(0.4))), (1.0, 1.5)]


def test_default_normal_and_camera_normal():
    """``#default { normal { } }`` gives the objects read after it their normal (and a
    camera's normal starts from it); a normal on a camera other than the perspective
    one is named as not drawn."""
    scene = ddrlang.parse(HEADER + """
#default { normal { dents 0.3 } }
sphere { 0, 1 pigment { A } }
camera { location -5*z normal { scale 2 } }
""")
    assert scene.objects[0].texture.normal.pattern.kind == "dents"
    assert scene.camera.normal.pattern.kind == "dents"
    assert undrawn(scene) == []
    fisheye = ddrlang.parse(HEADER + "camera { fisheye normal { bumps 0.5 } }")
    assert "a normal on a fisheye camera" in [feature.name for feature in undrawn(fisheye)]
