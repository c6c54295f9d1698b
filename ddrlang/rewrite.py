"""Put new colour values back into the scene text (docs/colours.md, "Rewriting").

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

A colour declared in an include file (``White`` from colors.inc) is never
edited there: its new value is declared in the scene file, in a block right
after the line of the ``#include`` that read it, between the lines
``// ddrc: colours from colors.inc fitted for DEVICE`` and ``// ddrc: end of
colours from colors.inc``.  The block declares, in the include's own order,
each of its colours that changed and, copied from the include's text, each
later declaration computed from one of them (``#declare Gray50 =
White*0.50;``), so that POV-Ray computes it again from the new value.  In the
rewritten scene the block's declarations are the scene file's own colours;
when one of them, or another colour of that include, changes, the block is
written again whole, so that a second run replaces it rather than adding one.
"""
from __future__ import annotations

import re
import sys
import types
from dataclasses import dataclass
from decimal import Decimal

import numpy as np

from ddrlang.errors import DdrNameError, DdrUnsupportedError, DdrUsageError, DdrValueError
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


def rewrite(text: str, scene: Scene, new_values: dict, *, fitted_for: str | None = None) -> str:
    """``text`` with the literals of the changed colours in ``new_values`` replaced.

    ``scene`` must be the result of parsing ``text``: the changed colours
    of include files are declared after their ``#include``, in a block that
    names ``fitted_for`` (the device).  Raises ``DdrNameError`` for a name that
    is not a declared colour, ``DdrValueError`` for a non-finite value.
    """
    blocks = _fitted_blocks(text, scene)
    edits: list[tuple[int, int, str]] = []
    touched_includes: set[int] = set()
    for name in sorted(new_values):
        symbol = scene.colors.get(name)
        if symbol is None:
            raise DdrNameError(f"'{name}' is not a declared colour of the scene",
                               scene.filename)
        rgb = _checked_value(name, new_values[name])
        parts = _written(symbol, rgb)
        if parts == _written(symbol, symbol.value):
            continue
        block = _block_holding(blocks, symbol)
        if symbol.included_by is not None or block is not None:
            touched_includes.add(symbol.included_by.start if block is None else block.include.start)
            continue
        span = symbol.literal
        if span is None or span.end > len(text) or not text[span.start:span.end].strip():
            raise DdrUsageError(f"the text does not match the parsed scene (colour '{name}')",
                                scene.filename)
        edits.append((span.start, span.end, _literal_text(symbol, rgb)))
    if touched_includes:
        edits.extend(_include_edits(text, scene, new_values, touched_includes, blocks,
                                    fitted_for))
    edits.sort()
    pieces, last = [], 0
    for start, end, written in edits:
        pieces.append(text[last:start])
        pieces.append(written)
        last = end
    pieces.append(text[last:])
    return "".join(pieces)


def _literal_text(symbol: ColorSymbol, rgb) -> str:
    """The literal that writes ``rgb`` for ``symbol`` (its multiplier, if any, is
    written after it by the declaration, not here)."""
    parts = _written(symbol, rgb)
    filter_, transmit = symbol.filter_transmit
    if filter_ or transmit:  # rgbf, rgbt or rgbft: filter and transmit as they were
        keyword = "rgb" + ("f" if filter_ else "") + ("t" if transmit else "")
        extra = [format_number(x / symbol.multiplier) for x in (filter_, transmit) if x]
        return f"{keyword} <{', '.join(list(parts) * (3 // len(parts)) + extra)}>"
    return f"rgb {parts[0]}" if len(parts) == 1 else f"rgb <{', '.join(parts)}>"


# ---- colours of include files --------------------------------------------------------
BLOCK_BEGIN = "// ddrc: colours from "
BLOCK_END = "// ddrc: end of colours from "
#: what may follow ``#include`` on its line: the file's name and a comment
_INCLUDE_LINE = re.compile(r'[ \t]*"([^"\r\n]*)"[ \t]*(//[^\r\n]*)?\r?$')


@dataclass
class _Block:
    """Where the fitted colours of one ``#include`` go: right after its line,
    replacing the block an earlier run wrote there (``start == end`` when none)."""

    include: Span  # the #include directive in the scene's own file
    file: str  # the include file's name as the directive writes it
    start: int
    end: int
    newline: str
    overrides: dict[str, ColorSymbol]  # the block's declarations by identifier


def _fitted_blocks(text: str, scene: Scene) -> dict[int, _Block]:
    """The block of each ``#include`` that read colour variables, by the directive's offset."""
    blocks: dict[int, _Block] = {}
    for symbol in scene.colors.values():
        include = symbol.included_by
        if include is not None and include.start not in blocks:
            blocks[include.start] = _block_after(text, scene, include)
    for block in blocks.values():
        for symbol in scene.colors.values():
            if (symbol.included_by is None and symbol.literal is not None
                    and symbol.literal.filename == scene.filename
                    and block.start <= symbol.literal.start < block.end):
                block.overrides[symbol.identifier or symbol.name] = symbol
    return blocks


