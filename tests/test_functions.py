"""The function language against POV-Ray 3.7 (issue 22): values of functions called
in the scene's expressions, and the errors of bad functions.

One scene declares the functions below and prints each case with ``#debug``
(``str(F(...), 0, 9)``); POV-Ray runs it once, ddrc reads it once, and each case's
text must be POV-Ray's, character for character (the harness of
tests/debug_values.py).  The cases cover every operator, every built-in
function of POV-Ray's function VM, parameters by other names, declared values
read when the function is, functions calling functions, calls in loops (whose
parses are replayed) of a function undefined and declared anew, and functions.inc's
internal functions, and, read with the renderer's geometry as ddrc reads scenes,
functions that need its noise, patterns and pigments (drawn: tests/test_isosurface.py).
"""
from __future__ import annotations

import numpy as np
import pytest

import ddrlang
from ddrlang import errors
from ddrlang.scene import Function
from ddrc.geometry import RendererGeometry
from debug_values import ddrc_debug_values, debug_scene, povray_debug_values

PRELUDE = """\
#include "functions.inc"
#declare A = 2;
#declare Scaled = function(a, b) { a * A + b }
#declare A = 5;  // Scaled keeps the A of its declaration
#declare Swirl = function { sin(x * 3) * cos(z) + y / 4 }
#declare Calls = function(p, q) { Scaled(p, q) * 2 - Swirl(q, p, 1) }
#declare Logic = function { (x < y) + 2 * (x <= y) + 4 * (x > y) + 8 * (x >= y)
                            + 16 * (x = y) + 32 * (x != y) + 64 * (x & y) + 128 * (x | y) }
#declare Choice = function { select(x, 1, 2) + 10 * select(x, 1, 2, 3) + 100 * select(y, 4, 5) }
#declare Arithmetic = function { -x * y + z / 8 - -2 + (x - y) * (y - z) }
#declare Unary = function(k, v) {
  abs(v) + 1e1 * acos(v / 9) + 1e2 * acosh(k) + asin(v / 9) + atan(v) + atan2(v, k)
  + atanh(v / 9) + ceil(v) + cos(v) + cosh(v) + degrees(v) + exp(v) + floor(v) + int(v)
  + ln(k) + log(k) + max(v, k, 0.5) + min(v, k, 0.5) + mod(k, v) + pow(k, v) + radians(v)
  + sin(v) + sinh(v) + sqrt(k) + tan(v) + tanh(v) + asinh(v) }
#declare Pi_and_sin = function { pi * x + sin(pi / 6) }
#declare Looped = function(a) { a * 2 + 1 }
#declare Sum1 = 0; #for (I, 1, 50) #declare Sum1 = Sum1 + Looped(I); #end
#undef Looped
#declare Looped = function(a) { a * 3 }  // the loop below calls the new one
#declare Sum2 = Sum1; #for (I, 1, 5) #declare Sum2 = Sum2 + Looped(I); #end
#declare Registers = function(a, u, b, v) { x * 1000 + y * 100 + z * 10 + a }
#declare Surface = function { u * 2 + v }
#include "transforms.inc"
#declare Moves = transform { rotate <10, 20, 30> scale <1, 2, 3> translate <0.5, -1, 2> }
#declare Moved = vtransform(<1, 2, 3>, Moves);  // a function of a transform, called
#declare MovedBack = vinv_transform(<1, 2, 3>, Moves);
#declare Turned = function { transform { rotate 90*z translate x } }
#declare Bumpy = function { pattern { bozo scale 0.3 turbulence 0.4 } }
#declare Warm = function { pigment { gradient x color_map { [0 rgb <1, 0.2, 0>] [1 rgb <0, 0.5, 1>] } } }
#declare OfTurned = function { Turned(x, y, z).x + 2 * Turned(x, y, z).y - Turned(x, y, z).z }
"""

