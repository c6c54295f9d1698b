"""Issue 25: extreme numbers, resource limits, output paths, the parser cache,
error excerpts and temporary files (docs/limits.md)."""
from __future__ import annotations

import os
import pickle
import re
import stat
import subprocess
import sys
from pathlib import Path

import pytest

import ddrlang
from ddrlang import parser_cache
from ddrlang.errors import EXCERPT_WIDTH, DdrError, DdrSyntaxError
from ddrlang.parser import MAX_SCENE_BYTES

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


@pytest.mark.parametrize("spoil", [
    lambda data: b"not a pickle",
    lambda data: data[:len(data) // 2],  # a write cut short
    lambda data: pickle.dumps({"data": {}, "memo": {}}),  # a pickle of another layout
])
def test_a_bad_cache_is_ignored_and_rebuilt(tmp_path, spoil):
    run_parser(tmp_path)
    path = cache_file(tmp_path)
    good = path.read_bytes()
    bad = spoil(good)
    path.write_bytes(bad)
    rebuilt = run_parser(tmp_path)
    assert path.read_bytes() != bad
    assert parser_cache.TEMPORARY_PREFIX not in rebuilt.stdout
    assert "building the grammar's parse table once" in rebuilt.stderr
    assert ddrlang.parse("sphere { 0, 1 }").objects


def test_writing_a_cache_removes_the_caches_of_other_grammars_unused_for_a_month(tmp_path):
    folder = tmp_path / "ddrc"
    folder.mkdir(mode=0o700)
    month_ago = parser_cache.STALE_SECONDS + 3600
    files = {name: folder / name for name in (
        "ddr-lark-1.3.1-0000000000000000.pickle", ".ddr-lark-killed.tmp",  # stale: removed
        "ddr-lark-1.3.1-1111111111111111.pickle",  # another grammar in use: kept
        "notes.pickle")}  # not the cache's: kept
    for name, path in files.items():
        path.write_bytes(b"x")
        if name != "ddr-lark-1.3.1-1111111111111111.pickle":
            old = path.stat().st_mtime - month_ago
            os.utime(path, (old, old))
    listing = run_parser(tmp_path).stdout
    assert "ddr-lark-1.3.1-0000000000000000.pickle" not in listing
    assert ".ddr-lark-killed.tmp" not in listing
    assert "ddr-lark-1.3.1-1111111111111111.pickle" in listing and "notes.pickle" in listing
    assert cache_file_count(tmp_path) == 2  # the one in use and the new one


def cache_file_count(cache_home: Path) -> int:
    return len(list((cache_home / "ddrc").glob("ddr-lark-*.pickle")))


#: Prints what the parser makes of each example and of a scene with a syntax error.
SCENES_SCRIPT = """
import sys, ddrlang
from pathlib import Path
for path in sorted(Path("examples").glob("*.pov")):
    print(path, repr(ddrlang.load(path)))
try:
    ddrlang.parse("sphere { <0, 1, 0> 1 pigment { rgb 1 } } box { 0 }")
except ddrlang.DdrError as err:
    print(err)
"""


def read_scenes(cache_home: Path, hash_seed: int) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", SCENES_SCRIPT], capture_output=True, text=True,
                          cwd=ROOT, env=dict(os.environ, XDG_CACHE_HOME=str(cache_home),
                                             PYTHONHASHSEED=str(hash_seed),
                                             PYTHONPATH=str(ROOT)), timeout=120, check=True)


def test_a_cached_parser_reads_scenes_as_a_built_one_in_a_process_of_another_hash_seed(tmp_path):
    """The cached table holds lark's rules, whose hashes (of str) differ between
    processes: the loading process must use its own."""
    built = read_scenes(tmp_path / "writer", hash_seed=1)
    assert "building the grammar's parse table once" in built.stderr
    loaded = read_scenes(tmp_path / "writer", hash_seed=2)
    assert loaded.stderr == ""  # loaded, not built again
    assert loaded.stdout == built.stdout
    assert loaded.stdout.count("Scene(") == len(list(EXAMPLES.glob("*.pov")))
    assert "unexpected '}'; expected ','" in loaded.stdout  # the table's expected tokens


