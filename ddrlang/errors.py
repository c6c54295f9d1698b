"""The one exception family for problems in a scene or on the command line."""
from __future__ import annotations

#: The most characters of the offending line a report shows, around the column,
#: so that an error on a very long line stays readable.
EXCERPT_WIDTH = 200
#: What marks an end of the excerpt that cuts the line.
CUT = "..."


class DdrError(Exception):
    """A problem the user must fix, with where it is.

    ``str(err)`` is the full report: ``file:line:column: message``, then the
    offending source line with a caret under the column (when the source text
    is known).
    """

    def __init__(self, message: str, filename: str = "<string>", line: int = 0,
                 column: int = 0, source: str | None = None, included_from: tuple = ()):
        self.message = message
        self.filename = filename
        self.line = line
        self.column = column
        self.source = source
        #: ``file:line:column`` of each #include that led to ``filename``, innermost first
        self.included_from = tuple(included_from)
        super().__init__(self.report())

    def report(self) -> str:
        chain = "".join(f"\n    (included from {where})" for where in self.included_from)
        return self._located() + chain

    def _located(self) -> str:
        if self.line <= 0:
            return f"{self.filename}: {self.message}"
        head = f"{self.filename}:{self.line}:{self.column}: {self.message}"
        if self.source is None:
            return head
        lines = self.source.splitlines()
        if not 1 <= self.line <= len(lines):
            return head
        text, caret_at = excerpt(lines[self.line - 1].expandtabs(1), max(self.column - 1, 0))
        return f"{head}\n    {text}\n    {' ' * caret_at}^"


def excerpt(line: str, index: int, width: int = EXCERPT_WIDTH) -> tuple[str, int]:
    """At most ``width`` characters of ``line`` around ``index`` (cut ends marked
    with :data:`CUT`) and where ``index`` falls in them."""
    if len(line) <= width:
        return line, index
    start = min(max(index - width // 2, 0), len(line) - width)
    end = start + width
    text = line[start:end]
    if start > 0:
        text = CUT + text[len(CUT):]
    if end < len(line):
        text = text[:-len(CUT)] + CUT
    return text, index - start


class DdrSyntaxError(DdrError):
    """The text is not in the language."""


class DdrNameError(DdrError):
    """An identifier is undefined, or a directive names something that is not a colour."""


class DdrTypeError(DdrError):
    """A value of the wrong kind: a float where a colour is needed, and so on."""


class DdrUnsupportedError(DdrError):
    """A POV-Ray feature that ddrc does not support."""


class DdrValueError(DdrError):
    """A value ddrc cannot accept: non-finite numbers, degenerate geometry, bad settings."""


class DdrUsageError(DdrError):
    """A bad command line or file (not a scene problem): no such file, unwritable output."""
