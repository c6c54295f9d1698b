"""POV-Ray's ``Solve_Polynomial`` (polynomialsolver.cpp) over rows of polynomials,
as the lathe, the sor and the prism call it (no root elimination).

Leading coefficients below ``SMALL_ENOUGH`` are dropped (the polynomial's real
degree varies from ray to ray); degrees 1 and 2 are solved as polynomialsolver.cpp
does (its quadratic treats a discriminant within ``SMALL_ENOUGH`` of 0 as a
double root), higher degrees by the companion matrices' eigenvalues
(:func:`renderer.shapes.torus.real_roots`), accurate where POV-Ray's Sturm
sequences are.  Without ``sturm`` POV-Ray solves a cubic by Cardano's formulas,
which lose the roots when the leading coefficient is small (a sor seen along a
nearly level ray) or two roots are close (a reflected ray leaving the surface):
the lathe and the sor keep the accurate roots (docs/limits.md); the prism, whose
pictures match POV-Ray's only with them, asks for the formulas (``closed_form_cubic``).
"""
from __future__ import annotations

import numpy as np

from renderer.shapes.torus import real_roots

#: polynomialsolver.cpp: a coefficient smaller than this is zero.
SMALL_ENOUGH = 1e-10


def quadratic_roots(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``(m, 2)`` real roots (``nan`` where fewer) of ``a t^2 + b t + c``, as
    solve_quadratic finds them (one root of a linear one, where ``a`` is 0)."""
    roots = np.full((len(a), 2), np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        linear = a == 0.0
        roots[:, 0] = np.where(linear & (b != 0.0), -c / np.where(b != 0.0, b, 1.0), np.nan)
        safe_a = np.where(linear, 1.0, a)
        minus_b, c_a = -b / safe_a, c / safe_a
        discriminant = minus_b * minus_b - 4.0 * c_a
        double = ~linear & (np.abs(discriminant) < SMALL_ENOUGH)
        two = ~linear & ~double & (discriminant >= 0.0)
        root = np.sqrt(np.where(two, discriminant, 0.0))
        roots[:, 0] = np.where(double, 0.5 * minus_b,
                               np.where(two, 0.5 * (minus_b + root), roots[:, 0]))
        roots[:, 1] = np.where(two, 0.5 * (minus_b - root), np.nan)
    return roots


def cubic_roots(c: np.ndarray) -> np.ndarray:
    """``(m, 3)`` real roots (``nan`` where fewer) of ``c[:, 0] w^3 + ... + c[:, 3]``
    (``c[:, 0]`` not 0), as solve_cubic finds them: one by Cardano's formula, or
    three by the trigonometric one where the discriminant allows."""
    with np.errstate(all="ignore"):
        a1, a2, a3 = (c[:, k] / c[:, 0] for k in (1, 2, 3))
        square = a1 * a1
        q = (square - 3.0 * a2) / 9.0
        r = (a1 * (square - 4.5 * a2) + 13.5 * a3) / 27.0
        q3 = q * q * q
        d = q3 - r * r
        third = a1 / 3.0
        three = d >= 0.0
        theta = np.arccos(np.clip(r / np.sqrt(np.where(three, q3, 1.0)), -1.0, 1.0)) / 3.0
        scale = -2.0 * np.sqrt(np.where(three, q, 0.0))
        s = np.cbrt(np.sqrt(np.where(three, 0.0, -d)) + np.abs(r))
        one = np.where(r < 0.0, 1.0, -1.0) * (s + q / s) - third
        return np.stack([np.where(three, scale * np.cos(theta) - third, one),
                         np.where(three, scale * np.cos(theta + 2.0 * np.pi / 3.0) - third, np.nan),
                         np.where(three, scale * np.cos(theta + 4.0 * np.pi / 3.0) - third, np.nan)],
                        axis=-1)


def solve_polynomial(coefficients: np.ndarray, closed_form_cubic: bool = False) -> np.ndarray:
    """``(..., n)`` real roots (``nan`` where fewer) of the polynomials of ``(..., n+1)``
    coefficients, highest power first, as Solve_Polynomial with ``epsilon = 0``;
    ``closed_form_cubic``: a cubic by solve_cubic's formulas (POV-Ray without
    ``sturm``), not by eigenvalues."""
    *shape, width = coefficients.shape
    order = width - 1
    coefficients = coefficients.reshape(-1, width)
    roots = np.full((len(coefficients), order), np.nan)
    small = np.abs(coefficients) < SMALL_ENOUGH
    leading = np.where(small.all(axis=1), order, np.argmin(small, axis=1))
    for first in np.unique(leading):
        rows = np.flatnonzero(leading == first)
        kept = coefficients[rows, first:]
        degree = order - first
        if degree == 1:
            roots[rows, 0] = np.where(kept[:, 0] != 0.0, -kept[:, 1] / kept[:, 0], np.nan)
        elif degree == 2:
            roots[rows, :2] = quadratic_roots(kept[:, 0], kept[:, 1], kept[:, 2])
        elif degree == 3 and closed_form_cubic:
            roots[rows, :3] = cubic_roots(kept)
        elif degree > 2:
            roots[rows, :degree] = real_roots(kept[:, 1:] / kept[:, :1])
    return roots.reshape(*shape, order)