# ---- output paths (defects 5, 6, 8, 10) ------------------------------------------------
SMALL = ["--width", "16", "--height", "12", "-q"]
SCENE_TEXT = (EXAMPLES / "highlight.pov").read_text()


@pytest.fixture
def scene(tmp_path) -> Path:
    path = tmp_path / "scene.ddr"
    path.write_text(SCENE_TEXT)
    return path


def listing(folder: Path) -> dict[str, str]:
    """What is in ``folder``: each name and what it is (a link, its target)."""
    kinds = {}
    for path in sorted(folder.rglob("*")):
        name = str(path.relative_to(folder))
        if path.is_symlink():
            kinds[name] = f"link to {os.readlink(path)}"
        elif path.is_file():
            kinds[name] = f"file {path.read_bytes()[:20]!r}"
        else:
            kinds[name] = "folder" if path.is_dir() else "other"
    return kinds


REFUSED_OUTPUTS = {
    # name: (what to prepare in the folder, the arguments, the message)
    "a character device as -o": ({}, ["-o", "/dev/null"], "is not a regular file"),
    "a dangling link as -o": ({"out.ddr": "link:missing.ddr"}, ["-o", "out.ddr"],
                              "which does not exist"),
    "-o as the report": ({}, ["-o", "x.ddr", "--report", "x.ddr"], "are the same file"),
    "the input as the report": ({}, ["-o", "out.ddr", "--report", "scene.ddr"],
                                "is the input scene"),
    "a link to the input as the report": ({"r.json": "link:scene.ddr"},
                                          ["-o", "out.ddr", "--report", "r.json"],
                                          "is the input scene"),
    "a file as --images": ({"pictures": "file"}, ["-o", "out.ddr", "--images", "pictures"],
                           "is not a folder"),
    "-o inside --images": ({"pictures/": ""},
                           ["-o", "pictures/before.png", "--images", "pictures"],
                           "are the same file"),
    "a folder where --images writes a file": ({"pictures/after.exr/": ""},
                                              ["-o", "out.ddr", "--images", "pictures"],
                                              "is a directory"),
    "a folder as --report": ({"r/": ""}, ["-o", "out.ddr", "--report", "r"], "is a directory"),
}


def prepare(folder: Path, entries: dict[str, str]) -> None:
    for name, what in entries.items():
        path = folder / name
        if name.endswith("/"):
            path.mkdir(parents=True)
        elif what.startswith("link:"):
            path.symlink_to(what[len("link:"):])
        else:
            path.write_text(what)


@pytest.mark.parametrize("case", REFUSED_OUTPUTS)
def test_a_bad_output_path_is_refused_before_any_work_and_nothing_is_written(
        scene, monkeypatch, capsys, case):
    entries, arguments, message = REFUSED_OUTPUTS[case]
    folder = scene.parent
    prepare(folder, entries)
    before = listing(folder)
    monkeypatch.chdir(folder)
    import ddrc.pipeline

    monkeypatch.setattr(ddrc.pipeline, "compile", None)  # any work would fail
    assert ddrc_main(["scene.ddr", *arguments, *SMALL]) == 2
    assert message in capsys.readouterr().err
    assert listing(folder) == before


def ddrc_main(argv):
    from ddrc.cli import main

    return main(argv)


def test_o_on_a_link_writes_the_file_it_points_to_and_keeps_the_link(scene):
    target = scene.parent / "real.ddr"
    target.write_text("old")
    link = scene.parent / "out.ddr"
    link.symlink_to(target.name)
    assert ddrc_main([str(scene), "-o", str(link), *SMALL]) == 0
    assert link.is_symlink() and os.readlink(link) == "real.ddr"
    assert target.read_text().startswith("// ")
    assert not list(scene.parent.glob(".*"))


def test_images_replaces_a_link_in_its_folder_and_never_writes_through_it(scene, tmp_path):
    pictures = tmp_path / "pictures"
    pictures.mkdir()
    victim = tmp_path / "victim.png"
    victim.write_text("precious")
    (pictures / "before.png").symlink_to(victim)
    assert ddrc_main([str(scene), "-o", str(tmp_path / "out.ddr"), "--images", str(pictures),
                      *SMALL]) == 0
    assert victim.read_text() == "precious"
    assert not (pictures / "before.png").is_symlink()
    from ddrc.files import IMAGE_FILES

    # on a monitor there is no printer's proof to show
    assert sorted(p.name for p in pictures.iterdir()) == sorted(set(IMAGE_FILES) - {"proof.png"})


