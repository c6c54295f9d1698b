"""Benchmark: POV-Ray's noise and noise patterns (renderer.patterns) on one
640x480 picture's worth of points (307,200 points in [-5, 5]^3).

Each row is the median of ``--repeats`` calls, wall and CPU seconds of this
process (the compiled loops are loaded, and on a machine's first use compiled,
before the timing starts; that first-use cost is printed on its own).

    python -m bench.bench_noise               # 5 repeats
    python -m bench.bench_noise --points 76800 --repeats 1
"""
from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from bench.common import markdown_table


def cases():
    """(name, call on points) for every timed row."""
    from renderer.patterns import noisy
    from renderer.patterns.noise import dturbulence, noise, turbulence, turbulence_warp

    return [
        ("noise (generator 2)", lambda p: noise(p)),
        ("noise (generator 3)", lambda p: noise(p, 3)),
        ("turbulence, 6 octaves", lambda p: turbulence(p)),
        ("dturbulence, 6 octaves", lambda p: dturbulence(p)),
        ("granite", lambda p: noisy.granite(p, {})),
        ("granite turbulence 0.5", lambda p: noisy.granite(turbulence_warp(p, 0.5), {})),
        ("marble turbulence 0.5", lambda p: noisy.marble(p, {"turbulence": 0.5})),
        ("wood turbulence 0.1", lambda p: noisy.wood(p, {"turbulence": 0.1})),
        ("wrinkles", lambda p: noisy.wrinkles(p, {})),
        ("ripples", lambda p: noisy.ripples(p, {})),
        ("cells", lambda p: noisy.cells(p, {})),
        ("crackle", lambda p: noisy.crackle(p, {})),
        ("crackle solid", lambda p: noisy.crackle(p, {"solid": True})),
    ]


def measure(points: np.ndarray, repeats: int) -> tuple[float, list[list[str]]]:
    """Seconds to load (or compile) the noise loops, and one table row per case."""
    start = time.perf_counter()
    rows, calls = [], cases()
    for _, call in calls:
        call(points[:4])
    first_use = time.perf_counter() - start
    for name, call in calls:
        walls, cpus = [], []
        for _ in range(repeats):
            wall, cpu = time.perf_counter(), time.process_time()
            call(points)
            walls.append(time.perf_counter() - wall)
            cpus.append(time.process_time() - cpu)
        rows.append([name, f"{statistics.median(walls):.3f}", f"{statistics.median(cpus):.3f}"])
    return first_use, rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=640 * 480)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    points = np.random.default_rng(0).uniform(-5.0, 5.0, (args.points, 3))
    first_use, rows = measure(points, args.repeats)
    print(f"{args.points} points, median of {args.repeats}; loading the compiled loops: "
          f"{first_use:.2f} s\n")
    print(markdown_table(["case", "wall s", "CPU s"], rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
