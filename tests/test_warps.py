"""A pigment's ``warp { turbulence }`` and ``warp { repeat }`` (issue 21), applied where
they are written among the pigment's transforms (POV-Ray's Warp_EPoint), against
POV-Ray's pictures at 160x120."""
from __future__ import annotations

import pytest

import ddrlang
from ddrlang.errors import DdrError
from renderer import render
from renderer.drawable import undrawn
from renderer.povray import disagreeing, render_povray
from rerender import assert_evaluate_is_rerender

WIDTH, HEIGHT = 160, 120

HEADER = """#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 0, -5> look_at 0 angle 50 }
light_source { <2, 4, -6> rgb 1 }
#declare A = rgb <0.9, 0.3, 0.1>;
#declare B = rgb <0.1, 0.4, 0.9>;
#declare C = rgb <0.2, 0.8, 0.3>;
"""


def plane(pigment: str) -> str:
    return HEADER + f"plane {{ z, 0 pigment {{ {pigment} }} finish {{ ambient 0.3 }} }}\n"


MAP = "color_map { [0 A] [0.5 B] [1 C] }"
#: id -> scene text
CASES: dict[str, str] = {
    "turbulence": plane(f"gradient x {MAP} warp {{ turbulence 0.5 }}"),
    "turbulence_vector_octaves": plane(f"gradient x {MAP} warp {{ turbulence <0.8, 0.2, 0> "
                                       "octaves 2 omega 0.7 lambda 3 }"),
    "turbulence_then_rotate": plane(f"gradient x {MAP} warp {{ turbulence 0.6*x octaves 2 }} "
                                    "rotate z*60 scale 0.7"),
    "rotate_then_turbulence": plane(f"gradient x {MAP} rotate z*60 scale 0.7 "
                                    "warp { turbulence 0.6*x octaves 2 }"),
    "with_classic_turbulence": plane(f"bozo {MAP} turbulence 0.3 warp {{ turbulence 0.4 }} "
                                     "scale 0.5"),
    "repeat": plane(f"gradient x {MAP} scale 0.3 warp {{ repeat x*0.75 }}"),
    "repeat_offset_flip": plane(f"checker A, B scale 0.2 rotate z*20 warp {{ repeat y*0.7 "
                                "offset <0.3, 0, 0> flip y }"),
    "repeat_flip_other_axis": plane(f"gradient y {MAP} scale 0.4 warp {{ repeat x flip y }}"),
    "two_warps": plane(f"gradient x {MAP} warp {{ turbulence 0.3 }} scale 0.5 "
                       "warp { repeat x*0.8 flip x }"),
    "in_a_pigment_map": plane("gradient y pigment_map { [0.3 checker A, B scale 0.2 "
                              "warp { turbulence 0.4 }] [0.7 C] } scale 2 translate -y"),
    "declared_then_moved": HEADER + """
#declare P = pigment { gradient x color_map { [0 A] [1 B] } warp { turbulence 0.5 } }
plane { z, 0 pigment { P rotate z*45 } scale 1.5 finish { ambient 0.3 } }
""",
    "on_a_sphere": HEADER + f"""
sphere {{ 0, 1.5 pigment {{ marble {MAP} warp {{ turbulence 0.3 }} scale 0.6 }}
         rotate y*30 }}
""",
}


@pytest.mark.povray
@pytest.mark.parametrize("case", list(CASES))
def test_warp_matches_povray(case):
    text = CASES[case]
    scene = ddrlang.parse(text, "warp.pov", WIDTH, HEIGHT)
    assert not undrawn(scene)
    image = render(scene).evaluate()
    bad = disagreeing(image, render_povray(text, WIDTH, HEIGHT).image)
    assert bad.sum() <= 0.001 * WIDTH * HEIGHT, f"{bad.sum()} pixels differ from povray"


@pytest.mark.parametrize("case", ["turbulence", "repeat", "turbulence_then_rotate",
                                  "in_a_pigment_map"])
def test_the_warp_changes_the_picture(case):
    """Each case differs from the same pigment without its warps on 5% of its pixels."""
    text = CASES[case]
    warped = render(ddrlang.parse(text, "warp.pov", 80, 60)).evaluate()
    plain_text = text
    while "warp {" in plain_text:
        start = plain_text.index("warp {")
        plain_text = plain_text[:start] + plain_text[plain_text.index("}", start) + 1:]
    plain = render(ddrlang.parse(plain_text, "warp.pov", 80, 60)).evaluate()
    assert disagreeing(warped, plain).mean() > 0.05


def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene():
    assert_evaluate_is_rerender(lambda: ddrlang.parse(CASES["two_warps"], "warp.pov", 80, 60),
                                {"A": [0.2, 0.9, 0.5], "B": [0.95, 0.9, 0.1]})


@pytest.mark.parametrize("where, name", [
    ("pigment { gradient x warp { planar } }", "'warp { planar }' in a pigment"),
    ("pigment { gradient x warp { black_hole 0, 1 } }", "'warp { black_hole }' in a pigment"),
    ("pigment { A } normal { bumps warp { turbulence 0.2 } }",
     "'warp { turbulence }' in a normal"),
    ("texture { pigment { A } warp { turbulence 0.2 } }", "'warp'"),
])
def test_what_is_not_drawn_yet_is_a_feature_by_name(where, name):
    scene = ddrlang.parse(HEADER + f"plane {{ z, 0 {where} }}\n", "warp.pov", 8, 6)
    assert [f.name for f in undrawn(scene)] == [name]


@pytest.mark.parametrize("warp, message", [
    ("warp { }", "a warp needs a type"),
    ("warp { repeat <1, 1, 0> }", "repeats along one axis"),
    ("warp { repeat x octaves 2 }", "not an item of a repeat warp"),
    ("warp { turbulence 0.3 flip x }", "not an item of a turbulence warp"),
])
def test_a_bad_warp_is_an_error_at_its_place(warp, message):
    with pytest.raises(DdrError, match=message) as caught:
        ddrlang.parse(plane(f"gradient x {warp}"), "warp.pov", 8, 6)
    assert caught.value.line == 8
