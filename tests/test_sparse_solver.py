"""The solver's sparse path (many colour variables, ``solver.problem.SPARSE_VARIABLES``)
against its dense path: the same QP steps, the same fits."""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

import ddrlang
from bench.scaling import generated_scene
from renderer import render
from solver import FitStatus, constraints, fit, problem as problem_module
from solver.constraints import InfeasibleStep, solve_qp
from solver.devices import get
from solver.problem import Problem


def random_qp(n: int, m: int, feasible: bool, seed: int):
    """A strictly convex QP in n unknowns with m sparse rows (a few unknowns each, as
    a pixel's row touches the colours that reach it) and a box, all met by one point
    and many of them active at the minimum; ``feasible=False`` adds two rows that
    contradict each other."""
    rng = np.random.default_rng(seed)
    B = sp.random(n, n, density=min(1.0, 4.0 / n), random_state=seed)
    H = (B @ B.T + sp.diags(rng.uniform(0.01, 2.0, n))).tocsr()
    rows = sp.random(m, n, density=min(1.0, 3.0 / n), random_state=seed + 1).tocsr()
    inside = rng.uniform(-0.4, 0.4, n)  # a point within the box that meets every row
    rhs = rows @ inside + rng.uniform(0.0, 0.3, m)
    if not feasible:
        row = sp.csr_matrix(np.eye(n)[:1])
        rows, rhs = sp.vstack([rows, row, -row]).tocsr(), np.concatenate([rhs, [-1.0, -1.0]])
    lower, upper = -rng.uniform(0.5, 2.0, n), rng.uniform(0.5, 2.0, n)
    upper[::5] = np.inf  # unbounded components (lights)
    return H, rng.normal(size=n) * 3.0, rows, rhs, lower, upper


@pytest.mark.parametrize("n, m, seed", [(6, 4, 1), (12, 30, 2), (30, 80, 3), (90, 300, 4),
                                        (300, 900, 5)])
def test_sparse_qp_step_equals_the_dense_one(n, m, seed):
    H, g, rows, rhs, lower, upper = random_qp(n, m, True, seed)
    dense = solve_qp(H.toarray(), g, rows.toarray(), rhs, lower, upper)
    step = solve_qp(H, g, rows, rhs, lower, upper)
    assert np.all(np.isfinite(step))
    assert np.abs(step - dense).max() <= 1e-9 * (1.0 + np.abs(dense).max())
    assert (rows @ step - rhs).max() <= 1e-9 and np.all(step >= lower - 1e-12)


def facet_rows(n: int, pixels: int, facets: int, seed: int) -> sp.csr_matrix:
    """Rows as a gamut's: each pixel touches a few unknowns (its colours' channels)
    and has one row per facet near it, all on the same columns, with the facets'
    own coefficients; one pixel's row has a zero entry, so rows of one length differ."""
    rng = np.random.default_rng(seed)
    blocks = []
    for p in range(pixels):
        width = int(rng.integers(1, min(n, 7) + 1))
        columns = np.sort(rng.choice(n, width, replace=False))
        values = rng.normal(size=(int(rng.integers(1, facets + 1)), width))
        if p == 0 and width > 1:
            values[0, 0] = 0.0
        block = np.zeros((len(values), n))
        block[:, columns] = values
        blocks.append(block)
    return sp.csr_matrix(np.vstack(blocks))


@pytest.mark.parametrize("n, pixels, facets, seed", [(5, 3, 2, 11), (20, 40, 6, 12),
                                                     (60, 150, 20, 13)])
def test_newton_system_solves_the_explicit_product(n, pixels, facets, seed):
    from solver import _interior_point_kernel as kernel

    rows = facet_rows(n, pixels, facets, seed)
    C = sp.vstack([rows, sp.csr_matrix((1, n)), sp.identity(n, format="csr")]).tocsr()
    H = random_qp(n, 1, True, seed)[0].tocsc()
    rng = np.random.default_rng(seed)
    w, r = rng.uniform(1e-6, 1e3, C.shape[0]), rng.normal(size=n)
    expected = np.linalg.solve((H + C.T @ sp.diags(w) @ C).toarray(), r)
    newton = constraints.NewtonSystem(H, C, kernel)
    assert kernel.factorise(newton.arrays, w[newton.row_order])  # the weights of its rows
    got = kernel.solve_factorised(newton.arrays, r)
    assert np.abs(got - expected).max() <= 1e-13 * np.abs(expected).max()


@pytest.mark.parametrize("n, pixels, facets, seed", [(12, 20, 4, 21), (90, 200, 12, 22)])
def test_sparse_step_with_facet_rows_equals_the_dense_one(n, pixels, facets, seed):
    H, g, _, _, lower, upper = random_qp(n, 1, True, seed)
    rows = facet_rows(n, pixels, facets, seed)
    rhs = rows @ np.random.default_rng(seed).uniform(-0.3, 0.3, n) + 0.05
    dense = solve_qp(H.toarray(), g, rows.toarray(), rhs, lower, upper)
    step = solve_qp(H, g, rows, rhs, lower, upper)
    assert np.abs(step - dense).max() <= 1e-9 * (1.0 + np.abs(dense).max())
    assert (rows @ step - rhs).max() <= 1e-9  # some rows are active: the test has teeth
    assert np.sum(rows @ step - rhs > -1e-9) >= 2


