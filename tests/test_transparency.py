"""Transparency, refraction, coloured shadows and fog agree with POV-Ray 3.7
(renderer.transport, renderer.atmosphere).

Each scene of tests/scenes/transport shows one construct (filter, transmit and rgbft,
refraction, total internal reflection, fade, nested interiors, the trace limits, fog);
POV-Ray renders it at 160x120 and ``evaluate()`` of ddrc's render must agree on at
least 99.9% of the pixels (2e-3 relative + 1e-4 absolute).  The path polynomials are
exact: ``evaluate()`` at changed colours, filter colours included, equals a render of
the changed scene to 1e-9, and POV-Ray's render of the rewritten text (fog colours
too).
"""
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import ddrlang
from renderer import render
from renderer.povray import render_povray
from rerender import assert_evaluate_is_rerender

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "tests" / "scenes" / "transport"
WIDTH, HEIGHT = 160, 120
RELATIVE, ABSOLUTE = 2e-3, 1e-4

#: scene -> what it shows (each must exist, and each construct has its scene)
CONSTRUCTS = {
    "filter.pov": "filter of a declared colour, coloured shadows, no refraction",
    "transmit.pov": "rgbt, rgbft, color 0.3, a shadowless light",
    "refraction.pov": "interior { ior } of a ball of glass and of water",
    "total_reflection.pov": "total internal reflection, a colour reflection of glass",
    "fade.pov": "fade_distance with fade_power 2, 1001 and none, in rays and shadows",
    "nested.pov": "a bubble in glass, overlapping glass, a union sharing its interior",
    "trace_limits.pov": "max_trace_level and adc_bailout along transmitted rays",
    "fog.pov": "constant fog of a declared colour with filter and transmit; hollow",
    "ground_fog.pov": "fog_type 2 with fog_offset, fog_alt and a turned up, over a fog",
    "varying_reflection.pov": "reflection { MIN, MAX falloff }, fresnel, metallic reflection",
    "fogs.pov": "three fogs with filters, more fogs than objects",
    "fog_turbulence.pov": "fogs thinned by turbulence (octaves, omega, lambda, turb_depth)",
    "camera_inside.pov": "the camera inside solid objects: no fog, Fresnel inside glass",
    "camera_hollow.pov": "the camera inside a hollow object: fog, Fresnel inside glass",
    "fogged_lights.pov": "media_attenuation: fogs dim shadow rays through glass, not in solids",
}


def _parse(text: str, path: Path, width=WIDTH, height=HEIGHT):
    return ddrlang.parse(text, str(path), width, height)


def _disagreeing(image, reference) -> np.ndarray:
    return (np.abs(image - reference) > RELATIVE * np.abs(reference) + ABSOLUTE).any(axis=2)


def test_every_construct_has_its_scene():
    assert sorted(CONSTRUCTS) == sorted(p.name for p in SCENES.glob("*.pov"))


@pytest.mark.povray
@pytest.mark.parametrize("name", sorted(CONSTRUCTS))
def test_scene_matches_povray(name):
    path = SCENES / name
    text = path.read_text()
    stats: dict = {}
    image = render(_parse(text, path), stats=stats).evaluate()
    reference = render_povray(text, WIDTH, HEIGHT).image
    bad = _disagreeing(image, reference)
    assert bad.mean() <= 0.001, f"{int(bad.sum())} pixels differ: {np.argwhere(bad)[:8]}"
    assert stats["transmitted_rays"] > 0


#: scenes, and colours changed in them (filter colours among them)
NEW_COLOURS = [
    ("filter.pov", {"Tint": [0.9, 0.2, 0.4], "Floor": [0.3, 0.6, 0.9], "Lamp": [0.8, 1.3, 1.0]}),
    ("transmit.pov", {"Veil": [0.2, 0.8, 0.5], "Mist": [0.9, 0.3, 0.2]}),  # rgbt, rgbft
    ("refraction.pov", {"Glass": [0.5, 0.9, 0.6], "Lamp": [1.4, 0.9, 0.7]}),
    ("total_reflection.pov", {"Glass": [0.95, 0.6, 0.5], "Mirror": [0.1, 0.3, 0.25]}),
    ("fade.pov", {"Amber": [0.4, 0.9, 0.8], "Lamp": [0.9, 1.0, 1.5]}),
    ("nested.pov", {"Glass": [0.6, 0.8, 0.95]}),
    ("trace_limits.pov", {"Pane": [0.9, 0.6, 0.4]}),  # the same largest component: the same tree
    ("fog.pov", {"Mist": [0.9, 0.5, 0.3], "Lamp": [0.7, 0.9, 1.3]}),
    ("fogged_lights.pov", {"Lamp": [0.7, 1.4, 0.9], "Mist": [0.3, 0.9, 0.5],
                           "Tint": [0.9, 0.3, 0.5]}),
    ("ground_fog.pov", {"Mist": [0.4, 0.9, 0.6], "Haze": [0.1, 0.3, 0.6]}),
    ("fog_turbulence.pov", {"Mist": [0.4, 0.9, 0.6], "Haze": [0.1, 0.3, 0.6]}),
    ("varying_reflection.pov", {"Chrome": [0.3, 0.8, 0.6], "Gold": [0.2, 0.9, 0.5]}),
]


@pytest.mark.parametrize("name,new", NEW_COLOURS, ids=[n for n, _ in NEW_COLOURS])
def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene(name, new):
    path = SCENES / name
    text = path.read_text()
    assert_evaluate_is_rerender(lambda: _parse(text, path, 80, 60), new)


REWRITTEN = NEW_COLOURS[:3] + NEW_COLOURS[-3:]  # filter, rgbt/rgbft, refraction, fogs, reflection


