"""Quality and speed of ddrc against the alternatives, on every example and device.

Methods (one row each):

- ``projection``: per-pixel gamut mapping of the rendered picture (each pixel
  to its nearest in-gamut colour, ``device.project``): the smallest change per
  pixel, but no scene renders it (reflections no longer match their objects).
- ``clip colours``: each declared, unlocked colour projected into the gamut on
  its own, then rendered: cheap, but sums of lights and highlights stay out.
- ``paper (moving)`` / ``paper (fixed)``: Glassner et al. 1995 (``solver.fit``
  with ``method="paper"``).  The moving target, the paper's method that the
  checks judge, converges linearly, so it runs until it stops on its own or
  reaches ``PAPER_MAX_ITER`` iterations: stopping it at ddrc's cap would
  judge a half-done answer.  The fixed target stops within 37 iterations
  (a negligible step) or does not settle (highlight/printer), so ddrc's cap
  shows it.
- ``ddrc``: ddrc's default (``solver.fit`` with ``method="ddr"``).
- ``paper, finished``: where the paper's method stalls out of gamut, ddrc's
  method started from the paper's answer (``fit(start=...)``), picture change
  still measured from the original: the nearest in-gamut answer to the
  paper's, so that its picture change can be compared with ddrc's.
- ``ddrc --least-change``: ddrc's reweighted rounds, which minimise the mean
  of the true ``ΔE00^1.5`` instead of the quadratic model's mean square and
  spend the tolerance like the paper (``solver.ddr.LEAST_CHANGE_POWER`` and
  ``LEAST_CHANGE_ALLOWANCE``); judged like the default, on its own lines.
- ``finite differences``: Gauss-Newton over povray renders
  (``bench.finite_difference``), what a user without pixel expressions does.

Every result picture is judged the same way: its device colours from ddrc's
PixelExpressions at the method's colours (the projection: the projected
pixels), gamut error (``device.delta_e``: max, mean, fraction over the
tolerance), picture change from the original (unclipped) picture (CIEDE2000
mean and p95), semantic integrity (``bench.integrity``: residual of the best
scene fit; for the methods that change colours, also the hue drift of the
lights, ``bench.common.light_hue_drift``), and the wall time a user
waits (median of ``repeats`` runs; ddrc's, wherever finite differences run,
the median of whole ddrc runs interleaved with theirs, so that the speed
ratio is measured under one load).

    python -m bench.alternatives --width 640 --height 480 --repeats 3
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bench.common import (RESULTS, column_values, de_summary, example_paths, light_hue_drift,
                          machine_info, machine_markdown, markdown_table, picture_change, pyplot,
                          save_figure, timed)
import ddrc
from ddrc.pipeline import written_precision
from solver.ddr import LEAST_CHANGE_ALLOWANCE, LEAST_CHANGE_POWER

DEVICES = ("srgb", "printer")
FD = "finite differences"
FINISHED = "paper, finished"
LEAST = "ddrc --least-change"
FIT_METHODS = {"paper (moving)": ("paper", "moving"), "paper (fixed)": ("paper", "fixed"),
               "ddrc": ("ddr", "moving"), LEAST: ("ddr", "moving")}
#: The fit options of the ddrc rows besides the default's (as ``ddrc --least-change`` sets them).
DDRC_OPTIONS = {LEAST: {"change_power": LEAST_CHANGE_POWER, "allowance": LEAST_CHANGE_ALLOWANCE}}
#: The paper's moving target converges linearly (59-1873 iterations on these scenes
#: at 640x480): it runs until it stops or reaches this.
PAPER_MAX_ITER = 2000
#: A fit that takes this many seconds is timed once (the paper's longest take 6-20 s):
#: the noise of so long a run is a few percent, and the whole benchmark must fit in 20
#: minutes.  Finite differences, one side of the judged ratio, are timed every time.
LONG_RUN = 5.0
#: Whole ddrc runs (parse, render, fit, rewrite) timed after each finite-difference run;
#: their median is ddrc's wall time wherever finite differences run (``ddrc
#: --least-change``'s runs take longer: one after each).
DDRC_RUNS_BESIDE_FD = {"ddrc": 2, LEAST: 1}
#: Short names of the methods for ``--methods``.
METHOD_KEYS = {"projection": "projection", "clip": "clip colours", "paper-moving": "paper (moving)",
               "paper-fixed": "paper (fixed)", "ddrc": "ddrc", "paper-finished": FINISHED,
               "least": LEAST, "fd": FD}
#: A method's colour in every plot (matplotlib's default cycle, in the order above).
METHOD_COLOURS = {method: f"C{i}" for i, method in enumerate(METHOD_KEYS.values())}


@dataclass
class Outcome:
    """One method's answer on one case, before it is judged."""

    method: str
    status: str
    seconds: float  # median wall time a user waits for it
    runs: list[float]
    picture: np.ndarray | None  # (N, 3) device space; None when the method could not run
    history: list[tuple[float, float]] = field(default_factory=list)  # (wall s, max ΔE00)
    iterations: int | None = None
    note: str = ""
    colors: dict | None = None  # the method's colours {name: rgb}, if it changes colours


