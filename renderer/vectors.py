"""Row-wise operations on ``(n, 3)`` arrays of vectors, the tracer's hot path.

The tracer's ray arrays are column-major (``order="F"``: each coordinate
contiguous, as ``primary_rays`` makes them; element-wise results keep the
layout).  numpy runs a broadcast such as ``v * t[:, None]`` or ``v + c`` over
the contiguous axis: three values per inner loop on a row-major array, against
long runs over n on a column-major one.  The helpers here keep the layout.

``dot`` sums the three products column by column, which beats
``np.linalg.norm(..., axis=1)`` and ``(a*b).sum(1)`` on arrays of 3-vectors and,
unlike ``einsum`` and BLAS, rounds a row the same in any layout and any batch, so
every module uses these.  ``take_rows`` is ``a[index]``:
numpy's fancy indexing copies a 3-vector at a time and holds the GIL, where
``np.take`` does not.  The measured ratios are in docs/design.md, "Measured
speed ratios".
"""
from __future__ import annotations

import numpy as np


#: POV-Ray's greyscale weights of red, green and blue (RED_INTENSITY ..., base/types.h).
GREY = np.array([0.297, 0.589, 0.114])

def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``(n,)`` dot products of the rows of ``a`` and ``b``, each row summed in
    the same order whatever the arrays' layout and length (einsum rounds a row
    differently in a column-major array than in a row-major one, so that a shape
    tested on a gathered subset of the rays would not give the same hits)."""
    product = np.multiply(a[:, 0], b[:, 0])
    term = np.empty_like(product)
    np.multiply(a[:, 1], b[:, 1], out=term)
    product += term
    np.multiply(a[:, 2], b[:, 2], out=term)
    product += term
    return product


def dot_each(v: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``(n,)`` dot products of the rows of ``v`` with one vector ``w`` (3,), each
    row's sum in the same order whatever the batch: ``v @ w`` (BLAS) rounds a row
    differently with the batch's length, so a shape tested on a subset of the rays
    (renderer.bvh) would not give the same hits."""
    return v[:, 0] * w[0] + v[:, 1] * w[1] + v[:, 2] * w[2]


def norm(v: np.ndarray) -> np.ndarray:
    """``(n,)`` Euclidean lengths of the rows."""
    return np.sqrt(dot(v, v))


def normalize(v: np.ndarray) -> np.ndarray:
    """The rows scaled to unit length."""
    return v / norm(v)[:, None]


def _column_major(a: np.ndarray) -> bool:
    return a.ndim == 2 and a.flags.f_contiguous and not a.flags.c_contiguous


def take_rows(a: np.ndarray, index: np.ndarray) -> np.ndarray:
    """``a[index]`` for integer ``index``: the rows of ``a`` (n, ...) at ``index``, in
    ``a``'s layout (a column-major gather is three contiguous ones)."""
    if _column_major(a):
        return np.take(a.T, index, axis=1).T
    return np.take(a, index, axis=0)


def times(v: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """``v @ matrix`` for vectors ``v`` (n, 3), in ``v``'s layout."""
    if _column_major(v):
        return (matrix.T @ v.T).T
    return v @ matrix