@pytest.mark.parametrize("umask", [0o022, 0o027, 0o002])
def test_a_new_output_gets_the_mode_the_umask_allows(scene, umask):
    out = scene.parent / "out.ddr"
    report = scene.parent / "report.json"
    old = os.umask(umask)
    try:
        assert ddrc_main([str(scene), "-o", str(out), "--report", str(report), *SMALL]) == 0
    finally:
        os.umask(old)
    for path in (out, report):
        assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask


@pytest.mark.parametrize("mode", [0o644, 0o600, 0o664])
def test_a_replaced_output_keeps_its_mode(scene, mode):
    out = scene.parent / "out.ddr"
    out.write_text("old")
    out.chmod(mode)
    assert ddrc_main([str(scene), "-o", str(out), *SMALL]) == 0
    assert stat.S_IMODE(out.stat().st_mode) == mode and out.read_text() != "old"


#: The command, with a write of the output that stops half-way until it is killed.
SLOW_WRITE = """
import sys, time
from pathlib import Path

def half_write(self, data, **options):
    with open(self, "w") as f:
        f.write(data[:len(data) // 2])
    print("writing", flush=True)
    time.sleep(120)

Path.write_text = half_write
from ddrc.cli import main
sys.exit(main(sys.argv[1:]))
"""


def interrupted_write(scene: Path, signum: int) -> int:
    """Run the command on ``scene`` until it writes, send ``signum``; its exit code."""
    child = subprocess.Popen([sys.executable, "-c", SLOW_WRITE, str(scene), "-o", "out.ddr",
                              *SMALL], cwd=scene.parent, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True,
                             env=dict(os.environ, PYTHONPATH=str(ROOT)))
    try:
        assert child.stdout.readline() == "writing\n", child.stderr.read()
        child.send_signal(signum)
        return child.wait(timeout=60)
    finally:
        child.kill()
        child.communicate()


@pytest.mark.parametrize("signum", ["SIGTERM", "SIGINT", "SIGHUP"])
def test_a_signal_during_a_write_removes_the_temporary_file(scene, signum):
    import signal

    number = signal.Signals[signum]
    assert interrupted_write(scene, number) == 128 + number
    assert [p.name for p in scene.parent.iterdir()] == ["scene.ddr"]


def test_a_kill_during_a_write_leaves_a_temporary_file_of_the_documented_pattern(scene):
    import re
    import signal

    assert interrupted_write(scene, signal.SIGKILL) == -signal.SIGKILL
    leftovers = sorted(p.name for p in scene.parent.iterdir() if p.name != "scene.ddr")
    assert len(leftovers) == 1
    assert re.fullmatch(r"\.out\.ddr\.ddrc-tmp-\w+\.ddr", leftovers[0])
    assert "`.NAME.ddrc-tmp-" in (ROOT / "docs" / "limits.md").read_text()


# ---- resource limits (defect 4) --------------------------------------------------------
TOO_LARGE = {
    "a huge image": ["--width", "100000", "--height", "100000"],
    "a huge row": ["--width", "10000000", "--height", "1"],
    "huge supersampling": ["--aa", "1000"],
}


@pytest.mark.parametrize("case", TOO_LARGE)
def test_a_size_beyond_the_memory_limit_is_refused_at_once_with_the_estimate(
        scene, capsys, case):
    import time

    out = scene.parent / "out.ddr"
    started = time.perf_counter()
    assert ddrc_main([str(scene), "-o", str(out), "-q", *TOO_LARGE[case]]) == 2
    assert time.perf_counter() - started < 1.0
    err = capsys.readouterr().err
    assert "needs about" in err and "the limit of" in err and "fits is" in err
    assert not out.exists()


