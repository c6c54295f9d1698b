"""polygon, superellipsoid, lathe, sor, blob and height_field against POV-Ray 3.7.

Each scene below is rendered by ``povray +FE -A`` and by ``renderer.render`` at
160x120; at least 99.9% of the pixels must agree within 2e-3 relative + 1e-4
absolute (the harness of tests/test_csg.py).  The scenes show each shape alone,
under a transform that stretches it, in CSG and clipped, and each of its kinds
(a polygon's sub-polygons and 3-D points; the superellipsoid's exponents below
and above 1; the lathe's four splines; a sor closed and open; a blob's old
components, spheres, cylinders, negative strengths and transformed components;
height fields of a palette PNG and a 16-bit grey one, smooth, with a
water_level; POV-Ray's own images, from its library path).
"""
import numpy as np
import pytest
from test_csg import HEAD

import ddrlang
from ddrlang import errors
from renderer import render
from renderer.povray import disagreeing, render_povray
from rerender import assert_evaluate_is_rerender

WIDTH, HEIGHT = 160, 120

#: name -> the objects of a scene (after HEAD).
SCENES = {
    "polygon": """polygon { 12, <0, 0>, <0, 6>, <4, 6>, <4, 3>, <1, 3>, <1, 0>, <0, 0>,
        <1, 4>, <1, 5>, <3, 5>, <3, 4>, <1, 4> scale 0.3 translate <-1.5, -1, 0> rotate <10, 30, 0>
        pigment { rgb <0.9, 0.3, 0.2> } }
        polygon { 5, <0, 0, 0>, <1, 0, 0.5>, <1, 1, 0.5>, <0, 1, 0>, <0, 0, 0>
        translate <0.5, -0.5, -1> pigment { rgb <0.2, 0.9, 0.3> } }""",
    "polygon_unclosed_and_stretched": """polygon { 5, <0, 0>, <2, 0>, <2, 1>, <1, 2>, <0, 1>
        scale <1, 0.6, 1> rotate <-50, 20, 0> translate <-1, -0.4, 0>
        pigment { rgb <0.3, 0.5, 0.9> } finish { phong 0.6 } }""",
    "polygon_csg": """intersection { polygon { 4, <-2, -2>, <2, -2>, <2, 2>, <-2, 2> }
        sphere { 0, 1.1 } rotate <-60, 10, 0> pigment { rgb <0.9, 0.8, 0.2> } }
        difference { sphere { <1.7, 0, 0>, 0.7 } polygon { 4, <1, -1>, <2.4, -1>, <2.4, 1>, <1, 1> }
        pigment { rgb 0.8 } }""",
    "superellipsoid": """superellipsoid { <0.3, 0.6> pigment { rgb <0.3, 0.6, 0.9> }
        finish { phong 0.5 } rotate <-20, 30, 0> translate <-1, 0, 0> }
        superellipsoid { <1, 0.2> scale 0.6 pigment { rgb <0.9, 0.6, 0.3> } rotate <-20, 30, 0>
        translate <1, 0, 0> }
        superellipsoid { <2.5, 1.5> scale <0.5, 0.3, 0.4> translate <0, 0.8, 0> pigment { rgb 0.9 } }""",
    "superellipsoid_csg": """difference { superellipsoid { <0.2, 0.2> } sphere { <0, 0, -1>, 0.8 }
        pigment { rgb <0.8, 0.3, 0.6> } rotate <-30, 40, 0> scale <1, 0.8, 1> }
        intersection { superellipsoid { <0.5, 1.8> scale 0.7 } box { <-1, -1, -1>, <1, 0.2, 1> }
        translate <1.8, 0, 0> pigment { rgb <0.4, 0.9, 0.5> } clipped_by { plane { z, 0.3 } } }""",
    "lathe": """lathe { linear_spline 5, <0, -1>, <1, -0.8>, <0.6, 0>, <0.8, 0.9>, <0, 1.1>
        pigment { rgb <0.9, 0.3, 0.2> } rotate <-20, 0, 10> translate <-1.3, 0, 0> }
        lathe { quadratic_spline 6, <0.2, -1.2>, <0.3, -1>, <0.7, -0.5>, <0.3, 0.2>, <0.6, 0.8>,
        <0.1, 1.0> pigment { rgb <0.3, 0.9, 0.2> } translate <0.2, 0, 0> }
        lathe { cubic_spline 6, <0.2, -1.2>, <0.3, -1>, <0.7, -0.5>, <0.3, 0.2>, <0.6, 0.8>,
        <0.1, 1.0> pigment { rgb <0.3, 0.5, 0.9> } rotate x*-30 translate <1.6, 0, 0> }""",
    "lathe_bezier": """lathe { bezier_spline 8, <0, -1>, <1, -1>, <1.2, 0>, <0.5, 0>, <0.5, 0>,
        <0.2, 0.5>, <1, 1>, <0, 1> pigment { rgb <0.9, 0.7, 0.2> } finish { phong 0.5 }
        scale <1, 1.2, 0.7> rotate <-10, 20, 0> }""",
    "lathe_csg": """difference { lathe { 4, <0.3, -1>, <1, -1>, <1, 1>, <0.3, 1> }
        box { <-2, -2, -2>, <2, 2, 0> } pigment { rgb <0.9, 0.5, 0.2> } rotate <-30, -20, 0> }
        intersection { lathe { cubic_spline 5, <0, -1.2>, <0.1, -1>, <0.8, 0>, <0.1, 1>, <0, 1.2> }
        sphere { <0, 0.4, 0>, 0.9 } translate <1.9, 0, 0> pigment { rgb <0.5, 0.6, 0.9> } }""",
    "sor": """sor { 6, <0, -1.6>, <0.6, -1.1>, <1.0, -0.4>, <0.5, 0.3>, <0.9, 1.0>, <0.2, 1.5>
        pigment { rgb <0.3, 0.6, 0.9> } rotate <-25, 0, 0> translate <-1, 0, 0> }
        sor { 5, <0, 0>, <0.5, 0>, <0.3, 0.5>, <0.6, 1.0>, <0.3, 1.5> open
        pigment { rgb <0.9, 0.6, 0.3> } rotate x*-40 translate <1.2, -0.5, 0> }""",
    "sor_csg": """difference { sor { 5, <0, -1.2>, <0.8, -1>, <0.5, 0>, <0.9, 1>, <0, 1.2> }
        cylinder { <0, 0, -2>, <0, 0, 2>, 0.3 } pigment { rgb <0.9, 0.9, 0.4> } rotate <-20, 30, 0>
        scale <1.2, 0.8, 1> }
        intersection { sor { 4, <0, 0>, <0.6, 0.2>, <0.3, 1.2>, <0.2, 1.4> } plane { x, 0.1 }
        translate <1.8, -0.8, 0> pigment { rgb 0.85 } finish { reflection 0.3 } }""",
    "blob": """blob { threshold 0.6 component 1.0, 1.0, <0.75, 0, 0>
        component 1.0, 1.0, <-0.375, 0.64952, 0> component 1.0, 1.0, <-0.375, -0.64952, 0>
        pigment { color rgb <0.7, 0, 0.05> } finish { phong 1 } rotate 30*y translate <-1.3, 0, 0> }
        blob { threshold 0.5 sphere { <-2, 0, 0>, 1, 2 } cylinder { <-2, 0, 0>, <2, 0, 0>, 0.5, 1 }
        cylinder { <0, 0, -2>, <0, 0, 2>, 0.5, 1 } cylinder { <0, -2, 0>, <0, 2, 0>, 0.5, strength 1 }
        sphere { <0, 0.5, 0>, 0.6, -1 scale <1, 2, 1> }
        pigment { color rgb <0.2, 0.8, 0.3> } scale 0.45 rotate <-20, 20, 0> translate <1.2, 0, 0> }""",
    "blob_transformed_components": """blob { threshold 0.4
        sphere { 0, 1, 1 scale <1.5, 0.6, 1> rotate z*30 translate x*-0.4 }
        sphere { <0.6, 0.2, 0>, 0.5, 1 scale 1.6 }
        cylinder { <0, -1, 0>, <0, 1, 0>, 0.4, 1 scale <1, 1, 2> rotate x*20 }
        sturm hierarchy off pigment { rgb <0.9, 0.8, 0.3> } finish { phong 0.8 }
        scale <1, 0.9, 1.1> rotate y*-25 }""",
    "blob_csg": """difference { blob { threshold 0.5 sphere { <-0.5, 0, 0>, 1, 1 } sphere { <0.5, 0, 0>, 1, 1 } }
        box { <-2, 0.2, -2>, <2, 2, 0> } pigment { rgb <0.3, 0.7, 0.9> } rotate <-20, 30, 0> }
        intersection { blob { threshold 0.3 cylinder { <0, -1, 0>, <0, 1, 0>, 0.7, 1 } }
        sphere { <0, 0.8, 0>, 0.8 } translate <1.8, -0.3, 0> pigment { rgb 0.85 }
        finish { reflection 0.3 } }""",
    "height_field": """height_field { png "plasma2.png" translate <-0.5, 0, -0.5> scale <3, 0.6, 3>
        translate y*-1 pigment { rgb <0.9, 0.7, 0.4> } }""",
    "height_field_smooth_water": """height_field { png "plasma2.png" smooth water_level 0.2
        translate <-0.5, 0, -0.5> scale <3, 0.6, 3> rotate y*30 translate y*-1
        pigment { rgb <0.4, 0.7, 0.9> } finish { phong 0.5 } }""",
    "height_field_16_bit": """height_field { "/usr/share/povray-3.7/scenes/advanced/crater/crater_dat.png"
        translate <-0.5, 0, -0.5> scale <4, 0.8, 4> rotate <-10, 30, 0> translate y*-1
        pigment { rgb <0.8, 0.8, 0.7> } finish { phong 0.4 } }""",
    "height_field_csg": """intersection { height_field { png "plasma2.png" translate <-0.5, 0, -0.5>
        scale <3, 0.8, 3> } sphere { <0, 0, 0>, 1.2 } translate y*-0.8 pigment { rgb <0.9, 0.6, 0.4> } }
        sphere { <1.6, 0, 0>, 0.7 clipped_by { height_field { png "plasma2.png"
        translate <-0.5, 0, -0.5> scale <4, 1, 4> translate <1.6, -0.5, 0> } }
        pigment { rgb <0.4, 0.8, 0.5> } }""",
    # functions sampled on a grid as Make_Pattern_Image does: a float function (values
    # beyond 0..1 wrap, as POV-Ray's 16-bit store does), a pigment's grey, noise
    "height_field_function": """#include "functions.inc"
        height_field { function 60, 40 { 0.4 + 0.3 * sin(9 * x) * y
        + 0.1 * f_noise3d(x * 6, y * 6, 0) } translate <-0.5, 0, -0.5> scale <3, 0.8, 3>
        rotate y*20 translate y*-1 pigment { rgb <0.9, 0.7, 0.4> } }
        height_field { function 30, 30 { x * 1.3 - 0.1 } translate <-0.5, 0, -0.5>
        scale <1, 0.3, 1> translate <1.4, 0.3, -1> pigment { rgb 0.8 } }""",
    "height_field_function_pigment": """height_field { function 128, 96 { pigment { agate
        color_map { [0 rgb 0] [0.4 rgb <0.2, 0.3, 0.1>] [1 rgb <1, 0.9, 0.6>] } scale 0.4 } }
        smooth water_level 0.15 translate <-0.5, 0, -0.5> scale <3.5, 0.7, 3.5>
        rotate <-10, 30, 0> translate y*-1 pigment { rgb <0.4, 0.7, 0.9> } finish { phong 0.5 } }
        height_field { function 64, 64 { pigment { checker rgb 1, rgb 0 scale 1/8 } }
        translate <-0.5, 0, -0.5> scale <1.2, 0.1, 1.2> translate <1.5, 0.5, -1.2>
        pigment { rgb <0.9, 0.5, 0.5> } }""",
}

