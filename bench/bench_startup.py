"""Start-up of the ddrc command: how long a user waits for ``--list-devices`` and
for the report of a bad scene (target: under 0.5 s wall each), and for the whole
main job on an example at 640x480 (imports, parse, render, fit, write).

    python bench/bench_startup.py [--repeats 9]
    python bench/bench_startup.py --first-run [--repeats 3]

Each figure is the median wall time of fresh ``python -m ddrc`` processes, and
the median CPU time (user + system) they took, which a shared machine's load
disturbs less.  The warm figures are what a user sees from the second run on:
the built grammar in the user's cache, Python's compiled files written (in a
folder of this run's, whatever ``PYTHONDONTWRITEBYTECODE`` says), after one
untimed run of each command.
``--first-run`` times ``ddrc examples/saturated.pov --device printer`` as a
fresh install first runs it: empty caches (the built grammar and numba's
compiled kernels, both under ``$XDG_CACHE_HOME/ddrc``) and no compiled Python
files (``PYTHONPYCACHEPREFIX`` a new folder), then the same command again with
what the first run cached (the warm run).
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BAD_SCENE = "#version 3.7;\nsphere { <0, 1, 0>, 1  pigment { color Skyy } }\n"


def wall_time(args: list[str], expected_code: int, env: dict | None = None) -> float:
    return timed_run(args, expected_code, env)[0]


def timed_run(args: list[str] | None, expected_code: int = 0,
              env: dict | None = None) -> tuple[float, float]:
    """Wall and CPU seconds of one ``python -m ddrc ARGS`` (``python -c pass`` when
    ``args`` is None)."""
    command = [sys.executable, "-c", "pass"] if args is None else [sys.executable, "-m", "ddrc", *args]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.run(command, cwd=ROOT, capture_output=True, text=True,
                          env=None if env is None else {**os.environ, **env})
    seconds = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != expected_code:
        raise SystemExit(f"ddrc {' '.join(args or [])} exited {proc.returncode}:\n{proc.stderr}")
    return seconds, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def first_and_warm_runs(repeats: int) -> None:
    """Median wall time of the first run with empty caches, and of the run after it."""
    first, warm = [], []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            env = {"XDG_CACHE_HOME": str(Path(tmp) / "cache"),
                   "PYTHONPYCACHEPREFIX": str(Path(tmp) / "pycache")}
            job = ([str(ROOT / "examples" / "saturated.pov"), "--device", "printer", "-q",
                    "-o", str(Path(tmp) / "fixed.pov")], 0, env)
            first.append(wall_time(*job))
            warm.append(wall_time(*job))
    print(f"ddrc examples/saturated.pov --device printer ({repeats} fresh cache folders)")
    print(f"{'first run (empty caches, no .pyc)':<42} {statistics.median(first):9.3f} {min(first):7.3f}")
    print(f"{'warm run (the next one)':<42} {statistics.median(warm):9.3f} {min(warm):7.3f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=9)
    parser.add_argument("--first-run", action="store_true",
                        help="the printer job with empty caches, then warm")
    args = parser.parse_args()
    repeats = args.repeats
    if args.first_run:
        first_and_warm_runs(repeats)
        return
    with tempfile.TemporaryDirectory() as tmp:
        bad = Path(tmp) / "bad.ddr"
        bad.write_text(BAD_SCENE)
        os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
        os.environ["PYTHONPYCACHEPREFIX"] = str(Path(tmp) / "pycache")
        cases = {
            "python -c pass (interpreter alone)": (None, 0),
            "ddrc --list-devices": (["--list-devices"], 0),
            "ddrc bad.ddr -o out.ddr (error report)": ([str(bad), "-o", str(Path(tmp) / "o.ddr")], 2),
            "ddrc wide_gamut.pov -o out.ddr (the main job)": (
                [str(ROOT / "examples" / "wide_gamut.pov"), "--width", "640", "--height", "480",
                 "-q", "-o", str(Path(tmp) / "fixed.pov")], 0),
        }
        for case in cases.values():
            timed_run(*case)  # the compiled files and the grammar's cache
        print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
        print(f"{'command':<46} {'median s':>9} {'min s':>7} {'CPU s':>7}   ({repeats} runs each)")
        for label, case in cases.items():
            runs = [timed_run(*case) for _ in range(repeats)]
            wall = [w for w, _ in runs]
            print(f"{label:<46} {statistics.median(wall):9.3f} {min(wall):7.3f} "
                  f"{statistics.median(c for _, c in runs):7.3f}")

if __name__ == "__main__":
    main()
