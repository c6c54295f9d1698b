"""The interior point's Newton steps, compiled (numba).

``solver.constraints.interior_point_qp`` runs Mehrotra's predictor-corrector
method (``mehrotra``) on ``C x + s = b, s >= 0``.  Every Newton step solves a
system ``H + C^T W C`` whose pattern is the same for all of one QP's steps: only
the weights W change.  Its fill-reducing order and the pattern of its Cholesky
factor are found once a QP (``symbolic``); each step sums the rows' weighted
products into the matrix (``add_group_products``) and computes the factor's
numbers alone (``numeric``, the up-looking algorithm: T. A. Davis, *Direct
Methods for Sparse Linear Systems*, SIAM 2006, chapter 4), where a general
sparse LU would order, analyse and pivot the matrix again at every step.  The
matrix is symmetric positive definite (a ridge on H, positive weights): no
pivoting is needed.

Matrices are in compressed rows or columns as three arrays (``*p`` starts,
``*i`` indices, ``*x`` values).  The Newton matrix is its upper triangle in
compressed columns, permuted to its fill-reducing order (``up``, ``ui``,
``ux``); the factor L is in compressed columns with its diagonal first in each
column (``lp``, ``li``, ``lx``).
"""
from __future__ import annotations

import numpy as np

from solver.compiled import announce_first_compilation  # before numba: its cache folder
from numba import njit  # noqa: E402

announce_first_compilation("_interior_point_kernel.mehrotra", "the solver's interior point")

#: ``mehrotra``'s outcomes.
CONVERGED, FAILED, OUT_OF_STEPS = 0, 1, 2


@njit(cache=True, nogil=True)
def _row_pattern(k, up, ui, parent, stack, mark):
    """The columns of row ``k`` of L, in ``stack[top:]`` in an order that visits a
    column after every column it depends on (the elimination tree's paths from
    the nonzeros of column ``k`` of the upper triangle); returns ``top``."""
    n = len(parent)
    top = n
    mark[k] = k
    for p in range(up[k], up[k + 1]):
        i = ui[p]
        length = 0
        while mark[i] != k:
            stack[length] = i
            length += 1
            mark[i] = k
            i = parent[i]
        while length > 0:
            top -= 1
            length -= 1
            stack[top] = stack[length]
    return top


@njit(cache=True, nogil=True)
def symbolic(up, ui):
    """(parent, lp): the elimination tree and the column starts of L."""
    n = len(up) - 1
    parent = np.full(n, -1, dtype=np.int64)
    ancestor = np.full(n, -1, dtype=np.int64)
    for k in range(n):
        for p in range(up[k], up[k + 1]):
            i = ui[p]
            while i != -1 and i < k:
                following = ancestor[i]
                ancestor[i] = k
                if following == -1:
                    parent[i] = k
                i = following
    counts = np.ones(n, dtype=np.int64)  # the diagonal
    stack = np.empty(n, dtype=np.int64)
    mark = np.full(n, -1, dtype=np.int64)
    for k in range(n):
        for position in range(_row_pattern(k, up, ui, parent, stack, mark), n):
            counts[stack[position]] += 1
    lp = np.zeros(n + 1, dtype=np.int64)
    lp[1:] = np.cumsum(counts)
    return parent, lp


@njit(cache=True, nogil=True)
def numeric(up, ui, ux, parent, lp, li, lx):
    """L's rows ``li`` and values ``lx`` (filled in place); False if the matrix is
    not positive definite to working precision."""
    n = len(parent)
    x = np.zeros(n)
    stack = np.empty(n, dtype=np.int64)
    mark = np.full(n, -1, dtype=np.int64)
    free = lp[:-1].copy()  # the next free slot of each column
    for k in range(n):
        top = _row_pattern(k, up, ui, parent, stack, mark)
        for p in range(up[k], up[k + 1]):
            x[ui[p]] = ux[p]
        d = x[k]
        x[k] = 0.0
        for position in range(top, n):
            i = stack[position]
            lki = x[i] / lx[lp[i]]
            x[i] = 0.0
            for p in range(lp[i] + 1, free[i]):
                x[li[p]] -= lx[p] * lki
            d -= lki * lki
            p = free[i]
            free[i] += 1
            li[p] = k
            lx[p] = lki
        if not d > 0.0:
            return False
        p = free[k]
        free[k] += 1
        li[p] = k
        lx[p] = np.sqrt(d)
    return True


@njit(cache=True, nogil=True)
def solve(lp, li, lx, b):
    """``x`` with ``L L^T x = b``."""
    n = len(lp) - 1
    x = b.copy()
    for j in range(n):
        x[j] /= lx[lp[j]]
        xj = x[j]
        for p in range(lp[j] + 1, lp[j + 1]):
            x[li[p]] -= lx[p] * xj
    for j in range(n - 1, -1, -1):
        total = x[j]
        for p in range(lp[j] + 1, lp[j + 1]):
            total -= lx[p] * x[li[p]]
        x[j] = total / lx[lp[j]]
    return x




