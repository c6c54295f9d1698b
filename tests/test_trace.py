"""``trace(Object, Start, Direction, Normal)`` and ``inside(Object, Point)`` of every
shape the renderer draws, against POV-Ray 3.7's ``#debug`` output.

The front end asks the renderer's own intersectors (renderer.geometry, through
ddrc.geometry) while the scene is read.  One scene declares every object and prints,
for each object, the point and normal of a few rays (from outside, at a slant, from
inside, from behind, one that misses) and ``inside`` at a few points; POV-Ray prints
the same lines (tests/debug_values.py), compared number by number.
"""
from __future__ import annotations

import re

import pytest

import ddrlang
from ddrc.geometry import RendererGeometry
from debug_values import ddrc_debug_values, debug_scene, povray_debug_values

#: label -> a declared object, each near the origin and about 1 across.
OBJECTS = {
    "sphere": "sphere { <0.1, 0, 0>, 1 }",
    "sphere_scaled": "sphere { <0.2, 0.1, 0>, 0.8 scale <1, 1.5, 0.7> rotate 20*x }",
    "box": "box { <-1, -0.8, -0.6>, <1, 0.9, 0.7> }",
    "box_rotated": "box { -0.6, 0.6 scale <1, 1.5, 0.8> rotate <20, 30, 40> translate 0.1*x }",
    "cylinder": "cylinder { <0, -1, 0>, <0, 1, 0.3>, 0.8 }",
    "cylinder_open": "cylinder { -y, y, 0.8 open }",
    "cone": "cone { <0, -1, 0>, 1, <0, 1, 0.2>, 0.3 }",
    "cone_open": "cone { <0, -1, 0>, 1, <0, 1, 0>, 0.3 open }",
    "torus": "torus { 0.8, 0.3 rotate 80*x }",
    "torus_scaled": "torus { 0.7, 0.35 scale <1, 0.5, 1.3> rotate <70, 10, 0> }",
    "plane": "plane { <0.3, 0.2, -1>, 0.5 }",
    "disc": "disc { <0, 0, 0.2>, <0.1, 0.2, -1>, 1.2, 0.2 }",
    "triangle": "triangle { <-1, -1, 0>, <1, -1, 0.5>, <0, 2, 0> }",
    "smooth_triangle": "smooth_triangle { <-1, -1, 0>, <0.2, 0.1, -1>, <1, -1, 0.5>,"
                       " <-0.3, 0, -1>, <0, 2, 0>, <0, 0.4, -1> }",
    "mesh": "mesh { triangle { <-1, -1, 0>, <1, -1, 0.5>, <0, 2, 0> }"
            " triangle { <1, -1, 0.5>, <2, 1, 0>, <0, 2, 0> }"
            " smooth_triangle { <-1, -1, 0>, <0, 0, -1>, <0, 2, 0>, <0.3, 0, -1>,"
            " <-2, 1, 1>, <0, 0.3, -1> } }",
    "mesh2": "mesh2 { vertex_vectors { 4, <-1, -1, 0>, <1, -1, 0.3>, <1, 1, 0>, <-1, 1, -0.3> }"
             " face_indices { 2, <0, 1, 2>, <0, 2, 3> } }",
    "polygon": "polygon { 5, <-1, -1, 0>, <1, -1, 0.3>, <1, 1, 0.3>, <-1, 1, 0>, <-1, -1, 0> }",
    "lathe_linear": "lathe { linear_spline 5, <0.2, -1>, <1, -0.5>, <0.6, 0.4>, <0.9, 1>,"
                    " <0.2, -1> rotate 90*x }",
    "lathe_bezier": "lathe { bezier_spline 4, <0.3, -1>, <1.4, -0.5>, <0.2, 0.5>, <0.8, 1>"
                    " rotate 80*x }",
    "lathe_cubic": "lathe { cubic_spline 6, <0, -1.2>, <0.3, -1>, <0.9, -0.25>, <0.5, 0.5>,"
                   " <0.8, 1>, <0.9, 1.3> rotate 90*x }",
    "lathe_quadratic": "lathe { quadratic_spline 5, <0.2, -1>, <1, -0.5>, <0.6, 0.4>,"
                       " <0.9, 1>, <0.3, 1.2> sturm }",
    "lathe_bottle": "lathe { cubic_spline 8, <0.1, -1.2>, <0.6, -1>, <0.9, -0.3>, <0.4, 0.4>,"
                    " <0.5, 1>, <0.2, 1.1>, <0.12, 0.85>, <0.3, 0.7> }",
    "sor": "sor { 5, <0, -1.5>, <0.8, -1>, <0.5, 0>, <0.9, 1>, <0.3, 1.5> rotate 90*x }",
    "prism_linear": "prism { linear_sweep linear_spline -1, 1, 4, <-1, -1>, <1, -1>, <0, 1>,"
                    " <-1, -1> rotate -90*x }",
    "prism_conic": "prism { conic_sweep linear_spline 0.2, 1, 5, <-1, -1>, <1, -1>, <1, 1>,"
                   " <-1, 1>, <-1, -1> translate -0.5*y rotate -80*x }",
    "prism_cubic": "prism { cubic_spline -0.5, 0.5, 7, <-1, 0>, <0, -1>, <1, 0>, <0, 1>,"
                   " <-1, 0>, <0, -1>, <1, 0> rotate -90*x }",
    "superellipsoid": "superellipsoid { <0.3, 0.6> scale <1, 0.8, 0.9> }",
    "blob": "blob { threshold 0.5 sphere { <-0.4, 0, 0>, 1, 1 } sphere { <0.5, 0.2, 0>, 0.8, 1 }"
            " cylinder { <0, -0.8, 0>, <0, 0.8, 0>, 0.4, 2 } }",
    "height_field": 'height_field { png "plasma2.png" translate <-0.5, 0, -0.5>'
                    " scale <2, 0.6, 2> rotate -90*x }",
    "height_field_smooth": 'height_field { png "plasma2.png" smooth translate <-0.5, 0, -0.5>'
                           " scale <2, 0.6, 2> rotate -90*x }",
    "isosurface": "isosurface { function { x*x + 2*y*y + z*z - 0.8 }"
                  " contained_by { box { -1.2, 1.2 } } max_gradient 5 }",
    "isosurface_sphere_container": "isosurface { function { abs(x) + abs(y) + abs(z) - 0.9 }"
                                   " contained_by { sphere { 0, 1 } } open }",
    "text": 'text { ttf "timrom.ttf" "Hi" 0.5, 0 translate <-0.5, -0.3, 0> scale 1.5 }',
    "quadric": "quadric { <1, 0.5, 1>, <0.1, 0, 0>, <0, 0, 0>, -0.8 }",
    "poly": "poly { 2, <1, 0, 0, 0, 1, 0, 0, 2, 0, -0.8> }",
    "quartic": "object { Torus_40_12 scale 0.12 rotate 80*x }",  # shapesq.inc's
    "bicubic_patch": "bicubic_patch { type 1 flatness 0 u_steps 3 v_steps 3"
                     " <-1, -1, 0>, <-0.3, -1, 0.5>, <0.3, -1, -0.3>, <1, -1, 0>,"
                     " <-1, -0.3, 0.2>, <-0.3, -0.3, 0.8>, <0.3, -0.3, 0.4>, <1, -0.3, 0>,"
                     " <-1, 0.3, 0>, <-0.3, 0.3, 0.5>, <0.3, 0.3, 0.6>, <1, 0.3, 0.2>,"
                     " <-1, 1, 0>, <-0.3, 1, -0.2>, <0.3, 1, 0.1>, <1, 1, 0> }",
    "union": "union { sphere { 0, 0.7 } box { <-1, -0.3, -0.3>, <0.2, 1, 0.3> } }",
    "merge": "merge { sphere { 0, 0.7 } box { <-1, -0.3, -0.3>, <0.2, 1, 0.3> } }",
    "intersection": "intersection { sphere { 0, 1 } box { <-0.5, -2, -2>, <2, 0.3, 2> }"
                    " rotate 15*z }",
    "difference": "difference { box { -1, 1 } sphere { <0, 0, -1>, 0.8 }"
                  " cylinder { -2*x, 2*x, 0.2 } }",
    "clipped": "sphere { 0, 1 clipped_by { plane { z, 0.3 } } }",
    "bounded": "torus { 0.8, 0.3 rotate 90*x bounded_by { box { -1.2, 1.2 } } }",
    "sphere_inverse": "sphere { 0, 1 inverse }",
    "box_inverse": "box { -1, 1 inverse }",
    "plane_inverse": "plane { <0.3, 0.2, -1>, 0.5 inverse }",
    "quadric_inverse": "quadric { <1, 0.5, 1>, <0, 0, 0>, <0, 0, 0>, -0.8 inverse }",
    "triangle_inverse": "triangle { <-1, -1, 0>, <1, -1, 0.5>, <0, 2, 0> inverse }",
    "mesh_inverse": "mesh { triangle { <-1, -1, 0>, <1, -1, 0.5>, <0, 2, 0> } inverse }",
    "union_inverse": "union { sphere { 0, 0.7 } box { <-1, -0.3, -0.3>, <0.2, 1, 0.3> }"
                     " inverse }",
}
#: (start, direction) of the rays traced at every object.
RAYS = (("<0.13, 0.21, -10>", "<0, 0, 1>"), ("<3, 2.5, -4>", "<-0.6, -0.5, 1>"),
        ("<0.05, 0.1, 0.02>", "<0.3, 1, 0.2>"), ("<-4, 0.3, 0.1>", "<1, 0.02, 0.03>"),
        ("<0.4, -0.5, 5>", "<-0.05, 0.1, -1>"), ("<-4, 0.31, 0.02>", "<1, 0, 0>"),
        ("<50, 50, -10>", "<0, 0, 1>"))