def run_case(path: Path, device_name: str, width: int, height: int, *, repeats: int,
             slow_repeats: int, fd_max_iter: int, max_iter: int, tolerance: float,
             with_fd: bool, fd_batch: bool = True, methods=None,
             paper_max_iter: int = PAPER_MAX_ITER) -> dict:
    """Every method (or those named in ``methods``) on one scene and device; the
    judged rows and the plot data.  ``paper_max_iter`` caps the paper's moving
    target, ``max_iter`` the other fits.  ``fd_batch=False``: finite differences
    with one povray process per render."""
    import ddrlang
    from renderer import render
    from solver import fit
    from solver.devices import get as get_device

    from bench.integrity import SceneFit

    text = path.read_text(encoding="utf-8")
    device = get_device(device_name)

    def parse():
        return ddrlang.parse(text, filename=str(path), width=width, height=height)

    def fit_and_write(scene, expressions, **fit_options):
        """A fit as the ddrc command makes it, then the rewrite of the scene text (timed
        with it); returns the fit's result."""
        result = fit(expressions, device, tolerance=tolerance, precision=precision,
                     **fit_options)
        ddrlang.rewrite(text, scene, dict(result.colors))
        return result

    parsed = timed(parse, repeats)
    scene = parsed.result
    rendered = timed(lambda: render(scene, width, height), repeats)
    expressions = rendered.result
    ws = scene.working_space
    precision = written_precision()
    front = parsed.median + rendered.median  # what every method on ddrc's renderer waits first
    original = device.to_device(expressions.evaluate_flat(), ws)
    outcomes: list[Outcome] = []

    def picture_at(values):
        return device.to_device(expressions.evaluate_flat(values), ws)

    # (1) per-pixel projection of the rendered picture
    def wanted(label):
        return methods is None or label in methods

    def single_shot(label, picture_fn, note=""):
        """A method without iterations: its picture, and whether it is in gamut."""
        if not wanted(label):
            return
        t = timed(picture_fn, repeats)
        worst = float(device.delta_e(t.result).max(initial=0.0))
        outcomes.append(Outcome(label, "in gamut" if worst <= tolerance else "out of gamut",
                                front + t.median, t.runs, t.result, [(front + t.median, worst)], note=note))

    single_shot("projection", lambda: device.project(device.to_device(expressions.evaluate_flat(), ws)),
                note="not a rendering of any scene")

    # (2) each declared colour projected into the gamut on its own
    def clip_colours():
        Md, b = device.affine(ws)
        values = np.array(expressions.values, copy=True)
        for s, symbol in enumerate(expressions.symbols):
            if symbol.variable:
                inside = device.project(device.to_device(values[s][None, :], ws))[0]
                values[s] = np.clip(np.linalg.solve(Md, inside - b), symbol.lower, symbol.upper)
        return picture_at(precision.round(values, expressions.symbols))

    single_shot("clip colours", clip_colours)

    # (3), (4) the paper's method and ddrc's, as the ddrc command runs them
    def run_fit(label, method, target, runs, before=front, start=None):
        """One fitting method's outcome, timed from ``before`` (seconds already waited)."""
        def solve():
            return fit_and_write(scene, expressions, method=method, target=target,
                                 start=start, **DDRC_OPTIONS.get(label, {}),
                                 max_iter=paper_max_iter if label == "paper (moving)" else max_iter)
        try:
            t = timed(solve, runs, enough=LONG_RUN)
        except Exception as err:  # a method that fails is reported, not fatal to the benchmark
            outcomes.append(Outcome(label, f"error: {type(err).__name__}: {err}", float("nan"), [], None))
            return None
        result = t.result
        outcomes.append(Outcome(label, str(result.status), before + t.median, t.runs, picture_at(result.values),
                                [(before + r.seconds, r.max_de) for r in result.history],
                                iterations=result.iterations, colors=dict(result.colors)))
        return result

    fitted = {label: run_fit(label, method, target, repeats if label == "ddrc" else slow_repeats)
              for label, (method, target) in FIT_METHODS.items() if wanted(label)}
    # the paper's answer finished into the gamut by ddrc's method, where the paper stalled
    paper = fitted.get("paper (moving)")
    if wanted(FINISHED) and paper is not None and not paper.success:
        paper_seconds = next(o.seconds for o in outcomes if o.method == "paper (moving)")
        run_fit(FINISHED, "ddr", "moving", slow_repeats, before=paper_seconds, start=paper.colors)

    # (5) finite differences over povray renders
    if with_fd and wanted(FD):
        from bench.finite_difference import fit_finite_difference

        def ddrc_command(label):
            """What the ddrc command does after start-up: parse, render, fit, rewrite."""
            ddrc.compile(text, filename=str(path), device=device_name, width=width,
                         height=height, tolerance=tolerance, max_iter=max_iter,
                         least_change=label == LEAST, picture_change=False)

        try:
            # ddrc's whole runs interleave with the finite differences' runs, so that the
            # ratio compares the two under the same load (the machine's speed drifts)
            ddrcs = [o for o in outcomes if o.method in DDRC_RUNS_BESIDE_FD]
            fd_runs, beside = [], {o.method: [] for o in ddrcs}
            for _ in range(max(1, slow_repeats)):
                t = timed(lambda: fit_finite_difference(text, str(path), device, width, height,
                                                        tolerance=tolerance, max_iter=fd_max_iter,
                                                        batch=fd_batch))
                fd_runs += t.runs
                for o in ddrcs:
                    beside[o.method] += timed(lambda: ddrc_command(o.method),
                                              DDRC_RUNS_BESIDE_FD[o.method]).runs
            r = t.result
            for o in ddrcs:
                o.seconds, o.runs = float(np.median(beside[o.method])), beside[o.method]
            outcomes.append(Outcome(FD, r.status, float(np.median(fd_runs)), fd_runs,
                                    picture_at(column_values(expressions, r.colors)),
                                    [(h.seconds, h.max_de) for h in r.history], iterations=r.iterations,
                                    colors=dict(r.colors),
                                    note=f"{r.renders} povray frames in {r.povray_calls} calls"
                                         + ("" if fd_batch else " (one process per render)")))
        except Exception as err:  # povray missing or failing: say so in the table
            outcomes.append(Outcome(FD, f"not measured: {type(err).__name__}: {err}".splitlines()[0],
                                    float("nan"), [], None))

    integrity = SceneFit(expressions, device)
    rows = []
    for o in outcomes:
        row = {"scene": path.stem, "device": device_name, "method": o.method, "status": o.status,
               "iterations": o.iterations, "seconds": o.seconds, "runs": o.runs, "note": o.note}
        if o.picture is not None:
            gamut = de_summary(device.delta_e(o.picture), tolerance)
            change = picture_change(device, original, o.picture)
            fit_back = integrity.residual(o.picture)
            row.update({"max_de": gamut["max"], "mean_de": gamut["mean"],
                        "fraction_out": gamut["fraction_out"],
                        "change_mean": change["mean"], "change_p95": change["p95"],
                        "integrity_rms": fit_back.rms, "integrity_de_mean": fit_back.de_mean,
                        "integrity_de_p95": fit_back.de_p95})
        if o.colors is not None:
            row["light_hue"], row["light_hue_of"] = light_hue_drift(scene, o.colors)
        rows.append(row)
    initial = de_summary(device.delta_e(original), tolerance)
    return {"scene": path.stem, "device": device_name, "width": width, "height": height,
            "parse_seconds": parsed.median, "render_seconds": rendered.median,
            "initial": initial, "rows": rows,
            "histories": {o.method: o.history for o in outcomes}}


