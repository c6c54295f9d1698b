"""``solver.fit``: new values for a scene's colour variables so its picture fits a device.

docs/solver.md ("Interface") describes it.  ``fit`` builds the problem
(``solver.problem``), checks up front whether the out-of-gamut pixels can be
reached at all, runs one of the methods, and verifies the answer *after*
``quantize`` (the values the rewritten scene will have) with the true
CIEDE2000 gamut error of every pixel.  The method itself runs on pixel
classes (``solver.classes``: pixels that render alike to 1e-4 share a row);
if the classes hid a pixel that is still out, it goes on over every pixel.
The methods:

- ``method="ddr"`` (default, ``solver.ddr``): least perceptual picture change
  subject to the gamut, by sequential quadratic programming (linearised
  facet constraints, bounds, trust region);
- ``method="paper"`` (``solver.paper``): Glassner et al. 1995, with
  ``target="moving"`` or ``target="fixed"``;
- ``method="penalty"`` (``solver.penalty``): penalty continuation, the
  prototype's method made perceptual and bounded (for comparison).

docs/solver.md explains the methods and gives their benchmark figures.
"""
from __future__ import annotations

import enum
import time
from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable

import numpy as np

from solver.devices import check_name
from solver.methods import METHODS, TARGETS, MethodStatus, NoHalfspacesError
from solver.report import (INSIDE_TOL, GamutState, GamutSummary, PictureChange,
                           describe_out, pixel_position, strided_sample)


@dataclass
class IterationRecord:
    """One iteration of a fit (iteration 0 is the start)."""

    iteration: int
    seconds: float  # since the start of fit
    max_de: float  # CIEDE2000 of pixels to the gamut
    mean_de: float
    fraction_out: float  # pixels with ΔE00 > tolerance
    step: float  # Euclidean norm of the change of the variables (working space), 0 at the start
    # {device name: GamutSummary} for a device of several (``member_errors``), else empty
    per_device: dict = field(default_factory=dict)
    # () -> (mean, p95) CIEDE2000 of this iteration's picture from the original
    measure_change: Callable[[], tuple[float, float]] = field(
        default=lambda: (0.0, 0.0), repr=False, compare=False)

    @cached_property
    def picture_change(self) -> tuple[float, float]:
        """(mean, 95th percentile) CIEDE2000 from the original picture, measured
        when first asked for: a run that never looks at it never pays for it."""
        return self.measure_change()

    @property
    def picture_change_mean(self) -> float:
        return self.picture_change[0]

    @property
    def picture_change_p95(self) -> float:
        return self.picture_change[1]


class FitStatus(enum.IntEnum):
    """How a fit ended (``FitResult.status``); ``str()`` gives the report's word."""

    CONVERGED = 0  # every pixel within the tolerance
    STALLED = 1  # the method stopped with pixels still out that the variables reach
    INFEASIBLE = 2  # pixels out that only constant or locked colours reach

    def __str__(self) -> str:
        return self.name.lower()


@dataclass
class FitResult:
    status: FitStatus
    message: str
    values: np.ndarray  # (S, 3) final column values
    colors: dict[str, np.ndarray]  # final values of the declared variables that take part
    history: list[IterationRecord] = field(default_factory=list)
    iterations: int = 0
    seconds: float = 0.0
    initial: GamutSummary | None = None
    final: GamutSummary | None = None
    method: str = "ddr"

    @property
    def success(self) -> bool:
        return self.status == FitStatus.CONVERGED


