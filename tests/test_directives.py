"""POV-Ray's directives, carried out as the scene is read (ddrlang/stream.py).

Each directive's effect is checked on what the Scene holds (positions, colours,
counts) and, where POV-Ray can show it, against POV-Ray's own render of the
same scene; limits and mistakes end in a located DdrError, never a hang.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import ddrlang
from ddrlang.parser import default_library_paths
from ddrlang import errors

HEAD = ("#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n"
        "camera { location <0, 2, -8> look_at <0, 1, 0> }\n"
        "light_source { <3, 9, -7> color rgb 1 }\n")


def scene(body: str, **options):
    return ddrlang.parse(HEAD + body, **options)


def centres(sc) -> list[tuple[float, float, float]]:
    """World centres of the scene's spheres, in order."""
    return [tuple(np.round(obj.transform[:3, :3] @ obj.shape["center"] + obj.transform[:3, 3], 9))
            for obj in sc.objects if obj.shape.kind == "sphere"]


# --- directives and what the Scene holds afterwards --------------------------------
CASES = {
    "#declare again: the last one wins":
        ("#declare X = 1; #declare X = X + 2;\nsphere { <X, 0, 0>, 0.5 }", [(3, 0, 0)]),
    "#while reads its body again":
        ("#declare I = 0;\n#while (I < 3)\n sphere { <I, 0, 0>, 0.2 }\n #declare I = I + 1;\n#end",
         [(0, 0, 0), (1, 0, 0), (2, 0, 0)]),
    "#while inside a union":
        ("union {\n #declare I = 0;\n #while (I < 2) sphere { <0, I, 0>, 0.2 } #declare I = I + 1; #end\n}",
         [(0, 0, 0), (0, 1, 0)]),
    "#for counts with its step":
        ("#for (K, 1, 5, 2) sphere { <K, 0, 0>, 0.2 } #end", [(1, 0, 0), (3, 0, 0), (5, 0, 0)]),
    "#for counts down":
        ("#for (K, 2, 1, -1) sphere { <K, 0, 0>, 0.2 } #end", [(2, 0, 0), (1, 0, 0)]),
    "#if takes its branch":
        ("#if (2 > 1) sphere { <1, 0, 0>, 0.2 } #else sphere { <2, 0, 0>, 0.2 } #end",
         [(1, 0, 0)]),
    "#else is taken when the condition is false":
        ("#if (0) sphere { <1, 0, 0>, 0.2 } #else sphere { <2, 0, 0>, 0.2 } #end", [(2, 0, 0)]),
    "#elseif":
        ("#declare N = 2;\n#if (N = 1) sphere { <1, 0, 0>, 0.2 }\n#elseif (N = 2) "
         "sphere { <2, 0, 0>, 0.2 }\n#else sphere { <3, 0, 0>, 0.2 } #end", [(2, 0, 0)]),
    "#ifdef and #ifndef":
        ("#declare A = 1;\n#ifdef (A) sphere { <1, 0, 0>, 0.2 } #end\n"
         "#ifndef (B) sphere { <2, 0, 0>, 0.2 } #end", [(1, 0, 0), (2, 0, 0)]),
    "#undef":
        ("#declare A = 1; #undef A\n#ifdef (A) sphere { <1, 0, 0>, 0.2 } #else "
         "sphere { <2, 0, 0>, 0.2 } #end", [(2, 0, 0)]),
    "#switch with #case and #range":
        ("#declare V = 4;\n#switch (V)\n #case (1) sphere { <1, 0, 0>, 0.2 } #break\n"
         " #range (3, 5) sphere { <4, 0, 0>, 0.2 } #break\n #else sphere { <9, 0, 0>, 0.2 }\n#end",
         [(4, 0, 0)]),
    "#switch falls to #else":
        ("#switch (7)\n #case (1) sphere { <1, 0, 0>, 0.2 } #break\n"
         " #else sphere { <9, 0, 0>, 0.2 }\n#end", [(9, 0, 0)]),
    "#macro with parameters and a local scope":
        ("#macro Ball(P, R) #local Q = P + <0, 1, 0>; sphere { Q, R } #end\n"
         "Ball(<1, 0, 0>, 0.2) Ball(<2, 0, 0>, 0.3)", [(1, 1, 0), (2, 1, 0)]),
    "a macro returns a value":
        ("#macro Twice(A) (2 * A) #end\n#declare X = Twice(1.5);\nsphere { <X, 0, 0>, 0.2 }",
         [(3, 0, 0)]),
    "a macro's #local does not leak":
        ("#declare Q = 5;\n#macro M() #local Q = 1; #end\nM()\nsphere { <Q, 0, 0>, 0.2 }",
         [(5, 0, 0)]),
    "nested loops":
        ("#for (I, 0, 1) #for (J, 0, 1) sphere { <I, J, 0>, 0.1 } #end #end",
         [(0, 0, 0), (0, 1, 0), (1, 0, 0), (1, 1, 0)]),
    "logic and comparisons":
        ("#if ((1 < 2) & !(3 <= 2) | 0) sphere { <1, 0, 0>, 0.2 } #end", [(1, 0, 0)]),
    "commas between a shape's arguments may be left out":
        ("sphere { <1, 0, 0> 0.2 } cylinder { <0, 0, 0> <0, 1, 0> 0.1 }", [(1, 0, 0)]),
    "a 2-vector is promoted with z = 0":
        ("sphere { <1, 2>, 0.2 }", [(1, 2, 0)]),
    "functions and constants":
        ("sphere { <sqrt(4), max(1, 3, 2), int(-2.5)>, 0.2 }\n"
         "sphere { <vlength(<3, 4, 0>), pow(2, 3), mod(7, 4) + degrees(pi) / 180>, 0.2 }",
         [(2, 3, -2), (5, 8, 4)]),
    "version, true and false":
        ("#if (version >= 3.7 & true & !false) sphere { <1, 0, 0>, 0.2 } #end", [(1, 0, 0)]),
}


