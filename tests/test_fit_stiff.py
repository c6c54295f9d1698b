"""Stiff and extreme fitting problems: each states its expected status, and nothing
non-finite may appear in the values, the history or the message."""
from __future__ import annotations

import numpy as np
import pytest

from fit_cases import build, colour, ramp
from solver import FitStatus, fit
from solver.devices import get
from test_fit import finite_everywhere

W, H = 40, 30
N = W * H
PIXELS = np.arange(N)
HALF = N // 2


def bright_and_dim_lights():
    """A light 2000x brighter than another, on the same surfaces."""
    colours = [colour("Sun", 2000.0, "light"), colour("Candle", 1.0, "light"),
               colour("Wall", (0.8, 0.3, 0.2))]
    return build(colours, [(PIXELS, [(("Sun", "Wall"), ramp(N, 1e-4, 8e-4)),
                                     (("Candle", "Wall"), ramp(N, 0.1, 0.9))])], W, H)


def reflectances_from_1e_6_to_1():
    colours = [colour("Lamp", 1.5, "light"), colour("Soot", 1e-6), colour("Ink", 1e-3),
               colour("Snow", 1.0)]
    third = N // 3
    return build(colours, [
        (PIXELS[:third], [(("Lamp", "Soot"), ramp(third, 0.2, 0.9))]),
        (PIXELS[third:2 * third], [(("Lamp", "Ink"), ramp(third, 0.2, 0.9))]),
        (PIXELS[2 * third:], [(("Lamp", "Snow"), ramp(N - 2 * third, 0.2, 0.9)),
                              (("Lamp", "Snow", "Ink"), 0.3)])], W, H)


def two_lights_always_together():
    """Two lights with the same geometry: only their sum is seen (rank deficiency)."""
    colours = [colour("Key", (1.2, 1.0, 0.9), "light"), colour("Twin", (1.2, 1.0, 0.9), "light"),
               colour("Ball", (0.9, 0.2, 0.6))]
    shading = ramp(N, 0.1, 0.8)
    return build(colours, [(PIXELS, [(("Key", "Ball"), shading), (("Twin", "Ball"), shading)])], W, H)


def one_pixel_among_a_million():
    """1000 x 1000 pixels; the variable Spot reaches only one of them."""
    width = height = 1000
    everyone = np.arange(width * height)
    colours = [colour("Spot", (1.4, 0.1, 0.1), "emission"),
               colour("grey", 0.4, "pigment", declared=False)]
    return build(colours, [(everyone[1:], [(("grey",), 1.0)]),
                           (everyone[:1], [(("Spot",), 1.0)])], width, height)


def pinned_at_bounds():
    """Reflectances already at 0 and 1: only the light can take the excess away."""
    colours = [colour("Lamp", 1.6, "light"), colour("Red", (1.0, 0.0, 0.0)),
               colour("White", 1.0)]
    return build(colours, [(PIXELS[:HALF], [(("Lamp", "Red"), ramp(HALF, 0.3, 1.0))]),
                           (PIXELS[HALF:], [(("Lamp", "White"), ramp(N - HALF, 0.3, 1.0))])], W, H)


def already_in_gamut():
    colours = [colour("Lamp", 0.8, "light"), colour("Clay", (0.5, 0.4, 0.3))]
    return build(colours, [(PIXELS, [(("Lamp", "Clay"), ramp(N, 0.2, 0.9))])], W, H)


def every_pixel_out():
    colours = [colour("Lamp", 3.0, "light"), colour("Paint", (0.9, 0.8, 0.7))]
    return build(colours, [(PIXELS, [(("Lamp", "Paint"), ramp(N, 0.6, 1.0))])], W, H)


def only_locked_colours_reach_the_offenders():
    colours = [colour("Neon", (1.5, 0.05, 0.05), "emission", locked=True),
               colour("Lamp", 0.8, "light"), colour("Wall", 0.5)]
    return build(colours, [(PIXELS[:HALF], [(("Neon",), 1.0)]),
                           (PIXELS[HALF:], [(("Lamp", "Wall"), ramp(N - HALF, 0.2, 0.9))])], W, H)


def locked_offenders_beside_fixable_ones():
    """Half the picture out because of a locked colour, half because of a variable."""
    colours = [colour("Neon", (1.5, 0.05, 0.05), "emission", locked=True),
               colour("Lamp", 1.8, "light"), colour("Wall", 0.7)]
    return build(colours, [(PIXELS[:HALF], [(("Neon",), 1.0)]),
                           (PIXELS[HALF:], [(("Lamp", "Wall"), ramp(N - HALF, 0.2, 0.9))])], W, H)


def nothing_may_move():
    colours = [colour("Lamp", 2.0, "light", locked=True), colour("Wall", 0.7, locked=True)]
    return build(colours, [(PIXELS, [(("Lamp", "Wall"), ramp(N, 0.2, 0.9))])], W, H)


