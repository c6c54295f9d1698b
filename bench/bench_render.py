"""Benchmark: the symbolic renderer against POV-Ray on a mid-size scene.

For every size, measured in the same run (medians of ``--repeats`` runs, each
symbolic render in a fresh process so that its peak memory is its own):

- symbolic render time (``renderer.render``),
- POV-Ray's trace time for the same scene and size: its wall time minus its
  start-up, measured as the wall time of a 1x1 render,
- ``evaluate()`` time of the rendered expressions,
- peak resident memory of the symbolic render's process.

Targets (issue 3): symbolic render within 10x of POV-Ray's trace time at
1920x1080, ``evaluate()`` at least 50x faster than the render, peak memory
under 2 GiB at 1920x1080 with aa=2.

    python -m bench.bench_render                  # 640x480, 1920x1080, 1920x1080 aa=2; 3 repeats
    python -m bench.bench_render --quick          # 320x240 only, 1 repeat
    python -m bench.bench_render --workers 1      # the symbolic render on one thread
    python -m bench.bench_render --tiles          # threads and batch size on the examples at 640x480
    python -m bench.bench_render --patterns       # granite + turbulence against plain pigments, 640x480
    python -m bench.bench_render --against REV    # the showroom here against commit REV, 640x480
    python -m bench.bench_render --loose          # the compiled loose-shape loops' turn

``--patterns`` checks issue 21's target: the showroom with every plain pigment
of a non-metallic object replaced by ``granite turbulence 0.5`` between its
colour and the floor's renders within 3x of the plain showroom (both symbolic,
same size, runs interleaved, medians).  ``--against REV`` checks that a change
costs a scene that does not use it nothing: the showroom rendered by this
checkout and by commit REV (a temporary git worktree), runs interleaved.
``--loose`` measures what ``renderer.loose.COMPILED_AFTER`` is made of: the CPU
time the turn to the compiled loops costs a fresh process (loading numba and the
loops), and the CPU time a ray-shape test in them saves (the showroom rendered
in one warm process on one thread, numpy and the loops interleaved).
"""
from __future__ import annotations

import argparse
import json
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench.common import ROOT, machine_info, machine_markdown, markdown_table, run_worker

SCENE = ROOT / "bench" / "scenes" / "showroom.ddr"
FULL = [(640, 480, 1), (1920, 1080, 1), (1920, 1080, 2)]
QUICK = [(320, 240, 1)]
GIB = 1024.0


def granite_showroom(text: str) -> str:
    """The showroom with a granite, turbulence 0.5, pigment in place of every plain
    pigment of an object without a metallic finish (which ddrc draws on plain pigments only)."""
    def patterned(line: str) -> str:
        if "metallic" in line:
            return line
        return re.sub(r"pigment \{ color (\w+) \}",
                      r"pigment { granite turbulence 0.5 color_map { [0 color \1] [1 color Floor] } }",
                      line)
    return "\n".join(patterned(line) for line in text.splitlines())


def load_variant(request: dict):
    import ddrlang

    text = SCENE.read_text()
    if request.get("variant") == "granite":
        text = granite_showroom(text)
    return ddrlang.parse(text, filename=str(SCENE), width=request["width"], height=request["height"])


def worker(request: dict) -> dict:
    """One symbolic render (fresh process) and the evaluate() timings of its result;
    or, for ``{"turn": true}``, the CPU time of the turn to the compiled loops."""
    if request.get("turn"):
        return {"turn_cpu": turn_seconds()}

    from renderer import render

    scene = load_variant(request)
    workers = request.get("workers")
    start = time.perf_counter()
    expressions = render(scene, aa=request["aa"], workers=workers)
    render_seconds = time.perf_counter() - start
    evaluations = []
    for _ in range(5):
        start = time.perf_counter()
        expressions.evaluate()
        evaluations.append(time.perf_counter() - start)
    peak_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return {"render": render_seconds, "evaluate": statistics.median(evaluations),
            "peak_mib": peak_kib / 1024.0,
            "nnz": int(expressions.coefficients.nnz), "monomials": len(expressions.monomials),
            "symbols": len(expressions.symbol_ids)}


