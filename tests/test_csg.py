"""CSG, clipped_by and the shapes cone, disc, torus, quadric and poly, against POV-Ray 3.7.

Each scene below is rendered by ``povray +FE -A`` and by ``renderer.render`` at
160x120; at least 99.9% of the pixels must agree within 2e-3 relative + 1e-4
absolute (tests/test_render_povray.py).  The scenes put POV-Ray's inside tests
where they decide pixels: faces that coincide with the cutting object's,
planes and their ``EPSILON`` band, open cylinders and cones (which keep an
inside), triangles (which have none, inverted or not), ``inverse`` of unions,
intersections and merges, nested CSG, clipped surfaces that cast no shadow.
"""
import numpy as np
import pytest
from shape_cases import ONE_OF_EACH

import ddrlang
from ddrlang import transforms
from ddrlang.scene import Texture
from renderer import render
from renderer.povray import render_povray
from renderer.render import MIN_ISECT_DEPTH
from renderer.shapes import SHAPES, make_shape
from renderer.shapes.clipped import Clipped
from rerender import assert_evaluate_is_rerender

WIDTH, HEIGHT = 160, 120
RELATIVE, ABSOLUTE = 2e-3, 1e-4

HEAD = """#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <1.5, 2.5, -5> look_at <0, 0.3, 0> angle 45 }
light_source { <4, 8, -5> color rgb 1 }
light_source { <-6, 3, -2> color rgb 0.4 }
background { color rgb <0.2, 0.25, 0.3> }
plane { y, -1.2 pigment { color rgb 0.7 } }
"""

