"""The token stream: POV-Ray's directive layer, carried out while the scene is read.

POV-Ray reads a scene as one stream of tokens in which directives act at once:
``#include`` splices a file in, ``#if`` skips tokens, ``#while`` and ``#for``
read their body again, ``#macro`` records a body that a call splices in, and
``#declare`` evaluates its value and binds the name before the next token is
read.  :class:`TokenStream` does the same.  Every name it hands on carries the
value it has *when it is read* (``token.bound``), so that a loop's
``sphere { <I, 0, 0>, 1 }`` sees each value of ``I``, whenever the evaluator
gets to it.  Directive arguments are read with the directive rules of
``grammar/ddr.lark`` (``declaration``, ``condition``, ``macro_header`` ...) by a
parse of their own, which ends where its rule does.

``#fopen``, ``#read``, ``#write`` and ``#fclose`` act on files kept in memory
(ddrlang/user_files.py): ddrc never writes a file for a scene.

Limits (POV-Ray's where it has them): include files nest at most
``MAX_INCLUDE_DEPTH`` deep, macro calls ``MAX_CALL_DEPTH``, and a scene reads
at most ``MAX_TOKENS`` tokens in all, so that a loop that never ends stops with
an error instead of a hang.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from lark import Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedToken
from lark.parsers.lalr_analysis import Shift

from ddrlang.errors import (DdrError, DdrNameError, DdrSyntaxError, DdrTypeError,
                            DdrUnsupportedError, DdrValueError)
from ddrlang.expressions import type_name
from ddrlang.keywords import HINTS
from ddrlang.lexer import MAX_NAME_LENGTH, UNBOUND, SourceToken
from ddrlang.limits import COORDINATE_LIMIT
from ddrlang.scene import Function
from ddrlang.statement_shapes import END, TAKE, StatementShapes, fill
from ddrlang.user_files import MAX_WRITTEN_CHARACTERS, MODES, UNREAD, UserFile, UserFiles, formatted, written_vector

#: POV-Ray's limit on nested include files (``MAX_INCLUDE_FILES``).
MAX_INCLUDE_DEPTH = 32
#: Nested macro calls; POV-Ray has no limit of its own but its stack.
MAX_CALL_DEPTH = 500
#: Tokens read in all, loops and macro bodies counted each time they are read.
MAX_TOKENS = 50_000_000

#: mesh2's lists: read whole by :meth:`TokenStream._number_list` when they hold only numbers.
_MESH2_LISTS = frozenset({"VERTEX_VECTORS", "NORMAL_VECTORS", "FACE_INDICES", "NORMAL_INDICES"})
_NUMBER_ITEMS = frozenset({"NUMBER", "VECTOR_LITERAL", "COMMA"})
#: Read as a parse of their own (``TokenStream._parsed_triangle``).
_TRIANGLES = frozenset({"TRIANGLE", "SMOOTH_TRIANGLE"})
#: What a number list's text loses before it is split into numbers (`- 1` is `-1`).
_NUMBER_SEPARATORS = str.maketrans("<>,", "   ")
_SPACED_MINUS = re.compile(r"-[ \t\r\n]+")

#: Directives that open a block closed by ``#end``.
_OPENERS = frozenset({"if", "ifdef", "ifndef", "while", "for", "switch", "macro"})


@dataclass(eq=False)
class SourceFile:
    """A scene or include file as read: its tokens, its ``//`` comments and who included it."""

    name: str  # as messages show it
    text: str
    path: Path | None = None
    tokens: list = field(default_factory=list)
    comments: list = field(default_factory=list)
    included_at: SourceToken | None = None  # the ``#include`` that read it

    @property
    def chain(self) -> list[SourceToken]:
        """The ``#include`` directives that led here, outermost first."""
        chain, token = [], self.included_at
        while token is not None:
            chain.append(token)
            token = token.source.included_at
        return chain[::-1]

    @property
    def outermost_include(self) -> SourceToken | None:
        """The ``#include`` in the scene's own file that (through others) read this file."""
        chain = self.chain
        return chain[0] if chain else None


@dataclass(eq=False)
class Macro:
    name: str
    parameters: tuple[str, ...]
    source: SourceFile
    body: int  # index of the body's first token in source.tokens
    end: int  # index of the body's #end
    defined_at: SourceToken


@dataclass(eq=False)
class _Frame:
    """A run of tokens being read: a file, or a macro body."""

    source: SourceFile
    position: int
    end: int
    scope: dict | None  # its local names, or None (the scene's own file reads the globals)
    opened_by: SourceToken | None = None  # the #include, or the macro's name at its call
    blocks: list = field(default_factory=list)
    #: a macro's parameters given a declared name (``M(Thing)``), each with that name:
    #: POV-Ray passes them by reference, so a ``#declare`` or ``#local`` of one
    #: changes the name
    references: dict = field(default_factory=dict)

    @property
    def is_call(self) -> bool:
        return self.opened_by is not None and self.opened_by.type == "NAME"


@dataclass(eq=False)
class _Block:
    """An open ``#if``, ``#while``, ``#for`` or ``#switch``."""

    kind: str
    opened_by: SourceToken
    start: int = 0  # #while: index of the #while token (read again at #end); #for: of the body
    variable: str = ""  # #for
    last: float = 0.0
    step: float = 1.0


