"""``bicubic_patch`` against POV-Ray 3.7 (bezier.cpp's flat pieces).

Each scene is rendered by ``povray +FE -A`` and by ``renderer.render`` at 160x120;
at least 99.9% of the pixels must agree within 2e-3 relative + 1e-4 absolute.  The
scenes stop the halving by flatness and by the steps (u and v apart, type 0 and 1),
draw one piece (no steps), corners where control points coincide (cliche.pov's lid,
whose pieces' normals fall back to POV-Ray's), the syntax before 3.0, and patches in
CSG, which have no inside.
"""
import numpy as np
import pytest
from povray_extents import extents_of, povray_extents_of
from povray_match import assert_matches_povray
from test_csg import HEAD

import ddrlang
from ddrlang import errors
from renderer import render
from renderer.povray import disagreeing
from renderer.shapes.bicubic_patch import pieces, surface_normals
from rerender import assert_evaluate_is_rerender


#: bezier.pov's and primitiv.pov's patch: a saddle of 4 x 4 points.
WAVE = """<0, -1.5, 2>, <1, -1.5, 0>, <2, -1.5, 0>, <3, -1.5, -2>,
    <0, -0.5, 0>, <1, -0.5, 0>, <2, -0.5, 0>, <3, -0.5,  0>,
    <0,  0.5, 0>, <1,  0.5, 0>, <2,  0.5, 0>, <3,  0.5,  0>,
    <0,  1.5, 2>, <1,  1.5, 0>, <2,  1.5, 0>, <3,  1.5, -2>"""
#: cliche.pov's upper lid: its first two rows end in one point, where the tangent
#: along u vanishes and the pieces there have two corners in one place
LID = """<1.000, 0.000, 0>, <1.000, 0.000, 0.553>, <1.039, 0.1, 0.6>, <0.779, 0.1, 0.45>,
    <1.000, 0.553, 0>, <1.000, 0.553, 0.553>, <1.039, 0.1, 0.6>, <0.779, 0.1, 0.45>,
    <0.553, 1.000, 0>, <0.553, 1.000, 0.850>, <0.450, 0.1, 1.2>, <0.450, 0.1, 0.90>,
    <0.000, 1.000, 0>, <0.000, 1.000, 0.850>, <0.000, 0.1, 1.2>, <0.000, 0.1, 0.90>"""

#: name -> the objects of a scene (after HEAD).
SCENES = {
    "flatness": f"""bicubic_patch {{ type 1 flatness 0.01 u_steps 4 v_steps 4, {WAVE}
        pigment {{ rgb <0.9, 0.4, 0.2> }} finish {{ phong 0.6 }} rotate -45*y
        translate <-1, 0.2, 0> }}""",
    "type0_steps_stretched": f"""bicubic_patch {{ type 0 flatness 0 u_steps 2 v_steps 5
        accuracy 0.01 {WAVE} pigment {{ rgb <0.3, 0.8, 0.4> }} finish {{ specular 0.5 }}
        scale <0.8, 0.5, 1.2> rotate <30, 20, 0> translate <-1.2, 0.3, 0> }}""",
    "one_piece": f"""bicubic_patch {{ type 1 uv_vectors <0, 0> <1, 0> <1, 1> <0, 1> {WAVE}
        pigment {{ rgb <0.3, 0.5, 0.9> }} rotate <-20, 30, 0> translate <-1, 0, 0> }}""",
    "degenerate_corners": f"""bicubic_patch {{ type 1 flatness 0 u_steps 5 v_steps 5 {LID}
        pigment {{ rgb <0.9, 0.8, 0.3> }} finish {{ phong 0.8 reflection 0.2 }} scale 1.5
        rotate <-60, 30, 0> }}""",
    "first_syntax": f"""bicubic_patch {{ 1 3 2, {WAVE} pigment {{ rgb <0.8, 0.3, 0.7> }}
        scale 0.7 rotate 60*y translate <-1.5, -0.2, 0> }}
        bicubic_patch {{ 2 0.05 4 4 {WAVE} pigment {{ rgb <0.3, 0.8, 0.8> }} scale 0.7
        rotate -60*y translate <1.2, -0.2, -0.5> }}""",
    "csg": f"""intersection {{ bicubic_patch {{ type 1 flatness 0.02 u_steps 3 v_steps 3 {WAVE} }}
        box {{ <0.5, -1, -3>, <2.5, 2, 3> }} pigment {{ rgb <0.7, 0.6, 0.9> }}
        rotate <-30, 20, 0> translate <-1.5, 0, 0> }}
        difference {{ sphere {{ <1.6, 0.2, 0>, 0.6 }} bicubic_patch {{ type 0 flatness 0
        u_steps 2 v_steps 2 {WAVE} scale 0.5 translate <1.0, -0.5, -0.3> }}
        pigment {{ rgb <0.9, 0.5, 0.3> }} }}""",
}


