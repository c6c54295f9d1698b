"""``// ddr: vary literals`` and ``--vary-literals``: a scene's inline colour literals
as colour variables, named by their place and rewritten where they are."""
from __future__ import annotations

import pytest

import ddrc
import ddrlang
from ddrc.cli import main
from solver import FitStatus

SCENE = """#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 1, -4> look_at <0, 1, 0> }
light_source { <3, 5, -3> color rgb 1 }
#declare K = 0.5;
sphere { <-1, 1, 0>, 0.9 pigment { rgb <0.02, 0.05, 0.98> } }
#for (I, 0, 2) sphere { <I, 0, 2>, 0.3 pigment { color red 0.9 green 0.05 } } #end
sphere { <1, 1, 0>, 0.9 pigment { rgb <K, 0.2, 0.1> } }
"""
SMALL = dict(width=64, height=48)


def test_without_it_inline_literals_are_constants():
    assert ddrlang.parse(SCENE).colors == {}


@pytest.mark.parametrize("how", ["argument", "directive"])
def test_each_literal_of_numbers_is_a_variable_named_by_its_place(how):
    scene = (ddrlang.parse(SCENE, vary_literals=True) if how == "argument"
             else ddrlang.parse("// ddr: vary literals\n" + SCENE))
    line = 6 if how == "argument" else 7  # the directive adds a line
    # the light's `rgb 1`, the blue sphere's rgb and the loop's `red 0.9 green 0.05`
    assert sorted(scene.colors) == [f"<string>:{line - 2}:33", f"<string>:{line}:36",
                                    f"<string>:{line + 1}:56"]


def test_a_literal_read_in_a_loop_is_one_variable_and_one_with_a_name_is_none():
    scene = ddrlang.parse(SCENE, vary_literals=True)
    loop = scene.colors["<string>:7:56"]
    users = [o for o in scene.objects if o.texture.pigment.terms == ((1.0, loop.id),)]
    assert len(users) == 3
    assert not any(name.startswith("<string>:8:") for name in scene.colors)  # rgb <K, ...>


def test_an_infeasible_fit_suggests_it():
    result = ddrc.compile(SCENE, device="printer", **SMALL)
    assert result.status == FitStatus.INFEASIBLE and "--vary-literals" in result.message


def test_the_literals_are_rewritten_in_place_and_a_second_run_changes_nothing():
    result = ddrc.compile(SCENE, device="printer", vary_literals=True, **SMALL)
    assert result.status == FitStatus.CONVERGED
    lines, before = result.text.splitlines(), SCENE.splitlines()
    assert lines[5].startswith("sphere { <-1, 1, 0>, 0.9 pigment { rgb <") and lines[5] != before[5]
    assert lines[7] == before[7]  # the literal with a name stays as it is
    assert {i for i, (a, b) in enumerate(zip(lines, before)) if a != b} <= {3, 5, 6}  # literals
    again = ddrc.compile(result.text, device="printer", vary_literals=True, **SMALL)
    assert again.text == result.text and again.iterations == 0


def test_the_command_takes_the_flag(tmp_path):
    scene = tmp_path / "scene.pov"
    scene.write_text(SCENE)
    out = tmp_path / "out.pov"
    assert main([str(scene), "--device", "printer", "--vary-literals", "-o", str(out),
                 "--width", "64", "--height", "48", "-q"]) == 0
    assert out.read_text().splitlines()[5] != SCENE.splitlines()[5]


@pytest.mark.povray
def test_povray_renders_the_rewritten_scene_in_gamut():
    from renderer.povray import render_povray
    from solver.devices import get

    result = ddrc.compile(SCENE, device="printer", vary_literals=True, **SMALL)
    image = render_povray(result.text, 64, 48).image
    printer = get("printer")
    assert printer.delta_e(printer.to_device(image.reshape(-1, 3))).max() <= 0.5 + 0.1
