"""renderer.loose: the compiled ray tests of the loose shapes give numpy's hits and
parts bit for bit, and a small render does not load them."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from shape_cases import box, cylinder, plane, sphere, triangle
from test_shapes import TRANSFORMS

import ddrlang
import renderer.loose
from bench.expression_hashes import expression_hash
from ddrlang.scene import Object, Texture
from renderer import render
from renderer.loose import LooseShapes
from renderer.povray import disagreeing, render_povray
from renderer.shapes import MIN_ISECT_DEPTH, make_shape
from renderer.shapes.base import KernelForm

ROOT = Path(__file__).resolve().parent.parent

#: every shape the loops test, in the cases their arithmetic branches on
SHAPES = {
    "box": box([-1.0, -0.5, -0.8], [0.9, 0.7, 1.1]),
    "flat box": box([-1.0, 0.0, -1.0], [1.0, 0.0, 1.0]),
    "sphere": sphere([0.2, -0.1, 0.3], 1.1),
    "cylinder": cylinder([0.0, -1.0, 0.2], [0.3, 1.0, -0.1], 0.6),
    "open cylinder": cylinder([0.0, -1.0, 0.2], [0.3, 1.0, -0.1], 0.6, open=True),
    "triangle": triangle([-1.0, -0.8, 0.1], [1.2, -0.5, -0.3], [0.1, 1.0, 0.4]),
}


def _rays(rng, n, layout):
    """Rays from outside, from inside, along the axes (a zero direction coordinate
    takes the parallel branches) and grazing: unit directions."""
    origin = rng.uniform(-4.0, 4.0, size=(n, 3))
    origin[: n // 8] *= 0.1  # inside
    direction = rng.uniform(-1.2, 1.2, size=(n, 3)) - origin
    axis = rng.integers(0, 3, size=n // 4)
    direction[n // 4: n // 2] = 0.0
    direction[np.arange(n // 4, n // 2), axis] = rng.choice([-1.0, 1.0], size=n // 4)
    direction[n // 2: n // 2 + n // 8, rng.integers(0, 3)] = 0.0
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    return layout(origin), layout(direction)


def _edge_points(shape, rng, n):
    """``n`` world points on the edges of a shape (a box's edges, a cylinder's rims, a
    triangle's sides): rays aimed there meet two faces within rounding, where the
    tests' tolerances decide the face."""
    inner = shape.shape
    fraction = rng.uniform(0.0, 1.0, size=n)
    corner = rng.integers(0, 2, size=(n, 3)).astype(float)
    if hasattr(inner, "vertices"):  # a triangle, in world space
        a = rng.integers(0, 3, size=n)
        start, end = inner.vertices[a], inner.vertices[(a + 1) % 3]
        return start + fraction[:, None] * (end - start)
    if hasattr(inner, "lower"):  # a box: one coordinate along an edge, two at corners
        local = inner.lower + corner * (inner.upper - inner.lower)
        axis = rng.integers(0, 3, size=n)
        local[np.arange(n), axis] = (inner.lower[axis]
                                     + fraction * (inner.upper - inner.lower)[axis])
        to_world = inner._to_world
    else:  # a cylinder's rims in its canonical space
        angle = 2.0 * np.pi * fraction
        local = np.stack([np.cos(angle), np.sin(angle), corner[:, 2]], axis=1)
        to_world = inner._canonical_to_world
    return local @ to_world[:3, :3].T + to_world[:3, 3]


def _shapes(names, transform):
    objects = [Object(SHAPES[name], transform, Texture()) for name in names]
    return [make_shape(obj) for obj in objects]


def _both(shapes):
    index = np.arange(len(shapes))
    return LooseShapes(shapes, index, compiled=False), LooseShapes(shapes, index, compiled=True)


def _nearest(loose, origin, direction, through):
    n = len(origin)
    best, obj, part = np.full(n, np.inf), np.full(n, -1, dtype=np.int64), np.zeros(n, np.int64)
    loose.nearest(origin, direction, MIN_ISECT_DEPTH, through, best, obj, part)
    return best, obj, part


CASES = [(name, transform) for name in SHAPES for transform in TRANSFORMS]


@pytest.mark.parametrize("layout", [np.asfortranarray, np.ascontiguousarray],
                         ids=["column-major", "row-major"])
@pytest.mark.parametrize("name,transform", CASES, ids=[f"{n}-{t}" for n, t in CASES])
def test_the_loops_hit_as_numpy_bit_for_bit(name, transform, layout):
    """Nearest hits (depth, object, part) and shadow tests of every kind of shape
    under every kind of transform, beside a plane that numpy tests, on rays that
    start apart and on rays through one point (a camera's)."""
    shapes = _shapes([name], TRANSFORMS[transform]) + [make_shape(
        Object(plane([0.0, 1.0, 0.2], -0.4), np.eye(4), Texture()))]
    numpy_loose, compiled = _both(shapes)
    rng = np.random.default_rng(5)
    origin, direction = _rays(rng, 4000, layout)
    camera = np.array([0.3, 0.4, -6.0])
    towards = layout(np.tile(camera, (4000, 1)))
    if name != "sphere":  # a quarter of the rays aimed at the shape's edges
        aimed = _edge_points(shapes[0], rng, 1000) - origin[:1000]
        direction[:1000] = aimed / np.linalg.norm(aimed, axis=1)[:, None]
    hits = 0
    for o, through in ((origin, None), (towards, camera)):
        d = direction
        expected = _nearest(numpy_loose, o, d, through)
        got = _nearest(compiled, o, d, through)
        for a, b in zip(expected, got):
            assert np.array_equal(a.view(np.int64) if a.dtype == float else a,
                                  b.view(np.int64) if b.dtype == float else b)
        hits += int(np.sum(expected[1] == 0))
        reach = rng.uniform(0.5, 8.0, size=len(o))
        blocked = [np.zeros(len(o), dtype=bool) for _ in range(2)]
        numpy_loose.block(o, d, 1e-3, reach, through, blocked[0])
        compiled.block(o, d, 1e-3, reach, through, blocked[1])
        assert np.array_equal(*blocked)
    assert compiled._compiled is not None and compiled._compiled.numpy_shapes == [1]
    assert hits > 200  # the shape itself is hit, not only the plane


def test_the_shadow_tests_keep_the_order_of_numpy_and_compiled_shapes():
    """A numpy shape between compiled ones: the shapes after it are tested only on
    the rays it leaves open, as in numpy."""
    shapes = _shapes(["sphere", "box"], np.eye(4))
    shapes.insert(1, make_shape(Object(plane([0.0, 0.0, 1.0], 0.5), np.eye(4), Texture())))
    shapes += _shapes(["triangle"], TRANSFORMS["moved"])
    numpy_loose, compiled = _both(shapes)
    origin, direction = _rays(np.random.default_rng(8), 3000, np.asfortranarray)
    reach = np.full(3000, 6.0)
    blocked = [np.zeros(3000, dtype=bool) for _ in range(2)]
    numpy_loose.block(origin, direction, 1e-3, reach, None, blocked[0])
    compiled.block(origin, direction, 1e-3, reach, None, blocked[1])
    assert np.array_equal(*blocked) and 0 < blocked[0].sum() < 3000
    assert [(run, len(rows)) for run, rows in compiled._compiled.runs] == [
        (True, 1), (False, 1), (True, 2)]


def test_a_transformed_shape_whose_rays_numpy_moves_otherwise_stays_numpys():
    """The loops move rays into a shape's space as OpenBLAS's 3x3 products round;
    where numpy's BLAS rounds otherwise, that shape is tested in numpy."""
    shape = _shapes(["box"], TRANSFORMS["similar"])[0]
    form = shape.shape.kernel_form()
    assert form.linear is not None

    def other_rounding(origin, direction):
        p, d = form.to_object(origin, direction)
        return np.nextafter(p, np.inf), d

    shape.shape.kernel_form = lambda: KernelForm(form.kind, form.values, form.offset,
                                                 form.linear, other_rounding)
    loose = LooseShapes([shape], np.arange(1), compiled=True)
    origin, direction = _rays(np.random.default_rng(2), 100, np.asfortranarray)
    _nearest(loose, origin, direction, None)
    assert loose._compiled is None  # nothing left to the loops: numpy tests the box


def test_shapes_without_a_kernel_form_never_load_the_loops():
    clipped = make_shape(ddrlang.parse(
        "intersection { sphere { 0, 1 } box { -0.5, 2 } pigment { rgb 1 } }").objects[0])
    loose = LooseShapes([clipped], np.arange(1))
    assert loose._undecided is False


@pytest.mark.povray
@pytest.mark.parametrize("name", ["showroom.ddr", "rotations.ddr", "cylinder.ddr"])
def test_a_render_on_the_loops_is_numpys_and_povrays(name, monkeypatch):
    """The whole render with the loops from the first ray: the same expressions as
    numpy's, and POV-Ray's picture."""
    path = (ROOT / "bench" / "scenes" / name if name == "showroom.ddr"
            else ROOT / "tests" / "scenes" / name)
    text = path.read_text()
    scene = ddrlang.parse(text, str(path), 96, 72)
    monkeypatch.setattr(renderer.loose, "COMPILED_AFTER", float("inf"))
    numpy_hash = expression_hash(render(scene, workers=1))
    monkeypatch.setattr(renderer.loose, "COMPILED_AFTER", 0)
    expressions = render(scene)
    assert expression_hash(expressions) == numpy_hash
    bad = disagreeing(expressions.evaluate(), render_povray(text, 96, 72).image)
    assert bad.sum() <= 0.001 * 96 * 72


def test_a_small_render_does_not_load_numba():
    """The examples render at the command's fitting size in numpy: numba's load would
    cost more than the loops save there."""
    code = ("import sys, ddrlang, renderer\n"
            "for name in ('brand', 'highlight', 'in_gamut', 'mirror', 'saturated', 'wide_gamut'):\n"
            "    scene = ddrlang.load(f'examples/{name}.pov')\n"
            "    renderer.render(scene, 320, 240)\n"
            "print('numba' in sys.modules)\n")
    run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, check=True, timeout=300)
    assert run.stdout.split() == ["False"]
