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
through matrix-vector products.  A problem of many colours (scipy.sparse
models, ``solver.problem.SPARSE_VARIABLES``) takes an interior-point method
on the nonzeros instead, polished to the same vertex (``interior_point_qp``).
"""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from functools import lru_cache

import numpy as np
import scipy.sparse as sp
from scipy.linalg import cho_factor, cho_solve, solve_triangular

from solver.gamut import TINY

#: Multiply-adds per product with the facet normals (rows x 3 x facets).  OpenBLAS
#: runs a product above twice 65536 x 4 of them on threads, and on a busy 2-core
#: machine its threads then wait for each other: measured 2.8 s against 0.3 s for
#: 307 200 pixels x 60 facets at load 7, and 5.4 s against 0.35 s (CPU 1.67 s
#: against 0.15 s) for 76 800 pixels x 296 facets at load 7 with 2048-row chunks
#: against 295.  Products of this many stay single-threaded.
PRODUCT_SIZE = 1 << 18


class Halfspaces:
    """A gamut ``{x : N x <= h}`` with unit outward normals N (F, 3): what
    ``device.halfspaces()`` returns (``unit_cube``: the six faces of a monitor,
    whose slack has a faster form)."""

    def __init__(self, normals: np.ndarray, offsets: np.ndarray, unit_cube: bool = False):
        self.normals = np.asarray(normals, dtype=np.float64)
        self.offsets = np.asarray(offsets, dtype=np.float64)
        self.unit_cube = unit_cube
        #: rows per product with the normals (``PRODUCT_SIZE``)
        self.chunk = max(1, PRODUCT_SIZE // (3 * max(len(self.offsets), 1)))

    def facet_slacks(self, x: np.ndarray) -> np.ndarray:
        """(n, F) ``N_f x - h_f`` of device colours ``x`` (n, 3)."""
        out = np.empty((len(x), len(self.offsets)))
        chunk = self.chunk
        for start in range(0, len(x), chunk):
            np.matmul(x[start:start + chunk], self.normals.T, out=out[start:start + chunk])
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
        offsets, chunk = self.offsets[:, None], self.chunk
        for start in range(0, len(x), chunk):
            slacks = self.normals @ x[start:start + chunk].T
            slacks -= offsets
            out[start:start + chunk] = slacks.max(axis=0)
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


def pixel_rows(problem, G, normals: np.ndarray, pixels: np.ndarray,
               facets: np.ndarray, slope: np.ndarray | None = None):
    """(n, 3V): rows ``N_f J_p`` of the linearised constraints for pairs (pixels[k],
    facets[k]); ``slope`` is the problem's ``slopes(z)`` at the ``z`` of ``G`` (a
    ``MonomialJacobian``).  A csr matrix for a ``sparse`` problem (a pixel's row
    touches only the colours that reach it), else an array."""
    unique, where = np.unique(pixels, return_inverse=True)
    A = problem.A[unique]
    NM = normals @ problem.M  # (F, 3): facet normals in working channels
    parts = []
    for c in range(3):
        factor = NM[facets, c] if slope is None else NM[facets, c] * slope[pixels, c]
        parts.append((sp.diags(factor) @ (A @ G.channel(c)).tocsr()[where]).tocoo())
    rows = sp.csr_matrix((np.concatenate([part.data for part in parts]),
                          (np.concatenate([part.row for part in parts]),
                           np.concatenate([3 * part.col + c for c, part in enumerate(parts)]))),
                         shape=(len(pixels), 3 * G.shape[1]))
    return rows if problem.sparse else rows.toarray()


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


def solve_qp(H, g: np.ndarray, rows, rhs: np.ndarray, lower: np.ndarray, upper: np.ndarray,
             damping: float = 1e-9) -> np.ndarray:
    """argmin ``g.s + s.H.s/2`` s.t. ``rows @ s <= rhs`` and ``lower <= s <= upper``.

    Columns are scaled by ``D = sqrt(diag H)`` and ``damping`` (relative) is
    added to the diagonal so that a rank-deficient H still gives a unique
    step.  Dense H: with ``H = R^T R`` and ``u = R s + R^-T g`` the problem is
    the least-distance program ``min |u|`` s.t. ``E u >= f``, solved by NNLS
    on ``[E^T; f^T]`` (``nnls_wide`` for few variables, else scipy's).  Sparse
    H and rows (scipy.sparse, a problem of many colours): ``interior_point_qp``,
    whose cost follows their nonzeros.  Raises InfeasibleStep.
    """
    d = np.sqrt(np.maximum(H.diagonal(), 0.0))
    top = d.max(initial=0.0)
    if top == 0.0:
        raise InfeasibleStep("no variable moves any pixel")
    d = np.maximum(d, 1e-9 * top)
    n = len(g)
    if sp.issparse(H):
        unscale = sp.diags(1.0 / d)
        Hs = unscale @ H @ unscale + damping * sp.identity(n)
        return interior_point_qp(Hs.tocsc(), g / d, sp.csr_matrix(rows) @ unscale, rhs,
                                 lower * d, upper * d) / d
    Hs = H / np.outer(d, d)
    Hs[np.diag_indices_from(Hs)] += damping
    gs = g / d
    factor = cho_factor(Hs, lower=False)
    R = np.triu(factor[0])
    free = -cho_solve(factor, gs)  # the unconstrained minimiser, scaled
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


#: ``interior_point_qp`` polishes its answer once the residuals and the mean
#: complementarity are below this, relative: close enough for the active rows to
#: show; the polished vertex agrees with the dense path's to about 1e-14
#: (tests/test_sparse_solver.py).
IPM_TOLERANCE = 1e-9

#: When the polish fails at a tolerance, the method goes on to this times it, down to
#: the floor (then its own answer stands): each factor of 100 costs about 2 steps.
IPM_TIGHTER = 1e-2
IPM_TOLERANCE_FLOOR = 1e-14

#: Newton steps at most: Mehrotra's method takes 11-25 on the fits measured.
IPM_MAX_ITER = 100

#: Multipliers this large (on unit rows and a unit-diagonal H) mean the
#: constraints have no common point: the iterates chase a point at infinity.
IPM_DIVERGED = 1e10


class NewtonSystem:
    """The arrays of ``(H + C^T diag(w) C) x = r`` for ``solver._interior_point_kernel``.

    ``C^T diag(w) C = sum_r w_r c_r c_r^T``: every pair of nonzeros of one row
    of C adds ``w_r c_ri c_rj`` at (i, j).  Rows with the same columns (a
    pixel's rows for its facets, the pixels of one sphere) add into the same
    entries, so the rows are grouped by their columns once, and each pair of a
    group lands in one place of the matrix.  The matrix is symmetric positive
    definite (H has a ridge, the weights are positive): its upper triangle, in a
    fill-reducing order (COLAMD's, from SuperLU, found once on a diagonally
    dominant matrix of the pattern), and the pattern of its Cholesky factor are
    found here, once a QP.  ``C`` is the matrix's rows in their groups' order
    (``row_order``), ``arrays`` what ``solver._interior_point_kernel`` takes.
    """

    def __init__(self, H: sp.csc_matrix, C: sp.csr_matrix, kernel):
        from scipy.sparse.linalg import splu

        n = H.shape[0]
        H = H.tocoo()
        upper = H.row <= H.col
        firsts, seconds = [H.row[upper]], [H.col[upper]]  # (i, j), i <= j in C's columns
        per_row = np.diff(C.indptr)
        rows, first, pairs = [], [], []
        grouped = 0
        for length in np.unique(per_row[per_row > 0]):
            members = np.flatnonzero(per_row == length)
            places = C.indptr[members][:, None] + np.arange(length)
            columns = C.indices[places]  # (rows, length), sorted within each row
            order = np.lexsort(columns.T[::-1])
            members, places, columns = members[order], places[order], columns[order]
            starts = np.flatnonzero(np.r_[True, np.any(columns[1:] != columns[:-1], axis=1)])
            a, b = np.triu_indices(length)
            rows.append(members)
            first.append(grouped + starts)
            pairs.append(np.full(len(starts), len(a)))
            grouped += len(members)
            firsts.append(columns[starts][:, a].ravel())  # (groups, pairs)
            seconds.append(columns[starts][:, b].ravel())
        first, pairs = np.concatenate(first), np.concatenate(pairs)
        first_col, second_col = np.concatenate(firsts), np.concatenate(seconds)
        both = np.sort(np.concatenate([first_col * n + second_col, second_col * n + first_col]))
        both = both[np.r_[True, both[1:] != both[:-1]]]  # column-major keys, H's diagonal among them
        rows_of = both % n
        stand_in = sp.csc_matrix((np.where(rows_of == both // n, float(n), 1.0), rows_of,
                                  np.searchsorted(both // n, np.arange(n + 1))), shape=(n, n))
        position = splu(stand_in, permc_spec="COLAMD", diag_pivot_thresh=0.0,
                        options={"SymmetricMode": True}).perm_c  # old index -> new
        i, j = position[first_col], position[second_col]
        keys = np.maximum(i, j).astype(np.int64) * n + np.minimum(i, j)  # column-major, upper
        unique, slot = np.unique(keys, return_inverse=True)
        up = np.searchsorted(unique // n, np.arange(n + 1)).astype(np.int64)
        ui = (unique % n).astype(np.int64)
        held = np.count_nonzero(upper)
        h_values = np.zeros(len(unique))
        h_values[slot[:held]] = H.data[upper]  # H's upper entries land in distinct places
        parent, lp = kernel.symbolic(up, ui)
        # C's rows group by group, so that a group's values are one block
        self.row_order = np.concatenate(rows)
        self.C = C[self.row_order]
        self.arrays = (
            h_values, up, ui, np.empty(len(unique)), parent, lp,
            np.empty(lp[-1], dtype=np.int64), np.empty(lp[-1]), np.argsort(position),
            first, np.r_[first[1:], grouped], np.r_[0, np.cumsum(pairs)[:-1]],
            slot[held:].astype(np.int64), self.C.indptr, self.C.data)


def interior_point_qp(H: sp.csc_matrix, g: np.ndarray, rows: sp.csr_matrix, rhs: np.ndarray,
                      lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """argmin ``g.x + x.H.x/2`` s.t. ``rows @ x <= rhs``, ``lower <= x <= upper``, for
    sparse positive definite H (scaled to a unit diagonal by ``solve_qp``).

    Mehrotra's predictor-corrector primal-dual interior-point method (Nocedal
    and Wright, *Numerical Optimization*, 2006, algorithm 16.4) on ``C x + s = b,
    s >= 0`` with the rows and the finite bounds as C (each row scaled to unit
    length), compiled (``solver._interior_point_kernel``).  Each Newton step
    solves ``(H + C^T (Y/S) C) dx = r``, whose pattern is that of H and of the
    rows' products: a colour that reaches few pixels meets few others, so its
    Cholesky factor (``NewtonSystem``) costs about its nonzeros.  Once the
    method is within ``IPM_TOLERANCE`` its answer is polished to the exact
    vertex (``_polished``).  Raises InfeasibleStep when the constraints have
    no common point or the method does not finish in ``IPM_MAX_ITER`` steps.
    """
    from scipy.sparse.linalg import splu

    from solver import _interior_point_kernel as kernel

    n = len(g)
    eye = sp.identity(n, format="csr")
    above, below = np.isfinite(upper), np.isfinite(lower)
    C = sp.vstack([rows, eye[above], -eye[below]]).tocsr()
    b = np.concatenate([rhs, upper[above], -lower[below]])
    norms = np.sqrt(np.asarray(C.multiply(C).sum(axis=1)).ravel())
    empty = norms == 0.0  # a row no variable moves: it holds or it cannot
    if np.any(b[empty] < 0.0):
        raise InfeasibleStep("a linearised gamut constraint no colour can move is violated")
    keep = np.flatnonzero(~empty)
    C = (sp.diags(1.0 / norms[keep]) @ C[keep]).tocsr()
    C.sort_indices()
    b = b[keep] / norms[keep]
    m = len(b)
    if not m:
        return -splu(H).solve(g)
    newton = NewtonSystem(H, C, kernel)
    system, C, b = newton.arrays, newton.C, b[newton.row_order]
    Hr = H.tocsr()
    matrices = (Hr.indptr.astype(np.int64), Hr.indices.astype(np.int64), Hr.data, g,
                C.indptr.astype(np.int64), C.indices.astype(np.int64), C.data, b)
    x, s, y = np.zeros(n), np.maximum(b, 1.0), np.ones(m)
    tolerance, answer, steps = IPM_TOLERANCE, None, 0  # answer: the last iterate within IPM_TOLERANCE
    while steps < IPM_MAX_ITER:
        outcome, taken = kernel.mehrotra(x, s, y, *matrices, tolerance, IPM_DIVERGED,
                                         IPM_MAX_ITER - steps, answer is not None, system)
        steps += taken
        if outcome != kernel.CONVERGED:
            break
        polished = _polished(H, g, C, b, y > s)
        if polished is not None:
            return polished
        # nearly dependent rows blur the active set: go on to a tighter tolerance
        answer, tolerance = x.copy(), tolerance * IPM_TIGHTER
        if tolerance < IPM_TOLERANCE_FLOOR:
            return answer
    if answer is not None:
        return answer
    raise InfeasibleStep("the linearised gamut constraints cannot all be met (the interior-point "
                         "method did not converge)")


#: A polished answer is kept if it breaks no row and no multiplier is negative by more
#: than this (relative to the rows' unit length and the unit diagonal of H).
POLISH_TOLERANCE = 1e-9


#: Rounds of the polish's active-set correction: the interior point's guess misses
#: a weakly active row (multiplier 1e-6) or holds an inactive one, rarely more.
POLISH_ROUNDS = 4


def _polished(H: sp.csc_matrix, g: np.ndarray, C: sp.csr_matrix, b: np.ndarray,
              active: np.ndarray) -> np.ndarray | None:
    """The exact minimiser, from the interior point's guess ``active`` of the active
    rows: held as equalities, the KKT system (one sparse LU, two steps of iterative
    refinement) gives a vertex; rows it breaks join and rows with negative
    multipliers leave, for ``POLISH_ROUNDS`` at most.  None if no round ends
    feasible with non-negative multipliers (or a round's guess is one tried before:
    the rounds would go round it again).

    The interior point's answer is accurate to its tolerance in the objective,
    which along the directions only the ridge of ``solve_qp`` decides leaves the
    step uncertain far above 1e-9; the vertex is the dense path's answer.
    """
    from scipy.sparse.linalg import splu

    n, active = len(g), active.copy()
    slack_tolerance = POLISH_TOLERANCE * (1.0 + np.abs(b))
    H, entries = H.tocoo(), C.tocoo()
    tried = []  # the rounds' guesses: one seen before means the rounds cycle
    for _ in range(POLISH_ROUNDS):
        held = np.flatnonzero(active)
        if any(np.array_equal(held, before) for before in tried):
            return None
        tried.append(held)
        k = len(held)
        chosen = active[entries.row]  # the held rows' entries, row by row as C[held]'s
        rows = sp.coo_matrix((entries.data[chosen], ((np.cumsum(active) - 1)[entries.row[chosen]],
                                                     entries.col[chosen])), shape=(k, n))
        # [[H, rows^T], [rows, -1e-14 I]] from its triplets (scipy's bmat and a
        # difference cost 3x more): the tiny negative block keeps the factorisation
        # defined for dependent rows; the refinement below removes it
        diagonal = np.arange(n, n + k)
        kkt = sp.csc_matrix((np.concatenate([H.data, rows.data, rows.data, np.full(k, -1e-14)]),
                             (np.concatenate([H.row, rows.row + n, rows.col, diagonal]),
                              np.concatenate([H.col, rows.col, rows.row + n, diagonal]))),
                            shape=(n + k, n + k))
        try:
            # diagonal pivots where they are large enough (H's); the rows' zero block
            # takes an off-diagonal one
            factor = splu(kkt, permc_spec="COLAMD", diag_pivot_thresh=0.1,
                          options={"SymmetricMode": True})
        except RuntimeError:  # singular: no vertex from this guess
            return None
        rhs = np.concatenate([-g, b[held]])
        solution = factor.solve(rhs)
        for _ in range(2):
            # the residual of the system without the negative block
            residual = rhs - kkt @ solution
            residual[n:] -= 1e-14 * solution[n:]
            solution = solution + factor.solve(residual)
        if not np.all(np.isfinite(solution)):
            return None
        polished, multipliers = solution[:n], solution[n:]
        broken = C @ polished - b > slack_tolerance
        negative = multipliers < -POLISH_TOLERANCE
        if not broken.any() and not negative.any():
            return polished
        active[held[negative]] = False
        active |= broken
    return None