@pytest.mark.parametrize("body,expected", list(CASES.values()), ids=list(CASES))
def test_directive_effects(body, expected):
    assert centres(scene(body)) == [tuple(float(c) for c in e) for e in expected]


def test_a_colour_declared_twice_is_a_variable_per_declaration():
    sc = scene("#declare Sky = rgb 0.4;\nsphere { 0, 1 pigment { Sky } }\n"
               "#declare Sky = rgb 0.5;\nsphere { x, 1 pigment { Sky } }")
    assert sorted(sc.colors) == ["Sky", "Sky (line 7)"]
    first, second = (obj.texture.pigment.terms[0][1] for obj in sc.objects)
    assert sc.symbols[first].name == "Sky" and sc.symbols[second].name == "Sky (line 7)"


@pytest.mark.parametrize("pigment,value,filter_transmit", [
    ("C + <0.1, 0.2, 0.3>", (0.6, 0.7, 0.8), (0.0, 0.0)),  # a vector promotes to its rgb
    ("rgb C", (0.5, 0.5, 0.5), (0.0, 0.0)),
    ("C + 0.1", (0.6, 0.6, 0.6), (0.1, 0.1)),  # a float promotes to filter and transmit too
    ("C filter 0.7", (0.5, 0.5, 0.5), (0.7, 0.0)),  # a component set, not added
    ("C * 0.5 transmit 0.25", (0.25, 0.25, 0.25), (0.0, 0.25)),
    ("rgb <0.2, 0.3, 0.4> filter 0.6 transmit 0.1", (0.2, 0.3, 0.4), (0.6, 0.1)),
    ("red 0.7 blue 1 filter 0.9", (0.7, 0.0, 1.0), (0.9, 0.0)),
])
def test_floats_and_vectors_in_colour_expressions_promote_as_in_povray(pigment, value,
                                                                         filter_transmit):
    sc = scene(f"#declare C = rgb 0.5;\nsphere {{ 0, 1 pigment {{ {pigment} }} }}")
    pigment = sc.objects[0].texture.pigment
    np.testing.assert_allclose(pigment.value(sc.symbols), value)
    np.testing.assert_allclose(pigment.filter_transmit(sc.symbols), filter_transmit)


def test_debug_and_warning_are_notes():
    sc = scene('#debug "hello\\n"\n#warning "careful"\nsphere { 0, 1 }')
    assert any(note.endswith("debug: hello") for note in sc.warnings)
    assert any(note.endswith("warning: careful") for note in sc.warnings)


# --- includes ------------------------------------------------------------------------
def test_include_searches_the_scene_folder_then_the_library_paths(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "shared.inc").write_text("#declare Shared = rgb <0.1, 0.2, 0.3>;\n")
    (tmp_path / "local.inc").write_text('#include "shared.inc"\n#declare Local = 2;\n')
    main = tmp_path / "main.pov"
    main.write_text(HEAD + '#include "local.inc"\nsphere { <Local, 0, 0>, 1 pigment { Shared } }\n')
    sc = ddrlang.load(main, library_paths=[tmp_path / "lib"])
    assert centres(sc) == [(2.0, 0.0, 0.0)]
    shared = sc.colors["Shared"]
    np.testing.assert_array_equal(shared.value, [0.1, 0.2, 0.3])
    assert shared.literal.filename == str(tmp_path / "lib" / "shared.inc")
    assert shared.included_by.line == 5  # the #include in the scene's own file


def test_an_error_in_an_include_file_names_it_and_the_chain(tmp_path):
    (tmp_path / "bad.inc").write_text("#declare A = 1;\n#declare B = undefined_name;\n")
    main = tmp_path / "main.pov"
    main.write_text(HEAD + '#include "bad.inc"\n')
    with pytest.raises(errors.DdrNameError) as info:
        ddrlang.load(main)
    err = info.value
    assert (Path(err.filename).name, err.line, err.column) == ("bad.inc", 2, 14)
    assert err.included_from == (f"{main}:5:1",)
    assert f"(included from {main}:5:1)" in str(err)


@pytest.mark.skipif(not default_library_paths(),
                    reason="no POV-Ray installation (povray.ini's Library_Path) to include from")
