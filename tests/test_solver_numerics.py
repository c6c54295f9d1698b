"""The solver's numerical building blocks against plain dense references."""
from __future__ import annotations

import numpy as np
import pytest

from solver import FitStatus
import scipy.sparse as sp
from scipy.optimize import minimize, nnls

from fit_cases import dense_jacobian, spheres_case
from solver.colorimetry import delta_E_2000
from solver.constraints import nnls_wide, solve_qp
from solver.devices import get
from solver.gram import RowPatterns
from solver.metric import lab_metric
from solver.objective import Objective, colour_forms
from solver.problem import Problem


@pytest.fixture(scope="module", params=["srgb", "printer"])
def problem(request):
    expressions, scene = spheres_case(24, 18)
    return Problem.build(expressions, get(request.param))


def test_jacobian_vector_products_match_finite_differences(problem):
    z = problem.z0 * 0.9 + 0.01
    J = dense_jacobian(problem, z)
    G = problem.monomial_derivatives(z)
    dz = np.linspace(-1, 1, z.size).reshape(z.shape)
    assert np.allclose(problem.jvp(G, dz).ravel(), J @ dz.ravel(), rtol=1e-6, atol=1e-8)
    u = np.cos(np.arange(problem.pixel_count * 3)).reshape(-1, 3)
    assert np.allclose(problem.vjp(G, u).ravel(), J.T @ u.ravel(), rtol=1e-6, atol=1e-7)


def test_gauss_newton_matrix_in_monomial_space_equals_dense_JtQJ(problem):
    z = problem.z0
    J = dense_jacobian(problem, z).reshape(problem.pixel_count, 3, -1)
    metric = np.einsum("ni,nj->nij", *(2 * [np.sin(np.arange(problem.pixel_count * 3)
                                                    ).reshape(-1, 3)])) + np.eye(3)
    K = problem.channel_grams(metric)
    H = problem.gauss_newton(problem.monomial_derivatives(z), K)
    dense = np.einsum("nai,nab,nbj->ij", J, metric, J)
    assert np.allclose(H, dense, rtol=1e-6, atol=1e-8 * np.abs(dense).max())


def test_row_pattern_grams_equal_sparse_products():
    rng = np.random.default_rng(0)
    base = sp.random(400, 9, density=0.4, random_state=1, format="csr")
    repeated = [sp.csr_matrix(base[:20].toarray() * rng.random((20, 1))) for _ in range(30)]
    A = sp.vstack([base] + repeated).tocsr()
    weights = rng.random((A.shape[0], 3))
    rows = rng.random(A.shape[0]) > 0.4
    patterns = RowPatterns(A)
    assert patterns.groups and len(patterns.rest_rows)
    grams = patterns.gram(weights, rows)
    for i in range(3):
        expected = (A.T @ sp.diags(weights[:, i] * rows) @ A).toarray()
        assert np.allclose(grams[i], expected, rtol=1e-12, atol=1e-12)


def test_lab_metric_is_the_local_form_of_ciede2000():
    rng = np.random.default_rng(2)
    Lab = np.column_stack([rng.uniform(1, 99, 500), rng.uniform(-90, 90, 500), rng.uniform(-90, 90, 500)])
    Lab[:10, 1:] = 0.0  # greys
    d = rng.normal(size=Lab.shape) * 1e-4
    quadratic = np.sqrt(np.einsum("ni,nij,nj->n", d, lab_metric(Lab), d))
    assert np.allclose(quadratic, delta_E_2000(Lab, Lab + d), rtol=1e-3)


@pytest.mark.parametrize("n", [6, 120], ids=["few-variables", "many-variables"])
def test_qp_step_matches_a_general_solver(n):
    """Both NNLS paths of solve_qp (n + 1 rows below and above WIDE_NNLS_ROWS)."""
    rng = np.random.default_rng(3)
    B = rng.normal(size=(n, n))
    H, g = B @ B.T + 0.1 * np.eye(n), rng.normal(size=n)
    rows, rhs = rng.normal(size=(25, n)), rng.random(25) * 0.3
    lower, upper = np.full(n, -0.5), np.full(n, np.inf)
    upper[0] = 0.2
    step = solve_qp(H, g, rows, rhs, lower, upper)
    reference = minimize(lambda s: g @ s + 0.5 * s @ H @ s, np.zeros(n), jac=lambda s: g + H @ s,
                         constraints=[{"type": "ineq", "fun": lambda s: rhs - rows @ s,
                                       "jac": lambda s: -rows}],
                         bounds=[(-0.5, 0.2)] + [(-0.5, None)] * (n - 1), method="SLSQP",
                         options={"ftol": 1e-15, "maxiter": 500}).x
    assert np.allclose(step, reference, atol=1e-6)
    assert np.all(rows @ step <= rhs + 1e-12)


