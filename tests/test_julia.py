"""julia_fractal against POV-Ray 3.7 (issue 22).

Each scene below is rendered by ``povray +FE -A`` and by ``renderer.render`` at
160x120; at least 99.9% of the pixels must agree within 2e-3 relative + 1e-4
absolute (the harness of tests/test_csg.py).  The fractals take each iteration rule
(quaternion sqr and cube, hypercomplex sqr, cube and reciprocal), the slice and its
distance, low and high precision and iteration counts, transforms, shadows on the
floor and on themselves, CSG (the fractal's hits after its first) and glass.  The
march itself is checked ray by ray against POV-Ray's ``trace()``: the hit point and
the normal.
"""
import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
from test_csg import HEAD

import ddrlang
from ddrlang.errors import DdrError
from renderer import render
from renderer.drawable import undrawn
from renderer.povray import povray_executable
from renderer.shapes import make_shape
from povray_match import assert_matches_povray
from rerender import assert_evaluate_is_rerender


#: name -> the objects of a scene (after HEAD).
SCENES = {
    "quaternion_sqr": """julia_fractal { <-0.083, 0.0, -0.83, -0.025> quaternion sqr
        max_iteration 8 precision 15 pigment { rgb <0.9, 0.5, 0.3> } finish { phong 0.5 }
        rotate <20, 30, 0> translate <0, 0.3, 0> }""",
    "quaternion_cube_sliced": """julia_fractal { <-0.03, 0.5, -0.2, -0.5> quaternion cube
        max_iteration 6 precision 40 slice <0, 0.3, 0, 1>, 0.1
        pigment { rgb <0.3, 0.7, 0.9> } scale 1.4 rotate y*60 translate <0, 0.2, 0> }""",
    "hypercomplex_sqr": """julia_fractal { <0.2, 0.1, 0.59, -0.2> hypercomplex sqr
        max_iteration 7 precision 20 pigment { rgb <0.8, 0.65, 0.85> }
        finish { phong 0.7 phong_size 100 } translate <0, 0.3, 0> }""",
    "hypercomplex_cube": """julia_fractal { <-0.745, 0, 0.113, 0.05> hypercomplex cube
        max_iteration 6 pigment { rgb <0.9, 0.5, 0.6> } scale <1, 1.5, 1>
        rotate x*30 }""",
    "in_csg": """intersection { julia_fractal { <-0.54, 0.57, 0.0, -0.37> max_iteration 8
        precision 20 cube pigment { rgb <0.5, 0.3, 0.5> } }
        box { <-3, -3, -3>, <3, 3, 0.1> pigment { rgb <0.9, 0.8, 0.3> } }
        rotate <0, 30, 110> translate <0, 0.3, 0> }""",
    "glass": """julia_fractal { <0.02, -0.02, 0.8, 0> max_iteration 10 precision 20 sqr
        interior { ior 1.5 } pigment { rgbf <0.8, 0.3, 0.2, 0.9> }
        finish { phong 0.3 phong_size 200 reflection 0.1 } rotate <40, -30, 120>
        translate <0, 0.3, 0> }""",
}


def _scene(name: str) -> str:
    return HEAD + SCENES[name]


@pytest.mark.povray
@pytest.mark.parametrize("name", list(SCENES))
def test_julia_fractal_matches_povray(name):
    assert_matches_povray(_scene(name), name)


def test_each_fractal_shows_in_its_scene():
    empty = render(ddrlang.parse(HEAD, width=40, height=30)).evaluate()
    for name in SCENES:
        drawn = render(ddrlang.parse(_scene(name), width=40, height=30)).evaluate()
        assert (np.abs(drawn - empty).max(axis=2) > 0.05).sum() > 100, name


#: Fractals whose march is checked ray by ray against POV-Ray's trace(): each rule.
TRACED = [
    "julia_fractal { <-0.083, 0.0, -0.83, -0.025> quaternion sqr max_iteration 8 precision 15 }",
    "julia_fractal { <-0.03, 0.5, -0.2, -0.5> quaternion cube max_iteration 6 precision 40 "
    "slice <0, 0.3, 0, 1>, 0.1 }",
    "julia_fractal { <0.2, 0.1, 0.59, -0.2> hypercomplex sqr max_iteration 7 precision 20 }",
    "julia_fractal { <-0.745, 0, 0.113, 0.05> hypercomplex cube max_iteration 9 }",
    "julia_fractal { <0.4, 0.1, 0.2, 0.3> hypercomplex reciprocal max_iteration 4 "
    "precision 30 }",
]


