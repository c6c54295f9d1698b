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

from lark import Lark, Token, Tree, UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.exceptions import UnexpectedEOF

from ddrlang.directives import Directive, DirectiveError, read_directive
from ddrlang.errors import (DdrError, DdrNameError, DdrSyntaxError, DdrUnsupportedError,
                            DdrUsageError, DdrValueError)
from ddrlang.evaluate import Evaluator
from ddrlang.lexer import DdrLexer, NestedComment
from ddrlang.parser_cache import cached_parser
from ddrlang.scene import Geometry, Scene, collector_paused
from ddrlang.lexer import token_class_for
from ddrlang.stream import SourceFile, TokenStream, at_token, unreadable_token_error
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
                                                     start=START_RULES,
                                                     maybe_placeholders=False))
        return _lark


#: The grammar's rules a parse may start from: the scene, and each directive's arguments.
START_RULES = ["top_statement", "directive", "declaration", "condition", "include_file",
               "version_number", "message", "default_settings", "for_header", "range_header", "macro_header",
               "indices",
               "macro_arguments", "write_arguments", "mesh2_entry", "triangle",
               "function_definition", "pattern_definition", "spline_definition"]

_lexers: dict[int, DdrLexer] = {}


def _lexer() -> DdrLexer:
    """The lexer of the grammar's terminals (one per parser)."""
    parser = _parser()
    lexer = _lexers.get(id(parser))
    if lexer is None:
        lexer = _lexers[id(parser)] = DdrLexer(parser.lexer_conf)
    return lexer


def parse(text: str, filename: str = "<string>", width: int = 320, height: int = 240, *,
          library_paths=None, vary_literals: bool = False,
          geometry: Geometry | None = None) -> Scene:
    """Parse and evaluate a scene.  Raises :class:`~ddrlang.errors.DdrError`.

    ``#include`` looks for a file in the including file's folder, then in
    ``library_paths`` (default: :func:`default_library_paths`, the installed
    POV-Ray's own).  ``filename`` names the scene in messages; when it is a
    file's path, its folder is where the scene's own includes are found.
    ``vary_literals`` (or ``// ddr: vary literals`` in the scene) makes every
    inline colour literal of numbers in the scene's own file a colour variable.
    ``geometry`` intersects objects for ``trace`` and ``inside``
    (:class:`~ddrlang.scene.Geometry`: ddrc passes its renderer's); without one
    they are a DdrUnsupportedError where the scene calls them.
    """
    if not isinstance(text, str):
        raise DdrUsageError(f"the scene must be text, not {type(text).__name__}", filename)
    if width < 1 or height < 1:
        raise DdrUsageError(f"the image size must be at least 1x1, not {width}x{height}",
                            filename)
    _check_text(text, filename)
    paths = default_library_paths() if library_paths is None else list(library_paths)
    source = SourceFile(filename, text, Path(filename) if filename != "<string>" else None)
    evaluator = Evaluator(source, width, height, vary_literals=vary_literals, geometry=geometry)
    try:
        with collector_paused():
            directives = read_scene(source, evaluator, paths)
    except NestedComment as err:
        raise DdrUnsupportedError("a '/*' inside a '/* */' comment: POV-Ray nests block "
                                  "comments and ddrc does not, so the scene is ambiguous",
                                  filename, err.line, err.column, text) from None
    except UnexpectedInput as err:
        raise syntax_error(err, source) from None
    except RecursionError:
        raise DdrValueError("the scene nests expressions or objects too deeply", filename,
                            1, 1, text) from None
    if not evaluator.statements and not evaluator.stream.files[1:] and not evaluator.declared_any:
        raise DdrValueError("the scene is empty (it has no statements)", filename)
    try:
        scene = evaluator.scene()
    except RecursionError:
        raise DdrValueError("the scene nests expressions or objects too deeply", filename,
                            1, 1, text) from None
    apply_directives(scene, directives, text, filename)
    scene.warnings.extend(evaluator.stream.notes)
    evaluator.stream.release()
    if not evaluator.version_seen:
        scene.warnings.append(f"{filename}: warning: no '#version 3.7;' (POV-Ray's light "
                              f"then follows {scene.settings.gamma.reason})")
    return scene