def test_the_largest_size_named_fits_and_the_next_does_not():
    from ddrc.resources import check_memory, estimated_bytes
    from ddrlang.errors import DdrUsageError

    limit = 1 << 30
    with pytest.raises(DdrUsageError, match=r"fits is (\d+)x\1") as err:
        check_memory(100_000, 100_000, 1, limit)
    side = int(err.value.message.rsplit(" ", 1)[1].split("x")[0])
    assert estimated_bytes(side, side, 1) <= limit < estimated_bytes(side + 1, side + 1, 1)


@pytest.mark.parametrize("how", ["option", "environment"])
def test_the_memory_limit_may_be_raised(monkeypatch, how):
    from ddrc.pipeline import Options
    from ddrlang.errors import DdrUsageError

    big = Options(width=20_000, height=20_000)
    with pytest.raises(DdrUsageError, match="the limit of"):
        big.checked()
    if how == "option":
        big = Options(width=20_000, height=20_000, max_memory="1T")
    else:
        monkeypatch.setenv("DDRC_MAX_MEMORY", "1TiB")
    big.checked()


def test_the_library_refuses_a_size_beyond_the_limit_too():
    import ddrc
    from ddrlang.errors import DdrUsageError

    with pytest.raises(DdrUsageError, match="needs about"):
        ddrc.compile(SCENE_TEXT, width=100_000, height=100_000)


def make_fifo(path: Path) -> None:
    os.mkfifo(path)


def make_oversized(path: Path) -> None:
    with open(path, "wb") as f:
        f.truncate(MAX_SCENE_BYTES + 1)  # sparse: no disk used


BAD_INPUTS = {
    "/dev/zero": (None, "not a regular file"),
    "a pipe": (make_fifo, "not a regular file"),
    "a folder": (Path.mkdir, "is a directory"),
    "a file over the size limit": (make_oversized, "larger than 64 MiB"),
}


@pytest.mark.parametrize("case", BAD_INPUTS)
def test_an_input_that_is_not_a_scene_file_is_refused_at_once(tmp_path, capsys, case):
    make, message = BAD_INPUTS[case]
    path = Path(case) if make is None else tmp_path / "input"
    if make is not None:
        make(path)
    assert ddrc_main([str(path), "-o", str(tmp_path / "out.ddr"), "-q"]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out.ddr").exists()
    with pytest.raises(DdrError, match=message):
        ddrlang.load(path)


# ---- extreme numbers (defects 1 and 7) -------------------------------------------------
HEAD = ("#version 3.7; global_settings{assumed_gamma 1.0} camera{location <0,1,-5> look_at 0} "
        "light_source{<3,9,-7> color rgb 1}\n")
OUT_OF_RANGE = {
    # the scene's body after HEAD: (the offending number as written, the message)
    "sphere{0,1e308 pigment{rgb .5}}": ("1e308", "the sphere's radius 1e+308 is too large: at most 1e+15"),
    "sphere{0,1 finish{ambient 1e300}}": ("1e300", "ambient 1e+300 is too large: at most 1e+06"),
    "sphere{0,1 finish{reflection 1e308}}": ("1e308", "reflection 1e+308 is too large"),
    "box{<-1e308,-1,-1>,<1e308,1,1>}": ("<-1e308", "the box's corner <-1e+308, -1, -1> is too large"),
    "sphere{0,1} light_source{<1,2,3> color rgb 1 fade_power 1e308}": ("1e308", "fade_power 1e+308"),
    "sphere{0,1 finish{phong 1 phong_size -3}}": ("3}", "phong_size must not be negative"),
    "sphere{0,1 pigment{rgb 1e7}}": ("rgb 1e7", "the colour's components reach 1e+07"),
    "sphere{0,1 scale 1e15 scale 1e15 scale 1e15}": ("sphere", "transforms compose to a factor of 1e+45"),
    "sphere{0,1 scale 1e-20}": ("1e-20", "is too small"),
    "global_settings{max_trace_level 256} sphere{0,1 finish{reflection 2}}": (
        "2}", "compounds over max_trace_level 256"),
}


@pytest.mark.parametrize("body", OUT_OF_RANGE)
def test_a_number_out_of_range_is_an_error_at_its_position(body):
    written, message = OUT_OF_RANGE[body]
    text = HEAD + body + "\n"
    with pytest.raises(DdrError, match=re.escape(message)) as err:
        ddrlang.parse(text, filename="extreme.ddr")
    assert (err.value.line, err.value.column) == (2, body.index(written) + 1)


@pytest.mark.parametrize("location", ["<0,1,-1e200>", "<0,1e16,-5>"])
def test_a_camera_too_far_away_is_an_error_at_its_location(location):
    text = HEAD.replace("<0,1,-5>", location) + "sphere{0,1}\n"
    with pytest.raises(DdrError, match="the camera's location .* is too large") as err:
        ddrlang.parse(text)
    assert err.value.column == text.index(location) + 1


def test_a_camera_far_away_within_the_limit_renders(recwarn):
    import renderer

    scene = ddrlang.parse(HEAD.replace("<0,1,-5>", "<0,1,-1e15>") + "sphere{0,1}\n")
    assert renderer.render(scene, 8, 6).evaluate().shape == (6, 8, 3)
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]


