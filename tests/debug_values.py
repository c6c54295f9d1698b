"""The harness of the ``#debug`` value tests: one scene prints every case as a line
``case LABEL TEXT``; POV-Ray runs it once (1x1, no picture), ddrc reads it once and
keeps the ``#debug`` texts as notes; each case's text must then be the same."""
from __future__ import annotations

import os
import re
import subprocess
import tempfile
from pathlib import Path

import pytest

import ddrlang
from renderer.povray import povray_executable

_LINE = re.compile(r"^case (\w+) (.*)$")


def debug_scene(prelude: str, cases: dict[str, str]) -> str:
    """The scene: ``prelude``, then a ``#debug`` line per case, ``cases`` mapping a
    label to a string expression."""
    lines = ["#version 3.7;", "global_settings { assumed_gamma 1.0 }", prelude]
    lines += [f'#debug concat("case {label} ", {expression}, "\\n")'
              for label, expression in cases.items()]
    return "\n".join(lines) + "\n"


def _cases(lines) -> dict[str, str]:
    return {m.group(1): m.group(2) for m in map(_LINE.match, lines) if m}


def ddrc_debug_values(text: str, geometry=None) -> dict[str, str]:
    """label -> the text ddrc's reading of ``text`` printed for it (``geometry``: for
    ``trace`` and ``inside``, ddrlang.parse's)."""
    scene = ddrlang.parse(text, geometry=geometry)
    return _cases(note.split(": debug: ", 1)[-1] for note in scene.warnings)


def povray_debug_values(text: str, expected: int, library_paths=()) -> dict[str, str]:
    """label -> the text POV-Ray printed for it (skips where POV-Ray is missing); all
    ``expected`` cases must be printed."""
    exe = povray_executable()
    if exe is None:
        pytest.skip("povray is not installed")
    with tempfile.TemporaryDirectory(prefix="ddrc-debug-") as work:
        Path(work, "scene.pov").write_text(text, encoding="utf-8")
        run = subprocess.run([exe, "+Iscene.pov", "-D", "+W1", "+H1", "-F", "+WT1", "-GR", "-GS",
                              *(f"+L{path}" for path in library_paths)],
                             cwd=work, capture_output=True, text=True, timeout=120,
                             env={**os.environ, "HOME": work})
    values = _cases((run.stdout + run.stderr).splitlines())
    assert len(values) == expected, f"POV-Ray printed {len(values)} of {expected} cases"
    return values