#: label -> an expression printed with str(..., 0, 9).
CASES = {
    "declared_value_read_at_declaration": "Scaled(1.5, 0.25)",
    "noise_in_the_scenes_expressions": "f_noise3d(0.3, 1.7, -2.2)",
    "ridged_noise_in_the_scenes_expressions": "f_ridged_mf(0.3, 0.2, 0.1, 0.5, 2, 4, 1, 1, 2)",
    "pattern_in_the_scenes_expressions": "Bumpy(0.3, 0.1, 2)",
    "pigment_component_in_the_scenes_expressions": "Warm(0.25, 0, 0).green",
    "function_of_a_transform_x": "Moved.x",
    "function_of_a_transform_y": "Moved.y",
    "function_of_a_transform_z": "Moved.z",
    "function_of_an_inverse_transform": "MovedBack.x + 10 * MovedBack.y + 100 * MovedBack.z",
    "components_of_a_transform_in_a_function": "OfTurned(1, 2, 3)",
    "default_parameters": "Swirl(0.3, -1.2, 0.7)",
    "function_calls_functions": "Calls(0.6, -0.4)",
    "comparisons_and_logic_less": "Logic(0.5, 1.5, 0)",
    "comparisons_and_logic_equal": "Logic(1, 1, 0)",
    "comparisons_and_logic_zero": "Logic(0, -2, 0)",
    "select_negative": "Choice(-1, 0, 0)",
    "select_zero": "Choice(0, 1, 0)",
    "select_positive": "Choice(2, 1, 0)",
    "arithmetic": "Arithmetic(1.5, -2.25, 0.75)",
    "builtins_negative": "Unary(2.5, -0.7)",
    "builtins_positive": "Unary(1.25, 2.3)",
    "constants": "Pi_and_sin(0.5, 0, 0)",
    "x_y_z_u_v_are_registers": "Registers(0.5, 2, 0.25, 3)",
    "calls_in_loops_and_a_redeclared_function": "Sum2",
    "u_v_in_a_function_of_x_y_z": "Surface(1.5, 0.25, 9)",
    "f_sphere": "f_sphere(0.3, 0.4, 1.2, 0.8)",
    "f_rounded_box_outside": "f_rounded_box(1.3, 0.2, -0.9, 0.1, 1, 0.5, 0.7)",
    "f_rounded_box_inside": "f_rounded_box(0.2, 0.1, 0, 0.1, 1, 0.5, 0.7)",
    "f_torus": "f_torus(0.8, 0.1, -0.5, 0.7, 0.2)",
    "f_superellipsoid": "f_superellipsoid(0.4, -0.3, 0.5, 0.3, 0.8)",
    "f_r": "f_r(1, 2, 2)",
    "f_th": "f_th(-0.5, 1, 0.25)",
    "f_ph": "f_ph(0.5, -1, 0.25)",
    "vturbulence_x": "vturbulence(2, 0.5, 6, <0.3, 0, -1.2>).x",
    "vturbulence_y": "vturbulence(2, 0.5, 6, <0.3, 0, -1.2>).y",
    "vturbulence_z": "vturbulence(2, 0.5, 6, <0.3, 0, -1.2>).z",
    "vturbulence_other_weights": "vlength(vturbulence(3, 0.7, 3, <-2.5, 1.25, 4>))",
    "vturbulence_octaves_cut_to_10": "vturbulence(2, 0.5, 14, <1.1, 2.2, 3.3>).y",
    "vturbulence_octaves_raised_to_1": "vturbulence(2, 0.5, 0, <1.1, 2.2, 3.3>).z",
}
def scene_text() -> str:
    return debug_scene(PRELUDE, {label: f"str({expression}, 0, 9)" for label, expression in CASES.items()})


@pytest.fixture(scope="module")
def ddrc_values() -> dict[str, str]:
    return ddrc_debug_values(scene_text(), RendererGeometry())


@pytest.fixture(scope="module")
def povray_values() -> dict[str, str]:
    return povray_debug_values(scene_text(), len(CASES), ["/usr/share/povray-3.7/include"])


@pytest.mark.povray
@pytest.mark.parametrize("label", list(CASES))
def test_value_is_povrays(label, ddrc_values, povray_values):
    assert ddrc_values.get(label) == povray_values[label], CASES[label]