@pytest.mark.parametrize("values, keys, count", [
    ([3.0, 1.0, 2.0], [0, 1, 2], 2), ([1.0, 1.0, 1.0, 0.5], [7, 3, 5, 1], 2),
    ([2.0, 1.0, 1.0, 1.0, 0.0], [0, 9, 4, 6, 1], 3), ([0.5, 0.5], [1, 0], 5)])
def test_the_most_violated_rows_are_those_of_a_full_sort(values, keys, count):
    from solver.ddr import _largest

    values, keys = np.array(values), np.array(keys)
    assert np.array_equal(_largest(values, keys, count), np.lexsort((keys, -values))[:count])
    rng = np.random.default_rng(count)
    many = rng.integers(0, 50, 5000).astype(float)  # many ties at the cut
    order = rng.permutation(5000)
    assert np.array_equal(_largest(many, order, 700), np.lexsort((order, -many))[:700])


@pytest.mark.parametrize("n, m, seed", [(6, 4, 6), (40, 100, 7)])
def test_contradicting_rows_are_infeasible_on_both_paths(n, m, seed):
    H, g, rows, rhs, lower, upper = random_qp(n, m, False, seed)
    with pytest.raises(InfeasibleStep):
        solve_qp(H.toarray(), g, rows.toarray(), rhs, lower, upper)
    with pytest.raises(InfeasibleStep):
        solve_qp(H, g, rows, rhs, lower, upper)


@pytest.fixture(scope="module")
def generated():
    """Expressions of the generated scene (lamp, floor, spheres) by number of colours
    and ``assumed_gamma``."""
    cache = {}

    def get_expressions(colours: int, gamma: float = 1.0):
        if (colours, gamma) not in cache:
            text = generated_scene(colours).replace("assumed_gamma 1.0", f"assumed_gamma {gamma}")
            scene = ddrlang.parse(text, filename="generated.ddr", width=80, height=60)
            cache[colours, gamma] = render(scene, 80, 60)
        return cache[colours, gamma]
    return get_expressions


def test_sparse_monomial_derivatives_and_values_equal_the_basis(generated):
    expressions = generated(12)
    problem = Problem.build(expressions, get("printer"))
    z = problem.z0 * 0.8 + 0.05
    z[0, 1] = 0.0  # an exact zero: slopes without division
    values = problem.values(z)
    assert np.allclose(problem.monomial_values(values), expressions.basis.values(values),
                       rtol=1e-14, atol=0)
    assert np.allclose(problem.monomial_derivatives(z).toarray(),
                       expressions.basis.derivatives(values, problem.columns), rtol=1e-14, atol=0)


@pytest.mark.parametrize("colours, device, gamma, method", [
    (10, "srgb", 1.0, "ddr"), (10, "printer", 1.0, "ddr"), (25, "srgb", 1.0, "ddr"),
    (40, "printer", 1.0, "ddr"), (60, "srgb", 1.0, "ddr"),
    (12, "srgb", 2.2, "ddr"), (25, "printer", 2.2, "ddr"),  # a gamma transfer: models per iterate
    (10, "printer", 1.0, "penalty")])  # the paper's pseudo-inverse is dense on both
def test_sparse_and_dense_fits_agree(generated, monkeypatch, colours, device, gamma, method):
    expressions = generated(colours, gamma)
    calls = []
    gauss_newton = Problem.gauss_newton

    def counted(self, G, K):
        H = gauss_newton(self, G, K)
        calls.append(sp.issparse(H))
        return H

    monkeypatch.setattr(Problem, "gauss_newton", counted)
    results = {}
    for path, threshold in (("dense", 10 ** 9), ("sparse", 1)):
        monkeypatch.setattr(problem_module, "SPARSE_VARIABLES", threshold)
        calls.clear()
        results[path] = fit(expressions, get(device), method=method, max_iter=200)
        assert calls and all(calls) == (path == "sparse")  # each path really ran
    dense, sparse = results["dense"], results["sparse"]
    assert dense.status == sparse.status == FitStatus.CONVERGED
    assert dense.iterations == sparse.iterations
    assert np.abs(sparse.values - dense.values).max() <= 1e-6


def test_a_sparse_fit_takes_its_qp_steps_by_interior_point(generated, monkeypatch):
    calls = []
    interior_point = constraints.interior_point_qp

    def counted(*args):
        calls.append(1)
        return interior_point(*args)

    monkeypatch.setattr(constraints, "interior_point_qp", counted)
    monkeypatch.setattr(problem_module, "SPARSE_VARIABLES", 1)
    assert fit(generated(10), get("srgb")).status == FitStatus.CONVERGED
    assert calls
