"""ddrc's default method: the least perceptual change of the picture that fits the gamut.

The paper's iteration (solver/paper.py) asks in-gamut pixels to stay still
and out-of-gamut pixels to land on their projections, in a linear device
space; it converges slowly.  Pushing only the offending pixels converges
fast but moves the picture five times more than needed (architecture.md,
"Solver").  This method states the goal directly:

    minimise   1/2 mean_p ΔE00(x_p, x0_p)^2  +  1/2 sum_i rho w_i |(v_i - v0_i) / s_i|^2
    subject to ΔE00(x_p, gamut) <= margin * tolerance   for every pixel p,

with v inside its bounds (language.md, "Bounds").  ΔE00 from the original is
the CIEDE2000 quadratic form at the original pixels (solver/metric.py); the
colour term (``colour_cost`` rho, ``// ddr: weight`` w_i, scale s_i = the
colour's own size) makes weights count and picks one answer when the picture
cannot tell two colours apart (rank deficiency).

The constraint enters as a one-sided quadratic penalty ``mu/2 mean_p
max(0, ΔE00(x_p, gamut) - margin*tol)^2`` whose weight grows geometrically
(continuation), with one Gauss-Newton step per value of mu:

- the Gauss-Newton matrix of the change term is ``sum_cc' G_c^T K_cc' G_c'``
  with ``K = A^T diag(M^T Q_p M) A`` computed once (monomial space), that of
  the penalty the same over the active pixels only, whose ΔE00 gradient is
  ``(ΔE00 / |d|) d / |d|`` with ``d = x - proj(x)`` (the distance to a convex
  set is differentiable outside it with gradient ``d / |d|``);
- columns are scaled by the square roots of the diagonal (a light of 2000
  and a reflectance of 1e-6 become comparable), a Levenberg-Marquardt term
  ``lambda I`` handles rank deficiency, and the step is the exact minimiser
  of the model inside the bounds (BVLS on its Cholesky factor);
- a backtracking line search on the merit (change + penalty + colour term)
  makes sure it never rises.

It stops when every pixel is within ``stop * tolerance`` and the merit no
longer improves; ``fit`` then verifies the rounded values.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import cho_factor, cho_solve, solve_triangular
from scipy.optimize import lsq_linear

from solver.metric import device_metric
from solver.report import GamutState


@dataclass
class Options:
    margin: float = 0.5  # the penalty aims at ΔE00 <= margin * tolerance (room for rounding)
    stop: float = 0.9  # stop once every pixel is within stop * tolerance and progress is small
    mu0: float = 10.0  # first penalty weight (relative to the change term, per pixel)
    mu_growth: float = 10.0
    mu_max: float = 1e6
    colour_cost: float = 1e-2  # rho: cost of a 100% change of one colour channel, per unit weight
    damping: float = 1e-6  # first Levenberg-Marquardt lambda on the scaled normal matrix
    min_progress: float = 1e-2  # relative merit decrease below which a feasible fit stops
    max_backtracks: int = 12
    armijo: float = 1e-4


class Objective:
    """The merit and its Gauss-Newton model at the current values."""

    def __init__(self, problem, device, options: Options, tolerance: float, counted: np.ndarray):
        self.problem, self.device, self.options = problem, device, options
        self.counted = counted
        self.target = options.margin * tolerance
        N = problem.pixel_count
        self.Q = device_metric(device, problem.x0)  # (N, 3, 3) ΔE00^2 per device change
        self.K_change = problem.channel_grams(self.Q) / N
        z0 = problem.z0
        scale = np.where(_is_reflectance(problem), 1.0, np.maximum(np.abs(z0).max(axis=1), 1e-6))
        self.colour_weights = options.colour_cost * problem.weights / scale ** 2  # (V,)
        self.z0 = z0

    def active(self, state: GamutState):
        """Pixels beyond the target: indices, residuals and ΔE00 gradients in device space."""
        de = state.de[state.outside]
        keep = (de > self.target) & self.counted[state.outside]
        index = state.outside[keep]
        d = state.x[index] - state.projected[keep]
        dist2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
        gradient = (de[keep] / dist2)[:, None] * d
        return index, de[keep] - self.target, gradient

    def merit(self, z: np.ndarray, state: GamutState, mu: float) -> float:
        N = self.problem.pixel_count
        e = state.x - self.problem.x0
        change = 0.5 * np.einsum("na,nab,nb->", e, self.Q, e) / N
        _, residual, _ = self.active(state)
        colour = 0.5 * float(np.sum(self.colour_weights[:, None] * (z - self.z0) ** 2))
        return float(change + 0.5 * mu * np.dot(residual, residual) / N + colour)

    def model(self, z: np.ndarray, state: GamutState, mu: float):
        """(H (3V, 3V), g (3V,)): Gauss-Newton matrix and gradient of the merit."""
        problem, N = self.problem, self.problem.pixel_count
        G = problem.monomial_derivatives(z)
        e = state.x - problem.x0
        g = problem.vjp(G, np.einsum("nab,nb->na", self.Q, e) / N)
        K = self.K_change
        index, residual, gradient = self.active(state)
        if len(index):
            g = g + problem.vjp(G, (mu / N) * residual[:, None] * gradient, rows=index)
            rows = np.zeros(N, dtype=bool)
            rows[index] = True
            outer = np.einsum("ni,nj->nij", gradient, gradient)
            # index is increasing (state.outside is), the order channel_grams expects
            K = K + (mu / N) * problem.channel_grams(outer, rows)
        H = problem.gauss_newton(G, K)
        colour = np.repeat(self.colour_weights, 3)
        H[np.diag_indices_from(H)] += colour
        g = g.ravel() + colour * (z - self.z0).ravel()
        return H, g


def _is_reflectance(problem) -> np.ndarray:
    """(V,) true where the colour is bounded above like a reflectance."""
    return np.isfinite(problem.upper).all(axis=1)


def bounded_step(H: np.ndarray, g: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                 damping: float) -> np.ndarray:
    """Minimise ``g.s + s.H.s/2 + damping |D s|^2/2`` over ``lower <= s <= upper``.

    Columns are scaled by ``D = sqrt(diag H)`` (Marquardt); the bounded
    problem is solved exactly by BVLS on the Cholesky factor of the scaled,
    damped matrix.
    """
    d = np.sqrt(np.maximum(np.diag(H), 0.0))
    top = d.max(initial=0.0)
    if top == 0.0:
        return np.zeros_like(g)
    d = np.maximum(d, 1e-12 * top)
    Hs = H / np.outer(d, d)
    Hs[np.diag_indices_from(Hs)] += damping
    gs = g / d
    lo, hi = lower * d, upper * d
    factor = cho_factor(Hs, lower=False)
    y = -cho_solve(factor, gs)
    if np.all(y >= lo) and np.all(y <= hi):
        return y / d
    R = np.triu(factor[0])
    rhs = -solve_triangular(R, gs, trans="T")
    y = lsq_linear(R, rhs, bounds=(lo, hi), method="bvls", tol=1e-12).x
    return np.clip(y, lo, hi) / d


def solve(problem, device, recorder, state: GamutState, *, tolerance: float, max_iter: int,
          target: str, counted: np.ndarray, **options):
    """Iterate from the render-time values; returns (z, reason for stopping)."""
    del target  # the moving/fixed choice belongs to the paper's method
    options = Options(**options)
    objective = Objective(problem, device, options, tolerance, counted)
    z, mu, damping = problem.z0, options.mu0, options.damping
    merit = objective.merit(z, state, mu)
    for iteration in range(1, max_iter + 1):
        H, g = objective.model(z, state, mu)
        dz = bounded_step(H, g, (problem.lower - z).ravel(), (problem.upper - z).ravel(), damping)
        slope = float(g @ dz)
        t = 1.0
        for _ in range(options.max_backtracks):
            trial_z = problem.clip(z + t * dz.reshape(z.shape))
            trial_state = GamutState.of(device, problem.pixels(trial_z))
            trial_merit = objective.merit(trial_z, trial_state, mu)
            if trial_merit <= merit + options.armijo * t * min(slope, 0.0):
                break
            t *= 0.5
        else:
            return z, (f"stalled: no step lowers the merit after {iteration - 1} iterations "
                       f"(mu {mu:.3g})")
        damping = max(damping * 0.1, 1e-12) if t == 1.0 else min(damping * 10.0, 1e6)
        step = float(np.linalg.norm(trial_z - z))
        progress = (merit - trial_merit) / max(merit, 1e-300)
        z, state = trial_z, trial_state
        recorder.record(iteration, state, step)
        worst = state.de[counted].max(initial=0.0)
        if worst <= options.stop * tolerance and (progress < options.min_progress
                                                  or mu >= options.mu_max):
            return z, "converged"
        mu = min(mu * options.mu_growth, options.mu_max)
        merit = objective.merit(z, state, mu)
    return z, f"stalled: the tolerance was not reached in {max_iter} iterations"
