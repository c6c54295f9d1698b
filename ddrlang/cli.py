"""The ``ddrc`` command: scene in, fixed scene out.

    ddrc scene.ddr --device printer -o fixed.ddr

Exit codes: 0 the output is written and in gamut (or, with ``--check``, the
scene already is); 1 a best effort is written that is not within tolerance (or
``--check`` found pixels out of gamut); 2 bad input or usage, nothing written;
3 an internal error (a bug in ddrc), nothing written.

This module orchestrates every stage (parse, render, fit, rewrite), so unlike
the rest of ``ddrlang`` it reaches forward into ``renderer`` and ``solver``;
it imports them only when a command needs them, so that a bad scene or
``--list-devices`` answers at once.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from ddrlang.errors import DdrError, DdrUsageError

EXIT_OK, EXIT_BEST_EFFORT, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 1, 2, 3
# The solver's own tuples (solver.fit.METHODS, TARGETS), repeated so that --help and
# a bad scene need no solver import; tests/test_cli.py keeps them equal.
METHODS = ("ddr", "paper", "penalty")
TARGETS = ("moving", "fixed")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="ddrc",
        description="Device-Directed Rendering: change a scene's colours so that its "
                    "rendered picture fits a device's gamut.",
        epilog="exit codes: 0 written and in gamut; 1 written best effort, not within "
               "tolerance; 2 bad input or usage (nothing written); 3 internal error")
    p.add_argument("scene", nargs="?", help="input .ddr scene (POV-Ray 3.7 subset)")
    p.add_argument("-o", "--output", help="where to write the fixed scene")
    p.add_argument("--device", default=Options.device, help="target device (see --list-devices; default %(default)s)")
    p.add_argument("--no-bpc", action="store_true",
                   help="printers: turn black point compensation off")
    p.add_argument("--width", type=int, default=Options.width, help="image width (default %(default)s)")
    p.add_argument("--height", type=int, default=Options.height, help="image height (default %(default)s)")
    p.add_argument("--aa", type=int, default=Options.aa, help="N x N supersampling per pixel (default %(default)s)")
    p.add_argument("--tolerance", type=float, default=Options.tolerance,
                   help="largest CIEDE2000 distance to the gamut that counts as in gamut (default %(default)s)")
    p.add_argument("--method", choices=METHODS, default=Options.method,
                   help="ddr (default), paper (Glassner et al. 1995) or penalty (penalty continuation)")
    p.add_argument("--target", choices=TARGETS, default=Options.target,
                   help="paper method: moving (default) or fixed target")
    p.add_argument("--max-iter", type=int, default=Options.max_iter, help="iteration limit (default %(default)s)")
    p.add_argument("--allowance", type=float, default=None, metavar="F",
                   help="ddr method: let pixels stay up to F x tolerance outside the gamut, so "
                        "the picture moves less (0 <= F < 0.9; default 0: every pixel inside, "
                        "0.8 with --least-change)")
    p.add_argument("--least-change", action="store_true",
                   help="ddr method: minimise the mean of the true CIEDE2000^1.5 from the "
                        "original picture by reweighted rounds, rather than the mean square of "
                        "its quadratic model, and spend the tolerance (--allowance 0.8 unless "
                        "given): the picture moves less, the fit takes longer")
    p.add_argument("--report", metavar="FILE.json", help="write a JSON report")
    p.add_argument("--images", metavar="DIR",
                   help="write before/after/clipped pictures (EXR and PNG) and the error plot")
    p.add_argument("--check", action="store_true",
                   help="only report whether the scene is already in gamut (exit 0 yes, 1 no)")
    p.add_argument("--list-devices", action="store_true", help="list the devices and exit")
    p.add_argument("-q", "--quiet", action="store_true", help="print errors only")
    return p


@dataclass
class Options:
    """The run's settings, as the command line gave them."""

    device: str = "srgb"
    bpc: bool = True
    width: int = 320
    height: int = 240
    aa: int = 1
    tolerance: float = 0.5
    method: str = "ddr"
    target: str = "moving"
    max_iter: int = 50
    allowance: float = 0.0  # the ddr method's (solver/ddr.py); 0: every pixel inside
    least_change: bool = False  # the ddr method's reweighted rounds (solver/ddr.py)


