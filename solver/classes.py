"""Pixel classes: the rows of a picture's coefficient matrix that render alike.

Most of a fit's work is per pixel (CIELAB, gamut error, constraint rows), yet
a rendered picture repeats itself: every pixel of a flat wall in shadow has
the same coefficients, and the lit side of a ball varies so smoothly that
thousands of pixels agree to four decimals.  Pixels whose contributions
``A[p, k] * |mono_k|`` agree to within ``resolution`` (linear working-space
units, at the larger of the render-time monomial and 1) form one class; the
class's row is the mean of its members' rows and its count is how many there
are.  A fit on the classes weighs each by its count and sees the picture to
within ``resolution`` per monomial: 640x480 pixels of the examples become
4,000-40,000 classes.  ``solver.fit`` then verifies the answer on every
pixel, so the classes change how fast a fit is, not what it promises.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

#: Contribution agreement (linear working-space units) within which pixels share a
#: class: 1e-4 is 0.1 ΔE00 even next to black, a fifth of the default tolerance.
RESOLUTION = 1e-4

#: Seed of the per-column hash multipliers (fixed: the classes' numbering is reproducible).
_HASH_SEED = 20261215


def _column_hashes(n_columns: int) -> tuple[np.ndarray, np.ndarray]:
    """Two odd int64 multipliers per column: one for its code, one for its presence."""
    rng = np.random.default_rng(_HASH_SEED)
    return (rng.integers(1, 2 ** 62, n_columns, dtype=np.int64) | 1,
            rng.integers(1, 2 ** 62, n_columns, dtype=np.int64) | 1)


@dataclass
class PixelClasses:
    A: sp.csr_matrix  # (C, K) each class's row: the mean of its members' rows
    counts: np.ndarray  # (C,) float: how many pixels each class stands for
    of_pixel: np.ndarray  # (N,) int: the class of every pixel


def pixel_classes(A: sp.csr_matrix, scale: np.ndarray, resolution: float = RESOLUTION,
                  limit: float = np.inf) -> PixelClasses | None:
    """The classes of the rows of ``A`` (N, K), or None if there are more than ``limit``.

    ``scale`` (K,) is each column's magnitude: rows are compared as
    ``A[p, k] * scale[k]`` rounded to multiples of ``resolution``, and two rows
    share a class when they have the same columns and the same rounded values.
    The rows without coefficients are one class.  Classes are numbered in the
    order of their rows' hashes.
    """
    A = sp.csr_matrix(A, dtype=np.float64)
    if not A.has_canonical_format:
        A = A.copy()
        A.sum_duplicates()
    n_rows = A.shape[0]
    lengths = np.diff(A.indptr)
    scaled = A.data * (scale / resolution)[A.indices]
    codes = np.rint(scaled, out=scaled).astype(np.int64)
    del scaled
    of_code, of_column = _column_hashes(A.shape[1])
    with np.errstate(over="ignore"):  # wrapping int64 arithmetic is the hash
        sums = codes * of_code[A.indices]
        sums += of_column[A.indices]
        np.cumsum(sums, out=sums)
        # the running sum at each row's end (0 before the first entry); a row's hash is
        # the difference to the previous row's end
        ends = A.indptr[1:]
        running = np.zeros(n_rows, dtype=np.int64)
        after_an_entry = ends > 0
        running[after_an_entry] = sums[ends[after_an_entry] - 1]
        hashes = np.diff(running, prepend=0)
    del sums  # the entry-sized arrays are the memory peak at 4K: one at a time
    distinct, of_pixel = _grouped(hashes)
    if len(distinct) > limit:
        return None
    # one member row of each class, and where each entry's twin sits in that row
    exemplar = np.empty(len(distinct), dtype=np.int64)
    exemplar[of_pixel] = np.arange(n_rows)
    representative = exemplar[of_pixel]
    target = np.repeat(A.indptr[representative] - A.indptr[:-1], lengths)
    target += np.arange(A.nnz)
    if not (np.array_equal(lengths[representative], lengths)
            and np.array_equal(A.indices[target], A.indices)
            and np.array_equal(codes[target], codes)):
        # two different rows share a hash: group them exactly (slow, and never seen)
        return _exact_classes(A, codes, limit)
    del codes, representative
    counts = np.bincount(of_pixel, minlength=len(distinct)).astype(np.float64)
    totals = np.bincount(target, weights=A.data, minlength=A.nnz)
    del target
    row_lengths = lengths[exemplar]
    indptr = np.concatenate(([0], np.cumsum(row_lengths)))
    source = np.repeat(A.indptr[exemplar], row_lengths) + (np.arange(indptr[-1])
                                                         - np.repeat(indptr[:-1], row_lengths))
    means = sp.csr_matrix((totals[source] / np.repeat(counts, row_lengths), A.indices[source],
                           indptr), shape=(len(distinct), A.shape[1]))
    return PixelClasses(A=means, counts=counts, of_pixel=of_pixel)


def _grouped(hashes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(hashes, return_inverse=True)``, sorting only the first of each run
    of equal neighbours: image rows repeat a class pixel after pixel, so this sorts
    2-3x fewer keys."""
    if not len(hashes):
        return hashes, np.zeros(0, dtype=np.int64)
    start = np.flatnonzero(np.concatenate(([True], hashes[1:] != hashes[:-1])))
    distinct, inverse = np.unique(hashes[start], return_inverse=True)
    return distinct, np.repeat(inverse.ravel(), np.diff(np.append(start, len(hashes))))


def _exact_classes(A: sp.csr_matrix, codes: np.ndarray, limit: float) -> PixelClasses | None:
    """``pixel_classes`` without hashing: rows keyed by their bytes."""
    keys = [(A.indices[a:b].tobytes(), codes[a:b].tobytes())
            for a, b in zip(A.indptr[:-1], A.indptr[1:])]
    number: dict = {}
    of_pixel = np.array([number.setdefault(key, len(number)) for key in keys], dtype=np.int64)
    if len(number) > limit:
        return None
    counts = np.bincount(of_pixel, minlength=len(number)).astype(np.float64)
    members = sp.csr_matrix((np.ones(len(of_pixel)), (of_pixel, np.arange(len(of_pixel)))),
                            shape=(len(number), A.shape[0]))
    means = sp.csr_matrix(sp.diags(1.0 / counts) @ (members @ A))
    means.sort_indices()
    return PixelClasses(A=means, counts=counts, of_pixel=of_pixel)