#: name -> the objects of a scene (after HEAD).
SCENES = {
    "difference": """difference { box { -1, 1 } sphere { <0.3, 0.5, -0.4>, 1.1
        pigment { rgb <0.2, 0.8, 0.3> } } pigment { rgb <0.9, 0.2, 0.1> } finish { phong 0.6 }
        rotate y*25 }""",
    "intersection": """intersection { sphere { 0, 1.2 } box { -1, 1 }
        cylinder { -2*x, 2*x, 0.7 inverse } pigment { rgb <0.3, 0.4, 0.9> } rotate <10, 30, 0> }""",
    "merge": """merge { sphere { <-0.4, 0, 0>, 0.8 } sphere { <0.4, 0.2, 0>, 0.8
        pigment { rgb <1, 0.8, 0.2> } } pigment { rgb <0.5, 0.2, 0.7> }
        clipped_by { plane { -z, 0 } } rotate y*20 }""",
    "clipped_by": """sphere { 0, 1 pigment { rgb <0.9, 0.5, 0.2> } clipped_by { plane { y, 0.3 } }
        clipped_by { box { <-2, -2, -0.8>, 2 } } bounded_by { sphere { 0, 1.01 } } }""",
    "clipped_union": """union { sphere { <-0.6, 0, 0>, 0.7 } sphere { <0.6, 0, 0>, 0.7 }
        clipped_by { box { <-2, -2, -0.3>, 2 } } pigment { rgb <0.3, 0.8, 0.8> } rotate y*-30 }""",
    "coincident_faces": """difference { box { -1, 1 } box { <-0.5, -0.5, -1>, <0.5, 0.5, 1> }
        pigment { rgb <0.9, 0.4, 0.1> } rotate y*30 }
        difference { box { <1.2, -1, -1>, <2.2, 0, 0> } box { <1.5, -0.5, -1>, <2.2, 0, -0.5> }
        pigment { rgb 0.8 } }""",
    "planes": """intersection { sphere { 0, 1 } plane { <1, 1, -1>, 0.2 } pigment { rgb <0.2, 0.7, 0.8> } }
        difference { box { <1.2, -1, -0.5>, <2.2, 0, 0.5> } plane { y, -0.5 } pigment { rgb 0.9 } }
        intersection { box { <-2.5, -1, -0.5>, <-1.5, 0, 0.5> } plane { y, 0 } plane { x, -1.5 inverse }
        pigment { rgb <0.8, 0.8, 0.3> } }""",
    "open_cylinder": """difference { box { -1, 1 } cylinder { -2*z, 2*z, 0.5 open }
        pigment { rgb <0.7, 0.7, 0.2> } rotate <20, 30, 0> }""",
    "nested": """difference { intersection { box { -1, 1 } sphere { 0, 1.35 } }
        union { cylinder { -2*x, 2*x, 0.5 } cylinder { -2*y, 2*y, 0.5 } cylinder { -2*z, 2*z, 0.5 }
        pigment { rgb <0.2, 0.3, 0.9> } } pigment { rgb <0.9, 0.9, 0.2> } finish { phong 0.7 }
        rotate <15, 35, 0> translate 0.2*y }""",
    "inverse_union": """intersection { sphere { 0, 1.1 } union { box { <-2, -0.3, -2>, <2, 0.3, 2> }
        sphere { <0, 1, 0>, 0.5 } inverse } pigment { rgb <0.9, 0.5, 0.5> } }""",
    "inverse_intersection": """intersection { box { -1, 1 } intersection { sphere { 0, 1.2 }
        box { -2, <2, 0.5, 2> } inverse } pigment { rgb <0.4, 0.9, 0.5> } rotate y*30 }""",
    "inverse_merge": """intersection { sphere { 0, 1.2 } merge { box { <-2, -0.3, -2>, <2, 0.3, 2> }
        sphere { <0, 1, 0>, 0.5 } inverse } pigment { rgb <0.9, 0.5, 0.5> } }""",
    "triangles": """intersection { triangle { <-2, -1, 0>, <2, -1, 0>, <0, 2, 0> } sphere { 0, 1 }
        pigment { rgb <0.9, 0.2, 0.9> } }
        difference { sphere { <1.5, 0, 0.5>, 0.6 } triangle { <0, -2, 0.5>, <3, -2, 0.5>, <1.5, 2, 0.5> }
        pigment { rgb 0.8 } }""",
    "transformed": """#declare Thing = difference { sphere { 0, 1 } cylinder { -2*z, 2*z, 0.4 } }
        object { Thing scale <1.3, 0.8, 1> rotate <20, 40, 10> translate <-0.8, 0, 0>
        pigment { rgb <0.2, 0.9, 0.3> } }
        object { Thing inverse clipped_by { sphere { 0, 1.1 } } translate <1.2, 0, 0>
        pigment { rgb <0.9, 0.6, 0.3> } }""",
    "shadows": """difference { box { <-1, 0, -1>, <1, 0.2, 1> } cylinder { -y, y, 0.6 }
        pigment { rgb 0.9 } translate y*0.8 }
        sphere { <0, -0.5, 0>, 0.5 pigment { rgb <0.3, 0.5, 0.9> } }""",
    "reflection": """difference { box { -1, 1 } sphere { <0, 0.9, 0>, 0.9 } pigment { rgb <0.8, 0.8, 0.9> }
        finish { reflection 0.4 } rotate y*30 }
        sphere { <0, 0.7, 0>, 0.3 pigment { rgb <1, 0.3, 0.2> } }""",
    "cone": """cone { <-1, -1, 0>, 0.8, <0.5, 1, 0.3>, 0.2 pigment { rgb <0.2, 0.6, 0.9> } }
        cone { <1.2, -1, 0>, 0, <1.2, 0.5, 0>, 0.5 open pigment { rgb <0.9, 0.6, 0.2> } }
        cone { <-2, -1, 1>, 0.3, <-2, 0, 1>, 0.3 pigment { rgb 0.9 } }""",
    "cone_csg": """difference { cone { -y, 1, y, 0.3 } cone { -y, 0.8, y, 0.1 open }
        pigment { rgb <0.5, 0.5, 0.9> } rotate <-30, 0, 20> }""",
    "disc": """disc { <0, 0, 0>, <0.2, 1, -0.5>, 1.2, 0.4 pigment { rgb <0.8, 0.3, 0.3> } }
        disc { <1.8, 0, 0>, -z, 0.5 scale <1, 2, 1> pigment { rgb 0.9 } }""",
    "disc_csg": """intersection { box { -1, 1 } disc { 0, <1, 1, -1>, 3 } pigment { rgb <0.9, 0.9, 0.5> } }
        difference { sphere { <1.6, 0, 0>, 0.6 } disc { <1.6, 0, 0>, y, 0.3 } pigment { rgb 0.6 } }""",
    "torus": """torus { 1, 0.35 pigment { rgb <0.3, 0.8, 0.5> } finish { phong 0.5 } rotate <-30, 20, 0> }
        torus { 0.3, 0.1 sturm scale <1.5, 0.6, 1> rotate x*-60 translate <1.8, 0.2, 0>
        pigment { rgb 0.9 } }""",
    "torus_csg": """difference { torus { 1, 0.4 rotate x*90 } box { <0, -2, -2>, 2 }
        pigment { rgb <0.9, 0.4, 0.4> } rotate y*-30 }
        intersection { torus { 0.8, 0.3 } sphere { <0, 0, 0>, 0.9 } translate <1.7, -0.6, 0>
        pigment { rgb <0.4, 0.9, 0.4> } }""",
    "quartic": """quartic { <1, 0, 0, 0, 2, 0, 0, 0, -2, -104, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1,
        0, 0, 0, -2, 56, 0, 0, 0, 0, 0, 0, 1, 104, 784> sturm scale 0.1 rotate x*-40
        pigment { rgb <0.8, 0.2, 0> } finish { phong 1 } }""",
    "cubic_and_poly": """cubic { <0, 0, 0, -1, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0>
        clipped_by { sphere { 0, 1.2 } } pigment { rgb <0.3, 0.6, 0.9> } rotate y*30 }
        poly { 4, <1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0,
        0, 0, 0, 0, 1, 0, 0, 0, -0.3> translate <1.8, 0.2, 0> pigment { rgb <0.9, 0.7, 0.2> } }""",
    "bounded_by": """quadric { <1, -1, 1>, 0, 0, -0.1 bounded_by { sphere { 0, 1.3 } }
        pigment { rgb <0.8, 0.4, 0.9> } rotate z*30 }
        cylinder { -0.9*y, 0.9*y, 0.3 scale <1, 1, 8> bounded_by { box { -1, 1 } } clipped_by { bounded_by }
        translate <2, 0, 1> pigment { rgb 0.9 } }
        sphere { 0, 0.6 clipped_by { box { -1, <1, 0.3, 1> } } bounded_by { clipped_by }
        translate <-2, 0, 0> pigment { rgb <0.2, 0.8, 0.5> } }""",
    "quadric": """quadric { <1, 0.5, 2>, <0.2, 0, 0>, <0, 0, 0>, -1 pigment { rgb <0.8, 0.8, 0.2> }
        clipped_by { box { -1.5, 1.5 } } }
        intersection { quadric { <1, -1, 1>, 0, 0, 0.25 } box { -1, 1 } translate x*2.2
        pigment { rgb <0.3, 0.7, 0.4> } }""",
}


