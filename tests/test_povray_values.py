"""Values the scene language computes are POV-Ray's own (issue 20).

One scene prints every case below with ``#debug``: a float, vector or string
function, an operator, a dot item, or the value a directive leaves behind (a
``#while`` count, a ``#switch`` branch, a macro's result, an array's size).
POV-Ray runs the scene once and prints its lines; ddrc reads the same scene and
keeps the ``#debug`` texts as notes.  Each case's text must be the same,
character for character (``str`` formats as POV-Ray's printf does).
"""
from __future__ import annotations

import pytest

from debug_values import ddrc_debug_values, debug_scene, povray_debug_values

#: Declarations the cases use, read before them.
PRELUDE = """\
#declare V = <1, -2, 2.5>;
#declare C = rgbft <0.25, 0.5, 0.75, 0.125, 0.375>;
#declare A = array[2][3] { {1, 2, 3}, {4, 5, 6} };
#declare Count = 0; #while (Count < 7) #declare Count = Count + 1; #end
#declare Sum = 0; #for (K, 1, 10, 3) #declare Sum = Sum + K; #end
#declare Picked = 0;
#switch (4)
  #case (1) #declare Picked = 1; #break
  #range (3, 5) #declare Picked = 35; #break
  #else #declare Picked = 99;
#end
#macro Factorial(N) #if (N <= 1) 1 #else N * Factorial(N - 1) #end #end
#macro Scaled(P, S) #local Q = P * S; Q #end
#declare S = "Hello, World";
#declare Scaled_T = rgbt <1, 0.5, 0.25, 0.5> * 0.5;  // exact in the float32 POV-Ray keeps colours in
#declare Halved_FT = rgbft <1, 1, 1, 0.25, 0.5> / 4 * 2;
// a parameter given a name stands for it: #declare and #local change the caller's
#macro Double(X) #declare X = X * 2; #end
#macro Twice(Y) Double(Y) #end
#macro Set_Local(X) #local X = 10; #end
#declare By_Name = 3; Double(By_Name)
#declare Through_Two = 1; Twice(Through_Two)
#declare Set_Local_Name = 5; Set_Local(Set_Local_Name)
#declare By_Value = 1; Double(By_Value + 0)
#declare Signed = 1; Double(+Signed)
#macro Ball(Made) sphere { 0, Made } #end
#declare Made = Ball(2)
#declare Thing = sphere { 0, 1 }
#macro Turn(Stuff) #declare Stuff = object { Stuff translate <0, 2, 0> }; #end
Turn(Thing)
"""