class TokenStream:
    """The tokens of a scene with its directives carried out (see the module docstring).

    ``lex(text, source)`` turns a file's text into SourceTokens; ``parser``
    is the lark parser of ``grammar/ddr.lark`` (with the directive rules among
    its start rules); ``evaluator`` evaluates directive arguments;
    ``search_path`` lists the folders ``#include`` looks in after the
    including file's own.
    """

    def __init__(self, lex, parser, evaluator, search_path=()):
        self.lex = lex
        self.parser = parser
        self.evaluator = evaluator
        self.search_path = [Path(p) for p in search_path]
        self.globals: dict[str, object] = {}
        self.frames: list[_Frame] = []
        #: (start rule, file, position) -> (tree, first position, end position) of a
        #: parse that read only that frame's tokens (``parse``)
        self._trees: dict[tuple, tuple] = {}
        self.shapes = StatementShapes()
        self.events = 0  # directives, macro calls and frames ended: what a kept parse may not hold
        self.read = 0
        self.files: list[SourceFile] = []
        self.notes: list[str] = []
        self.user_files = UserFiles(Path.cwd())

    def release(self) -> None:
        """Let go of what reading held (the files' tokens, the kept parses, the
        evaluator), which refer to each other: freed now, rather than by Python's
        cyclic collector walking them later."""
        for source in self.files:
            source.tokens = []
        self._trees.clear()
        self.shapes = StatementShapes()
        self.evaluator.stream = None
        self.evaluator = None

    # ---- names --------------------------------------------------------------
    def lookup(self, name: str):
        for frame in reversed(self.frames):
            if frame.scope is not None and name in frame.scope:
                return frame.scope[name]
        return self.globals.get(name, UNBOUND)

    def names(self) -> list[str]:
        seen = set(self.globals)
        for frame in self.frames:
            if frame.scope:
                seen.update(frame.scope)
        return sorted(seen)

    def bind(self, name: str, value, local: bool) -> None:
        scope = self._local_scope() if local else None
        (self.globals if scope is None else scope)[name] = value

    def rebind(self, name: str, value, below: int | None = None) -> None:
        """Give the declared ``name`` a new value where it is declared (a ``#declare``,
        ``trace``'s normal argument), looking from the frame ``below`` down (None: the
        innermost); a macro parameter passed a name passes the value on to that name
        where the macro was called."""
        for index in reversed(range(len(self.frames) if below is None else below)):
            frame = self.frames[index]
            if frame.scope is not None and name in frame.scope:
                frame.scope[name] = value
                if name in frame.references:
                    self.rebind(frame.references[name], value, index)
                return
        self.globals[name] = value

    def _local_scope(self) -> dict | None:
        frame = self._local_frame()
        return None if frame is None else frame.scope

    def _local_frame(self) -> _Frame | None:
        for frame in reversed(self.frames):
            if frame.scope is not None:
                return frame
        return None

    def undefine(self, name: str) -> None:
        for frame in reversed(self.frames):
            if frame.scope is not None and name in frame.scope:
                del frame.scope[name]
                return
        self.globals.pop(name, None)

    # ---- files ----------------------------------------------------------------
    def open_scene(self, source: SourceFile) -> None:
        if source.path is not None:
            self.user_files = UserFiles(source.path.parent)
        self._open(source, scope=None)

    def _open(self, source: SourceFile, scope, opened_by=None) -> None:
        source.tokens = self._lexed(source)
        self.files.append(source)
        self.frames.append(_Frame(source, 0, len(source.tokens), scope, opened_by))

    def _lexed(self, source: SourceFile) -> list:
        try:
            return self.lex(source.text, source, source.comments)
        except UnexpectedCharacters as err:
            err.source = source  # which file the lexer stopped in
            raise

    def find_include(self, name: str, including: SourceFile) -> Path | None:
        """The file ``name`` of an ``#include`` or ``#fopen ... read`` in ``including``:
        in its folder, then the search path; at each place a file the scene wrote
        (in memory) first."""
        for folder in self._include_folders(including):
            candidate = folder / name
            if self.user_files.has(candidate) or candidate.is_file():
                return candidate
        return None

    def _include_folders(self, including: SourceFile) -> list[Path]:
        folders = [including.path.parent] if including.path is not None else [Path.cwd()]
        return folders + self.search_path

    def read_file(self, path: Path, where) -> str:
        """The text of an include or data file: what the scene wrote there, or the disk's."""
        text = self.user_files.text(path)
        return self.evaluator.read_include(path, where) if text is None else text

    # ---- reading ----------------------------------------------------------------
    def __iter__(self):
        while True:
            token = self.next()
            if token is None:
                return
            yield token

    def raw(self) -> SourceToken | None:
        """The next token as written, directives and names untouched (None at the end)."""
        while self.frames:
            frame = self.frames[-1]
            if frame.position < frame.end:
                token = frame.source.tokens[frame.position]
                frame.position += 1
                self.read += 1
                if self.read > MAX_TOKENS:
                    raise self.error(DdrValueError, f"the scene reads more than {MAX_TOKENS:,} "
                                      "tokens: a #while or a macro that never ends?", token)
                return token
            self._close(frame)
        return None

    def peek_raw(self) -> SourceToken | None:
        """The token :meth:`raw` returns next, without reading it."""
        for frame in reversed(self.frames):
            if frame.position < frame.end:
                return frame.source.tokens[frame.position]
        return None

    def next(self, bind: bool = True) -> SourceToken | None:
        """The next token for the parser: directives carried out, macros called,
        names bound to their current values (unless not ``bind``: a block that is
        held but not evaluated needs no values)."""
        while True:
            token = self.raw()
            if token is None:
                return None
            kind = token.type
            if kind == "DIRECTIVE":
                self.directive(token)
                continue
            if kind == "NAME":
                value = self.lookup(token.value)
                if isinstance(value, Macro):
                    self.call(value, token)
                    continue
                if isinstance(value, Function) and self._called(token):
                    return _rebound(token, value, "FUNCTION")
                if bind:  # a copy: a loop or macro body reads the same token again
                    token = _rebound(token, value)
            elif kind == "OTHER_KEYWORD":
                upcoming = self.peek_raw()
                if upcoming is not None and (upcoming.type == "LBRACE" or (
                        token.value == "function" and upcoming.type == "PAREN_OPEN")):
                    return self._other_block(token)
                if token.value in FUNCTION_LANGUAGE_WORDS and self._called(token):
                    return _rebound(token, None, "FUNCTION")
            elif kind == "FUNCTION" and token.value in COMPLEX_FUNCTIONS and \
                    not self._called(token):
                return _rebound(token, None, "OTHER_KEYWORD")  # `julia_fractal { ... sin }`
            elif kind == "INVALID" or kind == "LONG_NAME":
                raise unreadable_token_error(token)
            elif kind in _TRIANGLES and bind:
                return self._parsed_triangle(token) or token
            elif kind in _MESH2_LISTS and bind:
                return self._number_list(token) or self._entry_list(token) or token
            return token

    def _number_list(self, keyword: SourceToken) -> SourceToken | None:
        """``vertex_vectors { 3, <0, 0, 0>, <1, 0, 0> <0, 1, 0> }`` read whole, as one
        NUMBER_LIST token bound to ``(value, token)`` of its count and each entry:
        a mesh2 of 100,000 vectors then costs no parse.  None (the list is parsed as
        any other) unless the list is only number and vector literals of one file,
        each finite and within ddrlang.limits.COORDINATE_LIMIT."""
        frame = self.frames[-1]
        tokens, start = frame.source.tokens, frame.position
        if start + 1 >= frame.end or tokens[start].type != "LBRACE" or \
                tokens[start + 1].type != "NUMBER":
            return None
        end = start + 1
        while end < frame.end and tokens[end].type in _NUMBER_ITEMS:
            end += 1
        if end >= frame.end or tokens[end].type != "RBRACE":
            return None
        items = [t for t in tokens[start + 1:end] if t.type != "COMMA"]
        text = _SPACED_MINUS.sub("-", " ".join(items).translate(_NUMBER_SEPARATORS))
        numbers = [float(n) for n in text.split()]
        if any(not abs(n) <= COORDINATE_LIMIT for n in numbers):  # the parse says which
            return None
        entries, at = [], 0
        for item in items:
            if item.type == "NUMBER":
                entries.append((numbers[at], item))
                at += 1
            else:  # a VECTOR_LITERAL: three numbers
                entries.append((tuple(numbers[at:at + 3]), item))
                at += 3
        closing = tokens[end]
        frame.position = end + 1
        self.read += end + 1 - start
        listed = type(keyword)._future_new(
            "NUMBER_LIST", keyword.value, keyword.start_pos, keyword.line, keyword.column,
            closing.end_line, closing.end_column, closing.end_pos)
        listed.bound = entries
        return listed

    def _parsed_triangle(self, keyword: SourceToken) -> SourceToken | None:
        """``triangle { ... }`` or ``smooth_triangle { ... }`` parsed on its own, as one
        PARSED_TRIANGLE token bound to its tree: a mesh built in a loop (a triangle per
        pixel) then replays each triangle's parse (``parse``) instead of feeding its
        tokens to the mesh's.  None unless ``{`` follows the keyword."""
        opening = self.peek_raw()
        if opening is None or opening.type != "LBRACE":
            return None
        frame = self.frames[-1]
        position = frame.position - 1 if frame.source.tokens[frame.position - 1] is keyword \
            else None
        tree = self.parse("triangle", first=(keyword,), cache_from=position)
        last = last_token_of(tree)
        parsed = spanning("PARSED_TRIANGLE", keyword, last)
        parsed.bound = tree
        return parsed

    def _entry_list(self, keyword: SourceToken) -> SourceToken | None:
        """A mesh2 list with expressions, loops or macros in it (``face_indices { N
        #while (I < N) <A[I], B[I], C[I]> ... #end }``) read entry by entry: each entry
        is its own parse, which a loop replays without a parse (``parse``), and is
        evaluated at once (its names are bound as they are read, so the value is the
        same as later); one NUMBER_LIST token as :meth:`_number_list` makes.  None
        unless ``{`` follows the keyword."""
        opening = self.peek_raw()
        if opening is None or opening.type != "LBRACE":
            return None
        self.raw()
        entries, closing = [], opening
        while True:
            upcoming = self.peek_raw()
            if upcoming is None:
                raise self.error(DdrSyntaxError, f"'{keyword}' without its closing '}}' (the "
                                 "file ends first)", keyword)
            kind = upcoming.type
            if kind in ("COMMA", "RBRACE", "DIRECTIVE") or (
                    kind == "NAME" and isinstance(self.lookup(upcoming.value), Macro)):
                token = self.raw()
                if kind == "RBRACE":
                    closing = token
                    break
                if kind == "DIRECTIVE":
                    self.directive(token)
                elif kind == "NAME":
                    self.call(self.lookup(token.value), token)
                continue
            entry = self.parse("mesh2_entry").children[0]
            entries.append((self.evaluator.expr(entry), entry))
        if not entries:
            raise self.error(DdrSyntaxError, f"'{keyword}' needs its count and entries",
                             closing)
        listed = spanning("NUMBER_LIST", keyword, closing)
        listed.bound = entries
        return listed

    def _called(self, token: SourceToken) -> bool:
        """Whether ``token`` (a declared function, ``internal``) is called: ``(`` follows
        it."""
        upcoming = self.peek_raw()
        return upcoming is not None and upcoming.type == "PAREN_OPEN"

    def _other_block(self, keyword: SourceToken) -> SourceToken:
        """``keyword { ... }`` read whole, its directives carried out, as one OTHER_BLOCK
        token (a block of POV-Ray's that ddrc holds but does not model: its contents
        cost no parse).  The tokens of a ``function``, a function's ``pattern`` and a
        ``spline`` (:data:`HELD_BLOCKS`) are kept, their names bound as they are now
        (POV-Ray reads a function's declared values as it reads the function), as
        ``bound``: the evaluator parses them (``function_definition``,
        ``pattern_definition``, ``spline_definition``)."""
        depth, last = 0, keyword
        held = [keyword] if keyword.value in HELD_BLOCKS else None
        if held is not None:
            self.events += 1  # the tokens hold values of this moment: no replay
        while True:
            token = self.next(bind=held is not None)
            if token is None:
                raise self.error(DdrSyntaxError, f"'{keyword}' without its closing '}}' (the "
                                 "file ends first)", keyword)
            last = token
            if held is not None:  # u and v: parameters there (POV-Ray's registers x, y)
                held.append(_rebound(token, UNBOUND, "NAME") if token.type in ("U", "V")
                            else token)
            if token.type in ("LBRACE", "PAREN_OPEN"):  # function (x, y) { ... }
                depth += 1
            elif token.type in ("RBRACE", "PAREN_CLOSE"):
                depth -= 1
                if depth == 0 and token.type == "RBRACE":
                    break
        block = spanning("OTHER_BLOCK", keyword, last)
        block.bound = held
        return block

    def _close(self, frame: _Frame) -> None:
        self.events += 1
        if frame.blocks:
            block = frame.blocks[-1]
            raise self.error(DdrSyntaxError, f"#{block.kind} without its #end (the file ends "
                              "first)", block.opened_by)
        self.frames.pop()

    # ---- sub-parses -----------------------------------------------------------
    def parse(self, start: str, first=(), cache_from: int | None = None):
        """The tree of ``start`` read from the stream: it ends where the rule can end
        and the next token cannot continue it (or is a directive).

        A loop or a macro reads the same tokens again and again: a parse that read
        its tokens straight from one file or macro body, without a directive or a
        macro call among them, is kept, and the same tokens give the same tree (its
        names bound anew) without a parse.  ``cache_from`` is the position of
        ``first``'s token in the current frame, when the caller read it raw.
        """
        frame = self.frames[-1] if self.frames else None
        if frame is not None and cache_from is None and not first:
            cache_from = frame.position
        key = None if frame is None or cache_from is None else (
            start, id(frame.source), cache_from)
        if key is not None and key in self._trees:
            tree = self._replay(frame, *self._trees[key], read_first=bool(first))
            if tree is not None:
                return tree
        events = self.events
        tree = self._parse(start, first)
        if key is not None and self.events == events and self.frames and self.frames[-1] is frame:
            self._trees[key] = (tree, cache_from, frame.position, _rebind_plan(tree))
        return tree

    def _replay(self, frame, tree, start: int, end: int, plan, read_first: bool):
        """``tree`` again for the tokens ``start:end`` of ``frame``, its names bound to
        their current values; None if a name is now a macro (the tokens mean more)."""
        if frame.position != start + read_first:
            return None
        fresh = self._rebind(tree, plan)
        if fresh is not None:
            frame.position = end
            self.read += end - start
        return fresh

    def _rebind(self, tree, plan):
        """``tree`` with its names bound anew: the nodes that hold a name (``plan``,
        of :func:`_rebind_plan`) copied, the others shared; None if a name is now a
        macro."""
        copies: dict[int, Tree] = {}
        for node, slots in plan:
            children = list(node.children)
            for index, is_name in slots:
                child = children[index]
                if is_name:
                    value = self.lookup(child.value)
                    # a macro, or a name that is now (or no longer) a declared function
                    # called: the tokens mean another tree
                    if isinstance(value, Macro) or (
                            isinstance(value, Function) != (child.type == "FUNCTION")):
                        return None
                    children[index] = _rebound(child, value)
                else:
                    children[index] = copies[id(child)]
            copies[id(node)] = Tree(node.data, children, node._meta)
        return copies.get(id(tree), tree)

    def _parse(self, start: str, first):
        """The statement of ``start`` that begins with the tokens ``first``: from a
        statement of the same shape if one was parsed (ddrlang.statement_shapes),
        else from the parser, which records its shape."""
        tokens = list(first)
        node = self.shapes.walk(start, tokens)
        while node is not None:
            upcoming = self.peek_raw()
            decision = node.decisions.get(None if upcoming is None else upcoming.type)
            if decision is None:
                break
            if decision == END:
                return fill(node.form, tokens)
            token = self.next()
            if token is None:
                break
            tokens.append(token)
            node = node.children.get(token.type)
        return self._parse_with_parser(start, tokens)

    def _parse_with_parser(self, start: str, tokens: list):
        interactive = self.parser.parse_interactive(start=start)
        stack = interactive.parser_state.state_stack
        conf = interactive.parser_state.parse_conf
        states = conf.states
        for token in tokens:
            feed(interactive, token)
        decisions = {}  # prefix length -> (upcoming kind, decision), for the shapes
        while True:
            upcoming = self.peek_raw()
            # the rule goes on with a token that continues it; where it may end, a name
            # is not bound (nor a macro called) before the rule's own effect, such as a
            # #declare's binding, has happened; a directive ends a rule that may end
            if upcoming is None:
                decisions[len(tokens)] = (None, END)
                break
            kind = upcoming.type
            action = states[stack[-1]].get(kind)
            continues = action is not None and kind != "DIRECTIVE" and (
                action[0] is Shift or can_take(conf, stack, kind))
            if not continues and can_take(conf, stack, "$END"):
                decisions[len(tokens)] = (kind, END)
                break
            decisions[len(tokens)] = (kind, TAKE)
            token = self.next()
            if token is None:
                decisions = None  # the stream ended behind directives: not a shape's end
                break
            feed(interactive, token)
            tokens.append(token)
        tree = feed_end(interactive, tokens[-1] if tokens else None)
        if decisions is not None:
            self.shapes.record(start, tokens, decisions, tree)
        return tree

    # ---- directives -----------------------------------------------------------
    def directive(self, token: SourceToken) -> None:
        word = token.value[1:].strip()
        self.events += 1
        handler = self._handlers.get(word)
        if handler is None:
            raise self.error(DdrSyntaxError, f"unknown directive '#{word}'", token)
        handler(token)

    @cached_property
    def _handlers(self) -> dict:
        return {"declare": self._declare, "local": self._local, "undef": self._undef,
                "include": self._include, "version": self._version, "debug": self._debug,
                "warning": self._warning, "error": self._error_directive, "if": self._if,
                "ifdef": self._ifdef, "ifndef": self._ifndef, "else": self._else,
                "elseif": self._elseif, "end": self._end, "while": self._while,
                "for": self._for, "break": self._break, "switch": self._switch,
                "case": self._case, "range": self._range, "macro": self._macro,
                "default": self._default, "fopen": self._fopen, "fclose": self._fclose,
                "read": self._read, "write": self._write}

    def _default(self, token) -> None:
        self.evaluator.set_default(self.parse("default_settings"))

    def error(self, cls, message: str, where) -> DdrError:
        return at_token(cls, message, where)

    def _declare(self, token, local=False) -> None:
        self._skip_deprecation()
        name = self.raw()
        if name is not None and name.type == "LONG_NAME":
            raise unreadable_token_error(name)
        if name is None or name.type != "NAME":
            raise self.error(DdrSyntaxError, f"{token.value} needs a name to declare",
                              name or token)
        position = self.frames[-1].position - 1
        # a #local binds where it stands, even when its value ends inside a macro's
        # body (`#local P = F(x)` where F ends with `Q;`)
        frame = self._local_frame() if local else None
        depth = len(self.frames)  # the name is the one seen here (Parse_Declare looks it up
        # before the value), not a macro's that the value calls and is still inside
        name = _rebound(name, self.lookup(name.value))
        tree = self.parse("declaration", first=(name,), cache_from=position)
        value = self.evaluator.declare(name, tree.children[2], local=local)
        if not local and isinstance(name.bound, Function) and isinstance(value, Function):
            raise self.error(DdrValueError, f"{name} is a function already: POV-Ray does "
                             "not declare a function again (#undef it first)", name)
        if len(tree.children) < 4 and self.evaluator.needs_semicolon(value):
            raise self.error(DdrSyntaxError, f"missing ';' after a {token.value} of "
                             "a float, vector or colour (POV-Ray 3.5 and later need it)",
                             self.peek_raw() or last_token_of(tree))
        target = tree.children[0]
        if isinstance(target, Tree):  # A[i] = ...: the array the name holds now takes it
            self.evaluator.assign_element(target, value)
        elif frame is not None:
            frame.scope[name.value] = value
            if name.value in frame.references:  # a #local of it changes that name too
                below = next(k for k, f in enumerate(self.frames) if f is frame)
                self.rebind(frame.references[name.value], value, below)
        else:  # a #declare changes the name where it is seen (a macro's local), as POV-Ray
            self.rebind(name.value, value, min(depth, len(self.frames)))

    def _skip_deprecation(self) -> None:
        """``#declare deprecated [once] "message" Name = ...``: ddrc notes nothing of it."""
        word = self.peek_raw()
        if word is not None and word.value == "deprecated":
            self.raw()
            if (self.peek_raw() or word).value == "once":
                self.raw()
            if (self.peek_raw() or word).type == "STRING":
                self.raw()

    def _local(self, token) -> None:
        self._declare(token, local=True)

    def _undef(self, token) -> None:
        name = self.raw()
        if name is None or name.type != "NAME":
            raise self.error(DdrSyntaxError, "#undef needs a name", name or token)
        self.undefine(name.value)

    def _include(self, token) -> None:
        tree = self.parse("include_file")
        name = self.evaluator.string_value(tree.children[0])
        including = token.source
        path = self.find_include(name, including)
        if path is None:
            where = ", ".join(str(p) for p in
                              ([including.path.parent] if including.path else []) + self.search_path)
            raise self.error(DdrNameError, f"cannot find the include file '{name}' (looked in "
                              f"{where or 'no folder'}; add folders with --library-path)", token)
        if len(token.source.chain) + 1 > MAX_INCLUDE_DEPTH:
            raise self.error(DdrValueError, f"include files nest more than {MAX_INCLUDE_DEPTH} "
                              "deep (an #include of itself?)", token)
        text = self.read_file(path, token)
        self._open(SourceFile(str(path), text, path, included_at=token), scope={},
                   opened_by=token)

    def _version(self, token) -> None:
        tree = self.parse("version_number")
        self.evaluator.set_version(tree.children[0])

    def _debug(self, token) -> None:
        self.notes.append(self._message(token))

    def _warning(self, token) -> None:
        self.notes.append(self._message(token))

    def _error_directive(self, token) -> None:
        raise self.error(DdrValueError, f"#error: {self._message(token, bare=True)}", token)

    def _message(self, token, bare=False) -> str:
        tree = self.parse("message")
        text = self.evaluator.string_value(tree.children[0]).rstrip("\n")
        if bare:
            return text
        source = token.source
        return f"{source.name}:{token.line}:{token.column}: {token.value[1:].strip()}: {text}"

    # -- conditionals
    def _condition(self) -> bool:
        return self.evaluator.truth(self.parse("condition").children[1])

    def _if(self, token) -> None:
        self._branch(token, self._condition())

    def _ifdef(self, token) -> None:
        self._branch(token, self._defined())

    def _ifndef(self, token) -> None:
        self._branch(token, not self._defined())

    def _defined(self) -> bool:
        # read raw: the name of a macro is not a call here
        open_paren, name = self.raw(), self.raw()
        upcoming = self.peek_raw()
        indices = None
        if name is not None and name.type == "NAME" and upcoming is not None \
                and upcoming.type == "LSQB":  # #ifdef (A[i]): whether the element has a value
            indices = self.parse("indices")
        close = self.raw()
        for got, kind in ((open_paren, "PAREN_OPEN"), (name, "NAME"), (close, "PAREN_CLOSE")):
            if got is None or got.type != kind:
                raise self.error(DdrSyntaxError, "#ifdef and #ifndef take a name in "
                                  "parentheses: #ifdef (Name), #ifdef (A[i])", got or open_paren)
        value = self.lookup(name.value)
        if indices is None or value is UNBOUND:
            return value is not UNBOUND
        return self.evaluator.defined_element(_rebound(name, value), indices)

    def _branch(self, token, taken: bool) -> None:
        frame = self.frames[-1]  # the #if's own (a condition may call a macro)
        while not taken:
            stop = self._skip(token, ("else", "elseif"))
            if stop == "end":
                return
            taken = True if stop == "else" else self._condition()
        frame.blocks.append(_Block("if", token))

    def _else(self, token) -> None:
        block = self._current_block(token, ("if", "switch"))
        if block.kind == "if":
            self._skip(token, ())
            self.frames[-1].blocks.pop()
        else:
            block.last = 1.0  # a case ran: the #else is not taken

    def _elseif(self, token) -> None:
        self._current_block(token, ("if",))
        self._skip(token, ())
        self.frames[-1].blocks.pop()

    def _end(self, token) -> None:
        frame = self.frames[-1]
        if not frame.blocks:
            raise self.error(DdrSyntaxError, "#end without an #if, #while, #for, #switch or "
                              "#macro to close", token)
        block = frame.blocks.pop()
        if block.kind == "while":
            frame.position = block.start  # read the #while again
        elif block.kind == "for":
            value = self.evaluator.float_value(self.lookup(block.variable), token) + block.step
            if (value <= block.last) if block.step > 0 else (value >= block.last):
                self.bind(block.variable, value, local=self._local_scope() is not None)
                frame.position = block.start
                frame.blocks.append(block)

    # -- loops
    def _while(self, token) -> None:
        frame = self.frames[-1]
        start = frame.position - 1
        if self._condition():
            frame.blocks.append(_Block("while", token, start=start))
        else:
            self._skip(token, ())

    def _for(self, token) -> None:
        tree = self.parse("for_header")
        name = tree.children[1]
        values = [self.evaluator.float_of(node) for node in tree.children[2:]
                  if not (isinstance(node, Token) and node.type == "PAREN_CLOSE")]
        first, last = values[0], values[1]
        step = values[2] if len(values) > 2 else 1.0
        if step == 0.0:
            raise self.error(DdrValueError, "#for with a step of 0 never ends", token)
        local = self._local_scope() is not None
        self.bind(name.value, first, local)
        if (first <= last) if step > 0 else (first >= last):
            frame = self.frames[-1]
            frame.blocks.append(_Block("for", token, start=frame.position, variable=name.value,
                                       last=last, step=step))
        else:
            self._skip(token, ())

    def _break(self, token) -> None:
        frame = self.frames[-1]
        block = self._current_block(token, ("switch", "while", "for", "if"))
        # leave every #if inside the loop or switch that the #break ends
        while block.kind == "if":
            self._skip(token, ())
            frame.blocks.pop()
            block = self._current_block(token, ("switch", "while", "for", "if"))
        self._skip(token, ())
        frame.blocks.pop()

    # -- #switch: the first #case or #range that matches runs until #break
    def _switch(self, token) -> None:
        value = self._condition_value()
        block = _Block("switch", token, step=value)
        self.frames[-1].blocks.append(block)
        self._next_case(token, block)

    def _condition_value(self) -> float:
        return self.evaluator.float_of(self.parse("condition").children[1])

    def _next_case(self, token, block) -> None:
        while True:
            stop = self._skip(token, ("case", "range", "else"))
            if stop == "end":
                self.frames[-1].blocks.pop()
                return
            if stop == "else":
                return
            if stop == "case":
                if self._condition_value() == block.step:
                    block.last = 1.0
                    return
            else:
                tree = self.parse("range_header")
                low, high = (self.evaluator.float_of(n) for n in tree.children[1:3])
                if low <= block.step <= high:
                    block.last = 1.0
                    return

    def _case(self, token) -> None:  # a later #case in a running case: POV-Ray falls through
        self._current_block(token, ("switch",))
        self.parse("condition")

    def _range(self, token) -> None:
        self._current_block(token, ("switch",))
        self.parse("range_header")

    # -- macros
    def _macro(self, token) -> None:
        name = self.raw()
        if name is None or name.type != "NAME":
            raise self.error(DdrSyntaxError, "#macro needs a name", name or token)
        tree = self.parse("macro_header", first=(name,), cache_from=self.frames[-1].position - 1)
        parameters = tuple(str(t) for t in tree.children[2:] if isinstance(t, Token)
                           and t.type == "NAME")
        frame = self.frames[-1]
        body = frame.position
        self._skip(token, ())
        macro = Macro(name.value, parameters, frame.source, body, frame.position - 1, token)
        self.bind(name.value, macro, local=False)

    def call(self, macro: Macro, token: SourceToken) -> None:
        opening = self.peek_raw()
        if opening is None or opening.type != "PAREN_OPEN":
            raise self.error(DdrSyntaxError, f"the macro '{macro.name}' needs its arguments "
                              f"in parentheses: {macro.name}({', '.join(macro.parameters)})",
                              token)
        tree = self.parse("macro_arguments")
        arguments = [node for node in tree.children
                     if not (isinstance(node, Token) and node.type in ("PAREN_OPEN", "PAREN_CLOSE"))]
        if len(arguments) != len(macro.parameters):
            raise self.error(DdrValueError, f"the macro '{macro.name}' takes "
                              f"{len(macro.parameters)} argument(s), not {len(arguments)}", token)
        scope = {name: self.evaluator.value_of(node)
                 for name, node in zip(macro.parameters, arguments)}
        if sum(1 for f in self.frames if f.is_call) >= MAX_CALL_DEPTH:
            raise self.error(DdrValueError, f"macro calls nest more than {MAX_CALL_DEPTH} deep "
                              f"(does '{macro.name}' call itself without end?)", token)
        self.events += 1
        references = {name: str(node) for name, node, before in zip(
                          macro.parameters, arguments, tree.children)
                      if _bare_name(node, before)}
        self.frames.append(_Frame(macro.source, macro.body, macro.end, scope, token,
                                  references=references))

    # -- files, in memory (ddrlang/user_files.py)
    def _fopen(self, token) -> None:
        identifier = self.raw()
        if identifier is None or identifier.type != "NAME":
            raise self.error(DdrSyntaxError, "#fopen needs a file identifier: "
                             "#fopen F \"name\" read", identifier or token)
        name = self.evaluator.string_value(self.parse("include_file").children[0])
        mode = self.raw()
        if mode is None or mode.value not in MODES:
            raise self.error(DdrSyntaxError, "#fopen needs read, write or append after the "
                             "file's name", mode or token)
        if mode.value == "read":
            path = self.find_include(name, token.source)
            if path is None:
                where = ", ".join(str(p) for p in self._include_folders(token.source))
                raise self.error(DdrNameError, f"cannot find the file '{name}' to read "
                                 f"(looked in {where})", token)
            data = SourceFile(str(path), self.read_file(path, token), path, included_at=token)
            handle = UserFile(identifier.value, path, "read", self._lexed(data))
        else:
            handle = self.user_files.open_for_writing(identifier.value, name,
                                                      mode.value == "append")
        self.globals[identifier.value] = handle  # POV-Ray's file identifiers are global

    def _fclose(self, token) -> None:
        identifier = self.raw()
        if identifier is None or identifier.type != "NAME":
            raise self.error(DdrSyntaxError, "#fclose needs a file identifier", identifier or token)
        if isinstance(self.globals.get(identifier.value), UserFile):
            del self.globals[identifier.value]

    def _file_argument(self, token) -> UserFile:
        """The open file named by ``(F`` after ``#read`` or ``#write``."""
        opening, identifier = self.raw(), self.raw()
        for got, kind in ((opening, "PAREN_OPEN"), (identifier, "NAME")):
            if got is None or got.type != kind:
                raise self.error(DdrSyntaxError, f"{token.value} takes a file identifier and "
                                 f"its values in parentheses: {token.value} (F, ...)",
                                 got or token)
        handle = self.lookup(identifier.value)
        if not isinstance(handle, UserFile):
            raise self.error(DdrNameError, f"'{identifier}' is not an open file (#fopen "
                             "opens one)", identifier)
        return handle

    def _read(self, token) -> None:
        handle = self._file_argument(token)
        if handle.writes:
            raise self.error(DdrValueError, f"cannot #read from '{handle.identifier}': it "
                             f"is open for writing", token)
        targets = []
        while True:
            item = self.raw()
            if item is None or item.type not in ("NAME", "COMMA", "PAREN_CLOSE"):
                raise self.error(DdrSyntaxError, "#read reads into names: #read (F, A, B)",
                                 item or token)
            if item.type == "PAREN_CLOSE":
                break
            if item.type == "NAME":
                targets.append(item.value)
        ended = False
        for target in targets:
            value, ended = self._read_value(handle)
            if value is not None:
                self.rebind(target, value)  # a name not declared yet becomes a global
            elif self.lookup(target) is UNBOUND:
                self.globals[target] = UNREAD
            if ended:
                break
        if ended and self.globals.get(handle.identifier) is handle:
            del self.globals[handle.identifier]  # closed at its end, as in POV-Ray

    def _read_value(self, handle: UserFile):
        """The next value of a file open for reading, and whether the file ends after
        it (None and True at its end).  The token after a value is read with it, a
        comma or not: POV-Ray 3.7 loses one that is not a comma."""
        tokens = handle.tokens
        if handle.position >= len(tokens):
            return None, True
        first = tokens[handle.position]
        handle.position += 1
        if first.type in ("NUMBER", "MINUS", "PLUS"):
            value = self._data_float(handle, first)
        elif first.type == "VECTOR_LITERAL":
            value = self.evaluator.vector_literal(first)
        elif first.type == "STRING":
            value = self.evaluator.string_of(first)
        elif first.type == "VEC_OPEN":
            value = self._data_vector(handle, first)
        else:
            raise self.error(DdrSyntaxError, f"#read expected a float, a vector or a string "
                             f"in '{handle.path.name}', found '{first}'", first)
        if handle.position >= len(tokens):
            return value, True
        # POV-Ray 3.7 takes the token after a value: a comma, or else a token it loses
        handle.position += 1
        return value, False

    def _data_float(self, handle: UserFile, first) -> float:
        number, sign = first, 1.0
        if first.type in ("MINUS", "PLUS"):
            sign = -1.0 if first.type == "MINUS" else 1.0
            number = handle.tokens[handle.position] if handle.position < len(handle.tokens) \
                else first
            handle.position += 1
        if number.type != "NUMBER":
            raise self.error(DdrSyntaxError, f"#read expected a number in "
                             f"'{handle.path.name}', found '{number}'", number)
        return sign * self.evaluator.parsenumber_text(number.value, number)

    def _data_vector(self, handle: UserFile, opening):
        components = []
        while True:
            if handle.position >= len(handle.tokens):
                raise self.error(DdrSyntaxError, f"a vector in '{handle.path.name}' without "
                                 "its closing '>'", opening)
            item = handle.tokens[handle.position]
            handle.position += 1
            if item.type == "VEC_CLOSE":
                break
            if item.type != "COMMA":
                components.append(self._data_float(handle, item))
        if len(components) not in (2, 3):
            raise self.error(DdrUnsupportedError if len(components) in (4, 5) else
                             DdrSyntaxError, f"#read of a vector of {len(components)} "
                             "components: ddrc reads vectors of 2 or 3", opening)
        return tuple(components + [0.0] * (3 - len(components)))

    def _write(self, token) -> None:
        handle = self._file_argument(token)
        if not handle.writes:
            raise self.error(DdrValueError, f"cannot #write to '{handle.identifier}': it is "
                             "open for reading", token)
        tree = self.parse("write_arguments")
        for node in tree.children:
            if not (isinstance(node, Token) and node.type == "PAREN_CLOSE") and \
                    not self.user_files.write(handle, self._written_text(node)):
                raise self.error(DdrValueError, f"the scene writes more than "
                                 f"{MAX_WRITTEN_CHARACTERS >> 20} MiB to its files, which ddrc "
                                 "holds in memory (docs/limits.md)", token)

    def _written_text(self, node) -> str:
        """One item of ``#write`` as POV-Ray writes it."""
        value = self.evaluator.expr(node)
        if isinstance(value, str):
            return value
        if isinstance(value, float):
            return formatted(value)
        if isinstance(value, tuple):
            return written_vector(value)
        raise self.error(DdrTypeError, "#write writes strings, floats and vectors, not "
                         f"{type_name(value)} (as in POV-Ray)", node)

    # -- the structure of blocks
    def _current_block(self, token, kinds) -> _Block:
        blocks = self.frames[-1].blocks
        if not blocks or blocks[-1].kind not in kinds:
            raise self.error(DdrSyntaxError, f"{token.value} outside "
                              f"{' or '.join('#' + k for k in kinds)}", token)
        return blocks[-1]

    def _skip(self, opened_by, stops) -> str:
        """Skip tokens of the current frame to the #end that closes ``opened_by``'s block
        (returns "end", its position after it) or to one of ``stops`` at the same depth
        (returns that word, its position after it)."""
        frame = self.frames[-1]
        tokens, depth = frame.source.tokens, 0
        while frame.position < frame.end:
            token = tokens[frame.position]
            frame.position += 1
            self.read += 1
            if token.type != "DIRECTIVE":
                continue
            word = token.value[1:].strip()
            if word in _OPENERS:
                depth += 1
            elif word == "end":
                if depth == 0:
                    return "end"
                depth -= 1
            elif depth == 0 and word in stops:
                return word
        ends = "macro" if frame.is_call else "file"
        raise self.error(DdrSyntaxError, f"{opened_by.value} without its #end (the {ends} "
                         "ends first)", opened_by)


