"""Which of POV-Ray's sample scenes ddrc draws, and how exactly (docs/corpus.md).

    python -m bench.corpus_draw          # every POV-Ray-ok scene: load, what ddrc does not
                                         # draw yet, and for the scenes it draws, its picture
                                         # against POV-Ray's at 80x60; writes
                                         # bench/results/corpus_draw.md
    python -m bench.corpus_draw --docs   # also tests/data/corpus_drawn.json (the scenes
                                         # tests/test_corpus_drawn.py checks) and the
                                         # generated block of docs/corpus.md

A scene is *drawable* when it loads and ``renderer.drawable.undrawn`` names nothing;
it *matches* when ddrc's ``evaluate()`` at the scene's own colours agrees with
POV-Ray's render (``renderer.povray.render_povray``, linear EXR, no anti-aliasing)
on at least ``MATCH_FRACTION`` of the pixels (``renderer.povray.disagreeing``).
The scenes run in bench.corpus's worker processes, one task per scene, so a scene
that hangs or crashes is counted, not fatal.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from pathlib import Path

from bench import corpus

DRAWN_PATH = corpus.ROOT / "tests" / "data" / "corpus_drawn.json"
REPORT_PATH = corpus.RESULTS / "corpus_draw.md"
GENERATED_BEGIN = "<!-- begin generated: python -m bench.corpus_draw -->"
GENERATED_END = "<!-- end generated: corpus_draw -->"
#: The size of both pictures: the issue's 80x60.
DRAW_SIZE = (80, 60)
#: The share of pixels that must agree for a scene to match POV-Ray.
MATCH_FRACTION = 0.999
#: A scene's whole task (load, render, POV-Ray) beyond this counts as a timeout.
DRAW_TIMEOUT = 180.0
POVRAY_TIMEOUT = 120.0
DRAW_TASK = ("bench.corpus_draw", "draw_outcome")
DRAW_OUTCOMES = ("not_loaded", "undrawn", "matches", "differs", "povray_failed", "traceback",
                 "timeout", "skipped_large")
TOP_BLOCKERS = 30


def compare_with_povray(path: str | Path, scene=None) -> dict:
    """ddrc's picture of a corpus scene against POV-Ray's at DRAW_SIZE: ``agreement``
    (the share of pixels that agree), ``disagreeing`` (their count) and both times."""
    import ddrlang
    from ddrc.geometry import RendererGeometry
    from renderer import render
    from renderer.povray import disagreeing, render_povray

    path = Path(path)
    width, height = DRAW_SIZE
    start = time.perf_counter()
    if scene is None:
        scene = ddrlang.load(path, width, height, geometry=RendererGeometry())
    image = render(scene, width, height).evaluate()
    ddrc_seconds = time.perf_counter() - start
    include_dirs = tuple(str(p) for p in corpus.scene_library_paths(path))
    reference = render_povray(corpus.read_scene_text(path), width, height,
                              include_dirs=include_dirs, timeout=POVRAY_TIMEOUT)
    bad = int(disagreeing(image, reference.image).sum())
    return {"agreement": round(1.0 - bad / (width * height), 6), "disagreeing": bad,
            "ddrc_seconds": round(ddrc_seconds, 3), "povray_seconds": round(reference.seconds, 3)}


def draw_outcome(path: str) -> dict:
    """The draw task of one scene (runs in a corpus worker): its outcome (DRAW_OUTCOMES),
    what ddrc does not draw of it, and for a drawable scene the comparison."""
    import ddrlang
    from ddrc.geometry import RendererGeometry
    from renderer.drawable import undrawn
    from renderer.povray import PovrayError

    start = time.perf_counter()
    try:
        scene = ddrlang.load(path, *DRAW_SIZE, geometry=RendererGeometry())
    except ddrlang.DdrError as err:
        return {"outcome": "not_loaded", "message": (err.message.splitlines() or [""])[0],
                "seconds": round(time.perf_counter() - start, 3)}
    try:
        missing = list(dict.fromkeys(feature.name for feature in undrawn(scene)))
        if missing:
            outcome = {"outcome": "undrawn", "features": missing}
        else:
            try:
                outcome = compare_with_povray(path, scene)
            except PovrayError as err:
                outcome = {"outcome": "povray_failed", "message": str(err).splitlines()[0]}
            else:
                outcome["outcome"] = ("matches" if outcome["agreement"] >= MATCH_FRACTION
                                      else "differs")
    except Exception as err:  # noqa: BLE001 (a crash of the renderer is what is measured)
        outcome = {"outcome": "traceback", "message": f"{type(err).__name__}: {err}"[:300]}
    outcome["seconds"] = round(time.perf_counter() - start, 3)
    return outcome


def _expensive(verdict: dict) -> bool:
    return any(verdict.get(name) for name in ("radiosity", "photons", "media"))


def summary_markdown(results: dict[str, dict], verdicts: dict, wall_seconds: float) -> str:
    """The counts, the blockers ranked, and the scenes that do not match."""
    counts = Counter(r["outcome"] for r in results.values())
    cheap = [name for name in results if not _expensive(verdicts["scenes"][name])]
    cheap_matches = sum(results[name]["outcome"] == "matches" for name in cheap)
    first, any_of, alone = Counter(), Counter(), Counter()
    for r in results.values():
        features = r.get("features") or []
        if features:
            first[features[0]] += 1
            any_of.update(features)
            if len(features) == 1:
                alone[features[0]] += 1
    lines = [f"Commit {corpus.commit_label()}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
             f"`python -m bench.corpus_draw` ({wall_seconds:.0f} s, "
             f"{DRAW_SIZE[0]}x{DRAW_SIZE[1]}, match: {MATCH_FRACTION:.1%} of pixels).", "",
             "| outcome | scenes |", "|---|---:|"]
    lines += [f"| {name} | {counts[name]} |" for name in DRAW_OUTCOMES if counts[name]]
    lines += [f"| **total (POV-Ray ok)** | **{len(results)}** |", "",
              f"**Matching POV-Ray: {counts['matches']} of {len(results)} scenes; "
              f"{cheap_matches} of the {len(cheap)} without radiosity, photons or media "
              f"({corpus.percent(cheap_matches, len(cheap))}).**", "",
              "#### What ddrc does not draw yet, by scenes", "",
              "*first*: the scenes it is the first undrawn part of; *in*: the scenes that have "
              "it; *alone*: the scenes it is the only undrawn part of (drawn once it is).", "",
              "| rank | part | first | in | alone |", "|---:|---|---:|---:|---:|"]
    ranked = sorted(any_of, key=lambda name: (-alone[name], -any_of[name], name))
    for rank, name in enumerate(ranked[:TOP_BLOCKERS], 1):
        lines.append(f"| {rank} | {name} | {first[name]} | {any_of[name]} | {alone[name]} |")
    others = {name: r for name, r in results.items()
              if r["outcome"] in ("differs", "povray_failed", "traceback", "timeout")}
    if others:
        lines += ["", "#### Drawable scenes that do not match", "",
                  "| scene | outcome | agreement or message |", "|---|---|---|"]
        for name, r in sorted(others.items()):
            detail = f"{r['agreement']:.2%}" if "agreement" in r else r.get("message", "")
            lines.append(f"| {name} | {r['outcome']} | {detail} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.corpus_draw",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--docs", action="store_true",
                        help=f"also write {DRAWN_PATH.relative_to(corpus.ROOT)} and the block of "
                             f"{corpus.DOCS_PAGE.relative_to(corpus.ROOT)}")
    parser.add_argument("--workers", type=int, default=corpus.WORKERS)
    args = parser.parse_args(argv)
    root, how = corpus.corpus_root()
    verdicts = corpus.read_verdicts()
    if root is None or verdicts is None:
        print(f"bench.corpus_draw: {how if root is None else 'no POV-Ray verdicts'}",
              file=sys.stderr)
        return 2
    scenes = corpus.povray_ok_scenes(verdicts, root)
    start = time.perf_counter()
    results = corpus.load_scenes(scenes, DRAW_TIMEOUT, args.workers,
                                 progress=corpus.print_progress([0], len(scenes)), task=DRAW_TASK)
    wall_seconds = time.perf_counter() - start
    by_name = {corpus.scene_name(path, root): r for path, r in results.items()}
    report = summary_markdown(by_name, verdicts, wall_seconds)
    print(report)
    corpus.RESULTS.mkdir(parents=True, exist_ok=True)
    REPORT_PATH.write_text(f"# ddrc's pictures of the corpus\n\n{report}\n", encoding="utf-8")
    if args.docs:
        matching = {name: {"agreement": r["agreement"]} for name, r in sorted(by_name.items())
                    if r["outcome"] == "matches"}
        DRAWN_PATH.write_text(json.dumps({
            "command": "python -m bench.corpus_draw --docs", "size": list(DRAW_SIZE),
            "match_fraction": MATCH_FRACTION, "scenes": matching}, indent=1) + "\n",
            encoding="utf-8")
        from bench.run_all import replace_generated_block

        text = corpus.DOCS_PAGE.read_text(encoding="utf-8")
        corpus.DOCS_PAGE.write_text(replace_generated_block(text, report, GENERATED_BEGIN,
                                                            GENERATED_END), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
