"""The files the command writes: checked before any work, written atomically.

``-o`` and ``--report`` name files; ``--images`` a folder of the files
:data:`IMAGE_FILES`.  Each is checked up front (:func:`checked_outputs`): not
the input (``-o`` excepted: it may overwrite the scene), not another output, a
regular file or nothing where a file is meant.  A write goes to a temporary
file beside its target, named ``.NAME.ddrc-tmp-RANDOM.EXT``, which is renamed
over the target, so a target is replaced whole or not at all; a symbolic link
given as ``-o`` or ``--report`` is followed, as shell redirection does, and the
file it points to is replaced; one inside the ``--images`` folder is replaced
by the new file, never written through.  A new file gets the mode the umask
allows, a replaced one keeps its mode.  docs/limits.md.
"""
from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ddrlang.errors import DdrUsageError

#: The files ``--images`` writes into its folder.
IMAGE_FILES = ("before.exr", "after.exr", "before.png", "after.png", "clipped.png",
               "proof.png", "comparison.png", "error_vs_time.png")
#: Between a target's name and the random part of its temporary file's name.
TEMPORARY_MARK = ".ddrc-tmp-"


@dataclass(frozen=True)
class Outputs:
    """Where a run writes: the fixed scene, the report (or None) and the
    pictures' folder (or None), links already followed."""

    scene: Path
    report: Path | None
    images: Path | None


def checked_outputs(source: Path, output: str, report: str | None,
                    images: str | None) -> Outputs:
    """The outputs of a run on ``source``, or a DdrUsageError before any work."""
    scene_file = _file_target(Path(output), "output")
    report_file = _file_target(Path(report), "report") if report else None
    folder = _folder_target(Path(images)) if images else None
    written = {"output": scene_file, "report": report_file}
    if folder is not None:
        written |= {f"--images file {name}": folder / name for name in IMAGE_FILES}
    seen: dict[Path, str] = {}
    for what, path in written.items():
        if path is None:
            continue
        if what != "output" and _same_file(path, source):
            raise DdrUsageError(f"the {what} '{path}' is the input scene: it would be "
                                "overwritten", "ddrc")
        if path in seen:
            raise DdrUsageError(f"the {what} and the {seen[path]} are the same file "
                                f"'{path}'", "ddrc")
        seen[path] = what
    return Outputs(scene_file, report_file, folder)


def _file_target(path: Path, what: str) -> Path:
    """The file a write to ``path`` replaces: ``path``, or where its link points."""
    if path.is_symlink():
        target = Path(os.path.realpath(path))
        if not os.path.lexists(target):
            raise DdrUsageError(f"the {what} '{path}' is a link to '{target}', which does "
                                "not exist", "ddrc")
        path = target
    _check_replaceable(path, what)
    folder = path.parent
    if not folder.is_dir():
        raise DdrUsageError(f"cannot write the {what} '{path}': folder '{folder}' does not "
                            "exist", "ddrc")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise DdrUsageError(f"cannot write the {what} '{path}': permission denied", "ddrc")
    return Path(os.path.abspath(path))


def _check_replaceable(path: Path, what: str) -> None:
    """A DdrUsageError unless ``path`` is missing, a link, or a regular file."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return
    except OSError as err:
        raise DdrUsageError(f"cannot write the {what} '{path}': {err.strerror}", "ddrc")
    if stat.S_ISDIR(mode):
        raise DdrUsageError(f"the {what} '{path}' is a directory", "ddrc")
    if not (stat.S_ISREG(mode) or stat.S_ISLNK(mode)):
        raise DdrUsageError(f"the {what} '{path}' is not a regular file (a device, a pipe "
                            "or a socket): ddrc writes files", "ddrc")


def _folder_target(folder: Path) -> Path:
    if os.path.lexists(folder) and not folder.is_dir():
        raise DdrUsageError(f"--images '{folder}' is not a folder", "ddrc")
    if not folder.exists() and not folder.parent.is_dir():
        raise DdrUsageError(f"cannot make the --images folder '{folder}': folder "
                            f"'{folder.parent}' does not exist", "ddrc")
    for name in IMAGE_FILES:
        _check_replaceable(folder / name, f"--images file {name}")
    return Path(os.path.abspath(folder))


def _same_file(path: Path, other: Path) -> bool:
    try:
        return path.exists() and os.path.samefile(path, other)
    except OSError:
        return False


def write_atomic(path: Path, data: str | bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file beside it: never half-written."""
    def write(temporary: Path) -> None:
        if isinstance(data, bytes):
            temporary.write_bytes(data)
        else:
            temporary.write_text(data, encoding="utf-8", newline="")

    write_replacing(path, write)


def write_replacing(path: Path, write: Callable[[Path], None]) -> None:
    """``write(temporary)`` a file beside ``path``, then rename it over ``path``.

    The temporary file is removed on every way out but a kill (a signal the
    command turns into an exception included); its name ends in ``path``'s
    suffix, so that writers that choose the format by the name choose right."""
    try:
        fd, name = tempfile.mkstemp(prefix=f".{path.name}{TEMPORARY_MARK}", suffix=path.suffix,
                                    dir=path.parent)
    except OSError as err:
        raise DdrUsageError(f"cannot write '{path}': {err.strerror}", "ddrc") from None
    os.close(fd)
    temporary = Path(name)
    try:
        write(temporary)
        os.chmod(temporary, _mode_for(path))
        os.replace(temporary, path)
    except BaseException as err:
        temporary.unlink(missing_ok=True)
        if isinstance(err, OSError):
            raise DdrUsageError(f"cannot write '{path}': {err.strerror}", "ddrc") from None
        raise


def _mode_for(path: Path) -> int:
    """The mode of the file ``path`` is replacing, or what the umask gives a new
    file (a link in the ``--images`` folder is replaced by a new file)."""
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        info = None
    if info is not None and stat.S_ISREG(info.st_mode):
        return stat.S_IMODE(info.st_mode)
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask
