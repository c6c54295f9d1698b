"""The fitting problem: which colour components move, and the pixels as their function.

Pixels in device space are ``x_p = M P_p + b`` with ``(M, b) =
device.affine(working_space)`` and, per channel c, ``P[p, c] = sum_k A[p, k]
mono_k(v)[c]`` (renderer/expressions.py).  The unknowns are the components of
the columns whose scene symbol is a variable (declared and unlocked,
docs/solver.md); constants and locked colours are fixed.

Everything the methods need is computed in *monomial space* (docs/solver.md,
"The problem, in monomial space"): with ``G_c = d mono / d v[:, c]`` (monomials x variables, channel
c), the Jacobian of device pixels is ``dx_p / dv[i, c] = M[:, c] (A G_c)[p, i]``,
so

- a Jacobian-vector product is one sparse product ``A @ (G dv)``;
- a gradient ``J^T u`` is one transposed sparse product ``G_c^T (A^T w)``;
- a Gauss-Newton matrix over weighted pixels is ``sum_cc' G_c^T K_cc' G_c'``
  with ``K_cc' = A^T diag(q_cc') A`` (monomials x monomials, ``solver.gram``).

No array of size pixels x variables is ever formed.  Unknowns are kept as
``(V, 3)`` arrays (variable, channel); flattened, index ``3 i + c``.

A scene whose gamma rule is not linear light (docs/povray-shading.md,
"Gamma") has pixels ``x_p = M T(P_p) + b`` with the expressions' per-channel
``transfer`` T: its derivatives take the chain rule's factor ``T'(P_p)``, the
``slope`` (N, 3) of ``slopes(z)``, which the methods pass to ``jvp``,
``vjp``, ``channel_grams`` and ``constraints.pixel_rows``; ``slope=None`` is
linear light, where the monomial-space products above are exact as written.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from solver.classes import RESOLUTION, pixel_classes
from solver.gamut import add_offset
from solver.gram import RowPatterns

#: ``Problem.merged`` keeps the pixels unless classes are this many times fewer.
MIN_REDUCTION = 2.0

#: The six channel pairs (c, c') with c <= c' of a symmetric 3x3 metric.
CHANNEL_PAIRS = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]

#: From this many colour variables on, the Gram matrices, the Gauss-Newton matrix and
#: the constraint rows are scipy.sparse and the QP step is an interior-point method
#: on their nonzeros (``solver.constraints.solve_qp``): below it the dense path is
#: faster on both srgb and the printer; at 50 the printer's fit is 2.8x faster
#: sparse, srgb's 1.3x slower (docs/scale.md, "Solve time against colour
#: variables").
SPARSE_VARIABLES = 50


class MonomialJacobian:
    """``G_c = d mono / d v[:, c]`` of a problem at one point, kept as its nonzeros.

    A monomial holds few of the columns, so ``G`` (monomials x variables x 3)
    has one nonzero per (monomial, variable in it) pair and channel:
    ``rows[j]``, ``cols[j]`` and ``data[j]`` (3,).  Each is
    ``e v_s^(e-1) prod_{t != s} v_t^e_t``, a product over the monomial's own
    factors, so zeros are exact (no division by a value).
    """

    def __init__(self, rows: np.ndarray, cols: np.ndarray, data: np.ndarray, shape: tuple):
        self.rows, self.cols, self.data, self.shape = rows, cols, data, shape

    def channel(self, c: int) -> sp.csr_matrix:
        """(M, V) ``G_c`` as a sparse matrix."""
        return sp.csr_matrix((self.data[:, c], (self.rows, self.cols)), shape=self.shape[:2])

    def apply(self, dz: np.ndarray) -> np.ndarray:
        """(M, 3) ``G_c dz[:, c]`` per channel for a variable change ``dz`` (V, 3)."""
        weighted = self.data * np.take(dz, self.cols, axis=0)
        return np.stack([np.bincount(self.rows, weighted[:, c], minlength=self.shape[0])
                         for c in range(3)], axis=1)

    def transpose_apply(self, per_monomial: np.ndarray) -> np.ndarray:
        """(V, 3) ``G_c^T u[:, c]`` per channel for monomial cotangents ``u`` (M, 3)."""
        weighted = self.data * np.take(per_monomial, self.rows, axis=0)
        return np.stack([np.bincount(self.cols, weighted[:, c], minlength=self.shape[1])
                         for c in range(3)], axis=1)

    def toarray(self) -> np.ndarray:
        """(M, V, 3) the dense array."""
        out = np.zeros(self.shape)
        out[self.rows, self.cols] = self.data
        return out


def interleaved(blocks) -> np.ndarray | sp.csr_matrix:
    """(3V, 3V): the matrix whose entry (3 i + c, 3 j + d) is ``blocks[c][d][i, j]``
    (unknowns are flattened variable-major); sparse if the blocks are."""
    V = blocks[0][0].shape[0]
    if not sp.issparse(blocks[0][0]):
        H = np.zeros((V, 3, V, 3))
        for c in range(3):
            for d in range(3):
                H[:, c, :, d] = blocks[c][d]
        return H.reshape(3 * V, 3 * V)
    parts = [(sp.coo_matrix(blocks[c][d]), c, d) for c in range(3) for d in range(3)]
    rows = np.concatenate([3 * b.row + c for b, c, _ in parts])
    cols = np.concatenate([3 * b.col + d for b, _, d in parts])
    data = np.concatenate([b.data for b, _, _ in parts])
    return sp.csr_matrix((data, (rows, cols)), shape=(3 * V, 3 * V))


@dataclass
class Problem:
    """One scene's pixels on one device, as a function of its variable colours."""

    A: sp.csr_matrix  # (N, M) pixel coefficients
    basis: object  # the expressions' MonomialBasis: monomial values and derivatives
    values0: np.ndarray  # (S, 3) render-time column values
    columns: np.ndarray  # (V,) the columns that move
    names: list[str]  # (V,) their names
    lower: np.ndarray  # (V, 3) bounds
    upper: np.ndarray  # (V, 3)
    weights: np.ndarray  # (V,) ``// ddr: weight``
    M: np.ndarray  # (3, 3) working space -> device
    b: np.ndarray  # (3,)
    width: int
    height: int
    column_names: list[str]  # (S,) names of all columns ("rgb <...>" for constants)
    counts: np.ndarray  # (N,) pixels each row stands for: 1, or a class's size (``merged``)
    transfer: object  # the expressions' Transfer: a pixel's light is transfer.apply(P)
    of_pixel: np.ndarray | None = None  # (pixels,) the row of every pixel (``merged``); None: row = pixel

    @classmethod
    def build(cls, expressions, device) -> "Problem":
        """The problem of ``expressions`` (PixelExpressions: pixels, symbols and
        working space) on ``device``."""
        symbols = expressions.symbols
        columns = np.array([s for s, symbol in enumerate(symbols) if symbol.variable],
                           dtype=np.int64)
        values0 = np.array(expressions.values, dtype=np.float64).reshape(-1, 3)
        lower = np.zeros((len(columns), 3))
        upper = np.zeros((len(columns), 3))
        for i, s in enumerate(columns):
            # The start is always feasible, even for a colour written outside its bounds.
            lower[i] = np.minimum(symbols[s].lower, values0[s])
            upper[i] = np.maximum(symbols[s].upper, values0[s])
        M, b = device.affine(expressions.working_space)
        A = sp.csr_matrix(expressions.coefficients, dtype=np.float64)
        names = [column_label(symbol, values0[s]) for s, symbol in enumerate(symbols)]
        return cls(A=A, basis=expressions.basis, values0=values0, columns=columns,
                   names=[names[s] for s in columns], lower=lower, upper=upper,
                   weights=np.array([symbols[s].weight for s in columns], dtype=np.float64),
                   M=np.asarray(M, dtype=np.float64), b=np.asarray(b, dtype=np.float64),
                   width=expressions.width, height=expressions.height, column_names=names,
                   counts=np.ones(A.shape[0]), transfer=expressions.transfer)

    @property
    def exponents(self) -> np.ndarray:
        """(M, S) how often each column occurs in each monomial."""
        return self.basis.exponents

    def merged(self, resolution: float = RESOLUTION,
               min_reduction: float = MIN_REDUCTION) -> "Problem":
        """The same problem over pixel classes (``solver.classes``): pixels whose
        contributions agree to ``resolution`` become one row, weighted by its count.
        Pixel positions (``width``, ``height``) lose their meaning in it.  Returns
        the problem itself when the classes are not ``min_reduction`` times fewer
        than its rows (then they would cost more than they save)."""
        scale = np.maximum(np.abs(self.monomial_values(self.values0)).max(axis=1), 1.0)
        classes = pixel_classes(self.A, scale, resolution, limit=self.pixel_count / min_reduction)
        if classes is None:
            return self
        return replace(self, A=classes.A, counts=classes.counts, of_pixel=classes.of_pixel)

    @cached_property
    def x0(self) -> np.ndarray:
        """(N, 3) device pixels at the render-time values, computed when first needed
        (a fit on pixel classes needs only a sample of the pixels' own)."""
        return self.pixels(self.z0)

    @cached_property
    def patterns(self) -> RowPatterns:
        """The rows of A grouped for fast Gram matrices, built when a Gram matrix is
        first needed (a fit on pixel classes never needs the pixels' own)."""
        return RowPatterns(self.A)

    # -- unknowns -----------------------------------------------------------

    @property
    def z0(self) -> np.ndarray:
        """(V, 3) the variables' render-time values."""
        return self.values0[self.columns].copy()

    def start(self, colours: dict) -> np.ndarray:
        """(V, 3) the render-time values with the named variables set to ``colours``
        (name -> rgb), within their bounds."""
        z = self.z0
        for name, rgb in colours.items():
            if name not in self.names:
                raise ValueError(f"{name!r} is not a colour variable of this scene; "
                                 f"variables: {', '.join(self.names) or 'none'}")
            value = np.asarray(rgb, dtype=np.float64)
            if value.shape != (3,) or not np.isfinite(value).all():
                raise ValueError(f"start value of {name!r} must be 3 finite numbers, got {rgb!r}")
            i = self.names.index(name)
            z[i] = np.clip(value, self.lower[i], self.upper[i])
        return z

    @property
    def sparse(self) -> bool:
        """Whether the models are scipy.sparse (``SPARSE_VARIABLES``)."""
        return len(self.columns) >= SPARSE_VARIABLES

    @property
    def pixel_count(self) -> int:
        """Rows: pixels, or pixel classes in a ``merged`` problem."""
        return self.A.shape[0]

    @property
    def picture_pixels(self) -> float:
        """Pixels of the picture (the sum of the rows' counts): the N of every mean."""
        return float(self.counts.sum())

    def values(self, z: np.ndarray) -> np.ndarray:
        """(S, 3) all column values with the variables set to ``z``."""
        out = self.values0.copy()
        out[self.columns] = z
        return out

    def clip(self, z: np.ndarray) -> np.ndarray:
        return np.clip(z, self.lower, self.upper)

    # -- pixels and derivatives --------------------------------------------

    @cached_property
    def _factors(self):
        """The monomials' factors, ``(monomial, column, exponent)`` of every nonzero
        exponent in a run per monomial, and where each monomial's run starts: a
        monomial holds few of the columns, so products over these cost their number."""
        exponents = self.exponents
        k, s = np.nonzero(exponents)  # row-major: each monomial's factors in a run
        first = np.searchsorted(k, np.arange(exponents.shape[0]))
        return k, s, exponents[k, s], first

    def monomial_values(self, values: np.ndarray) -> np.ndarray:
        """(M, 3) products of the column values (``0 ** 0 == 1``)."""
        k, s, e, first = self._factors
        out = np.ones((self.exponents.shape[0], 3))
        if len(k):
            factors = np.take(values, s, axis=0) ** e[:, None].astype(np.float64)
            has = np.flatnonzero(np.bincount(k, minlength=len(out)) > 0)
            out[has] = np.multiply.reduceat(factors, first[has], axis=0)
        return out

    @cached_property
    def _derivative_pattern(self):
        """Where ``monomial_derivatives`` has nonzeros, and which factors each is the
        product of: ``(rows, cols, factor_columns, factor_exponents, own, starts)``,
        the factors of nonzero j being ``starts[j]:starts[j + 1]`` of the flat arrays."""
        exponents = self.exponents
        k, s, e, first = self._factors
        variable = np.full(exponents.shape[1], -1, dtype=np.int64)
        variable[self.columns] = np.arange(len(self.columns))
        pairs = np.flatnonzero(variable[s] >= 0)  # the factors that are a variable
        length = np.bincount(k, minlength=exponents.shape[0])[k[pairs]]
        starts = np.concatenate(([0], np.cumsum(length)))
        owner = np.repeat(np.arange(len(pairs)), length)
        factor = np.repeat(first[k[pairs]], length) + np.arange(starts[-1]) - starts[owner]
        return (k[pairs], variable[s[pairs]], s[factor], e[factor],
                factor == pairs[owner], starts[:-1])

    def monomial_derivatives(self, z: np.ndarray) -> MonomialJacobian:
        """d mono_k / d z[i, c] at ``z``: a ``MonomialJacobian`` (its nonzeros only)."""
        rows, cols, columns, exponents, own, starts = self._derivative_pattern
        values = np.take(self.values(z), columns, axis=0)
        e = exponents[:, None].astype(np.float64)
        factors = np.where(own[:, None], e * values ** np.maximum(e - 1.0, 0.0), values ** e)
        data = (np.multiply.reduceat(factors, starts, axis=0) if len(starts)
                else np.zeros((0, 3)))
        return MonomialJacobian(rows, cols, data, (self.exponents.shape[0], len(self.columns), 3))

    # The device matrix M is applied in monomial space, (A m) M^T = A (m M^T):
    # a (monomials x 3) product instead of a (pixels x 3) one.

    def pixels(self, z: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """(N, 3) device-space pixels at the variable values ``z``; only the rows
        ``rows`` (indices), if given."""
        A = self.A if rows is None else self.A[rows]
        mono = self.monomial_values(self.values(z))
        if self.transfer.is_identity:
            return add_offset(A @ (mono @ self.M.T), self.b)
        return add_offset(self.transfer.apply(A @ mono) @ self.M.T, self.b)

    def slopes(self, z: np.ndarray) -> np.ndarray | None:
        """(N, 3) the transfer's slope ``T'(P_p)`` at every row's polynomial at ``z``
        (regularised where it would be 0 or infinite); None for linear light."""
        if self.transfer.is_identity:
            return None
        return self.transfer.slope(self.A @ self.monomial_values(self.values(z)))

    def jvp(self, G: MonomialJacobian, dz: np.ndarray,
            slope: np.ndarray | None = None) -> np.ndarray:
        """(N, 3) device-space change of the pixels for a variable change ``dz`` (V, 3);
        ``slope`` is ``slopes(z)`` at the ``z`` of ``G``."""
        if slope is None:
            return self.A @ (G.apply(dz) @ self.M.T)
        return (slope * (self.A @ G.apply(dz))) @ self.M.T

    def vjp(self, G: MonomialJacobian, u: np.ndarray, rows: np.ndarray | None = None,
            slope: np.ndarray | None = None) -> np.ndarray:
        """(V, 3): ``J^T u`` for device-space pixel cotangents ``u`` (N, 3).

        ``rows`` (indices) restricts the sum to those pixels (``u`` then has one
        row per index); ``slope`` is ``slopes(z)`` (all rows) at the ``z`` of ``G``.
        """
        A = self.A if rows is None else self.A[rows]
        if slope is None:
            per_monomial = (A.T @ u) @ self.M  # (M, 3)
        else:
            per_monomial = A.T @ ((u @ self.M) * (slope if rows is None else slope[rows]))
        return G.transpose_apply(per_monomial)

    def gauss_newton(self, G: MonomialJacobian, K) -> np.ndarray | sp.csr_matrix:
        """(3V, 3V): ``sum_cc' G_c^T K_cc' G_c'`` with ``K[c][c']`` (M, M) in working
        channels (``channel_grams``); sparse if K is."""
        channels = [G.channel(c) for c in range(3)]
        blocks = [[None] * 3 for _ in range(3)]
        for c, d in CHANNEL_PAIRS:
            blocks[c][d] = channels[c].T @ K[c][d] @ channels[d]
            blocks[d][c] = blocks[c][d].T
        return interleaved(blocks)

    def channel_grams(self, metric: np.ndarray, rows: np.ndarray | None = None,
                      slope: np.ndarray | None = None):
        """(3, 3, M, M): ``K_cc' = A^T diag(n_p Q'_p[c, c']) A`` for device metrics ``metric``;
        for a ``sparse`` problem a 3 x 3 nested list of csr matrices (M, M).

        ``metric`` is (N, 3, 3) per-pixel symmetric in device space (or (n, 3, 3)
        for the boolean mask ``rows``); it is pulled back to working channels
        ``Q' = M^T Q M`` here (and to the polynomials, ``T'_c Q'_cc' T'_c'``, with the
        transfer's ``slope`` (N, 3) of all rows), and each row counts as its
        ``n_p = counts[p]`` pixels.
        """
        # (M^T Q M)[c, d] = sum_ab M[a, c] M[b, d] Q[a, b]: one (n, 9) x (9, 6) product,
        # far faster than n batched 3x3 matrix products.
        pullback = np.stack([np.outer(self.M[:, c], self.M[:, d]).ravel()
                             for c, d in CHANNEL_PAIRS], axis=1)
        weights = np.asarray(metric, dtype=np.float64).reshape(-1, 9) @ pullback
        if rows is not None:
            full = np.zeros((self.pixel_count, len(CHANNEL_PAIRS)))
            full[rows] = weights
            weights = full
        if slope is not None:
            weights *= np.stack([slope[:, c] * slope[:, d] for c, d in CHANNEL_PAIRS], axis=1)
        weights *= self.counts[:, None]
        grams = self.patterns.gram(weights, rows, sparse=self.sparse)
        K = [[None] * 3 for _ in range(3)] if self.sparse else np.zeros((3, 3) + grams.shape[1:])
        for (c, d), gram in zip(CHANNEL_PAIRS, grams):
            K[c][d] = gram
            K[d][c] = gram.T.tocsr() if self.sparse else gram.T
        return K

    # -- reach --------------------------------------------------------------

    @cached_property
    def reach(self) -> np.ndarray:
        """(N,) bool: pixels whose value depends on some variable."""
        return self.reaching()

    def reaching(self, rows: np.ndarray | None = None) -> np.ndarray:
        """``reach`` of the rows ``rows`` (indices) only, if given."""
        A = self.A if rows is None else self.A[rows]
        if not len(self.columns):
            return np.zeros(A.shape[0], dtype=bool)
        moving = (self.exponents[:, self.columns] > 0).any(axis=1).astype(np.float64)
        return (abs(A) @ moving) > 0

    def row_means(self, per_pixel: np.ndarray) -> np.ndarray:
        """(N,) the mean of a per-pixel quantity (pixels,) over each row's pixels."""
        per_pixel = np.asarray(per_pixel, dtype=np.float64)
        if self.of_pixel is None:
            return per_pixel
        return np.bincount(self.of_pixel, per_pixel, minlength=len(self.counts)) / self.counts

    def colours_reaching(self, pixels: np.ndarray, top: int = 4) -> list[str]:
        """Names of the columns that contribute most to the given pixels (indices)."""
        if not len(pixels):
            return []
        mono = self.monomial_values(self.values0)
        contribution = abs(self.A[pixels]).T @ np.ones(len(pixels))  # (M,)
        weight = contribution * abs(mono).sum(axis=1)
        per_column = (self.exponents > 0).T.astype(np.float64) @ weight
        order = np.argsort(-per_column, kind="stable")
        return [self.column_names[s] for s in order[:top] if per_column[s] > 0]


def column_label(symbol, value: np.ndarray) -> str:
    """A column's name for messages: the declared name, else the literal's value."""
    if symbol.name:
        return symbol.name + (" (locked)" if symbol.locked else "")
    return "rgb <" + ", ".join(f"{c:.4g}" for c in value) + ">"
