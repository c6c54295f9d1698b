"""Every example, compiled for every golden device, gives exactly its golden files;
the fixed scene renders in POV-Ray in gamut; compiling the output again changes nothing."""
from __future__ import annotations

import pytest

import ddrc.pipeline
from golden import DEVICES, compile_example, example_scenes, golden_paths, summary_json
from solver import FitStatus

CASES = [(scene, device) for scene in example_scenes() for device in DEVICES]
IDS = [f"{scene.stem}-{device}" for scene, device in CASES]


@pytest.fixture(scope="module")
def outcomes():
    return {}


def outcome_for(outcomes, scene, device):
    key = (scene, device)
    if key not in outcomes:
        outcomes[key] = compile_example(scene, device)
    return outcomes[key]


def test_there_are_examples_for_every_purpose():
    names = {scene.stem for scene in example_scenes()}
    assert {"highlight", "saturated", "mirror", "brand", "wide_gamut", "in_gamut"} <= names


@pytest.mark.parametrize("scene,device", CASES, ids=IDS)
def test_rewritten_scene_matches_golden(outcomes, scene, device):
    text_path, _ = golden_paths(scene, device)
    assert outcome_for(outcomes, scene, device).text == text_path.read_text(encoding="utf-8")


@pytest.mark.parametrize("scene,device", CASES, ids=IDS)
def test_summary_matches_golden(outcomes, scene, device):
    _, summary_path = golden_paths(scene, device)
    assert summary_json(outcome_for(outcomes, scene, device).report) == summary_path.read_text(encoding="utf-8")


@pytest.mark.parametrize("scene,device", CASES, ids=IDS)
def test_every_example_converges(outcomes, scene, device):
    assert outcome_for(outcomes, scene, device).status == FitStatus.CONVERGED


@pytest.mark.parametrize("scene,device", CASES, ids=IDS)
def test_compiling_the_output_again_changes_nothing(outcomes, scene, device):
    fixed = outcome_for(outcomes, scene, device).text
    again = ddrc.compile(fixed, filename=scene.name, device=device)
    assert again.text == fixed
    assert again.report["iterations"] == 0


def test_in_gamut_example_comes_back_unchanged(outcomes):
    scene = next(s for s in example_scenes() if s.stem == "in_gamut")
    for device in DEVICES:
        assert outcome_for(outcomes, scene, device).text == scene.read_text(encoding="utf-8")


@pytest.mark.povray
@pytest.mark.parametrize("scene,device", CASES, ids=IDS)
def test_povray_renders_fixed_scene_in_gamut(outcomes, scene, device):
    """The check that matters to a user: POV-Ray's own pixels of the fixed scene fit."""
    from renderer.povray import render_povray
    from solver.devices import get

    options = ddrc.pipeline.Options(device=device)
    outcome = outcome_for(outcomes, scene, device)
    image = render_povray(outcome.text, options.width, options.height).image
    working_space = outcome.report["working_space"]
    dev = get(device)
    de = dev.delta_e(dev.to_device(image.reshape(-1, 3), working_space))
    # POV-Ray writes half floats (relative precision ~5e-4): allow for that rounding.
    assert de.max() <= options.tolerance + 0.1, f"max ΔE00 {de.max():.3f} on POV-Ray's pixels"
