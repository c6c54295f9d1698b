"""isosurface, the function pattern and the mandel and magnet patterns against POV-Ray 3.7
(issue 22).

Each scene below is rendered by ``povray +FE -A`` and by ``renderer.render`` at
160x120; at least 99.9% of the pixels must agree within 2e-3 relative + 1e-4
absolute (the harness of tests/test_shapes_more.py).  The isosurfaces take each
branch of POV-Ray's search: box and sphere containers, a surface cut by its
container (the container's faces are hit), ``open``, a camera inside the
container, ``threshold``, ``accuracy``, ``max_gradient``, ``max_trace`` and
``all_intersections`` in CSG, under transforms, in shadow; the function patterns
use declared functions, the built-ins, and functions.inc's functions with and
without POV-Ray's noise, with values below 0 and above 1, functions of patterns
(functions.inc's f_agate ... f_wood, a pattern with turbulence) and the components
of functions of pigments; the mandel pattern with its default map and with exterior
and interior types, as a pigment and as a normal; both magnet mandel patterns.
"""
import numpy as np
import pytest
from test_csg import HEAD

import ddrlang
from ddrlang.parser import default_library_paths
from renderer import render
from renderer.drawable import undrawn
from renderer.povray import disagreeing, render_povray
from rerender import assert_evaluate_is_rerender

WIDTH, HEIGHT = 160, 120
INCLUDE = '#include "functions.inc"\n'

