"""Finish items of issue 21: ``conserve_energy`` (what passes through a surface is
less by its reflection there, POV-Ray's ComputeLightedTexture) and ``irid`` (thin-film
interference, ComputeIridColour) against POV-Ray's pictures at 160x120."""
from __future__ import annotations

import pytest

import ddrlang
from ddrlang.errors import DdrError
from renderer import render
from renderer.drawable import undrawn
from renderer.povray import disagreeing, render_povray
from rerender import assert_evaluate_is_rerender

WIDTH, HEIGHT = 160, 120

HEADER = """#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 8 }
camera { location <0, 1.4, -4.5> look_at <0, 0.5, 0> angle 45 }
light_source { <3, 6, -4> rgb 1 }
#declare A = rgb <0.9, 0.3, 0.1>;
#declare B = rgb <0.1, 0.4, 0.9>;
#declare Glass = rgbf <0.85, 0.95, 1, 0.9>;
#declare Mirror = rgb <0.5, 0.2, 0.1>;
plane { y, -0.5 pigment { checker A, B scale 0.5 } }
plane { z, 3 pigment { checker B, A } }
"""


def scene(finish: str, pigment: str = "Glass", interior: str = "interior { ior 1.5 }",
          shape: str = "sphere { <0, 0.5, 0>, 1") -> str:
    return HEADER + f"{shape} pigment {{ {pigment} }} finish {{ {finish} }} {interior} }}\n"


CONSERVED: dict[str, str] = {
    "glass": scene("specular 0.7 roughness 0.001 ambient 0 diffuse 0 "
                   "reflection { 0.2, 1.0 } conserve_energy"),
    "plain_reflection_transmit": scene("reflection 0.4 conserve_energy",
                                       pigment="rgbt <0.9, 0.8, 0.7, 0.8>", interior=""),
    "falloff": scene("reflection { 0.1, 0.8 falloff 2 } phong 0.4 conserve_energy",
                     shape="box { <-0.8, -0.4, -0.8>, <0.8, 1.2, 0.8> rotate y*30"),
    "patterned_filter": scene("reflection { 0.05, 0.6 falloff 3 } conserve_energy",
                              pigment="checker rgbf <1, 0.8, 0.6, 0.9>, rgbf <0.6, 0.9, 1, 0.7> "
                                      "scale 0.4"),
    # glass.inc's F_Glass5: a Fresnel reflection inside the ball is its MIN
    "fresnel_glass": scene("specular 0.7 roughness 0.001 ambient 0 diffuse 0 "
                           "reflection { 0.2, 1.0 fresnel on } conserve_energy"),
    # a colour reflection: each channel keeps its own 1 - R
    "colour_reflection": scene("reflection Mirror conserve_energy"),
    "colour_fresnel": scene("ambient 0 diffuse 0 reflection { Mirror, rgb <0.2, 0.9, 0.4> "
                            "fresnel on } conserve_energy"),
    # metallic: the reflection takes the pigment's colour, so 1 - R does too
    "metallic": scene("ambient 0 diffuse 0.2 reflection { 0.6 metallic } conserve_energy",
                      pigment="rgbf <0.9, 0.5, 0.2, 0.8>"),
    "metallic_pattern": scene("reflection { 0.1, 0.7 metallic 0.8 } conserve_energy",
                              pigment="checker rgbf <1, 0.8, 0.6, 0.9>, rgbt <0.2, 0.9, 1, 0.7> "
                                      "scale 0.4"),
}


#: Fresnel reflections on glass balls, seen from outside and from inside the glass,
#: at several trace levels
FRESNEL: dict[str, str] = {
    f"min_{low}_level_{level}": scene(f"ambient 0 diffuse 0 reflection {{ {low}, 1.0 fresnel on }}")
    .replace("max_trace_level 8", f"max_trace_level {level}")
    for low in ("0.0", "0.2") for level in (3, 5, 8)
}
FRESNEL["nested"] = scene("ambient 0 diffuse 0 reflection { 0.1, 1.0 fresnel on }",
                          interior="interior { ior 1.5 }") + (
    "sphere { <0, 0.5, 0>, 0.5 pigment { rgbf <1, 0.9, 0.8, 0.9> } "
    "finish { reflection { 0.0, 1.0 fresnel on } } interior { ior 1.33 } }\n")


@pytest.mark.povray
@pytest.mark.parametrize("case", list(FRESNEL))
def test_fresnel_reflection_matches_povray(case):
    _assert_matches_povray(FRESNEL[case])


def _assert_matches_povray(text: str) -> None:
    image = render(ddrlang.parse(text, "finish.pov", WIDTH, HEIGHT)).evaluate()
    bad = disagreeing(image, render_povray(text, WIDTH, HEIGHT).image)
    assert bad.sum() <= 0.001 * WIDTH * HEIGHT, f"{bad.sum()} pixels differ from povray"