def povray_seconds(text: str, width: int, height: int, repeats: int) -> float:
    from renderer.povray import render_povray

    return statistics.median(render_povray(text, width, height).seconds for _ in range(repeats))


def measure(sizes, repeats: int, workers: int) -> list[dict]:
    text = SCENE.read_text()
    startup = povray_seconds(text, 1, 1, repeats)
    rows = []
    for width, height, aa in sizes:
        request = {"width": width, "height": height, "aa": aa, "workers": workers}
        runs = [run_worker("bench.bench_render", request) for _ in range(repeats)]
        symbolic = statistics.median(r["render"] for r in runs)
        evaluate = statistics.median(r["evaluate"] for r in runs)
        # povray's +A is adaptive, not a regular grid: compare its trace time at aa=1 only
        trace = max(povray_seconds(text, width, height, repeats) - startup, 1e-3) if aa == 1 else None
        rows.append({"width": width, "height": height, "aa": aa, "symbolic_s": symbolic,
                     "povray_trace_s": trace, "povray_startup_s": startup,
                     "render_over_povray": symbolic / trace if trace else None,
                     "evaluate_s": evaluate, "render_over_evaluate": symbolic / evaluate,
                     "peak_mib": max(r["peak_mib"] for r in runs), "nnz": runs[-1]["nnz"],
                     "monomials": runs[-1]["monomials"], "symbols": runs[-1]["symbols"],
                     "runs": [r["render"] for r in runs]})
        print(f"  {width}x{height} aa={aa}: render {symbolic:.2f} s", flush=True)
    return rows


#: (label, workers, batch_rays) of ``--tiles``; the first is the reference.
TILE_SETTINGS = [("1 thread, 131072 rays a batch", 1, 1 << 17),
                 ("1 thread, 32768 rays a batch", 1, 1 << 15),
                 ("one thread per CPU, 32768 rays a batch", None, 1 << 15)]


def tiles_table(repeats: int, width: int = 640, height: int = 480) -> str:
    """Median render time of every example under each of ``TILE_SETTINGS``, in one
    process, settings interleaved run by run so that load hits them alike."""
    import ddrlang
    from renderer import render

    from bench.common import example_paths

    headers = ["scene"] + [label + " s" for label, _, _ in TILE_SETTINGS] + ["speed-up"]
    rows = []
    for path in example_paths():
        scene = ddrlang.load(path, width=width, height=height)
        runs = [[] for _ in TILE_SETTINGS]
        for _ in range(repeats):
            for times, (_, workers, batch) in zip(runs, TILE_SETTINGS):
                start = time.perf_counter()
                render(scene, width, height, workers=workers, batch_rays=batch)
                times.append(time.perf_counter() - start)
        medians = [statistics.median(times) for times in runs]
        rows.append([path.stem] + medians + [medians[0] / medians[-1]])
    return (f"{width}x{height}, median of {repeats} runs\n\n" + markdown_table(headers, rows))


def patterns_table(repeats: int, width: int = 640, height: int = 480) -> tuple[str, list[str]]:
    """Symbolic render time of the plain and the granite showroom, fresh processes,
    interleaved run by run; the table and issue 21's 3x verdict."""
    runs = {"plain": [], "granite": []}
    for _ in range(repeats):
        for variant, times in runs.items():
            request = {"width": width, "height": height, "aa": 1, "variant": variant}
            times.append(run_worker("bench.bench_render", request)["render"])
    plain, granite = (statistics.median(runs[v]) for v in ("plain", "granite"))
    ratio = granite / plain
    text = (f"{width}x{height}, median of {repeats} runs each, fresh processes, interleaved\n\n"
            + markdown_table(["pigments", "symbolic render s", "ratio to plain"],
                             [["plain (showroom)", plain, 1.0],
                              ["granite turbulence 0.5", granite, ratio]]))
    return text, [f"{'PASS' if ratio <= 3 else 'FAIL'} granite + turbulence within 3x of plain "
                  f"pigments at {width}x{height}: {ratio:.2f}x"]


