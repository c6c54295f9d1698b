"""Solve time against colour variables, the dense path against the sparse one, and
where the time goes.

    python -m bench.bench_solve_vars                          # 10-1000 variables, srgb, 320x240
    python -m bench.bench_solve_vars --device printer --dense-max 200

The scene is ``bench.scaling.generated_scene`` (a lamp, a reflecting floor and
one sphere per colour variable), rendered once per size.  Each fit runs in this
process after a warm-up fit, ``--repeats`` times; the table gives the median.
The dense path (``solver.problem.SPARSE_VARIABLES`` set above every size) runs
up to ``--dense-max`` variables, the sparse one (the threshold set to 1) at
every size; ``max |Δ|`` is the largest difference between their values.  One
more sparse fit per size is timed by phase: the Gram matrices and the
objective's model (Gauss-Newton matrix, gradient), the monomial derivatives,
the constraint rows, the QP and the trial renders and their gamut test (the
line search of the trust region).
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from contextlib import contextmanager

import numpy as np

from bench.common import growth_exponent, machine_info, machine_markdown, markdown_table, timed
from bench.scaling import FULL_VARIABLES, generated_scene

#: The phases of one fit: (label, module path, attribute).  Nested phases are not
#: subtracted: the model contains no other phase, the trial renders none either.
PHASES = (("Gram and model", "solver.objective", "Objective.model"),
          ("Gram (start)", "solver.objective", "Objective._grams"),
          ("derivatives", "solver.problem", "Problem.monomial_derivatives"),
          ("constraint rows", "solver.ddr", "pixel_rows"),
          ("QP", "solver.ddr", "solve_qp"),
          ("trial render", "solver.problem", "Problem.pixels"),
          ("gamut test", "solver.report", "GamutState.of"))


@contextmanager
def phase_timers(totals: dict):
    """Wrap every phase's function so that its wall time adds up in ``totals``."""
    import importlib

    undo = []
    for label, module_name, path in PHASES:
        owner = importlib.import_module(module_name)
        *parents, name = path.split(".")
        for parent in parents:
            owner = getattr(owner, parent)
        original = owner.__dict__[name]
        function = original.__func__ if isinstance(original, classmethod) else original

        def timed_call(*args, _function=function, _label=label, **kwargs):
            start = time.perf_counter()
            try:
                return _function(*args, **kwargs)
            finally:
                totals[_label] = totals.get(_label, 0.0) + time.perf_counter() - start

        setattr(owner, name, classmethod(timed_call) if isinstance(original, classmethod)
                else timed_call)
        undo.append((owner, name, original))
    try:
        yield totals
    finally:
        for owner, name, original in reversed(undo):
            setattr(owner, name, original)


def cpu_timed(fn, seconds: list):
    """``fn()``, its CPU time (this process's, every thread) appended to ``seconds``."""
    start = time.process_time()
    try:
        return fn()
    finally:
        seconds.append(time.process_time() - start)


def measure(colours: int, device_name: str, width: int, height: int, repeats: int,
            dense_max: int) -> dict:
    """One size: the dense and the sparse fit's median times, their agreement, and the
    sparse fit's phases."""
    import ddrlang
    from renderer import render
    from solver import fit, problem
    from solver.devices import get

    device = get(device_name)
    scene = ddrlang.parse(generated_scene(colours), filename="generated.ddr", width=width,
                          height=height)
    expressions = render(scene, width, height)
    row = {"variables": colours, "monomials": len(expressions.monomials)}
    saved = problem.SPARSE_VARIABLES
    try:
        for path, threshold in (("dense", 10 ** 9), ("sparse", 1)):
            if path == "dense" and colours > dense_max:
                continue
            problem.SPARSE_VARIABLES = threshold
            cpu = []
            t = timed(lambda: cpu_timed(lambda: fit(expressions, device), cpu), repeats)
            row[path] = {"seconds": t.median, "cpu": statistics.median(cpu), "runs": t.runs,
                         "status": str(t.result.status), "iterations": t.result.iterations,
                         "values": t.result.values}
        totals: dict = {}
        with phase_timers(totals):
            fit(expressions, device)
        row["phases"] = totals
    finally:
        problem.SPARSE_VARIABLES = saved
    if "dense" in row:
        row["max_difference"] = float(np.abs(row["dense"]["values"] - row["sparse"]["values"]).max())
    for path in ("dense", "sparse"):
        if path in row:
            row[path].pop("values")
    return row


def report(rows: list[dict], command: str, info: dict, device: str, width: int, height: int,
           repeats: int) -> str:
    labels = [label for label, _, _ in PHASES]
    table = []
    for row in rows:
        dense, sparse = row.get("dense"), row["sparse"]
        table.append([row["variables"], row["monomials"],
                      dense["seconds"] if dense else float("nan"),
                      f"{dense['status']} ({dense['iterations']})" if dense else "–",
                      sparse["seconds"], sparse["cpu"],
                      f"{sparse['status']} ({sparse['iterations']})",
                      row.get("max_difference", float("nan"))]
                     + [row["phases"].get(label, 0.0) for label in labels])
    headers = (["colour variables", "monomials", "dense s", "dense status (iter)", "sparse s",
                "sparse CPU s", "sparse status (iter)", "max abs(dense - sparse)"] + [f"{label} s" for label in labels])
    sizes = [row["variables"] for row in rows]
    seconds = [row["sparse"]["seconds"] for row in rows]
    lines = [f"- sparse solve time ∝ colour variables^{growth_exponent(sizes, seconds):.2f} over "
             f"{sizes[0]}–{sizes[-1]} (between neighbouring points: "
             + ", ".join(f"{growth_exponent(sizes[i:i + 2], seconds[i:i + 2]):.2f}"
                         for i in range(len(sizes) - 1)) + ")"]
    dense_rows = [row for row in rows if "dense" in row]
    if len(dense_rows) > 1:
        ds = [row["variables"] for row in dense_rows]
        dt = [row["dense"]["seconds"] for row in dense_rows]
        lines.append(f"- dense solve time ∝ colour variables^{growth_exponent(ds, dt):.2f} over "
                     f"{ds[0]}–{ds[-1]}")
    load = os.getloadavg()[0]
    return "\n\n".join([
        f"Command: `{command}`  \nMachine: {machine_markdown(info)}  \n"
        f"Generated scene on {device} at {width}x{height}; median of {repeats} fit(s) per path "
        "in one warm process (wall and CPU time, every thread); phases from one more sparse "
        f"fit; load average {load:.1f} at the end.",
        markdown_table(headers, table), "\n".join(lines)])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--variables", type=int, nargs="*", default=FULL_VARIABLES)
    p.add_argument("--device", default="srgb")
    p.add_argument("--size", default="320x240")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--dense-max", type=int, default=500,
                   help="the dense path runs up to this many variables (its QP is cubic)")
    args = p.parse_args(argv)
    width, height = (int(v) for v in args.size.split("x"))
    info = machine_info()
    measure(10, args.device, 32, 24, 1, 10)  # imports and caches outside the measurement
    rows = []
    for colours in args.variables:
        rows.append(measure(colours, args.device, width, height, args.repeats, args.dense_max))
        print(f"  {colours} variables: {rows[-1]['sparse']['seconds']:.2f} s sparse", file=sys.stderr)
    command = "python -m bench.bench_solve_vars " + " ".join(sys.argv[1:] if argv is None else argv)
    print(report(rows, command.strip(), info, args.device, width, height, args.repeats))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
