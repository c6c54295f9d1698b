"""ddrlang.rewrite: only changed colour literals change; fixed number format; idempotent."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import ddrlang
from ddrlang.errors import DdrNameError, DdrUsageError, DdrValueError
from ddrlang.rewrite import format_number, quantizer, written_value

EXAMPLES = sorted((Path(__file__).resolve().parent.parent / "examples").glob("**/*.pov"))

SCENE = """\
#version 3.7;
// ddr: lock Brand
#declare Brand = rgb <0.80, 0.05, 0.10>;   // the logo
#declare Sky   = rgb 0.4;
#declare Lamp  = rgb <1, 0.95, 0.9> * 0.5;
#declare Half  = color rgb <0.2, 0.4, 0.6> / 2;
#declare Dim   = Lamp * 0.4;
light_source { <5, 10, -5> color Lamp }
light_source { <1, 1, 1> color Dim }
background { color Sky }
sphere { 0, 1 pigment { Brand } }
box { 0, 1 pigment { Half } finish { ambient 0.1 } }
"""


def current(scene):
    return {name: s.value.copy() for name, s in scene.colors.items()}


@pytest.mark.parametrize("value,text", [
    (0.81234, "0.81234"), (0.812344, "0.81234"), (0.812346, "0.81235"), (12.3456, "12.346"),
    (0.000123456, "0.00012346"), (1.0, "1"), (2.5, "2.5"), (0.1, "0.1"), (100.0, "100"),
    (123456.0, "123460"), (0.0, "0"), (-0.0, "0"), (-1e-12, "0"), (1e-11, "0"),
    (-0.25, "-0.25"), (1.5e-10, "0.00000000015"),
])
def test_number_format(value, text):
    assert format_number(value) == text
    assert float(text) == pytest.approx(value, rel=5e-5, abs=1e-10)


def test_unchanged_values_give_identical_bytes():
    scene = ddrlang.parse(SCENE)
    assert ddrlang.rewrite(SCENE, scene, current(scene)) == SCENE
    assert ddrlang.rewrite(SCENE, scene, {}) == SCENE


def test_tiny_perturbations_give_identical_bytes():
    scene = ddrlang.parse(SCENE)
    rng = np.random.default_rng(0)
    values = {name: v + rng.uniform(-1e-12, 1e-12, 3) for name, v in current(scene).items()}
    assert ddrlang.rewrite(SCENE, scene, values) == SCENE


def test_only_the_changed_literal_is_replaced():
    scene = ddrlang.parse(SCENE)
    out = ddrlang.rewrite(SCENE, scene, {"Brand": [0.7, 0.1, 0.12345678]})
    assert out == SCENE.replace("rgb <0.80, 0.05, 0.10>", "rgb <0.7, 0.1, 0.12346>")


def test_scalar_literal_stays_scalar_while_grey():
    scene = ddrlang.parse(SCENE)
    assert "#declare Sky   = rgb 0.35;" in ddrlang.rewrite(SCENE, scene, {"Sky": [0.35] * 3})


def test_scalar_literal_becomes_a_vector_when_not_grey():
    scene = ddrlang.parse(SCENE)
    out = ddrlang.rewrite(SCENE, scene, {"Sky": [0.3, 0.4, 0.5]})
    assert "#declare Sky   = rgb <0.3, 0.4, 0.5>;" in out


@pytest.mark.parametrize("name,new,line", [
    ("Lamp", [0.4, 0.45, 0.5], "#declare Lamp  = rgb <0.8, 0.9, 1> * 0.5;"),
    ("Half", [0.1, 0.1, 0.25], "#declare Half  = color rgb <0.2, 0.2, 0.5> / 2;"),
])
def test_multiplier_is_kept_and_the_vector_divided_by_it(name, new, line):
    scene = ddrlang.parse(SCENE)
    out = ddrlang.rewrite(SCENE, scene, {name: new})
    assert line in out
    np.testing.assert_allclose(ddrlang.parse(out).colors[name].value, new, rtol=1e-15)


def test_rewrite_then_parse_gives_the_written_values():
    scene = ddrlang.parse(SCENE)
    rng = np.random.default_rng(1)
    values = {name: rng.uniform(0, 2, 3) for name in scene.colors}
    reparsed = ddrlang.parse(ddrlang.rewrite(SCENE, scene, values))
    for name, value in values.items():
        symbol = scene.colors[name]
        np.testing.assert_array_equal(reparsed.colors[name].value, written_value(symbol, value))
        np.testing.assert_allclose(reparsed.colors[name].value, value, rtol=1e-4)


def test_rewriting_again_changes_nothing():
    scene = ddrlang.parse(SCENE)
    rng = np.random.default_rng(2)
    values = {name: rng.uniform(0, 2, 3) for name in scene.colors}
    once = ddrlang.rewrite(SCENE, scene, values)
    twice = ddrlang.rewrite(once, ddrlang.parse(once), values)
    assert twice == once


def test_written_value_of_an_unchanged_colour_is_its_value():
    scene = ddrlang.parse("#declare A = rgb <0.123456789, 0.5, 0.5>;\nsphere { 0, 1 pigment { A } }")
    symbol = scene.colors["A"]
    np.testing.assert_array_equal(written_value(symbol, symbol.value), symbol.value)
    np.testing.assert_array_equal(written_value(symbol, [0.2, 0.5, 0.5]), [0.2, 0.5, 0.5])


def test_everything_but_the_numbers_is_kept():
    text = "#declare  A=rgb<0.5,0.5,0.5>  ;/*x*/sphere{0,1 pigment{A}}"
    out = ddrlang.rewrite(text, ddrlang.parse(text), {"A": [0.25, 0.5, 0.75]})
    assert out == "#declare  A=rgb <0.25, 0.5, 0.75>  ;/*x*/sphere{0,1 pigment{A}}"


def test_unknown_name_is_an_error():
    scene = ddrlang.parse(SCENE)
    with pytest.raises(DdrNameError, match="'Dim' is not a declared colour"):
        ddrlang.rewrite(SCENE, scene, {"Dim": [1, 1, 1]})


@pytest.mark.parametrize("bad", [[np.nan, 0, 0], [np.inf, 1, 1]])
def test_non_finite_value_is_an_error(bad):
    scene = ddrlang.parse(SCENE)
    with pytest.raises(DdrValueError, match="not finite"):
        ddrlang.rewrite(SCENE, scene, {"Sky": bad})


def test_wrong_shape_is_an_error():
    scene = ddrlang.parse(SCENE)
    with pytest.raises(DdrUsageError, match="3 components"):
        ddrlang.rewrite(SCENE, scene, {"Sky": [1, 1]})


def test_text_that_does_not_match_the_scene_is_an_error():
    scene = ddrlang.parse(SCENE)
    with pytest.raises(DdrUsageError, match="does not match"):
        ddrlang.rewrite("x" * 10, scene, {"Sky": [0.1, 0.2, 0.3]})


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_examples_round_trip(path):
    text = path.read_text()
    scene = ddrlang.parse(text)
    assert ddrlang.rewrite(text, scene, current(scene)) == text
    halved = {name: v * 0.5 for name, v in current(scene).items()}
    out = ddrlang.rewrite(text, scene, halved)
    again = ddrlang.parse(out)
    for name, v in halved.items():
        np.testing.assert_allclose(again.colors[name].value, v, rtol=1e-4, atol=1e-10)
    assert ddrlang.rewrite(out, again, halved) == out


def test_quantizer_rounds_variables_as_written_and_keeps_constants():
    scene = ddrlang.parse("#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n"
                          "#declare Ball = rgb <0.5, 0.5, 0.5>;\n"
                          "sphere { <0,0,3>, 1 pigment { Ball } }\n"
                          "plane { y, -1 pigment { rgb <0.123456789, 0.2, 0.3> } }\n")
    ball = scene.colors["Ball"]
    constant = next(s for s in scene.symbols if not s.declared and s.value[0] > 0.12
                    and s.value[0] < 0.13)
    values = np.array([[0.123456789, 0.987654321, 0.5], constant.value])
    out = quantizer([ball, constant])(values)
    assert np.array_equal(out[0], written_value(ball, values[0]))
    assert np.array_equal(out[1], constant.value)