def run(*, width: int, height: int, repeats: int, slow_repeats: int, fd_max_iter: int = 10,
        max_iter: int = 50, tolerance: float = 0.5, scenes: list[str] | None = None,
        devices=DEVICES, with_fd: bool = True, fd_batch: bool = True, methods=None,
        paper_max_iter: int = PAPER_MAX_ITER, progress=print) -> list[dict]:
    cases = []
    for path in example_paths():
        if scenes and path.stem not in scenes:
            continue
        for device_name in devices:
            start = time.perf_counter()
            try:
                case = run_case(path, device_name, width, height, repeats=repeats,
                                slow_repeats=slow_repeats, fd_max_iter=fd_max_iter, max_iter=max_iter,
                                tolerance=tolerance, with_fd=with_fd, fd_batch=fd_batch,
                                methods=methods, paper_max_iter=paper_max_iter)
            except Exception as err:  # a stage of ddrc that fails: the case is reported as not measured
                case = {"scene": path.stem, "device": device_name, "width": width, "height": height,
                        "error": f"{type(err).__name__}: {err}".splitlines()[0], "rows": [],
                        "histories": {}}
            progress(f"  {path.stem:<12} {device_name:<8} {time.perf_counter() - start:6.1f} s"
                     + (f"  NOT MEASURED: {case['error']}" if "error" in case else ""))
            cases.append(case)
    return cases


