"""Parse benchmark: a generated scene of 10,000 objects and 1,000 declared colours.

    python bench/bench_parse.py [--objects 10000] [--colors 1000] [--runs 5]

Reports the median wall time of ``ddrlang.parse`` over several runs, and its
median CPU time (``time.process_time``: less sensitive to other jobs on the
shared machine), with the split into lexing and the rest (the token stream's
directives, lark's LALR parse of each statement and the evaluator).  The load
times of the POV-Ray sample scenes are ``python -m bench.corpus``'s.  The parser is built once before timing (as in a long-running
process); the one-off build time is reported separately.
Target (issue 2): under 2 s on the project's 2-core machine.
"""
from __future__ import annotations

import argparse
import os
import random
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import ddrlang  # noqa: E402
from ddrlang import parser as ddr_parser  # noqa: E402
from ddrlang.lexer import DdrLexer  # noqa: E402


def generate(n_objects: int, n_colors: int, seed: int = 1) -> str:
    """A scene in the style of the examples: declared colours used by many objects,
    with finishes, transforms and some unions."""
    rng = random.Random(seed)
    lines = ["#version 3.7;", "global_settings { assumed_gamma 1.0 }",
             "camera { location <0, 20, -60> look_at <0, 0, 0> angle 50 }",
             "light_source { <50, 100, -50> color rgb 1 }",
             "#declare Shiny = finish { phong 0.6 phong_size 40 }"]
    for i in range(n_colors):
        r, g, b = (rng.random() for _ in range(3))
        lines.append(f"#declare C{i} = rgb <{r:.4f}, {g:.4f}, {b:.4f}>;")
    made = 0
    while made < n_objects:
        x, y, z = (rng.uniform(-20, 20) for _ in range(3))
        c = rng.randrange(n_colors)
        kind = made % 5 if made + 2 <= n_objects else 0  # the union (4) is two objects
        if kind == 0:
            lines.append(f"sphere {{ <{x:.3f}, {y:.3f}, {z:.3f}>, 0.3 pigment {{ C{c} }} }}")
        elif kind == 1:
            lines.append(f"box {{ <{x:.3f}, {y:.3f}, {z:.3f}>, <{x + 0.5:.3f}, {y + 0.5:.3f}, "
                         f"{z + 0.5:.3f}> pigment {{ color C{c} }} finish {{ Shiny }} }}")
        elif kind == 2:
            lines.append(f"cylinder {{ <{x:.3f}, {y:.3f}, {z:.3f}>, <{x:.3f}, {y + 1:.3f}, "
                         f"{z:.3f}>, 0.2 pigment {{ C{c} }} rotate <0, {made % 360}, 0> }}")
        elif kind == 3:
            lines.append(f"sphere {{ <{x:.3f}, {y:.3f}, {z:.3f}>, 0.4 pigment {{ C{c} * 0.8 }} "
                         f"finish {{ ambient 0.05 diffuse 0.7 reflection 0.1 }} }}")
        else:
            lines.append(f"union {{ sphere {{ 0, 0.2 }} box {{ -0.1, 0.1 translate y }} "
                         f"pigment {{ C{c} }} translate <{x:.3f}, {y:.3f}, {z:.3f}> }}")
            made += 1  # a union of two objects
        made += 1
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", type=int, default=10_000)
    ap.add_argument("--colors", type=int, default=1_000)
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args(argv)
    text = generate(args.objects, args.colors)

    start = time.perf_counter()
    lark = ddr_parser._parser()
    build = time.perf_counter() - start
    lexer = DdrLexer(lark.lexer_conf)  # the lexer lark runs, timed on its own

    walls, cpus, lexes = [], [], []
    for _ in range(args.runs):
        wall, cpu = time.perf_counter(), time.process_time()
        scene = ddrlang.parse(text, filename="bench.ddr")
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
        cpu = time.process_time()
        n_tokens = len(lexer.lex(text))
        lexes.append(time.process_time() - cpu)
    total = statistics.median(walls)
    cpu, lex = (statistics.median(v) for v in (cpus, lexes))
    print(f"scene: {len(scene.objects)} objects, {len(scene.colors)} declared colours, "
          f"{len(text) / 1e6:.2f} MB, {n_tokens} tokens")
    print(f"parser build (once per process): {build:.3f} s")
    print(f"ddrlang.parse wall: median {total:.3f} s over {args.runs} runs "
          f"(min {min(walls):.3f}, max {max(walls):.3f})")
    print(f"ddrlang.parse CPU:  median {cpu:.3f} s = lexer {lex:.3f} + stream, LALR and "
          f"evaluator {cpu - lex:.3f}")
    print(f"load average while measuring: {os.getloadavg()[0]:.1f} (2 cores; above 2 the "
          "wall time includes waiting for the CPU)")
    print(f"target < 2 s: {'met' if total < 2.0 else 'NOT met'}")
    return 0 if total < 2.0 else 1


if __name__ == "__main__":
    sys.exit(main())
