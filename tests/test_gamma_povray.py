"""POV-Ray's gamma rules, emulated (docs/povray-shading.md, "Gamma").

For every way a scene can set its gamma (``assumed_gamma`` 1, 2.2, 1.8, 0.5;
none with ``#version`` 3.7, 3.6, 3.5 or no ``#version``; two
``assumed_gamma``; ``#version`` changed after ``assumed_gamma``; a version
set only by an include file), ddrlang picks the rule POV-Ray applies, and
``evaluate()`` of the rendered expressions equals POV-Ray's linear EXR of the
same scene at 160x120 on 99.9% of the pixels (``renderer.povray.disagreeing``), over a
picture with values from 0 (shadows) to above 1 (highlights, a bright lamp)
and a negative emission.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import ddrlang
from renderer import render
from renderer.povray import disagreeing, render_povray

WIDTH, HEIGHT = 160, 120

BODY = """
camera { location <0, 1.5, -5> look_at <0, 0.8, 0> }
light_source { <4, 8, -6> color rgb <1.6, 1.4, 1.2> }
light_source { <-5, 3, -2> color rgb <0.3, 0.35, 0.5> }
background { color rgb <0.2, 0.45, 0.8> }
plane { y, 0 pigment { color rgb <0.7, 0.65, 0.5> } finish { ambient 0.05 reflection 0.2 } }
sphere { <-1.2, 1, 0>, 1 pigment { color rgb <0.9, 0.1, 0.05> }
         finish { ambient 0.1 diffuse 0.8 phong 0.9 phong_size 40 } }
sphere { <1.3, 0.7, -0.5>, 0.7 pigment { color rgb <0.05, 0.6, 0.2> }
         finish { ambient 0.1 specular 0.6 roughness 0.02 } }
box { <-0.4, 0, 1.2>, <0.4, 2.2, 1.6> pigment { color rgb <0.6, 0.3, 0.9> }
      finish { ambient 0 diffuse 0 emission rgb <1.5, -0.2, 0.4> } }
"""

#: (case id, scene head, the rule ddrlang must find: (curve, exponent))
CASES = [
    ("gamma1", "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }", ("power", 1.0)),
    ("gamma2.2", "#version 3.7;\nglobal_settings { assumed_gamma 2.2 }", ("power", 2.2)),
    ("gamma1.8", "#version 3.7;\nglobal_settings { assumed_gamma 1.8 }", ("power", 1.8)),
    ("gamma0.5", "#version 3.7;\nglobal_settings { assumed_gamma 0.5 }", ("power", 0.5)),
    ("v3.7-none", "#version 3.7;", ("power", 1.0)),
    ("v3.6-none", "#version 3.6;", ("srgb", 1.0)),
    ("v3.5-none", "#version 3.5;", ("srgb", 1.0)),
    ("no-version-none", "", ("srgb", 1.0)),
    ("no-version-gamma2.2", "global_settings { assumed_gamma 2.2 }", ("power", 2.2)),
    ("v3.5-gamma2.2", "#version 3.5;\nglobal_settings { assumed_gamma 2.2 }", ("power", 2.2)),
    ("v3.5-gamma1", "#version 3.5;\nglobal_settings { assumed_gamma 1 }", ("power", 1.0)),
    ("first-gamma-wins", "#version 3.7;\nglobal_settings { assumed_gamma 1.8 }\n"
                         "global_settings { assumed_gamma 1.0 }", ("power", 1.8)),
    ("v3.7-then-v3.5", "#version 3.7;\n#version 3.5;", ("srgb", 1.0)),
    ("v3.5-then-v3.7", "#version 3.5;\n#version 3.7;", ("power", 1.0)),
    ("gamma-then-v3.5", "#version 3.7;\nglobal_settings { assumed_gamma 2.2 }\n#version 3.5;",
     ("power", 2.2)),
    # colors.inc ends with ``#version`` of the version it found (3.7): gamma on
    ("no-version-colors.inc", '#include "colors.inc"', ("power", 1.0)),
    ("v3.5-colors.inc", '#version 3.5;\n#include "colors.inc"', ("srgb", 1.0)),
]


@pytest.mark.parametrize("head, rule", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_the_front_end_finds_povrays_rule(head, rule):
    gamma = ddrlang.parse(head + BODY, width=8, height=6).settings.gamma
    assert (gamma.curve, gamma.exponent) == rule


@pytest.mark.povray
@pytest.mark.parametrize("head", [c[1] for c in CASES], ids=[c[0] for c in CASES])
def test_evaluate_matches_povray_under_each_gamma_rule(head):
    text = head + BODY
    expressions = render(ddrlang.parse(text, width=WIDTH, height=HEIGHT))
    reference = render_povray(text, WIDTH, HEIGHT).image
    image = expressions.evaluate()
    assert np.isfinite(image).all()
    bad = disagreeing(image, reference)
    assert bad.sum() <= 0.001 * WIDTH * HEIGHT, f"{bad.sum()} pixels differ from povray"
    # the picture spans dark, mid and bright values, so each rule is tested where it bends
    assert reference.max() > 1.0 and (reference < 0.05).any()


def test_assumed_gamma_must_be_positive():
    with pytest.raises(ddrlang.DdrError) as err:
        ddrlang.parse("#version 3.7;\nglobal_settings { assumed_gamma 0 }\n" + BODY)
    assert (err.value.line, err.value.column) == (2, 33)
    assert "assumed_gamma must be positive" in str(err.value)


def test_a_second_assumed_gamma_is_ignored_with_a_warning():
    scene = ddrlang.parse("#version 3.7;\nglobal_settings { assumed_gamma 1.8 }\n"
                          "global_settings { assumed_gamma 1.0 }\n" + BODY)
    assert any("3:33: warning: assumed_gamma is already 1.8 (line 2)" in w
               for w in scene.warnings)


#: Corpus scenes (Debian's povray-examples) that ddrc draws and that POV-Ray
#: renders with a gamma rule other than linear light.
CORPUS_SCENES = ["incdemo/i_internal.pov"]  # assumed_gamma 1.8
CORPUS = Path("/usr/share/povray-3.7/scenes")


@pytest.mark.povray
@pytest.mark.parametrize("name", CORPUS_SCENES)
def test_corpus_scenes_with_gamma_match_povray(name):
    path = CORPUS / name
    if not path.exists():
        pytest.skip(f"{path} is missing (apt-get install povray-examples)")
    scene = ddrlang.load(path, WIDTH, HEIGHT)
    assert not scene.settings.gamma.is_linear
    image = render(scene).evaluate()
    reference = render_povray(path.read_text(encoding="latin-1"), WIDTH, HEIGHT,
                              include_dirs=(str(path.parent),)).image
    bad = disagreeing(image, reference)
    assert bad.sum() <= 0.001 * WIDTH * HEIGHT, f"{bad.sum()} pixels differ from povray"
