"""Where numba keeps the solver's compiled kernels, and the note of their first
compilation: the user's cache (``~/.cache/ddrc/numba``), as for the renderer's
kernels (``renderer.compiled``; the stages share no module, so each names the
folder).  Every module with a numba kernel imports this before numba, which
reads its cache folder when it is first imported.
"""
from __future__ import annotations

import os
import sys

os.environ.setdefault("NUMBA_CACHE_DIR", os.path.join(
    os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"),
    "ddrc", "numba"))


def announce_first_compilation(module: str, what: str) -> None:
    """Say on stderr that ``what`` is being compiled, when numba's cache holds no
    compiled function of ``module`` (a file name prefix) yet."""
    folder = os.environ["NUMBA_CACHE_DIR"]
    if not any(name.startswith(module) for _, _, names in os.walk(folder) for name in names):
        print(f"ddrc: compiling {what} once (cached for later runs)", file=sys.stderr)
