"""``prism`` against POV-Ray 3.7: every spline and sweep, sub-polygons, ``open``, CSG.

Each scene is rendered by POV-Ray and by ``renderer.render`` at 160x120; at least
99.9% of the pixels must agree within 2e-3 relative + 1e-4 absolute.  The
scenes put POV-Ray's rules where they decide pixels: holes from sub-polygons
(even-odd), caps seen from above and below, the inside of an open prism, a
conic sweep's apex side, CSG cuts through walls and caps, shadows.
"""
import numpy as np
import pytest
from povray_extents import extents_of, povray_extents_of
from povray_match import assert_matches_povray

import ddrlang
from ddrlang import prisms
from ddrlang.errors import DdrValueError
from renderer.shapes import SHAPES

HEAD = """#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <1.5, 4, -5> look_at <0, 0.3, 0> angle 45 }
light_source { <4, 8, -5> color rgb 1 }
light_source { <-6, 3, -2> color rgb 0.4 }
background { color rgb <0.2, 0.25, 0.3> }
plane { y, -1.2 pigment { color rgb 0.7 } }
"""

SQUARE_WITH_HOLE = """10, <-1.2, -1>, <1.2, -1>, <1.2, 1>, <-1.2, 1>, <-1.2, -1>,
    <-0.5, -0.4>, <0.5, -0.4>, <0.5, 0.4>, <-0.5, 0.4>, <-0.5, -0.4>"""

