"""Pattern pigments with transparent leaves, and metallic reflection under a pattern,
against POV-Ray 3.7 (docs/textures.md, "Pattern pigments").

POV-Ray blends all five channels of a pattern's colours, so filter ``F`` and transmit
``T`` vary over the surface: the surface shows ``1 - F - T`` of its colour, and what
is behind it comes through ``filCol = F*C + T`` (refracted, in transmitted rays, and
in shadow rays).  Every case is a small scene of a ball and a slab with the pigment
under test in front of a checkered wall and floor; its colours are the declared
variables A (``rgbf``), B and C (``rgbt``) and D (on the wall).  The symbolic render at the scene's
colours must equal ``povray +FE -A`` at 160x120 on at least 99.9% of the pixels
(2e-3 relative + 1e-4 absolute), and ``evaluate()`` at changed colours, transparent
ones among them, must equal a render of the changed scene to 1e-9.  The tree of rays
is fixed at render time (docs/renderer.md): where a pattern's filter fades to nothing,
``|grey(filCol)|`` crosses ``adc_bailout`` at a place that moves with the colours, so
the scenes of that test blend filtering colours only into other transparent ones, and
fade transmit (which no colour changes) into opaque ones.
"""
from __future__ import annotations

from ball_and_slab import ball_and_slab, case_tests, header

HEADER = header("""#declare A = rgbf <0.5, 0.9, 0.6, 0.8>;
#declare B = rgb <0.9, 0.35, 0.1>;
#declare C = rgbt <0.2, 0.4, 0.9, 0.6>;
""")


def scene_text(pigment: str, finish: str = "", interior: str = "", header: str = "") -> str:
    """A ball and a slab with ``pigment`` (and ``finish``, ``interior``)."""
    return ball_and_slab(HEADER + header,
                         f"pigment {{ {pigment} }} finish {{ {finish} }} {interior}")


#: id -> (scene text, colours changed for the evaluate() test)
CASES: dict[str, tuple[str, dict]] = {
    # filter against an opaque colour, refraction and coloured shadows through it
    "checker_filter_refracted": (scene_text("checker A, B scale 0.4", "phong 0.6",
                                            "interior { ior 1.3 }"),
                                 {"A": [0.9, 0.3, 0.4], "B": [0.2, 0.6, 0.9]}),
    # interpolated filter and transmit: rgbf into rgb into rgbt
    "map_filter_transmit": (scene_text("gradient x color_map { [0 A][0.6 C][0.6 B][1 C] } "
                                       "scale 0.8", "specular 0.4"),
                            {"A": [0.2, 0.5, 0.9], "C": [0.9, 0.8, 0.1]}),
    "map_rgbft_literals": (scene_text("bozo color_map { [0.2 rgbft <0.8, 0.3, 0.3, 0.3, 0.4>]"
                                      "[0.5 rgbt <0.1, 0.2, 0.9, 0.5>][0.5 B] } scale 0.5"),
                           {"B": [0.3, 0.8, 0.4]}),
    # the transparent colours of a pigment_map's nested pigments and a pigment list
    "pigment_map": (scene_text("gradient y pigment_map { [0 checker A, C scale 0.3] "
                               "[1 onion color_map { [0 C][1 A] } scale 0.4] } scale 1.5",
                               interior="interior { ior 1.1 fade_distance 1 fade_power 2 }"),
                    {"A": [0.7, 0.7, 0.2], "C": [0.1, 0.9, 0.9]}),
    "transmit_only": (scene_text("marble turbulence 0.5 color_map { [0 C][1 B] }"),
                      {"C": [0.9, 0.2, 0.8]}),
    # textures.inc's clouds: white over a fully transmitting sky
    "textures_inc_clouds": (scene_text("Clouds scale 0.6", header='#include "textures.inc"\n'),
                            {"D": [0.6, 0.1, 0.1]}),
    # metallic reflection tinted by the pattern's colour at the point
    "metallic_reflection": (scene_text("hexagon B, rgb <0.3, 0.8, 0.4>, C scale 0.3",
                                       "reflection { 0.1, 0.7 metallic 0.8 } phong 0.5"),
                            {"B": [0.4, 0.5, 0.9], "C": [0.8, 0.8, 0.2]}),
    "metallic_fresnel": (scene_text("gradient x color_map { [0 rgb 0.3][1 B] }",
                                    "reflection { 0.0, 1.0 fresnel metallic }",
                                    "interior { ior 1.5 }"),
                         {"B": [0.9, 0.5, 0.5]}),
    "metallic_transparent": (scene_text("gradient x color_map { [0 A][1 C] } scale 0.7",
                                        "reflection { 0.1, 0.5 metallic } phong 0.3"),
                             {"A": [0.2, 0.5, 0.9], "C": [0.9, 0.9, 0.3]}),
    # refraction and reflection where the filter fades out: the trace limits cut the
    # rays of total internal reflection that still replace the surface's reflection
    "reflection_refraction_fading": (scene_text("gradient x color_map { [0 A][1 B] }",
                                                "reflection 0.5", "interior { ior 1.5 }"),
                                     {"D": [0.9, 0.8, 0.1]}),
}


(_, test_case_matches_povray,
 test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene) = case_tests(CASES, "pattern_transparency.pov")