#: name -> the objects of a scene (after HEAD and functions.inc).
SCENES = {
    "sphere_with_waves": """isosurface { function { f_sphere(x, y, z, 0.8) + sin(x * 8) * 0.05 }
        contained_by { box { -1, 1 } } max_gradient 2 pigment { rgb <0.9, 0.3, 0.2> }
        finish { phong 0.5 } rotate y*20 }""",
    "open_noise_ground_and_sphere_container": """isosurface {
        function { y - 0.3 * f_noise3d(x * 2, 0, z * 2) }
        contained_by { box { <-2, -1, -2>, <2, 1, 2> } } open max_gradient 3
        pigment { rgb <0.3, 0.8, 0.4> } scale <1, 0.8, 1> translate <0, -0.5, 1> }
        isosurface { function { f_torus(x, y, z, 0.6, 0.2) } contained_by { sphere { 0, 0.9 } }
        threshold 0.01 pigment { rgb <0.9, 0.6, 0.2> } rotate <60, 30, 0>
        translate <-1.5, 0.4, -0.5> }""",
    "max_trace_in_csg": """intersection {
        isosurface { function { f_rounded_box(x, y, z, 0.2, 0.7, 0.7, 0.7) } max_trace 3 }
        sphere { 0, 0.85 } pigment { rgb <0.2, 0.4, 0.9> } translate <1.4, 0.3, -0.8> }
        difference { box { <-0.6, -0.6, -0.6>, <0.6, 0.6, 0.6> }
        isosurface { function { x * x + y * y + z * z - 0.5 } all_intersections }
        pigment { rgb <0.8, 0.8, 0.3> } rotate y*30 translate <-1.5, 0, 0> }""",
    "cut_by_its_container": """isosurface { function { f_sphere(x, y, z, 1.3) }
        contained_by { box { <-1, -1, -1>, <1, 0.6, 1> } } pigment { rgb <0.6, 0.3, 0.9> }
        rotate <20, 40, 0> }
        isosurface { function { abs(x) + abs(y) + abs(z) - 0.9 } contained_by { sphere { 0, 0.7 } }
        pigment { rgb <0.9, 0.9, 0.9> } translate <1.8, 0, 0> }""",
    "fine_accuracy_and_gradient": """isosurface {
        function { x * x + y * y + z * z - 0.1 + sin(y * 20) * 0.02 }
        contained_by { box { -0.5, 0.5 } } accuracy 0.0005 max_gradient 2.5
        pigment { rgb 0.9 } finish { specular 0.6 } translate <0, 1.2, -1> }
        isosurface { function { f_superellipsoid(x, y, z, 0.3, 0.6) } threshold 0
        contained_by { box { -1.1, 1.1 } } pigment { rgb <0.2, 0.8, 0.8> } scale 0.5
        translate <1.2, -0.5, -1> }""",
    "function_pattern": """#declare F = function(a, b, c) { sin(a * 3) * cos(c * 2) + select(b, 0.2, 0.7) }
        sphere { 0, 1 pigment { function { F(x, y, z) * 0.5 + 0.5 }
        color_map { [0 rgb <0.9, 0.2, 0.1>] [1 rgb <0.1, 0.3, 0.9>] } } }
        box { <-3, -1.2, -1>, <3, -1.1, 3> pigment { function { f_noise3d(x * 3, y * 3, z * 3) }
        color_map { [0 rgb 0] [1 rgb <1, 1, 0.5>] } } }
        sphere { <2, 0, 0>, 0.7 pigment { function { f_rounded_box(x, y, z, 0.1, 0.5, 0.3, 0.4)
        + f_torus(x, y, z, 0.4, 0.1) + f_ridged_mf(x, y, z, 0.5, 2, 4, 1, 2, 2) * 0.1 } } }""",
    "function_pattern_out_of_range": """plane { z, 2 pigment { function { x * 1.7 + y * 0.3 }
        color_map { [0 rgb <0.9, 0.8, 0.1>] [0.5 rgb <0.1, 0.2, 0.9>] [1 rgb <0.9, 0.1, 0.1>] } } }
        sphere { <-1, 0, 0>, 0.8 pigment { function { f_noise_generator(x * 4, y * 4, z * 4, 3)
        + f_noise_generator(x * 2, y * 2, z * 2, 1) * 0.5 } } }""",
    "functions_of_pigments": """#declare P = function { pigment { gradient x
        color_map { [0 rgb <0.1, 0.2, 0.9>] [1 rgb <0.9, 0.8, 0.2>] } } }
        #declare Q = function { pigment { rgbt <0.5, 0.25, 0.125, 0.5> } }
        sphere { 0, 1 pigment { function { pow(P(x, y, z).x, 2.2) + Q(x, y, z).t * 0.1 }
        color_map { [0 rgb 0] [1 rgb <1, 0.5, 0.2>] } } }
        sphere { <2, 0, 0>, 0.7 pigment { function { P(x * 2, y, z).gray + Q(0, 0, 0).green } } }
        isosurface { function { y + 1 - P(x, 0, z).blue * 0.3 }
        contained_by { box { <-2, -1.2, -1>, <2, -0.5, 2> } } pigment { rgb 0.8 } }""",
    "functions_of_patterns": """sphere { 0, 1 pigment { function { f_agate(x, y, z) * 0.5
        + f_granite(x, y, z) * 0.5 } color_map { [0 rgb <0.9, 0.2, 0.1>] [1 rgb <0.1, 0.3, 0.9>] } } }
        sphere { <2, 0, 0>, 0.7 pigment { function { f_wood(x * 3, y, z) + f_checker(x, y, z) * 0.2
        + f_gradientY(x, y, z) * 0.1 } } }
        #declare Warped = function { pattern { bozo turbulence 0.5 scale 0.3 } }
        isosurface { function { y + 1 - Warped(x, 0, z) * 0.3 }
        contained_by { box { <-2, -1.2, -1>, <2, -0.5, 2> } } max_gradient 3 pigment { rgb 0.8 } }""",
    "mandel_pattern": """plane { z, 1 pigment { mandel 40 scale 0.8 translate <-0.5, 0.3, 0> }
        finish { ambient 1 diffuse 0 } }
        sphere { <1.5, 0.5, -1>, 0.7 pigment { mandel 25 exterior 6, 0.3 interior 1, 2
        color_map { [0 rgb <0.1, 0.1, 0.5>] [0.5 rgb <0.9, 0.6, 0.1>] [1 rgb 1] } } }
        box { <-2.5, -1.2, -1.5>, <0, 0, -0.5> pigment { mandel 30 exterior 7, 5 interior 6, 0.5
        rotate x*90 } }""",
    "mandel_normal": """plane { z, 1 pigment { rgb 0.8 } normal { mandel 30 0.8 scale 0.8
        translate <-0.5, 0.3, 0> } finish { phong 0.5 } }
        sphere { <1.5, 0.5, -1>, 0.7 pigment { rgb <0.9, 0.5, 0.2> }
        normal { mandel 20 0.5 exterior 6, 0.3 } }""",
    "magnet_patterns": """plane { z, 1 pigment { magnet 2 mandel 60 color_map { [0 rgb -.5]
        [.2 rgb x] [.3 rgb x+y] [.5 rgb <.2,.5,.9>] [1 rgb 1] } interior 1, 2 scale 0.9
        translate <1, 0.2, 0> } finish { ambient 1 diffuse 0 } }
        sphere { <1.5, 0.5, -1>, 0.7 pigment { magnet 1 mandel 40 exterior 6, 0.01
        color_map { [0 rgb <0.1, 0.1, 0.5>] [0.5 rgb <0.9, 0.6, 0.1>] [1 rgb 1] } scale 0.5 } }""",
}


