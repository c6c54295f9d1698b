"""Where numba keeps the renderer's compiled kernels, and the note of their first
compilation.

Every module with a numba kernel imports this before numba: numba reads its cache
folder when it is first imported, and the kernels are cached per user, as the
grammar tables are (``~/.cache/ddrc/numba``, the folder of
``ddrlang.parser_cache.cache_folder``), not beside the installed package.
"""
from __future__ import annotations

import os
import sys

if "NUMBA_CACHE_DIR" not in os.environ:
    os.environ["NUMBA_CACHE_DIR"] = os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"),
        "ddrc", "numba")


def announce_first_compilation(module: str, what: str) -> None:
    """Say on stderr that ``what`` is being compiled, when numba's cache holds no
    compiled function of ``module`` (a file name prefix) yet."""
    folder = os.environ["NUMBA_CACHE_DIR"]
    cached = any(name.startswith(module) for _, _, names in os.walk(folder) for name in names)
    if not cached:
        print(f"ddrc: compiling {what} once (cached for later runs)", file=sys.stderr)
