"""The declarations include files make, as the rewrite needs them (language.md, "Includes").

When a colour declared in an include file changes, the rewrite declares its new
value in the scene file after the ``#include``.  What the include computed from
the old value (colors.inc's ``#declare Gray50 = White*0.50;``) keeps the old
value in POV-Ray unless it is declared again from its own text after the new
one.  The evaluator records, as it reads them, the declarations include files
make (``Scene.included_declarations``, built by :func:`declaration_of`): the
name, the colour variables the value is computed from, and the value's text.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from ddrlang.expressions import ColorValue
from ddrlang.scene import Color, Span

__all__ = ["IncludedDeclaration", "declaration_of"]


@dataclass(frozen=True)
class IncludedDeclaration:
    """One ``#declare`` (or ``#local``) read from an include file, in reading order."""

    identifier: str  # the name as written
    included_by: Span  # the #include in the scene's own file that (through others) read it
    variable: str | None  # the colour variable's name in Scene.colors, when it declares one
    depends_on: frozenset[str]  # names of the colour variables its value is computed from
    text: str | None  # the value's source text (None when it is not one run of one file)
    semicolon: bool  # POV-Ray needs ';' after it (a float, vector or colour)
    local: bool  # a #local: not visible after the include


def declaration_of(evaluator, name_token, value, variable: str | None,
                   local: bool) -> IncludedDeclaration | None:
    """The record of ``#declare NAME = value`` just read, when an include file made it
    (``variable``: the colour variable it made, if any); None for the scene file's own."""
    source = name_token.source
    include = source.outermost_include if source is not None else None
    if include is None:
        return None
    depends_on = frozenset(evaluator.symbols[sid].name for sid in _symbol_ids(value)
                           if evaluator.symbols[sid].declared)
    return IncludedDeclaration(
        identifier=str(name_token), included_by=evaluator.span_of_token(include),
        variable=variable, depends_on=depends_on,
        text=_value_text(evaluator.stream, name_token),
        semicolon=evaluator.needs_semicolon(value), local=local)


def _value_text(stream, name_token) -> str | None:
    """The text of the declared value: from after the ``=`` to the last token the
    declaration read (its ``;`` left out), or None when the declaration was read in
    a macro's body (its text names the macro's parameters) or did not end in the
    file its name is in."""
    frame = stream.frames[-1] if stream is not None and stream.frames else None
    source = name_token.source
    if frame is None or frame.is_call or frame.source is not source or frame.position == 0:
        return None
    last = source.tokens[frame.position - 1]
    equals = source.text.find("=", name_token.end_pos)
    if equals < 0 or last.end_pos <= equals:
        return None
    text = source.text[equals + 1:last.end_pos].strip()
    return text[:-1].rstrip() if text.endswith(";") else text


def _symbol_ids(value) -> set[int]:
    """The ids of the symbols a declared value (a colour, pigment, finish, texture,
    object, or anything holding them) is computed from."""
    if isinstance(value, (Color, ColorValue)):
        return {key for _, key in value.terms if isinstance(key, int)}
    if isinstance(value, Mapping):
        value = tuple(value.values())
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        value = tuple(getattr(value, f.name) for f in dataclasses.fields(value))
    if isinstance(value, (tuple, list)):
        return set().union(*(_symbol_ids(item) for item in value))
    return set()