@pytest.mark.povray
@pytest.mark.parametrize("case", list(CONSERVED))
def test_conserve_energy_matches_povray(case):
    _assert_matches_povray(CONSERVED[case])


@pytest.mark.parametrize("case", list(CONSERVED))
def test_conserve_energy_changes_the_picture(case):
    """Each case differs from the same scene without conserve_energy on 5% of its pixels."""
    text = CONSERVED[case]
    kept = render(ddrlang.parse(text, "finish.pov", 80, 60)).evaluate()
    plain = render(ddrlang.parse(text.replace(" conserve_energy", ""), "finish.pov", 80,
                                 60)).evaluate()
    assert disagreeing(kept, plain).mean() > 0.05


FRESNEL_GLASS = CONSERVED["fresnel_glass"]


RERENDERED = ["fresnel_glass", "patterned_filter", "colour_reflection", "colour_fresnel",
              "metallic", "metallic_pattern"]


@pytest.mark.parametrize("case", RERENDERED)
def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene(case):
    assert_evaluate_is_rerender(lambda: ddrlang.parse(CONSERVED[case], "finish.pov", 80, 60),
                                {"A": [0.2, 0.9, 0.5], "B": [0.95, 0.9, 0.1],
                                 "Mirror": [0.3, 0.5, 0.1]})


def test_conserve_energy_lessens_fresnel_glass_by_its_reflection():
    """Through Fresnel glass, conserve_energy darkens what the ball lets through."""
    kept = render(ddrlang.parse(FRESNEL_GLASS, "finish.pov", 80, 60)).evaluate()
    plain = render(ddrlang.parse(FRESNEL_GLASS.replace(" conserve_energy", ""), "finish.pov",
                                 80, 60)).evaluate()
    assert (kept <= plain + 1e-12).all() and disagreeing(kept, plain).mean() > 0.05


def test_conserve_energy_in_a_layered_texture_is_not_drawn_yet():
    text = HEADER + ("sphere { 0, 1 texture { pigment { rgbf <1, 1, 1, 0.8> } } texture { "
                     "pigment { rgbt <0.2, 0.3, 0.4, 0.7> } finish { reflection 0.3 "
                     "conserve_energy } } }")
    names = [f.name for f in undrawn(ddrlang.parse(text, "finish.pov", 8, 6))]
    assert names == ["'conserve_energy' in a layered texture"]


def irid_scene(irid: str, pigment: str = "A", settings: str = "", extra: str = "") -> str:
    return f"""#version 3.7;
global_settings {{ assumed_gamma 1.0 {settings} }}
camera {{ location <0, 1.4, -4.5> look_at <0, 0.5, 0> angle 45 }}
light_source {{ <3, 6, -4> rgb 1 }}
light_source {{ <-4, 2, -3> rgb <0.4, 0.5, 0.6> }}
#declare A = rgb <0.9, 0.8, 0.7>;
#declare B = rgb <0.2, 0.4, 0.9>;
plane {{ y, -0.5 pigment {{ checker A, B }} }}
sphere {{ <0, 0.5, 0>, 1 pigment {{ {pigment} }}
         finish {{ phong 0.6 specular 0.4 irid {{ {irid} }} }} }}
{extra}
"""


IRIDESCENT: dict[str, str] = {
    "amount": irid_scene("0.5"),
    "thickness": irid_scene("0.6 thickness 0.7"),
    "turbulence": irid_scene("0.5 thickness 0.5 turbulence 0.75"),
    "turbulence_generator_3": irid_scene("0.5 thickness 2 turbulence 0.5",
                                         settings="noise_generator 3"),
    "wavelengths": irid_scene("0.7 thickness 0.3", settings="irid_wavelength rgb <0.25, 0.18, 0.14>"),
    "patterned_pigment": irid_scene("0.5 thickness 0.4", pigment="checker A, B scale 0.3"),
    "shadow_through_glass": irid_scene("0.5 thickness 0.8", extra=(
        "box { <-0.6, 2, -1.6>, <1.6, 2.1, 0.6> pigment { rgbf <0.9, 0.6, 0.3, 0.8> } }")),
}


@pytest.mark.povray
@pytest.mark.parametrize("case", list(IRIDESCENT))
def test_irid_matches_povray(case):
    _assert_matches_povray(IRIDESCENT[case])


@pytest.mark.parametrize("case", ["amount", "turbulence", "wavelengths"])
def test_irid_changes_the_picture(case):
    """Each case differs from the same scene without irid on 5% of its pixels."""
    text = IRIDESCENT[case]
    start = text.index(" irid {")
    plain_text = text[:start] + text[text.index("}", start) + 1:]
    tinted = render(ddrlang.parse(text, "finish.pov", 80, 60)).evaluate()
    plain = render(ddrlang.parse(plain_text, "finish.pov", 80, 60)).evaluate()
    assert disagreeing(tinted, plain).mean() > 0.05


