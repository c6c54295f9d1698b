"""The gamut as linear inequalities, linearised pixel constraints, and the QP step.

Both kinds of device gamut are convex polytopes in device space,
``{x : N x <= h}``: a monitor's unit cube (6 faces) and a printer's hull
(``device.polytope``, 296 facets for FOGRA39).  A pixel ``x_p(z)`` is in
gamut when ``N_f x_p(z) <= h_f`` for every facet f; linearised at z,

    N_f (x_p + J_p dz) <= h_f,

a linear inequality in the step dz whose row ``N_f J_p`` is
``(N_f M)_c (A_p G_c)`` (``solver.problem``).  The step of ``solver.ddr``
minimises the Gauss-Newton model of the picture change subject to these
rows and to box bounds: a strictly convex QP with few unknowns (3 per
colour) and many, mostly redundant, rows.  ``solve_qp`` solves it exactly
as a least-distance program, by Lawson and Hanson's reduction to
non-negative least squares (Lawson & Hanson, *Solving Least Squares
Problems*, 1974, ch. 23), whose cost grows with the number of rows only
through matrix-vector products.
"""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from functools import lru_cache

import numpy as np
from scipy.linalg import cho_factor, cho_solve, solve_triangular

from solver.gamut import TINY

#: Rows per chunk of the tall, thin products with the facet normals.  OpenBLAS
#: goes multi-threaded from about 4096 rows, and on a busy 2-core machine its
#: threads then wait for each other: measured 2.8 s against 0.3 s for 307 200
#: pixels x 60 facets at load 7.  Chunks this small stay single-threaded.
CHUNK = 2048


class Halfspaces:
    """A gamut ``{x : N x <= h}`` with unit outward normals N (F, 3): what
    ``device.halfspaces()`` returns (``unit_cube``: the six faces of a monitor,
    whose slack has a faster form)."""

    def __init__(self, normals: np.ndarray, offsets: np.ndarray, unit_cube: bool = False):
        self.normals = np.asarray(normals, dtype=np.float64)
        self.offsets = np.asarray(offsets, dtype=np.float64)
        self.unit_cube = unit_cube

    def facet_slacks(self, x: np.ndarray) -> np.ndarray:
        """(n, F) ``N_f x - h_f`` of device colours ``x`` (n, 3)."""
        out = np.empty((len(x), len(self.offsets)))
        for start in range(0, len(x), CHUNK):
            np.matmul(x[start:start + CHUNK], self.normals.T, out=out[start:start + CHUNK])
        out -= self.offsets
        return out

    def slack(self, x: np.ndarray) -> np.ndarray:
        """(n,) ``max_f N_f x - h_f``: > 0 outside; inside, minus the distance to the
        nearest facet plane.  1-Lipschitz in x (unit normals)."""
        if self.unit_cube:  # column-wise maxima: numpy reduces short rows slowly
            r, g, b = x[:, 0], x[:, 1], x[:, 2]
            return np.maximum(np.maximum(np.maximum(r, g), b) - 1.0,
                              -np.minimum(np.minimum(r, g), b))
        # facets x pixels, reduced across rows: numpy's maximum over 60 long rows
        # beats the maximum over 2048 rows of 60 (docs/design.md, "Measured speed ratios")
        out = np.empty(len(x))
        offsets = self.offsets[:, None]
        for start in range(0, len(x), CHUNK):
            slacks = self.normals @ x[start:start + CHUNK].T
            slacks -= offsets
            out[start:start + CHUNK] = slacks.max(axis=0)
        return out


#: Rows per task of ``in_chunks``: the device functions (CIELAB, CIEDE2000,
#: projection) are element-wise numpy loops, which release the GIL, so tasks
#: this large run in parallel on threads (1.65x on two cores for CIEDE2000 of
#: 91 000 pixels), while their small 3x3 products stay below OpenBLAS's
#: threading threshold.
TASK_ROWS = 8192


