"""The front end: .ddr text -> :class:`~ddrlang.scene.Scene`.

``grammar/ddr.lark`` defines the syntax; lark's LALR(1) parser, fed by
:class:`~ddrlang.lexer.DdrLexer`, builds the tree (the parser is built once per
process, on first use); the :class:`~ddrlang.evaluate.Evaluator` turns it into
the Scene; the ``// ddr:`` directives the lexer collected are applied last.
Every problem is a :class:`~ddrlang.errors.DdrError` with file, line and column.
"""
from __future__ import annotations

import os
import stat
import threading
from pathlib import Path

from lark import Lark, Token, UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.exceptions import UnexpectedEOF

from ddrlang.directives import Directive, DirectiveError, read_directive
from ddrlang.errors import (DdrError, DdrNameError, DdrSyntaxError, DdrUnsupportedError,
                            DdrUsageError, DdrValueError)
from ddrlang.evaluate import Evaluator
from ddrlang.keywords import DIRECTIVE_HINTS, HINTS
from ddrlang.parser_cache import cached_parser
from ddrlang.lexer import DdrLexer, NestedComment, UnsupportedKeyword, last_comments
from ddrlang.scene import Scene
from ddrlang import syntax_messages

__all__ = ["parse", "load"]

#: The largest scene file ddrc reads: far beyond any scene written by hand or
#: exported, and small enough to parse in memory.
MAX_SCENE_BYTES = 64 << 20

_lark: Lark | None = None
_lock = threading.Lock()


def _parser() -> Lark:
    global _lark
    with _lock:
        if _lark is None:
            from grammar import grammar_text
            # the built tables are kept in a cache file named by the grammar's hash,
            # so that a new process does not build them again (ddrlang.parser_cache)
            text = grammar_text()
            _lark = cached_parser(text, lambda: Lark(text, parser="lalr", lexer=DdrLexer,
                                                     maybe_placeholders=False))
        return _lark


def parse(text: str, filename: str = "<string>", width: int = 320, height: int = 240) -> Scene:
    """Parse and evaluate a .ddr scene.  Raises :class:`~ddrlang.errors.DdrError`."""
    if not isinstance(text, str):
        raise DdrUsageError(f"the scene must be text, not {type(text).__name__}", filename)
    if width < 1 or height < 1:
        raise DdrUsageError(f"the image size must be at least 1x1, not {width}x{height}",
                            filename)
    _check_text(text, filename)
    parser = _parser()
    try:
        tree = parser.parse(text)
    except UnsupportedKeyword as err:
        if err.token.type == "HASH_DIRECTIVE":
            raise unsupported_directive_error(err.token, filename, text) from None
        raise unsupported_keyword_error(err.token, filename, text) from None
    except NestedComment as err:
        raise DdrUnsupportedError("a '/*' inside a '/* */' comment: POV-Ray nests block "
                                  "comments and ddrc does not, so the scene is ambiguous",
                                  filename, err.line, err.column, text) from None
    except UnexpectedInput as err:
        raise syntax_error(err, text, filename) from None
    comments = last_comments()
    if not tree.children:
        raise DdrValueError("the scene is empty (it has no statements)", filename)
    try:
        evaluator = Evaluator(text, filename, width, height)
        scene = evaluator.scene(tree)
    except RecursionError:
        raise DdrValueError("the scene nests expressions or objects too deeply", filename,
                            1, 1, text) from None
    apply_directives(scene, comments, text, filename)
    if not evaluator.version_seen:
        scene.warnings.append(f"{filename}: warning: no '#version 3.7;' (POV-Ray then "
                              "renders with different gamma handling)")
    return scene


def read_text(path) -> str:
    """The text of the scene file ``path``.  A missing or unreadable file, one that
    is not a regular file or is larger than :data:`MAX_SCENE_BYTES`, is a
    DdrUsageError; a file that is not UTF-8 a DdrSyntaxError at the first bad byte."""
    filename = str(path)
    try:
        # without blocking, so that a pipe is refused rather than waited on
        with os.fdopen(os.open(path, os.O_RDONLY | os.O_NONBLOCK), "rb") as f:
            info = os.fstat(f.fileno())
            if not stat.S_ISREG(info.st_mode):
                raise DdrUsageError("the scene is not a regular file (a folder, a device or "
                                    "a pipe): ddrc reads scene files", filename)
            data = f.read(MAX_SCENE_BYTES + 1)
    except OSError as err:
        reason = (err.strerror or str(err)).lower()
        raise DdrUsageError(f"cannot read the scene: {reason}", filename) from None
    if len(data) > MAX_SCENE_BYTES:
        raise DdrUsageError(f"the scene is larger than {MAX_SCENE_BYTES >> 20} MiB, the most "
                            "ddrc reads (docs/limits.md)", filename)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data[:err.start].count(b"\n") + 1
        column = err.start - (data.rfind(b"\n", 0, err.start) + 1) + 1
        raise DdrSyntaxError(f"the file is not UTF-8 text (byte 0x{data[err.start]:02x})",
                             filename, line, column,
                             data.decode("utf-8", errors="replace")) from None