# --- reports ---------------------------------------------------------------------

QUALITY_HEADERS = ["scene", "device", "method", "status", "iter", "max ΔE00", "% out",
                   "change mean", "change p95", "integrity RMS", "integrity ΔE00 mean", "wall s"]


def quality_table(cases: list[dict]) -> str:
    rows = []
    for case in cases:
        for r in case["rows"]:
            rows.append([r["scene"], r["device"], r["method"], r["status"],
                         "–" if r["iterations"] is None else r["iterations"],
                         r.get("max_de", float("nan")), 100 * r.get("fraction_out", float("nan")),
                         r.get("change_mean", float("nan")), r.get("change_p95", float("nan")),
                         r.get("integrity_rms", float("nan")), r.get("integrity_de_mean", float("nan")),
                         r["seconds"]])
    return markdown_table(QUALITY_HEADERS, rows)


def _row(case, method):
    return next((r for r in case["rows"] if r["method"] == method), None)


def comparison_table(cases: list[dict]) -> str:
    """ddrc against finite differences (time ratio) and the paper (picture change)."""
    def status(row):
        return f"{row['status']} ({row['iterations']})" if row else "not run"

    def change(row):
        if row is None or "change_mean" not in row:
            return "–"
        return f"{row['change_mean']:.3g} / {row['change_p95']:.3g}"

    def hue(row):
        return "–" if row is None or "light_hue" not in row else f"{row['light_hue']:.2g}"

    rows = []
    for case in cases:
        ddr, fd, paper = _row(case, "ddrc"), _row(case, FD), _row(case, "paper (moving)")
        finished, least = _row(case, FINISHED), _row(case, LEAST)
        if ddr is None:
            continue
        rows.append([case["scene"], case["device"], case["initial"]["max"], status(ddr), ddr["seconds"],
                     status(fd) + (f", {fd['note'].split(' in ')[0]}" if fd and fd["note"] else ""),
                     fd["seconds"] if fd else float("nan"), speed_ratio(fd, ddr), change(ddr),
                     change(paper) + (f" ({status(paper)})" if paper else ""),
                     change(finished) + (f" ({finished['status']})" if finished else ""),
                     change(least) + (f" ({status(least)})" if least else ""),
                     least["seconds"] if least else float("nan"), speed_ratio(fd, least),
                     " / ".join(hue(row) for row in (ddr, paper, least))])
    return markdown_table(["scene", "device", "max ΔE00 before", "ddrc (iter)", "ddrc s",
                           "finite diff. (iter, frames)", "finite diff. s", "FD / ddrc",
                           "ddrc change mean / p95", "paper change mean / p95",
                           "paper, finished: change mean / p95",
                           f"{LEAST}: change mean / p95 (iter)", f"{LEAST} s", f"FD / {LEAST}",
                           f"light hue ΔE00 ddrc / paper / {LEAST}"], rows)