def test_colors_inc_names_are_colour_variables():
    sc = scene('#include "colors.inc"\nsphere { 0, 1 pigment { color Red } }\n'
               "plane { y, -1 pigment { Gray50 } }\n")
    red, white = sc.colors["Red"], sc.colors["White"]
    assert red.roles == {"pigment"} and white.roles == {"pigment"}  # Gray50 is White * 0.5
    assert red.included_by.line == 5 and red.literal.filename.endswith("colors.inc")
    assert sc.objects[1].texture.pigment.terms == ((0.5, white.id),)


# --- limits and mistakes: a located error, never a hang ---------------------------------
MISTAKES = [
    ("#while (1) #end", errors.DdrValueError, "more than"),
    ("#macro Again() Again() #end\nAgain()", errors.DdrValueError, "macro calls nest"),
    ("#if (1) sphere { 0, 1 }", errors.DdrSyntaxError, "#if without its #end"),
    ("#end", errors.DdrSyntaxError, "#end without"),
    ('#error "stop here"', errors.DdrValueError, "#error: stop here"),
    ("#for (I, 0, 3, 0) #end", errors.DdrValueError, "step of 0"),
    ("#declare A = 1 sphere { 0, 1 }", errors.DdrSyntaxError, "missing ';'"),
    ("#macro M(A) #end\nM(1, 2)", errors.DdrValueError, "takes 1 argument"),
]


@pytest.mark.parametrize("body,cls,words", MISTAKES, ids=[m[2] for m in MISTAKES])
def test_mistakes_are_located_errors(body, cls, words, monkeypatch):
    from ddrlang import stream

    monkeypatch.setattr(stream, "MAX_TOKENS", 100_000)  # the endless loop ends sooner
    with pytest.raises(cls) as info:
        scene(body)
    assert words in info.value.message and info.value.line > 0


def test_an_include_of_itself_stops_at_the_nesting_limit(tmp_path):
    main = tmp_path / "self.inc"
    main.write_text('#include "self.inc"\n')
    with pytest.raises(errors.DdrValueError) as info:
        ddrlang.load(main)
    assert "nest more than 32" in info.value.message


# --- against POV-Ray -------------------------------------------------------------------
@pytest.mark.povray
@pytest.mark.parametrize("body", [CASES[k][0] for k in ("#while reads its body again",
                                                       "#macro with parameters and a local scope",
                                                       "#switch with #case and #range",
                                                       "nested loops")])
def test_povray_draws_the_same_picture(body):
    from renderer import render
    from renderer.povray import disagreeing, render_povray

    text = HEAD + "plane { y, -1 pigment { rgb 0.5 } }\n" + body.replace(
        "0.2 }", "0.2 pigment { rgb <1, 0.5, 0.2> } }").replace("0.1 }", "0.1 pigment { rgb 1 } }")
    ours = render(ddrlang.parse(text, width=40, height=30)).evaluate()
    theirs = render_povray(text, 40, 30).image
    bad = disagreeing(ours, theirs)
    assert bad.sum() <= 1, f"{bad.sum()} pixels differ"


def test_a_declared_camera_is_used_and_changed_by_a_camera_block():
    sc = ddrlang.parse("#version 3.7;\n#declare Cam = camera { location <0, 2, -5> look_at <0, 1, 0> }\n"
                       "camera { Cam location <1, 2, -5> }\nsphere { 0, 1 }\n")
    np.testing.assert_array_equal(sc.camera.location, [1, 2, -5])


@pytest.mark.povray
@pytest.mark.parametrize("flag", ["no_shadow", "hollow"])
def test_object_flags_povray_draws_alike(flag):
    """``no_shadow``: the object casts no shadow; ``hollow``: nothing to see without
    media or fog inside."""
    from ddrc.pipeline import check_drawable
    from renderer import render
    from renderer.povray import disagreeing, render_povray

    text = (HEAD + "plane { y, -1 pigment { rgb 0.8 } }\n"
            f"sphere {{ <0, 0.5, 0>, 1 pigment {{ rgb <1, 0.5, 0.2> }} {flag} }}\n")
    scene = ddrlang.parse(text, width=40, height=30)
    check_drawable(scene)
    ours = render(scene).evaluate()
    theirs = render_povray(text, 40, 30).image
    bad = disagreeing(ours, theirs)
    assert bad.sum() <= 1, f"{bad.sum()} pixels differ"


def test_no_shadow_takes_the_object_out_of_the_shadow_rays_only():
    from renderer import render

    plane = "plane { y, -1 pigment { rgb 1 } }\n"
    with_shadow = ddrlang.parse(HEAD + plane + "sphere { <0, 0.5, 0>, 1 }\n", width=40, height=30)
    without = ddrlang.parse(HEAD + plane + "sphere { <0, 0.5, 0>, 1 no_shadow }\n",
                            width=40, height=30)
    assert [o.casts_shadow for o in without.objects] == [True, False]
    lit, shadowed = render(without).evaluate(), render(with_shadow).evaluate()
    assert (lit >= shadowed - 1e-12).all() and (lit > shadowed + 0.01).any()  # the shadow is gone