#: name -> the objects of a scene (after HEAD).
SCENES = {
    "linear_sub_polygons": f"""prism {{ linear_sweep linear_spline -0.5, 0.6, {SQUARE_WITH_HOLE}
        pigment {{ rgb <0.9, 0.3, 0.2> }} finish {{ phong 0.5 }} rotate y*20 }}""",
    "linear_overlapping": """prism { 0, 0.5, 8, <-1, -1>, <0.6, -1>, <0.6, 0.6>, <-1, -1>,
        <-0.6, -0.8>, <1, -0.3>, <0, 1>, <-0.6, -0.8>
        pigment { rgb <0.3, 0.8, 0.4> } rotate y*-15 }""",
    "quadratic": """prism { quadratic_spline 0, 0.8, 8, <1, -1>, <1.2, 0>, <0.4, 1>, <-0.8, 0.7>,
        <-1.1, -0.5>, <0, -1>, <1.2, 0>, <0.4, 1>
        pigment { rgb <0.9, 0.7, 0.2> } finish { phong 0.6 } rotate y*30 }""",
    "cubic": """prism { cubic_spline -0.2, 0.7, 8, <0, 1.2>, <1.2, 0.6>, <0.8, -0.8>,
        <-0.6, -1>, <-1.2, 0.3>, <0, 1.2>, <1.2, 0.6>, <0.8, -0.8>
        pigment { rgb <0.3, 0.5, 0.9> } finish { specular 0.4 } }""",
    "bezier": """prism { bezier_spline 0, 0.6, 16,
        <-1, -1>, <-0.3, -1.4>, <0.3, -1.4>, <1, -1>, <1, -1>, <1.5, -0.3>, <1.5, 0.3>, <1, 1>,
        <1, 1>, <0.3, 0.4>, <-0.3, 1.6>, <-1, 1>, <-1, 1>, <-0.6, 0.3>, <-1.4, -0.3>, <-1, -1>
        pigment { rgb <0.8, 0.3, 0.8> } rotate y*10 }""",
    "bezier_two_loops": """prism { bezier_spline 0, 0.5, 16,
        <-1.4, -1>, <-1.4, 1.3>, <1.4, 1.3>, <1.4, -1>, <1.4, -1>, <0.5, -1.2>, <-0.5, -1.2>, <-1.4, -1>,
        <-0.5, -0.3>, <-0.5, 0.4>, <0.5, 0.4>, <0.5, -0.3>, <0.5, -0.3>, <0.2, -0.5>, <-0.2, -0.5>, <-0.5, -0.3>
        pigment { rgb <0.2, 0.8, 0.8> } }""",
    "conic_linear": """prism { conic_sweep linear_spline 0, 1, 5, <-1, -1>, <1, -1>, <1, 1>, <-1, 1>,
        <-1, -1> rotate x*180 translate y*1 pigment { rgb <0.9, 0.5, 0.2> } }""",
    "conic_truncated_cubic": """prism { conic_sweep cubic_spline 0.4, 1, 8, <0, 1.2>, <1.2, 0.6>,
        <0.8, -0.8>, <-0.6, -1>, <-1.2, 0.3>, <0, 1.2>, <1.2, 0.6>, <0.8, -0.8>
        rotate x*180 translate y*1 scale 1.3 pigment { rgb <0.5, 0.9, 0.3> } }""",
    "conic_quadratic_apex": """prism { conic_sweep quadratic_spline 0, 1.2, 8, <1, -1>, <1.2, 0>,
        <0.4, 1>, <-0.8, 0.7>, <-1.1, -0.5>, <0, -1>, <1.2, 0>, <0.4, 1>
        translate -y*0.8 pigment { rgb <0.9, 0.9, 0.4> } }""",
    "open": f"""prism {{ linear_spline -0.5, 0.6, {SQUARE_WITH_HOLE} open
        pigment {{ rgb <0.9, 0.6, 0.3> }} rotate <-20, 30, 0> }}""",
    "open_conic": """prism { conic_sweep linear_spline 0.3, 1, 4, <-1, -1>, <1, -1>, <0, 1>,
        <-1, -1> open sturm rotate x*180 translate y*1.2 scale 1.5
        pigment { rgb <0.4, 0.7, 0.9> } }""",
    "difference": f"""difference {{ box {{ <-1, -1, -1>, <1, 0.4, 1> }}
        prism {{ -2, 2, {SQUARE_WITH_HOLE} scale 0.6 }}
        pigment {{ rgb <0.7, 0.7, 0.9> }} rotate y*25 }}""",
    "intersection": """intersection { prism { cubic_spline -1, 1, 8, <0, 1.2>, <1.2, 0.6>,
        <0.8, -0.8>, <-0.6, -1>, <-1.2, 0.3>, <0, 1.2>, <1.2, 0.6>, <0.8, -0.8> rotate x*90 }
        sphere { 0, 1.1 } pigment { rgb <0.9, 0.4, 0.4> } rotate y*-30 }""",
    "transformed": """prism { bezier_spline 0, 0.6, 16,
        <-1, -1>, <-0.3, -1.4>, <0.3, -1.4>, <1, -1>, <1, -1>, <1.5, -0.3>, <1.5, 0.3>, <1, 1>,
        <1, 1>, <0.3, 0.4>, <-0.3, 1.6>, <-1, 1>, <-1, 1>, <-0.6, 0.3>, <-1.4, -0.3>, <-1, -1>
        scale <1.4, 0.6, 0.8> rotate <50, 20, 10> translate 0.2*y pigment { rgb <0.6, 0.9, 0.6> } }""",
}


@pytest.mark.povray
@pytest.mark.parametrize("name", SCENES)
def test_prism_matches_povray(name):
    text = HEAD + SCENES[name]
    assert_matches_povray(text, name)


