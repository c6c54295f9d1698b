"""The least *mean* picture change of an in-gamut answer, for the paper comparison.

ddrc minimises the mean of the squared CIEDE2000 from the original picture
(``solver.objective``), while the benchmark judges the mean and the 95th
percentile of the CIEDE2000 itself.  Where the paper's method stalls out of
gamut and its picture moved less than ddrc's, the question is whether any
in-gamut answer moves it as little.  This module minimises the mean ΔE00
itself, subject to the gamut, by iteratively reweighted least squares (the
Weiszfeld scheme for sums of distances): each round is one ddrc fit whose
``change_weights`` are ``1 / max(ΔE00_p, floor)`` at the previous round's
answer, so that ``mean_p w_p ΔE00_p^2`` is the mean ΔE00 there, and the
colour term is scaled so that it weighs as much against the change as in
the first round.  The rounds stop when the mean changes by less than
``rtol``; the answer is the in-gamut round with the least mean.  The
objective is not convex: this is the least mean change the method finds
near ddrc's answer, not a proof that none is smaller.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

#: Weights stop growing below this ΔE00: a pixel that has not moved would otherwise
#: weigh infinitely much and could never move.
FLOOR = 0.1


@dataclass
class LeastChange:
    result: object  # the FitResult of the in-gamut round with the least mean change
    # (the first round's if none is in gamut)
    mean: float  # its picture change, every pixel
    rounds: int
    seconds: float
    # (s since start, max ΔE00): the start, then the end of every round
    history: list[tuple[float, float]] = field(default_factory=list)


def least_mean_change(expressions, scene, device, *, tolerance: float = 0.5, quantize=None,
                      max_rounds: int = 12, rtol: float = 1e-3, floor: float = FLOOR) -> LeastChange:
    """Minimise the mean ΔE00 from the original picture over in-gamut answers (see above)."""
    from solver import fit
    from solver.colorimetry import delta_E_2000
    from solver.objective import COLOUR_COST

    started = time.perf_counter()
    ws = scene.working_space

    def lab(values=None):
        return device.to_lab(device.to_device(expressions.evaluate_flat(values), ws))

    original = lab()
    weights, colour_cost = None, COLOUR_COST
    best, best_mean, previous, history = None, np.inf, None, []
    for round_ in range(1, max_rounds + 1):
        offset = time.perf_counter() - started
        result = fit(expressions, scene, device, tolerance=tolerance, quantize=quantize,
                     change_weights=weights, colour_cost=colour_cost)
        if not history:
            history.append((offset + result.history[0].seconds, result.history[0].max_de))
        history.append((offset + result.history[-1].seconds, result.history[-1].max_de))
        de = delta_E_2000(lab(result.values), original)
        mean = float(de.mean())
        if best is None or (result.success and (mean < best_mean or not best.success)):
            best, best_mean = result, mean
        if previous is not None and abs(previous - mean) <= rtol * previous:
            break
        if not mean:
            break  # the picture did not change: nothing to reweigh
        previous = mean
        weights = 1.0 / np.maximum(de, floor)
        # The change term keeps its size at this answer against the colour term; the
        # objective scales the weights to mean 1, so the colour term is scaled instead.
        colour_cost = COLOUR_COST * float(weights @ (de * de)) / float(de @ de) / weights.mean()
    return LeastChange(result=best, mean=best_mean, rounds=round_,
                       seconds=time.perf_counter() - started, history=history)
