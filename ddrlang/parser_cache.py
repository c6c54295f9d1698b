"""The built parser's cache file, which lets a new process skip building lark's tables.

lark saves a parser as a pickle, and loading a pickle can run any code, so the
file is trusted only as pip and Python's own caches trust theirs: it is read
only from a folder that is the user's own, a real folder (not a link) of mode
0700, and only when the file itself is a regular file owned by the user that
nobody else may write.  It is written to a fresh temporary file in that folder
and renamed into place, so it is never half-written and never written through a
link.  A cache that fails a check or does not load is ignored, and rebuilt where
it may be.  docs/limits.md, "The parser cache".

The file holds lark's own save of the parser, except that its rules and
terminals and its parse table are pickled as the built objects
(:class:`_TablePickler`).  lark's save writes the table's ~10^5 actions as
numbers that ``Lark.load`` turns back into objects one by one, most of a warm
start-up; unpickling the objects takes a tenth of that.  The table is handed
back to lark through its ``_plugins`` hook for the LALR parser
(:class:`_PickledTableParser`).
"""
from __future__ import annotations

import hashlib
import os
import pickle
import stat
import sys
import tempfile
import time
from collections.abc import Callable

from lark import Lark
from lark.grammar import Rule
from lark.lexer import TerminalDef
from lark.parsers.lalr_analysis import Action, IntParseTable, Reduce, Shift
from lark.parsers.lalr_parser import LALR_Parser, _Parser
from lark.utils import SerializeMemoizer

#: What a half-written cache left by a killed process is called, in the cache folder.
TEMPORARY_PREFIX = ".ddr-lark-"
#: The layout of the cache file, part of its name: a file of another layout is never read.
FORMAT = 3
#: A cache file of another grammar (an older ddrc, another checkout) unused for this
#: long is removed when a new one is written.
STALE_SECONDS = 30 * 24 * 3600


def cache_folder() -> str:
    """``$XDG_CACHE_HOME/ddrc``, or ``~/.cache/ddrc``."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "ddrc")


def cached_parser(grammar: str, build: Callable[[], Lark]) -> Lark:
    """The parser of ``grammar`` from the cache when it can be trusted, else
    ``build()`` (then saved to the cache where it may be)."""
    import lark

    folder = cache_folder()
    key = hashlib.sha256(
        f"{grammar}\0{lark.__version__}\0{sys.version_info[:2]}\0{FORMAT}".encode())
    path = os.path.join(folder, f"ddr-lark-{lark.__version__}-{key.hexdigest()[:16]}.pickle")
    if _own_private_folder(folder):
        parser = _load(path)
        if parser is not None:
            return parser
        parser = _build_announced(build)
        _save(parser, folder, path)
        return parser
    return _build_announced(build)


def _build_announced(build: Callable[[], Lark]) -> Lark:
    """``build()``, said on stderr first: it takes seconds, once per grammar."""
    print("ddrc: building the grammar's parse table once (cached for later runs)",
          file=sys.stderr)
    return build()


def _own_private_folder(folder: str) -> bool:
    """True when ``folder`` (made if missing) is a real folder of this user's that
    only the user may use."""
    try:
        os.makedirs(folder, mode=0o700, exist_ok=True)
        info = os.lstat(folder)
    except OSError:
        return False
    return (stat.S_ISDIR(info.st_mode) and info.st_uid == os.getuid()
            and stat.S_IMODE(info.st_mode) & 0o077 == 0)


def _load(path: str) -> Lark | None:
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    except OSError:
        return None
    with os.fdopen(fd, "rb") as f:
        info = os.fstat(f.fileno())
        if not (stat.S_ISREG(info.st_mode) and info.st_uid == os.getuid()
                and stat.S_IMODE(info.st_mode) & 0o022 == 0):
            return None
        try:
            saved = pickle.load(f)
            return Lark._load_from_dict(saved["data"], saved["memo"],
                                        _plugins={"LALR_Parser": _PickledTableParser})
        except Exception:  # a truncated or foreign cache: build the parser again
            return None


def _save(parser: Lark, folder: str, path: str) -> None:
    try:
        fd, temporary = tempfile.mkstemp(prefix=TEMPORARY_PREFIX, suffix=".tmp", dir=folder)
    except OSError:
        return
    try:
        with os.fdopen(fd, "wb") as f:
            _TablePickler(f, protocol=pickle.HIGHEST_PROTOCOL).dump(_saved(parser))
        os.replace(temporary, path)
    except OSError:  # no cache this time: the next process builds the parser again
        os.unlink(temporary)
        return
    _remove_stale(folder, path)


def _remove_stale(folder: str, current: str) -> None:
    """Remove this module's files in ``folder`` other than ``current`` (cache files
    and the temporaries of killed processes) last read or written more than
    ``STALE_SECONDS`` ago."""
    now = time.time()
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return
    for entry in entries:
        ours = ((entry.name.startswith("ddr-lark-") and entry.name.endswith(".pickle"))
                or (entry.name.startswith(TEMPORARY_PREFIX) and entry.name.endswith(".tmp")))
        if not ours or entry.path == current:
            continue
        try:
            info = entry.stat(follow_symlinks=False)
            if (stat.S_ISREG(info.st_mode) and info.st_uid == os.getuid()
                    and now - max(info.st_atime, info.st_mtime) > STALE_SECONDS):
                os.unlink(entry.path)
        except OSError:  # gone already, or not ours to remove
            continue


def _saved(parser: Lark) -> dict:
    """What the cache file holds: lark's save of ``parser`` with its rules and
    terminals as themselves (lark's own save writes each as a dict, which its
    load turns back into an object), and the built parse table, its equal
    actions made one object (the pickle then writes each once), in place of
    lark's numbered table.  The table's rules are the objects of the rules'
    list, so lark's callbacks, keyed by those, are found by identity."""
    memo = SerializeMemoizer([TerminalDef, Rule])
    data = parser.serialize(memo)
    table = parser.parser.parser._parse_table
    shared: dict[tuple, tuple] = {}
    states = {state: {token: shared.setdefault(action, action) for token, action in actions.items()}
              for state, actions in table.states.items()}
    data["parser"]["parser"] = IntParseTable(states, table.start_states, table.end_states)
    return {"data": data, "memo": memo.memoized.reversed()}


def _action_named(name: str) -> Action:
    """lark's action of that name: the table's actions are compared by identity."""
    return {"Shift": Shift, "Reduce": Reduce}[name]


class _TablePickler(pickle.Pickler):
    """Pickles lark's two actions by name, and a rule by its constructor, so that
    its hash is computed again in the loading process (str hashes differ between
    processes, and a rule keeps the hash it was made with)."""

    def reducer_override(self, obj):
        if isinstance(obj, Action):
            return _action_named, (obj.name,)
        if isinstance(obj, Rule):
            return Rule, (obj.origin, obj.expansion, obj.order, obj.alias, obj.options)
        return NotImplemented


class _PickledTableParser(LALR_Parser):
    """lark's LALR parser made from the pickled table of :func:`_saved`."""

    @classmethod
    def deserialize(cls, table, memo, callbacks, debug=False):
        parser = cls.__new__(cls)
        parser._parse_table = table
        parser.parser = _Parser(table, callbacks, debug)
        return parser