#: The points ``inside`` is asked about.
POINTS = ("<0.05, 0.1, 0.02>", "<0.6, 0.3, -0.2>", "<3, 3, 3>", "<0, 0.9, 0.1>",
          "<-0.2, -0.5, 0.25>")
#: The objects ``inside`` cannot be asked about: POV-Ray refuses those with no inside
#: (triangles, patches, a mesh without inside_vector) and a mesh is not tested.
NO_INSIDE = {"triangle", "smooth_triangle", "mesh", "mesh2", "bicubic_patch",
             "triangle_inverse", "mesh_inverse"}


def _name(label: str) -> str:
    return "O_" + label


PRELUDE = "\n".join(['#include "shapes.inc"', '#include "shapesq.inc"',
                     *(f"#declare {_name(label)} = {text}" for label, text in OBJECTS.items()),
                     "#declare N = <9, 9, 9>;"])


def _vector(expression: str) -> str:
    return f'vstr(3, {expression}, ",", 0, 6)'


def _cases() -> dict[str, str]:
    cases = {}
    for label in OBJECTS:
        for k, (start, direction) in enumerate(RAYS):
            # the normal in a statement of its own: POV-Ray's line is cut at 80 characters
            traced = f"trace({_name(label)}, {start}, {direction}, N)"
            cases[f"{label}_trace{k}"] = _vector(traced)
            cases[f"{label}_normal{k}"] = _vector("N")
        if label not in NO_INSIDE:
            cases[f"{label}_inside"] = ", ".join(f"str(inside({_name(label)}, {point}), 0, 0)"
                                                 for point in POINTS)
    return cases


