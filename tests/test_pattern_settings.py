"""Scene-wide pattern settings (issue 21): global_settings' ``noise_generator`` is the
generator of every pattern and fog turbulence that names none of its own (POV-Ray's
GetNoiseGen), a pigment_pattern's pigment and a function's too (its f_noise3d, its
pigments and patterns), 1 by default below ``#version 3.5``; pictures against
POV-Ray's."""
from __future__ import annotations

import numpy as np
import pytest

import ddrlang
from ddrc.geometry import RendererGeometry
from ddrlang.errors import DdrError
from renderer import render
from renderer.povray import disagreeing, render_povray
from debug_values import ddrc_debug_values, povray_debug_values
from rerender import assert_evaluate_is_rerender

WIDTH, HEIGHT = 160, 120


def scene_text(settings: str, pigment: str, normal: str = "", version: str = "3.7",
               extra: str = "") -> str:
    return f"""#version {version};
global_settings {{ assumed_gamma 1.0 {settings} }}
camera {{ location <0.3, 2.2, -6> look_at <0, 0.2, 0> }}
light_source {{ <4, 6, -5> rgb 1 }}
#declare A = rgb <0.9, 0.25, 0.1>;
#declare B = rgb <0.1, 0.35, 0.85>;
plane {{ y, -1.05 pigment {{ {pigment} color_map {{ [0 A] [1 B] }} }} {normal} }}
sphere {{ <0, 0.3, 0>, 1.3 pigment {{ {pigment} color_map {{ [0 B] [1 A] }} scale 0.7 }}
         {normal} finish {{ phong 0.5 }} }}
{extra}
"""


GRANITE = "granite scale 2"


def declaring(declarations: str, text: str) -> str:
    """``text`` with ``declarations`` before its colours."""
    return text.replace("#declare A", declarations + "\n#declare A", 1)


#: id -> scene text: each generator through the patterns that call noise.
CASES: dict[str, str] = {
    "granite_generator_1": scene_text("noise_generator 1", GRANITE),
    "granite_generator_3": scene_text("noise_generator 3", GRANITE),
    "bozo_turbulence_1": scene_text("noise_generator 1", "bozo turbulence 0.6 scale 0.5"),
    "marble_turbulence_3": scene_text("noise_generator 3", "marble turbulence 0.8"),
    "wrinkles_1": scene_text("noise_generator 1", "wrinkles scale 0.8"),
    "dents_normal_1": scene_text("noise_generator 1", "gradient x",
                                 "normal { dents 1.5 scale 0.4 }"),
    "own_generator_wins": scene_text("noise_generator 1", "granite noise_generator 3 scale 2"),
    "generator_0_is_the_scene's": scene_text("noise_generator 3",
                                             "granite noise_generator 0 scale 2"),
    "version_3_1_is_generator_1": scene_text("", GRANITE, version="3.1"),
    # a pigment_pattern's pigment, a function's noise and its pigments take it too
    "pigment_pattern_1": scene_text("noise_generator 1",
                                    "pigment_pattern { wrinkles scale 0.8 }"),
    "f_noise3d_3": declaring('#include "functions.inc"', scene_text(
        "noise_generator 3", "function { f_noise3d(x * 2, y * 2, z * 2) }")),
    "function_of_a_pigment_1": declaring(
        "#declare P = function { pigment { granite scale 2 } }",
        scene_text("noise_generator 1", "function { P(x, y, z).gray }")),
    # an isosurface's and a parametric's functions: the settings read before them
    "isosurface_of_noise_1": declaring('#include "functions.inc"', scene_text(
        "noise_generator 1", GRANITE, extra=(
            "isosurface { function { y - 0.4 * f_noise3d(x * 2, 0, z * 2) } open max_gradient 3"
            " contained_by { box { <-2, -1, -2>, <2, 1, 2> } } pigment { rgb 0.8 }"
            " translate <0, -0.4, -1.5> }"))),
    "parametric_of_a_pattern_1": declaring(
        "#declare W = function { pattern { granite scale 0.5 } }", scene_text(
            "noise_generator 1", GRANITE, extra=(
                "parametric { function { u } function { 0.6 * W(u, v, 0) } function { v }"
                " <-1.5, -1>, <1.5, 0> contained_by { box { <-2, -0.1, -1.1>, <2, 0.7, 0.1> } }"
                " accuracy 0.02 max_gradient 4 pigment { rgb 0.8 } translate <0, -0.6, -1.5> }"))),
    "fog_turbulence_3": scene_text("noise_generator 3", "gradient x", extra=(
        "fog { distance 6 color rgb <0.7, 0.7, 0.8> turbulence 0.8 turb_depth 0.6 }")),
}


