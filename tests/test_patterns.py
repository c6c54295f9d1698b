"""Pigment patterns and colour maps (docs/textures.md, "Pattern pigments") against POV-Ray 3.7.

Every case is a small scene: a floor and a ball with the pigment under test, its
colours the declared variables A, B and C.  The symbolic render at the scene's
own colours must equal ``povray +FE -A`` at 160x120 on at least 99.9% of the
pixels within 2e-3 relative + 1e-4 absolute, and ``evaluate()`` at other colours
must equal a render of the scene with those colours to 1e-9.
"""
from __future__ import annotations

import numpy as np
import pytest

import ddrlang
from ddrlang.scene import PatternPigment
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
#declare C = rgb <0.2, 0.8, 0.3>;
"""
#: The floor lies off the integers, where a gradient's value jumps from 1 to 0: a
#: surface on such a jump takes either side by the last bit of its hit points.
FLOOR = -1.05


def scene_text(pigment: str, floor: float = FLOOR, finish: str = "") -> str:
    return (HEADER + f"plane {{ y, {floor} pigment {{ {pigment} }} {finish} }}\n"
            f"sphere {{ <0, 0.3, 0>, 1.3 pigment {{ {pigment} }} {finish} }}\n")


#: id -> scene text: one pigment, wave, map rule and transform at a time.
CASES: dict[str, str] = {
    # the checker's cells start 1e-10 before each integer: a floor on one is one colour
    "checker": scene_text("checker A, B", floor=-1.0),
    "checker_default_colours": scene_text("checker"),
    "checker_pigments": scene_text("checker pigment { hexagon A, B, C scale 0.2 } "
                                   "pigment { gradient x color_map { [0 B][1 C] } }"),
    "hexagon": scene_text("hexagon A, B, C scale 0.5"),
    "hexagon_default_colours": scene_text("hexagon A"),
    "brick": scene_text("brick A, B scale 0.1"),
    "brick_size_mortar": scene_text("brick A, B brick_size <1, 0.5, 0.7> mortar 0.1"),
    "gradient": scene_text("gradient x color_map { [0 A][1 B] }"),
    "gradient_default_map": scene_text("gradient x"),
    "gradient_oblique": scene_text("gradient <1, 1, 0> color_map { [0.2 A][0.4 B][0.4 C]"
                                   "[0.8 A] } scale 3"),
    "radial": scene_text("radial color_map { [0 A][0.5 B][1 C] } frequency 4"),
    "radial_default_map": scene_text("radial"),
    "onion": scene_text("onion color_map { [0 A][1 B] } scale 0.5"),
    "leopard": scene_text("leopard color_map { [0 A][1 B] } scale 0.2"),
    "spiral1": scene_text("spiral1 3 color_map { [0 A][1 B] }"),
    "spiral2": scene_text("spiral2 3 color_map { [0 A][1 B] }"),
    "boxed": scene_text("boxed color_map { [0 A][1 B] } scale 2"),
    "cylindrical": scene_text("cylindrical color_map { [0 A][1 B] } scale 2"),
    "spherical": scene_text("spherical color_map { [0 A][1 B] } scale 2"),
    "planar": scene_text("planar color_map { [0 A][1 B] } scale 1.5"),
    "ramp_wave": scene_text("gradient x color_map { [0 A][1 B] } ramp_wave"),
    "triangle_wave": scene_text("gradient x color_map { [0 A][1 B] } triangle_wave"),
    "sine_wave": scene_text("gradient x color_map { [0 A][1 B] } sine_wave"),
    "scallop_wave": scene_text("gradient x color_map { [0 A][1 B] } scallop_wave"),
    "cubic_wave": scene_text("gradient x color_map { [0 A][1 B] } cubic_wave"),
    "poly_wave": scene_text("gradient x color_map { [0 A][1 B] } poly_wave 3"),
    "poly_wave_default": scene_text("gradient x color_map { [0 A][1 B] } poly_wave"),
    "frequency_phase": scene_text("gradient x color_map { [0 A][1 B] } frequency 3 phase 0.3"),
    "negative_frequency": scene_text("gradient x color_map { [0 A][1 B] } frequency -2"),
    # below the first entry, above the last, and a jump at two entries of one value
    "map_clamping": scene_text("gradient x color_map { [0.3 A][0.5 B][0.5 C][0.7 A] } "
                               "scale 4"),
    "map_old_form": scene_text("gradient x colour_map { [0.1 0.3 color A color B] "
                               "[0.6 color C] }"),
    "map_literal_colours": scene_text("gradient x color_map { [0 rgb <1, 0.5, 0>] "
                                      "[1 color red 0.2 green 0.3] }"),
    "transformed_pigment": scene_text("gradient z color_map { [0 A][1 B] } rotate <20, 30, 40>"
                                      " translate <0.3, 0, 0.5> scale <2, 1, 1.5>"),
    "pigment_map": scene_text("gradient x pigment_map { [0 checker A, B scale 0.3] "
                              "[1 onion color_map { [0 C][1 A] } scale 0.4] } scale 3"),
    "average": scene_text("average pigment_map { [1 checker A, B] "
                          "[2 gradient x color_map { [0 C][1 A] }] }"),
    # the noise patterns (renderer.patterns.noisy) and classic turbulence, a warp of the
    # point after the pattern's transforms (inside marble and wood)
    "granite": scene_text("granite color_map { [0 A][1 B] }"),
    "bozo": scene_text("bozo color_map { [0 A][1 B] } scale 0.5"),
    "spotted_generator_1": scene_text("spotted noise_generator 1 color_map { [0 A][1 B] } "
                                      "scale 0.3"),
    "bozo_generator_3": scene_text("bozo noise_generator 3 color_map { [0 A][1 B] } scale 0.3"),
    "wrinkles": scene_text("wrinkles color_map { [0 A][1 B] }"),
    "dents": scene_text("dents color_map { [0 A][1 B] }"),
    "crackle": scene_text("crackle color_map { [0 A][1 B] } scale 0.5"),
    # crackle's own modifiers (metric: a vector, of which POV-Ray reads x)
    "crackle_metric_1": scene_text("crackle metric 1 color_map { [0 A][1 B] } scale 0.5"),
    "crackle_metric_offset": scene_text("crackle metric <2.5, 7, 0> offset 0.3 "
                                        "color_map { [0 A][0.5 C][1 B] } scale 0.5"),
    "crackle_form": scene_text("crackle form <0.6, -0.3, 0.2> metric 4 "
                               "color_map { [0 A][1 B] } scale 0.5"),
    "crackle_solid": scene_text("crackle solid color_map { [0 A][0.5 B][1 C] } scale 0.4"),
    "crackle_in_a_function_of_a_pigment": HEADER + """
