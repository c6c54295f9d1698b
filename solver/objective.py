"""What ddrc minimises: the perceptual change of the picture, plus a small colour term.

    phi(v) = 1/2 mean_p ΔE00(x_p(v), x0_p)^2  +  1/2 sum_i (v_i - v0_i)^T C_i (v_i - v0_i)

ΔE00 from the original is the CIEDE2000 quadratic form at the original
pixels (``solver.metric``): with device pixels ``x = (A m) M^T + b`` linear in
the monomial values m, the change term is ``1/2 sum_cc' dm_c^T K_cc' dm_c'``
with ``K = A^T diag(n_p M^T Q_p M) A / N`` (n_p: the pixels row p stands for,
``solver.classes``) computed once (monomial space), so
phi, its gradient and its Gauss-Newton matrix ``sum_cc' G_c^T K_cc' G_c'``
cost nothing per pixel.  Under a gamma transfer (pixels ``M T(A m) + b``,
solver.problem) the pixels are no longer linear in m: the change is then
measured on the pixels themselves and its Gauss-Newton matrix uses Gram
matrices weighted by the transfer's slopes, computed at each iterate.

The colour term ``C_i = rho w_i (P_par + beta P_perp) / s_i^2`` (``colour_forms``)
makes ``// ddr: weight`` w_i count and picks one answer where the picture
cannot tell two scenes apart.  Pixels are products such as Light *
Reflectance, so "the light turns cyan and the reflectances warmer" renders
almost like "the light is dimmed": for lights (and the other unbounded roles)
a change across the original colour's direction (its chromaticity) costs
``beta = HUE_COST`` times a change along it (its intensity), so a light that
must lose energy is dimmed and keeps its hue.  Reflectances stay Euclidean
(``REFLECTANCE_HUE_COST`` 1: a larger one moved the pictures more, measured in
docs/solver.md).  Each C_i is a 3x3 block, so the model stays a QP with a
block-diagonal addition to the Gauss-Newton matrix.
"""
from __future__ import annotations

import copy
import functools

import numpy as np
import scipy.sparse as sp

from solver.metric import device_metric

#: rho: the cost of changing one channel of a colour by its own size, in squared
#: ΔE00 averaged over the picture, per unit of ``// ddr: weight``.
COLOUR_COST = 1e-2

#: beta for lights (and the other unbounded roles): a change of chromaticity
#: costs this many times a change of intensity of the same size.  With rho, a
#: change across the colour of 1% of its size costs as much as moving every
#: pixel by 1 ΔE00; 1e6 keeps the examples' lights within 1.3 ΔE00 of their hue
#: for 7% more picture change on average (docs/solver.md, "Colour term").
HUE_COST = 1e6

#: beta for reflectances (pigment, finish).
REFLECTANCE_HUE_COST = 1.0


def colour_forms(z0: np.ndarray, reflectance: np.ndarray, weights: np.ndarray,
                 hue_cost: float, reflectance_hue_cost: float) -> np.ndarray:
    """(V, 3, 3): the colour term's quadratic form of every variable.

    ``w_i (P_par + beta P_perp) / s_i^2`` with ``P_par = u u^T`` the projector
    on the original colour's direction ``u = v0 / |v0|`` (a change of
    intensity) and ``P_perp = I - P_par`` (a change of chromaticity), ``beta``
    ``hue_cost`` for lights and ``reflectance_hue_cost`` for reflectances,
    and ``s_i`` 1 for reflectances and the largest component for lights.  A
    black colour has no hue to keep: its form is the Euclidean ``w_i I / s_i^2``.
    """
    norm = np.linalg.norm(z0, axis=1)
    u = np.divide(z0, norm[:, None], out=np.zeros_like(z0), where=norm[:, None] > 0)
    parallel = np.where((norm > 0)[:, None, None], u[:, :, None] * u[:, None, :], np.eye(3))
    beta = np.where(reflectance, reflectance_hue_cost, hue_cost)
    scale = np.where(reflectance, 1.0, np.maximum(np.abs(z0).max(axis=1), 1e-6))
    form = parallel + beta[:, None, None] * (np.eye(3) - parallel)
    return (weights / scale ** 2)[:, None, None] * form


def checked_weights(weights, problem) -> np.ndarray:
    """``weights``, one finite non-negative float per pixel of ``problem``'s picture,
    scaled to mean 1: they say which pixels matter more than others, while how much
    the picture matters against the colours stays ``colour_cost``'s to say (and
    weights of any size keep the model's scale)."""
    pixels = round(problem.picture_pixels)
    weights = np.asarray(weights, dtype=np.float64)
    if (weights.shape != (pixels,) or not np.isfinite(weights).all() or (weights < 0).any()
            or not weights.any()):
        raise ValueError(f"change_weights must be {pixels} finite non-negative numbers, one per "
                         f"pixel, not all zero (got shape {weights.shape})")
    weights = weights / weights.max()
    return weights / weights.mean()