def _povray_traces(declaration: str, origin: np.ndarray, directions: np.ndarray):
    """POV-Ray's ``trace(F, origin, direction, N)`` of each direction: ``(n, 6)`` points
    and normals (zeros for a miss), from ``#debug`` lines (one vector a line: POV-Ray
    wraps longer ones)."""
    lines = [f"#version 3.7;\n#declare F = {declaration}\n#declare N = <0, 0, 0>;\n"]
    start = ", ".join(f"{v:.17g}" for v in origin)
    for d in directions:
        lines.append(f"#declare P = trace(F, <{start}>, <{', '.join(f'{v:.17g}' for v in d)}>, "
                     'N);\n#debug concat("HIT ", vstr(3, P, ",", 0, 17), "\\n")\n'
                     '#debug concat("HIT ", vstr(3, N, ",", 0, 17), "\\n")\n')
    with tempfile.TemporaryDirectory(prefix="ddrc-julia-") as work:
        Path(work, "scene.pov").write_text("".join(lines), encoding="utf-8")
        run = subprocess.run([povray_executable(), "+Iscene.pov", "-D", "+W1", "+H1", "-F",
                              "+WT1", "-GR", "-GS"], cwd=work, capture_output=True, text=True,
                             timeout=120, env={**os.environ, "HOME": work})
    vectors = [[float(v) for v in line[4:].split(",")]
               for line in (run.stdout + run.stderr).splitlines() if line.startswith("HIT ")]
    return np.reshape(vectors, (-1, 6))


@pytest.mark.povray
@pytest.mark.parametrize("declaration", TRACED)
def test_march_hits_where_povray_traces(declaration):
    rng = np.random.default_rng(7)
    origin = np.array([0.2, 0.5, -6.0])
    directions = rng.uniform(-1.4, 1.4, (150, 3)) * [1, 1, 0.3] - origin
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    traced = _povray_traces(declaration, origin, directions)
    assert len(traced) == len(directions)
    obj = ddrlang.parse(declaration).objects[0]
    shape = make_shape(obj)
    t, part = shape.intersect(np.tile(origin, (len(directions), 1)), directions, 1e-4)
    hit = np.isfinite(t)
    np.testing.assert_array_equal(hit, np.any(traced[:, :3] != 0.0, axis=1))
    assert hit.sum() > 20
    points = origin + t[hit, None] * directions[hit]
    np.testing.assert_allclose(points, traced[hit, :3], atol=1e-6)
    np.testing.assert_allclose(shape.normal(points, part[hit]), traced[hit, 3:], atol=1e-5)


COLOURED = """#declare Rose = rgb <0.9, 0.4, 0.5>;
#declare Glass = rgbf <0.3, 0.8, 0.6, 0.7>;
#declare Lamp = rgb <1, 0.95, 0.9>;
light_source { <-3, 5, -6> color Lamp }
julia_fractal { <-0.083, 0.0, -0.83, -0.025> max_iteration 8 precision 15
  pigment { color Rose } translate <-1, 0.3, 0> }
julia_fractal { <0.02, -0.02, 0.8, 0> max_iteration 6 precision 15 interior { ior 1.3 }
  pigment { color Glass } translate <1.2, 0.3, 0> }
"""


def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene():
    new = {"Rose": [0.3, 0.9, 0.2], "Glass": [0.9, 0.8, 0.1], "Lamp": [0.5, 1.5, 0.8]}
    assert_evaluate_is_rerender(lambda: ddrlang.parse(HEAD + COLOURED, width=40, height=30),
                                new, least_change=1e-3)


@pytest.mark.parametrize("text, message", [
    ("julia_fractal { <0, 0, 0, 1> quaternion reciprocal }",
     "1:41: a quaternion julia_fractal iterates sqr or cube, not reciprocal"),
    ("julia_fractal { <0, 0, 0, 1> slice <1, 0, 0, 0>, 0 }",
     "1:36: the slice's t component is zero"),
    ("julia_fractal { <0, 0, 0, 1> slice 0, 0 }", "1:36: the slice vector is zero"),
    ("julia_fractal { <0, 0, 1> }", "1:17: the julia_fractal's parameter is a 4-D vector"),
    ("julia_fractal { <0, 0, 0, 1> max_iteration }", "1:30: 'max_iteration' takes one value"),
])
def test_bad_julia_fractal_is_an_error_at_its_place(text, message):
    with pytest.raises(DdrError, match=message):
        ddrlang.parse(text)


@pytest.mark.parametrize("function", ["exp", "sin", "atanh", "pwr 2, 1"])
def test_complex_functions_are_named_as_not_drawn(function):
    scene = ddrlang.parse(f"julia_fractal {{ <0, 0, 0, 1> hypercomplex {function} }}")
    name = function.split()[0]
    assert [f.name for f in undrawn(scene)] == [f"the julia_fractal's function '{name}'"]


def test_defaults_and_parameters_are_povrays():
    params = ddrlang.parse("julia_fractal { 0.5 }").objects[0].shape.params
    assert (params["algebra"], params["function"], params["max_iteration"]) == \
        ("quaternion", "sqr", 20)
    np.testing.assert_array_equal(params["julia"], [0.5] * 4)
    np.testing.assert_array_equal(params["slice"], [0, 0, 0, 1])
    params = ddrlang.parse("julia_fractal { <1, 0, 0, 0> max_iteration 3.7 precision 0.5 "
                           "slice <0, 0, 3, 4>, 2 }").objects[0].shape.params
    assert params["max_iteration"] == 3 and params["precision"] == 1.0
    np.testing.assert_allclose(params["slice"], [0, 0, 0.6, 0.8])
    assert params["slice_distance"] == 2.0