#declare Cracks = function { pigment { crackle metric 1.5 offset 0.2 color_map { [0 rgb 0]
                             [1 rgb <1, 0.5, 0>] } scale 0.5 } }
plane { y, -1.05 pigment { function { Cracks(x, y, z).red - Cracks(x, y, z).green }
                           color_map { [0 A][1 B] } } }
sphere { <0, 0.3, 0>, 1.3 pigment { function { Cracks(x, y, z).green }
                                    color_map { [0 B][0.5 C] } } }
""",
    "cells": scene_text("cells color_map { [0 A][1 B] } scale 0.3"),
    "ripples": scene_text("ripples color_map { [0 A][1 B] }"),
    "waves_frequency": scene_text("waves frequency 2 color_map { [0 A][1 B] }"),
    "agate": scene_text("agate color_map { [0 A][1 B] } scale 0.6"),
    "marble_turbulence": scene_text("marble turbulence 0.8 color_map { [0 A][1 B] } scale 0.7"),
    "wood_turbulence": scene_text("wood turbulence 0.1 color_map { [0 A][1 B] } scale 0.3"),
    "checker_turbulence": scene_text("checker A, B turbulence 0.3 scale 0.5"),
    "granite_turbulence_octaves": scene_text("granite turbulence 0.5 octaves 4 omega 0.6 "
                                             "lambda 2.5 color_map { [0 A][1 B] }"),
    "gradient_vector_turbulence": scene_text("gradient x turbulence <0.3, 0.1, 0> color_map "
                                             "{ [0 A][1 B] } rotate y*30"),
    # the colour of POV-Ray's quick previews, not of its +Q9 render
    "quick_color": scene_text("checker A, B quick_color C"),
    "phong_metallic": scene_text("checker A, B", finish="finish { phong 0.8 metallic }"),
    "reflection": scene_text("hexagon A, B, C", finish="finish { reflection 0.4 }"),
    "colour_ambient_emission": scene_text(
        "gradient x color_map { [0 A][1 B] }",
        finish="finish { ambient rgb <0.3, 0.2, 0.1> emission 0.2 }"),
    "declared_pigment_and_map": HEADER + """
#declare Map = color_map { [0 A][0.5 B][1 C] }
#declare Stripes = pigment { gradient x color_map { Map } scale 0.5 }
plane { y, -1.05 pigment { Stripes rotate y*30 } }
sphere { <0, 0.3, 0>, 1.3 pigment { Stripes frequency 2 } }
""",
    # object transforms after a texture move it; those before it do not
    "object_and_texture_transforms": HEADER + """
plane { y, -1.05 translate x*0.5 pigment { checker A, B } scale 0.7 }
sphere { 0, 1.3 texture { pigment { gradient y color_map { [0 A][1 B] } } scale 0.6 }
         translate y*0.3 }