def _scene(name: str) -> str:
    return HEAD + INCLUDE + SCENES[name]


@pytest.mark.povray
@pytest.mark.parametrize("name", list(SCENES))
def test_isosurface_and_function_pattern_match_povray(name):
    text = _scene(name)
    scene = ddrlang.parse(text, f"<{name}>", WIDTH, HEIGHT)
    assert undrawn(scene) == []
    image = render(scene).evaluate()
    library = tuple(str(p) for p in default_library_paths())
    reference = render_povray(text, WIDTH, HEIGHT, include_dirs=library).image
    bad = disagreeing(image, reference)
    assert bad.sum() <= 0.001 * WIDTH * HEIGHT, f"{bad.sum()} pixels differ from povray"


def test_each_isosurface_shows_in_its_scene():
    """The isosurfaces draw: without them the pictures differ."""
    for name in ("sphere_with_waves", "cut_by_its_container"):
        text = _scene(name)
        drawn = render(ddrlang.parse(text, width=40, height=30)).evaluate()
        empty = render(ddrlang.parse(HEAD + INCLUDE, width=40, height=30)).evaluate()
        assert (np.abs(drawn - empty).max(axis=2) > 0.05).sum() > 40, name


COLOURED = """#declare Red = rgb <0.9, 0.2, 0.1>;
#declare Sea = rgb <0.1, 0.5, 0.8>;
#declare Lamp = rgb <1, 0.95, 0.9>;
light_source { <-3, 5, -6> color Lamp }
isosurface { function { f_sphere(x, y, z, 0.7) + f_noise3d(x * 4, y * 4, z * 4) * 0.2 }
  max_gradient 2 pigment { color Red } translate <-1, 0, 0> }
sphere { <1.2, 0, 0>, 0.8 pigment { function { abs(sin(x * 5) * cos(y * 3)) }
  color_map { [0 color Sea] [1 color Red] } } }
"""


def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene():
    new = {"Red": [0.3, 0.9, 0.2], "Sea": [0.9, 0.8, 0.1], "Lamp": [0.5, 1.5, 0.8]}
    assert_evaluate_is_rerender(lambda: ddrlang.parse(HEAD + INCLUDE + COLOURED, width=40,
                                                      height=30), new, least_change=1e-3)


def test_what_ddrc_does_not_evaluate_is_named():
    """``evaluate`` (a max_gradient that changes as POV-Ray renders), an internal
    function ddrc does not evaluate and a function of a pattern ddrc does not draw are
    read, and named as not drawn."""
    scene = ddrlang.parse(INCLUDE + "isosurface { function { x } evaluate 1, 1.2, 0.95 }\n"
                          "isosurface { function { f_heart(x, y, z, 1) } }\n"
                          "isosurface { function { pattern { julia <0.3, 0.2>, 20 } } }")
    assert [f.name for f in undrawn(scene)] == [
        "the isosurface's 'evaluate'", "the internal function 'f_heart'",
        "a function of a pattern with the pigment pattern 'julia'"]