@dataclass
class Outcome:
    """What one compilation produced."""

    text: str  # the rewritten scene
    status: str
    report: dict  # the JSON report (see ``report_dict``)
    images: dict = field(default_factory=dict)  # name -> (H, W, 3) working-space image


class Progress:
    """Progress lines on stderr; a bar redrawn in place when stderr is a terminal."""

    def __init__(self, quiet: bool):
        self.quiet = quiet
        self.tty = sys.stderr.isatty()
        self.start = time.perf_counter()

    def say(self, text: str) -> None:
        if not self.quiet:
            print(text, file=sys.stderr, flush=True)

    def bar(self, label: str, done: int, total: int) -> None:
        if self.quiet or not self.tty or total <= 0:
            return
        width = 30
        filled = int(width * done / total)
        end = "\n" if done >= total else ""
        print(f"\r{label} [{'#' * filled}{'.' * (width - filled)}] {100 * done // total:3d}%",
              end=end, file=sys.stderr, flush=True)

    def elapsed(self) -> float:
        return time.perf_counter() - self.start


def compile_scene(text: str, filename: str, options: Options, progress: Progress | None = None,
                  want_images: bool = False, picture_change: bool = True) -> Outcome:
    """Parse, render, fit and rewrite one scene.  Raises DdrError on bad input.
    ``picture_change``: the report's history gives each iteration's picture change
    (measured for it; the run's printed summary does not need it)."""
    progress = progress or Progress(quiet=True)
    scene, device, expressions = parse_and_render(text, filename, options, progress)

    import ddrlang
    from ddrlang.rewrite import quantizer
    from solver import fit

    quantize = quantizer([scene.symbols[int(sid)] for sid in expressions.symbol_ids])

    def on_iteration(record):
        progress.say(f"iter {record.iteration:3d}  {record.seconds:6.2f} s  max ΔE00 {record.max_de:7.3f}  "
                     f"mean {record.mean_de:6.3f}  out {100 * record.fraction_out:5.1f}%")

    method_options = {"allowance": options.allowance} if options.allowance else {}
    if options.least_change:
        from solver.ddr import LEAST_CHANGE_POWER

        method_options["change_power"] = LEAST_CHANGE_POWER
    result = fit(expressions, scene, device, method=options.method, target=options.target,
                 tolerance=options.tolerance, max_iter=options.max_iter, quantize=quantize,
                 callback=on_iteration, **method_options)
    new_text = ddrlang.rewrite(text, scene, dict(result.colors))
    report = report_dict(scene, expressions, device, options, result, filename, picture_change)
    images = {}
    if want_images:
        images = {"before": expressions.evaluate(), "after": expressions.evaluate(result.values)}
    return Outcome(text=new_text, status=result.status, report=report, images=images)


def parse_and_render(text: str, filename: str, options: Options, progress: Progress):
    """(scene, device, expressions).  The scene is parsed before the device, the
    renderer and the solver are loaded, so that a bad scene is reported at once."""
    import ddrlang

    t0 = time.perf_counter()
    scene = ddrlang.parse(text, filename=filename, width=options.width, height=options.height)
    parse_seconds = time.perf_counter() - t0
    device = _device(options)
    for warning in scene.warnings:
        progress.say(warning)
    progress.say(f"parse     {parse_seconds:6.2f} s  {len(scene.objects)} objects, "
                 f"{len(scene.colors)} colour variables")

    from renderer import render

    t0 = time.perf_counter()
    expressions = render(scene, options.width, options.height, aa=options.aa,
                         progress=lambda done, total: progress.bar("render   ", done, total))
    progress.say(f"render    {time.perf_counter() - t0:6.2f} s  {options.width}x{options.height}, "
                 f"{len(expressions.monomials)} monomials, aa {options.aa}")
    return scene, device, expressions


def _device(options: Options):
    from solver.devices import get as get_device

    try:
        return get_device(options.device, bpc=options.bpc)
    except KeyError:
        from solver.devices import list_devices

        names = ", ".join(name for name, _ in list_devices())
        raise DdrUsageError(f"unknown device '{options.device}' (devices: {names})", "ddrc")


