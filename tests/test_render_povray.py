"""The symbolic renderer agrees with POV-Ray 3.7 (docs/povray-shading.md).

Every example scene, every feature scene in tests/scenes and the benchmark
scene are rendered by ``povray +FE -A`` (linear half-float EXR) and by
``renderer.render``; ``evaluate()`` at the scene's own colours must match
within 2e-3 relative + 1e-4 absolute (half floats carry ~5e-4 relative) on at
least 99.9% of the pixels, and the pixels that do not are listed here by scene
(silhouette ties between two surfaces at the same depth).  None is needed at
the moment: every pixel of every scene agrees.
"""
from pathlib import Path

import numpy as np
import pytest

import ddrlang
from renderer import render
from renderer.povray import disagreeing, render_povray

ROOT = Path(__file__).resolve().parent.parent
SCENES = (sorted((ROOT / "examples").glob("*.pov")) + sorted((ROOT / "tests" / "scenes").glob("*.ddr"))
          + [ROOT / "bench" / "scenes" / "showroom.ddr"])
WIDTH, HEIGHT = 80, 60

#: Pixels (row, column) allowed to disagree, by scene file name: silhouette ties.
SILHOUETTE_TIES: dict[str, set[tuple[int, int]]] = {}


def _disagreeing(image: np.ndarray, reference: np.ndarray) -> set[tuple[int, int]]:
    bad = disagreeing(image, reference)
    return {(int(r), int(c)) for r, c in zip(*np.nonzero(bad))}


@pytest.mark.povray
@pytest.mark.parametrize("path", SCENES, ids=[p.name for p in SCENES])
def test_evaluate_matches_povray(path):
    text = path.read_text()
    expressions = render(ddrlang.parse(text, str(path), WIDTH, HEIGHT))
    reference = render_povray(text, WIDTH, HEIGHT).image
    bad = _disagreeing(expressions.evaluate(), reference)
    allowed = SILHOUETTE_TIES.get(path.name, set())
    assert bad <= allowed, f"{len(bad - allowed)} pixels differ from povray: {sorted(bad - allowed)[:10]}"
    assert len(bad) <= 0.001 * WIDTH * HEIGHT


def test_feature_scenes_cover_the_language():
    names = {p.stem for p in SCENES}
    required = {"ambient", "diffuse", "phong", "specular", "metallic", "reflection",
                "reflection_color", "emission", "fade", "shadowless", "trace_level_1",
                "trace_level_2", "trace_level_6", "adc_bailout", "box", "cylinder", "triangle",
                "union", "rotations", "roles"}
    assert required <= names


def test_max_trace_level_1_2_6_give_three_pictures():
    """The three trace-level scenes really differ (each equals povray's, above)."""
    images = {}
    for level in (1, 2, 6):
        text = (ROOT / "tests" / "scenes" / f"trace_level_{level}.ddr").read_text()
        images[level] = render(ddrlang.parse(text, width=WIDTH, height=HEIGHT)).evaluate()
    assert np.abs(images[2] - images[1]).max() > 0.05
    assert np.abs(images[6] - images[2]).max() > 0.01


#: Scenes and new colours for the check against POV-Ray's picture of the changed scene.
NEW_COLOURS = [
    ("roles.ddr", {"Sun": [0.7, 1.1, 0.9], "Sea": [0.5, 0.2, 0.35]}),
    ("reflection_color.ddr", {"Tint": [0.9, 0.3, 0.7], "Ball": [0.8, 0.6, 0.1],
                              "Lamp": [2.0, 0.5, 1.0]}),
    ("trace_level_6.ddr", {"Ball": [0.2, 0.9, 0.4], "Glass": [0.6, 0.95, 0.7]}),
    ("metallic.ddr", {"Gold": [0.3, 0.8, 0.95], "Lamp": [0.6, 1.0, 1.6]}),
]


@pytest.mark.povray
@pytest.mark.parametrize("name,new", NEW_COLOURS, ids=[n for n, _ in NEW_COLOURS])
def test_evaluate_at_new_colours_matches_povray_of_the_rewritten_scene(name, new):
    """The independent check of the history: povray renders the scene with the
    new colours written into its text; evaluate() of the original render agrees."""
    path = ROOT / "tests" / "scenes" / name
    text = path.read_text()
    scene = ddrlang.parse(text, str(path), WIDTH, HEIGHT)
    expressions = render(scene)
    rewritten = ddrlang.rewrite(text, scene, {k: np.array(v) for k, v in new.items()})
    written = ddrlang.parse(rewritten, str(path), WIDTH, HEIGHT)  # values as povray reads them
    values = written.symbol_values()[expressions.symbol_ids]
    predicted = expressions.evaluate(values)
    reference = render_povray(rewritten, WIDTH, HEIGHT).image
    assert _disagreeing(predicted, reference) == set()
    assert np.abs(predicted - expressions.evaluate()).max() > 0.05  # the colours changed it


@pytest.mark.povray
def test_trace_time_is_read_from_povrays_statistics():
    """With statistics the log holds POV-Ray's "Trace Time", a part of the process's
    wall time; without them there is none to read."""
    text = (ROOT / "examples" / "saturated.pov").read_text()
    timed = render_povray(text, WIDTH, HEIGHT, statistics=True)
    assert "Trace Time:" in timed.log
    assert 0.0 <= timed.trace_seconds < timed.seconds
    plain = render_povray(text, WIDTH, HEIGHT)
    assert plain.trace_seconds is None
    assert np.array_equal(plain.image, timed.image)