def speed_ratio(fd: dict | None, row: dict | None) -> float:
    """Finite differences' wall time over ``row``'s, or nan where either is missing."""
    return fd["seconds"] / row["seconds"] if fd and row and row["seconds"] > 0 else float("nan")


def _moves_more(row: dict, paper: dict) -> list[str]:
    """The picture-change measures on which ``row`` moves the picture more than ``paper``."""
    return [k for k in ("change_mean", "change_p95") if row[k] > paper[k] + 1e-9]


def verdicts(cases: list[dict], required_ratio: float = 20.0, tolerance: float = 0.5) -> list[str]:
    """The claims of issue 7, checked on these cases: one line each, PASS or FAIL,
    for ddrc's default, then the same checks of ``ddrc --least-change`` (marked so).

    The speed claim is about fitting, so it is checked on the scenes that start
    out of gamut; for a scene already in gamut both sides only render once and the
    ratio is stated, not judged.
    """
    lines = []
    for case in cases:
        ddr, paper = _row(case, "ddrc"), _row(case, "paper (moving)")
        name = f"{case['scene']} on {case['device']}"
        if "error" in case:
            lines.append(f"FAIL {name}: not measured ({case['error']})")
            continue
        if ddr is None or "max_de" not in ddr:
            lines.append(f"FAIL {name}: ddrc did not run ({ddr['status'] if ddr else 'missing'})")
            continue
        lines += _judged(case, name, "ddrc", ddr, required_ratio, tolerance)
        finished = _row(case, FINISHED)
        if finished is not None and "change_mean" in finished:
            lines.append(f"---- {name}: the paper's answer finished into the gamut by ddrc's method "
                         f"({finished['status']}, max ΔE00 {finished['max_de']:.3g}): picture change "
                         f"{finished['change_mean']:.3g}/{finished['change_p95']:.3g} (mean/p95; "
                         f"ddrc {ddr['change_mean']:.3g}/{ddr['change_p95']:.3g}; not judged)")
    for case in cases:
        least = _row(case, LEAST)
        if "error" not in case and least is not None and "max_de" in least:
            lines += _judged(case, f"{case['scene']} on {case['device']} ({LEAST})", LEAST, least,
                             required_ratio, tolerance)
    return lines


