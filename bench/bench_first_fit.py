"""The first fit in a fresh process against the next ones: what the ``ddrc``
command pays (one fit per process) beside what in-process medians measure.

    python -m bench.bench_first_fit                       # brand on srgb, 8 processes
    python -m bench.bench_first_fit --scene mirror --device printer --processes 8

Each process parses and renders the scene at 640x480, then fits it three times
(``solver.fit`` with the command's rounding); the figures are medians over the
processes of the first fit and of the later ones.  Each is measured as the
``ddrc`` command runs (``OPENBLAS_NUM_THREADS=1``, ``ddrlang.cli.BLAS_THREADS``)
and with OpenBLAS's default of a thread per CPU, processes interleaved.
"""
from __future__ import annotations

import argparse
import statistics
import sys

from solver.constraints import cpu_count

from bench.common import EXAMPLES, machine_info, machine_markdown, markdown_table, run_worker

FITS = 3
# bench/__init__.py gives every benchmark process the command's setting unless one is
# set, so OpenBLAS's default (a thread per CPU) is asked for by its value.
SETTINGS = {"as the ddrc command runs (OPENBLAS_NUM_THREADS=1)": {"OPENBLAS_NUM_THREADS": "1"},
            "OpenBLAS's default (a thread per CPU)": {"OPENBLAS_NUM_THREADS": str(cpu_count())}}


def worker(request: dict) -> dict:
    import time

    import ddrlang
    from renderer import render
    from solver import fit
    from solver.devices import get

    from bench.common import quantizer

    device = get(request["device"])
    scene = ddrlang.load(EXAMPLES / f"{request['scene']}.ddr", width=640, height=480)
    expressions = render(scene, 640, 480)
    quantize = quantizer(scene, expressions)
    seconds = []
    for _ in range(FITS):
        start = time.perf_counter()
        fit(expressions, scene, device, quantize=quantize)
        seconds.append(time.perf_counter() - start)
    return {"fits": seconds}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="brand")
    parser.add_argument("--device", default="srgb")
    parser.add_argument("--processes", type=int, default=8)
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        import json

        print(json.dumps(worker(json.loads(args.worker))))
        return 0
    request = {"scene": args.scene, "device": args.device}
    runs = {label: [] for label in SETTINGS}
    for _ in range(args.processes):
        for label, env in SETTINGS.items():
            runs[label].append(run_worker("bench.bench_first_fit", request, env=env)["fits"])
    rows = []
    for label, fits in runs.items():
        first = statistics.median(f[0] for f in fits)
        later = statistics.median(s for f in fits for s in f[1:])
        rows.append([label, first, later, first / later])
    print(f"{args.scene} on {args.device}, 640x480, {args.processes} processes each; "
          f"machine: {machine_markdown(machine_info())}\n")
    print(markdown_table(["environment", "first fit s (median)", "later fits s (median)",
                          "first / later"], rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
