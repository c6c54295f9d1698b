"""PixelExpressions: every pixel of a rendering as a polynomial in the scene's colours.

Each pixel channel is ``P[p, c] = sum_k A[p, k] * prod_{s in m_k} v[s, c]``
(docs/renderer.md, "PixelExpressions"): ``monomials`` are the distinct products
``m_k`` (tuples of symbol columns, with repetition), ``A`` (``coefficients``) a
sparse ``pixels x monomials`` matrix of scalars from geometry and finish.  One
``A`` serves all three channels because constant colours are symbols too.

Columns ``s`` index ``symbol_ids`` (the scene symbols that reach some pixel),
not the scene's whole symbol table.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp


@dataclass
class PixelExpressions:
    width: int
    height: int
    symbol_ids: np.ndarray  # (S,) int: scene symbol id of each column
    symbol_names: list[str | None]  # (S,) declared name, None for constants
    values: np.ndarray  # (S, 3) the symbols' values at render time
    monomials: list[tuple[int, ...]]  # M products of columns, each sorted
    coefficients: sp.csr_matrix  # (width*height, M), row = j*width + i

    @property
    def pixel_count(self) -> int:
        return self.width * self.height

    def monomial_exponents(self) -> np.ndarray:
        """``(M, S)`` int: how often column ``s`` occurs in monomial ``k``."""
        exponents = np.zeros((len(self.monomials), len(self.symbol_ids)), dtype=np.int64)
        for k, mono in enumerate(self.monomials):
            for s in mono:
                exponents[k, s] += 1
        return exponents

    def _powers(self, values) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exponents ``E (M,S)``, values ``v (S,3)`` and ``v^E`` as ``(M,S,3)``."""
        v = self.values if values is None else np.asarray(values, dtype=np.float64)
        exponents = self.monomial_exponents()
        return exponents, v, v[None, :, :] ** exponents[:, :, None]

    def monomial_values(self, values: np.ndarray | None = None) -> np.ndarray:
        """``(M, 3)``: each monomial's product of symbol values, per channel."""
        _, _, powers = self._powers(values)
        return np.prod(powers, axis=1)

    def monomial_derivatives(self, values: np.ndarray | None = None) -> np.ndarray:
        """``(M, S, 3)``: d monomial_k / d v[s, c] in channel c (channels never mix).

        ``E[k,s] v[s]^(E[k,s]-1) prod_{t != s} v[t]^E[k,t]``, the product over the
        other columns from prefix and suffix products (no division, exact at 0).
        """
        exponents, v, powers = self._powers(values)
        ones = np.ones_like(powers[:, :1, :])
        before = np.cumprod(np.concatenate([ones, powers[:, :-1, :]], axis=1), axis=1)
        after = np.cumprod(np.concatenate([ones, powers[:, :0:-1, :]], axis=1), axis=1)[:, ::-1, :]
        own = np.where(exponents[:, :, None] > 0,
                       exponents[:, :, None] * v[None, :, :] ** np.maximum(exponents - 1, 0)[:, :, None],
                       0.0)
        return own * before * after

    def jacobian_times(self, direction: np.ndarray, values: np.ndarray | None = None) -> np.ndarray:
        """``J @ direction``: ``(pixels, 3)`` change of the picture per unit step
        ``direction (S, 3)`` of the column values, without forming ``J``."""
        derivatives = self.monomial_derivatives(values)
        return np.asarray(self.coefficients @ np.einsum("ksc,sc->kc", derivatives, direction))

    def jacobian_transpose_times(self, residual: np.ndarray,
                                 values: np.ndarray | None = None) -> np.ndarray:
        """``J^T @ residual``: ``(S, 3)`` for a ``(pixels, 3)`` residual (channels separate)."""
        derivatives = self.monomial_derivatives(values)
        per_monomial = np.asarray(self.coefficients.T @ np.asarray(residual, dtype=np.float64))
        return np.einsum("ksc,kc->sc", derivatives, per_monomial)

    def gram(self) -> np.ndarray:
        """``A^T A`` (monomials x monomials, dense, computed once): with it
        ``J^T J`` per channel is ``D^T (A^T A) D`` for monomial derivatives ``D``."""
        cached = getattr(self, "_gram", None)
        if cached is None:
            cached = np.asarray((self.coefficients.T @ self.coefficients).toarray())
            self._gram = cached
        return cached

    def evaluate_flat(self, values: np.ndarray | None = None) -> np.ndarray:
        """``(pixels, 3)`` float64 linear rgb."""
        return np.asarray(self.coefficients @ self.monomial_values(values))

    def evaluate(self, values: np.ndarray | None = None) -> np.ndarray:
        """``(height, width, 3)`` float64 linear rgb image at ``values`` (default: render-time)."""
        return self.evaluate_flat(values).reshape(self.height, self.width, 3)

    def save(self, path) -> None:
        """Write to an ``.npz`` file."""
        A = self.coefficients.tocsr()
        lengths = np.array([len(m) for m in self.monomials], dtype=np.int64)
        flat = np.array([s for m in self.monomials for s in m], dtype=np.int64)
        names = np.array(["" if n is None else n for n in self.symbol_names], dtype=str)
        declared = np.array([n is not None for n in self.symbol_names], dtype=bool)
        np.savez_compressed(
            path, width=self.width, height=self.height, symbol_ids=self.symbol_ids,
            symbol_names=names, declared=declared, values=self.values,
            monomial_lengths=lengths, monomial_symbols=flat,
            data=A.data, indices=A.indices, indptr=A.indptr, shape=np.array(A.shape))

    @classmethod
    def load(cls, path) -> "PixelExpressions":
        with np.load(path, allow_pickle=False) as f:
            lengths = f["monomial_lengths"]
            flat = f["monomial_symbols"].tolist()
            monomials, start = [], 0
            for n in lengths.tolist():
                monomials.append(tuple(flat[start:start + n]))
                start += n
            names = [str(n) if d else None for n, d in zip(f["symbol_names"], f["declared"])]
            A = sp.csr_matrix((f["data"], f["indices"], f["indptr"]), shape=tuple(f["shape"]))
            return cls(width=int(f["width"]), height=int(f["height"]),
                       symbol_ids=f["symbol_ids"], symbol_names=names,
                       values=f["values"], monomials=monomials, coefficients=A)