def against_table(revision: str, repeats: int, width: int = 640, height: int = 480) -> str:
    """Symbolic render time of the showroom in this checkout and at ``revision``,
    fresh processes, interleaved run by run."""
    request = {"width": width, "height": height, "aa": 1}
    with tempfile.TemporaryDirectory() as folder:
        other = Path(folder) / "checkout"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(other), revision],
                       check=True, capture_output=True)
        try:
            here, there = [], []
            for _ in range(repeats):
                here.append(_timed_worker(request, ROOT))
                there.append(_timed_worker(request, other))
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(other)],
                           check=True, capture_output=True)
    rows = [[name, *(statistics.median(run[k] for run in runs) for k in range(2))]
            for name, runs in (("this one", here), (revision, there))]
    rows = [row + [row[1] / rows[1][1], row[2] / rows[1][2]] for row in rows]
    return (f"showroom, {width}x{height}, median of {repeats} runs each, fresh processes, "
            f"interleaved; process CPU: the whole worker's (imports, parse, render, "
            f"evaluate)\n\n" + markdown_table(
                ["checkout", "symbolic render s", "process CPU s", "ratio to " + revision,
                 "CPU ratio"], rows))


def _timed_worker(request: dict, root: Path) -> tuple[float, float]:
    """(render seconds, CPU seconds of the whole worker process) of one render worker
    of the checkout ``root``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    render_seconds = run_worker("bench.bench_render", request, root=root)["render"]
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return render_seconds, (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)


def turn_seconds() -> float:
    """CPU seconds of a fresh process's first call of the compiled loose-shape loops
    (numba's import, the loops' load from its cache, the tables), less the same
    call in numpy."""
    import numpy as np

    from renderer.loose import LooseShapes
    from renderer.render import first_tracer

    hits = first_tracer(load_variant({"width": 64, "height": 48})).hits
    origin = np.asfortranarray(np.tile([0.0, 1.0, -5.0], (16, 1)))
    direction = np.asfortranarray(np.tile([0.0, 0.0, 1.0], (16, 1)))
    seconds = []
    for compiled in (False, True):
        loose = LooseShapes(hits.loose_shapes.shapes, hits.loose_shapes.index, compiled)
        best, obj, part = np.full(16, np.inf), np.full(16, -1), np.zeros(16, np.int64)
        start = time.process_time()
        loose.nearest(origin, direction, 1e-4, None, best, obj, part)
        seconds.append(time.process_time() - start)
    return seconds[1] - seconds[0]


def loose_table(repeats: int, width: int = 640, height: int = 480) -> str:
    """The turn's CPU cost (fresh processes), the CPU a ray-shape test saves in the
    loops (the showroom in one warm process, one thread, numpy and loops
    interleaved) and their quotient, the tests after which the turn pays."""
    import renderer.loose as loose
    from renderer import render

    turn = statistics.median(run_worker("bench.bench_render", {"turn": True})["turn_cpu"]
                             for _ in range(repeats))
    scene = load_variant({"width": width, "height": height})
    saved_before = loose.COMPILED_AFTER
    cpu = {"numpy": [], "loops": []}
    try:
        loose.COMPILED_AFTER = 0
        render(scene, 32, 24, workers=1)  # the loops loaded, outside the timings
        for _ in range(repeats):
            for name, after in (("numpy", float("inf")), ("loops", 0)):
                loose.COMPILED_AFTER, loose._numpy_tests = after, 0
                start = time.process_time()
                render(scene, workers=1)
                cpu[name].append(time.process_time() - start)
                if name == "numpy":
                    tests = loose._numpy_tests
    finally:
        loose.COMPILED_AFTER = saved_before
    numpy_cpu, loops_cpu = (statistics.median(cpu[name]) for name in ("numpy", "loops"))
    saved = (numpy_cpu - loops_cpu) / tests
    return (f"showroom {width}x{height}, one thread, medians of {repeats}\n\n" + markdown_table(
        ["turn CPU s (fresh process)", "ray-shape tests", "numpy CPU s", "loops CPU s",
         "saved a test ns", "tests to pay the turn"],
        [[turn, tests, numpy_cpu, loops_cpu, saved * 1e9, turn / saved]]))


def table(rows) -> str:
    headers = ["size", "aa", "symbolic render s", "povray trace s", "render / povray",
               "evaluate s", "render / evaluate", "peak MiB", "nonzeros", "monomials"]
    return markdown_table(headers, [
        [f"{r['width']}x{r['height']}", r["aa"], r["symbolic_s"],
         float("nan") if r["povray_trace_s"] is None else r["povray_trace_s"],
         float("nan") if r["render_over_povray"] is None else r["render_over_povray"],
         r["evaluate_s"], r["render_over_evaluate"], r["peak_mib"], r["nnz"], r["monomials"]]
        for r in rows])


def verdict(rows) -> list[str]:
    """The issue's three targets, checked on the measured rows."""
    lines = []
    for r in rows:
        size = f"{r['width']}x{r['height']} aa={r['aa']}"
        if (r["width"], r["height"], r["aa"]) == (1920, 1080, 1):
            ok = r["render_over_povray"] <= 10
            lines.append(f"{'PASS' if ok else 'FAIL'} render within 10x of povray's trace at {size}: "
                         f"{r['render_over_povray']:.1f}x")
        ok = r["render_over_evaluate"] >= 50
        lines.append(f"{'PASS' if ok else 'FAIL'} evaluate >= 50x faster than render at {size}: "
                     f"{r['render_over_evaluate']:.0f}x")
        if (r["width"], r["height"], r["aa"]) == (1920, 1080, 2):
            ok = r["peak_mib"] < 2 * GIB
            lines.append(f"{'PASS' if ok else 'FAIL'} peak memory < 2 GiB at {size}: "
                         f"{r['peak_mib']:.0f} MiB")
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="320x240 only, one repeat")
    parser.add_argument("--repeats", type=int, default=None)
    parser.add_argument("--workers", type=int, default=None,
                        help="threads for the symbolic render (default: one per CPU, as povray)")
    parser.add_argument("--tiles", action="store_true",
                        help="compare threads and batch sizes on the examples at 640x480")
    parser.add_argument("--patterns", action="store_true",
                        help="granite + turbulence against plain pigments at 640x480")
    parser.add_argument("--against", metavar="REV",
                        help="the showroom here against commit REV at 640x480")
    parser.add_argument("--loose", action="store_true",
                        help="the compiled loose-shape loops' turn: its cost and what it saves")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    parser.add_argument("--json", type=Path, help="also write the figures to this file")
    args = parser.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(json.loads(args.worker))))
        return 0
    repeats = args.repeats or (1 if args.quick else 3)
    info = machine_info()
    if args.tiles:
        print(f"machine: {machine_markdown(info)}", flush=True)
        print(tiles_table(max(repeats, 5)))
        return 0
    if args.against:
        print(f"machine: {machine_markdown(info)}", flush=True)
        print(against_table(args.against, max(repeats, 5)))
        return 0
    if args.loose:
        print(f"machine: {machine_markdown(info)}", flush=True)
        print(loose_table(max(repeats, 5)))
        return 0
    if args.patterns:
        print(f"machine: {machine_markdown(info)}", flush=True)
        text, lines = patterns_table(repeats)
        print(text + "\n" + "\n".join(lines))
        return 0 if lines[0].startswith("PASS") else 1
    print(f"scene: {SCENE.relative_to(ROOT)}\nmachine: {machine_markdown(info)}", flush=True)
    print(f"symbolic render workers: {args.workers}", flush=True)
    rows = measure(QUICK if args.quick else FULL, repeats, args.workers)
    print(table(rows))
    lines = verdict(rows)
    print("\n".join(lines))
    if args.json:
        args.json.write_text(json.dumps({"machine": info, "rows": rows, "verdict": lines}, indent=2))
    return 0 if all(line.startswith("PASS") for line in lines) else 1


if __name__ == "__main__":
    sys.exit(main())
