"""PixelExpressions: evaluation, derivatives and Jacobian products (docs/renderer.md, "API")."""
from dataclasses import replace

import numpy as np
import pytest
import scipy.sparse as sp

from renderer.expressions import PixelExpressions, Symbol, Transfer

MONOMIALS = [(0,), (0, 1), (1, 1, 2), (0, 0, 0), (2,), ()]


@pytest.fixture
def expressions():
    rng = np.random.default_rng(7)
    A = sp.random(30, len(MONOMIALS), density=0.5, format="csr", random_state=3)
    values = rng.uniform(0.1, 1.5, (3, 3))
    values[1, 0] = 0.0  # derivatives must stay exact at zero
    symbols = tuple(Symbol(id=sid, name=name, value=value, variable=name is not None)
                    for sid, name, value in zip([4, 9, 11], ["A", None, "C"], values))
    return PixelExpressions(width=6, height=5, symbols=symbols,
                            monomials=MONOMIALS, coefficients=A)


def dense_jacobian(e: PixelExpressions, channel: int) -> np.ndarray:
    """pixels x symbols for one channel, the slow way."""
    return e.coefficients.toarray() @ e.monomial_derivatives()[:, :, channel]


def test_monomial_values_are_products_of_the_symbols(expressions):
    v = expressions.values
    expected = np.array([np.prod([v[s] for s in m], axis=0) if m else np.ones(3)
                         for m in MONOMIALS])
    np.testing.assert_allclose(expressions.monomial_values(), expected, rtol=1e-15)


def test_monomial_exponents_count_repetitions(expressions):
    E = expressions.monomial_exponents()
    assert E.tolist() == [[1, 0, 0], [1, 1, 0], [0, 2, 1], [3, 0, 0], [0, 0, 1], [0, 0, 0]]


def test_monomial_derivatives_match_finite_differences(expressions):
    v = expressions.values
    D = expressions.monomial_derivatives()
    step = 1e-7
    for s in range(3):
        for c in range(3):
            shifted = v.copy()
            shifted[s, c] += step
            numeric = (expressions.monomial_values(shifted) - expressions.monomial_values(v)) / step
            np.testing.assert_allclose(D[:, s, c], numeric[:, c], atol=1e-6)
            other = [d for d in range(3) if d != c]
            np.testing.assert_array_equal(numeric[:, other], 0.0)  # channels never mix


def test_evaluate_is_one_sparse_product_per_image(expressions):
    image = expressions.evaluate()
    assert image.shape == (5, 6, 3)
    flat = expressions.coefficients.toarray() @ expressions.monomial_values()
    np.testing.assert_allclose(image.reshape(-1, 3), flat, rtol=1e-14)


def test_jacobian_products_agree_with_the_dense_jacobian(expressions):
    rng = np.random.default_rng(1)
    direction = rng.normal(size=(3, 3))
    residual = rng.normal(size=(30, 3))
    Jd = expressions.jacobian_times(direction)
    JTr = expressions.jacobian_transpose_times(residual)
    for c in range(3):
        J = dense_jacobian(expressions, c)
        np.testing.assert_allclose(Jd[:, c], J @ direction[:, c], atol=1e-12)
        np.testing.assert_allclose(JTr[:, c], J.T @ residual[:, c], atol=1e-12)


def test_gram_is_AtA_and_computed_once(expressions):
    G = expressions.gram()
    A = expressions.coefficients.toarray()
    np.testing.assert_allclose(G, A.T @ A, rtol=1e-14)
    assert expressions.gram() is G


def test_save_load_round_trip(expressions, tmp_path):
    expressions.save(tmp_path / "e.npz")
    loaded = PixelExpressions.load(tmp_path / "e.npz")
    assert loaded.monomials == MONOMIALS
    assert loaded.symbol_names == ["A", None, "C"]
    np.testing.assert_array_equal(loaded.symbol_ids, [4, 9, 11])
    assert [s.variable for s in loaded.symbols] == [True, False, True]
    np.testing.assert_array_equal(loaded.evaluate(), expressions.evaluate())


@pytest.mark.parametrize("transfer", [Transfer("power", 2.2), Transfer("srgb")],
                         ids=["gamma2.2", "srgb"])
def test_a_transfer_shapes_evaluate_its_jacobian_and_survives_save(expressions, transfer,
                                                                   tmp_path):
    curved = replace(expressions, transfer=transfer)
    polynomial = expressions.evaluate_flat()
    np.testing.assert_array_equal(curved.polynomial_flat(), polynomial)
    np.testing.assert_array_equal(curved.evaluate_flat(), transfer.apply(polynomial))
    rng = np.random.default_rng(2)
    direction, residual = rng.normal(size=(3, 3)), rng.normal(size=(30, 3))
    step = 1e-7
    numeric = (curved.evaluate_flat(curved.values + step * direction)
               - curved.evaluate_flat(curved.values - step * direction)) / (2 * step)
    lit = polynomial > 0  # at 0 the power law's slope is regularised (DARK_SLOPE_AT)
    np.testing.assert_allclose(curved.jacobian_times(direction)[lit], numeric[lit], rtol=1e-5,
                               atol=1e-7)
    slope = transfer.slope(polynomial)
    for c in range(3):
        J = slope[:, c:c + 1] * dense_jacobian(expressions, c)
        np.testing.assert_allclose(curved.jacobian_transpose_times(residual)[:, c],
                                   J.T @ residual[:, c], atol=1e-12)
    curved.save(tmp_path / "curved.npz")
    loaded = PixelExpressions.load(tmp_path / "curved.npz")
    assert loaded.transfer == transfer
    np.testing.assert_array_equal(loaded.evaluate(), curved.evaluate())
