"""The whole benchmark in one command: quality against the alternatives, error
against run time, and scaling.  Tables go to stdout; markdown, JSON and plots to
``bench/results/`` (git-ignored); a full run also replaces the generated block
of docs/benchmarks.md (between GENERATED_BEGIN and GENERATED_END) with its tables,
and the devices block with ``bench.bench_devices``'s.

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

from bench import alternatives, bench_devices, scaling
from bench.common import EXAMPLES, RESULTS, machine_info, machine_markdown
from bench.finite_difference import frame_costs

QUICK_SCENES = ["saturated", "mirror"]
DOCS_PAGE = Path(__file__).resolve().parent.parent / "docs" / "benchmarks.md"
GENERATED_BEGIN = "<!-- begin generated: python -m bench.run_all -->"
GENERATED_END = "<!-- end generated -->"


def replace_generated_block(page: str, block: str, begin_marker: str = GENERATED_BEGIN,
                            end_marker: str = GENERATED_END) -> str:
    """The page with the text between the generated markers replaced by block.

    Only that block changes, so the prose around the tables stays hand-written.
    Each generating command has its own begin marker (bench.corpus passes its own)."""
    begin = page.find(begin_marker)
    end = page.find(end_marker, begin + 1) if begin >= 0 else -1
    if begin < 0 or end < begin:
        raise ValueError(f"the page has no {begin_marker!r} ... {end_marker!r} block")
    return page[:begin + len(begin_marker)] + "\n\n" + block.strip() + "\n\n" + page[end:]


def without_section(markdown: str, heading: str) -> str:
    """markdown without the section under heading (up to the next heading of any level).

    The docs page keeps the tables; the PASS/FAIL lines stay in bench/results/README.md."""
    start = markdown.find(heading + "\n")
    if start < 0:
        return markdown
    end = markdown.find("\n#", start + len(heading))
    return markdown[:start] + (markdown[end + 1:] if end >= 0 else "")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="small sizes and sweeps, one run each")
    p.add_argument("--no-fd", action="store_true", help="leave out the povray finite differences")
    p.add_argument("--skip-scaling", action="store_true")
    p.add_argument("--skip-quality", action="store_true")
    p.add_argument("--skip-devices", action="store_true")
    p.add_argument("--out", type=Path, default=RESULTS)
    p.add_argument("--docs", type=Path, default=None,
                   help="page whose generated block gets the tables (default: docs/benchmarks.md "
                        "for a full run; a --quick run writes no page unless given one)")
    p.add_argument("--no-docs", action="store_true", help="write no docs page")
    args = p.parse_args(argv)
    docs_page = None if args.no_docs else args.docs or (None if args.quick else DOCS_PAGE)
    command = "python -m bench.run_all " + " ".join(sys.argv[1:] if argv is None else argv)
    command = command.strip()
    start = time.perf_counter()
    info = machine_info()
    args.out.mkdir(parents=True, exist_ok=True)
    print(f"machine: {machine_markdown(info)}", flush=True)
    docs_parts = []  # the same tables, without the results folder's title and plot file lists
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
        docs_parts.append(without_section(parts[-1], "### Checks"))
        parts.append("Plots (error against wall time): "
                     + ", ".join(f"`{p.relative_to(args.out)}`" for p in plots))
        data["quality"] = cases
        if not args.no_fd:
            costs = frame_costs((EXAMPLES / "saturated.pov").read_text(encoding="utf-8"),
                                settings["width"], settings["height"], repeats=settings["repeats"])
            parts.append(f"### POV-Ray's cost per render ({costs['width']}x{costs['height']}, saturated.pov, "
                         f"median of {costs['repeats']})\n\nOne render in its own process: "
                         f"{costs['single_seconds']:.2f} s; {costs['frames']} frames in one process: "
                         f"{costs['batch_seconds']:.2f} s ({costs['per_frame_seconds']:.2f} s per frame).")
            docs_parts.append(parts[-1])
            data["povray_costs"] = costs

    if not args.skip_scaling:
        result = scaling.run(args.quick, progress=lambda line: print(line, flush=True))
        plots = scaling.plot_sweeps(result, args.out)
        parts.append(scaling.report_markdown(result, command, info))
        docs_parts.append(parts[-1])
        parts.append("Plots: " + ", ".join(f"`{p.relative_to(args.out)}`" for p in plots))
        data["scaling"] = result

    devices_markdown = None
    if not args.skip_devices:
        icc = [bench_devices.ICC_DEFAULT] if Path(bench_devices.ICC_DEFAULT).exists() else []
        device_settings = dict(n=100_000, repeats=1) if args.quick else dict(n=1_000_000, repeats=5)
        result = bench_devices.run(**device_settings, icc=icc,
                                   progress=lambda line: print(line, flush=True))
        devices_markdown = bench_devices.report_markdown(result, command)
        parts.append(devices_markdown)
        data["devices"] = result

    total = time.perf_counter() - start
    parts.append(f"Whole benchmark: {total:.0f} s wall time.")
    docs_parts.append(parts[-1])
    text = "\n\n".join(parts) + "\n"
    (args.out / "README.md").write_text(text)
    (args.out / "results.json").write_text(json.dumps(data, indent=1, default=float))
    if docs_page is not None:
        page = docs_page.read_text(encoding="utf-8")
        docs_page.write_text(replace_generated_block(page, "\n\n".join(docs_parts)), encoding="utf-8")
        if devices_markdown is not None:
            bench_devices.write_docs(devices_markdown, docs_page)
        print(f"tables written into {docs_page}", flush=True)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
