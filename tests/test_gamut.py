"""solver.gamut.ConvexPolytope: hull structure and the exact projection.

The projection is checked against a generic solver that knows nothing of the
hull: non-negative least squares over the *input points* (Lawson and Hanson,
1974), min |P^T w - x| with w >= 0 and sum w = 1, then polished onto the
affine hull of the points NNLS selects.
"""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import nnls

from solver import devices
from solver.gamut import BATCH, ConvexPolytope

CUBE_CORNERS = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float)


def reference_projection(points, x, weight=1e5):
    """Nearest point of conv(points) to x by NNLS (a generic solver)."""
    system = np.vstack([points.T, weight * np.ones(len(points))])
    w, _ = nnls(system, np.r_[x, weight], maxiter=50 * len(points))
    support = points[w > 1e-12]
    # The weighted sum-to-one row leaves an O(1/weight^2) error; the exact
    # answer is the nearest point of the affine hull of the support.
    origin = support[0]
    directions = support[1:] - origin
    if len(directions) == 0:
        return origin
    u, s, _ = np.linalg.svd(directions.T, full_matrices=False)
    basis = u[:, s > 1e-10 * s[0]]
    return origin + basis @ (basis.T @ (x - origin))


def printer_points():
    return devices.get("printer").patches_XYZ


def random_points():
    return np.random.default_rng(7).normal(size=(40, 3))


POLYTOPES = {
    "printer": printer_points,
    "gaussian40": random_points,
    "cube": lambda: CUBE_CORNERS,
}


@pytest.fixture(scope="module", params=sorted(POLYTOPES))
def case(request):
    points = POLYTOPES[request.param]()
    return points, ConvexPolytope(points)


def sample_around(points, n, seed, spread=1.0):
    """Points in the bounding box of ``points`` grown by ``spread`` times its size."""
    low, high = points.min(axis=0), points.max(axis=0)
    size = high - low
    return np.random.default_rng(seed).uniform(low - spread * size, high + spread * size, (n, 3))


def test_cube_hull_merges_coplanar_triangles():
    cube = ConvexPolytope(CUBE_CORNERS)
    assert (len(cube.vertices), len(cube.edges), len(cube.normals)) == (8, 12, 6)
    assert cube.triangles == 12


def test_euler_characteristic(case):
    _, polytope = case
    assert len(polytope.vertices) - len(polytope.edges) + len(polytope.normals) == 2


def test_every_input_point_is_inside(case):
    points, polytope = case
    assert polytope.slack(points).max() <= 1e-12


def test_projection_equals_generic_solver(case):
    points, polytope = case
    x = sample_around(points, 2500, seed=1)
    got = polytope.project(x)
    expected = np.array([reference_projection(points, xi) for xi in x])
    assert (polytope.slack(x) > 0).mean() > 0.5  # the sample is mostly outside
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)


def test_projection_of_points_near_the_surface_equals_generic_solver(case):
    points, polytope = case
    rng = np.random.default_rng(2)
    surface = polytope.project(sample_around(points, 500, seed=3))
    x = surface + rng.normal(size=surface.shape) * rng.choice([1e-11, 1e-8, 1e-4], (500, 1))
    expected = np.array([reference_projection(points, xi) for xi in x])
    np.testing.assert_allclose(polytope.project(x), expected, rtol=0, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), count=st.integers(4, 60),
       flatness=st.sampled_from([1.0, 1e-2, 1e-4]))
def test_random_hulls_project_like_the_generic_solver(seed, count, flatness):
    """Random point clouds, some nearly flat (thin slivers, tiny dihedral angles)."""
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(count, 3)) * [1.0, 1.0, flatness]
    polytope = ConvexPolytope(points)
    x = sample_around(points, 40, seed=seed + 1)
    expected = np.array([reference_projection(points, xi) for xi in x])
    np.testing.assert_allclose(polytope.project(x), expected, rtol=0, atol=1e-9)


