"""ddrc's default method: the least perceptual change of the picture that fits the gamut.

The paper's iteration (solver/paper.py) asks in-gamut pixels to stay still
and out-of-gamut pixels to land on their projections, in a linear device
space; it converges slowly or stalls.  Pushing only the offending pixels
converges fast but moves the picture five times more than needed
(docs/design.md, "Key decisions").  This method states the goal directly:

    minimise    phi(v) = 1/2 mean_p ΔE00(x_p, x0_p)^2 + colour term   (solver.objective)
    subject to  x_p(v) in the gamut for every pixel p,  v within its bounds,

and solves it by sequential quadratic programming with a trust region:

1. at the current colours, the Gauss-Newton model of phi (monomial-space
   Gram matrices, no pixels x variables array) and the gamut constraints of
   the pixels that are outside or within ``near`` of a facet, linearised:
   ``N_f (x_p + J_p dz) <= h_f`` (solver.constraints);
2. the step is the exact solution of that QP inside the bounds and the trust
   region (least-distance programming via NNLS); rows are added by cutting
   planes: pixels the step would push out (predicted by one Jacobian-vector
   product) join and the QP is solved again;
3. the trial colours are rendered (one sparse product) and judged with the
   true CIEDE2000 gamut error: accepted if they reduce the violation, or
   keep it and reduce phi (a filter); otherwise the trust region shrinks.

Column scaling (the QP works in variables scaled by the model's diagonal, so
a light of 2000 and a reflectance of 1e-6 are alike), damping (a relative
ridge for rank deficiency; the colour term also fixes the split between
colours the picture cannot tell apart) and bounds (box rows of the QP) are
part of step 2.  The fit stops when every pixel is within ``stop *
tolerance`` and phi no longer improves; ``fit`` then verifies the rounded
values.  It needs the gamut as half-spaces (``device.halfspaces()``): a device
without them is refused (``method="penalty"`` or ``"paper"`` take any device).

The least change: phi measures the change by the mean square of a quadratic
model of CIEDE2000.  With ``change_power`` p < 2 the fit goes on in rounds of
iteratively reweighted least squares (``TrueChange``), each one the same SQP
with every pixel's change weighed by the true CIEDE2000 of the last answer,
until the mean of the true ΔE00^p settles (docs/solver.md, "The least
change"; ``ddrc --least-change``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from solver import penalty
from solver.constraints import InfeasibleStep, in_chunks, pixel_rows, solve_qp
from solver.gamut import TINY
from solver.methods import MethodResult, MethodStatus, NoHalfspacesError
from solver.metric import device_metric
from solver.objective import COLOUR_COST, HUE_COST, REFLECTANCE_HUE_COST, Objective
from solver.report import INSIDE_TOL, GamutState


#: ``ddrc --least-change``: the power p of the mean ΔE00^p that the reweighted rounds
#: minimise, and the allowance that goes with it.  p = 1.5 lies between the mean (p = 1,
#: which lowers the mean but gathers the change on fewer pixels, raising the 95th
#: percentile) and the mean square; measured in docs/benchmarks.md, "Where the paper
#: moves the picture less".
LEAST_CHANGE_POWER = 1.5
LEAST_CHANGE_ALLOWANCE = 0.8


@dataclass
class Options:
    stop: float = 0.9  # done once every pixel is within stop * tolerance and phi settles
    margin: float = 0.5  # the violation measure counts ΔE00 above margin * tolerance
    colour_cost: float = COLOUR_COST
    hue_cost: float = HUE_COST  # a light's chromaticity change against its intensity change
    reflectance_hue_cost: float = REFLECTANCE_HUE_COST
    near: float = 1e-3  # pixels within this facet slack (device units) join the constraints
    max_rows: int = 4000  # constraint rows per QP round (the most violated first)
    cut_rounds: int = 2  # extra QP solves with the rows a step would violate
    min_progress: float = 1e-2  # relative decrease of phi below which a feasible fit stops
    max_rejections: int = 6
    damping: float = 1e-9  # relative ridge on the scaled Gauss-Newton matrix
    fallback_mu: float = 1e4  # penalty weight of the step used when the QP has no solution
    change_weights: np.ndarray | None = None  # (pixels,) weight of each pixel's change; None: 1
    # Fraction of the tolerance a pixel may stay outside the gamut (ΔE00, linearised
    # at the facet): 0 fits every pixel inside; 0.8 lets the picture move less (docs/solver.md).
    allowance: float = 0.0
    # Minimise the mean of the true ΔE00^change_power, 1 <= p <= 2, by reweighted rounds
    # (the module's docstring; 2: the mean square of the quadratic model, no rounds).
    change_power: float = 2.0
    floor: float = 0.1  # ΔE00 below which a pixel's weight stops growing
    rounds: int = 8  # reweighted rounds at most
    rtol: float = 1e-2  # the rounds stop when the mean ΔE00^power changes by less


class Step:
    """The constrained Gauss-Newton step at one iterate, for any trust region."""

    def __init__(self, problem, objective: Objective, gamut, z, state: GamutState,
                 counted: np.ndarray, options: Options, device, allowed: float):
        self.problem, self.objective, self.gamut, self.options = problem, objective, gamut, options
        self.device, self.allowed = device, allowed  # ΔE00 a pixel may stay outside
        self.z, self.state, self.counted = z, state, counted
        self.G = problem.monomial_derivatives(z)
        self.slope = problem.slopes(z)  # the gamma transfer's chain-rule factor (or None)
        self.H, self.g = objective.model(z, self.G, self.slope)
        self.scale = np.sqrt(np.maximum(self.H.diagonal(), 0.0))
        self.keys = np.zeros(0, dtype=np.int64)
        self.rows = (sp.csr_matrix if problem.sparse else np.zeros)((0, self.H.shape[0]))
        self.rhs = np.zeros(0)
        near = np.flatnonzero(counted & (state.slack > -options.near))
        self._add(near, state.slack[near], np.take(state.x, near, axis=0), -options.near)

    def _add(self, pixels: np.ndarray, worst: np.ndarray, x: np.ndarray, threshold: float) -> int:
        """Add rows for the (pixel, facet) pairs whose facet slack at ``x`` (one row per
        pixel of ``pixels``, sorted and distinct) exceeds ``threshold``: at most
        ``max_rows``, the pixels with the largest slack ``worst`` first, ties broken by
        index so that the choice is deterministic."""
        normals, offsets = self.gamut.normals, self.gamut.offsets
        if not len(pixels):
            return 0
        if len(pixels) > self.options.max_rows:
            keep = np.sort(_largest(worst, pixels, self.options.max_rows))
            pixels, x = pixels[keep], x[keep]
        slacks = self.gamut.facet_slacks(x)
        candidate = slacks > threshold
        # rows already held are no candidates (``pixels`` is sorted)
        held_pixels, held_facets = np.divmod(self.keys, len(offsets))
        where = np.minimum(np.searchsorted(pixels, held_pixels), len(pixels) - 1)
        present = pixels[where] == held_pixels
        candidate[where[present], held_facets[present]] = False
        p, f = np.nonzero(candidate)
        keys = pixels[p] * len(offsets) + f
        if len(keys) > self.options.max_rows:
            # the most violated rows; ties broken by key, so the choice is deterministic
            top = _largest(slacks[p, f], keys, self.options.max_rows)
            p, f, keys = p[top], f[top], keys[top]
        if not len(keys):
            return 0
        pixel = pixels[p]
        current = (np.einsum("nj,nj->n", np.take(self.state.x, pixel, axis=0),
                             np.take(normals, f, axis=0)) - offsets[f])
        stack = sp.vstack if self.problem.sparse else np.vstack
        self.rows = stack([self.rows, pixel_rows(self.problem, self.G, normals, pixel, f,
                                                 self.slope)])
        if self.allowed > 0:
            current = current - self._allowed_slack(pixel, f, current)
        self.rhs = np.concatenate([self.rhs, -current])
        self.keys = np.concatenate([self.keys, keys])
        return len(keys)

    def _allowed_slack(self, pixel: np.ndarray, f: np.ndarray, slack: np.ndarray) -> np.ndarray:
        """The device distance beyond facet ``f`` that ``allowed`` ΔE00 is worth for each
        pixel: ``allowed / sqrt(n^T Q n)``, with the CIEDE2000 form Q at the pixel's foot
        on the facet (where it will end up)."""
        n = np.take(self.gamut.normals, f, axis=0)
        foot = np.take(self.state.x, pixel, axis=0) - np.maximum(slack, 0.0)[:, None] * n
        Q = device_metric(self.device, foot)
        return self.allowed / np.sqrt(np.maximum(np.einsum("ni,nij,nj->n", n, Q, n), TINY))

    def solve(self, radius: float) -> np.ndarray:
        """(V, 3) the step within the bounds and the trust region ``|D dz|_inf <= radius``."""
        problem, z = self.problem, self.z
        reach = radius / np.maximum(self.scale, TINY)
        lower = np.maximum((problem.lower - z).ravel(), -reach)
        upper = np.minimum((problem.upper - z).ravel(), reach)
        for round_ in range(self.options.cut_rounds + 1):
            try:
                dz = solve_qp(self.H, self.g, self.rows, self.rhs, lower, upper,
                              self.options.damping)
            except InfeasibleStep:
                return self._fallback(lower, upper)
            if round_ == self.options.cut_rounds:
                break
            # pixels the linearised step would push out: only those whose slack
            # bound (slack + |dx|, slack is 1-Lipschitz) allows it are checked
            dx = problem.jvp(self.G, dz.reshape(z.shape), self.slope)
            bound = self.state.slack + np.sqrt(np.einsum("ij,ij->i", dx, dx))
            maybe = np.flatnonzero(self.counted & (bound > INSIDE_TOL))
            predicted = np.take(self.state.x, maybe, axis=0) + np.take(dx, maybe, axis=0)
            worst = self.gamut.slack(predicted)
            out = np.flatnonzero(worst > INSIDE_TOL)
            if not len(out) or not self._add(maybe[out], worst[out], predicted[out], INSIDE_TOL):
                break
        return dz.reshape(z.shape)

    def _fallback(self, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """The linearised gamut cannot be reached here: a penalised step instead."""
        options = penalty.Options(margin=0.0)
        penalised = penalty.Penalised(self.objective, 0.0, options, self.counted)
        H, g = penalised.gamut_model(self.G, self.state, self.options.fallback_mu, self.slope)
        return penalty.bounded_step(self.H + H, self.g + g, lower, upper,
                                    self.options.damping).reshape(self.z.shape)


def _largest(values: np.ndarray, keys: np.ndarray, count: int) -> np.ndarray:
    """Indices of the ``count`` largest ``values``, largest first, ties by smaller
    ``keys``: ``np.lexsort((keys, -values))[:count]``, sorting only the entries at or
    above the ``count``-th value (a few thousand of the 10^5 candidate rows)."""
    if len(values) <= count:
        return np.lexsort((keys, -values))
    cut = -np.partition(-values, count - 1)[count - 1]
    near = np.flatnonzero(values >= cut)
    return near[np.lexsort((keys[near], -values[near]))[:count]]


def violation(state: GamutState, counted: np.ndarray, counts: np.ndarray,
              threshold: float) -> float:
    """Mean over the counted pixels (rows weighted by ``counts``) of the CIEDE2000
    beyond ``threshold``: the filter's h."""
    weights = counts[counted]
    excess = np.maximum(state.de[counted] - threshold, 0.0)
    return float(excess @ weights / max(weights.sum(), 1.0))


