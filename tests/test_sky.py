"""The sky_sphere's layers and the background behind them (renderer.sky) against
POV-Ray 3.7, in scenes of language version 3.7 and in older ones (3.6's rule).

Each case: a ball reflecting the sky, under sky pigments with filter and transmit,
their colours the declared variables A, B and C.  The symbolic render at the
scene's own colours must equal POV-Ray's at 160x120 on at least 99.9% of the
pixels within 2e-3 relative + 1e-4 absolute, and ``evaluate()`` at other colours a
render of the changed scene to 1e-9.
"""
from __future__ import annotations

import pytest

import ddrlang
from renderer import render
from renderer.drawable import undrawn
from renderer.povray import disagreeing, render_povray
from rerender import assert_evaluate_is_rerender

WIDTH, HEIGHT = 160, 120

COLOURS = """global_settings { assumed_gamma 1.0 }
camera { location <0.3, 1.2, -6> look_at <0, 1.5, 0> }
light_source { <4, 6, -5> rgb 1 }
#declare A = rgb <0.9, 0.25, 0.1>;
#declare B = rgb <0.1, 0.35, 0.85>;
#declare C = rgb <0.2, 0.8, 0.3>;
#declare AF = rgbf <0.9, 0.25, 0.1, 0.6>;
#declare BT = rgbt <0.1, 0.35, 0.85, 0.5>;
#declare CFT = rgbft <0.2, 0.8, 0.3, 0.3, 0.4>;
background { rgb <0.6, 0.5, 0.3> }
sphere { <0, 0.3, 0>, 1.3 pigment { A } finish { reflection 0.5 } }
"""

#: The skies, each drawn under ``#version 3.7`` and under ``#version 3.6``.
SKIES = {
    "one_filtering_colour": "sky_sphere { pigment { AF } }",
    "transmitting_pattern": "sky_sphere { pigment { gradient y color_map "
                            "{ [0 BT][0.4 CFT][1 rgbt 1] } } }",
    "filter_over_a_pattern": """sky_sphere { pigment { gradient y color_map { [0 A][1 B] } }
  pigment { bozo color_map { [0 AF][0.5 CFT][1 rgbt 1] } scale 0.3 } }""",
    "three_layers_emission": """sky_sphere {
  pigment { gradient y color_map { [0 C][1 B] } scale 2 translate -y }
  pigment { bozo color_map { [0 BT][1 rgbf <1, 1, 1, 1>] } scale 0.4 }
  pigment { gradient x color_map { [0 AF][0.5 rgbt 1][1 CFT] } scale 0.7 }
  emission rgb <0.8, 1, 1.2> rotate z*15 }""",
    "opaque_layer_hides_below": """sky_sphere { pigment { checker A, B scale 0.2 }
  pigment { C } pigment { gradient y color_map { [0 BT][1 AF] } } }""",
}

VERSIONS = {"3.7": "#version 3.7;\n", "3.6": "#version 3.6;\n"}
CASES = {f"{name}_{version.replace('.', '')}": header + COLOURS + sky
         for name, sky in SKIES.items() for version, header in VERSIONS.items()}


def test_the_two_rules_differ():
    """The version matters to a transparent sky (else the 3.6 cases prove nothing)."""
    images = [render(ddrlang.parse(header + COLOURS + SKIES["filter_over_a_pattern"],
                                   "sky.pov", 80, 60)).evaluate() for header in VERSIONS.values()]
    assert abs(images[0] - images[1]).max() > 0.05


