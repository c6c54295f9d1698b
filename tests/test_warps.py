"""A pigment's warps (issue 21): ``turbulence``, ``repeat``, ``black_hole`` and the
mapping warps ``planar``, ``cylindrical``, ``spherical``, ``toroidal`` and ``cubic``,
applied where they are written among the pigment's transforms (POV-Ray's
Warp_EPoint), against POV-Ray's pictures at 160x120."""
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
    "black_hole": plane("checker A, B scale 0.2 warp { black_hole <0.3, 0.2, 0>, 1.2 }"),
    "black_hole_falloff_strength": plane("checker A, B scale 0.2 warp { black_hole <0.3, 0.2, "
                                         "0>, 1.2 falloff 3 strength 0.75 }"),
    "black_hole_strong_inverse": plane(f"gradient x {MAP} scale 0.5 warp {{ black_hole 0, 1.5 "
                                       "strength 2.5 falloff 1 inverse }"),
    "black_hole_repeat": plane("checker A, B scale 0.15 warp { black_hole 0, 0.4 strength 1.5 "
                               "repeat <1, 0.8, 0> }"),
    "black_hole_repeat_turbulence": plane("checker A, B scale 0.15 warp { black_hole <0.1, 0.2, "
                                          "0>, 0.4 falloff 3 repeat <1.25, 1, 0> "
                                          "turbulence <0.3, 0.2, 0> inverse }"),
    "black_hole_turbulence_then_repeat": plane("checker A, B scale 0.15 warp { black_hole 0, "
                                               "0.35 turbulence <0.5, 0.5, 0> repeat <0.6, 0.9, "
                                               "0> }"),
    "black_hole_type_1": plane("checker A, B scale 0.2 warp { black_hole 0, 1.5 type 1 }"),
    "black_holes_moved": plane("checker A, B scale 0.2 warp { black_hole <0.5, 0, 0>, 1 } "
                               "rotate z*30 warp { black_hole <-0.5, 0.3, 0>, 0.8 inverse "
                               "falloff 4 } scale 1.3"),
    "planar": HEADER + f"""
sphere {{ 0, 1.5 pigment {{ gradient x {MAP} scale 0.5 warp {{ planar }} }} rotate <20, 30, 0> }}
""",
    "planar_oriented": HEADER + f"""
sphere {{ 0, 1.5 pigment {{ checker A, B scale 0.3 warp {{ planar <0, 1, 0>, 0.15 }} }}
         rotate <20, 30, 0> }}
""",
    "planar_oblique": HEADER + f"""
sphere {{ 0, 1.5 pigment {{ checker A, B scale 0.3 warp {{ planar <1, 1, 0> 0.4 }} }}
         rotate <-30, 10, 0> }}
""",
    "cylindrical": HEADER + f"""
sphere {{ 0, 1.5 pigment {{ checker A, B scale <0.125, 0.3, 1> warp {{ cylindrical }} }}
         rotate <-30, 20, 0> }}
""",
    "cylindrical_oriented_dist_exp": HEADER + f"""
sphere {{ 0, 1.5 pigment {{ gradient x {MAP} scale 0.25 warp {{ cylindrical orientation y
         dist_exp 1 }} }} rotate <-30, 20, 0> }}
""",
    "spherical": HEADER + f"""
sphere {{ 0, 1.5 pigment {{ checker A, B scale <0.0625, 0.125, 1> warp {{ spherical }} }}
         rotate <-30, 20, 0> }}
""",
    "spherical_oriented_dist_exp": HEADER + f"""
box {{ -1.2, 1.2 pigment {{ gradient y {MAP} scale 0.3 warp {{ spherical orientation <1, 0, 1>
       dist_exp 0.5 }} }} rotate <-30, 35, 0> }}
""",
    "toroidal": HEADER + f"""
torus {{ 1.2, 0.5 pigment {{ checker A, B scale <0.0625, 0.125, 1> warp {{ toroidal
         major_radius 1.2 }} }} rotate -x*60 }}
""",
    "toroidal_oriented_dist_exp": HEADER + f"""
sphere {{ 0, 1.6 pigment {{ gradient x {MAP} scale 0.2 warp {{ toroidal orientation x
         dist_exp 2 major_radius 0.8 }} }} rotate <-30, 20, 0> }}
""",
    "cubic": HEADER + f"""
box {{ -1, 1 pigment {{ checker A, B scale <1/16, 1/12, 1> warp {{ cubic }} }}
      rotate <-30, 35, 0> }}
""",
    "cubic_on_a_sphere": HEADER + f"""
sphere {{ 0, 1.5 pigment {{ gradient x {MAP} scale 0.1 warp {{ cubic }} rotate z*20 }}
         rotate <-50, 35, 0> }}
""",
    # a normal's warps move its pattern's point; its transforms between them turn the
    # normal too (Warp_Normal)
    "normal_bumps_turbulence": HEADER + """
sphere { 0, 1.5 pigment { A } normal { bumps 0.8 scale 0.3 warp { turbulence 0.5 } rotate z*30
         scale <1, 2, 1> } finish { phong 0.6 } }
""",
    "normal_bozo_cylindrical": HEADER + """
sphere { 0, 1.5 pigment { B } normal { bozo 1.2 scale <0.05, 0.2, 0.2> warp { cylindrical }
         scale 0.7 } finish { phong 0.6 } rotate <-30, 20, 0> }
""",
    "normal_dents_black_hole": plane("A } normal { dents 1 scale 0.3 warp { black_hole 0, 1.5 "
                                     "strength 2 } scale 1.2"),
    "normal_map_repeat_spherical": HEADER + """
sphere { 0, 1.5 pigment { C } normal { gradient y normal_map { [0.3 bumps 0.6 scale 0.2]
         [0.7 wrinkles 0.7 scale 0.3] } scale 0.25 warp { repeat y*0.5 flip y }
         warp { spherical } } finish { phong 0.6 } rotate <-30, 20, 0> }
""",
    "in_a_function_pattern": HEADER + f"""
#declare Bricks = function {{ pattern {{ gradient x triangle_wave
                            warp {{ turbulence 0.3*x octaves 1 }} warp {{ planar z 0 }}
                            warp {{ repeat z offset <0.5, 5, 0> }} rotate -90*x }} }}
plane {{ z, 0 pigment {{ function {{ Bricks(x*2, y*3, z) }} {MAP} rotate x*60 }}
         finish {{ ambient 0.3 }} }}
""",
    "in_a_texture_pattern": HEADER + """
sphere { 0, 1.5 texture { checker texture { pigment { A } finish { phong 0.5 } }
         texture { pigment { B } } scale <0.0625, 0.125, 1> warp { spherical } }
         rotate <-30, 20, 0> }
""",
    "tiles_like_textures_inc": plane("boxed scale 0.5 translate <0.5, 0.5, 0> "
                                     "warp { repeat x } warp { repeat y } warp { planar z, 0 } "
                                     f"{MAP} scale 0.6 rotate z*15"),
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
                                  "in_a_pigment_map", "black_hole_repeat_turbulence",
                                  "planar_oriented", "cylindrical", "spherical", "toroidal",
                                  "cubic", "normal_bumps_turbulence", "normal_dents_black_hole",
                                  "normal_bozo_cylindrical", "normal_map_repeat_spherical"])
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