@pytest.mark.povray
@pytest.mark.parametrize("name", SCENES)
def test_bicubic_patch_matches_povray(name):
    assert_matches_povray(HEAD + SCENES[name], name)


def test_the_patch_shows_in_its_scene():
    """Without the patch the picture differs: the scenes above draw it."""
    with_patch = render(ddrlang.parse(HEAD + SCENES["flatness"], width=40, height=30)).evaluate()
    without = render(ddrlang.parse(HEAD, width=40, height=30)).evaluate()
    assert disagreeing(with_patch, without).sum() > 100


def _points(text: str) -> np.ndarray:
    return np.array(ddrlang.parse(f"bicubic_patch {{ type 1 {text} }}").objects[0]
                    .shape.params["points"])


@pytest.mark.parametrize("flatness,u_steps,v_steps,count", [
    (0.0, 0, 0, 1),  # no halving
    (0.0, 2, 3, 32),  # each step halves both ways while both last, then v alone
    (0.0, 3, 1, 16),
    (10.0, 4, 4, 1),  # flat enough at once
])
def test_the_patch_is_halved_by_its_steps_until_flat_enough(flatness, u_steps, v_steps, count):
    patches, boxes = pieces(_points(WAVE), flatness, u_steps, v_steps)
    assert len(patches) == count == len(boxes)
    areas = (boxes[:, 1] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 2])
    assert areas.sum() == pytest.approx(1.0)


def test_a_flat_patch_is_one_piece_and_a_bent_one_is_halved_where_it_bends():
    flat = _points(WAVE).copy()
    flat[..., 2] = 0.0
    assert len(pieces(flat, 1e-6, 6, 6)[0]) == 1
    patches, boxes = pieces(_points(WAVE), 0.05, 6, 6)
    assert 1 < len(patches) < 4 ** 6
    assert len(np.unique(boxes[:, 1] - boxes[:, 0])) > 1  # pieces of more than one size


def test_surface_normals_are_the_cross_product_of_the_tangents():
    points = _points(WAVE)
    u, v = np.array([0.3, 0.0]), np.array([0.6, 1.0])
    step = 1e-6

    def at(uu, vv):
        bu = np.array([(1 - uu) ** 3, 3 * uu * (1 - uu) ** 2, 3 * uu ** 2 * (1 - uu), uu ** 3])
        bv = np.array([(1 - vv) ** 3, 3 * vv * (1 - vv) ** 2, 3 * vv ** 2 * (1 - vv), vv ** 3])
        return np.einsum("i,j,ijc->c", bu, bv, points)
    for k in range(2):
        along_u = (at(u[k] + step, v[k]) - at(u[k], v[k])) / step
        along_v = (at(u[k], v[k]) - at(u[k], v[k] - step)) / step
        expected = np.cross(along_u, along_v)
        np.testing.assert_allclose(surface_normals(points, u[k:k + 1], v[k:k + 1])[0],
                                   expected / np.linalg.norm(expected), atol=1e-5)


def test_a_degenerate_corner_takes_povray_s_normal():
    """Where a tangent vanishes (two control points in one place) bezier_value's
    normal is <1,0,0>; a step away it is the surface's."""
    normals = surface_normals(_points(LID), np.array([0.0, 0.01]), np.array([1.0, 1.0]))
    np.testing.assert_array_equal(normals[0], [1.0, 0.0, 0.0])
    assert abs(normals[1, 0]) < 0.99


