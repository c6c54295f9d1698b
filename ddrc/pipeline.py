"""``ddrc.compile``: scene text in, fitted scene text out, as a library function.

The pipeline runs text -> Scene (``ddrlang.parse``) -> PixelExpressions
(``renderer.render``) -> fit (``solver.fit``) -> text (``ddrlang.rewrite``).
Each stage is imported only when it is reached, so that a bad scene is
reported before the renderer and the solver load.
"""
from __future__ import annotations

import contextlib
import math
import time
from dataclasses import dataclass, field, fields
from pathlib import Path

from ddrc.resources import check_memory, memory_limit
from ddrlang.errors import DdrUnsupportedError, DdrUsageError, DdrValueError

__all__ = ["compile", "CompileResult", "Options", "written_precision", "render_scene"]


@dataclass(frozen=True)
class Options:
    """The settings of one compilation, checked up front by :meth:`checked`.

    ``allowance`` None means the method's default: 0 (every pixel inside),
    or ``solver.ddr.LEAST_CHANGE_ALLOWANCE`` with ``least_change``.
    ``max_memory`` (bytes, or ``"16G"``) None means ``ddrc.resources.memory_limit``'s
    default; the image size and ``aa`` must fit in it.  ``library_paths``: the
    folders ``#include`` looks in after the scene's own; None means the
    installed POV-Ray's (``ddrlang.parser.default_library_paths``).
    """

    device: str = "srgb"
    bpc: bool = True
    width: int = 320
    height: int = 240
    aa: int = 1
    tolerance: float = 0.5
    method: str = "ddr"
    target: str = "moving"
    max_iter: int = 50
    allowance: float | None = None
    least_change: bool = False
    vary_literals: bool = False  # inline colour literals are variables too
    max_memory: int | str | None = None
    library_paths: tuple[str, ...] | None = None
    #: (width, height) at which the fitted scene is checked and, where pixels are out,
    #: fitted again with them (:func:`verified_at_size`); None: no check
    verify_size: tuple[int, int] | None = None

    def checked(self) -> "Options":
        """These options with the allowance resolved; a DdrUsageError for a bad value.
        The messages name the command line's flags, which are the fields' names."""
        for name, low in (("width", 1), ("height", 1), ("aa", 1), ("max_iter", 0)):
            value = getattr(self, name)
            if not isinstance(value, int) or value < low:
                raise DdrUsageError(f"{flag(name)} must be at least {low}, not {value}", "ddrc")
        if not (isinstance(self.tolerance, (int, float)) and math.isfinite(self.tolerance)
                and self.tolerance > 0):
            raise DdrUsageError(f"--tolerance must be a positive number, not {self.tolerance}",
                                "ddrc")
        check_memory(self.width, self.height, self.aa, memory_limit(self.max_memory))
        if self.verify_size is not None:
            size = self.verify_size
            if (not isinstance(size, tuple) or len(size) != 2
                    or not all(isinstance(n, int) and n >= 1 for n in size)):
                raise DdrUsageError(f"--verify-size must be WIDTHxHEIGHT of at least 1x1, not "
                                    f"{size}", "ddrc")
        for name, given in (("least_change", self.least_change), ("allowance", self.allowance)):
            if given and self.method != "ddr":
                raise DdrUsageError(f"{flag(name)} is an option of --method ddr, not "
                                    f"{self.method}", "ddrc")
        allowance = self.allowance
        if self.least_change or allowance:
            from solver import ddr  # only a run that asks for them pays

            if allowance is None:
                allowance = ddr.LEAST_CHANGE_ALLOWANCE
            if not 0.0 <= allowance < ddr.Options.stop:
                raise DdrUsageError(f"--allowance must be at least 0 and below "
                                    f"{ddr.Options.stop:g}, not {allowance}", "ddrc")
        return Options(**{f.name: getattr(self, f.name) for f in fields(self)}
                       | {"allowance": allowance or 0.0,
                          "library_paths": checked_library_paths(self.library_paths)})