def cpu_count() -> int:
    """CPUs this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


@lru_cache(maxsize=1)
def _pool() -> ThreadPoolExecutor:
    """The threads of ``in_chunks``, started on first use and shared."""
    return ThreadPoolExecutor(cpu_count(), thread_name_prefix="ddrc-solver")


def in_chunks(function, *arrays: np.ndarray) -> np.ndarray:
    """``function(*arrays)`` of row-wise device functions, ``TASK_ROWS`` rows per task,
    the tasks spread over one thread per CPU.  The result is the same as one call."""
    n = len(arrays[0])
    if n <= TASK_ROWS:
        return function(*arrays)

    def task(start: int) -> np.ndarray:
        return function(*(a[start:start + TASK_ROWS] for a in arrays))

    starts = range(0, n, TASK_ROWS)
    return np.concatenate(list(map(task, starts) if cpu_count() == 1 else _pool().map(task, starts)))


def pixel_rows(problem, G: np.ndarray, normals: np.ndarray, pixels: np.ndarray,
               facets: np.ndarray, slope: np.ndarray | None = None) -> np.ndarray:
    """(n, 3V): rows ``N_f J_p`` of the linearised constraints for pairs (pixels[k],
    facets[k]); ``slope`` is the problem's ``slopes(z)`` at the ``z`` of ``G``."""
    unique, where = np.unique(pixels, return_inverse=True)
    A = problem.A[unique]
    NM = normals @ problem.M  # (F, 3): facet normals in working channels
    rows = np.empty((len(pixels), G.shape[1], 3))
    for c in range(3):
        factor = NM[facets, c] if slope is None else NM[facets, c] * slope[pixels, c]
        rows[:, :, c] = (A @ G[:, :, c])[where] * factor[:, None]
    return rows.reshape(len(pixels), -1)


#: Rows (3V + 1) up to which ``solve_qp`` uses ``nnls_wide``: its fresh least-squares
#: solves grow with the square of the positive set, scipy's updated factorisation
#: does not (measured on bench.scaling's generated scene: docs/design.md,
#: "Measured speed ratios").
WIDE_NNLS_ROWS = 100


def nnls_wide(A: np.ndarray, b: np.ndarray, maxiter: int) -> tuple[np.ndarray, bool]:
    """argmin ``|A x - b|`` subject to ``x >= 0``, for ``A`` (k, m) with few rows.

    Lawson and Hanson's active-set method (*Solving Least Squares Problems*,
    1974, ch. 23, algorithm NNLS), which never has more than k variables
    positive: each step is one product ``A^T r`` over all m columns and a
    least-squares solve over at most k of them.  The least-distance programs
    of ``solve_qp`` have k = 3V + 1 rows and thousands of columns, where this
    beats ``scipy.optimize.nnls`` (which factors all m columns) while k is
    small (``WIDE_NNLS_ROWS``); tests check the two
    agree.  Returns ``(x, finished)``: ``finished`` is False when ``maxiter``
    outer steps did not reach the optimum (``x`` is then the last, feasible,
    iterate).
    """
    k, m = A.shape
    x = np.zeros(m)
    if not m:
        return x, True
    passive = np.zeros(m, dtype=bool)
    refused = np.zeros(m, dtype=bool)  # entered at a rounding-level gradient and left at once
    rounding = 10 * np.finfo(np.float64).eps
    # the rounding level of a gradient A^T (b - A x): |A| |b| times eps, per term summed
    tolerance = rounding * max(k, m) * np.abs(A).max() * np.linalg.norm(b)
    for _ in range(maxiter):
        gradient = A.T @ (b - A @ x)
        gradient[passive | refused] = -np.inf
        j = int(np.argmax(gradient))
        if gradient[j] <= tolerance:
            return x, True
        passive[j] = True
        P = np.flatnonzero(passive)
        z = np.linalg.lstsq(A[:, P], b, rcond=None)[0]
        if z[np.searchsorted(P, j)] <= 0.0:
            passive[j], refused[j] = False, True
            continue
        refused[:] = False
        while np.any(z <= 0.0):
            # from x towards z until the first passive variable reaches 0; it leaves
            shrinking = z <= 0.0
            ratios = x[P][shrinking] / (x[P][shrinking] - z[shrinking])
            alpha = ratios.min()
            x[P] += alpha * (z - x[P])
            x[P[shrinking][ratios == alpha]] = 0.0
            passive[P[x[P] <= rounding * x[P].max()]] = False
            x[~passive] = 0.0
            P = np.flatnonzero(passive)
            z = np.linalg.lstsq(A[:, P], b, rcond=None)[0]
        x[P] = z
    return x, False