CASES = _cases()
SCENE = debug_scene(PRELUDE, CASES)
_NUMBER = re.compile(r"-?\d+\.\d+")
#: How far a coordinate may be from POV-Ray's: its printed 6 decimals, and the
#: iterative shapes' root finders, which stop within 1e-6 of a root of their own.
TOLERANCE = 2e-6


@pytest.fixture(scope="module")
def ddrc_values() -> dict[str, str]:
    return ddrc_debug_values(SCENE, RendererGeometry())


@pytest.fixture(scope="module")
def povray_values() -> dict[str, str]:
    return povray_debug_values(SCENE, len(CASES), ["/usr/share/povray-3.7/include"])


@pytest.mark.povray
@pytest.mark.parametrize("label", list(CASES))
def test_trace_and_inside_match_povray(label, ddrc_values, povray_values):
    ours, theirs = ddrc_values[label], povray_values[label]
    assert _NUMBER.sub("#", ours) == _NUMBER.sub("#", theirs), (ours, theirs)
    for a, b in zip(map(float, _NUMBER.findall(ours)), map(float, _NUMBER.findall(theirs))):
        assert abs(a - b) <= TOLERANCE, (ours, theirs)


def test_every_shape_of_the_renderer_is_traced():
    from renderer.shapes import SHAPES
    traced = set()
    for text in OBJECTS.values():
        traced.update(word for word in re.findall(r"[a-z_]+", text) if word in SHAPES)
    assert traced >= set(SHAPES), set(SHAPES) - traced


