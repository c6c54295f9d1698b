"""The front end on POV-Ray's own sample scenes (docs/corpus.md).

Every scene POV-Ray 3.7 renders without error (its committed verdict in
tests/data/corpus_povray.json) must either load or fail with a DdrError that
names a line: never a traceback, never a hang.  The whole corpus loads in one
pool of worker processes (bench.corpus.load_scenes), shared by the tests below;
docs/corpus.md gives the time it takes.  Skipped, with the reason, where the
corpus (Debian's povray-examples) or POV-Ray is not installed.
"""
from __future__ import annotations

import time
from pathlib import Path

import pytest

from bench import corpus

#: The load rate measured when the floor was last raised: a ratchet.  Raise it as
#: the front end learns more of the language (never lower it); the target is 95 %.
LOAD_RATE_FLOOR = 0.978  # 371 of 377 load on the idle machine; two scenes of margin

#: A scene still loading after this many seconds counts as a hang.  Generous: the
#: slowest scenes take 5-6 s of CPU time alone, so on a busy machine a tight limit
#: would count them as hangs (their load times are measured in docs/corpus.md).
HANG_SECONDS = 30.0

#: Scenes that today give a traceback or a hang in the front end: scene (relative to
#: the corpus root) -> the outcome it gives and why.  Each entry is a bug to fix, not
#: an exemption: the test fails when such a scene stops failing, so the entry goes.
KNOWN_FAILURES: dict[str, tuple[str, str]] = {
    "language/tracevines.pov": (
        "timeout", "grows vines with thousands of trace() calls in nested macros and loops "
        "(POV-Ray itself needs 2.8 s): its 12 plants of up to 10,000 generations each read "
        "more than the 50 million tokens ddrc allows (an error after minutes of CPU); the "
        "token stream's speed in loops is the bug"),
    "incdemo/func_gradient.pov": (
        "timeout", "draws arrows of a pattern function's gradient: about 25,000 calls of the "
        "renderer's agate pattern at one point each, in nested #while loops, 10-20 s on this "
        "machine (the token stream's speed in loops, and numpy's cost per call of one point)"),
    "advanced/isocacti.pov": (
        "timeout", "places its cacti with trace() on an isosurface and calls a pattern function "
        "in loops: 15-20 s on this machine (the same two costs)"),
}
#: Known failures that are only slow: on a faster machine they may finish in time.
SLOW = frozenset(name for name, (outcome, _) in KNOWN_FAILURES.items() if outcome == "timeout")

ROOT, HOW_FOUND = corpus.corpus_root()
VERDICTS = corpus.read_verdicts()

needs_corpus = [
    pytest.mark.povray,
    pytest.mark.skipif(ROOT is None, reason=f"POV-Ray's sample scenes are missing: {HOW_FOUND}"),
    pytest.mark.skipif(VERDICTS is None, reason="no tests/data/corpus_povray.json "
                                                "(python -m bench.corpus --povray writes it)"),
]


@pytest.fixture(scope="module")
def corpus_loads() -> dict[str, dict]:
    """ddrlang.load's outcome on every POV-Ray-ok scene, by scene name."""
    scenes = corpus.povray_ok_scenes(VERDICTS, ROOT)
    start = time.perf_counter()
    results = corpus.load_scenes(scenes, timeout=HANG_SECONDS)
    print(f"\n{len(scenes)} scenes loaded in {time.perf_counter() - start:.1f} s")
    return {corpus.scene_name(scene, ROOT): outcome for scene, outcome in results.items()}


pytestmark = needs_corpus


def test_the_committed_verdicts_cover_the_installed_corpus():
    installed = {corpus.scene_name(path, ROOT) for path in corpus.corpus_scenes()}
    judged = set(VERDICTS["scenes"])
    assert installed == judged, (
        "the installed corpus is not the one POV-Ray judged: rerun python -m bench.corpus --povray "
        f"(not judged: {sorted(installed - judged)[:5]}, gone: {sorted(judged - installed)[:5]})")


def test_every_povray_ok_scene_loads_or_fails_with_a_ddr_error_naming_a_line(corpus_loads):
    failing = {name: r for name, r in corpus_loads.items() if r["outcome"] in ("traceback", "timeout")}
    unexpected = {name: (r["outcome"], f"{r.get('error_type', '')}: {r.get('message', '')} "
                                       f"({r.get('where', '')})")
                  for name, r in failing.items() if name not in KNOWN_FAILURES}
    assert unexpected == {}, "tracebacks or hangs of the front end"
    fixed = sorted(name for name in KNOWN_FAILURES if name not in failing and name not in SLOW)
    assert fixed == [], "these scenes no longer fail: remove them from KNOWN_FAILURES"
    wrong_kind = {name: r["outcome"] for name, r in failing.items()
                  if r["outcome"] != KNOWN_FAILURES[name][0]}
    assert wrong_kind == {}, "these known failures now fail another way"
    no_line = {name: f"{r['file']}:{r['line']}: {r['message']}" for name, r in corpus_loads.items()
               if r["outcome"] == "ddr_error" and r["line"] <= 0}
    assert no_line == {}, "a DdrError must say where in the scene the problem is"


def test_the_load_rate_does_not_fall_below_the_floor(corpus_loads):
    loaded = sum(r["outcome"] == "loaded" for r in corpus_loads.values())
    rate = loaded / len(corpus_loads)
    assert rate >= LOAD_RATE_FLOOR, (
        f"{loaded} of {len(corpus_loads)} POV-Ray-ok scenes load ({rate:.1%}), under the floor "
        f"{LOAD_RATE_FLOOR:.1%}")
