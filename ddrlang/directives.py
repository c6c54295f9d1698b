"""``// ddr:`` directives (docs/colours.md, "`// ddr:` directives").

A line comment whose text starts with ``ddr:`` is a directive::

    // ddr: lock A, B
    // ddr: weight A 10
    // ddr: working-space rec2020
    // ddr: ignore jitter

A directive may end with a remark in parentheses, ``// ddr: lock Brand (the logo)``.
Directives may come before the declarations they name, so they are read while
lexing (with their positions) and checked against the declared colours after
the whole file is parsed.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import NamedTuple

WORKING_SPACES = ("srgb", "p3", "adobergb", "rec2020", "crt")
KINDS = ("lock", "weight", "working-space", "vary", "ignore")

_WORD = re.compile(r"[^\s,]+")


class Word(NamedTuple):
    """One word of a directive and where it starts (1-based line and column)."""

    text: str
    line: int
    column: int


@dataclass(frozen=True)
class Directive:
    """``// ddr: KIND ARGUMENTS...``, its words checked for their kind."""

    kind: Word
    arguments: tuple[Word, ...]


class DirectiveError(Exception):
    def __init__(self, message: str, word: Word | None, line: int, column: int, kind="syntax"):
        super().__init__(message)
        self.message = message
        self.line = word.line if word else line
        self.column = word.column if word else column
        self.kind = kind


def read_directive(text: str, line: int, column: int) -> Directive | None:
    """The directive in a ``//`` comment token (``text`` includes the ``//``), or None."""
    body = text[2:]
    stripped = body.lstrip()
    if not stripped.startswith("ddr:"):
        return None
    offset = 2 + (len(body) - len(stripped)) + 4
    rest = text[offset:]
    remark = rest.find("(")
    if remark >= 0:
        rest = rest[:remark]
    words = [Word(m.group(), line, column + offset + m.start()) for m in _WORD.finditer(rest)]
    if not words:
        raise DirectiveError(f"empty ddr: directive (expected one of: {', '.join(KINDS)})",
                             None, line, column)
    kind, arguments = words[0], tuple(words[1:])
    if kind.text not in KINDS:
        raise DirectiveError(f"unknown ddr: directive '{kind.text}' "
                             f"(expected one of: {', '.join(KINDS)})", kind, line, column)
    if kind.text == "lock" and not arguments:
        raise DirectiveError("'lock' needs the names of the colours to lock", kind, line, column)
    if kind.text == "weight":
        if len(arguments) != 2:
            raise DirectiveError("'weight' needs a colour name and a number: "
                                 "// ddr: weight NAME 10", kind, line, column)
        number = arguments[1]
        try:
            value = float(number.text)
        except ValueError:
            raise DirectiveError(f"the weight '{number.text}' is not a number", number,
                                 line, column) from None
        if not math.isfinite(value) or value <= 0.0:
            raise DirectiveError(f"the weight must be a positive finite number, "
                                 f"not {number.text}", number, line, column, "value")
    if kind.text == "vary" and [a.text for a in arguments] != ["literals"]:
        raise DirectiveError("'vary' takes one word: // ddr: vary literals", kind, line, column)
    if kind.text == "ignore" and [a.text for a in arguments] != ["jitter"]:
        raise DirectiveError("'ignore' takes one word: // ddr: ignore jitter", kind, line,
                             column)
    if kind.text == "working-space":
        if len(arguments) != 1:
            raise DirectiveError("'working-space' needs one name: "
                                 f"{', '.join(WORKING_SPACES)}", kind, line, column)
        if arguments[0].text not in WORKING_SPACES:
            raise DirectiveError(f"unknown working space '{arguments[0].text}' "
                                 f"(expected one of: {', '.join(WORKING_SPACES)})",
                                 arguments[0], line, column, "name")
    return Directive(kind, arguments)