def _block_after(text: str, scene: Scene, include: Span) -> _Block:
    line_end = text.find("\n", include.end)
    rest = text[include.end:len(text) if line_end < 0 else line_end]
    match = _INCLUDE_LINE.match(rest)
    if match is None:
        raise DdrUnsupportedError(
            "ddrc declares the changed colours of an include file after the line of its "
            "#include: put the #include and its file's name on a line of their own",
            scene.filename, include.line, include.column, text)
    newline = "\r\n" if rest.endswith("\r") else "\n"
    start = len(text) if line_end < 0 else line_end + 1
    end = start
    if text.startswith(BLOCK_BEGIN, start):
        closing = text.find(BLOCK_END, start)
        if closing < 0:
            raise DdrUsageError(f"the block of colours ddrc wrote after the #include on line "
                                f"{include.line} has lost its last line '{BLOCK_END}...': "
                                "restore it or delete the block", scene.filename)
        closing_end = text.find("\n", closing)
        end = len(text) if closing_end < 0 else closing_end + 1
    return _Block(include, match.group(1), start, end, newline, {})


def _block_holding(blocks: dict[int, _Block], symbol: ColorSymbol) -> _Block | None:
    for block in blocks.values():
        if block.overrides.get(symbol.identifier or symbol.name) is symbol:
            return block
    return None


def _include_edits(text, scene, new_values, touched: set[int], blocks,
                   fitted_for) -> list[tuple[int, int, str]]:
    """The new blocks of the ``#include`` directives at the offsets ``touched``."""
    declarations = scene.included_declarations
    edits = []
    for offset in sorted(touched):
        block = blocks[offset]
        own = [d for d in declarations if d.included_by.start == offset]
        before = _block_lines(own, scene, block, {})
        after = _block_lines(own, scene, block, new_values)
        if after == before:
            continue  # the changes round to what the block already declares
        written = ""
        if after:
            device = f" fitted for {fitted_for}" if fitted_for else " fitted by ddrc"
            nl = block.newline
            # an #include on the file's last line, without a line end, gets one
            written = (("" if text[block.start - 1:block.start] == "\n" else nl)
                       + f"{BLOCK_BEGIN}{block.file}{device}{nl}" + "".join(line + nl for line in after)
                       + f"{BLOCK_END}{block.file}{nl}")
        edits.append((block.start, block.end, written))
    return edits


def _block_lines(declarations, scene: Scene, block: _Block, new_values: dict) -> list[str]:
    """The declarations the block of one #include makes at ``new_values`` (the
    block's current values where a colour has none): each colour of the include
    that differs from the include's own value, then, in the include's order,
    each later declaration computed from one of them, copied from its text."""
    visible = {d.identifier: i for i, d in enumerate(declarations) if not d.local}
    overridden: set[str] = set()
    lines = []
    for i, declaration in enumerate(declarations):
        seen_after = visible.get(declaration.identifier) == i
        if declaration.variable is not None:
            symbol = scene.colors[declaration.variable]
            current = block.overrides.get(declaration.identifier, symbol) if seen_after else symbol
            value = new_values.get(current.name, new_values.get(symbol.name, current.value))
            value = _checked_value(symbol.name, value)
            if _written(symbol, value) == _written(symbol, symbol.value):
                continue
            if not seen_after:
                hidden = "local to its file" if declaration.local else "declared again"
                raise DdrUnsupportedError(
                    f"the colour {symbol.name} changes, but the scene cannot declare it "
                    f"again: after the #include it is {hidden} (lock it with "
                    f"'// ddr: lock {symbol.name}')",
                    scene.filename, block.include.line, block.include.column)
            lines.append(f"#declare {declaration.identifier} = "
                         f"{_literal_text(symbol, value)}{_multiplier_text(symbol)};")
            overridden.add(symbol.name)
        elif seen_after and declaration.depends_on & overridden:
            if declaration.text is None:
                raise DdrUnsupportedError(
                    f"'{declaration.identifier}' is computed from a changed colour "
                    f"({', '.join(sorted(declaration.depends_on & overridden))}) by text ddrc "
                    "cannot copy (a macro's or another file's)", scene.filename,
                    block.include.line, block.include.column)
            lines.append(f"#declare {declaration.identifier} = {declaration.text}"
                         f"{';' if declaration.semicolon else ''}")
    return lines


def _multiplier_text(symbol: ColorSymbol) -> str:
    """`` * m`` for a colour declared with a multiplier: written exactly, so that
    the declaration's value is the one :func:`written_value` gives."""
    if symbol.multiplier == 1.0:
        return ""
    text = format_number(symbol.multiplier)
    return f" * {text if float(text) == symbol.multiplier else repr(symbol.multiplier)}"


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

    def __call__(self, text: str, scene: Scene, new_values: dict, **options) -> str:
        return rewrite(text, scene, new_values, **options)


sys.modules[__name__].__class__ = _CallableModule
