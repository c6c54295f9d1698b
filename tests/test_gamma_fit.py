"""Fitting scenes POV-Ray renders with gamma: ``ddrc --device printer`` on the
saturated example written as an ``assumed_gamma 2.2`` scene and as a legacy
``#version 3.5`` scene (gamma correction off, sRGB-decoded light).  POV-Ray's
own render of the output is in the printer's gamut, and a second run changes
nothing (docs/povray-shading.md, "Gamma")."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

import ddrlang
from ddrc.cli import main
from renderer import render
from solver.devices import get

ROOT = Path(__file__).resolve().parent.parent
SIZE = ["--width", "96", "--height", "72"]
TOLERANCE = 0.5

HEADS = {
    "gamma2.2": "#version 3.7;\nglobal_settings { assumed_gamma 2.2 }",
    "v3.5": "#version 3.5;",
}


def scene_text(head: str) -> str:
    text = (ROOT / "examples" / "saturated.pov").read_text(encoding="utf-8")
    return text.replace("#version 3.7;\nglobal_settings { assumed_gamma 1.0 }", head)


@pytest.fixture(scope="module", params=sorted(HEADS))
def fitted(request, tmp_path_factory):
    folder = tmp_path_factory.mktemp(request.param)
    source = folder / "scene.pov"
    source.write_text(scene_text(HEADS[request.param]), encoding="utf-8")
    out, report, images = folder / "fixed.pov", folder / "report.json", folder / "images"
    code = main([str(source), "--device", "printer", "-o", str(out), "--report", str(report),
                 "--images", str(images), "-q", *SIZE])
    return request.param, source, out, code, json.loads(report.read_text(encoding="utf-8"))


def test_the_scene_needs_the_fit_and_it_converges(fitted):
    name, source, out, code, report = fitted
    assert code == 0, report["message"]
    assert report["status"] == "converged" and report["iterations"] > 0
    assert report["history"][0]["max_de"] > 5.0
    assert report["gamma"] == ddrlang.parse(source.read_text()).settings.gamma.reason
    # the fit saw the transferred picture: the same colours on linear light differ
    assert out.read_text() != source.read_text()


@pytest.mark.povray
def test_povray_renders_the_fitted_scene_in_gamut(fitted):
    from renderer.povray import disagreeing, render_povray

    name, source, out, code, report = fitted
    text = out.read_text(encoding="utf-8")
    image = render_povray(text, report["width"], report["height"]).image
    device = get("printer")
    de = device.delta_e(device.to_device(image.reshape(-1, 3), report["working_space"]))
    assert de.max() <= TOLERANCE + 0.1, f"max ΔE00 {de.max():.3f} on POV-Ray's pixels"
    # and ddrc's picture of the fitted scene is POV-Ray's
    mine = render(ddrlang.parse(text, width=report["width"], height=report["height"])).evaluate()
    assert not disagreeing(mine, image).any()


def test_a_second_run_changes_nothing(fitted, tmp_path):
    name, source, out, code, report = fitted
    again, again_report = tmp_path / "again.pov", tmp_path / "again.json"
    assert main([str(out), "--device", "printer", "-o", str(again), "--report",
                 str(again_report), "-q", *SIZE]) == 0
    assert again.read_text() == out.read_text()
    assert json.loads(again_report.read_text())["iterations"] == 0


@pytest.mark.povray
def test_the_pictures_written_are_povrays(fitted):
    """``--images``: before.exr is POV-Ray's picture of the scene, after.exr its
    picture of the output (half floats: the agreement rule's tolerance)."""
    from renderer.povray import disagreeing, read_exr, render_povray

    name, source, out, code, report = fitted
    images = out.parent / "images"
    for picture, scene in (("before", source), ("after", out)):
        reference = render_povray(scene.read_text(), report["width"], report["height"]).image
        assert not disagreeing(read_exr(images / f"{picture}.exr"), reference).any(), picture
