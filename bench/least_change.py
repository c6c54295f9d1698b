"""The least *mean* picture change of an in-gamut answer, for the paper comparison.

ddrc minimises the mean of the squared CIEDE2000 from the original picture
(``solver.objective``), while the benchmark judges the mean and the 95th
percentile of the CIEDE2000 itself.  Where the paper's picture moved less
than ddrc's, the question is how little an in-gamut answer can move it.
This module minimises the mean ΔE00 itself, subject to the gamut, by
iteratively reweighted least squares (the Weiszfeld scheme for sums of
distances): each round is one ddrc fit whose ``change_weights`` are
``1 / max(ΔE00_p, floor)`` at the previous round's answer, so that
``mean_p w_p ΔE00_p^2`` is the mean ΔE00 there, and the colour term is
scaled so that it weighs as much against the change as in the first round.
The rounds stop when the mean changes by less than ``rtol``; the answer is
the in-gamut round with the least mean.  The objective is not convex: this
is the least mean change the method finds near its start, not a proof that
none is smaller.  Run on its own, it says how much the answer depends on
the start and the floor:

    python -m bench.least_change                       # brand, saturated on srgb, 640x480
    python -m bench.least_change --scenes mirror --device printer --floors 0.1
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
    result: object  # the FitResult of the in-gamut round with the least mean change
    # (the first round's if none is in gamut)
    mean: float  # its picture change, every pixel
    rounds: int
    seconds: float
    # (s since start, max ΔE00): the start, then the end of every round
    history: list[tuple[float, float]] = field(default_factory=list)


def least_mean_change(expressions, scene, device, *, tolerance: float = 0.5, quantize=None,
                      max_rounds: int = 12, rtol: float = 1e-3, floor: float = FLOOR,
                      start: dict | None = None) -> LeastChange:
    """Minimise the mean ΔE00 from the original picture over in-gamut answers (see
    above); every round's fit starts from ``start`` (``fit``'s), if given."""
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
                     change_weights=weights, colour_cost=colour_cost, start=start)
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
            least = least_mean_change(expressions, scene, device, quantize=quantize, floor=floor,
                                      start=start)
            row(f"least mean change from {label}", floor, least.result.status, least.rounds,
                least.result.values, least.seconds)
    print(f"{args.device}, {args.width}x{args.height}\n")
    print(markdown_table(["scene", "answer", "floor", "status", "iterations / rounds",
                          "change mean", "change p95", "s"], rows))


if __name__ == "__main__":
    main()
