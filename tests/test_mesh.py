"""Meshes and the bounding hierarchy: POV-Ray's pictures, the loop's hits bit for
bit, and the front end's errors."""
import numpy as np
import pytest

import ddrlang
import mesh_scenes
import renderer.bvh as bvh
from ddrlang.errors import DdrError
from ddrlang.scene import Object, ShapeSpec, Texture
from renderer import render
from renderer.drawable import NotDrawnError
from renderer.povray import disagreeing, render_povray
from renderer.shapes import make_shape

WIDTH, HEIGHT = 160, 120
SCENES = ["smooth_mesh_scene", "mesh2_scene", "mesh2_without_commas_scene", "sphere_field_scene"]


@pytest.mark.povray
@pytest.mark.parametrize("name", SCENES)
def test_matches_povray(name):
    text = getattr(mesh_scenes, name)()
    image = render(ddrlang.parse(text, name, WIDTH, HEIGHT)).evaluate()
    reference = render_povray(text, WIDTH, HEIGHT).image
    bad = disagreeing(image, reference)  # 2e-3 relative + 1e-4 absolute
    assert bad.sum() <= 0.001 * WIDTH * HEIGHT, f"{bad.sum()} pixels differ"
    assert image.std() > 0.05  # a picture, not an empty one


@pytest.mark.parametrize("lists", [
    "vertex_vectors { 2*2, <0, 0, 0>, <1, 0, 0>, <0, 2, 0>, <0, 0, 3> }"
    " face_indices { 1 + 1, <0, 1, 2>, <0, 2, 3> }",
    "vertex_vectors { 4 <0, 0, 0>, <1, 0, 0> <0, 2, 0> <0,0,3>, } face_indices { 2 <0,1,2> <0,2,3> }",
    "vertex_vectors { 4 <0, 0, 0> <1, 0, 0> <0, 2, 0> <0, 0, 1.5> * 2 }"
    " face_indices { 2, <0, 1, 2>, 7 <0, 2, 3> }",
    "#macro V(A, B, C) <A, B, C> #end #declare F = array[2] { <0, 1, 2>, <0, 2, 3> }"
    " vertex_vectors { 4, V(0, 0, 0) V(1, 0, 0), #if (1) <0, 2, 0> #end V(0, 0, 3) }"
    " face_indices { 2 #declare I = 0; #while (I < 2) F[I] #declare I = I + 1; #end }",
])
def test_mesh2_lists_read_whole_or_parsed_give_one_mesh(lists):
    """A list of only number literals is read whole by the token stream; an expression
    in it has the list parsed; commas may be left out in both."""
    text = f"mesh2 {{ {lists} }}"
    if lists.startswith("#macro"):
        definitions, lists = lists.split(" vertex_vectors", 1)
        text = f"{definitions}\nmesh2 {{ vertex_vectors{lists} }}"
    corners = ddrlang.parse(text).objects[0].shape.params["corners"]
    assert np.array_equal(corners, [[[0, 0, 0], [1, 0, 0], [0, 2, 0]],
                                    [[0, 0, 0], [0, 2, 0], [0, 0, 3]]])


def _no_hierarchy(monkeypatch):
    monkeypatch.setattr(bvh, "HIERARCHY_MIN_SHAPES", 10 ** 9)


@pytest.mark.parametrize("name", ["sphere_field_scene", "smooth_mesh_scene"])
def test_hierarchy_renders_the_loops_expressions_bit_for_bit(name, monkeypatch):
    scene = ddrlang.parse(getattr(mesh_scenes, name)(), name, 64, 48)
    monkeypatch.setattr(bvh, "HIERARCHY_MIN_SHAPES", 1)
    with_hierarchy = render(scene)
    _no_hierarchy(monkeypatch)
    looped = render(scene)
    assert (with_hierarchy.coefficients != looped.coefficients).nnz == 0
    assert with_hierarchy.monomials == looped.monomials


def _shape(kind, params, transform=None):
    return make_shape(Object(ShapeSpec(kind, params),
                             np.eye(4) if transform is None else transform, Texture()))