#: Scenes whose ground plane would hide what they show.
NO_GROUND = {name for name in SCENES if name.startswith("height_field")}


def _scene(name: str) -> str:
    head = HEAD.replace("plane { y, -1.2 pigment { color rgb 0.7 } }", "") if name in NO_GROUND else HEAD
    return head + SCENES[name]


@pytest.mark.povray
@pytest.mark.parametrize("name", SCENES)
def test_shape_matches_povray(name):
    text = _scene(name)
    image = render(ddrlang.parse(text, f"<{name}>", WIDTH, HEIGHT)).evaluate()
    reference = render_povray(text, WIDTH, HEIGHT).image
    bad = disagreeing(image, reference)
    assert bad.sum() <= 0.001 * WIDTH * HEIGHT, f"{bad.sum()} pixels differ from povray"


def test_each_shape_shows_in_its_scenes():
    """The scenes above draw the shapes: without them the pictures differ."""
    for name in ("polygon", "superellipsoid", "lathe", "sor", "blob", "height_field",
                 "height_field_function"):
        text = _scene(name)
        drawn = render(ddrlang.parse(text, width=40, height=30)).evaluate()
        empty = render(ddrlang.parse(_scene(name).replace(SCENES[name], ""), width=40,
                                     height=30)).evaluate()
        assert (np.abs(drawn - empty).max(axis=2) > 0.05).sum() > 40, name