class Recorder:
    """Appends an ``IterationRecord`` per iteration and calls the callback.

    The method's states have the rows of the problem given to ``use`` (pixel
    classes while fitting, every pixel at the start and at the end); ``offset``
    numbers the iterations of a second run after those of the first.  A record
    keeps its variables (V x 3 numbers, so that a fit of thousands of
    iterations stays small) and measures the picture change on a fixed sample
    of rows (``report.CHANGE_SAMPLE``) only when asked.
    """

    def __init__(self, pixels, device, tolerance: float, start: float,
                 callback: Callable | None):
        self.device, self.tolerance = device, tolerance
        self.start, self.callback = start, callback
        self.offset = 0
        self.history: list[IterationRecord] = []
        self._changes: dict[int, PictureChange] = {}  # id(problem) -> its measure
        self.pixels = self.problem = pixels

    def use(self, problem) -> None:
        """The states recorded from now on have ``problem``'s rows."""
        self.problem = problem

    def record(self, iteration: int, state: GamutState, z: np.ndarray, step: float,
               original: bool = False) -> IterationRecord:
        """Record ``state``, the picture at the variables ``z``; ``original``: it is
        the scene's own picture (no change)."""
        self.history.append(self._record(self.offset + iteration, state, z, step, self.problem,
                                         measure=not original))
        if self.callback is not None:
            self.callback(self.history[-1])
        return self.history[-1]

    def replace_last(self, state: GamutState, z: np.ndarray) -> None:
        """Record the last iteration again, of every pixel (``state``, at ``z``)."""
        last = self.history[-1]
        self.history[-1] = self._record(last.iteration, state, z, last.step, self.pixels)

    def _record(self, iteration: int, state: GamutState, z: np.ndarray, step: float, problem,
                measure: bool = True) -> IterationRecord:
        summary = state.summary(self.tolerance, problem.counts)
        record = IterationRecord(
            iteration=iteration, seconds=time.perf_counter() - self.start,
            max_de=summary.max_de, mean_de=summary.mean_de, fraction_out=summary.fraction_out,
            step=float(step), per_device=member_summaries(self.device, state, self.tolerance,
                                                          problem.counts))
        if measure:
            if id(problem) not in self._changes:
                self._changes[id(problem)] = PictureChange(self.device, problem)
            change, at = self._changes[id(problem)], np.array(z, dtype=np.float64)
            record.measure_change = lambda: change(at)
        return record


def member_summaries(device, state: GamutState, tolerance: float, counts) -> dict:
    """{member name: GamutSummary} of ``state`` on each device of a device of several
    (one with ``member_errors``, ``solver.devices.intersection``); {} for one device.
    Only the pixels outside the intersection can be outside a member."""
    if not hasattr(device, "member_errors"):
        return {}
    outside = np.take(state.x, state.outside, axis=0)
    summaries = {}
    for name, de in device.member_errors(outside).items():
        full = np.zeros(len(state.x))
        full[state.outside] = de
        summaries[name] = GamutState(state.x, full, state.outside, state.projected
                                     ).summary(tolerance, counts)
    return summaries


def fit(expressions, device, *, method: str = "ddr", target: str = "moving",
        tolerance: float = 0.5, max_iter: int = 50, precision: "WrittenPrecision | None" = None,
        callback: Callable | None = None, start: dict | None = None, **options) -> FitResult:
    """Change the unlocked colour variables so the re-rendered picture is in gamut.

    See docs/solver.md, "Interface".

    Parameters
    ----------
    expressions : PixelExpressions
        The picture as polynomials in its colour symbols (``renderer.expressions``):
        ``symbols``, ``values``, ``basis``, ``coefficients``, ``working_space``.
    device : solver.devices.Device
        The gamut to fit (``solver.devices.get``).
    method : str
        A name in ``solver.methods.METHODS``: "ddr", "paper" or "penalty".
    target : str
        A name in ``solver.methods.TARGETS`` (the paper's method only).
    tolerance : float
        The CIEDE2000 gamut error a pixel may keep.
    max_iter : int
        Iterations at most.
    precision : WrittenPrecision, optional
        How the answer will be written: the verification uses the written values.
    callback : callable, optional
        Called with each ``IterationRecord``.
    start : dict, optional
        {variable name: rgb}, like scipy.optimize's ``x0``: start the iteration
        from other values of some variables (clipped to their bounds); the
        picture change and the colour term are still measured from the scene's
        own colours.
    **options
        Go to the method (``solver.ddr.Options`` fields for "ddr"; ``rcond`` for
        "paper"; ``solver.penalty.Options`` fields for "penalty").

    Returns
    -------
    FitResult
        ``status`` a ``FitStatus``, ``message``, the final ``values`` and
        ``colors``, the ``history``.  ``initial`` is the gamut error at the start:
        of every pixel, or of the pixel classes when a sample of the pixels shows
        work to do (docs/solver.md, "Pixel classes").

    Raises
    ------
    solver.devices.UnknownNameError
        For an unknown method or target (a ValueError and a KeyError).
    solver.methods.NoHalfspacesError
        When the method needs the gamut as half-spaces and ``device.halfspaces()``
        is None.

    Examples
    --------
    A locked lamp of 1.5 on a paint: the one pixel, 1.5 times the paint, is out
    of the sRGB cube, and the paint darkens until it fits (within the tolerance).

    >>> import numpy as np, scipy.sparse as sp
    >>> from renderer.expressions import PixelExpressions, Symbol
    >>> from solver import fit
    >>> from solver.devices import get
    >>> lamp = Symbol(0, "Lamp", np.array([1.5, 1.5, 1.5]))
    >>> paint = Symbol(1, "Paint", np.array([0.8, 0.4, 0.2]), variable=True, upper=np.ones(3))
    >>> picture = PixelExpressions(1, 1, (lamp, paint), [(0, 1)], sp.csr_matrix([[1.0]]))
    >>> result = fit(picture, get("srgb"))
    >>> str(result.status), result.message
    ('converged', 'in gamut: max ΔE00 0.000 <= 0.5')
    >>> result.colors["Paint"].round(2).tolist()
    [0.67, 0.36, 0.19]
    >>> fit(picture, get("srgb"), method="newton")
    Traceback (most recent call last):
    ...
    solver.devices.UnknownNameError: unknown method 'newton'; known: ddr, paper, penalty
    """
    check_name(method, METHODS, "method")
    check_name(target, TARGETS, "target")
    if not tolerance > 0:
        raise ValueError(f"tolerance must be positive, got {tolerance!r}")
    entry = METHODS[method]
    gamut = device.halfspaces()
    if gamut is None and entry.needs_halfspaces:
        raise NoHalfspacesError(device, method)
    # arithmetic that goes wrong is a FloatingPointError, not a warning and infinities
    with np.errstate(over="raise", divide="raise", invalid="raise", under="ignore"):
        return _fit(expressions, device, entry, gamut, method, target, tolerance, max_iter,
                    precision, callback, start, options)


