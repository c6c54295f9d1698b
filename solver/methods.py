"""The solver methods: how each one ends, and the registry ``fit`` dispatches through.

A method is a function

    solve(problem, device, recorder, state, *, tolerance, max_iter, target,
          counted, start, **options) -> MethodResult

that iterates from the variables ``start`` (``state`` is their picture's
``GamutState``) and returns where it stopped and why: a ``MethodStatus``, whose
text is ``TERMINATION_MESSAGES`` (the pattern of scipy's ``OptimizeResult``
and ``TERMINATION_MESSAGES``).  ``METHODS`` holds one ``register`` line per
method, at the end of this module (docs/design.md, "Adding a solver method");
the methods' modules load when ``fit`` first runs one, so ``import solver``
stays light.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass
from importlib import import_module
from types import MappingProxyType
from typing import Any, Callable, Mapping, NamedTuple

import numpy as np

#: The targets of ``fit`` (``target=``): the paper's moving or fixed projections.
TARGETS = ("moving", "fixed")


class MethodStatus(enum.IntEnum):
    """Why a method stopped (``MethodResult.status``)."""

    CONVERGED = 0  # the method's own test of being done passed (fit verifies it)
    MAX_ITER = 1  # max_iter iterations without reaching the tolerance
    STEP_NEGLIGIBLE = 2  # the step moved the variables by almost nothing (paper)
    LINE_SEARCH_FAILED = 3  # no backtracked step lowers the merit (penalty)
    TRUST_REGION_STALLED = 4  # no step within the trust region is accepted (ddr)


#: The text of each status, formatted with ``MethodResult.fields()``: the
#: ``message`` of a fit that stalls starts with it.
TERMINATION_MESSAGES: Mapping[MethodStatus, str] = MappingProxyType({
    MethodStatus.CONVERGED: "converged",
    MethodStatus.MAX_ITER: "the tolerance was not reached in {max_iter} iterations",
    MethodStatus.STEP_NEGLIGIBLE: "the paper's step is negligible after {iterations} iterations",
    MethodStatus.LINE_SEARCH_FAILED:
        "no step lowers the merit after {iterations} iterations (mu {mu:.3g})",
    MethodStatus.TRUST_REGION_STALLED:
        "stalled after {iterations} iterations: no step within the trust region lowers the "
        "gamut error or the picture change",
})


@dataclass
class MethodResult:
    """Where a method stopped: the variables ``z`` (V, 3), their picture's
    ``GamutState``, the ``status``, the number of the last iteration done, the
    ``max_iter`` it was given, and the penalty weight ``mu`` of a penalty method."""

    z: np.ndarray
    state: Any  # solver.report.GamutState
    status: MethodStatus
    iterations: int
    max_iter: int
    mu: float | None = None

    @property
    def converged(self) -> bool:
        return self.status == MethodStatus.CONVERGED

    def fields(self) -> dict:
        return {"iterations": self.iterations, "max_iter": self.max_iter, "mu": self.mu}


class MethodEntry(NamedTuple):
    """A registered method.

    ``module``: where its ``solve`` is (imported on first use);
    ``needs_halfspaces``: it needs ``device.halfspaces()`` (a device without a
    half-space form is refused, naming both); ``options``: the keywords it takes
    beyond the common ones (documentation); ``messages``: texts of this method
    that differ from ``TERMINATION_MESSAGES``.
    """

    module: str
    needs_halfspaces: bool = False
    options: str = ""
    messages: Mapping[MethodStatus, str] = MappingProxyType({})

    @property
    def solve(self) -> Callable[..., MethodResult]:
        return import_module(self.module).solve

    def message(self, result: MethodResult) -> str:
        text = self.messages.get(result.status, TERMINATION_MESSAGES[result.status])
        return text.format(**result.fields())


#: name -> MethodEntry, in registration order.
METHODS: dict[str, MethodEntry] = {}


def register(name: str, module: str, **entry) -> None:
    """Add a method to ``METHODS`` (see ``MethodEntry`` for ``entry``)."""
    if name in METHODS:
        raise ValueError(f"method {name!r} is registered already")
    METHODS[name] = MethodEntry(module, **entry)


class NoHalfspacesError(ValueError):
    """A method that needs the gamut as half-spaces, given a device without them."""

    def __init__(self, device, method: str):
        others = [name for name, entry in METHODS.items() if not entry.needs_halfspaces]
        super().__init__(f"method {method!r} needs the gamut as half-spaces, and device "
                         f"{device.name!r} has none (its halfspaces() is None); methods that "
                         f"take any gamut: {', '.join(others)}")


# -- the registry: one line per method --------------------------------------------
register("ddr", "solver.ddr", needs_halfspaces=True, options="solver.ddr.Options fields")
register("paper", "solver.paper", options="rcond, xtol", messages={
    MethodStatus.MAX_ITER: "the paper's method did not reach the tolerance in {max_iter} iterations"})
register("penalty", "solver.penalty", options="solver.penalty.Options fields")
