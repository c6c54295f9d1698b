"""Every example scene is a POV-Ray 3.7 scene: povray renders the examples without error,
and places objects and the camera where ddrlang says (rotation order, look_at, angle)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import ddrlang
from colour_cases import COLOUR_EXPRESSIONS, COLOUR_HEADER
from renderer.povray import render_povray

ROOT = Path(__file__).resolve().parent.parent
SCENES = sorted((ROOT / "examples").glob("**/*.pov"))
LEVEL1 = Path(__file__).resolve().parent / "data" / "level1.ddr"


@pytest.mark.povray
@pytest.mark.parametrize("path", SCENES + [LEVEL1], ids=lambda p: p.name)
def test_povray_renders_the_scene(path):
    text = path.read_text()
    ddrlang.parse(text, filename=str(path))  # a .ddr scene: ddrlang accepts it too
    image = render_povray(text, 32, 24).image
    assert image.shape == (24, 32, 3)
    assert np.all(np.isfinite(image))


def test_there_are_example_scenes():
    assert SCENES, "examples/ has no .pov scenes"


def projected_pixel(scene, point):
    """Pixel (column, row) of a world point through the camera (docs/povray-shading.md)."""
    cam = scene.camera
    a, b, c = np.linalg.solve(np.stack([cam.direction, cam.right, cam.up], axis=1),
                              np.asarray(point) - cam.location)
    x0, y0 = b / a, c / a
    return (x0 + 0.5) * scene.width - 0.5, (0.5 - y0) * scene.height - 0.5


@pytest.mark.povray
@pytest.mark.parametrize("placement", [
    "rotate <30, 40, 50>",
    "rotate <0, 90, 0> translate <0, 0.5, 0>",
    "scale <2, 1, 1> rotate z*60 translate -x",
])
@pytest.mark.parametrize("camera", [
    "location <1, 2, -6> look_at <0, 0.5, 0> angle 50 right x*image_width/image_height",
    "location <0, 0, -5>",
    "location <-3, 1, -4> sky <0.3, 1, 0> look_at <0, 0, 0>",
    "location <0, 0, -10> direction <0, 0, 1.5> right x*1.5 up y*0.8",
    "location <0.5, 1, -4> look_at <0, 0.2, 0> right -x*4/3 angle 60",
    "angle 70 look_at <0.3, 0.2, 1> location <-0.5, 0, -3> up y*1.2",
])
def test_object_lands_on_the_pixel_povray_draws_it(placement, camera):
    text = (f"#version 3.7;\nglobal_settings {{ assumed_gamma 1.0 }}\ncamera {{ {camera} }}\n"
            f"union {{ sphere {{ <0.8, 0.3, 0.2>, 0.06 }} {placement}\n"
            f"        pigment {{ rgb 1 }} finish {{ ambient 1 diffuse 0 }} rotate y*10 }}\n")
    width, height = 160, 120
    scene = ddrlang.parse(text, width=width, height=height)
    obj, = scene.objects
    center = (obj.transform @ np.append(obj.shape["center"], 1.0))[:3]
    expected = projected_pixel(scene, center)
    assert 2 < expected[0] < width - 3 and 2 < expected[1] < height - 3, "not in the picture"
    image = render_povray(text, width, height).image[..., 0]
    rows, cols = np.nonzero(image > 0.5)
    assert len(rows) > 0, "povray drew nothing"
    found = cols.mean(), rows.mean()
    assert np.hypot(found[0] - expected[0], found[1] - expected[1]) < 1.0, (found, expected)


@pytest.mark.povray
@pytest.mark.parametrize("objects", [
    # a child's own pigment is a texture: the union's finish does not reach it
    "union { sphere { 0, 1 pigment { rgb <1, 0.5, 0> } } finish { ambient 0.7 } }",
    # a child's own finish is a texture with a black pigment
    "union { sphere { 0, 1 finish { ambient 0.7 } } pigment { rgb <1, 0.5, 0> } }",
    "union { sphere { 0, 1 } pigment { rgb <1, 0.5, 0> } finish { ambient 0.7 } }",
    "union { union { sphere { 0, 1 } } pigment { rgb <0, 1, 0.5> } finish { ambient 0.3 } }",
    "#declare S = sphere { 0, 1 finish { ambient 0.7 } }\nobject { S pigment { rgb <0, 1, 0> } }",
    "sphere { 0, 1 pigment { rgb 1 } finish { ambient 0.9 } finish { diffuse 0 } "
    "pigment { rgb <0.2, 0.4, 0.6> } }",
    "sphere { 0, 1 finish { ambient 0.9 } texture { pigment { rgb <0.2, 0.4, 0.6> } } }",
    "#declare F = finish { ambient 0.6 }\n#declare T = texture { pigment { rgb x } finish { F } }\n"
    "sphere { 0, 1 texture { T } finish { ambient 0.2 } }",
])
def test_texture_inheritance_matches_povray(objects):
    # No lights: a pixel on the object is pigment * ambient * ambient_light (0.5 here).
    text = ("#version 3.7;\nglobal_settings { assumed_gamma 1.0 ambient_light rgb 0.5 }\n"
            f"camera {{ location <0, 0, -5> look_at 0 }}\n{objects}\n")
    scene = ddrlang.parse(text, width=9, height=9)
    texture = scene.objects[0].texture
    ambient_light = scene.settings.ambient_light.value(scene.symbols)
    expected = texture.pigment.value(scene.symbols) * texture.finish.ambient * ambient_light
    np.testing.assert_allclose(render_povray(text, 9, 9).image[4, 4], expected, atol=2e-3)


@pytest.mark.povray
def test_colour_expressions_mean_what_povray_reads():
    # One sphere per expression on a grid, lit by ambient only: its centre pixel is its pigment.
    spheres = []
    for k, (pigment, _) in enumerate(COLOUR_EXPRESSIONS):
        x, y = k % 5 - 2, k // 5 - 2
        spheres.append(f"sphere {{ <{x}, {y}, 0>, 0.3 pigment {{ {pigment} }} "
                       "finish { ambient 1 diffuse 0 } }")
    text = ("#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n" + COLOUR_HEADER +
            "camera { location <0, 0, -8> look_at 0 angle 45 right x*image_width/image_height }\n"
            + "\n".join(spheres) + "\n")
    width, height = 320, 240
    scene = ddrlang.parse(text, width=width, height=height)
    image = render_povray(text, width, height).image
    for obj, (pigment, expected) in zip(scene.objects, COLOUR_EXPRESSIONS):
        col, row = (int(round(v)) for v in projected_pixel(scene, obj.shape["center"]))
        ours = obj.texture.pigment.value(scene.symbols)
        np.testing.assert_allclose(ours, expected, atol=1e-15, err_msg=pigment)
        np.testing.assert_allclose(image[row, col], ours, atol=2e-3, err_msg=pigment)