def unreadable_token_error(token) -> DdrError:
    """A POV-Ray keyword ddrc does not read, or a character that starts no token."""
    if token.type == "LONG_NAME":
        return at_token(DdrSyntaxError, f"an identifier of {len(token)} characters: POV-Ray's "
                        f"longest is {MAX_NAME_LENGTH}", token)
    if token.type == "INVALID":
        char = str(token)
        if char.isprintable():
            message = f"unexpected character '{char}'"
        else:
            message = f"unexpected character U+{ord(char):04X} (binary data, not a scene)"
        return at_token(DdrSyntaxError, message, token)
    message = f"POV-Ray feature '{token}' is not supported by ddrc"
    hint = HINTS.get(str(token))
    if hint:
        message += f" ({hint})"
    return at_token(DdrUnsupportedError, message, token)


def at_token(cls, message: str, token) -> DdrError:
    """A ``cls`` error at ``token``, in its file, with the #includes that led there."""
    source = getattr(token, "source", None)
    if source is None:
        return cls(message, "<string>", getattr(token, "line", 0) or 0,
                   getattr(token, "column", 0) or 0)
    chain = tuple(f"{t.source.name}:{t.line}:{t.column}" for t in reversed(source.chain))
    return cls(message, source.name, token.line or 0, token.column or 0, source.text, chain)


