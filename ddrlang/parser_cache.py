"""The built parser's cache file, which lets a new process skip building lark's tables.

lark saves a parser as a pickle, and loading a pickle can run any code, so the
file is trusted only as pip and Python's own caches trust theirs: it is read
only from a folder that is the user's own, a real folder (not a link) of mode
0700, and only when the file itself is a regular file owned by the user that
nobody else may write.  It is written to a fresh temporary file in that folder
and renamed into place, so it is never half-written and never written through a
link.  A cache that fails a check or does not load is ignored, and rebuilt where
it may be.  docs/limits.md, "The parser cache".
"""
from __future__ import annotations

import hashlib
import os
import stat
import sys
import tempfile
from collections.abc import Callable

from lark import Lark

#: What a half-written cache left by a killed process is called, in the cache folder.
TEMPORARY_PREFIX = ".ddr-lark-"


def cache_folder() -> str:
    """``$XDG_CACHE_HOME/ddrc``, or ``~/.cache/ddrc``."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "ddrc")


def cached_parser(grammar: str, build: Callable[[], Lark]) -> Lark:
    """The parser of ``grammar`` from the cache when it can be trusted, else
    ``build()`` (then saved to the cache where it may be)."""
    import lark

    folder = cache_folder()
    key = hashlib.sha256(f"{grammar}\0{lark.__version__}\0{sys.version_info[:2]}".encode())
    path = os.path.join(folder, f"ddr-lark-{lark.__version__}-{key.hexdigest()[:16]}.pickle")
    if _own_private_folder(folder):
        parser = _load(path)
        if parser is not None:
            return parser
        parser = build()
        _save(parser, folder, path)
        return parser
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
            return Lark.load(f)
        except Exception:  # a truncated or stale cache: build the parser again
            return None


def _save(parser: Lark, folder: str, path: str) -> None:
    try:
        fd, temporary = tempfile.mkstemp(prefix=TEMPORARY_PREFIX, suffix=".tmp", dir=folder)
    except OSError:
        return
    try:
        with os.fdopen(fd, "wb") as f:
            parser.save(f)
        os.replace(temporary, path)
    except OSError:  # no cache this time: the next process builds the parser again
        os.unlink(temporary)
