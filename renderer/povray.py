"""Render a scene with the real POV-Ray 3.7 to linear, unclamped float pixels.

POV-Ray is the reference renderer (docs/povray-shading.md): ``+FE`` writes a half
float OpenEXR, ``-A`` traces one ray through each pixel centre, a clean
working folder and an empty ``povray.conf`` keep user settings out.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np


#: Where ddrc's picture agrees with POV-Ray's: every channel within this relative plus
#: absolute difference (the half floats of POV-Ray's EXR carry about 5e-4 relative).
AGREEMENT_RELATIVE, AGREEMENT_ABSOLUTE = 2e-3, 1e-4


def disagreeing(image: np.ndarray, reference: np.ndarray, relative: float = AGREEMENT_RELATIVE,
                absolute: float = AGREEMENT_ABSOLUTE) -> np.ndarray:
    """``(height, width)`` mask of the pixels of ``image`` where some channel differs from
    ``reference`` by more than ``relative * |reference| + absolute``.

    Examples
    --------
    >>> reference = np.full((1, 2, 3), 0.5)
    >>> disagreeing(reference + [[[0.0], [0.01]]], reference).tolist()
    [[False, True]]
    """
    return (np.abs(image - reference) > relative * np.abs(reference) + absolute).any(axis=2)


class PovrayError(RuntimeError):
    """POV-Ray is missing, or failed on a scene."""


#: The line of POV-Ray's statistics with its trace time in seconds: "Trace Time: 0 hours
#: 0 minutes 0 seconds (0.083 seconds)".
_TRACE_TIME = re.compile(r"Trace Time:[^(]*\(([0-9.]+) seconds\)")


@dataclass
class PovrayRender:
    image: np.ndarray  # (height, width, 3) float64 linear rgb
    seconds: float  # wall time of the povray process
    log: str

    @property
    def trace_seconds(self) -> float | None:
        """POV-Ray's own trace time (its statistics' "Trace Time", wall seconds of the
        render after parsing and bounding), or None where the log has no statistics
        (``render_povray(..., statistics=True)`` keeps them).

        Examples
        --------
        >>> log = "  Trace Time:       0 hours  0 minutes  1 seconds (1.127 seconds)\\n"
        >>> PovrayRender(np.zeros((1, 1, 3)), 2.0, log).trace_seconds
        1.127
        """
        found = _TRACE_TIME.search(self.log)
        return None if found is None else float(found.group(1))


def povray_executable() -> str | None:
    """Path of the ``povray`` binary, or None where it is not installed."""
    return shutil.which("povray")


def render_povray(text: str, width: int, height: int, *, antialias: bool = False,
                  include_dirs: tuple[str, ...] = (), timeout: float = 600.0,
                  statistics: bool = False) -> PovrayRender:
    """Render scene ``text`` with ``povray`` and return its linear EXR pixels;
    ``statistics``: keep POV-Ray's statistics in the log (its other messages stay off),
    which :attr:`PovrayRender.trace_seconds` reads."""
    exe = povray_executable()
    if exe is None:
        raise PovrayError("povray is not installed (Debian: apt-get install povray)")
    with tempfile.TemporaryDirectory(prefix="ddrc-povray-") as tmp:
        tmp_path = Path(tmp)
        conf = tmp_path / ".povray" / "3.7"
        conf.mkdir(parents=True)
        (conf / "povray.conf").write_text("")
        scene = tmp_path / "scene.pov"
        scene.write_text(text, encoding="utf-8")
        out = tmp_path / "out.exr"
        args = [exe, f"+I{scene.name}", f"+O{out.name}", "+FE", f"+W{width}", f"+H{height}",
                "-D", "-V", "+A0.0" if antialias else "-A"]
        # -GA turns every message stream off, and a +GS after it does not turn one on
        args += ["-GD", "-GF", "-GR", "-GW", "+GS"] if statistics else ["-GA"]
        args += [f"+L{d}" for d in include_dirs]
        env = dict(os.environ, HOME=str(tmp_path))
        start = time.perf_counter()
        proc = subprocess.run(args, cwd=tmp_path, env=env, capture_output=True, text=True,
                              timeout=timeout)
        seconds = time.perf_counter() - start
        log = proc.stdout + proc.stderr
        if proc.returncode != 0 or not out.exists():
            raise PovrayError(f"povray failed (exit {proc.returncode}):\n{log[-2000:]}")
        return PovrayRender(image=read_exr(out), seconds=seconds, log=log)


def read_exr(path) -> np.ndarray:
    """Read an EXR's first three channels as float64 ``(height, width, 3)``."""
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise PovrayError(f"cannot read {path}: {oiio.geterror()}")
    try:
        pixels = inp.read_image(0, 0, 0, 3, "float")
    finally:
        inp.close()
    return np.asarray(pixels, dtype=np.float64)