@pytest.mark.parametrize("body", OUT_OF_RANGE)
def test_the_command_reports_a_number_out_of_range_with_exit_2(tmp_path, capsys, body):
    scene = tmp_path / "extreme.ddr"
    scene.write_text(HEAD + body + "\n")
    assert ddrc_main([str(scene), "-o", str(tmp_path / "out.ddr"), *SMALL]) == 2
    err = capsys.readouterr().err
    assert f"extreme.ddr:2:" in err and "Traceback" not in err and "Warning" not in err


QUIET_EXTREMES = [
    "box{<-1e15,-1,-1>,<1e15,1,1> pigment{rgb .5}}",
    "sphere{0,1 pigment{rgb .5} finish{specular 1 roughness 0}}",
    "sphere{0,1 pigment{rgb .5}} light_source{<1,2,3> color rgb 1 fade_power 1e6 fade_distance 1e-9}",
    "sphere{0,1e15 pigment{rgb .5}}",
    "global_settings{max_trace_level 256} sphere{0,1 pigment{rgb .5} finish{reflection 1.2}} "
    "plane{y,-1 finish{reflection 1}}",
]


@pytest.mark.parametrize("body", QUIET_EXTREMES)
def test_extreme_numbers_in_range_run_without_a_numpy_warning(tmp_path, body):
    scene = tmp_path / "extreme.ddr"
    scene.write_text(HEAD + body + "\n")
    run = subprocess.run([sys.executable, "-W", "error::RuntimeWarning", "-m", "ddrc", str(scene),
                          "-o", str(tmp_path / "out.ddr"), *SMALL], capture_output=True,
                         text=True, env=dict(os.environ, PYTHONPATH=str(ROOT)), timeout=120)
    assert run.returncode in (0, 1, 2), run.stderr
    assert "Warning" not in run.stderr and "Traceback" not in run.stderr and ".py" not in run.stderr


# ---- fuzzing the examples ----------------------------------------------------------------
FUZZ_SEEDS = ("highlight.pov", "mirror.pov")


def mutations() -> dict[str, str]:
    """Truncations at every byte offset of two examples, random byte flips, and
    line-ending mixes, by name."""
    import random

    chosen = random.Random(25)
    mutated = {}
    for seed in FUZZ_SEEDS:
        data = (EXAMPLES / seed).read_bytes()
        for end in range(len(data)):
            mutated[f"{seed} cut at {end}"] = data[:end]
        for flip in range(60):
            flipped = bytearray(data)
            for _ in range(chosen.randint(1, 3)):
                flipped[chosen.randrange(len(data))] = chosen.randrange(256)
            mutated[f"{seed} flip {flip}"] = bytes(flipped)
        lines = data.split(b"\n")
        for mix in range(10):
            ends = [chosen.choice([b"\n", b"\r\n", b"\r"]) for _ in lines]
            mutated[f"{seed} line ends {mix}"] = b"".join(
                line + end for line, end in zip(lines, ends))
    return {name: data.decode("utf-8", errors="surrogateescape") for name, data in
            mutated.items()}


def accepted(text: str):
    """The scene's 16x12 pixel expressions, or None when ddrc refuses it with a DdrError."""
    import renderer
    from ddrc.pipeline import check_drawable

    try:
        scene = ddrlang.parse(text.encode("utf-8", "surrogateescape").decode("utf-8"),
                              filename="fuzz.ddr", width=16, height=12)
        check_drawable(scene)  # a part ddrc does not draw yet is refused, as ddrc does
    except (DdrError, UnicodeDecodeError):
        return None
    return renderer.render(scene, 16, 12, workers=1)