def _fit(expressions, device, entry, gamut, method, target, tolerance, max_iter, precision,
         callback, start, options) -> FitResult:
    from solver.problem import Problem

    started = time.perf_counter()
    pixels = Problem.build(expressions, device)
    recorder = Recorder(pixels, device, tolerance, started, callback)
    z_start = pixels.start(start or {})
    symbols = expressions.symbols

    def of_pixels(problem, z, problem_state):
        """The gamut error of every pixel at ``z``, computed exactly.  On a polytope
        of many facets, ``problem_state`` (of ``problem``'s rows at nearby colours)
        spares the pixels it proves inside; a monitor's six faces cost less than
        that proof."""
        previous = None
        if gamut is not None and not gamut.unit_cube:
            previous = (problem_state if problem is pixels
                        else problem_state.expanded(problem.of_pixel))
        return GamutState.of(device, pixels.pixels(z), gamut, previous=previous,
                             exact_above=INSIDE_TOL)

    def result(status, message, z, final_state):
        values = pixels.values(z)
        recorder.replace_last(final_state, z)
        history = recorder.history
        return FitResult(
            status=status, message=message, values=values,
            colors={symbols[s].name: values[s].copy() for s in pixels.columns},
            history=history, iterations=history[-1].iteration,
            seconds=time.perf_counter() - started, initial=initial,
            final=final_state.summary(tolerance), method=method)

    # The method runs on pixel classes (solver.classes), whose rows agree with
    # their pixels to 0.01 ΔE00 on the examples, and every pixel is checked at
    # the end.  When a sample of the pixels already shows work to do, the start
    # is judged on the classes too; else on every pixel, so that "in gamut" and
    # "infeasible" at the start are exact.
    work = _sample_shows_work(pixels, device, gamut, z_start, tolerance)
    classes = pixels.merged() if work else None
    judged = pixels if classes is None else classes
    state = GamutState.of(device, judged.pixels(z_start) if start else judged.x0, gamut)
    recorder.use(judged)
    recorder.record(0, state, z_start, 0.0, original=not start)
    initial = state.summary(tolerance, judged.counts)
    if judged is pixels:
        if initial.max_de <= tolerance:
            return result(FitStatus.CONVERGED, "already in gamut at the start: nothing changed" if start
                          else "already in gamut: nothing changed", z_start, state)
        out = state.de > tolerance
        if not (out & pixels.reach).any():
            stuck = np.flatnonzero(out & ~pixels.reach)
            return result(FitStatus.INFEASIBLE, _infeasible_message(pixels, state, stuck, tolerance),
                          z_start, state)
    if classes is None:
        classes = pixels.merged()
        if classes is not pixels:
            state = GamutState.of(device, classes.pixels(z_start) if start else classes.x0, gamut)

    def run(problem, z, problem_state, iterations):
        """The method on ``problem``'s rows from ``z``; then the values the scene will
        have and their gamut error on every pixel, computed exactly."""
        recorder.use(problem)
        ended = entry.solve(
            problem, device, recorder, problem_state, tolerance=tolerance, max_iter=iterations,
            target=target, counted=problem.reach, start=z, **options)
        z = ended.z
        values = pixels.values(z)
        if precision is not None:
            values = precision.round(values, symbols)
            z = values[pixels.columns]
        return z, ended, of_pixels(problem, z, ended.state)

    z, ended, final = run(classes, z_start, state, max_iter)
    done = recorder.history[-1].iteration
    if final.max_de > tolerance and ended.status == MethodStatus.CONVERGED and done < max_iter:
        # a pixel its class hid is still out: go on over every pixel
        recorder.offset = done
        z, ended, final = run(pixels, z, final, max_iter - done)
    out = np.flatnonzero(final.de > tolerance)
    stuck = out[~pixels.reaching(out)]  # only the rows still out: no pass over every pixel
    if len(stuck):
        return result(FitStatus.INFEASIBLE, _infeasible_message(pixels, final, stuck, tolerance), z, final)
    if final.max_de <= tolerance:
        return result(FitStatus.CONVERGED, f"in gamut: max ΔE00 {final.max_de:.3f} <= {tolerance}", z, final)
    return result(FitStatus.STALLED, f"{entry.message(ended)}; {describe_out(pixels, final, tolerance)}",
                  z, final)


