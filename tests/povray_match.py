"""The check the shape tests make against POV-Ray (test_prism, test_text, test_julia,
test_parametric): ddrc's
picture of a scene it draws whole agrees with POV-Ray's at 160x120 on at least
99.9 % of the pixels (renderer.povray.disagreeing: 2e-3 relative + 1e-4 absolute)."""
import numpy as np

import ddrlang
from renderer import render
from renderer.drawable import undrawn
from renderer.povray import disagreeing, render_povray

WIDTH, HEIGHT = 160, 120


def assert_matches_povray(text: str, name: str) -> np.ndarray:
    """``text`` (read as ``<name>``) has nothing ddrc does not draw, and its picture
    agrees with POV-Ray's; POV-Ray's picture, for the caller's further checks."""
    scene = ddrlang.parse(text, f"<{name}>", WIDTH, HEIGHT)
    assert undrawn(scene) == []
    image = render(scene).evaluate()
    reference = render_povray(text, WIDTH, HEIGHT).image
    bad = disagreeing(image, reference)
    assert bad.sum() <= 0.001 * WIDTH * HEIGHT, f"{bad.sum()} pixels differ from povray"
    return reference