@pytest.mark.parametrize("case", ["turbulence", "patterned_pigment", "shadow_through_glass"])
def test_irid_evaluate_at_new_colours_equals_a_render_of_the_changed_scene(case):
    assert_evaluate_is_rerender(lambda: ddrlang.parse(IRIDESCENT[case], "finish.pov", 80, 60),
                                {"A": [0.2, 0.9, 0.5], "B": [0.95, 0.9, 0.1]})


def test_irid_under_an_area_light_is_not_drawn_yet():
    text = irid_scene("0.5", extra="light_source { <0, 5, -5> rgb 1 area_light x, y, 2, 2 }")
    names = [f.name for f in undrawn(ddrlang.parse(text, "finish.pov", 8, 6))]
    assert names == ["'irid' under an area light"]


def test_a_bad_irid_is_an_error_at_its_place():
    with pytest.raises(DdrError, match="not an item of irid") as caught:
        ddrlang.parse(irid_scene("0.5 thickness 1 octaves 2"), "finish.pov", 8, 6)
    assert caught.value.line == 10


def diffuse_scene(finish: str) -> str:
    """A sheet lit from behind by one light and from the front by another, a ball
    beside it (POV-Ray's backside illumination is for thin things: leaves, paper)."""
    return f"""#version 3.7;
global_settings {{ assumed_gamma 1.0 }}
camera {{ location <0, 1, -4.5> look_at <0, 0.5, 0> angle 45 }}
light_source {{ <2, 4, 6> rgb 1 }}
light_source {{ <-4, 3, -5> rgb <0.5, 0.45, 0.4> }}
#declare A = rgb <0.9, 0.6, 0.2>;
#declare B = rgb <0.2, 0.5, 0.9>;
plane {{ y, -0.5 pigment {{ B }} }}
disc {{ <-0.6, 0.6, 0>, <0, 0, 1>, 0.9 rotate y*20
       pigment {{ A }} finish {{ {finish} }} }}
sphere {{ <1.0, 0.3, -0.4>, 0.6 pigment {{ A }} finish {{ {finish} }} }}
"""


DIFFUSE: dict[str, str] = {
    "back": diffuse_scene("diffuse 0.6, 0.4"),
    "back_with_highlights": diffuse_scene("diffuse 0.5, 0.3 phong 0.6 specular 0.4 brilliance 2"),
    "diffuse_albedo": diffuse_scene("diffuse albedo 0.5, 0.3 brilliance 3"),
    "phong_albedo": diffuse_scene("phong albedo 0.4 phong_size 20"),
    "specular_albedo": diffuse_scene("specular albedo 0.5 roughness 0.02"),
}


@pytest.mark.povray
@pytest.mark.parametrize("case", list(DIFFUSE))
def test_diffuse_back_and_albedo_match_povray(case):
    _assert_matches_povray(DIFFUSE[case])


@pytest.mark.parametrize("finish, plain", [
    ("diffuse 0.6, 0.4", "diffuse 0.6"),
    ("diffuse albedo 0.5, 0.3 brilliance 3", "diffuse 0.5, 0.3 brilliance 3"),
    ("phong albedo 0.4 phong_size 20", "phong 0.4 phong_size 20"),
    ("specular albedo 0.5 roughness 0.02", "specular 0.5 roughness 0.02"),
])
def test_a_back_value_or_an_albedo_changes_the_picture(finish, plain):
    """Each differs from the same scene without it on 2% of its pixels."""
    drawn = render(ddrlang.parse(diffuse_scene(finish), "finish.pov", 80, 60)).evaluate()
    without = render(ddrlang.parse(diffuse_scene(plain), "finish.pov", 80, 60)).evaluate()
    assert disagreeing(drawn, without).mean() > 0.02


def test_diffuse_back_evaluate_at_new_colours_equals_a_render_of_the_changed_scene():
    assert_evaluate_is_rerender(lambda: ddrlang.parse(DIFFUSE["back_with_highlights"],
                                                      "finish.pov", 80, 60),
                                {"A": [0.2, 0.9, 0.5], "B": [0.95, 0.9, 0.1]})


def test_an_albedo_scales_by_the_blocks_final_exponent():
    """POV-Ray scales an albedo at the end of its finish block: by the brilliance
    given after it, and not again in a finish built on a declared one."""
    text = ("#declare F = finish { diffuse albedo 0.5 brilliance 3 }\n"
            "sphere { 0, 1 finish { F brilliance 1 } }\n")
    finish = ddrlang.parse(text, "finish.pov", 8, 6).objects[0].texture.finish
    assert (finish.diffuse, finish.brilliance) == (1.0, 1.0)
