"""The solver under a gamma transfer (docs/povray-shading.md, "Gamma").

A scene whose light POV-Ray writes as ``T(P)`` of the shading polynomial P
(``assumed_gamma G``: ``max(P, 0)^G``; gamma correction off: sRGB decoding)
is fitted on those pixels: the derivatives carry ``T'(P)`` by the chain rule,
checked here against finite differences of ``Problem.pixels``, and every
method still reaches the tolerance on the transferred picture without NaN,
including where ``T'`` is 0 or infinite (P = 0) and where P is above 1.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from fit_cases import build, colour, dense_jacobian, ramp, spheres_case
from renderer.expressions import SLOPE_FLOOR, SRGB_KNEE, Transfer
from solver import FitStatus, fit
from solver.constraints import pixel_rows
from solver.devices import get
from solver.objective import Objective
from solver.problem import Problem

TRANSFERS = [Transfer("power", 2.2), Transfer("power", 1.8), Transfer("power", 0.5),
             Transfer("srgb")]
IDS = ["gamma2.2", "gamma1.8", "gamma0.5", "srgb"]


def with_transfer(expressions, transfer):
    return replace(expressions, transfer=transfer)


@pytest.mark.parametrize("transfer", TRANSFERS, ids=IDS)
def test_transfer_slope_is_its_derivative_and_finite(transfer):
    v = np.array([-0.3, -0.01, 0.0, 1e-9, 2e-3, 0.03, 0.04045, 0.2, 0.8, 1.0, 1.7, 40.0])
    with np.errstate(all="raise"):
        values, slopes = transfer.apply(v), transfer.slope(v)
    assert np.isfinite(values).all() and np.isfinite(slopes).all() and (slopes > 0).all()
    assert (np.diff(values) >= 0).all()  # monotone
    smooth = (v >= SLOPE_FLOOR * 2) & (v != SRGB_KNEE)  # the sRGB curve has a corner there
    h = 1e-7
    numeric = (transfer.apply(v + h) - transfer.apply(v - h)) / (2 * h)
    assert np.allclose(slopes[smooth], numeric[smooth], rtol=1e-5)


@pytest.fixture(scope="module", params=[(t, d) for t in TRANSFERS for d in ("srgb", "printer")],
                ids=[f"{i}-{d}" for i in IDS for d in ("srgb", "printer")])
def problem(request):
    transfer, device = request.param
    expressions, _ = spheres_case(24, 18)
    return Problem.build(with_transfer(expressions, transfer), get(device))


def test_products_under_the_transfer_match_finite_differences(problem):
    z = problem.z0 * 0.9 + 0.01
    J = dense_jacobian(problem, z)
    G, slope = problem.monomial_derivatives(z), problem.slopes(z)
    dz = np.linspace(-1, 1, z.size).reshape(z.shape)
    assert np.allclose(problem.jvp(G, dz, slope).ravel(), J @ dz.ravel(), rtol=1e-5, atol=1e-7)
    u = np.cos(np.arange(problem.pixel_count * 3)).reshape(-1, 3)
    assert np.allclose(problem.vjp(G, u, slope=slope).ravel(), J.T @ u.ravel(), rtol=1e-5,
                       atol=1e-6)
    rows = np.arange(0, problem.pixel_count, 7)
    assert np.allclose(problem.vjp(G, u[rows], rows=rows, slope=slope).ravel(),
                       J.reshape(-1, 3, z.size)[rows].reshape(-1, z.size).T @ u[rows].ravel(),
                       rtol=1e-5, atol=1e-6)
    normals = np.array([[0.6, 0.0, 0.8], [0.0, -1.0, 0.0]])
    facets = rows % 2
    expected = np.einsum("nj,njv->nv", normals[facets], J.reshape(-1, 3, z.size)[rows])
    assert np.allclose(pixel_rows(problem, G, normals, rows, facets, slope), expected,
                       rtol=1e-5, atol=1e-7)
    metric = np.einsum("ni,nj->nij", *(2 * [np.sin(np.arange(problem.pixel_count * 3)
                                                    ).reshape(-1, 3)])) + np.eye(3)
    H = problem.gauss_newton(G, problem.channel_grams(metric, slope=slope))
    Jp = J.reshape(problem.pixel_count, 3, -1)
    dense = np.einsum("nai,nab,nbj->ij", Jp, metric, Jp)
    assert np.allclose(H, dense, rtol=1e-5, atol=1e-7 * np.abs(dense).max())


def test_objective_gradient_under_the_transfer_matches_finite_differences(problem):
    device = get("printer") if problem.b.any() else get("srgb")
    objective = Objective(problem, device)
    z = problem.z0 * np.array([0.8, 0.9, 1.05])
    _, g = objective.model(z, problem.monomial_derivatives(z), problem.slopes(z))
    numeric = np.zeros(z.size)
    for j in range(z.size):
        step = np.zeros(z.size)
        step[j] = 1e-6
        numeric[j] = (objective.value(z + step.reshape(z.shape))
                      - objective.value(z - step.reshape(z.shape))) / 2e-6
    assert np.abs(g).max() > 0
    assert np.allclose(g, numeric, rtol=1e-4, atol=1e-6 * np.abs(numeric).max())


@pytest.mark.parametrize("method", ["ddr", "paper", "penalty"])
@pytest.mark.parametrize("transfer", TRANSFERS, ids=IDS)
def test_every_method_fits_the_transferred_picture(transfer, method):
    expressions, scene = spheres_case(32, 24, light=1.6)
    expressions = with_transfer(expressions, transfer)
    device = get("printer")
    with np.errstate(all="raise"):
        result = fit(expressions, device, method=method, max_iter=400)
    assert np.isfinite(result.values).all()
    if method == "paper":  # the baseline may stall; it must not break
        assert result.status in {FitStatus.CONVERGED, FitStatus.STALLED}
        return
    assert result.status == FitStatus.CONVERGED, result.message
    assert result.final.max_de <= 0.5
    assert result.initial.max_de > 1.0  # there was work to do


STIFF_TRANSFERS = [Transfer("power", 2.2), Transfer("power", 0.5), Transfer("srgb")]


@pytest.mark.parametrize("lamp", [10.0, 30.0, 100.0])
@pytest.mark.parametrize("ink", [(0.9, 0.0, 0.0), (0.0, 0.5, 0.0), (0.3, 0.0, 0.9)])
@pytest.mark.parametrize("transfer", STIFF_TRANSFERS, ids=["gamma2.2", "gamma0.5", "srgb"])
def test_saturated_and_bright_pixels_under_the_transfer(transfer, ink, lamp):
    """Stiff cases: a saturated ink with channels at 0 (where the power law's slope
    is 0 or infinite), under a lamp far above 1, beside tiny coefficients and a
    dust colour of 1e-6 lit 1e4 times; the printer's gamut excludes the ink's
    pixels, so a zero channel must rise or the lamp dim."""
    n = 40
    pixels = np.arange(n)
    colours = [colour("Lamp", lamp, "light"), colour("Ink", ink), colour("Paper", 0.9),
               colour("Dust", 1e-6)]
    regions = [(pixels[:10], [(("Lamp", "Ink"), ramp(10, 0.1, 1.0))]),
               (pixels[10:30], [(("Lamp", "Paper"), ramp(20, 0.01, 0.05)),
                                (("Dust",), 1e-3)]),
               (pixels[30:], [(("Lamp", "Dust"), 1e4)])]
    expressions, _ = build(colours, regions, width=n, height=1)
    expressions = with_transfer(expressions, transfer)
    with np.errstate(all="raise"):
        result = fit(expressions, get("printer"), max_iter=200)
    assert np.isfinite(result.values).all()
    assert result.status == FitStatus.CONVERGED, result.message
    assert result.initial.max_de > 1.0 and result.final.max_de <= 0.5


def test_linear_light_is_bitwise_the_old_computation():
    """assumed_gamma 1: no slopes, the monomial-space route, the same numbers."""
    expressions, _ = spheres_case(24, 18)
    problem = Problem.build(expressions, get("printer"))
    assert problem.transfer.is_identity and problem.slopes(problem.z0) is None
    z = problem.z0 * 0.9
    mono = problem.monomial_values(problem.values(z))
    assert np.array_equal(problem.pixels(z), problem.A @ (mono @ problem.M.T) + problem.b)