def test_mutated_examples_give_a_picture_or_a_ddr_error_never_a_crash():
    """Any other exception (or a numpy warning, which the command turns into an
    error) fails the test."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        results = {name: accepted(text) for name, text in mutations().items()}
    assert any(r is None for r in results.values()) and any(r is not None for r in results.values())


@pytest.mark.parametrize("name", ["highlight.pov flip 3", "mirror.pov cut at 500"])
def test_the_command_gives_exit_0_1_or_2_on_mutated_examples(tmp_path, capsys, name):
    scene = tmp_path / "fuzz.ddr"
    scene.write_bytes(mutations()[name].encode("utf-8", "surrogateescape"))
    assert ddrc_main([str(scene), "-o", str(tmp_path / "out.ddr"), *SMALL]) in (0, 1, 2)
    assert "Traceback" not in capsys.readouterr().err


@pytest.mark.povray
@pytest.mark.slow
def test_every_mutated_example_ddrc_accepts_povray_renders():
    from renderer.povray import render_povray

    for name, text in mutations().items():
        if accepted(text) is not None:
            render_povray(text.encode("utf-8", "surrogateescape").decode("utf-8"), 16, 12)


# --- defects 2 and 3: line ends and POV-Ray's own limits ---------------------------------
CR_SCENE = (HEAD + "\n// a comment to the end of the line\nsphere { 0, 1 pigment { rgb .5 } }\n")


@pytest.mark.parametrize("line_end", ["\r", "\r\n", "\n"], ids=["CR", "CRLF", "LF"])
def test_every_line_end_ends_a_line_comment(line_end):
    scene = ddrlang.parse(CR_SCENE.replace("\n", line_end))
    assert len(scene.objects) == 1


def test_an_example_with_cr_line_ends_reads_as_with_lf():
    text = (EXAMPLES / "saturated.pov").read_text()
    lf, cr = ddrlang.parse(text), ddrlang.parse(text.replace("\n", "\r"))
    assert sorted(cr.colors) == sorted(lf.colors) and len(cr.objects) == len(lf.objects)


def test_errors_in_a_cr_file_name_the_right_line():
    with pytest.raises(DdrError) as info:
        ddrlang.parse("sphere { 0, 1 }\r\rsphere { 0, Undefined }\r")
    assert (info.value.line, info.value.column) == (3, 13)


@pytest.mark.parametrize("length,accepted", [(255, True), (256, False)])
def test_identifiers_are_at_most_povrays_255_characters(length, accepted):
    text = f"{HEAD}\n#declare {'a' * length} = 1;\nsphere {{ 0, 1 }}\n"
    if accepted:
        ddrlang.parse(text)
        return
    with pytest.raises(DdrError) as info:
        ddrlang.parse(text)
    assert "255" in info.value.message and (info.value.line, info.value.column) == (3, 10)


@pytest.mark.parametrize("terms", [501, 50_001])
def test_a_flat_sum_of_many_terms_is_read_as_povray_reads_it(terms):
    scene = ddrlang.parse(f"{HEAD}\n#declare A = {'+'.join(['1'] * terms)};\nsphere {{ 0, A / {terms} }}\n")
    assert scene.objects[0].shape["radius"] == 1.0


def test_a_cylinder_shorter_than_povrays_epsilon_is_degenerate():
    with pytest.raises(DdrError) as info:
        ddrlang.parse(f"{HEAD}\ncylinder {{ 0, 1e-300*y, 1 }}\n")
    assert "the same point" in info.value.message and info.value.line == 3


@pytest.mark.povray
def test_povray_draws_a_cr_scene_as_ddrc_does():
    from renderer import render
    from renderer.povray import disagreeing, render_povray

    text = (EXAMPLES / "saturated.pov").read_text().replace("\n", "\r")
    ours = render(ddrlang.parse(text, width=40, height=30)).evaluate()
    theirs = render_povray(text, 40, 30).image
    assert not disagreeing(ours, theirs).any()