""",
    "union_texture": HEADER + """
union {
  sphere { <-0.8, 0.3, 0>, 0.8 }
  sphere { <0.8, 0.3, 0>, 0.8 pigment { C } }
  plane { y, -1.05 }
  pigment { onion color_map { [0 A][1 B] } scale 0.7 }
  translate x*0.2 rotate y*20
}
""",
}

#: sky_sphere: its pigment at the ray's direction, reflected in the ball; the background
#: behind an opaque sky does not show
SKY_HEADER = HEADER.replace("look_at <0, 0.2, 0>", "look_at <0, 1.5, 0>") + """
background { rgb <0.3, 0.3, 0.3> }
sphere { <0, 0.3, 0>, 1.3 pigment { A } finish { reflection 0.5 } }
"""
CASES |= {
    "sky_sphere_plain": SKY_HEADER + "sky_sphere { pigment { B } }",
    "sky_sphere_gradient": SKY_HEADER + "sky_sphere { pigment { gradient y color_map "
                                        "{ [0 A][0.3 B][1 C] } } }",
    # the last pigment hides the one before it; emission and the sky's transforms
    "sky_sphere_layers_emission_transforms": SKY_HEADER + """
sky_sphere { pigment { rgb 0.2 } pigment { gradient y color_map { [0 A][1 B] } scale 0.5 }
             emission rgb <0.8, 1, 1.2> rotate x*20 translate y*0.1 }""",
    "sky_sphere_declared": SKY_HEADER + """
#declare Sky = sky_sphere { pigment { checker A, C scale 0.2 } }
sky_sphere { Sky rotate y*30 }""",
}


def _render_both(text: str):
    scene = ddrlang.parse(text, "pattern.pov", WIDTH, HEIGHT)
    return scene, render(scene), render_povray(text, WIDTH, HEIGHT).image


@pytest.mark.povray
@pytest.mark.parametrize("case", list(CASES))
def test_pattern_matches_povray(case):
    text = CASES[case]
    _, expressions, reference = _render_both(text)
    image = expressions.evaluate()
    bad = disagreeing(image, reference)
    assert bad.sum() <= 0.001 * WIDTH * HEIGHT, f"{bad.sum()} pixels differ from povray"


@pytest.mark.povray
def test_the_cases_show_their_patterns():
    """A case whose pigment came out as one flat colour would prove nothing: each
    differs from the same scene with a plain pigment on a tenth of its pixels."""
    plain = render(ddrlang.parse(scene_text("A"), "plain.pov", 80, 60)).evaluate()
    for case in ("checker", "hexagon", "brick", "planar", "boxed", "spiral2", "average"):
        image = render(ddrlang.parse(CASES[case], "pattern.pov", 80, 60)).evaluate()
        assert (np.abs(image - plain).sum(axis=2) > 0.01).mean() > 0.05, case


NEW_VALUES = {"A": [0.3, 0.9, 0.6], "B": [0.95, 0.9, 0.05], "C": [0.6, 0.1, 0.7]}
#: The cases whose pigments use none of A, B, C
CONSTANT_CASES = {"checker_default_colours", "gradient_default_map", "radial_default_map",
                  "map_literal_colours"}


@pytest.mark.parametrize("case", [c for c in CASES if c not in CONSTANT_CASES])
def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene(case):
    assert_evaluate_is_rerender(lambda: ddrlang.parse(CASES[case], "pattern.pov", 80, 60),
                                NEW_VALUES)


def test_a_plain_pigment_takes_the_plain_path():
    """Transforms of a plain pigment change nothing (POV-Ray drops them): no pattern."""
    scene = ddrlang.parse(HEADER + "sphere { 0, 1 pigment { A scale 2 rotate y*30 } }")
    assert not isinstance(scene.objects[0].texture.pigment, PatternPigment)
    assert undrawn(scene) == []


def test_map_values_are_float32_as_povray_stores_them():
    scene = ddrlang.parse(HEADER + "sphere { 0, 1 pigment { gradient x color_map "
                          "{ [0.1 A] [0.7 B] } } }")
    values = [v for v, _ in scene.objects[0].texture.pigment.entries]
    assert values == [float(np.float32(0.1)), float(np.float32(0.7))]


def test_colour_map_entries_are_the_scene_colour_variables():
    scene = ddrlang.parse(HEADER + "sphere { 0, 1 pigment { gradient x color_map "
                          "{ [0 A] [1 B] } } }")
    leaves = scene.objects[0].texture.pigment.leaves()
    assert [leaf.terms for leaf in leaves] == [((1.0, scene.colors["A"].id),),
                                               ((1.0, scene.colors["B"].id),)]
    assert "pigment" in scene.colors["A"].roles


#: Patterns and modifiers ddrc reads but does not draw yet: kept as features by name.
NOT_DRAWN = [
    ("julia <0.3, 0.2>, 50 color_map { [0 A][1 B] }", "the pigment pattern 'julia'"),
    ("spiral1 3 turbulence 0.2", "'turbulence' in a spiral"),
]


@pytest.mark.parametrize("pigment,name", NOT_DRAWN, ids=[n for _, n in NOT_DRAWN])
def test_what_is_not_drawn_yet_is_a_feature_by_name(pigment, name):
    assert name in undrawn_names(on_a_sphere(HEADER, "pigment", pigment))


#: Bad pigments: the error and its place (line 8 is the sphere after HEADER).
ERRORS = [
    ("checker A, B, C", "'checker' takes at most 2 colours or pigments, not 3", 39),
    ("gradient <0, 0, 0>", "the gradient's direction is the zero vector", 34),
    ("checker A, B brick_size 2", "'brick_size' applies only to the brick pattern", 38),
    ("checker A, B color_map { [0 A][1 B] }", "'color_map' cannot be used with 'checker'", 38),
    ("average", "'average' needs a pigment_map", 25),
    ("bozo noise_generator 4", "noise_generator must be 0, 1, 2 or 3", 46),
    ("bozo agate_turb 2", "'agate_turb' applies only to agate", 30),
    ("bozo metric 1", "'metric' applies only to crackle", 30),
    ("crackle solid 1", "crackle's 'solid' takes no value", 33),
    ("crackle form", "crackle's 'form' takes one value", 33),
    ("checker A, B } } sky_sphere { emission rgb 1 } sphere { 0, 1 pigment { A",
     "a sky_sphere needs a pigment", 42),
    ("gradient x color_map { }", "'color_map' needs at least one entry", 36),
    ("gradient x color_map { Nowhere }", "Nowhere", 48),
    ("gradient x color_map { A }", "'A' is a colour, not a colour map", 48),
    ("gradient x color_map { " + "[0.5 A] " * 257 + "}", "a map has at most 256 entries",
     48 + 8 * 256),
]


@pytest.mark.parametrize("pigment,message,column", ERRORS, ids=[m for _, m, _ in ERRORS])
def test_bad_pigments_are_located_errors(pigment, message, column):
    error = parse_error(on_a_sphere(HEADER, "pigment", pigment), "bad.pov")
    assert message in str(error)
    assert f"bad.pov:8:{column}" in str(error)


def _search_blend_map(value: float, entries: list[float]) -> dict[int, float]:
    """POV-Ray's Search_Blend_Map and the mix of Compute_Pigment, one value at a time."""
    last = len(entries) - 1
    if value >= entries[last]:
        previous = current = last
    else:
        previous = current = 0
        while value > entries[current]:
            previous, current = current, current + 1
    if value == entries[current]:
        previous = current
    if previous == current:
        return {current: 1.0}
    fraction = (value - entries[previous]) / (entries[current] - entries[previous])
    return {previous: 1.0 - fraction, current: fraction}


