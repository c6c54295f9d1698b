"""Benchmark: project random colours onto every device and compute their
CIEDE2000 distances to the gamut (device.project + device.delta_e).

Colours are uniform random scene colours in linear sRGB mapped into each
device with ``to_device``: ``--range 0 1`` is the sRGB cube (what a scene
tuned on a monitor holds), a wider range puts more colours far outside.
Prints medians of ``--repeats`` runs as a Markdown table (wall seconds, and
this process's CPU seconds, which a busy shared machine inflates less), the
machine's load average, and the speed of
ddrc's vectorised projection relative to a generic solver (scipy NNLS over
the printer's 1,617 patches, one colour at a time) measured in the same run.

    python bench/bench_devices.py                 # 1e6 colours, 5 repeats
    python bench/bench_devices.py --range -0.5 1.5
"""
import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from solver import devices  # noqa: E402


#: Ghostscript's CMYK profile (Debian package libgs-common).
ICC_DEFAULT = "/usr/share/color/icc/ghostscript/default_cmyk.icc"


def timed(function, *args):
    """(wall seconds, CPU seconds of this process, result)."""
    wall, cpu = time.perf_counter(), time.process_time()
    result = function(*args)
    return time.perf_counter() - wall, time.process_time() - cpu, result


def bench_device(device, x, repeats):
    project, delta_e, cpu = [], [], []
    for _ in range(repeats):
        wall_p, cpu_p, projected = timed(device.project, x)
        wall_d, cpu_d, distance = timed(device.delta_e, x, projected)
        project.append(wall_p)
        delta_e.append(wall_d)
        cpu.append(cpu_p + cpu_d)
    return {
        "out": float((distance > 0).mean()),
        "max_de": float(distance.max()),
        "project": statistics.median(project),
        "delta_e": statistics.median(delta_e),
        "total": statistics.median([p + d for p, d in zip(project, delta_e)]),
        "cpu": statistics.median(cpu),
    }


def nnls_seconds_per_colour(printer, x, count=300):
    """Seconds per colour of a generic solver: NNLS over the patches."""
    from scipy.optimize import nnls
    weight = 1e5
    system = np.vstack([printer.patches_XYZ.T, weight * np.ones(len(printer.patches_XYZ))])
    start = time.perf_counter()
    for xi in x[:count]:
        nnls(system, np.r_[xi, weight], maxiter=5000)
    return (time.perf_counter() - start) / count


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=float, default=1e6, help="colours per device (default 1e6)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--range", type=float, nargs=2, default=(0.0, 1.0),
                        metavar=("LOW", "HIGH"), help="range of the sRGB components")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--icc", nargs="*", default=[ICC_DEFAULT] if Path(ICC_DEFAULT).exists() else [],
                        help="ICC profiles to time too (default Ghostscript's default_cmyk.icc)")
    args = parser.parse_args(argv)

    n = int(args.n)
    rgb = np.random.default_rng(args.seed).uniform(*args.range, (n, 3))
    print(f"{n} random linear sRGB colours in [{args.range[0]}, {args.range[1]}]^3, "
          f"median of {args.repeats} runs, seconds")
    print()
    print("| device | out of gamut | max ΔE00 | project | delta_e | total | total CPU |")
    print("|---|---|---|---|---|---|---|")
    named = [(name, devices.get(name)) for name, _ in devices.list_devices()]
    for profile in args.icc:
        named.append((Path(profile).name, devices.from_icc(profile)))
    for name, device in named:
        x = device.to_device(rgb)
        row = bench_device(device, x, args.repeats)
        print(f"| {name} | {row['out']:.1%} | {row['max_de']:.1f} | {row['project']:.3f} "
              f"| {row['delta_e']:.3f} | {row['total']:.3f} | {row['cpu']:.3f} |", flush=True)
        if name == "printer":
            printer, printer_x, printer_row = device, x, row

    per_colour = nnls_seconds_per_colour(printer, printer_x[~printer.contains(printer_x)])
    ours = printer_row["project"] / n
    print()
    print(f"printer projection: {ours * 1e9:.0f} ns per colour; generic NNLS "
          f"{per_colour * 1e6:.0f} us per colour (out-of-gamut colours): "
          f"{per_colour / ours:.0f}x faster")
    print(f"target: printer project + delta_e of 1e6 colours < 2 s (wall): "
          f"{'met' if printer_row['total'] * 1e6 / n < 2 else 'NOT met'}; "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
