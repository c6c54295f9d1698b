"""Parse benchmark: a generated scene of 10,000 objects and 1,000 declared colours,
and the POV-Ray sample scenes.

    python bench/bench_parse.py [--objects 10000] [--colors 1000] [--runs 5] [--no-corpus]

Reports the median wall time of ``ddrlang.parse`` over several runs, and its
median CPU time (``time.process_time``: less sensitive to other jobs on the
shared machine), with the split into lexing and the rest (the token stream's
directives, lark's LALR parse of each statement and the evaluator).  The parser
is built once before timing (as in a long-running process); the one-off build
time is reported separately.  Target (issue 2): under 2 s on the project's 2-core
machine.

Then ``ddrlang.load`` on every scene POV-Ray renders (bench/corpus.py's worker
pool, one scene at a time so that no two loads share the cores): the total, the
median and the slowest, and each scene's time in bench/results/parse_corpus.tsv.
Targets (issue 20): median under 0.2 s, none over 5 s.  Skipped where the corpus
or POV-Ray's verdicts are missing.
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
from bench import corpus  # noqa: E402
from ddrlang import parser as ddr_parser  # noqa: E402
from ddrlang.lexer import DdrLexer  # noqa: E402

CORPUS_TIMES = corpus.RESULTS / "parse_corpus.tsv"
#: Issue 20's targets for the sample scenes' load times, in seconds.
CORPUS_MEDIAN_TARGET, CORPUS_MAX_TARGET = 0.2, 5.0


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
    ap.add_argument("--no-corpus", action="store_true", help="skip the POV-Ray sample scenes")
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
    corpus_met = True if args.no_corpus else bench_corpus()
    return 0 if total < 2.0 and corpus_met else 1


def bench_corpus() -> bool:
    """Load every sample scene POV-Ray renders, one at a time; print the figures and
    write each scene's time.  Whether the targets are met (True when skipped)."""
    root, how = corpus.corpus_root()
    verdicts = corpus.read_verdicts()
    if root is None or verdicts is None:
        print(f"corpus: skipped ({how if root is None else 'no POV-Ray verdicts'})")
        return True
    scenes = corpus.povray_ok_scenes(verdicts, root)
    start = time.perf_counter()
    results = corpus.load_scenes(scenes, workers=1)
    wall = time.perf_counter() - start
    timed = {corpus.scene_name(s, root): r for s, r in results.items()
             if r["outcome"] in ("loaded", "ddr_error")}
    seconds = sorted(r["seconds"] for r in timed.values())
    median, slowest = statistics.median(seconds), max(timed, key=lambda n: timed[n]["seconds"])
    loaded = sum(r["outcome"] == "loaded" for r in results.values())
    CORPUS_TIMES.parent.mkdir(parents=True, exist_ok=True)
    CORPUS_TIMES.write_text("scene\toutcome\tseconds\n" + "".join(
        f"{n}\t{r['outcome']}\t{r['seconds']:.4f}\n" for n, r in sorted(timed.items())))
    print(f"corpus: {len(scenes)} scenes POV-Ray renders, {loaded} loaded, "
          f"{len(scenes) - len(timed)} timed out or crashed; one at a time: {wall:.1f} s wall")
    print(f"corpus load time: total {sum(seconds):.1f} s, median {median * 1000:.1f} ms, "
          f"max {timed[slowest]['seconds']:.2f} s ({slowest}); each scene's in "
          f"{CORPUS_TIMES.relative_to(corpus.ROOT)}")
    for name in sorted(timed, key=lambda n: -timed[n]["seconds"])[:5]:
        print(f"  {timed[name]['seconds']:7.3f} s  {name}")
    met = (median < CORPUS_MEDIAN_TARGET and timed[slowest]["seconds"] < CORPUS_MAX_TARGET
           and len(timed) == len(scenes))
    print(f"targets median < {CORPUS_MEDIAN_TARGET} s, none over {CORPUS_MAX_TARGET} s: "
          f"{'met' if met else 'NOT met'}")
    return met


if __name__ == "__main__":
    sys.exit(main())