def _random_shapes(seed: int, count: int):
    """Every kind of shape, overlapping, two identical spheres (ties), a mesh, a plane."""
    rng = np.random.default_rng(seed)
    shapes = []
    for _ in range(count):
        c, r = rng.uniform(-5, 5, 3), rng.uniform(0.05, 0.8)
        kind = rng.integers(5)
        if kind == 0:
            shapes.append(_shape("sphere", {"center": c, "radius": r}))
        elif kind == 1:
            stretch = np.eye(4)
            stretch[:3, :3] = np.diag(rng.uniform(0.5, 2, 3))
            shapes.append(_shape("sphere", {"center": c, "radius": r}, stretch))
        elif kind == 2:
            shapes.append(_shape("box", {"corner1": c - r,
                                         "corner2": c + r * rng.uniform(0.5, 2, 3)}))
        elif kind == 3:
            shapes.append(_shape("triangle", {"a": c, "b": c + rng.uniform(-1, 1, 3),
                                              "c": c + rng.uniform(-1, 1, 3)}))
        else:
            shapes.append(_shape("cylinder", {"base": c, "cap": c + rng.uniform(-1, 1, 3),
                                              "radius": r, "open": bool(rng.integers(2))}))
    vertices, normals, faces = mesh_scenes.sphere_grid(12, 7)
    shapes.append(_shape("mesh", {"corners": vertices[faces] * 2.0, "normals": normals[faces],
                                  "smooth": np.ones(len(faces), bool), "single": True}))
    shapes.append(_shape("plane", {"normal": np.array([0.0, 1.0, 0.0]), "distance": -6.0}))
    twin = {"center": np.array([0.5, 0.0, -3.0]), "radius": 1.0}
    return shapes + [_shape("sphere", twin), _shape("sphere", twin)]