#: The blocks read whole whose tokens the evaluator parses (the function language and
#: splines, which are functions of one parameter).
HELD_BLOCKS = frozenset({"function", "pattern", "spline"})
#: Words of the function language that are calls there (``internal(61)``): read as a
#: FUNCTION before ``(``, as a built-in function's name is.
FUNCTION_LANGUAGE_WORDS = frozenset({"internal"})
#: The functions a hypercomplex julia_fractal iterates, named on their own there: words of
#: POV-Ray's (OTHER_KEYWORD) unless ``(`` follows.
COMPLEX_FUNCTIONS = frozenset("exp ln sin asin cos acos tan atan sinh asinh cosh acosh tanh "
                              "atanh".split())


def spanning(kind: str, keyword: SourceToken, last: SourceToken) -> SourceToken:
    """A token of ``kind`` from ``keyword`` to ``last`` (to the keyword's own end when
    ``last`` is in another file), that stands for what was read between them."""
    same_file = last.source is keyword.source
    return type(keyword)._future_new(
        kind, keyword.value, keyword.start_pos, keyword.line, keyword.column,
        last.end_line if same_file else keyword.end_line,
        last.end_column if same_file else keyword.end_column,
        last.end_pos if same_file else keyword.end_pos)


def _rebound(token: SourceToken, value, kind: str | None = None) -> SourceToken:
    """A copy of ``token`` bound to ``value`` (of terminal ``kind``, if given)."""
    copy = type(token)._future_new(kind or token.type, token.value, token.start_pos, token.line,
                                   token.column, token.end_line, token.end_column, token.end_pos)
    copy.bound = value
    return copy