def _disagreeing(image: np.ndarray, reference: np.ndarray) -> np.ndarray:
    return (np.abs(image - reference) > RELATIVE * np.abs(reference) + ABSOLUTE).any(axis=2)


@pytest.mark.povray
@pytest.mark.parametrize("name", SCENES)
def test_csg_and_shapes_match_povray(name):
    text = HEAD + SCENES[name]
    image = render(ddrlang.parse(text, f"<{name}>", WIDTH, HEIGHT)).evaluate()
    reference = render_povray(text, WIDTH, HEIGHT).image
    bad = _disagreeing(image, reference)
    assert bad.sum() <= 0.001 * WIDTH * HEIGHT, f"{bad.sum()} pixels differ from povray"


def test_csg_changes_the_picture():
    """The POV-Ray tests above see CSG at work: without it the pictures differ (the
    merge's cut shows its inside, where a union has the spheres' inner faces)."""
    for name, plain in (("difference", "union"), ("intersection", "union"),
                        ("merge", "union")):
        cut = render(ddrlang.parse(HEAD + SCENES[name], width=40, height=30)).evaluate()
        text = HEAD + SCENES[name].replace(name, plain, 1).replace(" inverse", "")
        whole = render(ddrlang.parse(text, width=40, height=30)).evaluate()
        assert np.abs(cut - whole).max() > 0.05, name


