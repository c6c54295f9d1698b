"""ddrc draws POV-Ray's own sample scenes as POV-Ray does (docs/corpus.md, "What ddrc draws").

tests/data/corpus_drawn.json lists the scenes of Debian's povray-examples that ddrc
drew matching POV-Ray when ``python -m bench.corpus_draw --docs`` last ran: each
must still load with nothing undrawn, and ddrc's picture at 80x60 must still agree
with POV-Ray's on at least 99.9 % of the pixels.  The selected scenes are drawn
once, in bench.corpus's pool of worker processes (the bench's own task,
``corpus_draw.DRAW_TASK``), and each test reads its scene's outcome.  Skipped,
with the reason, where the corpus or POV-Ray is missing.
"""
from __future__ import annotations

import json

import pytest

from bench import corpus, corpus_draw
from renderer.povray import povray_executable

ROOT, HOW_FOUND = corpus.corpus_root()
LISTED = (json.loads(corpus_draw.DRAWN_PATH.read_text(encoding="utf-8"))["scenes"]
          if corpus_draw.DRAWN_PATH.exists() else {})

pytestmark = [
    pytest.mark.povray,
    pytest.mark.skipif(ROOT is None, reason=f"POV-Ray's sample scenes are missing: {HOW_FOUND}"),
    pytest.mark.skipif(povray_executable() is None, reason="povray is not installed"),
]


def test_the_list_is_not_empty():
    assert LISTED, f"{corpus_draw.DRAWN_PATH.name} lists no scene: run python -m bench.corpus_draw --docs"


@pytest.fixture(scope="module")
def drawn(request) -> dict[str, dict]:
    """``corpus_draw.draw_outcome`` of each listed scene this run selects, by scene name,
    two at a time in worker processes (a scene that hangs counts as ``timeout``)."""
    names = sorted({item.callspec.params["name"] for item in request.session.items
                    if item.module is request.module and hasattr(item, "callspec")})
    results = corpus.load_scenes([ROOT / name for name in names], corpus_draw.DRAW_TIMEOUT,
                                 task=corpus_draw.DRAW_TASK)
    return {corpus.scene_name(path, ROOT): outcome for path, outcome in results.items()}


@pytest.mark.parametrize("name", sorted(LISTED))
def test_listed_scene_is_drawn_as_povray_draws_it(name, drawn):
    outcome = drawn[name]
    assert outcome.get("features", []) == [], "ddrc no longer draws all of it"
    assert outcome["outcome"] == "matches", (
        f"{outcome.get('disagreeing')} of {corpus_draw.DRAW_SIZE[0] * corpus_draw.DRAW_SIZE[1]} "
        f"pixels differ from POV-Ray's ({outcome})")
