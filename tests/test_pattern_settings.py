"""Scene-wide pattern settings (issue 21): global_settings' ``noise_generator`` is the
generator of every pattern and fog turbulence that names none of its own (POV-Ray's
GetNoiseGen), 1 by default below ``#version 3.5``; pictures against POV-Ray's."""
from __future__ import annotations

import numpy as np
import pytest

import ddrlang
from ddrlang.errors import DdrError
from renderer import render
from renderer.povray import disagreeing, render_povray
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
                                  "fog_turbulence_3"])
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