def _rebind_plan(tree) -> list:
    """What :meth:`TokenStream._rebind` copies of ``tree``: each node that holds a name
    (directly or below it), children before parents, with the slots of its children
    to replace (``(index, is_name)``: a name to bind, or a node copied before).  Found
    without recursion: a sum of thousands of terms is a tree as deep."""
    order, todo = [], [tree]
    while todo:  # every subtree, parents before children
        node = todo.pop()
        order.append(node)
        todo.extend(child for child in node.children if isinstance(child, Tree))
    holds_name: set[int] = set()
    plan = []
    for node in reversed(order):  # children before parents
        slots = [(index, not isinstance(child, Tree))
                 for index, child in enumerate(node.children)
                 if (id(child) in holds_name if isinstance(child, Tree)
                     else child.type == "NAME" or isinstance(getattr(child, "bound", None), Function))]
        if slots:
            holds_name.add(id(node))
            plan.append((node, slots))
    return plan


def _bare_name(argument, before) -> bool:
    """Whether a macro's ``argument`` is a name alone (``M(Thing)``, not ``M(+Thing)``,
    whose unary plus the parse drops): nothing but a comma and blanks between it and
    the node ``before`` it."""
    if not (isinstance(argument, Token) and argument.type == "NAME"):
        return False
    previous = last_token_of(before)
    source = getattr(argument, "source", None)
    if source is None or getattr(previous, "source", None) is not source:
        return False
    return source.text[previous.end_pos:argument.start_pos].strip() in ("", ",")