def _judged(case: dict, name: str, label: str, row: dict, required_ratio: float,
            tolerance: float) -> list[str]:
    """The three checks of one ddrc row (``label``): the tolerance where finite
    differences reach it, the speed ratio, the picture change against the paper's."""
    fd, paper = _row(case, FD), _row(case, "paper (moving)")
    lines = []
    if fd is not None and fd["status"] == "converged":
        ratio = speed_ratio(fd, row)
        lines.append(f"{'PASS' if row['status'] == 'converged' else 'FAIL'} {name}: "
                     f"finite differences converged, {label} {row['status']}")
        if case["initial"]["max"] <= tolerance:
            lines.append(f"---- {name}: already in gamut, one render each: finite differences / "
                         f"{label} = {ratio:.1f}x (not judged)")
        else:
            lines.append(f"{'PASS' if ratio >= required_ratio else 'FAIL'} {name}: finite differences "
                         f"/ {label} wall time = {ratio:.1f}x (want >= {required_ratio:g}x)")
    if paper is not None and "change_mean" in paper:
        worse = _moves_more(row, paper)
        lines.append(f"{'FAIL' if worse else 'PASS'} {name}: picture change {label} "
                     f"{row['change_mean']:.3g}/{row['change_p95']:.3g} vs paper "
                     f"{paper['change_mean']:.3g}/{paper['change_p95']:.3g} (mean/p95; paper "
                     f"{paper['status']} after {paper['iterations']} iterations"
                     + (f", max ΔE00 {paper['max_de']:.3g} left" if paper["status"] != "converged"
                        else "")
                     + (f"; light hue drift {label} {row['light_hue']:.2g}, paper "
                        f"{paper['light_hue']:.2g} ΔE00" if worse and "light_hue" in paper else "")
                     + ")")
    return lines


def ratio_summary(cases: list[dict], required_ratio: float = 20.0, tolerance: float = 0.5,
                  label: str = "ddrc") -> str:
    """One line: finite differences / ``label`` wall time over the cases that start out of
    gamut."""
    ratios = []
    for case in cases:
        row, fd = _row(case, label), _row(case, FD)
        if (row and fd and "error" not in case and case["initial"]["max"] > tolerance
                and fd["status"] == "converged" and row["seconds"] > 0):
            ratios.append(speed_ratio(fd, row))
    if not ratios:
        return (f"finite differences / {label}: no case to compare (finite differences not run "
                "or never converged)")
    return (f"finite differences / {label} wall time over the {len(ratios)} cases that start out "
            f"of gamut and where finite differences converge: min {min(ratios):.1f}x, median "
            f"{float(np.median(ratios)):.1f}x, max {max(ratios):.1f}x; "
            f"{sum(r >= required_ratio for r in ratios)} of {len(ratios)} at least {required_ratio:g}x")


def plot_cases(cases: list[dict], directory: Path) -> list[Path]:
    """One figure per scene: every method's max ΔE00 over wall time, one panel per device."""
    plt = pyplot()
    from matplotlib.ticker import NullFormatter

    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for scene in dict.fromkeys(c["scene"] for c in cases):
        mine = [c for c in cases if c["scene"] == scene]
        fig, axes = plt.subplots(1, len(mine), figsize=(4.6 * len(mine), 3.4), dpi=90, squeeze=False)
        for ax, case in zip(axes[0], mine):
            for method, history in case["histories"].items():
                if not history:
                    continue
                t = [h[0] for h in history]
                e = [max(h[1], 1e-2) for h in history]
                style = "o" if len(history) == 1 else ".-"
                ax.loglog(t, e, style, label=method, color=METHOD_COLOURS.get(method))
            ax.axhline(0.5, color="grey", lw=0.8, ls=":", label="tolerance")
            ax.xaxis.set_minor_formatter(NullFormatter())  # labelled minor ticks overlap on a short span
            ax.set_title(f"{scene} on {case['device']} ({case['width']}x{case['height']})", fontsize=9)
            ax.set_xlabel("wall time (s)")
            ax.set_ylabel("max ΔE00 to the gamut (floor 0.01)")
        # one legend for the figure: a method may run on one device only
        legend = {}
        for ax in axes[0]:
            legend.update(zip(*reversed(ax.get_legend_handles_labels())))
        axes[0][0].legend(list(legend.values()), list(legend), fontsize=7)
        paths.append(save_figure(fig, directory / f"error_vs_time_{scene}.png"))
    return paths


