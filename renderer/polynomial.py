"""Polynomials in the scene's colour symbols, as the tracer builds them.

A :class:`~ddrlang.scene.Color` is a linear combination of symbols; a shading
term is a product of colours (pigment x light, path reflection colours x ...).
Expanded, a product is a polynomial: a dict from a *monomial* (a sorted tuple of
scene symbol ids, with repetition) to a scalar coefficient.  The same
polynomial serves all three channels because channels never mix
(docs/renderer.md, "PixelExpressions").  These polynomials are tiny (a handful of
monomials), so plain dicts are the right tool; the per-ray scalars live in numpy
arrays beside them (see ``renderer.render``).
"""
from __future__ import annotations

from ddrlang.scene import Color

Monomial = tuple[int, ...]
Polynomial = dict[Monomial, float]

#: The constant polynomial 1 (the empty product): the throughput of a camera ray.
ONE: Polynomial = {(): 1.0}


def from_color(color: Color) -> Polynomial:
    """``sum(coef * symbol)`` as a polynomial of degree one (empty for black)."""
    poly: Polynomial = {}
    for coef, sid in color.terms:
        poly[(sid,)] = poly.get((sid,), 0.0) + float(coef)
    return {m: c for m, c in poly.items() if c != 0.0}


def multiply(*factors: Polynomial) -> Polynomial:
    """The expanded product of ``factors`` (``ONE`` for no factors)."""
    product: Polynomial = ONE
    for factor in factors:
        expanded: Polynomial = {}
        for m1, c1 in product.items():
            for m2, c2 in factor.items():
                m = tuple(sorted(m1 + m2))
                expanded[m] = expanded.get(m, 0.0) + c1 * c2
        product = {m: c for m, c in expanded.items() if c != 0.0}
    return product


def add(*terms: Polynomial) -> Polynomial:
    """The sum of polynomials, without zero coefficients."""
    total: Polynomial = {}
    for term in terms:
        for m, c in term.items():
            total[m] = total.get(m, 0.0) + c
    return {m: c for m, c in total.items() if c != 0.0}


def scale(poly: Polynomial, factor: float) -> Polynomial:
    """``factor * poly`` (empty when the factor is zero)."""
    if factor == 0.0:
        return {}
    return {m: c * factor for m, c in poly.items()}