def solve(problem, device, recorder, state: GamutState, *, tolerance: float, max_iter: int,
          target: str, counted: np.ndarray, start: np.ndarray, **options):
    """Iterate from the variables ``start`` (``state`` is their picture's); returns
    a ``MethodResult``.  Raises ``NoHalfspacesError`` for a device whose gamut has
    no half-space form."""
    del target  # the moving/fixed choice belongs to the paper's method
    gamut = device.halfspaces()
    if gamut is None:
        raise NoHalfspacesError(device, "ddr")
    options = Options(**options)
    if not 0.0 <= options.allowance < options.stop:
        raise ValueError(f"allowance must be at least 0 and below stop ({options.stop:g}), "
                         f"got {options.allowance!r}")
    if not (1.0 <= options.change_power <= 2.0 and options.floor > 0):
        raise ValueError(f"change_power must be within [1, 2] and floor positive, got "
                         f"{options.change_power!r} and {options.floor!r}")
    objective = Objective(problem, device, options.colour_cost, options.hue_cost,
                          options.reflectance_hue_cost, options.change_weights)
    if state.slack is None:
        state = GamutState.of(device, state.x, gamut)
    descent = Descent(problem, device, recorder, gamut, counted, options, tolerance)
    result = descent.run(objective, start, state, 0, max_iter)
    if options.change_power == 2.0 or not result.converged:
        return result
    # the least change: rounds of reweighted least squares from the last answer
    change = TrueChange(problem, device, objective, options.change_power, options.floor)
    value, weights = change.at(result.state.x)
    best = (value, result.z, result.state)
    for _ in range(options.rounds):
        if weights is None or result.iterations >= max_iter:
            break  # nothing moved, or no iteration left
        result = descent.run(objective.reweighed(weights), result.z, result.state,
                             result.iterations, max_iter)
        if not result.converged:
            break
        previous, (value, weights) = value, change.at(result.state.x)
        if value < best[0]:
            best = (value, result.z, result.state)
        if abs(previous - value) <= options.rtol * previous:
            break
    return MethodResult(best[1], best[2], MethodStatus.CONVERGED, result.iterations, max_iter)