def report_markdown(cases: list[dict], command: str, info: dict, repeats: int, slow_repeats: int,
                    fd_max_iter: int = 10) -> str:
    width, height = cases[0]["width"], cases[0]["height"]
    missing = [f"Not measured: {c['scene']} on {c['device']}: {c['error']}" for c in cases if "error" in c]
    return "\n\n".join([
        f"## Quality against the alternatives ({width}x{height})",
        f"Command: `{command}`  \nMachine: {machine_markdown(info)}  \n"
        f"Wall times: median of {repeats} run(s) for parse, render, projection, colour clipping "
        f"and ddrc; {slow_repeats} run(s) for the paper's method (one where a run takes "
        f"{LONG_RUN:g} s or more) and finite differences (finite "
        f"differences at most {fd_max_iter} iterations); where finite differences run, ddrc's "
        f"is the median of {DDRC_RUNS_BESIDE_FD['ddrc'] * max(1, slow_repeats)} whole runs (parse, "
        f"render, fit, rewrite) interleaved with theirs, and {LEAST}'s of "
        f"{DDRC_RUNS_BESIDE_FD[LEAST] * max(1, slow_repeats)}.",
        "### ddrc against finite differences and the paper", comparison_table(cases), *missing,
        ratio_summary(cases), ratio_summary(cases, label=LEAST),
        "### Checks", "\n".join(f"- {line}" for line in verdicts(cases)),
        "### Every method", quality_table(cases)])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--slow-repeats", type=int, default=1,
                   help="runs of the paper's method and of finite differences (default 1)")
    p.add_argument("--fd-max-iter", type=int, default=10)
    p.add_argument("--max-iter", type=int, default=50, help="the other fits' iteration cap (default 50)")
    p.add_argument("--paper-max-iter", type=int, default=PAPER_MAX_ITER,
                   help=f"the paper's moving target's iteration cap (default {PAPER_MAX_ITER})")
    p.add_argument("--scenes", nargs="*", help="example names (default: all)")
    p.add_argument("--devices", nargs="*", default=list(DEVICES))
    p.add_argument("--no-fd", action="store_true", help="leave out the povray finite differences")
    p.add_argument("--fd-unbatched", action="store_true",
                   help="finite differences with one povray process per render (default: batched frames)")
    p.add_argument("--methods", nargs="*", choices=list(METHOD_KEYS),
                   help="run only these methods (default: all)")
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args(argv)
    info = machine_info()
    cases = run(width=args.width, height=args.height, repeats=args.repeats, slow_repeats=args.slow_repeats,
                fd_max_iter=args.fd_max_iter, max_iter=args.max_iter,
                paper_max_iter=args.paper_max_iter, scenes=args.scenes,
                devices=args.devices, with_fd=not args.no_fd, fd_batch=not args.fd_unbatched,
                methods=None if args.methods is None else {METHOD_KEYS[k] for k in args.methods})
    args.out.mkdir(parents=True, exist_ok=True)
    plot_cases(cases, args.out)
    command = "python -m bench.alternatives " + " ".join(sys.argv[1:] if argv is None else argv)
    text = report_markdown(cases, command.strip(), info, args.repeats, args.slow_repeats, args.fd_max_iter)
    (args.out / "alternatives.md").write_text(text + "\n")
    (args.out / "alternatives.json").write_text(json.dumps({"machine": info, "cases": cases}, indent=1,
                                                           default=float))
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