def _rays(rng, n, layout):
    origin = rng.uniform(-6, 6, (n, 3))
    direction = rng.normal(size=(n, 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    order = {"F": np.asfortranarray, "C": np.ascontiguousarray}[layout]
    return order(origin), order(direction)


@pytest.mark.parametrize("seed,count,layout", [(1, 60, "F"), (2, 300, "F"), (3, 300, "C")])
def test_hierarchy_hits_equal_the_loops(seed, count, layout, monkeypatch):
    """Same t, object (lower index on ties) and part, and the same shadows, as
    testing every shape in order; rays from inside and outside the shapes."""
    shapes = _random_shapes(seed, count)
    fast = bvh.ShapeSet(shapes)
    assert fast.hierarchy is not None
    _no_hierarchy(monkeypatch)
    slow = bvh.ShapeSet(shapes)
    rng = np.random.default_rng(seed)
    origin, direction = _rays(rng, 20000, layout)
    t, obj, part = fast.nearest(origin, direction, 1e-4)
    t_loop, obj_loop, part_loop = slow.nearest(origin, direction, 1e-4)
    assert np.array_equal(t, t_loop) and np.array_equal(obj, obj_loop)
    assert np.array_equal(part, part_loop)
    assert 0.3 < (obj >= 0).mean() < 1.0
    assert (obj == len(shapes) - 1).sum() == 0 and (obj == len(shapes) - 2).sum() > 0  # ties
    hit = np.flatnonzero(obj >= 0)
    point = origin[hit] + t[hit, None] * direction[hit]
    reach = rng.uniform(0.01, 12, len(hit))
    shadow = fast.blocked_rays(point, direction[hit], 1e-3, reach)
    assert np.array_equal(shadow, slow.blocked_rays(point, direction[hit], 1e-3, reach))
    assert 0.1 < shadow.mean() < 0.9


MESH = ("#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\ncamera { location <0, 0, -5> "
        "look_at 0 }\nlight_source { <0, 5, -5> rgb 1 }\n")
BAD = [
    ("mesh2 { vertex_vectors { 3, <0,0,0>, <1,0,0>, <0,1,0> } face_indices { 1, <0,1,3> } }",
     "vertex indices <0, 1, 3> are not all whole numbers from 0 to 2", 6, 75),
    ("mesh2 { vertex_vectors { 4, <0,0,0>, <1,0,0>, <0,1,0> } face_indices { 1, <0,1,2> } }",
     "'vertex_vectors' says 4 but lists 3", 6, 26),
    ("mesh2 { vertex_vectors { 3, <0,0,0>, <1,0,0>, <0,1,0> } face_indices { 1, #if (1)"
     " <0,1,2+1> #end } }", "vertex indices <0, 1, 3> are not all whole numbers from 0 to 2",
     6, 83),
    ("mesh2 { vertex_vectors { 3, <0,0,0>, <1,0,0>, <0,1,0> } }",
     "a mesh2 needs vertex_vectors and face_indices", 6, 1),
    ("mesh { triangle { <0,0,0>, <1,0,0>, <2,0,0> } }",
     "the mesh has no triangle that is not degenerate", 6, 1),
]


@pytest.mark.parametrize("text,message,line,column", BAD, ids=[b[1][:30] for b in BAD])
def test_bad_meshes_are_errors_at_their_place(text, message, line, column):
    with pytest.raises(DdrError) as err:
        ddrlang.parse(MESH + "\n" + text + "\n", "bad.pov")
    assert message in err.value.message
    assert (err.value.line, err.value.column) == (line, column)


@pytest.mark.parametrize("text,named", [
    ("mesh { triangle { <0,0,0>, <1,0,0>, <0,1,0> texture { pigment { rgb 1 } } } }",
     "'texture' in a mesh's triangle"),
    ("mesh2 { vertex_vectors { 3, <0,0,0>, <1,0,0>, <0,1,0> } texture_list { 1, "
     "texture { pigment { rgb 1 } } } face_indices { 1, <0,1,2>, 0 } }", "texture_list"),
])
def test_what_a_mesh_has_that_ddrc_does_not_draw_is_named(text, named):
    scene = ddrlang.parse(MESH + text + "\n", "undrawn.pov")
    with pytest.raises(NotDrawnError, match=named):
        render(scene, 8, 6)


def test_a_mesh_built_in_a_loop_is_the_mesh_written_out():
    """Each triangle is a parse of its own, which the loop replays with its names bound
    anew; the triangles written out give the same mesh."""
    looped = ddrlang.parse(
        "mesh { #declare I = 0; #while (I < 3) triangle { <I, 0, 0>, <I + 1, 0, 0>, <I, 1, 0> }"
        " smooth_triangle { <I, 0, 1>, y, <I + 1, 0, 1>, y, <I, 1, 1>, z }"
        " #declare I = I + 1; #end }")
    written = ddrlang.parse("mesh { " + " ".join(
        f"triangle {{ <{i}, 0, 0>, <{i + 1}, 0, 0>, <{i}, 1, 0> }} smooth_triangle {{ <{i}, 0, 1>,"
        f" y, <{i + 1}, 0, 1>, y, <{i}, 1, 1>, z }}" for i in range(3)) + " }")
    for key in ("corners", "normals", "smooth"):
        assert np.array_equal(looped.objects[0].shape.params[key],
                              written.objects[0].shape.params[key])
    assert len(looped.objects[0].shape.params["corners"]) == 6


def test_an_error_in_a_replayed_triangle_is_at_its_place():
    with pytest.raises(DdrError) as err:
        ddrlang.parse("#declare I = 0;\n#while (I < 3)\n  triangle { <I, 0, 0>, <1, 1, 0>, "
                      "<0, 0, 1/(2 - I)> }\n  #declare I = I + 1;\n#end")
    assert "division by zero" in err.value.message
    assert (err.value.line, err.value.column) == (3, 43)


def test_the_tracing_threads_build_a_meshs_hierarchy_once(monkeypatch):
    """Two threads that test a mesh at once share one hierarchy of its triangles:
    the second waits for the first's instead of building its own."""
    import threading
    import time

    from renderer.shapes.mesh import Mesh

    built = []

    class Counted(bvh.Hierarchy):
        def __init__(self, prims):
            built.append(1)
            time.sleep(0.2)  # a build long enough for the other thread to arrive
            super().__init__(prims)

    monkeypatch.setattr(bvh, "Hierarchy", Counted)
    x, y = np.meshgrid(np.arange(8.0), np.arange(8.0))
    corner = np.stack([x.ravel(), y.ravel(), np.zeros(64)], axis=1)
    corners = np.stack([corner, corner + [1, 0, 0], corner + [0, 1, 0]], axis=1)
    mesh = Mesh(corners, np.zeros_like(corners), np.zeros(64, bool), np.eye(4))
    origin = np.array([[0.25, 0.25, -1.0]])
    direction = np.array([[0.0, 0.0, 1.0]])
    start = threading.Barrier(2)
    depths = []

    def trace():
        start.wait()
        depths.append(mesh.intersect(origin, direction, 1e-4)[0][0])

    threads = [threading.Thread(target=trace) for _ in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(built) == 1
    assert depths == [1.0, 1.0]