@pytest.mark.parametrize("entries", [[0.5], [0.0, 1.0], [0.2, 0.4, 0.4, 0.8],
                                     [0.3, 0.1, 0.6]])  # the last: out of order
def test_entry_weights_are_povray_blend_map_search(entries):
    from renderer.patterns.blend import entry_weights
    values = np.concatenate([np.random.default_rng(7).uniform(-0.5, 1.5, 500), entries])
    weights = entry_weights(values, np.array(entries))
    for value, row in zip(values, weights):
        expected = np.zeros(len(entries))
        for index, weight in _search_blend_map(float(value), entries).items():
            expected[index] += weight
        np.testing.assert_allclose(row, expected, rtol=0, atol=1e-15)


def test_literal_colours_of_a_map_vary_and_are_rewritten_in_place():
    """Under ``vary literals`` every colour literal of a map is a variable of its own,
    and the rewrite writes its new value where it stands."""
    text = HEADER + "sphere { 0, 1 pigment { gradient x color_map { [0 rgb <1, 0, 0>] " \
                    "[1 rgb <0, 0, 1>] } } }\n"
    scene = ddrlang.parse(text, "map.pov", vary_literals=True)
    first, second = scene.objects[0].texture.pigment.leaves()
    names = [scene.symbols[first.terms[0][1]].name, scene.symbols[second.terms[0][1]].name]
    assert all(scene.colors[name].is_variable for name in names)
    rewritten = ddrlang.rewrite(text, scene, {names[1]: np.array([0.25, 0.5, 0.75])})
    again = ddrlang.parse(rewritten, "map.pov")
    leaf = again.objects[0].texture.pigment.leaves()[1]
    np.testing.assert_allclose(leaf.value(again.symbols), [0.25, 0.5, 0.75])
