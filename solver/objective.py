"""What ddrc minimises: the perceptual change of the picture, plus a small colour term.

    phi(v) = 1/2 mean_p ΔE00(x_p(v), x0_p)^2  +  1/2 sum_i rho w_i |(v_i - v0_i) / s_i|^2

ΔE00 from the original is the CIEDE2000 quadratic form at the original
pixels (``solver.metric``): with device pixels ``x = (A m) M^T + b`` linear in
the monomial values m, the change term is ``1/2 sum_cc' dm_c^T K_cc' dm_c'``
with ``K = A^T diag(M^T Q_p M) A / N`` computed once (monomial space), so
phi, its gradient and its Gauss-Newton matrix ``sum_cc' G_c^T K_cc' G_c'``
cost nothing per pixel.  The colour term (``colour_cost`` rho,
``// ddr: weight`` w_i, scale s_i = 1 for reflectances and the colour's own
size for lights) makes weights count and picks one answer when the picture
cannot tell two colours apart (rank deficiency: two lights that always light
the same pixels).
"""
from __future__ import annotations

import numpy as np

from solver.metric import device_metric

#: rho: the cost of changing one channel of a colour by its own size, in squared
#: ΔE00 averaged over the picture, per unit of ``// ddr: weight``.
COLOUR_COST = 1e-2


class Objective:
    def __init__(self, problem, device, colour_cost: float = COLOUR_COST):
        self.problem = problem
        N = problem.pixel_count
        # Pixels no variable reaches never change: they add nothing to K's use.
        reached = problem.reach
        self.K = problem.channel_grams(device_metric(device, problem.x0[reached]), reached) / N
        self.z0 = problem.z0
        self.m0 = problem.monomial_values(problem.values0)
        reflectance = np.isfinite(problem.upper).all(axis=1)
        scale = np.where(reflectance, 1.0, np.maximum(np.abs(self.z0).max(axis=1), 1e-6))
        self.colour_weights = colour_cost * problem.weights / scale ** 2  # (V,)

    def _monomial_change(self, z: np.ndarray) -> np.ndarray:
        """(M, 3) change of the monomial values from the original."""
        problem = self.problem
        return problem.monomial_values(problem.values(z)) - self.m0

    def value(self, z: np.ndarray) -> float:
        """phi at the variables ``z``."""
        dm = self._monomial_change(z)
        change = 0.5 * np.einsum("ck,cdkl,dl->", dm.T, self.K, dm.T)
        return float(change + 0.5 * np.sum(self.colour_weights[:, None] * (z - self.z0) ** 2))

    def model(self, z: np.ndarray, G: np.ndarray):
        """(H (3V, 3V), g (3V,)): Gauss-Newton matrix and gradient of phi at ``z``."""
        problem = self.problem
        per_monomial = np.einsum("cdkl,dl->kc", self.K, self._monomial_change(z).T)  # (M, 3)
        g = np.einsum("kic,kc->ic", G, per_monomial).ravel()
        H = problem.gauss_newton(G, self.K)
        colour = np.repeat(self.colour_weights, 3)
        H[np.diag_indices_from(H)] += colour
        return H, g + colour * (z - self.z0).ravel()