def test_projection_satisfies_kkt(case):
    """x - p lies in the normal cone at p: (x - p) . (q - p) <= 0 for every vertex q."""
    points, polytope = case
    x = sample_around(points, 5000, seed=4, spread=3.0)
    p = polytope.project(x)
    inner = np.einsum("nj,nvj->nv", x - p, polytope.vertices[None] - p[:, None])
    scale = 1.0 + np.abs(x).max(axis=1, keepdims=True)
    assert inner.max() <= 1e-9
    assert (polytope.slack(p) <= 1e-12 * scale[:, 0]).all()


def test_inside_points_are_unchanged(case):
    points, polytope = case
    w = np.random.default_rng(5).dirichlet(np.ones(len(points)), 3000)
    inside = w @ points
    assert np.array_equal(polytope.project(inside), inside)


def test_projection_is_idempotent(case):
    points, polytope = case
    p = polytope.project(sample_around(points, 5000, seed=6, spread=2.0))
    assert np.array_equal(polytope.project(p), p)


def test_cube_projection_is_clipping():
    x = np.random.default_rng(8).uniform(-2, 3, (5000, 3))
    np.testing.assert_allclose(ConvexPolytope(CUBE_CORNERS).project(x), np.clip(x, 0, 1),
                               rtol=0, atol=1e-12)


@pytest.mark.parametrize("scale", [50.0, 1e3, 1e6, 1e9])
def test_far_points_project_into_the_polytope(case, scale):
    points, polytope = case
    x = np.random.default_rng(9).normal(size=(2000, 3)) * scale
    p = polytope.project(x)
    assert np.isfinite(p).all()
    assert polytope.slack(p).max() <= 1e-12
    # far away the projection is the vertex extreme in the direction of x
    extreme = polytope.vertices[(x @ polytope.vertices.T).argmax(axis=1)]
    assert np.mean(np.all(np.abs(p - extreme) < 1e-6 * (1 + np.abs(extreme)), axis=1)) > 0.9


def test_chunked_projection_equals_rowwise():
    polytope = ConvexPolytope(printer_points())
    x = sample_around(printer_points(), 2 * BATCH + 17, seed=10)  # several batches and chunks
    whole = polytope.project(x)
    rows = np.array([polytope.project(xi) for xi in x[::97]])
    np.testing.assert_allclose(whole[::97], rows, rtol=0, atol=1e-15)


def test_shape_is_preserved():
    polytope = ConvexPolytope(CUBE_CORNERS)
    x = np.random.default_rng(11).uniform(-1, 2, (4, 5, 3))
    assert polytope.project(x).shape == (4, 5, 3)
    assert polytope.contains(x).shape == (4, 5)


@pytest.mark.parametrize("bad", [[np.nan, 0, 0], [0, np.inf, 0], [0, 0, -np.inf]])
def test_non_finite_points_are_rejected(bad):
    with pytest.raises(ValueError, match="NaN or infinite"):
        ConvexPolytope(CUBE_CORNERS).project(np.array([[0.5, 0.5, 0.5], bad]))


def test_flat_point_sets_are_rejected():
    with pytest.raises(ValueError, match="do not span a solid"):
        ConvexPolytope(CUBE_CORNERS * [1, 1, 0])


def test_wrong_shape_is_rejected():
    with pytest.raises(ValueError, match="shape"):
        ConvexPolytope(CUBE_CORNERS).project(np.zeros((5, 2)))


@pytest.mark.parametrize("tol, expected", [(0.0, [True, False]), (0.2, [True, True])])
def test_contains_tolerance(tol, expected):
    cube = ConvexPolytope(CUBE_CORNERS)
    assert cube.contains([[1.0, 0.5, 0.0], [1.1, 0.5, 0.5]], tol).tolist() == expected


def test_ray_interval_through_cube():
    cube = ConvexPolytope(CUBE_CORNERS)
    assert cube.ray_interval([1, 1, 1], origin=[-1, -1, -1]) == pytest.approx((1.0, 2.0))
    with pytest.raises(ValueError, match="misses"):
        cube.ray_interval([1, 0, 0], origin=[0, 5, 0])
