"""parametric against POV-Ray 3.7 (issue 22).

Each scene below is rendered by ``povray +FE -A`` and by ``renderer.render`` at
160x120; at least 99.9% of the pixels must agree within 2e-3 relative + 1e-4
absolute (the harness of tests/test_csg.py).  The surfaces take each branch of
fpmetric.cpp's subdivision: box and sphere containers, ``precompute`` of all axes
and of one, ``accuracy`` and ``max_gradient``, transforms, shadows on the floor and
on themselves, ``clipped_by``, an intersection (a parametric has no inside).
"""
import numpy as np
import pytest
from test_csg import HEAD

import ddrlang
from ddrlang.errors import DdrError
from povray_match import assert_matches_povray
from rerender import assert_evaluate_is_rerender


#: name -> the objects of a scene (after HEAD).
SCENES = {
    "in_a_box": """parametric { function { u * v * sin(15 * v) }, function { v },
        function { u * v * cos(15 * v) } <0, 0.05>, <1, 1>
        contained_by { box { <-1, -1, -1>, <1, 1, 1> } } accuracy 0.02
        pigment { rgb <0.9, 0.6, 0.3> } finish { phong 0.5 } rotate 180*x translate y*0.5 }""",
    "precomputed_moebius": """parametric { function { cos(u) + v * cos(u / 2) * cos(u) }
        function { sin(u) + v * cos(u / 2) * sin(u) } function { v * sin(u / 2) }
        <0, -0.3>, <2 * pi, 0.3> contained_by { box { <-2, -2, -2>, <2, 2, 2> } }
        accuracy 0.03 precompute 12, x, y, z rotate <0, 33, 0> pigment { rgb 1 }
        finish { specular 0.4 } }""",
    "in_a_sphere_precomputed_in_y": """parametric { function { u * v * sin(12 * v) }
        function { v } function { u * v * cos(12 * v) } <1, 1>, <0, 0.05>
        contained_by { sphere { <0, 0.5, 0>, 0.8 } } max_gradient 1.2 accuracy 0.04
        precompute 8, y pigment { rgb <0.3, 0.8, 0.5> } rotate <-20, 30, 0> }""",
    "clipped_and_in_csg": """parametric { function { u * v * sin(15 * v) }, function { v },
        function { u * v * cos(15 * v) } <0, 0.05>, <1, 1> accuracy 0.04
        clipped_by { plane { z, 0.1 } } pigment { rgb <0.8, 0.4, 0.8> } translate <-1, 0.2, 0> }
        intersection { parametric { function { u * v * sin(15 * v) }, function { v },
        function { u * v * cos(15 * v) } <0, 0.05>, <1, 1> accuracy 0.04 }
        box { <-0.5, 0.3, -1>, <1, 1, 1> } pigment { rgb <0.9, 0.9, 0.3> } rotate y*30
        translate <1, 0.2, 0> }""",
}


def _scene(name: str) -> str:
    return HEAD + SCENES[name]


@pytest.mark.povray
@pytest.mark.parametrize("name", list(SCENES))
def test_parametric_matches_povray(name):
    assert_matches_povray(_scene(name), name)


COLOURED = """#declare Petal = rgb <0.9, 0.4, 0.5>;
#declare Lamp = rgb <1, 0.95, 0.9>;
light_source { <-3, 5, -6> color Lamp }
parametric { function { u * v * sin(15 * v) }, function { v }, function { u * v * cos(15 * v) }
  <0, 0.05>, <1, 1> accuracy 0.04 pigment { color Petal } translate y*0.3 }
"""


def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene():
    new = {"Petal": [0.3, 0.9, 0.2], "Lamp": [0.5, 1.5, 0.8]}
    assert_evaluate_is_rerender(lambda: ddrlang.parse(HEAD + COLOURED, width=40, height=30),
                                new, least_change=1e-3)


def test_defaults_are_povrays_and_the_corners_are_sorted():
    params = ddrlang.parse("parametric { function { u } function { v } function { 0 } "
                           "<1, 2>, <0, -1> }").objects[0].shape.params
    assert params["u_range"] == (0.0, 1.0) and params["v_range"] == (-1.0, 2.0)
    assert (params["accuracy"], params["max_gradient"], params["precompute_depth"]) == \
        (0.001, 1.0, 0)
    np.testing.assert_array_equal(params["corner1"], [-1, -1, -1])
    params = ddrlang.parse("parametric { function { u } function { v } function { 0 } "
                           "<0, 0>, <1, 1> precompute 5, x, z }").objects[0].shape.params
    assert params["precompute_depth"] == 5 and params["precompute"] == (True, False, True)


@pytest.mark.parametrize("text, message", [
    ("parametric { function { u } function { v } function { 0 } <0, 0>, <1, 1> "
     "precompute 21, x }", "1:85: the precompute depth is 1 to 20, not 21"),
    ("parametric { function { u } function { v } function { 0 } <0, 0>, <1, 1> "
     "precompute 5, 2 }", "1:88: precompute names its axes"),
    ("parametric { function { u } function { v } function { 0 } <0, 0>, <1, 1> "
     "threshold 1 }", "1:74: a parametric has no threshold"),
    ("parametric { function { u } function { v } function { 0 } <0, 0>, <1, 1> "
     "accuracy 0 }", "1:83: the parametric's accuracy must be positive, not 0"),
    ("parametric { function { u } function { v } function { 0 } <0, 0>, <1, 1> "
     "max_gradient -1 }", "1:88: the parametric's max_gradient must be positive"),
    ("parametric { function { u } function { v } photons { } <0, 0>, <1, 1> }",
     "1:44: a parametric starts with its three functions"),
])
def test_bad_parametric_is_an_error_at_its_place(text, message):
    with pytest.raises(DdrError, match=message):
        ddrlang.parse(text)
