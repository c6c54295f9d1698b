"""Error against run time of the solver's methods on the example scenes.

For every example scene x device x method it runs ``solver.fit`` (with the
rounding of the written numbers, as ``ddrc.compile`` gives it) and prints:

- the gamut error (max ΔE00 to the gamut) after each iteration with its time;
- iterations and seconds to reach the tolerance, final status;
- the final change of the picture (mean and 95th percentile ΔE00 from the
  original) next to the lower bound given by per-pixel projection;
- the hue drift of the lights: for every light (a colour without a pigment or
  finish role), the CIEDE2000 between its original and new colour, both scaled
  to luminance 1 (so a pure dimming drifts 0); the largest over the scene's
  lights, and which light it is;

and writes a plot of max ΔE00 against solver time to
``bench/results/solver_error_vs_time.png``.  Solver seconds are the median of
``--repeat`` runs (the machine is shared and noisy), wall time and, beside it,
the process's CPU time (what the solver costs when the machine is not busy).  Renders are cached in
``bench/results/cache`` (git-ignored).

    python -m bench.bench_solver --size 640x480 --repeat 3
    python -m bench.bench_solver --methods ddr --option hue_cost=1   # a ddr option
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

import ddrlang
from bench.common import (EXAMPLES, RESULTS, light_hue_drift, machine_info, machine_markdown,
                          markdown_table, picture_change, pyplot)
from ddrc.pipeline import written_precision
from renderer import render
from renderer.expressions import PixelExpressions
from solver import fit
from solver.devices import get as get_device

METHODS = {"paper-moving": dict(method="paper", target="moving"),
           "paper-fixed": dict(method="paper", target="fixed"),
           "penalty": dict(method="penalty"),
           "ddr": dict(method="ddr")}


def load(path: Path, width: int, height: int):
    scene = ddrlang.load(path, width=width, height=height)
    cache = RESULTS / "cache" / f"{path.stem}_{width}x{height}.npz"
    if cache.exists() and cache.stat().st_mtime > path.stat().st_mtime:
        return scene, PixelExpressions.load(cache)
    expressions = render(scene, width, height)
    cache.parent.mkdir(parents=True, exist_ok=True)
    expressions.save(cache)
    return scene, expressions


def lower_bound(scene, expressions, device):
    """Per-pixel projection: the least picture change any answer could have (mean, p95)."""
    x = device.to_device(expressions.evaluate_flat(), scene.working_space)
    de = device.delta_e(x)
    return float(de.mean()), float(np.percentile(de, 95))


def run(scene, expressions, device, method: str, repeat: int, tolerance: float, max_iter: int,
        options: dict):
    seconds, cpu, reach_seconds, result = [], [], [], None
    for _ in range(repeat):
        start_cpu = time.process_time()
        result = fit(expressions, device, tolerance=tolerance, max_iter=max_iter,
                     precision=written_precision(), **METHODS[method], **options)
        seconds.append(result.seconds)
        cpu.append(time.process_time() - start_cpu)
        reached = next((r for r in result.history if r.max_de <= tolerance), None)
        reach_seconds.append(None if reached is None else reached.seconds)
    return dict(result=result, seconds=statistics.median(seconds), cpu=statistics.median(cpu),
                change=picture_change(device, *(device.to_device(expressions.evaluate_flat(v),
                                                                 scene.working_space)
                                                for v in (None, result.values))),
                reach_iter=None if reached is None else reached.iteration,
                reach_seconds=None if reached is None else statistics.median(reach_seconds))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="640x480")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--devices", default="srgb,printer")
    parser.add_argument("--methods", default=",".join(METHODS))
    parser.add_argument("--scenes", default="", help="comma-separated example names (default all)")
    parser.add_argument("--tolerance", type=float, default=0.5)
    parser.add_argument("--max-iter", type=int, default=50)
    parser.add_argument("--history", action="store_true", help="print every iteration")
    parser.add_argument("--option", action="append", default=[], metavar="NAME=VALUE",
                        help="a float option of the ddr method (solver/ddr.py Options)")
    args = parser.parse_args(argv)
    ddr_options = {name: float(value) for name, value in
                   (option.split("=", 1) for option in args.option)}
    width, height = (int(v) for v in args.size.split("x"))
    paths = sorted(EXAMPLES.glob("*.pov"))
    if args.scenes:
        wanted = set(args.scenes.split(","))
        paths = [p for p in paths if p.stem in wanted]
    rows, curves = [], {}
    for path in paths:
        t0 = time.perf_counter()
        scene, expressions = load(path, width, height)
        print(f"# {path.stem}: {len(expressions.monomials)} monomials, "
              f"{expressions.coefficients.nnz} nonzeros (load/render {time.perf_counter() - t0:.1f} s)",
              flush=True)
        for device_name in args.devices.split(","):
            device = get_device(device_name)
            bound = lower_bound(scene, expressions, device)
            for method in args.methods.split(","):
                out = run(scene, expressions, device, method, args.repeat, args.tolerance,
                          args.max_iter, ddr_options if method == "ddr" else {})
                result = out["result"]
                curves[(path.stem, device_name, method)] = [(r.seconds, r.max_de) for r in result.history]
                last = result.history[-1]
                rows.append([path.stem, device_name, method, str(result.status), result.iterations,
                             f"{out['seconds']:.2f}", f"{out['cpu']:.2f}",
                             "-" if out["reach_iter"] is None else str(out["reach_iter"]),
                             "-" if out["reach_seconds"] is None else f"{out['reach_seconds']:.2f}",
                             f"{result.initial.max_de:.2f}", f"{last.max_de:.3f}",
                             f"{100 * last.fraction_out:.2f}",
                             f"{out['change']['mean']:.2f} / {out['change']['p95']:.2f}",
                             f"{bound[0]:.2f} / {bound[1]:.2f}",
                             "{:.2f} ({})".format(*light_hue_drift(scene, result.colors))])
                print("| " + " | ".join(str(c) for c in rows[-1]) + " |", flush=True)
                if args.history:
                    for r in result.history:
                        print(f"    iter {r.iteration:3d} {r.seconds:6.3f} s  max {r.max_de:8.3f}  "
                              f"mean {r.mean_de:7.4f}  out {100 * r.fraction_out:6.2f}%  "
                              f"change {r.picture_change_mean:6.2f}/{r.picture_change_p95:6.2f}  "
                              f"step {r.step:.3g}")
    header = ["scene", "device", "method", "status", "iters", "solver s (median)", "CPU s",
              "iters to tol", "s to tol", "max ΔE00 start", "max ΔE00 end", "% out end",
              "change mean / p95", "lower bound mean / p95", "light hue ΔE00 max (light)"]
    print()
    print(f"## {args.size}, tolerance {args.tolerance}, median of {args.repeat} runs"
          + (f", ddr options {ddr_options}" if ddr_options else ""))
    print(machine_markdown(machine_info()))
    print(markdown_table(header, rows))
    plot(curves, args.tolerance, RESULTS / "solver_error_vs_time.png")


def plot(curves, tolerance, path: Path):
    plt = pyplot()
    panels = sorted({(scene, device) for scene, device, _ in curves})
    columns = 4
    rows = -(-len(panels) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(4 * columns, 3 * rows), squeeze=False)
    for ax, (scene, device) in zip(axes.ravel(), panels):
        for (s, d, method), points in sorted(curves.items()):
            if (s, d) == (scene, device):
                t, e = zip(*points)
                ax.semilogy(t, np.maximum(e, 1e-3), "o-", ms=3, label=method)
        ax.axhline(tolerance, color="grey", lw=0.8, ls=":")
        ax.set_title(f"{scene} / {device}", fontsize=9)
        ax.set_xlabel("solver time (s)", fontsize=8)
        ax.set_ylabel("max ΔE00 to gamut", fontsize=8)
        ax.legend(fontsize=7)
    for ax in axes.ravel()[len(panels):]:
        ax.axis("off")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    print(f"\nplot written to {path}")


if __name__ == "__main__":
    main()
