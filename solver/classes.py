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

from solver.gram import RowPatterns

#: Contribution agreement (linear working-space units) within which pixels share a
#: class: 1e-4 is 0.1 ΔE00 even next to black, a fifth of the default tolerance.
RESOLUTION = 1e-4

#: Odd multipliers for hashing a quantised row to one int64 (wrapping arithmetic).
_HASH = np.random.default_rng(20261215).integers(1, 2 ** 62, 64, dtype=np.int64) | 1


def _classes_of(codes: np.ndarray):
    """(inverse, counts) of the distinct integer rows of ``codes`` (n, k): each row's
    class, numbered in the order of the rows' hashes, and the classes' sizes.

    One int64 hash per row, grouped by numpy's hash table; if two different rows
    share a hash (checked, so a collision cannot merge them) the exact, slower
    ``np.unique(axis=0)`` decides.
    """
    with np.errstate(over="ignore"):
        hashes = codes @ np.resize(_HASH, codes.shape[1])
    distinct, inverse = np.unique(hashes, return_inverse=True, sorted=False)
    rank = np.empty(len(distinct), dtype=np.int64)
    rank[np.argsort(distinct)] = np.arange(len(distinct))  # numbering independent of the table
    inverse = rank[inverse.ravel()]
    member = np.empty(len(distinct), dtype=np.int64)
    member[inverse] = np.arange(len(codes))  # one row of each class
    if not np.array_equal(codes[member][inverse], codes):
        _, inverse = np.unique(codes, axis=0, return_inverse=True)
        inverse = inverse.ravel()
    return inverse, np.bincount(inverse)


@dataclass
class PixelClasses:
    A: sp.csr_matrix  # (C, K) each class's row: the mean of its members' rows
    counts: np.ndarray  # (C,) float: how many pixels each class stands for
    of_pixel: np.ndarray  # (N,) int: the class of every pixel


def pixel_classes(patterns: RowPatterns, scale: np.ndarray, resolution: float = RESOLUTION,
                  limit: float = np.inf) -> PixelClasses | None:
    """The classes of the rows grouped in ``patterns``, or None as soon as there
    are more than ``limit`` of them.

    ``scale`` (K,) is each column's magnitude (the rows are compared as
    ``A[p, k] * scale[k]``).  Rows are classed within their sparsity pattern;
    rows of rare patterns stay classes of one, and the rows without coefficients
    are one class.
    """
    rows, columns, values, counts = [], [], [], []
    of_pixel = np.full(patterns.shape[0], -1, dtype=np.int64)
    n_rest = patterns.rest.shape[0]  # rows of rare patterns: one class each, placed last
    n_classes = 0
    for members, pattern, dense in patterns.groups:
        codes = np.rint(dense * (scale[pattern] / resolution)).astype(np.int64)
        inverse, sizes = _classes_of(codes)
        if n_rest + n_classes + len(sizes) > limit:
            return None
        sums = np.zeros((len(sizes), len(pattern)))
        for j in range(len(pattern)):
            sums[:, j] = np.bincount(inverse, weights=dense[:, j], minlength=len(sizes))
        rows.append(np.repeat(np.arange(n_classes, n_classes + len(sizes)), len(pattern)))
        columns.append(np.tile(pattern, len(sizes)))
        values.append((sums / sizes[:, None]).ravel())
        counts.append(sizes.astype(np.float64))
        of_pixel[members] = inverse + n_classes
        n_classes += len(sizes)
    rest = patterns.rest.tocoo()
    rows.append(rest.row + n_classes)
    columns.append(rest.col)
    values.append(rest.data)
    counts.append(np.ones(n_rest))
    of_pixel[patterns.rest_rows] = np.arange(n_classes, n_classes + n_rest)
    n_classes += n_rest
    empty = of_pixel < 0
    if empty.any():  # pixels no colour reaches (all coefficients 0): one class of zero rows
        counts.append(np.array([float(np.count_nonzero(empty))]))
        of_pixel[empty] = n_classes
        n_classes += 1
    A = sp.csr_matrix((np.concatenate(values), (np.concatenate(rows), np.concatenate(columns))),
                      shape=(n_classes, patterns.shape[1]))
    return PixelClasses(A=A, counts=np.concatenate(counts), of_pixel=of_pixel)
