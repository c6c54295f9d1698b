"""A mesh2's ``texture_list`` against POV-Ray 3.7 (docs/objects.md, docs/textures.md).

A face of ``face_indices { N, <a,b,c>, i ... }`` shows texture ``i`` of the list (a
mesh's ``triangle { ... texture { T } }`` its T); one of ``<a,b,c>, i, j, k`` (a
triangle's ``texture_list { A, B, C }``) mixes its corners' textures by POV-Ray's Mesh::Determine_Textures:
each corner weighted by ``1 - Calculate_Smooth_T``, over their sum, every texture
shaded on its own (pigment, finish, reflection) and the results summed, so that a
pixel stays linear in each texture's colours.  A face without an index shows the
mesh's own texture; the list's textures move with the mesh.  Every case is a small
scene whose colours include the declared variables A, B and C: the symbolic render
at the scene's colours must equal ``povray +FE -A`` at 160x120 on at least 99.9% of
the pixels (2e-3 relative + 1e-4 absolute), and ``evaluate()`` at changed colours a
render of the changed scene to 1e-9.
"""
from __future__ import annotations

import numpy as np
import pytest
from ball_and_slab import THREE_TEXTURES, case_tests

import ddrlang
from ddrlang.errors import DdrError
from renderer import render

HEADER = """#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0.3, 2.6, -5.5> look_at <0, 0.5, 0> angle 45 }
light_source { <4, 8, -5> rgb <1.2, 1.1, 1.0> }
light_source { <-6, 3, -3> rgb 0.4 }
""" + THREE_TEXTURES + """plane { y, -1 pigment { checker rgb 0.8, rgb 0.4 } }
"""


def grid_mesh(n: int, textures: str, indices, extra: str = "") -> str:
    """A mesh2 of an ``n`` x ``n`` grid of squares on a bumpy sheet over [-2, 2]^2,
    two triangles each; ``indices(k, a, b, c)`` gives the texture indices written after
    face ``k`` (corners ``a, b, c``), "" for none."""
    side = np.linspace(-2.0, 2.0, n + 1)
    vertices = [(x, 0.3 * np.sin(2.0 * x) * np.cos(1.5 * z), z) for z in side for x in side]
    faces = []
    for row in range(n):
        for col in range(n):
            a = row * (n + 1) + col
            faces += [(a, a + 1, a + n + 2), (a, a + n + 2, a + n + 1)]
    vertex_text = ", ".join(f"<{x:.6g}, {y:.6g}, {z:.6g}>" for x, y, z in vertices)
    face_text = ", ".join(f"<{a}, {b}, {c}>{indices(k, a, b, c)}"
                          for k, (a, b, c) in enumerate(faces))
    return (f"mesh2 {{ vertex_vectors {{ {len(vertices)}, {vertex_text} }}\n"
            f"  {textures}\n  face_indices {{ {len(faces)}, {face_text} }}\n  {extra} }}\n")


def _vertex_textures(k, a, b, c) -> str:
    return "".join(f", {v % 3}" for v in (a, b, c))


CASES: dict[str, tuple[str, dict]] = {
    # each corner its own texture, mixed across the face; the mesh moved as a whole
    "per_vertex": (HEADER + grid_mesh(
        6, "texture_list { 3, texture { TA } texture { TB } texture { TC } }",
        _vertex_textures, "rotate y*20 translate y*0.3"),
        {"A": [0.2, 0.3, 0.9], "B": [0.9, 0.9, 0.2]}),
    # one texture a face; the faces without one show the mesh's own texture
    "per_face_and_own": (HEADER + grid_mesh(
        5, "texture_list { 2, texture { TA } texture { TB scale 2 } }",
        lambda k, a, b, c: "" if k % 5 == 0 else f", {k % 2}",
        "texture { TC } scale 0.8 rotate x*-10"),
        {"A": [0.1, 0.9, 0.3], "C": [0.9, 0.2, 0.6]}),
    # a texture pattern and a layered texture in the list, mixed per corner
    "patterned_textures": (HEADER + grid_mesh(
        4, "texture_list { 4, texture { checker texture { TA } texture { TC } scale 0.5 } "
        "texture { TB } texture { pigment { C } } texture { pigment { gradient x color_map "
        "{ [0 A] [1 rgbt 1] } } } }",
        lambda k, a, b, c: f", {a % 4}, {(b + 1) % 4}, {(c + 2) % 4}", "translate <0.2, 0.2, 0>"),
        {"A": [0.5, 0.9, 0.9], "C": [0.9, 0.2, 0.6]}),
    # mesh { triangle { ... texture { T } } }, texture_list { A, B, C } for the corners
    # of one, and the triangles without either: the mesh's own texture
    "mesh_triangles": (HEADER + """
mesh {
  triangle { <-2, 0, -1>, <0, 0, -1.5>, <-1, 1.5, 0> texture { TA } }
  triangle { <0, 0, -1.5>, <2, 0, -1>, <1, 1.5, 0> texture_list { TA, TB, TC } }
  smooth_triangle { <-1, 1.5, 0>, <0, 1, -0.3>, <0, 0, -1.5>, <0, 1, -1>, <1, 1.5, 0>,
    <0.3, 1, 0> texture_list { TC, TA, TB } }
  triangle { <-1, 1.5, 0>, <1, 1.5, 0>, <0, 1.8, 1.5> }
  texture { pigment { B } }
  rotate y*15 translate y*0.2
}
""", {"A": [0.2, 0.9, 0.9], "B": [0.8, 0.3, 0.1], "C": [0.3, 0.3, 0.3]}),
}

_parse, test_case_matches_povray, test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene = \
    case_tests(CASES, "mesh_textures.pov")

MESH2 = ("mesh2 { vertex_vectors { 3, <0,0,0>, <1,0,0>, <0,1,0> } texture_list { 2, "
         "texture { pigment { rgb 1 } } texture { pigment { rgb 0 } } } ")
BAD = [
    (MESH2 + "face_indices { 1, <0,1,2>, 2 } }", "texture index out of range"),
    (MESH2 + "face_indices { 1, <0,1,2>, 0, 1 } }", "one texture index or three"),
    (MESH2 + "face_indices { 2, <0,1,2>, 0, 1, <0,1,2> } }", "one texture index or three"),
    (MESH2 + "face_indices { 1, <0,1,2>, 0.5 } }", "texture index out of range"),
    ("mesh2 { vertex_vectors { 3, <0,0,0>, <1,0,0>, <0,1,0> } texture_list { 2, "
     "texture { pigment { rgb 1 } } } face_indices { 1, <0,1,2> } }", "says 2 but lists 1"),
]


@pytest.mark.parametrize("text,message", BAD, ids=[b[1] for b in BAD])
def test_bad_texture_lists_are_errors_with_places(text, message):
    with pytest.raises(DdrError, match=message) as raised:
        _parse(HEADER + text)
    assert raised.value.line is not None