@pytest.mark.parametrize("text, words", [
    ("prism { 0, 1, 4, <0, 0>, <1, 0>, <0, 1> }", "the prism says 4 points but lists 3"),
    ("prism { 0, 1, 2, <0, 0>, <1, 0> }", "a prism with a linear_spline needs at least 3 points"),
    ("prism { cubic_spline 0, 1, 5, 0, x, y, 0, x }",
     "a prism with a cubic_spline needs at least 6 points"),
    ("prism { bezier_spline 0, 1, 6, 0, <1, 0>, <1, 1>, 0, 0, 0 }",
     "four points per segment: 6 is not a multiple of 4"),
    ("prism { quadratic_spline 0, 1, 7, <1, -1>, <1, 0>, <0, 1>, <-1, 0>, <1, 0>, <0, 1>, <5, 5> }",
     "too few points in the prism"),
    ("prism { 0, 1, 3, <0, 0>, \"a\", <0, 1> }", "expected a 2-D vector, found a string"),
])
def test_bad_prisms_are_named_where_they_are(text, words):
    with pytest.raises((DdrValueError, ddrlang.errors.DdrTypeError)) as info:
        ddrlang.parse("#version 3.7;\n" + text)
    assert words in info.value.message
    assert info.value.line == 2 and info.value.column >= 1


def test_an_open_linear_prism_is_closed_and_other_open_ones_are_not_drawn():
    """Parse_Prism closes a linear spline that does not close (with a warning) and
    draws no other spline that does not close."""
    square = ddrlang.parse("#version 3.7;\nprism { 0, 1, 4, <0, 0>, <1, 0>, <1, 1>, <0, 1> }")
    assert any("the linear prism is not closed" in w for w in square.warnings)
    assert len(square.objects[0].shape.params["segments"]) == 4
    bezier = ddrlang.parse("#version 3.7;\nprism { bezier_spline 0, 1, 8, <0, 0>, <1, 0>, "
                           "<1, 1>, <2, 2>, <2, 2>, <3, 3>, <3, 4>, <5, 5> }")
    assert bezier.objects[0].shape.params["degenerate"]
    assert any("draws nothing" in w for w in bezier.warnings)
    shape = SHAPES["prism"].create(bezier.objects[0].shape.params, np.eye(4))
    origin = np.array([[0.5, 5.0, 0.5], [1.0, 0.5, -5.0]])
    t, _ = shape.intersect(origin, np.array([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]), 1e-4)
    assert np.isinf(t).all()


def test_sub_polygons_become_their_own_segments():
    """Compute_Prism skips from a sub-polygon's closing point to the next one's start."""
    points = np.array([[0, 0], [1, 0], [0, 1], [0, 0], [2, 2], [3, 2], [2, 3], [2, 2]], float)
    coefficients = prisms.segments(points, "linear_spline")
    starts = coefficients[:, 3]
    np.testing.assert_array_equal(starts, [[0, 0], [1, 0], [0, 1], [2, 2], [3, 2], [2, 3]])
    assert prisms.closure(points, "linear_spline")[0]


EXTENTS = """#declare P1 = prism { conic_sweep cubic_spline 0.4, 1, 8, <0, 1.2>, <1.2, 0.6>,
  <0.8, -0.8>, <-0.6, -1>, <-1.2, 0.3>, <0, 1.2>, <1.2, 0.6>, <0.8, -0.8> scale <1, 2, 3> }
#declare P2 = prism { bezier_spline 0, 0.6, 8, <-1, -1>, <-0.3, -1.4>, <0.3, -1.4>, <1, -1>,
  <1, -1>, <0, 2>, <-1.5, 0.3>, <-1, -1> translate <1, 2, 3> }
#declare P3 = prism { quadratic_spline 0, 0.8, 8, <1, -1>, <1.2, 0>, <0.4, 1>, <-0.8, 0.7>,
  <-1.1, -0.5>, <0, -1>, <1.2, 0>, <0.4, 1> }
"""


@pytest.mark.povray
def test_extents_are_povrays():
    """min_extent and max_extent of prisms: POV-Ray's box (spline extremes for
    quadratic and cubic splines, the control points for Bezier ones, a conic
    sweep's scaled by both heights)."""
    names = ("P1", "P2", "P3")
    values = extents_of(EXTENTS, names)
    povray = povray_extents_of(EXTENTS, names)
    np.testing.assert_allclose(values, povray, rtol=1e-6, atol=1e-7)