@pytest.mark.povray
@pytest.mark.parametrize("case", list(CASES))
def test_scene_generator_matches_povray(case):
    text = CASES[case]
    image = render(ddrlang.parse(text, "settings.pov", WIDTH, HEIGHT)).evaluate()
    reference = render_povray(text, WIDTH, HEIGHT).image
    bad = disagreeing(image, reference)
    assert bad.sum() <= 0.001 * WIDTH * HEIGHT, f"{bad.sum()} pixels differ from povray"


@pytest.mark.parametrize("case", ["granite_generator_1", "bozo_turbulence_1",
                                  "dents_normal_1", "version_3_1_is_generator_1",
                                  "pigment_pattern_1", "f_noise3d_3",
                                  "function_of_a_pigment_1", "isosurface_of_noise_1",
                                  "parametric_of_a_pattern_1", "fog_turbulence_3"])
def test_the_setting_changes_the_picture(case):
    """Each case differs from the same scene under generator 2 (so the setting is read)."""
    text = CASES[case]
    with_setting = render(ddrlang.parse(text, "settings.pov", 80, 60)).evaluate()
    scene = ddrlang.parse(text, "settings.pov", 80, 60)
    assert scene.settings.noise_generator != 2
    from dataclasses import replace
    scene.settings = replace(scene.settings, noise_generator=2)
    default = render(scene).evaluate()
    assert np.abs(with_setting - default).max() > 0.02


def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene():
    assert_evaluate_is_rerender(
        lambda: ddrlang.parse(CASES["bozo_turbulence_1"], "settings.pov", 80, 60),
        {"A": [0.3, 0.9, 0.6], "B": [0.95, 0.9, 0.05]})


@pytest.mark.parametrize("value", ["0", "4", "-1"])
def test_a_generator_out_of_range_is_an_error_at_its_place(value):
    text = scene_text(f"noise_generator {value}", GRANITE)
    with pytest.raises(DdrError, match="noise_generator in global_settings") as caught:
        ddrlang.parse(text, "settings.pov", 80, 60)
    assert caught.value.line == 2


@pytest.mark.povray
def test_a_function_called_while_the_scene_is_read_takes_the_generator_then_in_effect():
    """A call in the scene's expressions evaluates the function with the generator of
    the global_settings read so far (its noise, its pigments' patterns), as POV-Ray's
    parser does: the same call prints other values before and after them."""
    calls = {"pigment": "str(P(0.31, 0.27, 0.13).gray, 0, 9)",
             "pattern": "str(Q(0.31, 0.27, 0.13), 0, 9)",
             "noise": "str(f_noise3d(0.31, 0.27, 0.13), 0, 9)"}
    lines = ['#version 3.7;', 'global_settings { assumed_gamma 1.0 }',
             '#include "functions.inc"',
             "#declare P = function { pigment { granite scale 0.5 } }",
             "#declare Q = function { pattern { bozo scale 0.2 } }"]
    for settings in ("", "global_settings { noise_generator 1 }",
                     "global_settings { noise_generator 3 }"):
        lines.append(settings)
        lines += [f'#debug concat("case {label}_{len(lines)} ", {call}, "\\n")'
                  for label, call in calls.items()]
    text = "\n".join(lines) + "\n"
    ours = ddrc_debug_values(text, RendererGeometry())
    assert ours == povray_debug_values(text, 9)
    for label in calls:
        assert len({value for case, value in ours.items() if case.startswith(label)}) == 3