class InfeasibleStep(Exception):
    """The linearised constraints and the box have no common point."""


def solve_qp(H: np.ndarray, g: np.ndarray, rows: np.ndarray, rhs: np.ndarray,
             lower: np.ndarray, upper: np.ndarray, damping: float = 1e-9) -> np.ndarray:
    """argmin ``g.s + s.H.s/2`` s.t. ``rows @ s <= rhs`` and ``lower <= s <= upper``.

    Columns are scaled by ``D = sqrt(diag H)`` and ``damping`` (relative) is
    added to the diagonal so that a rank-deficient H still gives a unique
    step.  With ``H = R^T R`` and ``u = R s + R^-T g`` the problem is the
    least-distance program ``min |u|`` s.t. ``E u >= f``, solved by NNLS on
    ``[E^T; f^T]`` (``nnls_wide`` for few variables, else scipy's).  Raises
    InfeasibleStep.
    """
    d = np.sqrt(np.maximum(np.diag(H), 0.0))
    top = d.max(initial=0.0)
    if top == 0.0:
        raise InfeasibleStep("no variable moves any pixel")
    d = np.maximum(d, 1e-9 * top)
    Hs = H / np.outer(d, d)
    Hs[np.diag_indices_from(Hs)] += damping
    gs = g / d
    factor = cho_factor(Hs, lower=False)
    R = np.triu(factor[0])
    free = -cho_solve(factor, gs)  # the unconstrained minimiser, scaled
    n = len(g)
    eye = np.eye(n)
    bounded_above, bounded_below = np.isfinite(upper), np.isfinite(lower)
    C = np.vstack([rows / d, eye[bounded_above], -eye[bounded_below]])
    b = np.concatenate([rhs, (upper * d)[bounded_above], -(lower * d)[bounded_below]])
    # C y <= b with y = R^-1 u + free:  (-C R^-1) u >= C free - b
    E = -solve_triangular(R, C.T, trans="T").T  # C R^-1 = (R^-T C^T)^T
    f = C @ free - b
    if np.all(f <= 0):
        return free / d
    scale = max(np.abs(E).max(initial=0.0), np.abs(f).max(initial=0.0), TINY)
    system = np.vstack([E.T, f[None, :]]) / scale
    target = np.zeros(n + 1)
    target[n] = 1.0
    if n + 1 <= WIDE_NNLS_ROWS:
        w, finished = nnls_wide(system, target, maxiter=50 * (n + 1))
    else:
        from scipy.optimize import nnls  # 0.1 s to import, for many colours only

        try:
            w, finished = nnls(system, target, maxiter=50 * (n + 1) + 10 * system.shape[1])[0], True
        except RuntimeError:  # scipy's iteration limit
            finished = False
    if not finished:
        raise InfeasibleStep("the least-distance program did not finish within its iteration limit")
    residual = system @ w - target
    if residual[n] > -1e-10:
        raise InfeasibleStep("the linearised gamut constraints cannot all be met")
    u = -residual[:n] / residual[n]
    y = solve_triangular(R, u) + free
    return y / d
