"""Put new colour values back into the scene text (language.md, "Rewriting").

Only the literals of declared colours whose *written* value changes are
replaced; every other byte stays.  The number format is fixed:

- each component rounded to 5 significant digits, written in plain decimal
  notation without trailing zeros (``0.81234``, ``12.346``, ``0.00012346``,
  ``2``); components smaller than ``1e-10`` in magnitude are written ``0``
  (so that round-off noise near zero does not change the text); never ``-0``;
- ``rgb f`` when the literal was a scalar and the new value is still grey
  (all three components write the same), else ``rgb <r, g, b>``;
- a multiplier in the declaration (``rgb <..> * 0.4``) stays; the written
  vector is the new value divided by it.

A colour counts as changed when its new value writes differently from its
current value; so values that equal the current ones, or differ from them by
round-off, give identical bytes, and rewriting the rewritten scene with the
same values changes nothing.
"""
from __future__ import annotations

import sys
import types
from decimal import Decimal

import numpy as np

from ddrlang.errors import DdrNameError, DdrUsageError, DdrValueError
from ddrlang.scene import ColorSymbol, Scene

SIGNIFICANT_DIGITS = 5
ZERO_BELOW = 1e-10

__all__ = ["rewrite", "written_value", "format_number", "SIGNIFICANT_DIGITS"]


def format_number(value: float) -> str:
    """``value`` to 5 significant digits in plain decimal notation."""
    value = float(value)
    if not np.isfinite(value):
        raise DdrValueError(f"cannot write the non-finite number {value}")
    if abs(value) < ZERO_BELOW:
        return "0"
    text = format(Decimal(f"{value:.{SIGNIFICANT_DIGITS - 1}e}"), "f")
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return text


def _written(symbol: ColorSymbol, rgb) -> tuple[str, ...]:
    """The component strings the rewriter writes for ``rgb`` (1 for a grey scalar literal)."""
    vector = np.asarray(rgb, dtype=np.float64) / symbol.multiplier
    parts = tuple(format_number(c) for c in vector)
    if symbol.scalar_literal and parts[0] == parts[1] == parts[2]:
        return parts[:1]
    return parts


def written_value(symbol: ColorSymbol, rgb) -> np.ndarray:
    """The value parsing the rewritten text gives ``symbol`` when it is set to ``rgb``.

    That is the current value when ``rgb`` writes the same as it (the literal is
    left alone), else the written numbers times the multiplier, computed as the
    parser computes them.
    """
    rgb = _checked_value(symbol.name or "?", rgb)
    parts = _written(symbol, rgb)
    if parts == _written(symbol, symbol.value):
        return np.array(symbol.value, dtype=np.float64)
    if len(parts) == 1:
        parts = parts * 3
    return np.array([float(p) for p in parts]) * symbol.multiplier


def quantizer(symbols: list[ColorSymbol]):
    """``quantize(values)`` for rows of colours belonging to ``symbols``: each
    variable's row becomes its :func:`written_value`, constants stay as they are.
    This is what a solver needs to verify the answer that will be written."""
    variables = [(row, symbol) for row, symbol in enumerate(symbols) if symbol.is_variable]

    def quantize(values) -> np.ndarray:
        out = np.array(values, dtype=np.float64, copy=True)
        for row, symbol in variables:
            out[row] = written_value(symbol, out[row])
        return out

    return quantize


def rewrite(text: str, scene: Scene, new_values: dict) -> str:
    """``text`` with the literals of the changed colours in ``new_values`` replaced.

    ``scene`` must be the result of parsing ``text``.  Raises ``DdrNameError``
    for a name that is not a declared colour, ``DdrValueError`` for a
    non-finite value.
    """
    edits: list[tuple[int, int, str]] = []
    for name in sorted(new_values):
        symbol = scene.colors.get(name)
        if symbol is None:
            raise DdrNameError(f"'{name}' is not a declared colour of the scene",
                               scene.filename)
        rgb = _checked_value(name, new_values[name])
        parts = _written(symbol, rgb)
        if parts == _written(symbol, symbol.value):
            continue
        span = symbol.literal
        if span is None or not text.startswith("rgb", span.start) or span.end > len(text):
            raise DdrUsageError(f"the text does not match the parsed scene (colour '{name}')",
                                scene.filename)
        written = f"rgb {parts[0]}" if len(parts) == 1 else f"rgb <{', '.join(parts)}>"
        edits.append((span.start, span.end, written))
    edits.sort()
    pieces, last = [], 0
    for start, end, written in edits:
        pieces.append(text[last:start])
        pieces.append(written)
        last = end
    pieces.append(text[last:])
    return "".join(pieces)


def _checked_value(name: str, rgb) -> np.ndarray:
    try:
        value = np.asarray(rgb, dtype=np.float64)
    except (TypeError, ValueError):
        raise DdrUsageError(f"the new value of '{name}' is not three numbers") from None
    if value.shape != (3,):
        raise DdrUsageError(f"the new value of '{name}' must have 3 components, "
                            f"not shape {value.shape}")
    if not np.all(np.isfinite(value)):
        raise DdrValueError(f"the new value of '{name}' is not finite: {value.tolist()}")
    return value


class _CallableModule(types.ModuleType):
    """The contract names both ``ddrlang.rewrite(text, scene, values)`` and
    ``ddrlang.rewrite.written_value``; once this module is imported, the package
    attribute ``ddrlang.rewrite`` is the module, so the module is callable."""

    def __call__(self, text: str, scene: Scene, new_values: dict) -> str:
        return rewrite(text, scene, new_values)


sys.modules[__name__].__class__ = _CallableModule