@njit(cache=True, nogil=True)
def add_group_products(ux, first, last, slot_start, slots, cp, cx, w):
    """Add ``C^T diag(w) C`` to the Newton matrix's values ``ux``.

    The rows of C (``cp``, ``cx``: its row starts and values) come in groups of rows
    with the same columns: group g is the rows ``first[g]`` to ``last[g]``, whose
    pairs of nonzeros (the upper triangle of ``c_r c_r^T``, row by row) land at
    ``ux[slots[slot_start[g] + p]]``.
    """
    for g in range(len(first)):
        begin, end = first[g], last[g]
        length, base = cp[begin + 1] - cp[begin], cp[begin]
        p = 0
        for i in range(length):
            for j in range(i, length):
                total = 0.0
                for r in range(begin, end):
                    at = base + (r - begin) * length
                    total += w[r] * cx[at + i] * cx[at + j]
                ux[slots[slot_start[g] + p]] += total
                p += 1


@njit(cache=True, nogil=True)
def factorise(system, w):
    """Factorise the Newton matrix of weights ``w`` (``system``:
    ``solver.constraints.NewtonSystem.arrays``); False if it is not positive
    definite to working precision."""
    (h_values, up, ui, ux, parent, lp, li, lx, order,
     first, last, slot_start, slots, cp, cx) = system
    ux[:] = h_values
    add_group_products(ux, first, last, slot_start, slots, cp, cx, w)
    return numeric(up, ui, ux, parent, lp, li, lx)


@njit(cache=True, nogil=True)
def solve_factorised(system, r):
    """``x`` of the Newton matrix last factorised (``factorise``) and ``r``."""
    lp, li, lx, order = system[5], system[6], system[7], system[8]
    x = np.empty(len(r))
    x[order] = solve(lp, li, lx, r[order])
    return x


@njit(cache=True, nogil=True)
def _matvec(ap, ai, ax, x):
    """``A @ x`` of a matrix in compressed rows."""
    out = np.zeros(len(ap) - 1)
    for i in range(len(ap) - 1):
        total = 0.0
        for p in range(ap[i], ap[i + 1]):
            total += ax[p] * x[ai[p]]
        out[i] = total
    return out


@njit(cache=True, nogil=True)
def _transposed_matvec(ap, ai, ax, y, n):
    """``A^T @ y`` of a matrix of ``n`` columns in compressed rows."""
    out = np.zeros(n)
    for i in range(len(ap) - 1):
        yi = y[i]
        for p in range(ap[i], ap[i + 1]):
            out[ai[p]] += ax[p] * yi
    return out


@njit(cache=True, nogil=True)
def _dot(a, b):
    """``a @ b`` in this thread (numba's would call BLAS, which may start threads)."""
    total = 0.0
    for i in range(len(a)):
        total += a[i] * b[i]
    return total


@njit(cache=True, nogil=True)
def _longest_step(s, ds, y, dy):
    """The largest alpha in (0, 1] keeping ``s + alpha ds`` and ``y + alpha dy`` >= 0."""
    alpha = 1.0
    for i in range(len(s)):
        if ds[i] < 0.0:
            alpha = min(alpha, -s[i] / ds[i])
        if dy[i] < 0.0:
            alpha = min(alpha, -y[i] / dy[i])
    return alpha


@njit(cache=True, nogil=True, error_model="numpy")
def mehrotra(x, s, y, hp, hi, hx, g, cp, ci, cx, b, tolerance, diverged, steps, resume, system):
    """Newton steps of Mehrotra's method from ``(x, s, y)`` (updated in place) until
    the residuals and the mean complementarity are within ``tolerance`` (relative to
    ``b`` and ``g``), at most ``steps`` of them; ``resume``: the first step is taken
    without the test (the caller found the iterate not good enough).  ``hp, hi, hx``: H in compressed rows
    (symmetric); ``cp, ci, cx``: C; ``system``: the Newton matrix's arrays
    (``solver.constraints.NewtonSystem``).  Returns (outcome, steps taken):
    ``CONVERGED``; ``FAILED`` when the multipliers pass ``diverged``, a slack
    reaches 0 or the matrix is not positive definite; ``OUT_OF_STEPS``."""
    n, m = len(g), len(b)
    scale_b, scale_g = 1.0 + np.abs(b).max(), 1.0 + np.abs(g).max()
    for step in range(steps):
        rd = _matvec(hp, hi, hx, x) + g + _transposed_matvec(cp, ci, cx, y, n)
        rp = _matvec(cp, ci, cx, x) + s - b
        mu = _dot(s, y) / m
        if ((step > 0 or not resume) and np.abs(rp).max() <= tolerance * scale_b
                and np.abs(rd).max() <= tolerance * scale_g and mu <= tolerance):
            return CONVERGED, step
        if np.abs(y).max() > diverged * scale_g:
            return FAILED, step
        w = y / s
        if not np.all(np.isfinite(w)):
            return FAILED, step  # a slack reached 0: no interior left
        if not factorise(system, w):
            return FAILED, step
        sy = s * y
        complementarity = sy
        for corrector in range(2):
            # the affine-scaling (predictor) direction, then the corrector's
            weighted = (y * rp - complementarity) / s
            r = -rd - _transposed_matvec(cp, ci, cx, weighted, n)
            dx = solve_factorised(system, r)
            cdx = _matvec(cp, ci, cx, dx)
            ds = -rp - cdx
            dy = weighted + w * cdx
            alpha = _longest_step(s, ds, y, dy)
            if corrector == 0:
                sigma = (_dot(s + alpha * ds, y + alpha * dy) / m / mu) ** 3
                complementarity = sy + ds * dy - sigma * mu
        alpha = min(1.0, 0.99 * alpha)
        x += alpha * dx
        s += alpha * ds
        y += alpha * dy
    return OUT_OF_STEPS, steps
