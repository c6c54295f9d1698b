"""A height field of a function, and of a 16-bit colour image, against POV-Ray 3.7
(docs/objects.md, height_field).

POV-Ray samples the function on its grid while it reads the scene (Make_Pattern_Image),
stores each sample in 16 bits and takes a pigment's colour as its grey in double
precision (image_height_at's GREY_SCALE3), which may fall one short of the stored
value; the function's noise, pigments and patterns (a ``pigment_pattern``'s pigment
too) take the noise generator in effect there; a 16-bit colour image's grey is taken
the same way.  Each case's heights are read at every inner point of its grid by
``trace`` straight down (``#debug``, tests/debug_values.py) and
must be POV-Ray's to a hundredth of a unit (a unit is 1/65536 of the field's height);
the pictures of the stucco of POV-Ray's wallstucco.pov and of a rough terrain must
agree with POV-Ray's on 99.9 % of the pixels at 160x120.
"""
from __future__ import annotations

import numpy as np
import pytest
from test_image_map import write_bare_png

import ddrlang
from ddrc.geometry import RendererGeometry
from debug_values import ddrc_debug_values, debug_scene, povray_debug_values
from renderer import render
from renderer.povray import disagreeing, render_povray

#: The points a side of each case's grid (the heights are read at the inner ones:
#: POV-Ray's trace misses a ray straight down two of the field's sides).
GRID = 18
#: How far two heights may differ, in POV-Ray's units (a height of 1 is 65536).
HEIGHT_TOLERANCE = 0.01
#: A grey from 0 to 1: its stored grey falls one short at about every other sample.
GREY = "granite scale 0.2 colour_map { [0, rgb 0] [1, rgb 1] }"
#: The stucco of POV-Ray's wallstucco.pov: granite grey from 0.96 to 1.
STUCCO = "granite scale 0.05 colour_map { [0, rgb 0.96] [1, rgb 1] }"
#: wallstucco.pov's stucco and mortar: a pigment_pattern's wrinkles choose between them.
STUCCO_AND_MORTAR = (
    "pigment_pattern { wrinkles scale 0.25 } pigment_map { "
    "[0.55, wrinkles scale 0.25 colour_map { [0, rgb 0.5] [0.55, rgb 0.96] }] "
    f"[0.55, {STUCCO}] }}")

#: id -> (what comes before the height field, its function's body, what comes after).
#: Their colours mix entries of 0 and 1 only, which single precision (POV-Ray's
#: colours) mixes as exactly as double (ddrc's).
CASES: dict[str, tuple[str, str, str]] = {
    "a_grey_that_falls_short": ("", f"pigment {{ {GREY} }}", ""),
    # a colour's grey weighs its channels 0.297, 0.589, 0.114
    "a_colour_s_grey": ("", "pigment { bozo color_map { [0 rgb <1, 0, 1>] "
                            "[1 rgb <0, 1, 0>] } scale 0.3 }", ""),
    "generator_1": ("global_settings { noise_generator 1 }", f"pigment {{ {GREY} }}", ""),
    "a_pigment_pattern_of_generator_1": (
        "global_settings { noise_generator 1 }",
        f"pigment {{ pigment_pattern {{ wrinkles scale 0.25 }} pigment_map {{ "
        f"[0.5, rgb 0.25] [0.5, {GREY} scale 0.3] }} }}", ""),
    "f_noise3d_of_generator_3": ('#include "functions.inc"\n'
                                 "global_settings { noise_generator 3 }",
                                 "f_noise3d(x * 5, y * 5, 0)", ""),
    # the generator a later global_settings gives is not that of the grid, made before
    "a_later_generator": ("", f"pigment {{ {GREY} }}", "global_settings { noise_generator 1 }"),
}

#: The grid's inner points, (row, column).
INNER = [(i, j) for i in range(1, GRID - 1) for j in range(1, GRID - 1)]


def heights_scene(case: str) -> str:
    """The case's height field ``H`` (a unit square, heights 0 to 1) and a ``#debug``
    line per inner point of its grid: the height ``trace`` meets there, in POV-Ray's
    units."""
    before, body, after = CASES[case]
    prelude = (f"{before}\n#declare H = height_field {{ function {GRID}, {GRID} {{ {body} }} }}"
               f"\n{after}")
    cases = {f"h_{i}_{j}": f"str(trace(H, <{j}/{GRID - 1}, 2, {i}/{GRID - 1}>, -y).y * 65536, 0, 3)"
             for i, j in INNER}
    return debug_scene(prelude, cases)


