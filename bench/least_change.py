"""The least picture change of an in-gamut answer, for the paper comparison.

ddrc minimises the mean of the squared CIEDE2000 from the original picture
(``solver.objective``), while the benchmark judges the mean and the 95th
percentile of the CIEDE2000 itself.  Where the paper's picture moved less
than ddrc's, the question is how little an in-gamut answer can move it.
This module minimises the mean of ``ΔE00^power`` (``power`` 1: the mean
ΔE00 itself), subject to the gamut, by iteratively reweighted least squares
(for ``power`` 1 the Weiszfeld scheme for sums of distances): each round is
one ddrc fit whose ``change_weights`` make its change term, at the previous
round's answer, the mean of ``max(ΔE00_p, floor)^(power - 2) ΔE00_p^2``
with the true CIEDE2000 (the fit's own quadratic form, rescaled pixel by
pixel to it), and the colour term is scaled so that it weighs as much
against the change as in the first round.  ``allowance`` is the fit's
(``solver.ddr.Options``).  The rounds stop when the objective changes by
less than ``rtol``; the answer is the in-gamut round with the least
objective.  The objective is not convex: this is the least change the
method finds near its start, not a proof that none is smaller.  Run on its
own, it says how much the answer depends on the start and the floor:

    python -m bench.least_change                       # brand, saturated on srgb, 640x480
    python -m bench.least_change --scenes mirror --device printer --floors 0.1
    python -m bench.least_change --scenes saturated --power 1.7 --allowance 0.8 --floors 0.1
"""
from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, field

import numpy as np

#: Weights stop growing below this ΔE00: a pixel that has not moved would otherwise
#: weigh infinitely much and could never move.
FLOOR = 0.1


@dataclass
class LeastChange:
    result: object  # the FitResult of the in-gamut round with the least objective
    # (the first round's if none is in gamut)
    mean: float  # its mean ΔE00 from the original, every pixel
    rounds: int
    seconds: float
    # (s since start, max ΔE00): the start, then the end of every round
    history: list[tuple[float, float]] = field(default_factory=list)


def least_change(expressions, scene, device, *, power: float = 1.0, allowance: float = 0.0,
                 tolerance: float = 0.5, quantize=None, max_rounds: int = 12, rtol: float = 1e-3,
                 floor: float = FLOOR, start: dict | None = None) -> LeastChange:
    """Minimise the mean of ΔE00^``power`` from the original picture over the answers
    that ddrc's method accepts with ``allowance`` (see above); every round's fit starts
    from ``start`` (``fit``'s), if given."""
    from solver import fit
    from solver.colorimetry import delta_E_2000
    from solver.metric import device_metric
    from solver.objective import COLOUR_COST

    started = time.perf_counter()
    ws = scene.working_space

    def pixels(values=None):
        return device.to_device(expressions.evaluate_flat(values), ws)

    x0 = pixels()
    original, form = device.to_lab(x0), device_metric(device, x0)
    weights, colour_cost = None, COLOUR_COST
    best, best_value, previous, history = None, np.inf, None, []
    for round_ in range(1, max_rounds + 1):
        offset = time.perf_counter() - started
        result = fit(expressions, scene, device, tolerance=tolerance, quantize=quantize,
                     change_weights=weights, colour_cost=colour_cost, start=start,
                     allowance=allowance)
        if not history:
            history.append((offset + result.history[0].seconds, result.history[0].max_de))
        history.append((offset + result.history[-1].seconds, result.history[-1].max_de))
        x = pixels(result.values)
        de = delta_E_2000(device.to_lab(x), original)
        value = float(np.mean(de ** power))
        if best is None or (result.success and (value < best_value or not best.success)):
            best, best_value, best_mean = result, value, float(de.mean())
        if previous is not None and abs(previous - value) <= rtol * previous:
            break
        if not value:
            break  # the picture did not change: nothing to reweigh
        previous = value
        # The fit measures a pixel's change by the quadratic form q at the original
        # colour; times ratio = ΔE00^2 / q it is the true CIEDE2000 of this answer, and
        # times max(ΔE00, floor)^(power - 2) its power (the reweighting of IRLS).
        moved = x - x0
        q = np.einsum("ni,nij,nj->n", moved, form, moved)
        ratio = np.divide(de * de, q, out=np.ones_like(q), where=q > 1e-300)
        weights = ratio * np.maximum(de, floor) ** (power - 2.0)
        # The change term keeps its size at this answer against the colour term; the
        # objective scales the weights to mean 1, so the colour term is scaled instead.
        colour_cost = COLOUR_COST * float(weights @ q) / float(q.sum()) / weights.mean()
    return LeastChange(result=best, mean=best_mean, rounds=round_,
                       seconds=time.perf_counter() - started, history=history)


def main(argv=None) -> None:
    import ddrlang
    from renderer import render
    from solver import fit
    from solver.devices import get as get_device

    from bench.alternatives import PAPER_MAX_ITER
    from bench.common import EXAMPLES, markdown_table, picture_change, quantizer

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", nargs="+", default=["brand", "saturated"])
    parser.add_argument("--device", default="srgb")
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--floors", type=float, nargs="+", default=[0.01, 0.03, 0.1, 0.3])
    parser.add_argument("--power", type=float, default=1.0,
                        help="minimise the mean of ΔE00^power (default 1: the mean ΔE00)")
    parser.add_argument("--allowance", type=float, default=0.0,
                        help="the ddr method's allowance in every round (default 0)")
    args = parser.parse_args(argv)
    device = get_device(args.device)
    rows = []
    for name in args.scenes:
        path = EXAMPLES / f"{name}.ddr"
        scene = ddrlang.parse(path.read_text(encoding="utf-8"), filename=str(path),
                              width=args.width, height=args.height)
        expressions = render(scene, args.width, args.height)
        quantize = quantizer(scene, expressions)

        def picture(values):
            return device.to_device(expressions.evaluate_flat(values), scene.working_space)

        def row(label, floor, status, rounds, values, seconds):
            change = picture_change(device, picture(None), picture(values))
            rows.append([name, label, floor, status, rounds, change["mean"], change["p95"], seconds])

        paper = fit(expressions, scene, device, method="paper", quantize=quantize,
                    max_iter=PAPER_MAX_ITER)
        ours = fit(expressions, scene, device, quantize=quantize)
        for label, result in (("the paper's answer", paper), ("ddrc's answer", ours)):
            row(label, "–", result.status, result.iterations, result.values, result.seconds)
        starts = [("ddrc's start", floor, None) for floor in args.floors]
        starts.append(("the paper's answer", FLOOR, dict(paper.colors)))
        for label, floor, start in starts:
            least = least_change(expressions, scene, device, power=args.power,
                                 allowance=args.allowance, quantize=quantize, floor=floor,
                                 start=start)
            row(f"least change from {label}", floor, least.result.status, least.rounds,
                least.result.values, least.seconds)
    print(f"{args.device}, {args.width}x{args.height}; minimising the mean of ΔE00^{args.power:g}, "
          f"allowance {args.allowance:g}\n")
    print(markdown_table(["scene", "answer", "floor", "status", "iterations / rounds",
                          "change mean", "change p95", "s"], rows))


if __name__ == "__main__":
    main()