@pytest.mark.parametrize("case", ["two_warps", "black_hole_repeat_turbulence", "planar_oblique",
                                  "toroidal_oriented_dist_exp", "cubic", "tiles_like_textures_inc",
                                  "normal_map_repeat_spherical"])
def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene(case):
    assert_evaluate_is_rerender(lambda: ddrlang.parse(CASES[case], "warp.pov", 80, 60),
                                {"A": [0.2, 0.9, 0.5], "B": [0.95, 0.9, 0.1],
                                 "C": [0.5, 0.2, 0.8]})


def test_a_plain_texture_takes_no_warp():
    """POV-Ray's parser stops there ("No matching } in 'texture'")."""
    with pytest.raises(DdrError, match="a plain texture takes no warp") as caught:
        ddrlang.parse(HEADER + "plane { z, 0 texture { pigment { A }\n"
                      "warp { turbulence 0.2 } } }\n", "warp.pov", 8, 6)
    assert (caught.value.line, caught.value.column) == (9, 1)


@pytest.mark.parametrize("warp, message", [
    ("warp { }", "a warp needs a type"),
    ("warp { flip x }", "'flip' is not a warp type"),
    ("warp { repeat <1, 1, 0> }", "repeats along one axis"),
    ("warp { repeat x octaves 2 }", "not an item of a repeat warp"),
    ("warp { turbulence 0.3 flip x }", "not an item of a turbulence warp"),
    ("warp { turbulence }", "takes its amount"),
    ("warp { black_hole 0 }", "takes its centre and its radius"),
    ("warp { black_hole 0, 1 falloff }", "'falloff' takes one value"),
    ("warp { black_hole 0, 1 inverse 2 }", "'inverse' takes no value"),
    ("warp { black_hole 0, 1 orientation y }", "not an item of a black_hole warp"),
    ("warp { planar y }", "its orientation and its offset, or neither"),
    ("warp { cylindrical 2 }", "takes no value after its type"),
    ("warp { spherical major_radius 2 }", "not an item of a spherical warp"),
    ("warp { toroidal orientation 0 }", "orientation is the zero vector"),
    ("warp { cubic dist_exp 1 }", "not an item of a cubic warp"),
])
def test_a_bad_warp_is_an_error_at_its_place(warp, message):
    with pytest.raises(DdrError, match=message) as caught:
        ddrlang.parse(plane(f"gradient x {warp}"), "warp.pov", 8, 6)
    assert caught.value.line == 8