class TrueChange:
    """The mean of the true ΔE00^power of a problem's pictures from its original one,
    and the IRLS weights that make the objective's quadratic change term measure it."""

    def __init__(self, problem, device, objective: Objective, power: float, floor: float):
        self.device, self.power, self.floor = device, power, floor
        self.rows = np.flatnonzero(objective.reached)  # no other row ever changes
        self.metric, self.pixels = objective.metric, problem.picture_pixels
        self.x0 = np.take(problem.x0, self.rows, axis=0)
        self.lab0 = in_chunks(device.to_lab, self.x0)
        # each row counts as its pixels, times its weight (``change_weights``)
        self.counts = problem.counts[self.rows] * objective.row_weights

    def at(self, x: np.ndarray) -> tuple[float, np.ndarray | None]:
        """At the rows' pixels ``x``: the (weighted) mean over the picture of ΔE00^power,
        and the factors of the rows' squared quadratic change that make it the mean of
        ``max(ΔE00, floor)^(power - 2) ΔE00^2`` (the true ΔE00^2 over the quadratic
        form, times the IRLS factor), scaled so that the change term keeps its size
        against the colour term; None if nothing moved."""
        from solver.colorimetry import delta_E_2000

        x = np.take(x, self.rows, axis=0)
        de = in_chunks(lambda x, lab0: delta_E_2000(self.device.to_lab(x), lab0), x, self.lab0)
        value = float(de ** self.power @ self.counts) / self.pixels
        moved = x - self.x0
        # two products: einsum's three-operand form is slower (docs/design.md)
        q = np.einsum("nj,nj->n", np.einsum("ni,nij->nj", moved, self.metric), moved)
        ratio = np.divide(de * de, q, out=np.ones_like(q), where=q > TINY)
        weights = ratio * np.maximum(de, self.floor) ** (self.power - 2.0)
        size = float((weights * q) @ self.counts)
        if not size > 0:
            return value, None
        return value, weights * (float(q @ self.counts) / size)