@pytest.mark.povray
@pytest.mark.parametrize("case", list(CASES))
def test_the_heights_are_povray_s(case):
    text = heights_scene(case)
    ours = ddrc_debug_values(text, RendererGeometry())
    theirs = povray_debug_values(text, len(INNER))
    differ = {label: (ours.get(label), value) for label, value in theirs.items()
              if label not in ours or abs(float(ours[label]) - float(value)) > HEIGHT_TOLERANCE}
    assert not differ, f"{len(differ)} heights differ from POV-Ray's, e.g. {list(differ.items())[:3]}"


@pytest.mark.povray
@pytest.mark.parametrize("colour", [(1.0, 1.0, 1.0), (0.2, 1.0, 0.6)])
def test_the_heights_of_a_16_bit_colour_image_are_povray_s(tmp_path, colour):
    """A 16-bit colour image's heights are its grey as image_height_at takes it (in
    double precision): of grey pixels, one short of the stored value at about every
    other pixel."""
    stored = np.random.default_rng(3).integers(0, 65536, size=(GRID, GRID))
    pixels = np.clip(np.round(stored[..., None] * np.array(colour)), 0, 65535)
    path = tmp_path / "hills.png"
    write_bare_png(path, pixels, depth=16)
    text = debug_scene(f'#declare H = height_field {{ png "{path}" }}',
                       {f"h_{i}_{j}": f"str(trace(H, <{j}/{GRID - 1}, 2, {i}/{GRID - 1}>, -y).y"
                                      " * 65536, 0, 3)" for i, j in INNER})
    ours = ddrc_debug_values(text, RendererGeometry())
    theirs = povray_debug_values(text, len(INNER))
    differ = {label: (ours.get(label), value) for label, value in theirs.items()
              if abs(float(ours[label]) - float(value)) > HEIGHT_TOLERANCE}
    assert not differ, f"{len(differ)} heights differ from POV-Ray's, e.g. {list(differ.items())[:3]}"


def test_the_cases_are_not_all_the_default_s():
    """Each setting the cases name changes the heights (so a case that ignored it would
    fail against POV-Ray): the same field read under generator 2 differs."""
    def heights(case: str, edit=lambda text: text) -> dict:
        return ddrc_debug_values(edit(heights_scene(case)), RendererGeometry())

    default = heights("a_grey_that_falls_short")
    assert len(set(default.values())) > 0.9 * len(INNER)
    assert heights("generator_1") != default
    assert heights("a_later_generator") == default
    mixed = heights("a_pigment_pattern_of_generator_1")
    assert heights("a_pigment_pattern_of_generator_1",
                   lambda text: text.replace("noise_generator 1", "noise_generator 2")) != mixed


#: id -> a scene drawn against POV-Ray's picture.
PICTURES = {
    # wallstucco.pov's stucco alone, seen as the scene sees it
    "stucco": f"""#version 3.7;
global_settings {{ assumed_gamma 1.0 noise_generator 1 }}
light_source {{ <500, 500, -500> rgb 1 }}
camera {{ location <0.2, 0, -25> look_at 0 right x*4/3 angle 65 }}
height_field {{ function 300, 300 {{ pigment {{ {STUCCO_AND_MORTAR} }} }}
    translate -0.5 rotate -90*x scale <20, 20, 2> pigment {{ rgb <1, 1, 0.95> }} }}
""",
    # a grey that falls short on a field lit from low down, where a unit tilts the shade
    "rough_terrain": f"""#version 3.7;
global_settings {{ assumed_gamma 1.0 }}
light_source {{ <-30, 8, -10> rgb 1 }}
camera {{ location <0, 3, -4> look_at <0, 0, 0.5> right x*4/3 angle 50 }}
height_field {{ function 200, 200 {{ pigment {{ {STUCCO} scale 3 }} }}
    translate <-0.5, -0.97, -0.5> scale <5, 12, 5> pigment {{ rgb 0.9 }} finish {{ phong 0.4 }} }}
""",
}


@pytest.mark.povray
@pytest.mark.parametrize("name", list(PICTURES))
def test_the_picture_is_povray_s(name):
    width, height = 160, 120
    text = PICTURES[name]
    image = render(ddrlang.parse(text, f"<{name}>", width, height)).evaluate()
    bad = disagreeing(image, render_povray(text, width, height).image)
    assert bad.sum() <= 0.001 * width * height, f"{bad.sum()} pixels differ from povray"
