"""The whole benchmark in one command: quality against the alternatives, error
against run time, and scaling.  Tables go to stdout; markdown, JSON and plots to
``bench/results/`` (git-ignored).

    python -m bench.run_all            # full: 640x480, every example, medians of 5 runs of
                                       # ddrc and 3 of the paper and povray (15-18 min, 2 cores)
    python -m bench.run_all --quick    # 160x120, two examples, one run each (< 2 min)
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from bench import alternatives, scaling
from bench.common import EXAMPLES, RESULTS, machine_info, machine_markdown
from bench.finite_difference import frame_costs

QUICK_SCENES = ["saturated", "mirror"]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="small sizes and sweeps, one run each")
    p.add_argument("--no-fd", action="store_true", help="leave out the povray finite differences")
    p.add_argument("--skip-scaling", action="store_true")
    p.add_argument("--skip-quality", action="store_true")
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args(argv)
    command = "python -m bench.run_all " + " ".join(sys.argv[1:] if argv is None else argv)
    command = command.strip()
    start = time.perf_counter()
    info = machine_info()
    args.out.mkdir(parents=True, exist_ok=True)
    print(f"machine: {machine_markdown(info)}", flush=True)
    parts = [f"# ddrc benchmark results\n\nCommand: `{command}`  \nMachine: {machine_markdown(info)}"]
    data = {"machine": info, "command": command}

    if not args.skip_quality:
        settings = dict(width=160, height=120, repeats=1, slow_repeats=1, scenes=QUICK_SCENES) if args.quick \
            else dict(width=640, height=480, repeats=5, slow_repeats=3, scenes=None)
        print(f"quality against the alternatives at {settings['width']}x{settings['height']}", flush=True)
        cases = alternatives.run(**settings, with_fd=not args.no_fd,
                                 progress=lambda line: print(line, flush=True))
        plots = alternatives.plot_cases(cases, args.out)
        parts.append(alternatives.report_markdown(cases, command, info, settings["repeats"],
                                                  settings["slow_repeats"]))
        parts.append("Plots (error against wall time): "
                     + ", ".join(f"`{p.relative_to(args.out)}`" for p in plots))
        data["quality"] = cases
        if not args.no_fd:
            costs = frame_costs((EXAMPLES / "saturated.ddr").read_text(encoding="utf-8"),
                                settings["width"], settings["height"], repeats=settings["repeats"])
            parts.append(f"### POV-Ray's cost per render ({costs['width']}x{costs['height']}, saturated.ddr, "
                         f"median of {costs['repeats']})\n\nOne render in its own process: "
                         f"{costs['single_seconds']:.2f} s; {costs['frames']} frames in one process: "
                         f"{costs['batch_seconds']:.2f} s ({costs['per_frame_seconds']:.2f} s per frame).")
            data["povray_costs"] = costs

    if not args.skip_scaling:
        result = scaling.run(args.quick, progress=lambda line: print(line, flush=True))
        plots = scaling.plot_sweeps(result, args.out)
        parts.append(scaling.report_markdown(result, command, info))
        parts.append("Plots: " + ", ".join(f"`{p.relative_to(args.out)}`" for p in plots))
        data["scaling"] = result

    total = time.perf_counter() - start
    parts.append(f"Whole benchmark: {total:.0f} s wall time.")
    text = "\n\n".join(parts) + "\n"
    (args.out / "README.md").write_text(text)
    (args.out / "results.json").write_text(json.dumps(data, indent=1, default=float))
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