CASES = [
    # (builder, device, expected status)
    (bright_and_dim_lights, "srgb", FitStatus.CONVERGED),
    (bright_and_dim_lights, "printer", FitStatus.CONVERGED),
    (reflectances_from_1e_6_to_1, "srgb", FitStatus.CONVERGED),
    (reflectances_from_1e_6_to_1, "printer", FitStatus.CONVERGED),
    (two_lights_always_together, "srgb", FitStatus.CONVERGED),
    (two_lights_always_together, "printer", FitStatus.CONVERGED),
    (one_pixel_among_a_million, "srgb", FitStatus.CONVERGED),
    (pinned_at_bounds, "srgb", FitStatus.CONVERGED),
    (pinned_at_bounds, "printer", FitStatus.CONVERGED),
    (already_in_gamut, "srgb", FitStatus.CONVERGED),
    (every_pixel_out, "srgb", FitStatus.CONVERGED),
    (every_pixel_out, "printer", FitStatus.CONVERGED),
    (only_locked_colours_reach_the_offenders, "srgb", FitStatus.INFEASIBLE),
    (only_locked_colours_reach_the_offenders, "printer", FitStatus.INFEASIBLE),
    (locked_offenders_beside_fixable_ones, "printer", FitStatus.INFEASIBLE),
    (nothing_may_move, "srgb", FitStatus.INFEASIBLE),
]


@pytest.fixture(scope="module")
def problems():
    return {}


def case_id(case):
    return f"{case[0].__name__}-{case[1]}"


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_stiff_case_ends_with_its_expected_status_and_finite_numbers(case, problems):
    builder, device_name, expected = case
    if builder not in problems:
        problems[builder] = builder()
    expressions, scene = problems[builder]
    result = fit(expressions, get(device_name))
    assert result.status == expected, result.message
    assert finite_everywhere(result)
    assert result.iterations <= 15
    for name, value in result.colors.items():
        lower, upper = scene.colors[name].bounds()
        assert np.all(value >= lower) and np.all(value <= upper), name


def test_already_in_gamut_takes_no_iteration_and_changes_nothing():
    expressions, scene = already_in_gamut()
    result = fit(expressions, get("srgb"))
    assert result.iterations == 0
    assert np.array_equal(result.values, expressions.values)


def test_rank_deficient_lights_share_the_change_equally():
    expressions, scene = two_lights_always_together()
    result = fit(expressions, get("printer"))
    assert np.allclose(result.colors["Key"], result.colors["Twin"], rtol=1e-6)


def test_infeasible_message_names_the_locked_colour_and_the_pixels():
    expressions, scene = only_locked_colours_reach_the_offenders()
    result = fit(expressions, get("srgb"))
    assert "Neon (locked)" in result.message
    assert f"{HALF} out-of-gamut pixels" in result.message
    assert result.iterations <= 1


def test_an_infeasible_scene_still_fixes_the_pixels_the_variables_reach():
    expressions, scene = locked_offenders_beside_fixable_ones()
    device = get("srgb")
    result = fit(expressions, device)
    assert result.status == FitStatus.INFEASIBLE
    de = device.delta_e(device.to_device(expressions.evaluate_flat(result.values)))
    assert de[HALF:].max() <= 0.5 < de[:HALF].min()
    assert "besides them" not in result.message


def test_a_colour_reaching_one_pixel_in_a_million_is_the_one_that_moves():
    expressions, scene = one_pixel_among_a_million()
    device = get("srgb")
    result = fit(expressions, device)
    spot = result.colors["Spot"]
    assert device.delta_e(device.to_device(spot)) <= 0.5
    assert not np.array_equal(spot, scene.colors["Spot"].value)


DEEP_MIRRORS = """
#version 3.7;
global_settings { assumed_gamma 1.0  max_trace_level 20 }
#declare Lamp  = rgb <1.3, 1.3, 1.25>;
#declare Ball  = rgb <0.9, 0.05, 0.8>;
#declare Glass = rgb <0.92, 0.95, 0.97>;
camera { location <0, 1, -3>  look_at <0, 1, 0>  angle 20 }
light_source { <0, 5, -2> color Lamp }
sphere { <0.3, 1, 0>, 0.3  pigment { color Ball } finish { diffuse 0.7 phong 0.5 } }
box { <-99, -99, 1.5>, <99, 99, 1.6>  pigment { color rgb 0.02 } finish { ambient 0 diffuse 0.05 reflection Glass } }
box { <-99, -99, -4.1>, <99, 99, -4>  pigment { color rgb 0.02 } finish { ambient 0 diffuse 0.05 reflection Glass } }
"""


@pytest.mark.parametrize("device_name", ["srgb", "printer"])
def test_deep_mirror_recursion_converges(device_name):
    import ddrlang
    from renderer import render

    scene = ddrlang.parse(DEEP_MIRRORS, width=32, height=24)
    expressions = render(scene)
    glass = list(expressions.symbol_names).index("Glass")
    assert max(m.count(glass) for m in expressions.monomials) >= 10
    result = fit(expressions, get(device_name))
    assert result.status == FitStatus.CONVERGED, result.message
    assert finite_everywhere(result)