@pytest.mark.povray
@pytest.mark.parametrize("name,new", REWRITTEN, ids=[n for n, _ in REWRITTEN])
def test_evaluate_at_new_colours_matches_povray_of_the_rewritten_scene(name, new):
    """The rewrite keeps filter and transmit (``rgbf``, ``rgbft``): POV-Ray's picture of
    the rewritten scene is the predicted one."""
    path = SCENES / name
    text = path.read_text()
    scene = _parse(text, path)
    expressions = render(scene)
    rewritten = ddrlang.rewrite(text, scene, {k: np.array(v) for k, v in new.items()})
    written = _parse(rewritten, path)
    for colour in new:
        assert written.colors[colour].filter_transmit == scene.colors[colour].filter_transmit
    predicted = expressions.evaluate(written.symbol_values()[expressions.symbol_ids])
    bad = _disagreeing(predicted, render_povray(rewritten, WIDTH, HEIGHT).image)
    assert bad.mean() <= 0.001, f"{int(bad.sum())} pixels differ"


def test_a_pixel_through_glass_is_a_polynomial_in_its_filter_colour():
    """The floor seen through a filtering ball twice (in and out): Tint squared."""
    text = (SCENES / "filter.pov").read_text()
    expressions = render(_parse(text, SCENES / "filter.pov", 40, 30))
    tint = [s.name for s in expressions.symbols].index("Tint")
    degrees = expressions.monomial_exponents()[:, tint]
    assert degrees.max() >= 2


@pytest.mark.parametrize("change", [
    "global_settings { max_trace_level 6 }",
    "global_settings { adc_bailout 0.003922 }",  # the default,
])
def test_the_trace_limits_scene_depends_on_its_limits(change):
    """trace_limits.pov's limits cut rays (each picture equals POV-Ray's, above)."""
    path = SCENES / "trace_limits.pov"
    text = path.read_text()
    image = render(_parse(text, path, 80, 60)).evaluate()
    changed = render(_parse(text + change + "\n", path, 80, 60)).evaluate()
    assert np.abs(changed - image).max() > 0.02


def test_opaque_scenes_trace_no_transmitted_or_shadow_crossing_rays():
    stats: dict = {}
    render(ddrlang.load(str(ROOT / "tests" / "scenes" / "reflection_color.ddr"), 40, 30),
           stats=stats)
    assert "transmitted_rays" not in stats and "shadow_crossings" not in stats


@pytest.mark.parametrize("pigment,message", [
    ("C red 1", "ddrc sets 'red' only in a colour literal"),
])
def test_components_of_a_colour_expression_are_refused_where_ddrc_cannot_set_them(pigment,
                                                                                  message):
    with pytest.raises(ddrlang.DdrError, match=message) as info:
        ddrlang.parse(f"#declare C = rgb 0.5;\nsphere {{ 0, 1 pigment {{ {pigment} }} }}")
    assert info.value.line == 2


@pytest.mark.parametrize("interior,message", [
    ("ior -1", "ior must not be negative"),
    ("C", "not an interior"),
])
def test_bad_interiors_are_located_errors(interior, message):
    with pytest.raises(ddrlang.DdrError, match=message) as info:
        ddrlang.parse(f"#declare C = rgb 0.5;\nsphere {{ 0, 1 interior {{ {interior} }} }}")
    assert info.value.line == 2


def test_fog_does_not_reach_inside_an_object_that_is_not_hollow():
    path = SCENES / "fog.pov"
    text = path.read_text()
    image = render(_parse(text, path, 80, 60)).evaluate()
    hollow = text.replace("sphere { <1.4, 1.2, 2>, 1.2 pigment", "sphere { <1.4, 1.2, 2>, 1.2 "
                          "hollow pigment")
    assert np.abs(render(_parse(hollow, path, 80, 60)).evaluate() - image).max() > 0.02


def test_fog_turbulence_thins_the_fog():
    """The turbulence changes the picture (a case that matched without it would prove
    nothing), and its items are read as POV-Ray stores them."""
    path = SCENES / "fog_turbulence.pov"
    scene = _parse(path.read_text(), path, 80, 60)
    first, ground = scene.fogs
    assert (list(first.turbulence), first.octaves, first.omega, first.lambda_,
            first.turb_depth) == ([0.5, 1.0, 2.0], 4, 0.6, 2.5, float(np.float32(0.8)))
    assert list(ground.turbulence) == [1.5, 1.5, 1.5] and ground.turb_depth == 0.5
    plain = _parse(path.read_text(), path, 80, 60)
    plain.fogs = [replace(fog, turbulence=None) for fog in plain.fogs]
    changed = np.abs(render(scene).evaluate() - render(plain).evaluate()).sum(axis=2) > 0.01
    assert changed.mean() > 0.2


def test_a_fog_colour_may_be_a_declared_name():
    scene = ddrlang.parse("#declare Mist = rgb <0.5, 0.6, 0.7>;\nfog { Mist distance 9 }")
    assert scene.fogs[0].color.terms == ((1.0, scene.colors["Mist"].id),)
    assert "fog" in scene.colors["Mist"].roles


@pytest.mark.parametrize("fog,message", [
    ("fog_type 2 distance 3", "needs a fog_alt other than 0"),
    ("distance 3 up 0", "up vector has zero length"),
])
def test_bad_fogs_are_located_errors(fog, message):
    with pytest.raises(ddrlang.DdrError, match=message) as info:
        ddrlang.parse(f"sphere {{ 0, 1 }}\nfog {{ {fog} }}")
    assert info.value.line == 2
