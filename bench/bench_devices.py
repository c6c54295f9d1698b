"""Benchmark: project random colours onto every device and compute their
CIEDE2000 distances to the gamut (device.project + device.delta_e).

Colours are uniform random scene colours in linear sRGB mapped into each
device with ``to_device``: ``--range 0 1`` is the sRGB cube (what a scene
tuned on a monitor holds), a wider range puts more colours far outside.
Prints medians of ``--repeats`` runs as Markdown tables (wall seconds, and
this process's CPU seconds, which a busy shared machine inflates less): every
device, then the levers of the hull devices' projection (the ICC gamut's
simplified hull against the sampled one, chunks below OpenBLAS's threading
threshold against 1024-point chunks), the machine's load average, and the
speed of ddrc's projection relative to a generic solver (scipy NNLS over the
printer's 1,617 patches, one colour at a time) measured in the same run.
``--docs`` writes the tables into docs/benchmarks.md's devices block
(``bench.run_all`` does on a full run).

    python -m bench.bench_devices                 # 1e6 colours, 5 repeats
    python -m bench.bench_devices --range -0.5 1.5
"""
from __future__ import annotations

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

#: The target of issue 24: project + delta_e of 1e6 colours, wall seconds.
TARGET_SECONDS = 2.0

#: The chunk the projection used before it was sized to OpenBLAS's threshold.
OLD_CHUNK_ROWS = 1024

DOCS_PAGE = Path(__file__).resolve().parent.parent / "docs" / "benchmarks.md"
GENERATED_BEGIN = "<!-- begin generated: python -m bench.bench_devices -->"
GENERATED_END = "<!-- end generated: devices -->"


def timed(function, *args):
    """(wall seconds, CPU seconds of this process, result)."""
    wall, cpu = time.perf_counter(), time.process_time()
    result = function(*args)
    return time.perf_counter() - wall, time.process_time() - cpu, result


def bench_device(device, x, repeats, project=None):
    """Medians of ``repeats`` runs of ``project`` (default ``device.project``) and
    ``device.delta_e`` on the device colours ``x``."""
    project = project or device.project
    project_s, delta_e_s, cpu = [], [], []
    for _ in range(repeats):
        wall_p, cpu_p, projected = timed(project, x)
        wall_d, cpu_d, distance = timed(device.delta_e, x, projected)
        project_s.append(wall_p)
        delta_e_s.append(wall_d)
        cpu.append(cpu_p + cpu_d)
    return {
        "out": float((distance > 0).mean()),
        "max_de": float(distance.max()),
        "project": statistics.median(project_s),
        "delta_e": statistics.median(delta_e_s),
        "total": statistics.median([p + d for p, d in zip(project_s, delta_e_s)]),
        "cpu": statistics.median(cpu),
    }


def with_chunk_rows(polytope, rows):
    """``polytope.project`` with chunks of ``rows`` points (a lever's "before")."""
    def project(x):
        kept = polytope._chunk_rows
        polytope._chunk_rows = rows
        try:
            return polytope.project(x)
        finally:
            polytope._chunk_rows = kept
    return project


def levers(device, x, repeats):
    """(lever, facets, row) for a hull device: each lever of its projection."""
    polytope = device.polytope
    sampled = getattr(device, "sampled_polytope", None)
    cases = []
    if sampled is not None:
        cases.append(("sampled hull, 1024-point chunks", sampled,
                      with_chunk_rows(sampled, OLD_CHUNK_ROWS)))
        cases.append(("sampled hull, chunks under the threshold", sampled, sampled.project))
    hull = "simplified hull" if sampled is not None else "hull"
    cases.append((f"{hull}, 1024-point chunks", polytope,
                  with_chunk_rows(polytope, OLD_CHUNK_ROWS)))
    cases.append((f"{hull}, chunks under the threshold", polytope, polytope.project))
    return [(lever, len(hull.normals), bench_device(device, x, repeats, project))
            for lever, hull, project in cases]


