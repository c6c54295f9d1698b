"""How ddrc scales: time and peak memory of render, evaluate and solve against
the pixel count, the number of colour variables and ``max_trace_level``.

Every stage runs in a fresh Python process (``--worker``), its inputs loaded
and imports warm: the stage's median wall time over ``repeats`` runs, then one
more run under ``tracemalloc`` for the peak memory the stage allocates (Python
and numpy allocations above what was live when it started; tracing is kept
out of the timed runs because it slows allocation).  The process's peak
resident set (``ru_maxrss``, imports included) is reported beside it.  The render stage saves its
PixelExpressions to a temporary ``.npz`` that the evaluate and solve stages
load.

    python -m bench.scaling                 # full sweeps
    python -m bench.scaling --quick         # small sweeps (about a minute)
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bench.common import (EXAMPLES, RESULTS, growth_exponent, machine_info, machine_markdown,
                          markdown_table, peak_rss_mib, pyplot, quantizer, run_worker, timed,
                          traced_peak_mib)

FULL_SIZES = [(320, 240), (640, 480), (1280, 720), (1920, 1080), (3840, 2160)]
QUICK_SIZES = [(160, 120), (320, 240), (480, 360), (640, 480)]
FULL_VARIABLES = [10, 25, 50, 100, 200]
QUICK_VARIABLES = [10, 20, 40]
FULL_TRACE_LEVELS = [1, 2, 3, 4, 6, 8, 10, 16]
QUICK_TRACE_LEVELS = [1, 2, 4]


# --- scenes --------------------------------------------------------------------

def generated_scene(n_colors: int, seed: int = 7) -> str:
    """A scene with ``n_colors`` declared colours: a lamp, a reflecting floor and
    ``n_colors - 2`` glossy spheres in a grid, each with its own saturated colour."""
    if n_colors < 3:
        raise ValueError("the generated scene needs at least 3 colours (lamp, floor, one sphere)")
    rng = np.random.default_rng(seed)
    n = n_colors - 2
    k = math.ceil(math.sqrt(n))
    spacing = 10.0 / k
    lines = ["#version 3.7;", "global_settings { assumed_gamma 1.0 }",
             "#declare Lamp = rgb <1.2, 1.15, 1.1>;", "#declare Floor = rgb 0.5;"]
    for i in range(n):
        rgb = rng.permutation([rng.uniform(0.8, 0.95), rng.uniform(0.02, 0.08), rng.uniform(0.02, 0.9)])
        lines.append(f"#declare C{i:03d} = rgb <{rgb[0]:.3f}, {rgb[1]:.3f}, {rgb[2]:.3f}>;")
    lines += ["camera { location <0, 11, -11>  look_at <0, 0, 0.5>  angle 52 }",
              "light_source { <4, 20, -8> color Lamp }",
              "background { color rgb 0.05 }",
              "plane { y, 0  pigment { color Floor }  finish { reflection 0.2 } }"]
    for i in range(n):
        x = (i % k - (k - 1) / 2) * spacing
        z = (i // k - (k - 1) / 2) * spacing
        r = 0.42 * spacing
        lines.append(f"sphere {{ <{x:.4f}, {r:.4f}, {z:.4f}>, {r:.4f}  pigment {{ color C{i:03d} }}  "
                     f"finish {{ phong 0.5 }} }}")
    return "\n".join(lines) + "\n"


def with_trace_level(text: str, level: int) -> str:
    """``text`` (an example with a ``max_trace_level`` setting) at another trace level."""
    import re

    new, count = re.subn(r"max_trace_level\s+\d+", f"max_trace_level {level}", text)
    if count != 1:
        raise ValueError("the scene must set max_trace_level exactly once")
    return new


# --- the worker: one stage in a fresh process ---------------------------------------

def worker(request: dict) -> dict:
    """Measure one stage; see the module docstring.  Runs inside ``--worker``."""
    import ddrlang
    from renderer import render
    from renderer.expressions import PixelExpressions
    from solver import fit
    from solver.devices import get as get_device

    text = Path(request["scene"]).read_text(encoding="utf-8")
    width, height, repeats = request["width"], request["height"], request["repeats"]
    stage = request["stage"]
    scene = ddrlang.parse(text, filename=request["scene"], width=width, height=height)
    if stage == "render":
        render(scene, 8, 6)  # warm up lazy imports and caches outside the measurement
        run = lambda: render(scene, width, height)  # noqa: E731
    else:
        expressions = PixelExpressions.load(request["expressions"])
        if stage == "evaluate":
            expressions.evaluate_flat()
            run = expressions.evaluate_flat
        elif stage == "solve":
            device = get_device(request["device"])
            quantize = quantizer(scene, expressions)
            run = lambda: fit(expressions, scene, device, quantize=quantize)  # noqa: E731
        else:
            raise ValueError(f"unknown stage {stage!r}")
    t = timed(run, repeats)
    out = {"stage": stage, "seconds": t.median, "runs": t.runs, "peak_mib": traced_peak_mib(run),
           "maxrss_mib": peak_rss_mib()}
    if stage == "render":
        t.result.save(request["expressions"])
        out.update(monomials=len(t.result.monomials), nnz=int(t.result.coefficients.nnz),
                   columns=len(t.result.symbol_ids))
    elif stage == "solve":
        out.update(status=t.result.status, iterations=t.result.iterations,
                   max_de=t.result.history[-1].max_de if t.result.history else float("nan"))
    return out


def measure(text: str, width: int, height: int, device: str, repeats: int,
            solve_repeats: int) -> dict:
    """Render, evaluate and solve one scene at one size, each stage in its own process."""
    with tempfile.TemporaryDirectory(prefix="ddrc-scaling-") as tmp:
        scene = Path(tmp) / "scene.ddr"
        scene.write_text(text, encoding="utf-8")
        base = {"scene": str(scene), "width": width, "height": height, "device": device,
                "expressions": str(Path(tmp) / "expressions.npz")}
        result = {"width": width, "height": height, "pixels": width * height}
        for stage, n in (("render", repeats), ("evaluate", max(repeats, 5)), ("solve", solve_repeats)):
            try:
                result[stage] = run_worker("bench.scaling", dict(base, stage=stage, repeats=n))
            except RuntimeError as err:
                result[stage] = {"error": str(err).splitlines()[0], "detail": str(err)[-1500:]}
                if stage == "render":
                    break
        return result


# --- sweeps ------------------------------------------------------------------

def sweep_pixels(sizes, device: str, repeats: int, solve_repeats: int, progress=print) -> list[dict]:
    text = (EXAMPLES / "saturated.ddr").read_text(encoding="utf-8")
    rows = []
    for width, height in sizes:
        start = time.perf_counter()
        rows.append(measure(text, width, height, device, repeats, solve_repeats))
        progress(f"  pixels {width}x{height}: {time.perf_counter() - start:.1f} s")
    return rows


def sweep_variables(counts, size, device: str, repeats: int, solve_repeats: int, progress=print) -> list[dict]:
    rows = []
    for n in counts:
        start = time.perf_counter()
        row = measure(generated_scene(n), *size, device, repeats, solve_repeats)
        row["variables"] = n
        rows.append(row)
        progress(f"  variables {n}: {time.perf_counter() - start:.1f} s")
    return rows


def sweep_trace_level(levels, size, device: str, repeats: int, solve_repeats: int, progress=print) -> list[dict]:
    text = (EXAMPLES / "mirror.ddr").read_text(encoding="utf-8")
    rows = []
    for level in levels:
        start = time.perf_counter()
        row = measure(with_trace_level(text, level), *size, device, repeats, solve_repeats)
        row["max_trace_level"] = level
        rows.append(row)
        progress(f"  max_trace_level {level}: {time.perf_counter() - start:.1f} s")
    return rows


# --- reports -----------------------------------------------------------------

STAGES = ("render", "evaluate", "solve")


def _get(row, stage, key):
    value = row.get(stage, {}).get(key)
    return float("nan") if value is None else value


def sweep_table(rows: list[dict], key: str, label: str) -> str:
    headers = [label, "monomials", "nnz"]
    for stage in STAGES:
        headers += [f"{stage} s", f"{stage} MiB"]
    headers += ["process peak RSS MiB", "solve status (iter)"]
    table = []
    for row in rows:
        value = f"{row['width']}x{row['height']}" if key == "pixels" else row[key]
        cells = [value, _get(row, "render", "monomials"), _get(row, "render", "nnz")]
        for stage in STAGES:
            cells += [_get(row, stage, "seconds"), _get(row, stage, "peak_mib")]
        cells.append(max((_get(row, stage, "maxrss_mib") for stage in STAGES
                          if "maxrss_mib" in row.get(stage, {})), default=float("nan")))
        errors = [f"{stage}: {row[stage]['error']}" for stage in STAGES if "error" in row.get(stage, {})]
        solve = row.get("solve", {})
        cells.append(errors[0] if errors else f"{solve.get('status', '–')} ({solve.get('iterations', '–')})")
        table.append(cells)
    return markdown_table(headers, table)


def growth_lines(rows: list[dict], key: str, label: str) -> list[str]:
    """The measured growth of each stage's time and memory against ``key``: the
    log-log slope over all points (1 = linear) and between neighbouring points,
    which shows where the growth departs from the overall law."""
    lines = []
    for stage in STAGES:
        for quantity, unit in (("seconds", "time"), ("peak_mib", "peak memory")):
            points = [(r[key], r[stage][quantity]) for r in rows
                      if isinstance(r.get(stage, {}).get(quantity), (int, float))
                      and r[stage][quantity] > (0.0 if quantity == "seconds" else 1.0)]
            if len(points) < 3:
                lines.append(f"{stage} {unit}: too few measurable points to fit a growth")
                continue
            x, y = zip(*points)
            local = ", ".join(f"{growth_exponent(x[i:i + 2], y[i:i + 2]):.2f}" for i in range(len(x) - 1))
            lines.append(f"{stage} {unit} ∝ {label}^{growth_exponent(x, y):.2f} over {x[0]:,}–{x[-1]:,} "
                         f"(between neighbouring points: {local})")
    return lines


def plot_sweeps(sweeps: dict, directory: Path) -> list[Path]:
    plt = pyplot()
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, (rows, key, label) in sweeps.items():
        if not rows:
            continue
        fig, (ax_t, ax_m) = plt.subplots(1, 2, figsize=(9, 3.4), dpi=90)
        for stage, marker in zip(STAGES, "osd"):
            pts = [(r[key], r[stage]["seconds"], r[stage]["peak_mib"]) for r in rows
                   if "seconds" in r.get(stage, {})]
            if not pts:
                continue
            x, t, m = zip(*pts)
            ax_t.loglog(x, t, marker + "-", label=stage)
            ax_m.semilogx(x, m, marker + "-", label=stage)
        ax_t.set_xlabel(label)
        ax_t.set_ylabel("wall time (s, median)")
        ax_m.set_xlabel(label)
        ax_m.set_ylabel("peak memory increase (MiB)")
        ax_t.legend(fontsize=8)
        fig.tight_layout()
        path = directory / f"scaling_{name}.png"
        fig.savefig(path)
        plt.close(fig)
        paths.append(path)
    return paths


def run(quick: bool, device: str = "srgb", progress=print) -> dict:
    repeats = 1 if quick else 3
    solve_repeats = 1 if quick else 3
    size = (160, 120) if quick else (320, 240)
    progress("scaling: pixels")
    pixels = sweep_pixels(QUICK_SIZES if quick else FULL_SIZES, device, repeats, solve_repeats, progress)
    progress("scaling: colour variables")
    variables = sweep_variables(QUICK_VARIABLES if quick else FULL_VARIABLES, size, device, repeats,
                                solve_repeats, progress)
    progress("scaling: max_trace_level")
    levels = sweep_trace_level(QUICK_TRACE_LEVELS if quick else FULL_TRACE_LEVELS, size, device,
                               repeats, solve_repeats, progress)
    return {"device": device, "repeats": repeats, "solve_repeats": solve_repeats, "size": size,
            "pixels": pixels, "variables": variables, "max_trace_level": levels}


def report_markdown(result: dict, command: str, info: dict) -> str:
    w, h = result["size"]
    parts = [f"## Scaling (device {result['device']})",
             f"Command: `{command}`  \nMachine: {machine_markdown(info)}  \n"
             f"Times: median of {result['repeats']} run(s) (solve: {result['solve_repeats']}, "
             f"evaluate: {max(result['repeats'], 5)}), each stage in a fresh process; memory: peak "
             f"allocated by the stage (tracemalloc, one extra run), and the process's peak RSS."]
    for name, key, label, what in (("pixels", "pixels", "pixels", "saturated.ddr at each size"),
                                   ("variables", "variables", "colour variables",
                                    f"generated scene (lamp, reflecting floor, spheres) at {w}x{h}"),
                                   ("max_trace_level", "max_trace_level", "max_trace_level",
                                    f"mirror.ddr at {w}x{h}")):
        rows = result[name]
        parts += [f"### Against {label} ({what})", sweep_table(rows, key, label),
                  "\n".join(f"- {line}" for line in growth_lines(rows, key, label))]
    return "\n\n".join(parts)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--device", default="srgb")
    p.add_argument("--out", type=Path, default=RESULTS)
    p.add_argument("--worker", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(json.loads(args.worker))))
        return 0
    info = machine_info()
    result = run(args.quick, args.device)
    args.out.mkdir(parents=True, exist_ok=True)
    plot_sweeps({"pixels": (result["pixels"], "pixels", "pixels"),
                 "variables": (result["variables"], "variables", "colour variables"),
                 "max_trace_level": (result["max_trace_level"], "max_trace_level", "max_trace_level")},
                args.out)
    command = "python -m bench.scaling " + " ".join(sys.argv[1:] if argv is None else argv)
    text = report_markdown(result, command.strip(), info)
    (args.out / "scaling.md").write_text(text + "\n")
    (args.out / "scaling.json").write_text(json.dumps({"machine": info, **result}, indent=1))
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