def load(path, width: int = 320, height: int = 240) -> Scene:
    """Read and parse a scene file (:func:`read_text`, then :func:`parse`).

    Examples
    --------
    >>> import ddrlang
    >>> scene = ddrlang.load("examples/saturated.ddr")
    >>> sorted(scene.colors)[:3], len(scene.objects)
    (['Blue', 'Floor', 'Green'], 4)
    """
    return parse(read_text(path), filename=str(path), width=width, height=height)


def _check_text(text: str, filename: str) -> None:
    if not text.strip():
        raise DdrValueError("the scene is empty", filename)
    bad = text.find("\x00")
    if bad >= 0:
        line = text.count("\n", 0, bad) + 1
        column = bad - (text.rfind("\n", 0, bad) + 1) + 1
        raise DdrSyntaxError("the file contains NUL bytes (binary data, not a scene)",
                             filename, line, column, text.replace("\x00", " "))


# ---- errors -------------------------------------------------------------------------
def unsupported_keyword_error(token: Token, filename: str, text: str) -> DdrError:
    message = f"POV-Ray feature '{token}' is not supported by ddrc"
    hint = HINTS.get(str(token))
    if hint:
        message += f" ({hint})"
    return DdrUnsupportedError(message, filename, token.line, token.column, text)


def unsupported_directive_error(token: Token, filename: str, text: str) -> DdrError:
    word = "#" + token[1:].strip()
    message = f"POV-Ray feature '{word}' is not supported by ddrc"
    hint = DIRECTIVE_HINTS.get(word)
    if hint:
        message += f" ({hint})"
    return DdrUnsupportedError(message, filename, token.line, token.column, text)


def syntax_error(err: UnexpectedInput, text: str, filename: str) -> DdrError:
    if isinstance(err, UnexpectedCharacters):
        char = text[err.pos_in_stream] if err.pos_in_stream < len(text) else ""
        if text.startswith("/*", err.pos_in_stream):
            message = "a '/*' comment that is never closed with '*/'"
        elif char == "#":
            message = "a '#' that does not start a directive (#declare or #version)"
        elif char.isprintable():
            message = f"unexpected character '{char}'"
        else:
            message = f"unexpected character U+{ord(char):04X} (binary data, not a scene)"
        return DdrSyntaxError(message, filename, err.line, err.column, text)
    example = syntax_messages.explain(err, _parser())
    if isinstance(err, UnexpectedEOF) or (isinstance(err, UnexpectedToken)
                                          and err.token.type == "$END"):
        found = "end of file"
        line, column = _end_position(text)
    else:
        found = syntax_messages.describe_token(err.token)
        line, column = err.line, err.column
    if example:
        message = f"{example} (found {found})"
    else:
        # `accepts` (what the parser really takes here) is sharper than LALR's `expected`
        acceptable = getattr(err, "accepts", None) or getattr(err, "expected", set())
        expected = syntax_messages.describe_expected(acceptable, _parser())
        message = f"unexpected {found}"
        if expected:
            message += f"; expected {expected}"
    return DdrSyntaxError(message, filename, line, column, text)


def _end_position(text: str) -> tuple[int, int]:
    stripped = text.rstrip()
    line = stripped.count("\n") + 1
    column = len(stripped) - (stripped.rfind("\n") + 1) + 1
    return line, column


# ---- directives -----------------------------------------------------------------------
def apply_directives(scene: Scene, comments: list[Token], text: str, filename: str) -> None:
    directives: list[Directive] = []
    for token in comments:
        try:
            directive = read_directive(str(token), token.line, token.column)
        except DirectiveError as err:
            cls = DdrValueError if err.kind == "value" else (
                DdrNameError if err.kind == "name" else DdrSyntaxError)
            raise cls(err.message, filename, err.line, err.column, text) from None
        if directive is not None:
            directives.append(directive)
    for directive in directives:
        kind = directive.kind.text
        if kind == "working-space":
            scene.working_space = directive.arguments[0].text
            continue
        names = directive.arguments if kind == "lock" else directive.arguments[:1]
        for word in names:
            symbol = scene.colors.get(word.text)
            if symbol is None:
                raise DdrNameError(_not_a_colour(word.text, scene), filename, word.line,
                                   word.column, text)
            if kind == "lock":
                symbol.locked = True
            else:
                symbol.weight = float(directive.arguments[1].text)


def _not_a_colour(name: str, scene: Scene) -> str:
    import difflib
    close = difflib.get_close_matches(name, list(scene.colors), n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    return f"'{name}' is not a declared colour{hint}"
