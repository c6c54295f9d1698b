"""POV-Ray's own sample scenes as a corpus: where ddrc's front end stands on real scenes.

Three measurements (docs/corpus.md says what they mean):

    python -m bench.corpus --povray     # POV-Ray 3.7's verdict on every scene: it renders
                                        # without error, fails, or runs out of time; writes
                                        # tests/data/corpus_povray.json (minutes: run it when
                                        # POV-Ray or the corpus changes)
    python -m bench.corpus              # ddrlang.load on every scene POV-Ray renders: outcome
                                        # counts, load rate, load times, the top blockers;
                                        # writes bench/results/corpus.md
    python -m bench.corpus --features   # which constructs the scenes' text uses, by scene count
    python -m bench.corpus --docs       # the load and the features, also into the generated
                                        # block of docs/corpus.md

The corpus is Debian's ``povray-examples`` package (POV-Ray's scenes folder).  Loads
run in worker processes, one scene per task, so a scene that hangs the front end or
crashes it is killed and counted instead of stopping the scan; tests/test_corpus.py
uses the same functions.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import traceback
from collections import Counter, defaultdict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from multiprocessing.connection import wait
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "bench" / "results"
REPORT_PATH = RESULTS / "corpus.md"
DOCS_PAGE = ROOT / "docs" / "corpus.md"
VERDICTS_PATH = ROOT / "tests" / "data" / "corpus_povray.json"

GENERATED_BEGIN = "<!-- begin generated: python -m bench.corpus -->"
GENERATED_END = "<!-- end generated -->"

#: Where Debian's povray-examples puts POV-Ray's scenes folder (the first is a link
#: to the second); the package's file list is asked when neither exists.
CORPUS_FOLDERS = (Path("/usr/share/povray-3.7/scenes"), Path("/usr/share/doc/povray/examples"))
CORPUS_PACKAGE = "povray-examples"
#: POV-Ray reads its Library_Path entries from here; the front end will get the same list.
POVRAY_INI = Path("/etc/povray/3.7/povray.ini")
SYSTEM_INCLUDE = Path("/usr/share/povray-3.7/include")

#: Two cores: the machine the figures are measured on, and CI's.
WORKERS = 2
#: POV-Ray parses the whole scene and shoots its photons and radiosity whatever the
#: picture's size, so a few scenes need long; beyond this they count as "timeout".
POVRAY_TIMEOUT = 60.0
#: ddrc's front end only reads the scene; a scene that takes longer is hung.
LOAD_TIMEOUT = 10.0
#: Bigger files are mostly generated meshes; they are recorded but not loaded.
LARGE_SCENE_BYTES = 2**20
#: A runaway load must fail with MemoryError in its worker, not take the machine.
WORKER_MEMORY_BYTES = 4 * 2**30
#: The picture size ddrlang.load is given (the camera's aspect ratio needs one): the
#: size the corpus's pictures are compared with POV-Ray's at.  Some scenes build a
#: mesh of one triangle per pixel in #while loops, so the size sets their load time.
LOAD_SIZE = (80, 60)

LOAD_OUTCOMES = ("loaded", "ddr_error", "traceback", "timeout", "skipped_large")
POVRAY_STATUSES = ("ok", "error", "timeout")
TOP_BLOCKERS = 25


# --- the corpus ----------------------------------------------------------------

def corpus_root() -> tuple[Path | None, str]:
    """The folder of POV-Ray's sample scenes and how it was found, or None and why not."""
    for folder in CORPUS_FOLDERS:
        if folder.is_dir() and any(folder.rglob("*.pov")):
            return folder, f"found at {folder}"
    try:
        listing = subprocess.run(["dpkg", "-L", CORPUS_PACKAGE], capture_output=True, text=True,
                                 timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None, f"neither {' nor '.join(map(str, CORPUS_FOLDERS))} exists and dpkg is unavailable"
    scenes = [Path(line) for line in listing.stdout.splitlines() if line.endswith(".pov")]
    if listing.returncode != 0 or not scenes:
        return None, (f"POV-Ray's sample scenes are not installed "
                      f"(apt-get install {CORPUS_PACKAGE})")
    # The package's scenes folder is the deepest folder holding all of its scenes.
    return Path(os.path.commonpath(scenes)), f"found through dpkg -L {CORPUS_PACKAGE}"


def corpus_scenes() -> list[Path] | None:
    """Every ``*.pov`` of the corpus, sorted; None when it is not installed
    (``corpus_root()`` says why)."""
    root, _ = corpus_root()
    if root is None:
        return None
    return sorted(root.rglob("*.pov"))


def scene_name(path: Path, root: Path) -> str:
    """The scene's path relative to the corpus root: the key of the verdict file."""
    return path.relative_to(root).as_posix()


def povray_library_paths() -> list[Path]:
    """POV-Ray's Library_Path entries (its system povray.ini), or its include folder."""
    paths = []
    try:
        for line in POVRAY_INI.read_text(encoding="latin-1").splitlines():
            match = re.match(r'\s*Library_Path\s*=\s*"?([^";]+?)"?\s*(;.*)?$', line, re.I)
            if match:
                paths.append(Path(match.group(1)))
    except OSError:
        pass
    return paths or [SYSTEM_INCLUDE]


def scene_library_paths(scene: Path) -> list[Path]:
    """Where an #include of the scene is looked for: its own folder, then POV-Ray's."""
    return [scene.parent, *povray_library_paths()]


# --- the scene's text ------------------------------------------------------------

def without_comments(text: str) -> str:
    """The text with its comments blanked (newlines kept, so line numbers stay).

    POV-Ray's block comments nest; a ``//`` or ``/*`` inside a string is not a comment."""
    out = []
    i, n, depth = 0, len(text), 0
    in_string = False
    while i < n:
        c = text[i]
        pair = text[i:i + 2]
        if depth:
            if pair == "/*":
                depth += 1
                out.append("  ")
                i += 2
            elif pair == "*/":
                depth -= 1
                out.append("  ")
                i += 2
            else:
                out.append("\n" if c == "\n" else " ")
                i += 1
        elif in_string:
            if c == "\\" and i + 1 < n:
                out.append(pair)
                i += 2
                continue
            if c in '"\n':
                in_string = False
            out.append(c)
            i += 1
        elif pair == "//":
            end = text.find("\n", i)
            end = n if end < 0 else end
            out.append(" " * (end - i))
            i = end
        elif pair == "/*":
            depth = 1
            out.append("  ")
            i += 2
        else:
            if c == '"':
                in_string = True
            out.append(c)
            i += 1
    return "".join(out)


def read_scene_text(path: Path) -> str:
    """The scene's text without comments; POV-Ray scenes are bytes, mostly ASCII."""
    return without_comments(path.read_bytes().decode("latin-1"))


def _word(keyword: str) -> str:
    """A keyword as a whole word: not part of an identifier such as ``My_text``."""
    return rf"(?<![\w#]){keyword}(?!\w)"


def _block(keyword: str) -> str:
    """A keyword that opens a block: ``text {``, not a variable that happens to be named so."""
    return _word(keyword) + r"\s*\{"


#: The three costly lighting features the POV-Ray verdicts record.
EXPENSIVE_FEATURES = {
    "radiosity": re.compile(_block("radiosity")),
    "photons": re.compile(_block("photons")),
    "media": re.compile(_block("media")),
}

#: Pattern keywords of pigments and normals (POV-Ray 3.7's list, less the rare ones).
PATTERNS = ("agate", "aoi", "average", "boxed", "brick", "bozo", "bumps", "cells", "checker",
            "crackle", "cylindrical", "dents", "facets", "gradient", "granite", "hexagon",
            "image_map", "julia", "leopard", "mandel", "marble", "onion", "pavement", "planar",
            "quilted", "radial", "ripples", "spherical", "spiral1", "spiral2", "spotted",
            "square", "tiling", "triangular", "waves", "wood", "wrinkles")

#: Camera types, POV-Ray's keyword inside ``camera { }``; none means perspective, so
#: "camera perspective" counts the scenes that name it and those that rely on the default.
CAMERA_TYPES = ("perspective", "orthographic", "fisheye", "ultra_wide_angle", "omnimax",
                "panoramic", "cylinder", "spherical", "mesh_camera")


def _directive(name: str) -> str:
    return rf"#\s*{name}(?!\w)"


#: construct -> what finds it in a scene's text (comments removed, includes not followed)
FEATURES: dict[str, re.Pattern] = {name: re.compile(pattern, re.M) for name, pattern in {
    "#include": _directive("include"),
    "#declare": _directive("declare"),
    "#local": _directive("local"),
    "#macro": _directive("macro"),
    "#while": _directive("while"),
    "#for": _directive("for"),
    "#if": _directive("if"),
    "#ifdef / #ifndef": _directive("ifn?def"),
    "#switch": _directive("switch"),
    "#default": _directive("default"),
    "#version": _directive("version"),
    "#undef": _directive("undef"),
    "#debug / #warning / #error": r"#\s*(?:debug|warning|error)(?!\w)",
    "#fopen / #read / #write": r"#\s*(?:fopen|read|write)(?!\w)",
    "clock (animation)": _word("clock"),
    "array": _word("array"),
    "function": _word("function"),
    "spline": _word("spline"),
    "object (a declared object used)": _block("object"),
    "matrix": _word("matrix"),
    "rand / seed": _word("(?:rand|seed)"),
    "color_map": _word("colou?r_map"),
    "pigment_map / normal_map / texture_map": _word("(?:pigment|normal|texture|slope)_map"),
    "material_map / image_map / bump_map": _word("(?:material|image|bump)_map"),
    "turbulence": _word("turbulence"),
    "normal": _block("normal"),
    "finish": _block("finish"),
    "interior": _block("interior"),
    "reflection": _word("reflection"),
    "union": _block("union"),
    "difference": _block("difference"),
    "intersection": _block("intersection"),
    "merge": _block("merge"),
    "transparency (filter, transmit, rgbf, rgbt)": _word("(?:filter|transmit|rgbf|rgbt|rgbft)"),
    "sky_sphere": _block("sky_sphere"),
    "background": _block("background"),
    "fog": _block("fog"),
    "media": _block("media"),
    "radiosity": _block("radiosity"),
    "photons": _block("photons"),
    "mesh": _block("mesh"),
    "mesh2": _block("mesh2"),
    "isosurface": _block("isosurface"),
    "parametric": _block("parametric"),
    "text": _block("text"),
    "lathe": _block("lathe"),
    "sor": _block("sor"),
    "prism": _block("prism"),
    "height_field": _block("height_field"),
    "blob": _block("blob"),
    "sphere_sweep": _block("sphere_sweep"),
    "superellipsoid": _block("superellipsoid"),
    "torus": _block("torus"),
    "julia_fractal": _block("julia_fractal"),
    "poly / cubic / quartic": _block("(?:poly|cubic|quartic|polynomial)"),
    "bicubic_patch": _block("bicubic_patch"),
    "sphere": _block("sphere"),
    "box": _block("box"),
    "cylinder / cone": _block("(?:cylinder|cone)"),
    "plane": _block("plane"),
    "light_source": _block("light_source"),
    "area_light": _word("area_light"),
    "spotlight": _word("spotlight"),
    "looks_like": _word("looks_like"),
    **{f"pattern {name}": _word(name) for name in PATTERNS if name not in ("spherical", "image_map")},
}.items()}

_INCLUDE_FILE = re.compile(r'#\s*include\s*"([^"]+)"')
_CAMERA = re.compile(_block("camera"))


def camera_types(text: str) -> set[str]:
    """The types of the scene's cameras (text without comments); ``spherical`` and
    ``cylinder`` are camera types only inside a camera block."""
    types = set()
    for match in _CAMERA.finditer(text):
        depth, i = 1, match.end()
        while depth and i < len(text):
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            i += 1
        body = text[match.end():i - 1]
        # Nested blocks (a normal { } for focal blur, say) are not the camera's type.
        flat = re.sub(r"\{[^{}]*\}", " ", body)
        found = [t for t in CAMERA_TYPES if re.search(_word(t), flat)]
        types.add(found[0] if found else "perspective")
    return types


def scene_features(text: str) -> set[str]:
    """The constructs the scene's own text uses (comments removed, includes not followed)."""
    found = {name for name, pattern in FEATURES.items() if pattern.search(text)}
    found.update(f"camera {kind}" for kind in camera_types(text))
    if any(p in found for p in ("pattern " + name for name in PATTERNS)):
        found.add("any pigment/normal pattern")
    return found


def included_files(text: str) -> set[str]:
    """The file names the scene's #include directives name as string literals."""
    return {Path(name).name for name in _INCLUDE_FILE.findall(text)}


def expensive_features(text: str) -> dict[str, bool]:
    """Whether the scene's own text opens a radiosity, photons or media block."""
    return {name: bool(pattern.search(text)) for name, pattern in EXPENSIVE_FEATURES.items()}


# --- POV-Ray's verdicts ------------------------------------------------------------

def povray_command(scene: Path) -> list[str]:
    """Render the scene at 8x6 with one thread and no output file.  The debug, render
    and statistics streams are off; the warning stream stays on, because POV-Ray puts
    some errors there ("Possible Parse Error: Cannot find file")."""
    library = [f"+L{p}" for p in scene_library_paths(scene)]
    return ["povray", "-D", "-V", "-GD", "-GR", "-GS", "+W8", "+H6", "-F", "+WT1",
            *library, f"+I{scene}"]


def povray_error_message(output: str) -> str:
    """The error that stopped POV-Ray, its 80-column wrapping undone: the last
    "Parse Error" line before the fatal one (earlier ones are often mere warnings,
    "Possible Parse Error: PNG input image default gamma..."), else the fatal line."""
    lines: list[str] = []
    for line in output.splitlines():
        if line.startswith(" ") and lines:
            lines[-1] += line
        else:
            lines.append(line)
    errors = [line.strip() for line in lines if "Error" in line]
    if errors:
        return errors[-1]
    fatal = [line.strip() for line in lines if "error" in line.lower() or "failed" in line]
    return fatal[0] if fatal else next((line.strip() for line in reversed(lines) if line.strip()),
                                       "no message")


def povray_verdict(scene: Path, timeout: float = POVRAY_TIMEOUT) -> dict:
    """POV-Ray's verdict on one scene: ok, error (with its message) or timeout, the
    seconds, the file size and whether the scene uses radiosity, photons or media."""
    text = read_scene_text(scene)
    verdict = {"bytes": scene.stat().st_size, **expensive_features(text)}
    # A clean working folder: some scenes write files (#fopen) where they run.
    with tempfile.TemporaryDirectory(prefix="ddrc-corpus-") as work:
        start = time.perf_counter()
        try:
            run = subprocess.run(povray_command(scene), cwd=work, capture_output=True, text=True,
                                 errors="replace", timeout=timeout)
        except subprocess.TimeoutExpired:
            return {"status": "timeout", "seconds": round(time.perf_counter() - start, 2), **verdict}
        seconds = round(time.perf_counter() - start, 2)
    output = run.stdout + run.stderr
    if run.returncode != 0 or "Render failed" in output:
        return {"status": "error", "seconds": seconds, "message": povray_error_message(output),
                **verdict}
    return {"status": "ok", "seconds": seconds, **verdict}


def povray_version() -> str:
    try:
        run = subprocess.run(["povray", "--version"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return "not installed"
    for line in (run.stdout + run.stderr).splitlines():
        if line.startswith("POV-Ray"):
            return line.strip()
    return "unknown"


def povray_verdicts(scenes: list[Path], root: Path, timeout: float = POVRAY_TIMEOUT,
                    workers: int = WORKERS, progress=None) -> dict:
    """POV-Ray's verdict on each scene, run ``workers`` at a time: the verdict file's content."""
    def one(scene):
        verdict = povray_verdict(scene, timeout)
        if "message" in verdict:  # the file names in it relative to the corpus, as the keys are
            verdict["message"] = verdict["message"].replace(f"{root}/", "")
        if progress:
            progress(scene_name(scene, root), verdict)
        return scene_name(scene, root), verdict

    with ThreadPoolExecutor(workers) as pool:
        verdicts = dict(pool.map(one, scenes))
    return {
        "povray": povray_version(),
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "corpus_root": str(root),
        "command": " ".join(povray_command(Path("SCENE"))).replace("+L. ", "+L<scene's folder> "),
        "timeout_seconds": timeout,
        "feature_scan": "radiosity, photons and media: the keyword followed by '{' in the scene's "
                        "own text, comments removed, #include files not followed",
        "scenes": dict(sorted(verdicts.items())),
    }


def read_verdicts(path: Path = VERDICTS_PATH) -> dict | None:
    """The committed POV-Ray verdicts, or None when the file is missing."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None


def povray_ok_scenes(verdicts: dict, root: Path) -> list[Path]:
    """The installed scenes whose committed verdict is ok, sorted."""
    return sorted(root / name for name, v in verdicts["scenes"].items()
                  if v["status"] == "ok" and (root / name).is_file())


# --- loading with ddrc's front end ---------------------------------------------------

def _shown_file(filename: str) -> str:
    """A file of ours relative to the repository, another by its name only."""
    path = Path(filename).resolve()
    return path.relative_to(ROOT).as_posix() if path.is_relative_to(ROOT) else path.name


def _load_outcome(path: str) -> dict:
    """ddrlang.load on one scene (trace and inside by ddrc's geometry), classified;
    runs in a worker process."""
    import ddrlang
    from ddrc.geometry import RendererGeometry

    start = time.perf_counter()
    try:
        ddrlang.load(path, *LOAD_SIZE, geometry=RendererGeometry())
        outcome = {"outcome": "loaded"}
    except ddrlang.DdrError as err:
        outcome = {"outcome": "ddr_error", "error_type": type(err).__name__,
                   "message": (err.message.splitlines() or [""])[0], "file": err.filename,
                   "line": err.line, "column": err.column}
    except BaseException as err:  # noqa: BLE001 (a crash of the front end is what is measured)
        # The innermost frame of our own code says which part of the front end broke
        # (the innermost of all is often inside lark or the standard library).
        frames = traceback.extract_tb(err.__traceback__)
        ours = [f for f in frames if Path(f.filename).resolve().is_relative_to(ROOT)]
        frame = (ours or frames or [None])[-1]
        where = "?" if frame is None else f"{_shown_file(frame.filename)}:{frame.lineno}"
        outcome = {"outcome": "traceback", "error_type": type(err).__name__,
                   "message": (str(err).splitlines() or [""])[0][:300], "where": where}
    outcome["seconds"] = round(time.perf_counter() - start, 4)
    return outcome


#: What a worker does with each scene: ``(module, function)`` of a function that takes
#: the scene's path and returns a JSON-able dict with ``outcome`` and ``seconds``.
LOAD_TASK = ("bench.corpus", "_load_outcome")


def serve(module: str, function: str) -> None:
    """A corpus worker (``python -c 'from bench.corpus import serve; serve(MODULE, FUNCTION)'``):
    builds the parser once, then runs the task on each scene path read from stdin and
    answers one JSON line per scene on what was its stdout."""
    # What the front end might print must not mix with the answers.
    answers = os.fdopen(os.dup(1), "w", encoding="utf-8")
    os.dup2(2, 1)
    try:
        resource.setrlimit(resource.RLIMIT_AS, (WORKER_MEMORY_BYTES, WORKER_MEMORY_BYTES))
    except (ValueError, OSError):
        pass
    import importlib

    import ddrlang

    task = getattr(importlib.import_module(module), function)
    try:  # the grammar is built on first use: not in the first scene's time
        ddrlang.parse("sphere { 0, 1 pigment { rgb 1 } }")
    except ddrlang.DdrError:
        pass
    answers.write('"ready"\n')
    answers.flush()
    for line in sys.stdin:
        answers.write(json.dumps(task(line.rstrip("\n"))) + "\n")
        answers.flush()


@dataclass
class _Worker:
    process: subprocess.Popen
    ready: bool = False
    scene: Path | None = None
    started: float = 0.0

    def send(self, scene: Path) -> None:
        self.scene, self.started = scene, time.perf_counter()
        self.process.stdin.write(f"{scene}\n")
        self.process.stdin.flush()

    def stop(self) -> None:
        self.process.kill()
        self.process.wait()
        self.process.stdin.close()
        self.process.stdout.close()


def _start_worker(task: tuple[str, str]) -> _Worker:
    # A fresh interpreter rather than a fork: the parent may hold threads (numpy's,
    # pytest's) and a __main__ (a pytest run, a ``python -`` session) a child cannot re-import.
    environment = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]), "OPENBLAS_NUM_THREADS": "1"}
    process = subprocess.Popen(
        [sys.executable, "-c", f"from bench.corpus import serve; serve{tuple(task)!r}"],
        cwd=ROOT, env=environment, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
        encoding="utf-8")
    return _Worker(process)


def load_scenes(scenes: list[Path], timeout: float = LOAD_TIMEOUT, workers: int = WORKERS,
                progress=None, task: tuple[str, str] = LOAD_TASK) -> dict[Path, dict]:
    """ddrlang.load on each scene in a pool of worker processes, one task per scene
    (or another ``task``: ``(module, function)``, see LOAD_TASK).

    A worker whose scene is not done within ``timeout`` seconds is killed (the scene
    counts as ``timeout``) and replaced; one that dies counts its scene as a
    ``traceback``.  Files over LARGE_SCENE_BYTES are recorded as ``skipped_large``."""
    results: dict[Path, dict] = {}
    pending = []
    for scene in scenes:
        size = scene.stat().st_size
        if size > LARGE_SCENE_BYTES:
            results[scene] = {"outcome": "skipped_large", "bytes": size, "seconds": 0.0}
        else:
            pending.append(scene)
    pending.reverse()  # pop() takes them in order

    def record(scene, outcome):
        results[scene] = outcome
        if progress:
            progress(scene, outcome)

    pool = [_start_worker(task) for _ in range(min(workers, len(pending)))]
    try:
        while pending or any(w.scene is not None for w in pool):
            for worker in pool:
                if worker.ready and worker.scene is None and pending:
                    worker.send(pending.pop())
            busy = [w for w in pool if w.scene is not None]
            deadline = min((w.started + timeout for w in busy), default=None)
            wait_for = None if deadline is None else max(deadline - time.perf_counter(), 0.0)
            answered = wait([w.process.stdout for w in pool], timeout=wait_for)
            for index, worker in enumerate(pool):
                replace = False
                if worker.process.stdout in answered:
                    line = worker.process.stdout.readline()
                    if not line:  # the worker died
                        code = worker.process.wait()
                        if worker.scene is None:
                            raise RuntimeError(f"a load worker could not start (exit code {code})")
                        record(worker.scene, {
                            "outcome": "traceback", "error_type": "WorkerDied",
                            "message": f"the worker process died (exit code {code})", "where": "?",
                            "seconds": round(time.perf_counter() - worker.started, 4)})
                        replace = True
                    elif json.loads(line) == "ready":
                        worker.ready = True
                    else:
                        record(worker.scene, json.loads(line))
                        worker.scene = None
                elif worker.scene is not None and time.perf_counter() - worker.started >= timeout:
                    record(worker.scene, {"outcome": "timeout", "seconds": timeout})
                    replace = True
                if replace:
                    worker.scene = None
                    worker.stop()
                    pool[index] = _start_worker(task)
    finally:
        for worker in pool:
            worker.stop()
    return {scene: results[scene] for scene in scenes}


def load_scene(path: Path, timeout: float = LOAD_TIMEOUT) -> dict:
    """ddrlang.load on one scene in a worker process killed after ``timeout`` seconds:
    a dict with ``outcome`` (one of LOAD_OUTCOMES), ``seconds`` and the error's details."""
    return load_scenes([Path(path)], timeout, workers=1)[Path(path)]


# --- summaries ------------------------------------------------------------------

def blocker(outcome: dict) -> str:
    """The construct a DdrError names: ``#include``, ``keyword 'isosurface'``; other
    messages are grouped by their wording with the names and numbers taken out."""
    message = outcome["message"]
    match = re.match(r"POV-Ray feature '([^']+)' is not supported", message)
    if match:
        name = match.group(1)
        return name if name.startswith("#") else f"keyword '{name}'"
    general = re.sub(r"'[^']*'", "'…'", message)
    return re.sub(r"\b\d+(\.\d+)?\b", "N", general)


@dataclass
class LoadSummary:
    counts: Counter
    povray_ok: int
    loaded: int
    median_seconds: float
    max_seconds: float
    slowest: str
    blockers: list[tuple[str, int, str]]  # construct, scenes, first scene:line naming it
    tracebacks: list[tuple[str, dict]]
    timeouts: list[str]

    @property
    def rate(self) -> float:
        return self.loaded / self.povray_ok if self.povray_ok else 0.0


def summarize_loads(results: dict[Path, dict], root: Path) -> LoadSummary:
    counts = Counter(r["outcome"] for r in results.values())
    finished = {s: r for s, r in results.items() if r["outcome"] in ("loaded", "ddr_error", "traceback")}
    times = [r["seconds"] for r in finished.values()]
    slowest = max(finished, key=lambda s: finished[s]["seconds"], default=None)
    groups: dict[str, list[str]] = defaultdict(list)
    for scene, r in results.items():
        if r["outcome"] == "ddr_error":
            groups[blocker(r)].append(f"{scene_name(scene, root)}:{r['line']}")
    ranked = sorted(groups.items(), key=lambda item: (-len(item[1]), item[0]))
    return LoadSummary(
        counts=counts, povray_ok=len(results), loaded=counts["loaded"],
        median_seconds=statistics.median(times) if times else 0.0,
        max_seconds=max(times, default=0.0),
        slowest=scene_name(slowest, root) if slowest else "-",
        blockers=[(name, len(where), where[0]) for name, where in ranked],
        tracebacks=[(scene_name(s, root), r) for s, r in results.items() if r["outcome"] == "traceback"],
        timeouts=[scene_name(s, root) for s, r in results.items() if r["outcome"] == "timeout"],
    )


def feature_counts(scenes: list[Path]) -> tuple[Counter, Counter]:
    """How many scenes use each construct, and how many include each file."""
    features, includes = Counter(), Counter()
    for scene in scenes:
        text = read_scene_text(scene)
        features.update(scene_features(text))
        includes.update(included_files(text))
    return features, includes


# --- reports ---------------------------------------------------------------------

def percent(part: int, whole: int) -> str:
    return f"{100 * part / whole:.1f} %" if whole else "-"


def commit_label() -> str:
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True, timeout=30).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                               capture_output=True, text=True, timeout=30).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return f"{head}{' + uncommitted changes' if dirty else ''}" if head else "unknown"


def povray_markdown(verdicts: dict) -> str:
    scenes = verdicts["scenes"]
    statuses = Counter(v["status"] for v in scenes.values())
    lines = [
        "### POV-Ray's verdicts",
        "",
        f"{verdicts['povray']}, {verdicts['date']}, {len(scenes)} scenes, "
        f"`python -m bench.corpus --povray` (tests/data/corpus_povray.json).",
        "",
        "| verdict | scenes | of which radiosity | photons | media |",
        "|---|---:|---:|---:|---:|",
    ]
    for status in POVRAY_STATUSES:
        group = [v for v in scenes.values() if v["status"] == status]
        lines.append(f"| {status} | {len(group)} | {sum(v['radiosity'] for v in group)} | "
                     f"{sum(v['photons'] for v in group)} | {sum(v['media'] for v in group)} |")
    seconds = sorted(v["seconds"] for v in scenes.values() if v["status"] == "ok")
    if seconds:
        lines += ["", f"POV-Ray's time for the ok scenes at 8x6, one thread: median "
                      f"{statistics.median(seconds):.2f} s, max {seconds[-1]:.1f} s."]
    failing = [(name, v) for name, v in scenes.items() if v["status"] != "ok"]
    if failing:
        lines += ["", "| scene POV-Ray does not render | verdict | message |", "|---|---|---|"]
        for name, v in failing:
            message = v.get("message", f"over {verdicts['timeout_seconds']:g} s").replace("|", "\\|")
            lines.append(f"| {name} | {v['status']} | {message[:160]} |")
    return "\n".join(lines)


def load_markdown(summary: LoadSummary, timeout: float, wall_seconds: float) -> str:
    c = summary.counts
    lines = [
        "### ddrc's front end on the scenes POV-Ray renders",
        "",
        f"Commit {commit_label()}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
        f"`python -m bench.corpus` ({WORKERS} workers, {timeout:g} s per scene).",
        "",
        "| outcome | scenes |",
        "|---|---:|",
        *(f"| {name} | {c[name]} |" for name in LOAD_OUTCOMES),
        f"| **total (POV-Ray ok)** | **{summary.povray_ok}** |",
        "",
        f"**Load rate: {summary.loaded} / {summary.povray_ok} = "
        f"{percent(summary.loaded, summary.povray_ok)}** (the target is 95 %).",
        "",
        f"Load time of the scenes that finished: median {summary.median_seconds * 1000:.1f} ms, "
        f"max {summary.max_seconds * 1000:.1f} ms ({summary.slowest}).  The whole load, workers "
        f"started and every scene: {wall_seconds:.1f} s (what tests/test_corpus.py spends on it).",
        "",
        f"#### Top {TOP_BLOCKERS} blockers",
        "",
        "Each scene counts once, for the first construct that stops it.",
        "",
        "| rank | construct | scenes | first seen |",
        "|---:|---|---:|---|",
    ]
    for rank, (name, count, where) in enumerate(summary.blockers[:TOP_BLOCKERS], 1):
        cell = name.replace("|", "\\|")
        lines.append(f"| {rank} | {cell} | {count} | {where} |")
    if summary.tracebacks:
        lines += ["", "#### Tracebacks", "", "| scene | exception | where |", "|---|---|---|"]
        for name, r in summary.tracebacks:
            lines.append(f"| {name} | {r['error_type']}: {r['message'][:120]} | {r['where']} |")
    if summary.timeouts:
        lines += ["", "#### Timeouts", "", ", ".join(summary.timeouts)]
    return "\n".join(lines)


def features_markdown(all_scenes: list[Path], ok_scenes: list[Path] | None, top_includes: int = 20) -> str:
    every, every_includes = feature_counts(all_scenes)
    ok, ok_includes = feature_counts(ok_scenes) if ok_scenes is not None else (Counter(), Counter())
    ranked = sorted(every, key=lambda name: (-ok[name], -every[name], name))
    lines = [
        "### Constructs the scenes use",
        "",
        "`python -m bench.corpus --features`: scenes whose own text uses the construct "
        "(comments removed, #include files not followed).",
        "",
        f"| rank | construct | POV-Ray-ok scenes (of {len(ok_scenes or [])}) | all scenes (of {len(all_scenes)}) |",
        "|---:|---|---:|---:|",
    ]
    for rank, name in enumerate(ranked, 1):
        lines.append(f"| {rank} | {name} | {ok[name]} | {every[name]} |")
    lines += ["", f"#### The {top_includes} files included most", "",
              "| file | POV-Ray-ok scenes | all scenes |", "|---|---:|---:|"]
    for name in sorted(every_includes, key=lambda n: (-ok_includes[n], -every_includes[n], n))[:top_includes]:
        lines.append(f"| {name} | {ok_includes[name]} | {every_includes[name]} |")
    return "\n".join(lines)


def write_docs_block(block: str, page: Path = DOCS_PAGE) -> None:
    from bench.run_all import replace_generated_block

    text = page.read_text(encoding="utf-8")
    page.write_text(replace_generated_block(text, block, GENERATED_BEGIN, GENERATED_END),
                    encoding="utf-8")


# --- the command --------------------------------------------------------------------

def print_progress(done: list[int], total: int):
    def progress(name, result):
        done[0] += 1
        label = result.get("status") or result.get("outcome")
        print(f"[{done[0]}/{total}] {label:9} {result.get('seconds', 0):7.2f} s  {name}",
              file=sys.stderr, flush=True)
    return progress


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.corpus", description=__doc__.split("\n\n")[0])
    parser.add_argument("--povray", action="store_true",
                        help=f"(re)generate {VERDICTS_PATH.relative_to(ROOT)} with POV-Ray")
    parser.add_argument("--features", action="store_true", help="the construct counts only")
    parser.add_argument("--docs", action="store_true",
                        help=f"the load and the features, also into {DOCS_PAGE.relative_to(ROOT)}")
    parser.add_argument("--workers", type=int, default=WORKERS)
    parser.add_argument("--timeout", type=float, default=None,
                        help=f"seconds per scene (default {POVRAY_TIMEOUT:g} for POV-Ray, "
                             f"{LOAD_TIMEOUT:g} for the load)")
    args = parser.parse_args(argv)

    root, how = corpus_root()
    if root is None:
        print(f"bench.corpus: {how}", file=sys.stderr)
        return 2
    scenes = corpus_scenes()
    if args.povray:
        verdicts = povray_verdicts(scenes, root, args.timeout or POVRAY_TIMEOUT, args.workers,
                                   progress=print_progress([0], len(scenes)))
        VERDICTS_PATH.parent.mkdir(parents=True, exist_ok=True)
        VERDICTS_PATH.write_text(json.dumps(verdicts, indent=1) + "\n", encoding="utf-8")
        print(povray_markdown(verdicts))
        return 0

    verdicts = read_verdicts()
    ok_scenes = povray_ok_scenes(verdicts, root) if verdicts else None
    if args.features and not args.docs:
        print(features_markdown(scenes, ok_scenes))
        return 0
    if verdicts is None:
        print(f"bench.corpus: no {VERDICTS_PATH.relative_to(ROOT)}: run python -m bench.corpus --povray",
              file=sys.stderr)
        return 2
    timeout = args.timeout or LOAD_TIMEOUT
    start = time.perf_counter()
    results = load_scenes(ok_scenes, timeout, args.workers,
                          progress=print_progress([0], len(ok_scenes)))
    wall_seconds = time.perf_counter() - start
    sections = [load_markdown(summarize_loads(results, root), timeout, wall_seconds),
                povray_markdown(verdicts)]
    if args.docs:
        sections.append(features_markdown(scenes, ok_scenes))
    report = "\n\n".join(sections) + "\n"
    print(report)
    RESULTS.mkdir(parents=True, exist_ok=True)
    REPORT_PATH.write_text(f"# The POV-Ray corpus\n\n{report}", encoding="utf-8")
    if args.docs:
        write_docs_block(report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