def read_scene(source: SourceFile, evaluator: Evaluator, library_paths) -> list[Directive]:
    """Read ``source``, its directives carried out, and have ``evaluator`` carry out
    each statement as it ends (lark's UnexpectedInput for a syntax error); the
    scene file's ``// ddr:`` directives, read before its first statement."""
    stream = TokenStream(_lexer().lex, _parser(), evaluator, library_paths)
    evaluator.stream = stream
    stream.open_scene(source)
    directives = read_directives(source.comments, source.text, source.name)
    if any(directive.kind.text == "vary" for directive in directives):
        evaluator.vary_literals = True  # it changes how the statements are read
    if any(directive.kind.text == "ignore" for directive in directives):
        evaluator.unjittered = True  # the area lights' jitter is left out as they are read
    while True:
        frame = stream.frames[-1] if stream.frames else None
        token = stream.next()
        if token is None:
            return directives
        # a statement's first token read straight from its file: the parse may be kept
        position = frame.position - 1 if (frame is not None and stream.frames
                                           and stream.frames[-1] is frame and frame.position
                                           and frame.source.tokens[frame.position - 1] is token
                                           ) else None
        tree = stream.parse("top_statement", first=(token,), cache_from=position)
        evaluator.statement(tree.children[0])


def default_library_paths() -> list[Path]:
    """The ``Library_Path`` folders of the installed POV-Ray's povray.ini (the user's
    own ``~/.povray/3.7/povray.ini`` first, then the system's), as POV-Ray searches
    them; empty when there is none."""
    candidates = [Path.home() / ".povray" / "3.7" / "povray.ini",
                  Path("/etc/povray/3.7/povray.ini"), Path("/usr/local/etc/povray/3.7/povray.ini")]
    folders: list[Path] = []
    for ini in candidates:
        try:
            lines = ini.read_text(encoding="utf-8", errors="replace").splitlines()
        except OSError:
            continue
        for line in lines:
            key, _, value = line.partition("=")
            if key.strip().lower() == "library_path" and value.strip():
                folder = Path(value.strip().strip('"').replace("%HOME%", str(Path.home())))
                if folder not in folders:
                    folders.append(folder)
    return folders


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


def load(path, width: int = 320, height: int = 240, *, library_paths=None,
         vary_literals: bool = False, geometry: Geometry | None = None) -> Scene:
    """Read and parse a scene file (:func:`read_text`, then :func:`parse`).

    Examples
    --------
    >>> import ddrlang
    >>> scene = ddrlang.load("examples/saturated.pov")
    >>> sorted(scene.colors)[:3], len(scene.objects)
    (['Blue', 'Floor', 'Green'], 4)
    """
    return parse(read_text(path), filename=str(path), width=width, height=height,
                 library_paths=library_paths, vary_literals=vary_literals, geometry=geometry)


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
def syntax_error(err: UnexpectedInput, scene: SourceFile) -> DdrError:
    if isinstance(err, UnexpectedCharacters):
        source = getattr(err, "source", scene)
        text = source.text
        char = text[err.pos_in_stream] if err.pos_in_stream < len(text) else ""
        message = ("a '/*' comment that is never closed with '*/'"
                   if text.startswith("/*", err.pos_in_stream) else f"unexpected character '{char}'")
        where = token_class_for(source)("INVALID", char, err.pos_in_stream, err.line, err.column)
        return at_token(DdrSyntaxError, message, where)
    token = err.token
    if token.type == "OTHER_KEYWORD":  # a word of POV-Ray's that ddrc does not read here
        return unreadable_token_error(token)
    example = syntax_messages.explain(err, _parser(), _raw_parse)
    if isinstance(err, UnexpectedEOF) or token.type == "$END":
        found = "end of file"
        source = getattr(token, "source", None) or scene
        line, column = _end_position(source.text)
        where = token_class_for(source)("$END", "", 0, line, column)
    else:
        found = syntax_messages.describe_token(token)
        where = token
    if example:
        message = f"{example} (found {found})"
    else:
        # `accepts` (what the parser really takes here) is sharper than LALR's `expected`
        acceptable = getattr(err, "accepts", None) or getattr(err, "expected", set())
        expected = syntax_messages.describe_expected(acceptable, _parser())
        message = f"unexpected {found}"
        if expected:
            message += f"; expected {expected}"
    return at_token(DdrSyntaxError, message, where)


def _raw_parse(text: str):
    """Parse an example of a mistake as a scene is parsed, raising lark's own error."""
    source = SourceFile("<example>", text)
    read_scene(source, Evaluator(source, 320, 240), [])


def _end_position(text: str) -> tuple[int, int]:
    stripped = text.rstrip()
    line = stripped.count("\n") + 1
    column = len(stripped) - (stripped.rfind("\n") + 1) + 1
    return line, column


# ---- directives -----------------------------------------------------------------------
def read_directives(comments: list[Token], text: str, filename: str) -> list[Directive]:
    """The ``// ddr:`` directives among ``comments``; a DdrError for a bad one."""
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
    return directives


def apply_directives(scene: Scene, directives: list[Directive], text: str,
                     filename: str) -> None:
    for directive in directives:
        kind = directive.kind.text
        if kind == "working-space":
            scene.working_space = directive.arguments[0].text
            continue
        if kind in ("vary", "ignore"):  # carried out while the scene was read (Evaluator)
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