COLOURED = """#declare Red = rgb <0.9, 0.2, 0.1>;
#declare Sea = rgb <0.1, 0.5, 0.8>;
#declare Lamp = rgb <1, 0.95, 0.9>;
light_source { <-3, 5, -6> color Lamp }
difference { box { -1, 1 } sphere { <0, 0.9, -0.3>, 0.9 pigment { color Sea } }
  pigment { color Red } finish { reflection 0.3 phong 0.4 } rotate y*30 }
intersection { torus { 0.6, 0.25 } sphere { <0.6, 0, 0>, 0.5 } translate <1.8, 0, 0>
  pigment { color Sea } }
cone { <-2, -1, 0>, 0.5, <-2, 0.3, 0>, 0 pigment { color Red } clipped_by { plane { z, 0 } } }
"""


def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene():
    new = {"Red": [0.3, 0.9, 0.2], "Sea": [0.9, 0.8, 0.1], "Lamp": [0.5, 1.5, 0.8]}
    assert_evaluate_is_rerender(lambda: ddrlang.parse(HEAD + COLOURED, width=40, height=30),
                                new, least_change=1e-3)


def _rays(rng, n):
    origin = rng.uniform(-5.0, 5.0, size=(n, 3))
    direction = rng.uniform(-1.5, 1.5, size=(n, 3)) - origin
    return origin, direction / np.linalg.norm(direction, axis=1)[:, None]


STRETCHED = transforms.rotation((-15, 40, 25)) @ transforms.scaling((1.6, 0.5, 1.1))


#: How far from a hit inside() is asked: a poly's inside reaches 1e-4 beyond its
#: surface in the polynomial's value (polynomial.cpp's INSIDE_TOLERANCE), a blob's
#: 1e-6 in its field (blob.cpp's); an isosurface's hit is the far end of an interval
#: shorter than its accuracy (1e-3), so up to that far inside.
STEP = {"poly": 1e-3, "blob": 1e-3, "isosurface": 2e-3}


#: The crossings the rays below must make: a height field fills only the unit cube,
#: a corner of the box the rays aim at.
FEWEST_CROSSINGS = {"height_field": 300}

#: Shapes with no inside: surfaces only, in CSG as in POV-Ray.
NO_INSIDE = {"triangle", "mesh", "polygon", "bicubic_patch", "parametric"}


@pytest.mark.parametrize("kind", sorted(set(SHAPES) - NO_INSIDE))
def test_the_inside_changes_at_every_hit(kind):
    """Successive hits (per-ray t_min) cross the surface: just before and just after
    each, inside() differs, so CSG keeps the surfaces POV-Ray keeps."""
    _, spec = ONE_OF_EACH[kind]
    shape = SHAPES[kind].create(spec.params, STRETCHED)
    origin, direction = _rays(np.random.default_rng(5), 4000)
    floor = np.full(len(origin), MIN_ISECT_DEPTH)
    crossings = changed = 0
    for _ in range(shape.most_hits + 1):
        t, _ = shape.intersect(origin, direction, floor)
        hit = np.isfinite(t)
        if not hit.any():
            break
        point = origin[hit] + t[hit, None] * direction[hit]
        step = STEP.get(kind, 1e-6) * direction[hit]
        before, after = shape.inside(point - step), shape.inside(point + step)
        crossings += hit.sum()
        changed += (before != after).sum()
        np.testing.assert_array_equal(shape.inside(point - step, inverted=True)
                                      | shape.inside(point - step), True)
        origin, direction, floor = origin[hit], direction[hit], t[hit]
    else:
        pytest.fail(f"more than most_hits = {shape.most_hits} hits along a ray")
    assert crossings > FEWEST_CROSSINGS.get(kind, 500)
    assert changed >= crossings - 2  # a grazing ray may touch without crossing


def test_a_triangle_has_no_inside_even_inverted():
    _, spec = ONE_OF_EACH["triangle"]
    shape = SHAPES["triangle"].create(spec.params, np.eye(4))
    points = np.random.default_rng(1).uniform(-2, 2, size=(100, 3))
    assert not shape.inside(points).any() and not shape.inside(points, inverted=True).any()


