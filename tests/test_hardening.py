"""Issue 25: extreme numbers, resource limits, output paths, the parser cache,
error excerpts and temporary files (docs/limits.md)."""
from __future__ import annotations

import os
import pickle
import stat
import subprocess
import sys
from pathlib import Path

import pytest

import ddrlang
from ddrlang import parser_cache
from ddrlang.errors import EXCERPT_WIDTH, DdrError, DdrSyntaxError

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


# ---- error excerpts (defect 7) ---------------------------------------------------------
@pytest.mark.parametrize("column, cut_start, cut_end", [
    (1, False, True), (150, True, True), (50_000, True, True), (99_990, True, False),
    (100_001, True, False),  # the end of the line
])
def test_an_error_on_a_long_line_shows_a_short_excerpt_with_the_caret_under_the_column(
        column, cut_start, cut_end):
    line = "".join(chr(ord("a") + i % 26) for i in range(100_000))
    err = DdrSyntaxError("bad", "long.ddr", 1, column, line + "\n")
    _, text, caret = str(err).splitlines()
    assert len(text) <= EXCERPT_WIDTH + 4 and len(caret) <= EXCERPT_WIDTH + 5
    at = caret.index("^") - 4
    if column <= len(line):
        assert text[4 + at] == line[column - 1]
    assert (text[4:].startswith("..."), text.endswith("...")) == (cut_start, cut_end)


def test_a_short_line_is_shown_whole():
    err = DdrError("bad", "f.ddr", 1, 3, "abcdef\n")
    assert str(err).splitlines()[1:] == ["    abcdef", "      ^"]


# ---- the parser cache (defect 9) -------------------------------------------------------
CACHE_SCRIPT = ("import ddrlang.parser as p, ddrlang.parser_cache as c, os; p._parser(); "
                "print(sorted(os.listdir(c.cache_folder())))")


def run_parser(cache_home: Path) -> subprocess.CompletedProcess:
    """Build (or load) the parser in a fresh process with ``XDG_CACHE_HOME=cache_home``."""
    return subprocess.run([sys.executable, "-c", CACHE_SCRIPT], capture_output=True, text=True,
                          env=dict(os.environ, XDG_CACHE_HOME=str(cache_home),
                                   PYTHONPATH=str(ROOT)), timeout=60, check=True)


def cache_file(cache_home: Path) -> Path:
    [path] = (cache_home / "ddrc").glob("ddr-lark-*.pickle")
    return path


class Planted:
    """A pickle that, when loaded, leaves a mark on disk."""

    def __init__(self, mark: Path):
        self.mark = mark

    def __reduce__(self):
        return (Path.touch, (self.mark,))


def test_the_cache_is_written_in_a_private_folder_and_read_by_the_next_process(tmp_path):
    run_parser(tmp_path)
    folder = tmp_path / "ddrc"
    assert stat.S_IMODE(folder.stat().st_mode) == 0o700
    assert stat.S_IMODE(cache_file(tmp_path).stat().st_mode) & 0o077 == 0
    before = cache_file(tmp_path).stat().st_mtime_ns
    run_parser(tmp_path)
    assert cache_file(tmp_path).stat().st_mtime_ns == before  # loaded, not rebuilt


@pytest.mark.parametrize("loosen", ["folder", "file"])
def test_a_planted_cache_in_a_shared_folder_is_not_loaded(tmp_path, loosen):
    run_parser(tmp_path)
    mark = tmp_path / "code-ran"
    path = cache_file(tmp_path)
    path.write_bytes(pickle.dumps(Planted(mark)))
    if loosen == "folder":
        (tmp_path / "ddrc").chmod(0o777)
    else:
        path.chmod(0o666)
    run_parser(tmp_path)
    assert not mark.exists()


def test_a_symlink_at_the_cache_path_is_neither_followed_nor_written_through(tmp_path):
    run_parser(tmp_path)
    path = cache_file(tmp_path)
    target = tmp_path / "victim"
    target.write_bytes(path.read_bytes())
    path.unlink()
    path.symlink_to(target)
    before = target.read_bytes()
    run_parser(tmp_path)
    assert target.read_bytes() == before
    assert not path.is_symlink() and path.is_file()


def test_a_bad_cache_is_ignored_and_rebuilt(tmp_path):
    run_parser(tmp_path)
    path = cache_file(tmp_path)
    path.write_bytes(b"not a pickle")
    listing = run_parser(tmp_path).stdout
    assert path.read_bytes() != b"not a pickle"
    assert parser_cache.TEMPORARY_PREFIX not in listing
    assert ddrlang.parse("sphere { 0, 1 }").objects