#: label -> a POV-Ray expression whose value is printed (floats through str(X, 0, 9)).
FLOATS = {
    "sin": "sin(0.3)", "cos": "cos(1.1)", "tan": "tan(0.7)", "asin": "asin(0.4)",
    "acos": "acos(-0.2)", "atan": "atan(2)", "atan2": "atan2(1, -2)", "sinh": "sinh(0.5)",
    "cosh": "cosh(0.5)", "tanh": "tanh(0.5)", "asinh": "asinh(1.5)", "acosh": "acosh(2)",
    "atanh": "atanh(0.3)", "exp": "exp(1.5)", "ln": "ln(3)", "log": "log(200)",
    "pow": "pow(2, 0.5)", "pow_negative_base": "pow(-2, 3)", "sqrt": "sqrt(7)",
    "abs": "abs(-3.5)", "mod_negative": "mod(-7, 3)", "mod_fraction": "mod(7.5, 2)",
    "div": "div(-7, 2)", "int": "int(-2.7)", "floor": "floor(-2.2)", "ceil": "ceil(2.2)",
    "min": "min(3, 1, 2)", "max": "max(3, 1, 2)", "select_negative": "select(-1, 1, 2)",
    "select_zero_of_four": "select(0, 1, 2, 3)", "select_positive": "select(1, 1, 2, 3)",
    "radians": "radians(180)", "degrees": "degrees(1)", "pi": "pi",
    "bitwise_and": "bitwise_and(12, 10)", "bitwise_or": "bitwise_or(12, 10, 1)",
    "bitwise_xor": "bitwise_xor(12, 10)", "bitwise_truncates": "bitwise_and(-1, 7.9)",
    "precedence": "-3 * 2 + 1 - 4 / 8", "unary_minus_twice": "- -2", "comparison": "(1 < 2) + (2 <= 2) + (3 > 4) + (1 = 1) + (1 != 1)",
    "logic": "(1 & 0) | !0", "ternary_takes_false": "(0 ? 1 : 2)", "ternary": "(2 > 1 ? 10 : 20)", "nested_ternary": "(0 ? 1 : 0 ? 2 : 3)",
    "true_on_yes": "true + on + yes + false + off + no", "clock": "clock",
    "vlength": "vlength(V)", "vdot": "vdot(V, <2, 1, 0>)", "vcross_z": "vcross(x, y).z",
    "vnormalize_x": "vnormalize(<3, 4, 0>).x", "vrotate_y": "vrotate(<1, 0, 0>, <0, 0, 90>).y",
    "vaxis_rotate_z": "vaxis_rotate(x, y, 90).z", "dot_items": "V.x + 10 * V.y + 100 * V.z",
    "vector_promotion": "(<1, 2, 3> + 1).z", "vector_times_vector": "(<1, 2, 3> * <2, 2, 2>).y",
    "colour_items": "C.red + C.green + C.blue + C.filter + C.transmit",
    "colour_t": "C.t",
    "rgbt_vector_scaled": "Scaled_T.red + 10 * Scaled_T.blue + 100 * Scaled_T.transmit",
    "rgbft_vector_divided": "Halved_FT.green + 10 * Halved_FT.filter + 100 * Halved_FT.transmit", "colour_gray": "C.gray", "colour_xyz": "C.x + C.z", "strlen": "strlen(S)", "asc": "asc(\"A\")", "val": "val(\"3.25\")",
    "val_junk": "val(\"x\")", "strcmp_less": "strcmp(\"abc\", \"abd\")",
    "strcmp_longer": "strcmp(\"abc\", \"ab\")", "strcmp_equal": "strcmp(\"a\", \"a\")",
    "while_count": "Count", "for_sum": "Sum", "switch_range": "Picked",
    "recursive_macro": "Factorial(5)", "macro_local": "Scaled(<1, 2, 3>, 2).y",
    "macro_parameter_by_name": "By_Name", "macro_parameter_through_two": "Through_Two",
    "macro_parameter_set_by_local": "Set_Local_Name",
    "macro_parameter_by_value": "By_Value", "macro_parameter_signed_is_a_copy": "Signed", "macro_object_by_name": "max_extent(Thing).y",
    "declared_from_a_macro_of_its_name": "max_extent(Made).x",
    "array_element": "A[1][2]", "dimensions": "dimensions(A)",
    "dimension_size": "dimension_size(A, 2)", "defined": "defined(Count) + defined(Nothing)",
    "version": "version", "clock_delta": "clock_delta",
}
#: label -> a POV-Ray string expression.
STRINGS = {
    "str_auto": "str(1/3, 0, -1)", "str_width": "str(123.456, 10, 2)",
    "str_negative_zero": "str(-0.5, 0, 0)", "str_small": "str(1e-7, 0, 12)",
    "str_zero_padded": "str(2, -5, 1)", "concat": "concat(\"a\", \"b\", str(3, 0, 0))",
    # two-term vectors (<u, v>, u and v) keep two terms; a third appears as 0 where one
    # with three meets them
    "two_term_division": 'vstr(3, (<1, 2> - <3, 4>) / (<3, 4> + <1, 2>), ",", 0, 6)',
    "uv_axes": 'vstr(3, 2*u + v, ",", 0, 1)',
    "two_term_negated": 'vstr(3, -<1, 2> / 2, ",", 0, 2)',
    "two_term_meets_three": 'vstr(3, <1, 2> + <0, 0, 5>, ",", 0, 1)',
    "chr": "chr(65)", "substr": "substr(S, 2, 3)", "strupr": "strupr(S)", "strlwr": "strlwr(S)",
}
CASES = {**{label: f"str(({expression}), 0, 9)" for label, expression in FLOATS.items()}, **STRINGS}
def scene_text() -> str:
    return debug_scene(PRELUDE, CASES)


@pytest.fixture(scope="module")
def ddrc_values() -> dict[str, str]:
    return ddrc_debug_values(scene_text())


@pytest.fixture(scope="module")
def povray_values() -> dict[str, str]:
    return povray_debug_values(scene_text(), len(CASES))


@pytest.mark.povray
@pytest.mark.parametrize("label", list(CASES))
def test_value_is_povrays(label, ddrc_values, povray_values):
    assert ddrc_values.get(label) == povray_values[label], CASES[label]