# --- the warped point itself -------------------------------------------------------------
#: case id -> a warp as POV-Ray's text.  Each is printed through ``gradient x``, ``y``
#: and ``z`` (each coordinate of the warped point, modulo 1) at test_noise's points.
VALUE_CASES = {
    "repeat_float_width": "warp { repeat x*0.7 offset <0.3, -0.2, 0.1> flip <1, 0, 1> }",
    "black_hole": "warp { black_hole <0.3, -0.2, 0.5>, 7 }",
    "black_hole_options": "warp { black_hole 1, 5 falloff 0.7 strength 3 inverse }",
    "black_hole_repeat_turbulence": "warp { black_hole <0.1, 0.2, 0.3>, 1.1 falloff 3 "
                                    "repeat <2.5, 2.5, 3> turbulence <0.3, 0.2, 0.5> }",
    "black_hole_turbulence_first": "warp { black_hole 0, 0.7 turbulence <0.5, 0.5, 0> "
                                   "repeat <0.6, 0.6, 1.3> strength 2 }",
    "planar": "warp { planar }",
    "planar_oblique": "warp { planar <1, 1, 0>, 0.4 }",
    "cylindrical": "warp { cylindrical }",
    "cylindrical_options": "warp { cylindrical orientation y dist_exp 1 }",
    "spherical": "warp { spherical }",
    "spherical_options": "warp { spherical orientation <1, 0, 1> dist_exp 0.5 }",
    "toroidal": "warp { toroidal major_radius 1.5 }",
    "toroidal_options": "warp { toroidal orientation x dist_exp 2 major_radius 0.8 }",
    "cubic": "warp { cubic }",
    "among_transforms": "warp { cubic } scale 0.3 rotate <10, 20, 30> warp { black_hole 0, 2 } "
                        "translate 0.2",
}
AXES = ("x", "y", "z")


def _value_texts() -> tuple[str, ...]:
    return tuple(f"gradient {axis} {warp} frequency 0 ramp_wave"
                 for warp in VALUE_CASES.values() for axis in AXES)


def _warped_points(warp: str, points):
    """Our warped points of ``warp`` as ddrc reads it (its front end's values)."""
    from renderer.patterns.blend import pattern_points
    scene = ddrlang.parse(plane(f"gradient x {warp}"), "warp.pov", 8, 6)
    return pattern_points(scene.objects[0].texture.pigment, points)


@pytest.mark.povray
@pytest.mark.parametrize("case", list(VALUE_CASES))
def test_the_warped_point_equals_povrays(case):
    """Each coordinate of the warped point, modulo 1, equals POV-Ray's printed one
    (12 decimals) within 1e-9 at 255 points (random, the lattice, near integers, far)."""
    import numpy as np
    from test_noise import POINTS, TOLERANCE, povray_table
    theirs = povray_table(_value_texts())
    ours = _warped_points(VALUE_CASES[case], POINTS)
    assert np.isfinite(ours).all()
    first = list(VALUE_CASES).index(case) * len(AXES)
    for axis in range(3):
        error = np.abs(ours[:, axis] % 1.0 - theirs[first + axis]) % 1.0
        error = np.minimum(error, 1.0 - error)
        worst = int(np.argmax(error))
        assert error[worst] <= TOLERANCE, (f"{AXES[axis]} at {POINTS[worst]}: ours "
                                           f"{ours[worst, axis]!r}, povray "
                                           f"{theirs[first + axis][worst]!r}")
    moved = np.abs(ours - POINTS).max(axis=1) > 1e-6
    assert moved.mean() > 0.2, "the warp moves too few of the points to show anything"
