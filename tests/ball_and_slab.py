"""The stage of the tests of surfaces that let light through (test_layered,
test_pattern_transparency): a ball and a slab before a checkered floor and wall,
and the two checks of each case's scene, against ``povray +FE -A`` at 160x120 and
by re-rendering at new colours (rerender.py)."""
from __future__ import annotations

import numpy as np
import pytest

import ddrlang
from renderer import render
from renderer.povray import disagreeing, render_povray
from rerender import assert_evaluate_is_rerender

WIDTH, HEIGHT = 160, 120

CAMERA_AND_LIGHTS = """#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0.4, 1.8, -6> look_at <0, 0.6, 0> angle 45 }
light_source { <4, 8, -5> rgb <1.2, 1.1, 1.0> }
light_source { <-6, 3, -3> rgb 0.4 }
"""
#: The texture tests' declared colours A, B, C and textures TA, TB, TC of them.
THREE_TEXTURES = """#declare A = rgb <0.9, 0.35, 0.1>;
#declare B = rgb <0.2, 0.4, 0.9>;
#declare C = rgb <0.3, 0.8, 0.4>;
#declare TA = texture { pigment { A } finish { phong 0.6 phong_size 20 } }
#declare TB = texture { pigment { checker B, rgb <0.9, 0.9, 0.8> scale 0.25 }
                        finish { reflection 0.25 diffuse 0.5 } }
#declare TC = texture { pigment { C } finish { specular 0.6 roughness 0.02 ambient 0.2 } }
"""
_FLOOR_AND_WALL = """#declare D = rgb <0.15, 0.2, 0.3>;
#declare Wall = pigment { checker rgb <0.9, 0.85, 0.7>, D }
plane { y, -0.05 pigment { Wall } }
plane { z, 3 pigment { Wall scale 0.7 } }
"""


def header(colours: str) -> str:
    """The scene before its objects, declaring ``colours`` (the cases' A, B, C) and D,
    the wall's colour."""
    return CAMERA_AND_LIGHTS + colours + _FLOOR_AND_WALL


def ball_and_slab(head: str, body: str) -> str:
    """``head``, then a ball and a slab, each with ``body`` (texture, interior ...)."""
    return (head + f"sphere {{ <-0.7, 1, 0>, 1 {body} }}\n"
            f"box {{ <0.55, 0.05, -0.8>, <1.95, 1.6, -0.6> {body} rotate y*-20 }}\n")


def case_tests(cases: dict[str, tuple[str, dict]], filename: str):
    """The parse of a case's text (named ``filename``) and the two tests over
    ``cases`` (id -> (scene text, colours changed for the evaluate() test)), for a
    test module to take as its own."""
    def parse(text: str, width: int = WIDTH, height: int = HEIGHT):
        return ddrlang.parse(text, filename, width, height)

    @pytest.mark.povray
    @pytest.mark.parametrize("name", sorted(cases))
    def test_case_matches_povray(name):
        text = cases[name][0]
        image = render(parse(text)).evaluate()
        bad = disagreeing(image, render_povray(text, WIDTH, HEIGHT).image)
        assert bad.mean() <= 0.001, f"{int(bad.sum())} pixels differ: {np.argwhere(bad)[:8]}"

    @pytest.mark.parametrize("name", sorted(cases))
    def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene(name):
        text, new = cases[name]
        assert_evaluate_is_rerender(lambda: parse(text, 80, 60), new)

    return (parse, test_case_matches_povray,
            test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene)