EXTENTS = f"""#declare Turned = bicubic_patch {{ type 1 flatness 0.01 u_steps 4 v_steps 4, {WAVE}
  rotate <20, -45, 10> scale <1, 2, 0.5> translate x }}
#declare Plain = bicubic_patch {{ type 0 {LID} }}
"""


@pytest.mark.povray
def test_extents_are_povrays():
    """min_extent and max_extent: the box of the control points after the transforms
    (BicubicPatch::Compute_BBox), not the transformed box."""
    names = ("Turned", "Plain")
    np.testing.assert_allclose(extents_of(EXTENTS, names), povray_extents_of(EXTENTS, names),
                               rtol=1e-6, atol=1e-7)


COLOURED = f"""#declare Skin = rgb <0.9, 0.3, 0.2>;
#declare Lamp = rgb <1, 0.95, 0.9>;
light_source {{ <-3, 5, -6> color Lamp }}
bicubic_patch {{ type 1 flatness 0.02 u_steps 3 v_steps 3 {WAVE} pigment {{ color Skin }}
  finish {{ reflection 0.3 }} rotate -45*y translate <-1, 0.2, 0> }}
"""


def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene():
    new = {"Skin": [0.3, 0.9, 0.2], "Lamp": [0.5, 1.5, 0.8]}
    assert_evaluate_is_rerender(lambda: ddrlang.parse(HEAD + COLOURED, width=40, height=30),
                                new)


def test_its_clipped_by_is_named_not_drawn():
    """POV-Ray 3.7's patch never tests its clipping objects (bezier.cpp); only its
    bounding box shrinks to theirs, which changes pixels only when POV-Ray's bounding
    hierarchy culls rays: ddrc names it rather than guess."""
    (obj,) = ddrlang.parse(f"bicubic_patch {{ type 1 {WAVE} clipped_by {{ sphere {{ 0, 1 }} }} }}"
                           ).objects
    assert [f.name for f in obj.features] == ["clipped_by on a bicubic_patch"]


@pytest.mark.parametrize("text,words,column", [
    (f"bicubic_patch {{ flatness 0.1 {WAVE} }}", "the bicubic_patch needs its type", 1),
    (f"bicubic_patch {{ type -1 {WAVE} }}", "the bicubic_patch needs its type", 1),
    ("bicubic_patch { type 1 <0, 0, 0>, <1, 0, 0> }", "a bicubic_patch has 16 control points, "
     "not 2", 24),
    (f"bicubic_patch {{ uv_vectors <0, 0> <1, 0> <1, 1> <0, 1> type 1 {WAVE} }}",
     "unexpected 'type'", 56),
    (f"bicubic_patch {{ type 1 uv_vectors <0, 0> accuracy 0.1 <1, 0> <1, 1> <0, 1> {WAVE} }}",
     "uv_vectors ends a bicubic_patch's options", 24),
    (f"bicubic_patch {{ tolerance <0, 0> <1, 0> <1, 1> <0, 1> {WAVE} }}",
     "'tolerance' is not an option of a bicubic_patch", 17),
    (f"bicubic_patch {{ type 1 u_steps 9 v_steps 8 {WAVE} }}",
     "ddrc halves a bicubic_patch at most 16 times: u_steps + v_steps is 17", 1),
    (f"bicubic_patch {{ 1 <1, 2, 3> 2 {WAVE} }}", "expected the bicubic_patch's u_steps, found "
     "a vector", 19),
])
def test_bad_patches_are_errors_at_their_place(text, words, column):
    with pytest.raises(errors.DdrError) as caught:
        ddrlang.parse(text)
    assert words in caught.value.message
    assert (caught.value.line, caught.value.column) == (1, column)


def test_old_types_are_type_1_with_a_warning():
    scene = ddrlang.parse(f"bicubic_patch {{ type 3 {WAVE} }}")
    assert any("type 2 and 3 are no longer supported" in w for w in scene.warnings)