def color_change(device, working_space: str, before, after) -> float:
    """CIEDE2000 between two colours seen as pixels on ``device``."""
    import numpy as np

    from solver.colorimetry import delta_E_2000

    lab = device.to_lab(device.to_device(np.array([before, after], dtype=float), working_space))
    return float(delta_E_2000(lab[0], lab[1]))


def report_dict(scene, expressions, device, options: Options, result, filename: str,
                picture_change: bool = True) -> dict:
    """The JSON report: everything but timings is deterministic.  ``picture_change``:
    whether the history gives each iteration's picture change."""
    reaching = {scene.symbols[int(sid)].name for sid in expressions.symbol_ids}
    colors = {}
    for name, symbol in sorted(scene.colors.items()):
        if name not in result.colors:
            continue
        before = [float(c) for c in symbol.value]
        after = [float(c) for c in result.colors[name]]
        colors[name] = {"before": before, "after": after,
                        "delta_e": round(color_change(device, scene.working_space, before, after), 4)}
    history = [{"iteration": r.iteration, "seconds": r.seconds, "max_de": r.max_de,
                "mean_de": r.mean_de, "fraction_out": r.fraction_out, "step": r.step}
               | ({"picture_change_mean": r.picture_change_mean,
                   "picture_change_p95": r.picture_change_p95} if picture_change else {})
               for r in result.history]
    return {
        "input": filename, "device": device.name, "working_space": scene.working_space,
        "width": options.width, "height": options.height, "aa": options.aa,
        "method": options.method, "target": options.target, "tolerance": options.tolerance,
        "allowance": options.allowance, "least_change": options.least_change,
        "status": result.status, "message": result.message, "iterations": result.iterations,
        "seconds": result.seconds, "history": history, "colors": colors,
        "unused": sorted(name for name in scene.colors if name not in reaching),
        "locked": sorted(name for name, s in scene.colors.items() if s.locked),
    }


def summary_text(report: dict, top: int = 5) -> str:
    """The short table printed at the end of a run."""
    last = report["history"][-1] if report["history"] else None
    lines = [f"status      {report['status']}",
             f"iterations  {report['iterations']}",
             f"seconds     {report['seconds']:.2f}"]
    if last is not None:
        lines.append(f"gamut error max ΔE00 {last['max_de']:.3f}, mean {last['mean_de']:.3f}, "
                     f"{100 * last['fraction_out']:.2f}% of pixels out (tolerance {report['tolerance']})")
    changed = sorted(report["colors"].items(), key=lambda item: -item[1]["delta_e"])
    changed = [(n, c) for n, c in changed if c["delta_e"] > 0][:top]
    if changed:
        lines.append("colours that changed most (ΔE00):")
        for name, c in changed:
            before = ", ".join(f"{v:.4g}" for v in c["before"])
            after = ", ".join(f"{v:.4g}" for v in c["after"])
            lines.append(f"  {name:<16} {c['delta_e']:7.2f}   <{before}> -> <{after}>")
    if report["message"]:
        lines.append(report["message"])
    return "\n".join(lines)


def write_atomic(path: Path, data: str | bytes) -> None:
    """Write to a temporary file beside ``path``, then rename: never half-written."""
    mode = "wb" if isinstance(data, bytes) else "w"
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent or Path("."))
    except OSError as e:
        raise DdrUsageError(f"cannot write '{path}': {e.strerror}", "ddrc")
    try:
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": "utf-8", "newline": ""})) as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException as e:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(e, OSError):
            raise DdrUsageError(f"cannot write '{path}': {e.strerror}", "ddrc")
        raise


