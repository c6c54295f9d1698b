"""Start-up of the ddrc command: how long a user waits for ``--list-devices`` and
for the report of a bad scene (target: under 0.5 s wall each), and for the whole
main job on an example at 640x480 (imports, parse, render, fit, write).

    python bench/bench_startup.py [--repeats 9]

Each figure is the median wall time of fresh ``python -m ddrc`` processes.
"""
from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BAD_SCENE = "#version 3.7;\nsphere { <0, 1, 0>, 1  pigment { color Skyy } }\n"


def wall_time(args: list[str], expected_code: int) -> float:
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "ddrc", *args], cwd=ROOT,
                          capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if proc.returncode != expected_code:
        raise SystemExit(f"ddrc {' '.join(args)} exited {proc.returncode}:\n{proc.stderr}")
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=9)
    repeats = parser.parse_args().repeats
    with tempfile.TemporaryDirectory() as tmp:
        bad = Path(tmp) / "bad.ddr"
        bad.write_text(BAD_SCENE)
        cases = {
            "python -c pass (interpreter alone)": None,
            "ddrc --list-devices": (["--list-devices"], 0),
            "ddrc bad.ddr -o out.ddr (error report)": ([str(bad), "-o", str(Path(tmp) / "o.ddr")], 2),
            "ddrc wide_gamut.pov -o out.ddr (the main job)": (
                [str(ROOT / "examples" / "wide_gamut.pov"), "--width", "640", "--height", "480",
                 "-q", "-o", str(Path(tmp) / "fixed.pov")], 0),
        }
        print(f"{'command':<42} {'median s':>9} {'min s':>7}   ({repeats} runs each)")
        for label, case in cases.items():
            if case is None:
                times = []
                for _ in range(repeats):
                    start = time.perf_counter()
                    subprocess.run([sys.executable, "-c", "pass"], check=True)
                    times.append(time.perf_counter() - start)
            else:
                times = [wall_time(*case) for _ in range(repeats)]
            print(f"{label:<42} {statistics.median(times):9.3f} {min(times):7.3f}")


if __name__ == "__main__":
    main()