@dataclass(frozen=True)
class WrittenPrecision:
    """How the answer will be written, so that ``fit`` verifies the values the
    written scene will have: each component of ``value / symbol.multiplier``
    to ``digits`` significant digits, magnitudes below ``zero_below`` as 0.
    A colour whose rounding equals its render-time value's keeps that value
    (its text is left alone).  The front end's writer owns these numbers; the
    caller passes them down."""

    digits: int
    zero_below: float = 0.0

    def round_components(self, components: np.ndarray) -> np.ndarray:
        return np.array([0.0 if abs(c) < self.zero_below else float(f"{c:.{self.digits - 1}e}")
                         for c in components])

    def round(self, values: np.ndarray, symbols) -> np.ndarray:
        """``values (S, 3)`` of ``symbols`` as written: variables rounded, the rest as they are."""
        out = np.array(values, dtype=np.float64, copy=True)
        for row, symbol in enumerate(symbols):
            if not symbol.variable:
                continue
            multiplier = symbol.multiplier
            written = self.round_components(out[row] / multiplier)
            if np.array_equal(written, self.round_components(symbol.value / multiplier)):
                out[row] = symbol.value
            else:
                out[row] = written * multiplier
        return out


#: Pixels (every k-th) that ``fit`` looks at to tell whether a picture has work to do.
WORK_SAMPLE = 4096


def _sample_shows_work(pixels, device, gamut, z: np.ndarray, tolerance: float) -> bool:
    """Whether a sample of the pixels at ``z`` (every k-th, at most ``WORK_SAMPLE``)
    has one beyond ``tolerance`` that the variables reach: then the fit has work
    to do whatever the other pixels show."""
    sample = strided_sample(pixels.pixel_count, WORK_SAMPLE)
    out = sample[GamutState.of(device, pixels.pixels(z, sample), gamut).de > tolerance]
    return bool(len(out) and pixels.reaching(out).any())


def _infeasible_message(problem, state: GamutState, stuck: np.ndarray,
                        tolerance: float) -> str:
    colours = problem.colours_reaching(stuck)
    worst = int(stuck[np.argmax(state.de[stuck])])
    share = 100.0 * len(stuck) / problem.pixel_count
    message = (f"infeasible: {len(stuck)} out-of-gamut pixels ({share:.2f}%, worst ΔE00 "
               f"{state.de[worst]:.3f} at pixel {pixel_position(worst, problem.width)}) are "
               f"reached only by constant or locked colours ({', '.join(colours) or 'none'}): "
               f"no change of the variables can bring them into gamut")
    rest = np.setdiff1d(np.flatnonzero(state.de > tolerance), stuck)
    if len(rest):
        message += (f"; besides them, {len(rest)} pixels that the variables reach are still out "
                    f"(worst ΔE00 {state.de[rest].max():.3f})")
    return message
