"""``spline { ... }`` against POV-Ray 3.7 (splines.cpp's Get_Spline_Val): the value of
every kind of spline before, on, between and after its entries, printed with
``#debug`` by both (tests/debug_values.py); a spline started from another with a new
kind and entry; splines of two-term vectors and of floats; ``function { spline { ... } }``
called in the scene's expressions and by component in a function."""
from __future__ import annotations

import pytest

import ddrlang
from ddrlang import errors
from debug_values import ddrc_debug_values, debug_scene, povray_debug_values

ENTRIES = "-1, <0, 1, 2>, 0.5, <3, -1, 4>, 2, <1, 1, 1>, 3, <-2, 0, 5>"
PRELUDE = f"""\
#declare Linear = spline {{ linear_spline {ENTRIES} }}
#declare Quadratic = spline {{ quadratic_spline {ENTRIES} }}
#declare Cubic = spline {{ cubic_spline {ENTRIES} }}
#declare Natural = spline {{ natural_spline {ENTRIES} }}
#declare Unkinded = spline {{ {ENTRIES} }}
#declare Flat = spline {{ cubic_spline 0, <1, 2> 1, <3, 5> 2, <0, 1> 4, <2, 2> }}
#declare Two = spline {{ quadratic_spline 0, <1, 2, 3>, 1, <2, 0, 1> }}
#declare One = spline {{ natural_spline 0.5, <1, 2, 3> }}
#declare Floats = spline {{ 0, 1, 1, 3, 2.5, -1 }}
#declare Replaced = spline {{ Natural linear_spline 1, <9, 9, 9>, 0.5, <7, 7, 7> }}
#declare OfSpline = function {{ spline {{ natural_spline 0, <0, 0, 0>, 1, <1, 2, 0>,
                                          2, <0, 1, 3>, 3, <2, 2, 2> }} }}
#declare Components = function {{ OfSpline(x).y * 2 + OfSpline(y).z - OfSpline(x).u }}
"""
#: where the splines are read: before, at, between and after their entries
PARAMETERS = (-1.5, -1, -0.2, 0.5, 1.1, 2, 2.7, 3, 3.4)
SPLINES = {"Linear": 3, "Quadratic": 3, "Cubic": 3, "Natural": 3, "Unkinded": 3, "Flat": 2,
           "Two": 3, "One": 3, "Floats": 2, "Replaced": 3, "OfSpline": 3}
CASES = {f"{name}_{i}": f'vstr({terms}, {name}({p}), ",", 0, 9)'
         for name, terms in SPLINES.items() for i, p in enumerate(PARAMETERS)}
CASES.update({f"components_{i}": f"str(Components({p}, {p / 2}, 0), 0, 9)"
              for i, p in enumerate(PARAMETERS)})


@pytest.fixture(scope="module")
def ddrc_values() -> dict[str, str]:
    return ddrc_debug_values(debug_scene(PRELUDE, CASES))


@pytest.fixture(scope="module")
def povray_values() -> dict[str, str]:
    return povray_debug_values(debug_scene(PRELUDE, CASES), len(CASES))


@pytest.mark.povray
@pytest.mark.parametrize("label", list(CASES))
def test_spline_value_is_povrays(label, ddrc_values, povray_values):
    assert ddrc_values.get(label) == povray_values[label], CASES[label]


def test_a_spline_of_two_term_vectors_gives_two_terms():
    scene = ddrlang.parse("#declare S = spline { 0, <1, 2>, 1, <3, 4> }\n"
                          "#declare V = S(0.5) / S(0.5);\nsphere { V, 1 }")
    assert tuple(scene.objects[0].shape.params["center"]) == (1.0, 1.0, 0.0)


#: (scene text, the words the error names, its line and column)
BAD = [
    ("#declare S = spline { linear_spline }", "at least one entry", 1, 14),
    ("#declare C = rgb 1;\n#declare S = spline { 0, C }", "parameter and a vector", 2, 26),
    ("#declare S = spline { 0, <1, 2, 3> }\n#declare V = S(1, 2);", "takes 1 argument", 2, 14),
    ("#declare S = spline { 0, <1, 2> }\n#declare F = function { S(x).z }", "no '.z'", 2, 25),
    ("#declare S = spline { 0, <1, 2, 3> }\n#declare F = function { S(x) }", "gives a vector",
     2, 25),
]


@pytest.mark.parametrize("text, words, line, column", BAD)
def test_a_bad_spline_is_a_ddr_error_at_its_place(text, words, line, column):
    with pytest.raises(errors.DdrError) as caught:
        ddrlang.parse(text)
    assert words in caught.value.message
    assert (caught.value.line, caught.value.column) == (line, column)