class Descent:
    """The SQP iteration of one objective (see the module's docstring)."""

    def __init__(self, problem, device, recorder, gamut, counted, options: Options,
                 tolerance: float):
        self.problem, self.device, self.recorder, self.gamut = problem, device, recorder, gamut
        self.counted, self.options, self.tolerance = counted, options, tolerance
        # a pixel allowed outside does not count as a violation
        self.threshold = max(options.margin, options.allowance) * tolerance
        self.done = options.stop * tolerance

    def run(self, objective: Objective, z: np.ndarray, state: GamutState, done: int,
            max_iter: int):
        """Iterations ``done + 1 ..`` up to ``max_iter`` from ``z``; returns a
        ``MethodResult`` whose ``iterations`` is the last iteration's number."""
        problem, device, gamut, options = self.problem, self.device, self.gamut, self.options
        counted, threshold = self.counted, self.threshold
        phi, h = objective.value(z), violation(state, counted, problem.counts, threshold)
        radius = np.inf
        for iteration in range(done + 1, max_iter + 1):
            step = Step(problem, objective, gamut, z, state, counted, options, device,
                        options.allowance * self.tolerance)
            feasible = state.de[counted].max(initial=0.0) <= self.done
            for rejection in range(options.max_rejections):
                if feasible and rejection == 1:
                    # in gamut; the picture change no longer improves
                    return MethodResult(z, state, MethodStatus.CONVERGED, iteration - 1, max_iter)
                dz = step.solve(radius)
                trial_z = problem.clip(z + dz)
                trial = GamutState.of(device, problem.pixels(trial_z), gamut, previous=state,
                                      exact_above=-options.near)
                trial_phi, trial_h = (objective.value(trial_z),
                                      violation(trial, counted, problem.counts, threshold))
                worst = trial.de[counted].max(initial=0.0)
                if (trial_h < (1.0 - 1e-3) * h or (trial_h <= h and trial_phi < phi)
                        or (worst <= self.done and trial_phi < phi)):
                    break
                size = float(np.max(np.abs(dz).ravel() * step.scale, initial=0.0))
                radius = 0.25 * size
            else:
                return MethodResult(z, state, MethodStatus.TRUST_REGION_STALLED, iteration - 1,
                                    max_iter)
            size = float(np.max(np.abs(dz).ravel() * step.scale, initial=0.0))
            radius = max(radius, 2.0 * size) if np.isfinite(radius) else radius
            progress = (phi - trial_phi) / max(phi, TINY)
            self.recorder.record(iteration, trial, trial_z, float(np.linalg.norm(trial_z - z)))
            z, state, phi, h = trial_z, trial, trial_phi, trial_h
            if worst <= self.done and 0.0 <= progress < options.min_progress:
                return MethodResult(z, state, MethodStatus.CONVERGED, iteration, max_iter)
        return MethodResult(z, state, MethodStatus.MAX_ITER, max_iter, max_iter)