def checked_library_paths(paths) -> tuple[str, ...] | None:
    """``paths`` as a tuple of folder names (None stays None); a DdrUsageError for
    one that is not a folder, or for a single string (which would be read as
    one folder per character)."""
    if paths is None:
        return None
    if isinstance(paths, (str, bytes)):
        raise DdrUsageError("library_paths must be a list of folders, not one string", "ddrc")
    folders = tuple(str(path) for path in paths)
    for folder in folders:
        if not Path(folder).is_dir():
            raise DdrUsageError(f"--library-path {folder}: not a folder", "ddrc")
    return folders


def flag(name: str) -> str:
    """The command-line flag of an option field (``max_iter`` -> ``--max-iter``)."""
    return "--" + name.replace("_", "-")


@dataclass
class CompileResult:
    """What :func:`compile` produced.

    ``status`` is the fit's (a ``solver.FitStatus``); ``colors`` the fitted
    values of the declared colours that reach the picture; ``report`` the
    JSON-ready dict that ``ddrc --report`` writes (``ddrc.report``).
    """

    text: str
    status: object
    message: str
    colors: dict
    iterations: int
    history: list
    report: dict
    scene: object  # ddrlang.Scene
    expressions: object  # renderer PixelExpressions
    fit: object  # solver FitResult
    device: object

    @property
    def success(self) -> bool:
        return self.fit.success


class Silent:
    """A progress sink that shows nothing (the library's default)."""

    def say(self, text: str) -> None:
        pass

    def bar(self, label: str, done: int, total: int) -> None:
        pass


def compile(source: str, *, filename: str = "<string>", progress=None,
            picture_change: bool = True, **options) -> CompileResult:
    """Fit the colours of the scene ``source`` to a device; return the rewritten text.

    ``options`` are :class:`Options` fields (``device``, ``width``, ``height``,
    ``aa``, ``tolerance``, ``method``, ...).  Raises ``ddrlang.DdrError`` for
    a bad scene or a bad option.  ``progress`` (``say(text)``, ``bar(label,
    done, total)``) is told what happens; ``picture_change``: the report's
    history gives each iteration's picture change (measured for it).

    Examples
    --------
    >>> import ddrc
    >>> source = open("examples/saturated.pov", encoding="utf-8").read()
    >>> result = ddrc.compile(source, device="printer", width=64, height=48)
    >>> result.status.name, result.report["device"]
    ('CONVERGED', 'printer')
    >>> len(source.splitlines()) == len(result.text.splitlines())  # only colour numbers change
    True
    >>> result.colors["Blue"].round(2).tolist() != [0.02, 0.03, 0.92]
    True
    """
    settings = _options(options).checked()
    progress = progress or Silent()
    scene, device, expressions = render_scene(source, filename, settings, progress)

    import ddrlang
    from ddrc.report import report_dict
    from solver import fit
    from solver.fit import METHODS, TARGETS, FitStatus

    for name, value, known in (("method", settings.method, METHODS),
                               ("target", settings.target, TARGETS)):
        if value not in known:
            raise DdrUsageError(f"unknown {name} '{value}' ({name}s: {', '.join(known)})", "ddrc")

    def on_iteration(record):
        progress.say(f"iter {record.iteration:3d}  {record.seconds:6.2f} s  max ΔE00 "
                     f"{record.max_de:7.3f}  mean {record.mean_de:6.3f}  out "
                     f"{100 * record.fraction_out:5.1f}%")

    method_options = {"allowance": settings.allowance} if settings.allowance else {}
    if settings.least_change:
        from solver.ddr import LEAST_CHANGE_POWER

        method_options["change_power"] = LEAST_CHANGE_POWER

    def fitted(pixels):
        with arithmetic_reported(filename, "solver"):
            return fit(pixels, device, method=settings.method, target=settings.target,
                       tolerance=settings.tolerance, max_iter=settings.max_iter,
                       precision=written_precision(), callback=on_iteration, **method_options)

    result = fitted(expressions)
    verification = None
    if settings.verify_size is not None:
        result, verification = verified_at_size(source, filename, settings, scene, device,
                                                expressions, result, fitted, progress)
    text = ddrlang.rewrite(source, scene, dict(result.colors), fitted_for=device.name)
    message = result.message
    if result.status == FitStatus.INFEASIBLE and not settings.vary_literals:
        message += ("; with --vary-literals (or // ddr: vary literals) the scene's inline "
                    "colour literals are variables too")
        result.message = message
    report = report_dict(scene, expressions, device, settings, result, filename, picture_change)
    if verification is not None:
        report["verify"] = verification
    return CompileResult(text=text, status=result.status, message=message,
                         colors=dict(result.colors), iterations=result.iterations,
                         history=result.history, report=report, scene=scene,
                         expressions=expressions, fit=result, device=device)