def last_token_of(tree):
    while isinstance(tree, Tree):
        tree = tree.children[-1]
    return tree


def can_take(conf, stack: list, terminal: str) -> bool:
    """Whether an LALR parser with state stack ``stack`` shifts ``terminal`` (or, for
    ``$END``, accepts) after the reductions it would make first: the parse table's
    lookaheads alone also allow a terminal that a reduction then refuses."""
    states = conf.states
    action = states[stack[-1]].get(terminal)
    if action is None:
        return False
    if action[0] is Shift:
        return True
    stack = list(stack)
    while True:
        action = states[stack[-1]].get(terminal)
        if action is None:
            return False
        kind, rule = action
        if kind is Shift:
            return True
        size = len(rule.expansion)
        if size:
            del stack[-size:]
        _, state = states[stack[-1]][rule.origin.name]
        if state == conf.end_state:
            return terminal == "$END"
        stack.append(state)


def feed(interactive, token) -> None:
    """Feed ``token`` to a lark interactive parser; a token it cannot take raises
    lark's UnexpectedToken, which knows the parser (for its ``accepts``)."""
    try:
        interactive.feed_token(token)
    except UnexpectedToken as err:
        err.interactive_parser = interactive
        raise


def feed_end(interactive, last):
    """The tree, once the end is fed (positioned after ``last``, the last token)."""
    end = Token.new_borrow_pos("$END", "", last) if last is not None else Token("$END", "", 0, 1, 1)
    try:
        return interactive.feed_token(end)
    except UnexpectedToken as err:
        err.interactive_parser = interactive
        raise
