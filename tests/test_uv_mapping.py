"""``uv_mapping`` in pigments against POV-Ray 3.7 (docs/textures.md, "uv_mapping").

``pigment { uv_mapping PATTERN ... }`` evaluates its pattern, with the transforms
written after it, at ``<u, v, 0>``: the hit's uv coordinates on its object (POV-Ray's
ComputeUVMapped and each shape's UVCoord), not at the hit point.  A sphere's are its
longitude and latitude, a box's its faces unfolded as a cross, a torus's its two
angles, a mesh's the ``uv_vectors`` of its corners (``uv_indices``, or one per
vertex) interpolated, and another shape's the world x and y (ObjectBase::UVCoord);
the object's transforms move the uv coordinates with the shape.  Every case is a
small scene whose colours include the declared variables A, B and C: the symbolic
render at the scene's colours must equal ``povray +FE -A`` at 160x120 on at least
99.9% of the pixels (2e-3 relative + 1e-4 absolute), and ``evaluate()`` at changed
colours a render of the changed scene to 1e-9.
"""
from __future__ import annotations

import pytest
from ball_and_slab import case_tests

from ddrlang.errors import DdrError
from renderer.drawable import undrawn

HEADER = """#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0.4, 2.2, -6> look_at <0, 0.6, 0> angle 48 }
light_source { <4, 8, -5> rgb <1.2, 1.1, 1.0> }
light_source { <-6, 3, -3> rgb 0.4 }
#declare A = rgb <0.9, 0.35, 0.1>;
#declare B = rgb <0.2, 0.4, 0.9>;
#declare C = rgb <0.3, 0.8, 0.4>;
#declare Checks = pigment { uv_mapping checker A, B scale <0.125, 0.1, 1> }
#declare Rings = pigment { uv_mapping spiral2 8 color_map { [0.5 A] [0.5 C] } scale 0.8 }
plane { y, -0.6 pigment { rgb 0.7 } }
"""

#: A pyramid of six triangles on a square, its apex and corners' uv vectors listed.
_PYRAMID = """mesh2 {
  vertex_vectors { 5, <-1, 0, -1>, <1, 0, -1>, <1, 0, 1>, <-1, 0, 1>, <0, 1.4, 0> }
  %s
  face_indices { 4, <0, 1, 4>, <1, 2, 4>, <2, 3, 4>, <3, 0, 4> }
  %s
}"""