#: Rounds of the check at the final size (each a render there and, if pixels are
#: out, a fit with them); the last round's check only reports.
VERIFY_ROUNDS = 3


def verified_at_size(source: str, filename: str, settings: Options, scene, device, expressions,
                     result, fitted, progress):
    """The fit checked at ``settings.verify_size``: the scene is rendered there band by
    band with the fitted colours, and the pixels out of gamut (by more than the
    tolerance) are kept; if there are any, the scene is fitted again, from its own
    colours, on the fit's pixels and all those found so far, and checked again.

    Returns the fit (its ``values`` those of ``expressions``' symbols) and a report:
    the size, the pixels found out in each round's check, and whether the last check
    found none.
    """
    from dataclasses import replace

    import numpy as np

    from renderer import render_selected
    from renderer.expressions import stacked

    width, height = settings.verify_size
    large, _ = parse_scene(source, filename, replace(settings, width=width, height=height))
    if [s.name for s in large.symbols] != [s.name for s in scene.symbols]:
        raise DdrUsageError(f"--verify-size {width}x{height}: the scene's colours depend on "
                            "the image size (image_width, image_height), so the fit at one size "
                            "cannot be checked at another", filename)
    fitted_on, found, counts = expressions, [], []
    for check in range(VERIFY_ROUNDS + 1):
        by_id = dict(zip(fitted_on.symbol_ids.tolist(), result.values))

        def out_of_gamut(band):
            values = np.array([by_id.get(s.id, s.value) for s in band.symbols]).reshape(-1, 3)
            picture = band.evaluate_flat(values)
            return device.delta_e(device.to_device(picture, scene.working_space)) > settings.tolerance

        with arithmetic_reported(filename, "renderer"):
            out = render_selected(large, width, height, out_of_gamut, aa=settings.aa,
                                  progress=lambda done, total: progress.bar("verify   ", done, total))
        counts.append(0 if out is None else out.pixel_count)
        progress.say(f"verify    {width}x{height}: {counts[-1]} pixels out of gamut")
        if out is None or check == VERIFY_ROUNDS:
            break
        found.append(out)
        fitted_on = stacked([expressions, *found])
        result = fitted(fitted_on)
    by_id = dict(zip(fitted_on.symbol_ids.tolist(), result.values))
    result = replace(result, values=np.array([by_id[s.id] for s in expressions.symbols]))
    return result, {"size": [width, height], "pixels_out": counts, "verified": counts[-1] == 0}