COLOURED = """#declare Red = rgb <0.9, 0.2, 0.1>;
#declare Sea = rgb <0.1, 0.5, 0.8>;
#declare Lamp = rgb <1, 0.95, 0.9>;
light_source { <-3, 5, -6> color Lamp }
superellipsoid { <0.4, 0.7> scale 0.6 translate <-1.6, 0, 0> pigment { color Red }
  finish { reflection 0.3 } }
lathe { cubic_spline 5, <0, -1.2>, <0.1, -1>, <0.8, 0>, <0.1, 1>, <0, 1.2> pigment { color Sea } }
sor { 4, <0, 0>, <0.6, 0.2>, <0.3, 1.2>, <0.2, 1.4> translate <1.5, -1, 0> pigment { color Red } }
polygon { 4, <0, 0>, <1, 0>, <1, 1>, <0, 0> translate <-0.5, 0.7, -1> pigment { color Sea } }
blob { threshold 0.5 sphere { 0, 0.6, 1 } sphere { <0.4, 0, 0>, 0.6, 1 } translate <-0.4, 1.2, 0>
  pigment { color Red } }
"""


def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene():
    new = {"Red": [0.3, 0.9, 0.2], "Sea": [0.9, 0.8, 0.1], "Lamp": [0.5, 1.5, 0.8]}
    assert_evaluate_is_rerender(lambda: ddrlang.parse(HEAD + COLOURED, width=40, height=30),
                                new, least_change=1e-3)