def test_each_ray_case_hits_something():
    """A table of misses would pass against POV-Ray's misses too: most rays hit."""
    hits = [label for label in CASES if "_trace" in label and not label.endswith("trace6")]
    values = ddrc_debug_values(SCENE, RendererGeometry())
    missed = [label for label in hits if values[label].startswith("0.000000,0.000000,0.000000")]
    assert len(missed) < len(hits) // 3, missed


@pytest.mark.parametrize("text, error, words, column", [
    ("#declare J = julia_fractal { <0.4, 0.4, 0.1, 0.1> }\n#declare P = trace(J, -z, z);",
     ddrlang.errors.DdrUnsupportedError,
     "trace of the object 'julia_fractal': ddrc does not intersect it yet", 14),
    ("#declare S = sphere { 0, 1 clipped_by { julia_fractal { <0.4, 0.4, 0.1, 0.1> } } }\n"
     "#declare P = trace(S, -z, z);", ddrlang.errors.DdrUnsupportedError,
     "trace of the object 'julia_fractal'", 14),
    ("#declare H = height_field { function 8, 8 { x * y } }\n#declare P = trace(H, y, -y);",
     ddrlang.errors.DdrUnsupportedError,
     "trace of a height_field of a function: ddrc does not intersect it yet", 14),
    ("#declare S = sphere { 0, 1 clipped_by { height_field { function 8, 8 { x } } } }\n"
     "#declare I = inside(S, 0);", ddrlang.errors.DdrUnsupportedError,
     "inside of a height_field ddrc does not draw", 14),
    ("#declare J = julia_fractal { <0.4, 0.4, 0.1, 0.1> }\n#declare I = inside(J, 0);",
     ddrlang.errors.DdrUnsupportedError, "inside of the object 'julia_fractal'", 14),
    ("#declare T = triangle { 0, x, y }\n#declare I = inside(T, 0);", ddrlang.errors.DdrTypeError,
     "inside needs a solid object, not a triangle (POV-Ray: 'Solid object identifier "
     "expected.')", 21),
    ("#declare M = mesh { triangle { 0, x, y } }\n#declare I = inside(M, 0);",
     ddrlang.errors.DdrUnsupportedError, "inside of a mesh: ddrc does not test", 21),
    ("#declare S = sphere { 0, 1 }\n#declare I = inside(S);", ddrlang.errors.DdrTypeError,
     "inside takes an object and a point", 14),
])
def test_what_trace_and_inside_cannot_do_is_an_error_at_the_call(text, error, words, column):
    with pytest.raises(error) as info:
        ddrlang.parse(text, geometry=RendererGeometry())
    assert words in info.value.message
    assert (info.value.line, info.value.column) == (2, column)


def test_a_scene_without_trace_does_not_load_the_renderer():
    """ddrc's geometry imports the renderer at the first trace or inside only."""
    import subprocess
    import sys
    code = ("import sys, ddrlang\nfrom ddrc.geometry import RendererGeometry\n"
            "ddrlang.parse('sphere { 0, 1 }', geometry=RendererGeometry())\n"
            "print('renderer' in sys.modules, 'numba' in sys.modules)\n"
            "ddrlang.parse('#declare S = sphere { 0, 1 } #declare P = trace(S, -z, z);"
            " sphere { 0, 1 }', geometry=RendererGeometry())\n"
            "print('renderer' in sys.modules)\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    assert run.stdout.split() == ["False", "False", "True"]


def test_a_declared_object_traced_again_is_intersected_by_the_same_shapes():
    """A loop that traces one object builds its intersectors once (renderer.geometry)."""
    from renderer.geometry import ShapeGeometry
    geometry = ShapeGeometry()
    made = []
    original = geometry.trace

    def counting(objects, start, direction):
        made.append(id(objects))
        return original(objects, start, direction)
    geometry.trace = counting
    scene = ddrlang.parse("#declare S = sphere { 0, 1 }\n#declare Sum = 0;\n"
                          "#for (I, 0, 20) #declare Sum = Sum + trace(S, <I/40, 0, -5>, z).z;"
                          " #end\n#debug concat(\"VAL \", str(Sum, 0, 6), \"\\n\")\n"
                          "sphere { 0, 1 }", geometry=geometry)
    assert len(made) == 21 and len(set(made)) == 1
    assert len(geometry._intersectors) == 1
    assert any("VAL -20." in note for note in scene.warnings)