def _options(given: dict) -> Options:
    known = {f.name for f in fields(Options)}
    unknown = sorted(set(given) - known)
    if unknown:
        raise TypeError(f"unknown option(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
    return Options(**given)


def written_precision():
    """How ``ddrlang.rewrite`` writes numbers, as the data ``solver.fit`` verifies against."""
    from ddrlang.rewrite import SIGNIFICANT_DIGITS, ZERO_BELOW
    from solver.fit import WrittenPrecision

    return WrittenPrecision(digits=SIGNIFICANT_DIGITS, zero_below=ZERO_BELOW)


def parse_scene(source: str, filename: str, options: Options):
    """(scene, the seconds reading it took)."""
    import ddrlang
    from ddrc.geometry import RendererGeometry

    started = time.perf_counter()
    scene = ddrlang.parse(source, filename=filename, width=options.width, height=options.height,
                          library_paths=options.library_paths,
                          vary_literals=options.vary_literals, geometry=RendererGeometry())
    return scene, time.perf_counter() - started


def render_scene(source: str, filename: str, options: Options, progress=None, parsed=None):
    """(scene, device, expressions).  The scene is parsed (unless ``parsed``, what
    :func:`parse_scene` gave, is passed) before the device, the renderer and the
    solver are loaded, so that a bad scene is reported at once."""
    progress = progress or Silent()
    scene, parse_seconds = parsed or parse_scene(source, filename, options)
    check_drawable(scene)
    device = get_device(options.device, options.bpc, scene.working_space)
    for warning in scene.warnings:
        progress.say(warning)
    gamma = scene.settings.gamma
    progress.say(f"parse     {parse_seconds:6.2f} s  {len(scene.objects)} objects, "
                 f"{len(scene.colors)} colour variables"
                 + ("" if gamma.is_linear else f"; POV-Ray's light: {gamma.reason}"))

    from renderer import render

    started = time.perf_counter()
    with arithmetic_reported(filename, "renderer"):
        expressions = render(scene, options.width, options.height, aa=options.aa,
                             progress=lambda done, total: progress.bar("render   ", done, total))
    progress.say(f"render    {time.perf_counter() - started:6.2f} s  "
                 f"{options.width}x{options.height}, {len(expressions.monomials)} monomials, "
                 f"aa {options.aa}")
    return scene, device, expressions


def check_drawable(scene) -> None:
    """A DdrUnsupportedError, at its place, for the first part of ``scene`` that the
    renderer does not draw yet (``renderer.drawable``)."""
    from renderer.drawable import NotDrawnError, check_drawable as check

    try:
        check(scene)
    except NotDrawnError as err:
        raise not_drawn_error(err.feature, scene) from None


def not_drawn_error(feature, scene) -> DdrUnsupportedError:
    """The error that names ``feature`` (a ``ddrlang.scene.Feature``) where it is written."""
    from renderer.drawable import describe

    message = describe(feature)
    span = feature.span
    if span is None:
        return DdrUnsupportedError(message, scene.filename)
    return DdrUnsupportedError(message, span.filename, span.line, span.column,
                               scene.sources.get(span.filename))


@contextlib.contextmanager
def arithmetic_reported(filename: str, stage: str):
    """A FloatingPointError of ``stage`` as a DdrValueError: the scene's numbers,
    though each is in range (ddrlang.limits), combine beyond float64."""
    try:
        yield
    except FloatingPointError as err:
        raise DdrValueError(f"the scene's numbers overflow the {stage}'s arithmetic ({err}); "
                            "see docs/limits.md", filename) from None


def get_device(name: str, bpc: bool = True, working_space: str = "srgb"):
    """The device ``name`` names: a registered device, an ICC profile's path, or several
    joined by commas (``solver.devices.resolve``); a DdrUsageError for a bad one."""
    from solver.devices import UnknownNameError, list_devices, resolve

    try:
        return resolve(name, bpc=bpc, working_space=working_space)
    except UnknownNameError:
        names = ", ".join(known for known, _ in list_devices())
        raise DdrUsageError(f"unknown device '{name}' (devices: {names}, or an ICC "
                            "profile's path ending .icc or .icm)", "ddrc") from None
    except ValueError as error:  # a bad profile, gamuts with nothing in common
        raise DdrUsageError(str(error), "ddrc") from None