def _check_writable(path: Path, what: str) -> None:
    directory = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise DdrUsageError(f"{what} '{path}' is a directory", "ddrc")
    if not directory.is_dir():
        raise DdrUsageError(f"cannot write {what} '{path}': folder '{directory}' does not exist", "ddrc")
    if not os.access(directory, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise DdrUsageError(f"cannot write {what} '{path}': permission denied", "ddrc")


def read_scene(path: Path) -> str:
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise DdrUsageError(f"no such file '{path}'", str(path))
    except IsADirectoryError:
        raise DdrUsageError(f"'{path}' is a directory, not a scene", str(path))
    except OSError as e:
        raise DdrUsageError(f"cannot read '{path}': {e.strerror}", str(path))
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise DdrError(f"the file is not UTF-8 text (byte {e.start}): is it a scene?", str(path))


def check_only(text: str, filename: str, options: Options, progress: Progress) -> int:
    """``--check``: is the scene's own rendering already in gamut?"""
    scene, device, expressions = parse_and_render(text, filename, options, progress)

    import numpy as np

    pixels = device.to_device(expressions.evaluate_flat(), scene.working_space)
    de = device.delta_e(pixels)
    out = float(np.mean(de > options.tolerance))
    in_gamut = bool(de.max(initial=0.0) <= options.tolerance)
    progress.say(f"{filename}: {'in gamut' if in_gamut else 'NOT in gamut'} on {device.name}: "
                 f"max ΔE00 {de.max(initial=0.0):.3f}, {100 * out:.2f}% of pixels out "
                 f"(tolerance {options.tolerance})")
    return EXIT_OK if in_gamut else EXIT_BEST_EFFORT


def write_images(directory: Path, outcome: Outcome, options: Options, working_space: str) -> None:
    """before/after/clipped as linear EXR and device PNG, and the error-against-time plot."""
    from renderer.images import colorspace_for, write_exr, write_png

    device = _device(options)
    directory.mkdir(parents=True, exist_ok=True)
    before = outcome.images["before"]
    shape = before.shape
    before_device = device.to_device(before.reshape(-1, 3), working_space)
    pictures = {
        "before": before_device,
        "after": device.to_device(outcome.images["after"].reshape(-1, 3), working_space),
        "clipped": device.project(before_device),
    }
    for name, image in {"before": before, "after": outcome.images["after"]}.items():
        write_exr(directory / f"{name}.exr", image, colorspace=colorspace_for(working_space))
    previews = {name: device.to_display_srgb(pixels).reshape(shape) for name, pixels in pictures.items()}
    for name, preview in previews.items():
        write_png(directory / f"{name}.png", preview)
    plot_comparison(directory / "comparison.png", previews, outcome.report)
    plot_history(directory / "error_vs_time.png", outcome.report)


def plot_comparison(path: Path, previews: dict, report: dict) -> None:
    """The original picture, per-pixel clipping and the DDR result side by side."""
    import numpy as np

    from renderer.images import linear_to_srgb

    plt = _pyplot()
    titles = {"before": "original (out of gamut)", "clipped": "per-pixel clipping",
              "after": f"ddrc ({report['status']})"}
    height, width = previews["before"].shape[:2]
    fig, axes = plt.subplots(1, 3, figsize=(3 * width / 100, height / 100 + 0.4), dpi=100)
    for ax, name in zip(axes, ("before", "clipped", "after")):
        ax.imshow(linear_to_srgb(np.clip(previews[name], 0.0, 1.0)))
        ax.set_title(titles[name], fontsize=9)
        ax.axis("off")
    fig.suptitle(f"{Path(report['input']).name} on {report['device']}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _pyplot():
    """matplotlib's pyplot on the file-only Agg backend, loaded only when a plot is made."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_history(path: Path, report: dict) -> None:
    plt = _pyplot()

    seconds = [h["seconds"] for h in report["history"]]
    fig, ax = plt.subplots(figsize=(5, 3.2), dpi=100)
    ax.semilogy(seconds, [max(h["max_de"], 1e-3) for h in report["history"]], "o-", label="max ΔE00")
    ax.semilogy(seconds, [max(h["mean_de"], 1e-3) for h in report["history"]], "s--", label="mean ΔE00")
    ax.axhline(report["tolerance"], color="grey", lw=0.8, ls=":", label="tolerance")
    ax.set_xlabel("solver time (s)")
    ax.set_ylabel("gamut error (CIEDE2000)")
    ax.set_title(f"{Path(report['input']).name} on {report['device']} ({report['method']})")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def run(argv: list[str] | None) -> int:
    args = build_parser().parse_args(argv)
    progress = Progress(args.quiet)
    if args.list_devices:
        from solver.devices import list_devices

        for name, description in list_devices():
            print(f"{name:<10} {description}")
        return EXIT_OK
    if args.scene is None:
        raise DdrUsageError("no scene given (usage: ddrc SCENE -o OUT --device NAME)", "ddrc")
    for name, value, low in (("--width", args.width, 1), ("--height", args.height, 1),
                             ("--aa", args.aa, 1), ("--max-iter", args.max_iter, 0)):
        if value < low:
            raise DdrUsageError(f"{name} must be at least {low}, not {value}", "ddrc")
    if not (math.isfinite(args.tolerance) and args.tolerance > 0):
        raise DdrUsageError(f"--tolerance must be a positive number, not {args.tolerance}", "ddrc")
    for flag, given in (("--least-change", args.least_change), ("--allowance", args.allowance)):
        if given and args.method != "ddr":
            raise DdrUsageError(f"{flag} is an option of --method ddr, not {args.method}", "ddrc")
    allowance = args.allowance
    if args.least_change or allowance:
        from solver import ddr  # only a run that asks for them pays

        if allowance is None:  # --least-change without --allowance
            allowance = ddr.LEAST_CHANGE_ALLOWANCE
        if not 0.0 <= allowance < ddr.Options.stop:
            raise DdrUsageError(f"--allowance must be at least 0 and below {ddr.Options.stop:g}, "
                                f"not {allowance}", "ddrc")
    options = Options(device=args.device, bpc=not args.no_bpc, width=args.width,
                      height=args.height, aa=args.aa, tolerance=args.tolerance,
                      method=args.method, target=args.target, max_iter=args.max_iter,
                      allowance=allowance or 0.0, least_change=args.least_change)
    source = Path(args.scene)
    text = read_scene(source)
    if args.check:
        return check_only(text, str(source), options, progress)
    if args.output is None:
        raise DdrUsageError("no output given: say where to write the fixed scene with -o FILE", "ddrc")
    output = Path(args.output)
    _check_writable(output, "output")
    if args.report:
        _check_writable(Path(args.report), "report")
    outcome = compile_scene(text, str(source), options, progress, want_images=bool(args.images),
                            picture_change=bool(args.report))
    write_atomic(output, outcome.text)
    if args.report:
        write_atomic(Path(args.report), json.dumps(outcome.report, indent=2) + "\n")
    if args.images:
        write_images(Path(args.images), outcome, options, outcome.report["working_space"])
    progress.say(summary_text(outcome.report))
    if outcome.status != "converged":
        print(f"ddrc: wrote a best effort to {output}: {outcome.status}: {outcome.report['message']}",
              file=sys.stderr)
        return EXIT_BEST_EFFORT
    return EXIT_OK


#: ddrc runs its own threads, one per CPU (docs/design.md, "Key decisions"); OpenBLAS's
#: threads on top of them wait for each other on the solver's small products
#: (docs/design.md, "Measured speed ratios").  A user's own
#: setting wins; it must be made before numpy is first imported.
BLAS_THREADS = {"OPENBLAS_NUM_THREADS": "1"}


def use_blas_threads() -> None:
    """Give this process ``BLAS_THREADS`` where the user has not set them."""
    for name, value in BLAS_THREADS.items():
        os.environ.setdefault(name, value)


def main(argv: list[str] | None = None) -> int:
    use_blas_threads()
    try:
        return run(argv)
    except DdrError as err:
        print(f"ddrc: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("ddrc: interrupted; nothing written", file=sys.stderr)
        return 130
    except Exception as err:  # a bug in ddrc: say so plainly, without a traceback
        if os.environ.get("DDRC_DEBUG"):
            raise
        print(f"ddrc: internal error ({type(err).__name__}: {err}); nothing written. "
              "Please report it, with the scene; DDRC_DEBUG=1 shows the traceback.", file=sys.stderr)
        return EXIT_INTERNAL