def test_a_plane_and_its_inverse_share_the_epsilon_band():
    """planes.cpp: inside is n.p - d < EPSILON, and inverse negates n and d."""
    plane = SHAPES["plane"].create({"normal": np.array([0.0, 1.0, 0.0]), "distance": 1.0},
                                   np.eye(4))
    points = np.array([[0.0, 1.0 - 1e-11, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0 + 1e-11, 0.0],
                       [0.0, 1.0 + 1e-9, 0.0], [0.0, 1.0 - 1e-9, 0.0]])
    np.testing.assert_array_equal(plane.inside(points), [True, True, True, False, True])
    np.testing.assert_array_equal(plane.inside(points, inverted=True),
                                  [True, True, True, True, False])


def test_a_clipped_shape_is_bounded_by_its_region():
    """A plane cut by a box is drawn with the box's bounds, so it can be culled."""
    (face, _, _) = ddrlang.parse(
        "intersection { plane { y, 0.25 } box { -1, 1 } sphere { 3*x, 0.5 inverse } }").objects
    shape = make_shape(face)
    assert isinstance(shape.shape, Clipped)
    lower, upper = shape.bounds()
    np.testing.assert_allclose(lower, [-1, -1, -1], atol=1e-5)
    np.testing.assert_allclose(upper, [1, 1, 1], atol=1e-5)
    origin, direction = _rays(np.random.default_rng(2), 20000)
    t, _ = shape.intersect(origin, direction, MIN_ISECT_DEPTH)
    hit = np.isfinite(t)
    assert hit.sum() > 500
    point = origin[hit] + t[hit, None] * direction[hit]
    assert np.all(np.abs(point) <= 1 + 1e-9) and np.allclose(point[:, 1], 0.25)


def test_a_region_that_excludes_the_whole_shape_draws_nothing():
    (obj, _) = ddrlang.parse("intersection { sphere { 0, 1 } sphere { 5*x, 1 } }").objects
    shape = make_shape(obj)
    origin, direction = _rays(np.random.default_rng(3), 1000)
    assert not np.isfinite(shape.intersect(origin, direction, MIN_ISECT_DEPTH)[0]).any()


def test_difference_inverts_the_later_children_and_textures_are_inherited():
    scene = ddrlang.parse("""difference { sphere { 0, 1 } box { 0, 1 pigment { rgb x } }
        cylinder { -y, y, 0.2 } pigment { rgb y } }""")
    sphere, box, cylinder = scene.objects
    assert [s.inverted for s in sphere.clip.regions] == [True, True]
    assert box.clip.regions[0].inverted is False and box.clip.regions[1].inverted is True
    colours = [scene.symbols[o.texture.pigment.terms[0][1]].value for o in scene.objects]
    np.testing.assert_array_equal(colours, [[0, 1, 0], [1, 0, 0], [0, 1, 0]])
    assert all(isinstance(o.texture, Texture) for o in scene.objects)


#: POV-Ray's sample scenes of polynomial shapes (objects/quartic) that ddrc draws;
#: lemnisc2.pov is left out: POV-Ray's own quartic solver draws stray lines of hits
#: across it (1% of its pixels), which the companion-matrix roots do not.
SAMPLE_QUARTICS = ["bicube", "grafbic", "helix", "hyptorus", "lemnisca", "partorus",
                   "piriform", "quarcyl", "steiner", "teardrop", "torus"]


@pytest.mark.povray
@pytest.mark.parametrize("name", SAMPLE_QUARTICS)
def test_the_sample_quartics_match_povray(name):
    from bench import corpus

    root, why = corpus.corpus_root()
    if root is None:
        pytest.skip(f"POV-Ray's sample scenes are missing: {why}")
    path = root / "objects" / "quartic" / f"{name}.pov"
    image = render(ddrlang.load(str(path), 80, 60)).evaluate()
    reference = render_povray(path.read_text(), 80, 60, include_dirs=tuple(
        map(str, corpus.scene_library_paths(path)))).image
    assert _disagreeing(image, reference).sum() <= 0.001 * 80 * 60