def nnls_seconds_per_colour(printer, x, count=300):
    """Seconds per colour of a generic solver: NNLS over the patches."""
    from scipy.optimize import nnls
    weight = 1e5
    system = np.vstack([printer.patches_XYZ.T, weight * np.ones(len(printer.patches_XYZ))])
    start = time.perf_counter()
    for xi in x[:count]:
        nnls(system, np.r_[xi, weight], maxiter=5000)
    return (time.perf_counter() - start) / count


#: The fits timed: two single-device fits and the two-device fit of the same scene.
FIT_DEVICES = ("srgb", "printer", "srgb,printer")


def fit_times(scene="saturated.pov", width=320, height=240, repeats=3):
    """device -> (median wall seconds of ``ddrc.compile``, median fit seconds, status,
    iterations, per-device max ΔE00 at the end) for each of ``FIT_DEVICES``, the
    runs interleaved so that a change of the machine's load falls on all alike."""
    import ddrc
    from bench.common import EXAMPLES
    source = (EXAMPLES / scene).read_text(encoding="utf-8")
    for device in FIT_DEVICES:  # imports, and each device's gamut built once
        ddrc.compile(source, device=device, width=32, height=24)
    runs = {device: [] for device in FIT_DEVICES}
    for _ in range(repeats):
        for device in FIT_DEVICES:
            start = time.perf_counter()
            result = ddrc.compile(source, device=device, width=width, height=height)
            runs[device].append((time.perf_counter() - start, result))
    times = {}
    for device, done in runs.items():
        last = done[-1][1]
        errors = last.report["history"][-1].get("per_device") or {
            device: last.report["history"][-1]}
        times[device] = (statistics.median(wall for wall, _ in done),
                         statistics.median(r.report["seconds"] for _, r in done),
                         last.status.name.lower(), last.iterations,
                         {name: error["max_de"] for name, error in errors.items()})
    return {"scene": scene, "width": width, "height": height, "repeats": repeats, "times": times}


def run(n=1_000_000, repeats=5, value_range=(0.0, 1.0), seed=0, icc=(), progress=print,
        fits=True):
    """Every device's row, the hull devices' levers, the NNLS comparison, and (``fits``)
    the two-device fit against the single-device fits."""
    rgb = np.random.default_rng(seed).uniform(*value_range, (n, 3))
    named = [(name, devices.get(name)) for name, _ in devices.list_devices()]
    named += [(Path(profile).name, devices.from_icc(profile)) for profile in icc]
    rows, lever_rows = [], []
    for name, device in named:
        x = device.to_device(rgb)
        row = bench_device(device, x, repeats)
        rows.append((name, row))
        progress(f"{name}: {row['total']:.3f} s")
        if hasattr(device, "polytope"):
            lever_rows += [(name, *lever) for lever in levers(device, x, repeats)]
        if name == "printer":
            printer, printer_x, printer_row = device, x, row
    per_colour = nnls_seconds_per_colour(printer, printer_x[~printer.contains(printer_x)])
    return {"n": n, "repeats": repeats, "range": value_range, "rows": rows, "levers": lever_rows,
            "nnls_per_colour": per_colour, "printer_per_colour": printer_row["project"] / n,
            "fits": fit_times() if fits else None,
            "load": os.getloadavg()[0], "cores": os.cpu_count()}


