"""Property tests across the stages: rewrite round trips and the polynomial structure of
pixels (docs/design.md, "Key decisions")."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ddrlang
from ddrlang.rewrite import written_value
from renderer import render

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SCENE_TEXT = (EXAMPLES / "mirror.pov").read_text()  # lights reach pixels directly and through a mirror

component = st.floats(min_value=0.0, max_value=4.0, allow_nan=False, allow_infinity=False)
colour = st.tuples(component, component, component)


@pytest.fixture(scope="module")
def mirror():
    scene = ddrlang.parse(SCENE_TEXT, width=40, height=30)
    return scene, render(scene, 40, 30)


@settings(max_examples=60, deadline=None)
@given(new=st.fixed_dictionaries({"Lamp": colour, "Ball": colour, "Ground": colour}))
def test_rewrite_then_parse_gives_the_written_values(new):
    scene = ddrlang.parse(SCENE_TEXT)
    text = ddrlang.rewrite(SCENE_TEXT, scene, new)
    again = ddrlang.parse(text)
    for name, rgb in new.items():
        expected = written_value(scene.colors[name], rgb)
        assert np.allclose(again.colors[name].value, expected, rtol=1e-12, atol=1e-15)
    assert ddrlang.rewrite(text, again, {n: again.colors[n].value for n in new}) == text


@settings(max_examples=40, deadline=None)
@given(first=colour, second=colour, t=st.floats(min_value=-2.0, max_value=3.0))
def test_pixels_are_affine_in_each_light(mirror, first, second, t):
    """Every light path holds its light once, so the picture is affine in a light's colour
    (the ambient term does not depend on it), however many mirrors the path crosses."""
    scene, expressions = mirror
    lamp = list(expressions.symbol_names).index("Lamp")

    def picture(rgb):
        values = np.array(expressions.values, copy=True)
        values[lamp] = rgb
        return expressions.evaluate(values)

    mixed = t * np.array(first) + (1 - t) * np.array(second)
    expected = t * picture(first) + (1 - t) * picture(second)
    assert np.allclose(picture(mixed), expected, rtol=1e-9, atol=1e-9)
