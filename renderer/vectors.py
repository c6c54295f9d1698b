"""Row-wise operations on ``(n, 3)`` arrays of vectors, the tracer's hot path.

The tracer's ray arrays are column-major (``order="F"``: each coordinate
contiguous, as ``primary_rays`` makes them; element-wise results keep the
layout).  numpy runs a broadcast such as ``v * t[:, None]`` or ``v + c`` over
the contiguous axis: three values per inner loop on a row-major array,
4-9x slower than over n on a column-major one (32768 rays).  Renders take
1.2-1.6x less CPU time for it (docs/renderer.md, "Tiles and threads").  The
helpers here keep the layout.

``einsum`` beats ``np.linalg.norm(..., axis=1)`` and ``(a*b).sum(1)`` by 2-3x
on arrays of 3-vectors (measured on 131072 rays), so every module uses these.
``take_rows`` is ``a[index]``: numpy's fancy indexing copies a 3-vector at a
time and holds the GIL, 6x slower than ``np.take`` on 32768 rows and slower
still on two threads (0.6x), where ``np.take`` runs 1.9x faster.
"""
from __future__ import annotations

import numpy as np


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``(n,)`` dot products of the rows of ``a`` and ``b``."""
    return np.einsum("ij,ij->i", a, b)


def norm(v: np.ndarray) -> np.ndarray:
    """``(n,)`` Euclidean lengths of the rows."""
    return np.sqrt(np.einsum("ij,ij->i", v, v))


def normalize(v: np.ndarray) -> np.ndarray:
    """The rows scaled to unit length."""
    return v / norm(v)[:, None]


def _column_major(a: np.ndarray) -> bool:
    return a.ndim == 2 and a.flags.f_contiguous and not a.flags.c_contiguous


def take_rows(a: np.ndarray, index: np.ndarray) -> np.ndarray:
    """``a[index]`` for integer ``index``: the rows of ``a`` (n, ...) at ``index``, in
    ``a``'s layout (a column-major gather is three contiguous ones, 5x faster)."""
    if _column_major(a):
        return np.take(a.T, index, axis=1).T
    return np.take(a, index, axis=0)


def times(v: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """``v @ matrix`` for vectors ``v`` (n, 3), in ``v``'s layout."""
    if _column_major(v):
        return (matrix.T @ v.T).T
    return v @ matrix