def report_markdown(result, command):
    """The tables and lines ``run``'s result gives, as Markdown."""
    n, low, high = result["n"], *result["range"]
    lines = [f"### Devices: projection and ΔE00 of {n:,} colours",
             "", f"Command: `{command}`; {n:,} random linear sRGB colours in [{low}, {high}]³, "
             f"median of {result['repeats']} runs, seconds; load average {result['load']:.1f} "
             f"on {result['cores']} cores at the end.", "",
             "| device | out of gamut | max ΔE00 | project | delta_e | total | total CPU |",
             "|---|---|---|---|---|---|---|"]
    for name, row in result["rows"]:
        lines.append(f"| {name} | {row['out']:.1%} | {row['max_de']:.1f} | {row['project']:.3f} "
                     f"| {row['delta_e']:.3f} | {row['total']:.3f} | {row['cpu']:.3f} |")
    lines += ["", "Levers of the hull devices' projection (same colours, same run):", "",
              "| device | lever | facets | project | total | total CPU |", "|---|---|---|---|---|---|"]
    for name, lever, facets, row in result["levers"]:
        lines.append(f"| {name} | {lever} | {facets} | {row['project']:.3f} | {row['total']:.3f} "
                     f"| {row['cpu']:.3f} |")
    ours, generic = result["printer_per_colour"], result["nnls_per_colour"]
    hulls = [(name, row) for name, row in result["rows"] if name == "printer" or name.endswith(".icc")]
    verdicts = ", ".join(f"{name} {row['total'] * 1e6 / n:.2f} s "
                         f"({'met' if row['total'] * 1e6 / n < TARGET_SECONDS else 'NOT met'})"
                         for name, row in hulls)
    lines += ["", f"Printer projection: {ours * 1e9:.0f} ns per colour; generic NNLS "
              f"{generic * 1e6:.0f} µs per colour (out-of-gamut colours): {generic / ours:.0f}x "
              "faster.", "",
              f"Target, project + delta_e of 1e6 colours under {TARGET_SECONDS:g} s wall: {verdicts}."]
    if result["fits"]:
        lines += fits_markdown(result["fits"])
    return "\n".join(lines)


def fits_markdown(fits):
    """The two-device fit's table and its ratios to the single-device fits."""
    times = fits["times"]
    lines = ["", f"Fits of {fits['scene']} at {fits['width']}x{fits['height']} (`ddrc.compile`, "
             f"median of {fits['repeats']} interleaved runs):", "",
             "| --device | whole compile s | fit s | status | iterations | max ΔE00 per device |",
             "|---|---|---|---|---|---|"]
    for device, (wall, fit, status, iterations, errors) in times.items():
        per_device = ", ".join(f"{name} {error:.3f}" for name, error in errors.items())
        lines.append(f"| {device} | {wall:.2f} | {fit:.2f} | {status} | {iterations} "
                     f"| {per_device} |")
    both, one, other = times["srgb,printer"], times["srgb"], times["printer"]
    lines += ["", f"srgb,printer against srgb alone: {both[0] / one[0]:.2f}x (fit {both[1] / one[1]:.2f}x); "
              f"against printer alone: {both[0] / other[0]:.2f}x (fit {both[1] / other[1]:.2f}x); "
              f"against the two single fits together: {both[0] / (one[0] + other[0]):.2f}x "
              f"(fit {both[1] / (one[1] + other[1]):.2f}x)."]
    return lines


def write_docs(markdown, page=DOCS_PAGE):
    """Replace the devices block of ``page`` with ``markdown``."""
    from bench.run_all import replace_generated_block
    text = page.read_text(encoding="utf-8")
    page.write_text(replace_generated_block(text, markdown, GENERATED_BEGIN, GENERATED_END),
                    encoding="utf-8")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=float, default=1e6, help="colours per device (default 1e6)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--range", type=float, nargs=2, default=(0.0, 1.0),
                        metavar=("LOW", "HIGH"), help="range of the sRGB components")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--icc", nargs="*", default=[ICC_DEFAULT] if Path(ICC_DEFAULT).exists() else [],
                        help="ICC profiles to time too (default Ghostscript's default_cmyk.icc)")
    parser.add_argument("--no-fits", action="store_true",
                        help="leave out the timing of the two-device fit")
    parser.add_argument("--docs", action="store_true",
                        help="write the tables into docs/benchmarks.md's devices block")
    args = parser.parse_args(argv)
    command = "python -m bench.bench_devices " + " ".join(sys.argv[1:] if argv is None else argv)
    result = run(int(args.n), args.repeats, tuple(args.range), args.seed, args.icc,
                 progress=lambda line: print(line, file=sys.stderr, flush=True),
                 fits=not args.no_fits)
    markdown = report_markdown(result, command.strip())
    print(markdown)
    if args.docs:
        write_docs(markdown)


if __name__ == "__main__":
    main()