RAINBOW_SCENE = """#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 1, -6> look_at <0, 1.5, 0> angle 90 }
light_source { <4, 6, -5> rgb 1 }
#declare A = rgb <0.9, 0.25, 0.1>;
#declare B = rgb <0.1, 0.35, 0.85>;
#declare C = rgb <0.2, 0.8, 0.3>;
#declare AF = rgbf <0.9, 0.25, 0.1, 0.6>;
#declare CT = rgbt <0.2, 0.8, 0.3, 0.5>;
background { rgb <0.3, 0.4, 0.6> }
plane { y, -1 pigment { checker A, C } }
sphere { <1.5, 1, 4>, 1.2 pigment { B } finish { reflection 0.4 } }
"""
BOW = "direction <0.1, -0.2, 1> color_map { [0 rgbf <1, 1, 1, 1>] [0.3 AF] [0.6 B] [0.9 CT] }"
RAINBOWS = {
    "rainbow": f"rainbow {{ angle 30 width 20 {BOW} }}",
    "near_distance": f"rainbow {{ angle 25 width 25 distance 12 {BOW} }}",
    "arc_and_falloff": f"rainbow {{ angle 30 width 20 arc_angle 200 falloff_angle 90 up <0.3, 1, 0> "
                       f"{BOW} }}",
    "falloff_alone": f"rainbow {{ angle 30 width 20 falloff_angle 60 {BOW} }}",
    "two_rainbows_over_fog_and_sky": f"""rainbow {{ angle 28 width 18 arc_angle 300 {BOW} }}
rainbow {{ angle 20 width 30 direction <-0.2, -0.1, 1> color_map {{ [0 rgbt 1] [0.5 C] [1 rgbf <0.3, 0.3, 1, 0.5>] }} }}
fog {{ distance 30 rgb <0.7, 0.7, 0.75> }}
sky_sphere {{ pigment {{ gradient y color_map {{ [0 C] [1 B] }} }} }}""",
}


#: Every case: (scene text, new values of its colours for the re-render check).
SKY_COLOURS = {"A": [0.3, 0.9, 0.6], "B": [0.95, 0.9, 0.05], "C": [0.6, 0.1, 0.7],
               "AF": [0.2, 0.5, 0.9], "BT": [0.9, 0.9, 0.2], "CFT": [0.1, 0.2, 0.9]}
RAINBOW_COLOURS = {"A": [0.3, 0.9, 0.6], "B": [0.95, 0.9, 0.05], "C": [0.6, 0.1, 0.7],
                   "AF": [0.2, 0.5, 0.9], "CT": [0.9, 0.9, 0.2]}
ALL_CASES = ({case: (text, SKY_COLOURS) for case, text in CASES.items()}
             | {case: (RAINBOW_SCENE + bow, RAINBOW_COLOURS) for case, bow in RAINBOWS.items()})


@pytest.mark.povray
@pytest.mark.parametrize("case", list(ALL_CASES))
def test_sky_matches_povray(case):
    text = ALL_CASES[case][0]
    scene = ddrlang.parse(text, "sky.pov", WIDTH, HEIGHT)
    assert undrawn(scene) == []
    image = render(scene).evaluate()
    bad = disagreeing(image, render_povray(text, WIDTH, HEIGHT).image)
    assert bad.sum() <= 0.001 * WIDTH * HEIGHT, f"{bad.sum()} pixels differ from povray"


@pytest.mark.parametrize("case", list(ALL_CASES))
def test_sky_at_new_colours_is_a_rerender(case):
    text, colours = ALL_CASES[case]
    assert_evaluate_is_rerender(lambda: ddrlang.parse(text, "sky.pov", 80, 60), colours)


def test_a_rainbow_shows():
    """Each case differs from the scene without its rainbow on a tenth of its pixels."""
    plain = render(ddrlang.parse(RAINBOW_SCENE, "rainbow.pov", 80, 60)).evaluate()
    for case, bow in RAINBOWS.items():
        if "fog" in case:
            continue
        image = render(ddrlang.parse(RAINBOW_SCENE + bow, "rainbow.pov", 80, 60)).evaluate()
        assert disagreeing(image, plain).mean() > 0.1, case


def test_a_jittered_rainbow_is_named_as_not_reproducible():
    scene = ddrlang.parse(RAINBOW_SCENE + f"rainbow {{ angle 30 width 20 jitter 0.01 {BOW} }}")
    assert [f.name for f in undrawn(scene)] == ["'jitter'"]


@pytest.mark.parametrize("bow,message", [
    ("angle 30 width 5 direction <0, 1, 0> up y", "co-linear"),
    ("angle 30 width 5 direction 0", "direction vector is zero"),
    ("angle 30 width 5 direction z arc_angle 400", "from 0 to 360 degrees"),
    ("angle 30 width 5 direction z arc_angle 90 falloff_angle 120", "smaller than its falloff"),
])
def test_bad_rainbows_are_located_errors(bow, message):
    with pytest.raises(ddrlang.DdrError) as info:
        ddrlang.parse(f"#version 3.7;\nrainbow {{ {bow} color_map {{ [0 rgb 1] [1 rgb 0] }} }}",
                      "bad.pov")
    assert message in str(info.value) and "bad.pov:2:" in str(info.value)