class Objective:
    """phi of one problem.  ``change_weights`` (pixels,), if given, weighs each
    pixel's squared ΔE00, scaled to mean 1 (``checked_weights``): mean_p w_p ΔE00_p^2."""

    def __init__(self, problem, device, colour_cost: float = COLOUR_COST,
                 hue_cost: float = HUE_COST, reflectance_hue_cost: float = REFLECTANCE_HUE_COST,
                 change_weights: np.ndarray | None = None):
        self.problem = problem
        # Pixels no variable reaches never change: they add nothing to K's use.
        self.reached = reached = problem.reach
        self.metric = device_metric(device, problem.x0[reached])  # (reached rows, 3, 3)
        # (reached rows,) each row's weight, change_weights' mean over its pixels
        self.row_weights = (np.ones(int(reached.sum())) if change_weights is None else
                            problem.row_means(checked_weights(change_weights, problem))[reached])
        self.factors = np.ones_like(self.row_weights)  # ``reweighed``
        self.z0 = problem.z0
        self.linear = problem.transfer.is_identity
        if self.linear:
            self.K = self._grams(self.row_weights)
            self.m0 = problem.monomial_values(problem.values0)
        else:
            self.rows = np.flatnonzero(reached)
            self.x0 = problem.x0[reached]
        self.colour_forms = colour_forms(self.z0, np.isfinite(problem.upper).all(axis=1),
                                         colour_cost * problem.weights, hue_cost,
                                         reflectance_hue_cost)  # (V, 3, 3)

    @functools.cached_property
    def colour_matrix(self) -> sp.csr_matrix:
        """The colour term's block diagonal, for a sparse model: built once, where
        scipy's ``block_diag`` loops over the blocks (40 ms for 1,000 colours)."""
        count = len(self.colour_forms)
        matrix = sp.bsr_matrix((self.colour_forms, np.arange(count), np.arange(count + 1)),
                               shape=(3 * count, 3 * count)).tocsr()
        matrix.eliminate_zeros()
        return matrix

    def _grams(self, row_weights: np.ndarray, slope: np.ndarray | None = None):
        metric = self.metric * (row_weights / self.problem.picture_pixels)[:, None, None]
        return self.problem.channel_grams(metric, self.reached, slope)

    def reweighed(self, factors: np.ndarray) -> "Objective":
        """This objective with the change of every reached row (``reached``) weighed
        ``factors`` times more; the colour term is the same."""
        new = copy.copy(self)
        new.factors = factors
        if self.linear:
            new.K = self._grams(self.row_weights * factors)
        return new

    def _pixel_change(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Under a transfer: the reached rows' device change from the original
        (n, 3) and its metric times each row's weight and count over the picture
        (n, 3, 3)."""
        problem = self.problem
        weight = (problem.counts[self.rows] * self.row_weights * self.factors
                  / problem.picture_pixels)
        return problem.pixels(z, self.rows) - self.x0, self.metric * weight[:, None, None]

    def _monomial_change(self, z: np.ndarray) -> np.ndarray:
        """(M, 3) change of the monomial values from the original."""
        problem = self.problem
        return problem.monomial_values(problem.values(z)) - self.m0

    def _per_monomial(self, dm: np.ndarray) -> np.ndarray:
        """(M, 3) ``sum_c' K_cc' dm_c'``: the change term's gradient in monomial space."""
        return np.stack([sum(self.K[c][d] @ dm[:, d] for d in range(3)) for c in range(3)],
                        axis=1)

    def value(self, z: np.ndarray) -> float:
        """phi at the variables ``z``."""
        if self.linear:
            dm = self._monomial_change(z)
            change = 0.5 * float(np.sum(dm * self._per_monomial(dm)))
        else:
            dx, metric = self._pixel_change(z)
            change = 0.5 * np.einsum("ni,nij,nj->", dx, metric, dx)
        dz = z - self.z0
        return float(change + 0.5 * np.einsum("ic,icd,id->", dz, self.colour_forms, dz))

    def model(self, z: np.ndarray, G: np.ndarray, slope: np.ndarray | None = None):
        """(H (3V, 3V), g (3V,)): Gauss-Newton matrix and gradient of phi at ``z``
        (``G`` and the transfer's ``slope`` are the problem's at ``z``)."""
        problem = self.problem
        if self.linear:
            g = G.transpose_apply(self._per_monomial(self._monomial_change(z))).ravel()
            H = problem.gauss_newton(G, self.K)
        else:
            dx, metric = self._pixel_change(z)
            u = np.einsum("nij,nj->ni", metric, dx)
            g = problem.vjp(G, u, rows=self.rows, slope=slope).ravel()
            H = problem.gauss_newton(G, self._grams(self.row_weights * self.factors, slope))
        if sp.issparse(H):
            H = (H + self.colour_matrix).tocsr()
        else:
            for i, form in enumerate(self.colour_forms):
                H[3 * i:3 * i + 3, 3 * i:3 * i + 3] += form
        return H, g + np.einsum("icd,id->ic", self.colour_forms, z - self.z0).ravel()