def wide_nnls_cases():
    """(A, b): few rows, many columns, as the QP's least-distance programs have;
    with repeated columns, scales from 1e-3 to 1e3, and exact and inexact fits."""
    rng = np.random.default_rng(11)
    for case in range(60):
        k, m = int(rng.integers(2, 40)), int(rng.integers(1, 3000))
        A = rng.normal(size=(k, m)) * [1e-3, 1.0, 1e3][case % 3]
        if case % 4 == 0:
            A[:, : m // 2] = A[:, [0]]
        b = -np.abs(A).sum(axis=1) if case % 5 == 0 else rng.normal(size=k)
        yield A, b
    yield np.zeros((4, 10)), np.ones(4)
    yield np.ones((3, 0)), np.ones(3)


@pytest.mark.parametrize("A, b", list(wide_nnls_cases()))
def test_wide_nnls_solves_what_scipy_solves(A, b):
    x, finished = nnls_wide(A, b, maxiter=50 * (len(b) + 1))
    assert finished
    reference = nnls(A, b, maxiter=50 * (len(b) + 1) + 10 * A.shape[1])[0] if A.size else x
    scale = np.abs(A).max(initial=1.0) * np.linalg.norm(b)
    assert np.all(x >= 0)
    assert np.linalg.norm(A @ x - b) <= np.linalg.norm(A @ reference - b) + 1e-12 * scale
    assert (A.T @ (b - A @ x)).max(initial=0.0) <= 1e-12 * scale  # no column would lower it


def test_wide_nnls_says_when_its_iteration_limit_stopped_it():
    A, b = np.eye(3), np.ones(3)  # three positive entries: three steps
    assert not nnls_wide(A, b, maxiter=2)[1]
    x, finished = nnls_wide(A, b, maxiter=4)
    assert finished and np.allclose(x, 1.0)


@pytest.mark.parametrize("device_name", ["srgb", "p3", "printer"])
def test_halfspaces_agree_with_the_device_gamut(device_name):
    device = get(device_name)
    gamut = device.halfspaces()
    x = np.random.default_rng(4).uniform(-0.2, 1.2, size=(5000, 3))
    assert np.array_equal(gamut.slack(x) <= 1e-9, device.contains(x))


@pytest.mark.parametrize("device_name", ["srgb", "printer"])
def test_slack_is_the_largest_facet_slack(device_name):
    gamut = get(device_name).halfspaces()
    x = np.random.default_rng(5).uniform(-0.2, 1.2, size=(5000, 3))
    np.testing.assert_allclose(gamut.slack(x), gamut.facet_slacks(x).max(axis=1), rtol=0,
                               atol=1e-15)


@pytest.mark.parametrize("device_name", ["srgb", "printer"])
def test_device_functions_in_parallel_chunks_equal_one_call(device_name):
    from solver.constraints import TASK_ROWS, in_chunks

    device = get(device_name)
    x = np.random.default_rng(6).uniform(-0.2, 1.2, size=(3 * TASK_ROWS + 5, 3))
    projected = device.project(x)
    assert np.array_equal(in_chunks(device.project, x), projected)
    assert np.array_equal(in_chunks(device.delta_e, x, projected), device.delta_e(x, projected))
    assert np.array_equal(in_chunks(device.to_lab, x), device.to_lab(x))


def test_device_functions_in_chunks_on_one_cpu_equal_one_call(monkeypatch):
    from solver import constraints

    monkeypatch.setattr(constraints, "cpu_count", lambda: 1)
    device = get("printer")
    x = np.random.default_rng(7).uniform(-0.2, 1.2, size=(2 * constraints.TASK_ROWS + 3, 3))
    assert np.array_equal(constraints.in_chunks(device.project, x), device.project(x))


def test_qp_with_contradictory_rows_raises_infeasible_step():
    from solver.constraints import InfeasibleStep

    rows = np.array([[1.0, 0.0], [-1.0, 0.0]])
    with pytest.raises(InfeasibleStep):
        solve_qp(np.eye(2), np.zeros(2), rows, np.array([-1.0, -1.0]), np.full(2, -np.inf),
                 np.full(2, np.inf))


def test_ddr_falls_back_to_a_penalised_step_when_the_qp_has_no_solution(monkeypatch):
    from solver import ddr, fit
    from solver.constraints import InfeasibleStep

    def no_solution(*args, **kwargs):
        raise InfeasibleStep("forced")

    monkeypatch.setattr(ddr, "solve_qp", no_solution)
    expressions, scene = spheres_case(24, 18)
    result = fit(expressions, get("srgb"))
    assert result.final.max_de < 0.5 * result.initial.max_de
    assert np.isfinite(result.values).all()


def test_bounded_step_keeps_a_component_whose_bounds_have_no_width():
    """A trust region shrunk to nothing on one component (lower == upper) fixes it
    there; BVLS alone refuses such bounds."""
    from solver.penalty import bounded_step

    H, g = np.array([[2.0, 0.5], [0.5, 1.0]]), np.array([-4.0, -1.0])
    step = bounded_step(H, g, np.array([0.25, -1.0]), np.array([0.25, 1.0]), 1e-9)
    assert step[0] == 0.25
    # the free component minimises the quadratic with the other one fixed
    assert step[1] == pytest.approx(-(g[1] + H[1, 0] * 0.25) / H[1, 1], rel=1e-6)


def test_a_trust_region_shrunk_to_nothing_ends_the_fit_with_a_status(monkeypatch):
    """Weights that scale the model by 1e150 once drove the fallback step to bounds of
    no width; the fit must end with a status and finite values, not raise."""
    from solver import fit, objective

    monkeypatch.setattr(objective, "checked_weights", lambda weights, problem: weights)
    expressions, scene = spheres_case(24, 18)
    result = fit(expressions, get("srgb"), change_weights=np.full(24 * 18, 1e150))
    assert result.status in {FitStatus.CONVERGED, FitStatus.STALLED} and np.isfinite(result.values).all()


@pytest.mark.parametrize("device_name", ["srgb", "printer"])
def test_objective_gradient_matches_finite_differences(device_name):
    device = get(device_name)
    problem = Problem.build(spheres_case(24, 18)[0], device)
    objective = Objective(problem, device)
    z = problem.z0 * np.array([0.8, 0.9, 1.05])
    _, g = objective.model(z, problem.monomial_derivatives(z))
    numeric = np.zeros(z.size)
    for j in range(z.size):
        step = np.zeros(z.size)
        step[j] = 1e-6
        numeric[j] = (objective.value(z + step.reshape(z.shape))
                      - objective.value(z - step.reshape(z.shape))) / 2e-6
    assert np.allclose(g, numeric, rtol=1e-5, atol=1e-8 * np.abs(numeric).max())


@pytest.mark.parametrize("reflectance, beta", [(False, 1e6), (True, 3.0)])
def test_colour_form_prices_chromaticity_beta_times_intensity(reflectance, beta):
    v0 = np.array([[1.6, 1.5, 1.4]])
    form = colour_forms(v0, np.array([reflectance]), np.array([2.0]), hue_cost=1e6,
                        reflectance_hue_cost=3.0)[0]
    u = v0[0] / np.linalg.norm(v0[0])
    across = np.cross(u, [0.0, 0.0, 1.0])
    across /= np.linalg.norm(across)
    assert np.allclose(form, form.T)
    assert np.isclose(across @ form @ across, beta * (u @ form @ u))
    scale = 1.0 if reflectance else 1.6  # a light's own size: its largest component
    assert np.isclose(u @ form @ u, 2.0 / scale ** 2)  # the weight multiplies the whole form


def test_colour_form_of_a_black_colour_is_finite_and_euclidean():
    forms = colour_forms(np.zeros((2, 3)), np.array([False, True]), np.ones(2), hue_cost=1e6,
                         reflectance_hue_cost=3.0)
    assert np.isfinite(forms).all()
    for form in forms:
        assert np.allclose(form, form[0, 0] * np.eye(3)) and form[0, 0] > 0
    assert np.allclose(forms[1], np.eye(3))  # a black reflectance: scale 1, no hue to keep