def test_a_polygon_is_closed_where_its_points_repeat_the_first():
    """Parse_Polygon: a point within EPSILON of a sub-polygon's first closes it (and
    becomes it exactly); an open last sub-polygon is closed with a warning."""
    (obj,) = ddrlang.parse("polygon { 4, <0, 0>, <1, 0>, <1, 1>, <1e-11, 0> }").objects
    points = obj.shape.params["points"]
    assert len(points) == 4 and np.array_equal(points[3], points[0])
    scene = ddrlang.parse("polygon { 3, <0, 0>, <1, 0>, <1, 1> }")
    assert len(scene.objects[0].shape.params["points"]) == 4
    assert any("not closed" in str(w) for w in scene.warnings)


@pytest.mark.parametrize("size, column", [("1, 20", 25), ("20, 5000", 29)])
def test_a_height_field_function_s_grid_has_at_least_two_points_a_side(size, column):
    with pytest.raises(errors.DdrError, match="2 to 4096 points a side") as err:
        ddrlang.parse(f"height_field {{ function {size} {{ x }} }}")
    assert err.value.column == column


def test_a_blob_component_s_own_texture_is_not_drawn_yet():
    (obj,) = ddrlang.parse("blob { sphere { 0, 1, 1 pigment { rgb 1 } } }").objects
    assert [f.name for f in obj.features] == ["a blob component's own texture"]


@pytest.mark.parametrize("text,words,column", [
    ("polygon { 2, <0, 0>, <1, 0> }", "the polygon needs a whole number of at least 3 points", 11),
    ("polygon { 4, <0, 0>, <1, 0>, <0, 1> }", "the polygon says 4 points but lists 3", 14),
    ("superellipsoid { <0, 1> }", "the superellipsoid's exponents must be positive", 18),
    ("lathe { bezier_spline 5, <0, 0>, <1, 0>, <1, 1>, <0, 1>, <0, 2> }",
     "a lathe with a bezier_spline has four points per segment", 23),
    ("lathe { 3, <0, 0>, <-1, 1>, <0, 2> }", "the lathe's point 2 has a negative radius", 20),
    ("sor { 4, <0, 0>, <1, 1>, <-1, 2>, <1, 3> }", "the sor's point 3 has a negative radius", 26),
    ("sor { 4, <0, 0>, <1, 0>, <1, 0>, <1, 3> }", "the sor's point 3 has a negative radius or "
     "is not above the one before it", 26),
    ("sor { 4, <0, 1>, <1, 0>, <1, 1>, <1, 0> }", "the sor's points 1 to 4 do not rise", 10),
    ("polygon { 3, <0, 0>, <1, 0>, <0, 1> sturm }", "'sturm' applies only to", 37),
    ("blob { threshold 0.5 }", "a blob needs at least one component", 1),
    ('height_field { "no such image.png" }', "the height_field's image 'no such image.png' is in "
     "neither", 16),
    ('height_field { hollow "plasma2.png" }', "'hollow' is not an image type of POV-Ray's", 16),
    ("height_field { sum 1, 1 { x } }", "a height_field of 'sum'", 16),
    ("blob { sphere { 0, 0, 1 } }", "the blob component's radius must be positive", 20),
    ("blob { cylinder { x, x, 1, 1 } }", "the blob cylinder's base and apex are the same", 22),
    ("blob { sphere { 0, 1, 1 open } }", "a blob component takes only transforms and a texture",
     25),
])
def test_bad_shapes_are_errors_at_their_place(text, words, column):
    with pytest.raises(errors.DdrValueError) as info:
        ddrlang.parse(text)
    assert words in info.value.message
    assert (info.value.line, info.value.column) == (1, column)
