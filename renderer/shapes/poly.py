"""``poly { N, <coefficients> }``, ``cubic { <20> }``, ``quartic { <35> }``
(POV-Ray's polynomial.cpp, ``sturm`` off: polynomialsolver.cpp)."""
from __future__ import annotations

from math import comb

import numpy as np

from renderer.shapes.base import MAX_DISTANCE, Shape, Transformed, register
from renderer.shapes.torus import ROOT_TOLERANCE, positive_roots
from renderer.vectors import norm

#: polynomial.cpp's minimum depth (object space) and its inside tolerance.
POLY_DEPTH_TOLERANCE = 1e-4
INSIDE_TOLERANCE = 1e-4
#: polynomialsolver.cpp: a leading coefficient below this is zero.
SMALL_ENOUGH = 1e-10


def term_powers(order: int) -> list[tuple[int, int, int]]:
    """The powers of x, y and z of each coefficient, in POV-Ray's order: x's
    power from ``order`` down, then y's, then z's."""
    return [(i, j, k) for i in range(order, -1, -1) for j in range(order - i, -1, -1)
            for k in range(order - i - j, -1, -1)]


def _powers_along(origin: np.ndarray, direction: np.ndarray, order: int) -> list[np.ndarray]:
    """``(p + t d)^m`` for m = 0..order, each as ``(n, m+1)`` coefficients of
    t^0 .. t^m (the binomial expansion)."""
    return [np.stack([comb(m, h) * origin ** (m - h) * direction ** h for h in range(m + 1)],
                     axis=1) for m in range(order + 1)]


def _multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise product of polynomials given by ascending coefficients."""
    product = np.zeros((len(a), a.shape[1] + b.shape[1] - 1))
    for h in range(b.shape[1]):
        product[:, h:h + a.shape[1]] += a * b[:, h:h + 1]
    return product


@register("poly")
class Poly(Transformed, Shape):
    """The surface ``sum c x^i y^j z^k = 0`` in object space; unbounded, so never culled."""

    def __init__(self, order: int, coefficients: np.ndarray, to_world: np.ndarray):
        self._set_transform(to_world)
        self.order = order
        self.most_hits = order
        self.terms = [(powers, float(c)) for powers, c in zip(term_powers(order), coefficients)
                      if c != 0.0]

    @classmethod
    def create(cls, params, to_world):
        return cls(int(params["order"]), params["coefficients"], to_world)

    def bounds(self):
        return None

    def bounding_sphere(self):
        return None

    def _along(self, p, d) -> np.ndarray:
        """``(n, order+1)`` coefficients of t^0 .. t^order of the polynomial on each ray."""
        axes = [_powers_along(p[:, a], d[:, a], self.order) for a in range(3)]
        result = np.zeros((len(p), self.order + 1))
        for (i, j, k), c in self.terms:
            term = _multiply(_multiply(axes[0][i], axes[1][j]), axes[2][k])
            result[:, :term.shape[1]] += c * term
        return result

    def intersect(self, origin, direction, t_min, through=None):
        p, d = self._ray_to_object(origin, direction)
        length = norm(d)
        d = d / length[:, None]
        ascending = self._along(p, d)
        roots = np.full((len(p), self.order), np.nan)
        # polynomial.cpp drops leading coefficients that are exactly zero and finds no
        # root below degree 2; polynomialsolver.cpp then drops those below
        # SMALL_ENOUGH, and from degree 3 eliminates the root at the ray's start
        # when the constant term is tiny beside the linear one
        power = np.arange(self.order + 1)
        exact = np.max(np.where(ascending != 0.0, power, -1), axis=1)
        degree = np.max(np.where((np.abs(ascending) >= SMALL_ENOUGH)
                                 & (power <= exact[:, None]), power, -1), axis=1)
        degree[exact < 2] = 0
        linear, constant = ascending[:, 1], ascending[:, 0]
        eliminated = ((degree >= 3) & (linear != 0.0)
                      & (np.abs(constant / np.where(linear != 0.0, linear, 1.0))
                         < ROOT_TOLERANCE))
        for solved in range(1, self.order + 1):
            for cut, rows in ((0, np.flatnonzero((degree == solved) & ~eliminated)),
                              (1, np.flatnonzero((degree == solved) & eliminated))):
                if rows.size == 0:
                    continue
                chosen = ascending[rows, cut:solved + 1][:, ::-1]  # descending powers
                monic = chosen[:, 1:] / chosen[:, :1]
                roots[rows, :solved - cut] = positive_roots(monic)
        with np.errstate(invalid="ignore"):
            depth = roots / length[:, None]
            valid = ((roots > POLY_DEPTH_TOLERANCE) & (depth < MAX_DISTANCE)
                     & (depth > np.asarray(t_min)[..., None]))
        return np.min(np.where(valid, depth, np.inf), axis=1), None

    def value(self, local: np.ndarray) -> np.ndarray:
        """The polynomial at ``(n,3)`` object-space points."""
        total = np.zeros(len(local))
        for (i, j, k), c in self.terms:
            total += c * local[:, 0] ** i * local[:, 1] ** j * local[:, 2] ** k
        return total

    def normal(self, point, part):
        local = self._point_to_object(point)
        gradient = np.zeros_like(local)
        for (i, j, k), c in self.terms:
            x, y, z = local[:, 0], local[:, 1], local[:, 2]
            if i:
                gradient[:, 0] += c * i * x ** (i - 1) * y ** j * z ** k
            if j:
                gradient[:, 1] += c * j * x ** i * y ** (j - 1) * z ** k
            if k:
                gradient[:, 2] += c * k * x ** i * y ** j * z ** (k - 1)
        world = gradient @ self._inv_linear
        flat = np.all(world == 0.0, axis=1)  # polynomial.cpp: any direction where undefined
        world[flat] = (1.0, 0.0, 0.0)
        return world / norm(world)[:, None]

    def contains(self, point):
        return self.value(self._point_to_object(point)) < INSIDE_TOLERANCE