def test_a_function_is_evaluated_over_arrays():
    """One evaluation for every point: the same values as one point at a time, and
    finite where the function is not defined (its value there is 0: no NaN escapes)."""
    scene = ddrlang.parse("#declare F = function { sqrt(x) + y * z }\n"
                          "sphere { 0, 1 pigment { function { F(x, y, z) } } }")
    function = scene.objects[0].texture.pigment.pattern.params["function"]
    assert isinstance(function, Function)
    points = np.array([[4.0, 2.0, 3.0], [-1.0, 1.0, 1.0], [0.25, -1.0, 0.5]])
    values = function.evaluate(tuple(points.T))
    assert values.tolist() == [8.0, 0.0, 0.0]
    assert all(function.evaluate(tuple(p)) == v for p, v in zip(points, values))


#: (scene text, the words the error names, its line and column)
BAD = [
    ("#declare F = function { x + Undeclared }", "Undeclared", 1, 29),
    ("#declare F = function { internal(200) }", "internal takes the number", 1, 25),
    ("#declare F = function(a, b) { a + b }\n#declare V = F(1);", "takes 2 argument(s)", 2, 14),
    ("#declare F = function { G(x) }", "unexpected", 1, 26),
    ("#declare F = function { sin(x, y) }", "sin does not take 2", 1, 25),
    ("#declare F = function { x + }", "unexpected", 1, 29),
    ("#declare F = function { <x, y, z> }", "floats", 1, 25),
    ("#declare V = <1, 2, 3>;\n#declare F = function { x * V.y }", "no vector", 2, 29),
    ("#declare V = internal(2);", "functions only", 1, 14),
    ("#declare F = function { x }\n#declare F = function { y }", "#undef it first", 2, 10),
    ("#declare F = function { (!x) }", "no '!'", 1, 26),
    ("#declare F = function { (x ? 1 : 2) }", "no '? :'", 1, 26),
    ("isosurface { sphere { 0, 1 } }", "unexpected", 1, 14),
    ("isosurface { function { x } max_trace 20 }", "max_trace is 1 to 10", 1, 39),
    ("#declare T = function { transform { scale 2 } }\n#declare F = function { T(x, y, z) }",
     "gives a vector", 2, 25),
    ("#declare T = function { transform { scale 2 } }\n#declare F = function { T(x, y, z).red }",
     "no component '.red'", 2, 25),
    ("#declare T = function { transform { scale 2 } }\n#declare V = T(1, 2);",
     "takes 3 argument(s)", 2, 14),
]


@pytest.mark.parametrize("text, words, line, column", BAD)
def test_a_bad_function_is_a_ddr_error_at_its_place(text, words, line, column):
    with pytest.raises(errors.DdrError) as caught:
        ddrlang.parse(text)
    assert words in caught.value.message
    assert (caught.value.line, caught.value.column) == (line, column)


def test_a_function_of_a_pigment_locks_its_colours():
    """A function's value is a number: the colours of its pigment are locked, and a
    pigment function is not a number of the scene's expressions."""
    scene = ddrlang.parse("#declare Sea = rgb <0.1, 0.5, 0.8>;\n#declare Sun = rgb 1;\n"
                          "#declare P = function { pigment { bozo color_map { [0 Sea] [1 Sun] } } }\n"
                          "sphere { 0, 1 pigment { function { P(x, y, z).gray } } }\n"
                          "sphere { 0, 1 pigment { Sun } }")
    assert scene.colors["Sea"].locked and scene.colors["Sun"].locked
    with pytest.raises(errors.DdrError, match="which ddrc does not evaluate"):
        ddrlang.parse("#declare P = function { pattern { checker } }\n#declare V = P(0, 0, 0);")


def test_what_a_function_holds_that_ddrc_does_not_draw_is_named():
    scene = ddrlang.parse("#declare P = function { pigment { julia <0.3, 0.2>, 20 } }\n"
                          "sphere { 0, 1 pigment { function { P(x, y, z).red } } }")
    names = [f.name for f in scene.objects[0].texture.pigment.pattern.params["function"]
             .features()]
    assert names == ["a function of a pigment with the pigment pattern 'julia'"]