CASES: dict[str, tuple[str, dict]] = {
    # a sphere's longitude and latitude, moved with it; an ellipsoid's in its own space
    "sphere": (HEADER + """
sphere { <0, 0, 0>, 1 pigment { Checks } rotate <30, 40, 0> scale 0.9 translate <-1.3, 0.6, 0> }
sphere { <0.5, 0, 0>, 0.8 pigment { Rings } scale <1.2, 0.8, 1> rotate z*20
         translate <0.8, 0.5, 0.3> }
""", {"A": [0.2, 0.3, 0.9], "B": [0.9, 0.9, 0.2]}),
    # a box's faces as a cross, scaled and turned; a torus's two angles
    "box_and_torus": (HEADER + """
box { <-1, -0.5, -0.7>, <0.6, 0.8, 0.9> pigment { uv_mapping checker A, B scale 0.05 }
      rotate <15, -35, 0> translate <-1.2, 0.2, 0> }
torus { 0.8, 0.3 pigment { uv_mapping gradient x color_map { [0 A] [0.5 C] [1 A] }
        frequency 3 } rotate x*-50 translate <1.2, 0.4, 0> }
""", {"A": [0.1, 0.9, 0.3], "C": [0.9, 0.2, 0.6]}),
    # uv vectors by uv_indices, one per vertex, or one for all; moved with the mesh
    "mesh2": (HEADER + _PYRAMID % (
        "uv_vectors { 3, <0, 0>, <1, 1>, <1, -1> }",
        "uv_indices { 4, <0, 1, 2>, <0, 1, 2>, <2, 1, 0>, <0, 2, 1> } pigment { Rings } "
        "rotate y*25 translate x*-1.3") + _PYRAMID % (
        "uv_vectors { 5, <0, 0>, <1, 0>, <1, 1>, <0, 1>, <0.5, 0.5> }",
        "pigment { Checks } scale 0.8 rotate y*-30 translate <1.1, 0, 0.2>") + """
mesh2 { vertex_vectors { 3, <-3, -0.5, 2>, <3, -0.5, 2>, <0, 2.5, 2> } uv_vectors { 1, <0.3, 0.6> }
  face_indices { 1, <0, 1, 2> } pigment { uv_mapping gradient x color_map { [0 B] [1 C] } } }
""", {"A": [0.5, 0.9, 0.9], "C": [0.9, 0.2, 0.6]}),
    # the world x and y on a plane, a triangle, a cylinder and a cone (ObjectBase::UVCoord:
    # POV-Ray 3.7's cone and cylinder have none of their own)
    "plane_and_triangle": (HEADER + """
plane { z, 2 pigment { uv_mapping checker A, C scale 0.5 } }
cylinder { <1, -0.5, 0>, <1, 1.2, 0>, 0.6 pigment { uv_mapping checker A, B scale 0.1 }
           rotate z*-15 }
cone { <2.2, -0.5, -0.5>, 0.5, <2.2, 1, -0.5>, 0.1 pigment { uv_mapping gradient x
       color_map { [0 C] [1 B] } scale 0.3 } }
triangle { <-2, -0.5, 0>, <0, -0.5, -1>, <-1, 1.5, 0> pigment { uv_mapping radial
           frequency 4 color_map { [0 B] [1 A] } } }
""", {"A": [0.2, 0.3, 0.9], "C": [0.9, 0.9, 0.2]}),
    # uv_mapped pigments inside a pigment_map and in the textures of a texture pattern
    "nested": (HEADER + """
sphere { <-1.2, 0.5, 0>, 1 pigment { gradient y pigment_map { [0.3 Checks] [0.7 color C] } } }
sphere { <1.2, 0.5, 0>, 1 texture { checker texture { pigment { Rings } finish { phong 0.8 } }
         texture { pigment { B } } scale 0.4 } rotate y*30 }
""", {"A": [0.9, 0.9, 0.2], "B": [0.1, 0.5, 0.2], "C": [0.2, 0.1, 0.8]}),
    # texture { uv_mapping ... }: its transforms move the uv pattern; an object's
    # uv_mapping maps the textures given after it, layered ones too, whatever moves it
    "texture_and_object": (HEADER + """
#declare Pyramid = """ + _PYRAMID % ("uv_vectors { 5, <0, 0>, <1, 0>, <1, 1>, <0, 1>, <0.5, 0.5> }",
                                     "") + """
sphere { 0, 1 texture { uv_mapping pigment { checker A, C } finish { phong 0.7 }
         scale <0.1, 0.2, 1> rotate z*10 } translate <-1.3, 0.5, 0> }
object { Pyramid uv_mapping texture { pigment { radial frequency 8 color_map { [0 B] [1 A] }
         translate <0.5, 0, 0.5> } } texture { pigment { gradient y color_map { [0 rgbt 1]
         [0.4 rgbt 1] [0.5 C] [0.6 rgbt 1] } scale 0.5 } } rotate y*30 translate x*1.1 }
""", {"A": [0.2, 0.9, 0.9], "B": [0.8, 0.3, 0.1], "C": [0.3, 0.3, 0.3]}),
    # a mesh's triangles' uv_vectors (0 without them)
    "mesh_triangles": (HEADER + """
mesh { triangle { <-2, -0.5, 0>, <2, -0.5, 0>, <0, 2, 0.5> uv_vectors <0, 0>, <1, 0>, <0.5, 1> }
  smooth_triangle { <-2, -0.5, 0>, <-0.5, 0, -1>, <0, 2, 0.5>, <0, 0.2, -1>, <-1.5, 1.5, -1>,
    <-1, 0, -1> uv_vectors <0, 0>, <0.7, 1>, <0.2, 0.9> }
  triangle { <2, -0.5, 0>, <0, 2, 0.5>, <2, 2, -1> }
  pigment { Checks } rotate y*-15 }
""", {"A": [0.5, 0.9, 0.9], "B": [0.9, 0.2, 0.6]}),
}

_parse, test_case_matches_povray, test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene = \
    case_tests(CASES, "uv_mapping.pov")


@pytest.mark.parametrize("shape", [
    "sor { 4, <0, 0>, <1, 0>, <1, 1>, <0, 1>", "lathe { linear_spline 4, <0, 0>, <1, 0>, <1, 1>, <0, 1>",
])
def test_uv_mapping_on_a_shape_without_its_uv_is_named(shape):
    names = [f.name for f in undrawn(_parse(HEADER + shape + " pigment { Checks } }\n"))]
    assert f"uv_mapping on the object '{shape.split()[0]}'" in names


def test_uv_mapping_after_a_texture_is_an_error():
    with pytest.raises(DdrError, match="uv_mapping must be specified before texture") as err:
        _parse(HEADER + "sphere { 0, 1 pigment { A } uv_mapping }\n")
    assert (err.value.line, err.value.column) == (12, 29)


@pytest.mark.parametrize("texture, feature", [
    ("texture { uv_mapping pigment { Checks } normal { bumps } }",
     "a normal in a uv_mapped texture"),
    ("texture { uv_mapping checker texture { pigment { A } } texture { pigment { B } } }",
     "a uv_mapped texture pattern"),
])
def test_what_a_uv_mapped_texture_has_that_is_not_drawn_is_named(texture, feature):
    names = [f.name for f in undrawn(_parse(HEADER + f"sphere {{ 0, 1 {texture} }}\n"))]
    assert feature in names


@pytest.mark.parametrize("text, feature", [
    ("sky_sphere { pigment { Rings } }", "uv_mapping in a sky_sphere"),
    ("#declare F = function { pigment { Checks } }\n"
     "isosurface { function { F(x, y, z).red - 0.5 } }", "a function of a uv_mapped pigment"),
])
def test_uv_mapping_where_there_is_no_surface_is_named(text, feature):
    """A sky and a function have no uv coordinates to give a uv_mapped pigment."""
    names = [f.name for f in undrawn(_parse(HEADER + text + "\n"))]
    assert feature in names
