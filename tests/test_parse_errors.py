"""Every kind of problem in a scene is a DdrError with file, line, column and words.

The bad scenes in tests/data/bad/ carry their expectation on the first line,
``// expect: ErrorClass line:column words``; each has exactly one error.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

import ddrlang
from ddrlang import errors

BAD = Path(__file__).resolve().parent / "data" / "bad"
BAD_SCENES = sorted(BAD.glob("*.ddr"))
_EXPECT = re.compile(rb"// expect: (\w+) (\d+):(\d+) (.*)")


def expectation(path: Path):
    first = path.read_bytes().split(b"\n", 1)[0]
    match = _EXPECT.fullmatch(first)
    assert match, f"{path.name} has no '// expect:' line"
    cls, line, column, words = match.groups()
    return getattr(errors, cls.decode()), int(line), int(column), words.decode()


def read_bad(path: Path):
    """Read a bad scene as ddrc does: load it, then ask whether it can be drawn (a
    scene with a part ddrc does not draw yet loads, and is refused before rendering)."""
    from ddrc.pipeline import check_drawable

    check_drawable(ddrlang.load(path))


def test_there_is_a_bad_scene_for_every_error_class():
    classes = {expectation(p)[0] for p in BAD_SCENES}
    assert {errors.DdrSyntaxError, errors.DdrNameError, errors.DdrTypeError,
            errors.DdrUnsupportedError, errors.DdrValueError} <= classes


@pytest.mark.parametrize("path", BAD_SCENES, ids=[p.stem for p in BAD_SCENES])
def test_bad_scene_reports_class_position_and_words(path):
    cls, line, column, words = expectation(path)
    with pytest.raises(errors.DdrError) as info:
        read_bad(path)
    err = info.value
    assert type(err) is cls, str(err)
    assert (err.line, err.column) == (line, column), str(err)
    assert words in err.message
    assert err.filename == str(path)


@pytest.mark.parametrize("path", [p for p in BAD_SCENES if expectation(p)[1] > 0],
                         ids=lambda p: p.stem)
def test_report_shows_the_line_with_a_caret_under_the_column(path):
    with pytest.raises(errors.DdrError) as info:
        read_bad(path)
    report_lines = str(info.value).splitlines()
    assert report_lines[0].startswith(f"{path}:{info.value.line}:{info.value.column}: ")
    source, caret = report_lines[1], report_lines[2]
    assert caret.strip() == "^"
    assert len(caret) - 1 == 4 + info.value.column - 1  # 4 spaces of indent
    assert source.strip()


def test_missing_file_is_a_usage_error(tmp_path):
    with pytest.raises(errors.DdrUsageError, match="no such file"):
        ddrlang.load(tmp_path / "nope.ddr")


def test_a_directory_is_a_usage_error(tmp_path):
    with pytest.raises(errors.DdrUsageError, match="cannot read the scene"):
        ddrlang.load(tmp_path)


def test_text_that_is_not_a_string_is_a_usage_error():
    with pytest.raises(errors.DdrUsageError, match="must be text"):
        ddrlang.parse(b"sphere { 0, 1 }")


@pytest.mark.parametrize("text", ["", "   \n\t\n", "// only a comment\n", "/* only */"])
def test_empty_scene(text):
    with pytest.raises(errors.DdrValueError, match="the scene is empty"):
        ddrlang.parse(text)


@pytest.mark.parametrize("text,words", [
    ("#declare C = rgb 1; sphere { 0, 1 pigment { C * C } }", "cannot multiply two colours"),
    ("sphere { 0, 1 pigment { rgb Sky } }", "undefined identifier 'Sky'"),
    ("#declare F = finish { phong 1 } sphere { 0, 1 pigment { F } }", "expected a colour, found a finish"),
    ("#declare C = rgb 1; sphere { 0, 1 finish { C } }", "'C' is a colour, not a finish"),
    ("#declare S = sphere { 0, 1 } sphere { 0, 1 pigment { S } }", "found an object"),
    ("#declare C = rgb 1; object { C }", "'C' is a colour, not an object"),
    ("sphere { 0, 1 finish { diffuse rgb 1 } }", "expected a float, found a colour"),
    ("sphere { 0, 1 finish { ambient \"dim\" } }", "ambient needs a float or a colour"),
    ("#declare C = rgb 1; sphere { 0, 1 pigment { C / C } }", "cannot divide by a colour"),
    ("sphere { 0, 1 pigment { rgb 1 / 0 } }", "division by zero"),
    ("sphere { 0, <1,1,1> / <0,1,1> }", "division by zero"),
    ("sphere { 0, 1e300 * 1e300 }", "not a finite number"),
    ("#declare C = rgbt <1, 1, 1, 0> * <1, 2, 3>;",
     "the components of rgbt can only be multiplied or divided by floats"),
    ("#declare V = min_extent(1);", "min_extent takes one object, found a float"),
    ("#declare T = cone { 0, 1, <1, 1, 1>, 0.5 } #declare V = max_extent(T);",
     "max_extent of a cone whose axis is not along x, y or z"),
    ("#declare C = cylinder { 0, <1, 1, 1>, 1 } #declare V = min_extent(C);",
     "min_extent of a cylinder whose axis is not along x, y or z"),
    ("#if (\"a\" < 1) #end", "expected a float, found a string"),
    ("#declare B = blob { sphere { 0, 1, 1 } } #declare P = trace(B, -z, z);",
     "trace needs ddrc's renderer: the scene was read without one"),
    ("#declare S = sphere { 0, 1 } #declare I = inside(S, 0);",
     "inside needs ddrc's renderer: the scene was read without one"),
    ("#declare S = sphere { 0, 1 } #declare P = trace(S, -z, z, 1);",
     "trace's fourth argument is the name of a declared vector"),
    ("#declare S = sphere { 0, 1 } #declare P = trace(S, -z, 0);",
     "trace's direction is the zero vector"),
    ("#declare D = intersection { sphere { 0, 1 } quadric { <1, 1, 0>, 0, 0, -1 } }"
     " #declare P = min_extent(D);",
     "min_extent of a quadric in a CSG intersection: ddrc does not know its bounding box"),
])
def test_type_and_value_errors(text, words):
    with pytest.raises(errors.DdrError) as info:
        ddrlang.parse(text)
    assert words in info.value.message


@pytest.mark.parametrize("text,words", [
    ("plane { 0, 1 }", "the plane's normal is the zero vector"),
    ("box { 0, 1 } cylinder { 0, 0, 1 }", "base and cap are the same point"),
    ("cylinder { 0, y, -1 }", "radius must be positive"),
    ("sphere { 0, 1 matrix <1, 0, 0, 0, 1, 1, 0, 1, 1, 0, 0, 0> }", "the matrix is singular"),
    ("triangle { 0, x, 2*x }", "the triangle is degenerate"),
    ("sphere { 0, 1 open }", "'open' applies only to a cylinder, a cone, a sor, a prism or an "
     "isosurface"),
    ("sphere { 0, 1 clipped_by { } }", "an empty clipped_by"),
    ("sphere { 0, 1 bounded_by { box { -1, 1 } } bounded_by { clipped_by } }",
     "'bounded_by { clipped_by }' after an earlier bounded_by"),
    ("sphere { 0, 1 sturm }", "'sturm' applies only to a torus"),
    ("cone { 0, 1, 0, 0.5 }", "the cone's base and cap are the same point"),
    ("cone { 0, -1, y, 0.5 }", "the cone's radii must not be negative"),
    ("cone { 0, 0, y, 0 }", "the cone's radii are both 0"),
    ("disc { 0, 0, 1 }", "the disc's normal is the zero vector"),
    ("disc { 0, y, 0 }", "the disc's radius must be positive"),
    ("disc { 0, y, 1, -0.5 }", "the disc's hole radius must not be negative"),
    ("torus { 1, 0 }", "the torus's radii must be positive"),
    ("quadric { 0, 0, 0, 1 }", "the quadric has no term in x, y or z"),
    ("poly { 1, <1, 2, 3, 4> }", "the poly's order must be a whole number from 2 to 35"),
    ("poly { 2.5, <1, 2, 3, 4> }", "the poly's order must be a whole number from 2 to 35"),
    ("cubic { <1, 2, 3> }", "a cubic of order 3 has 20 coefficients, not 3"),
    ("poly { 2, <0, 0, 0, 0, 0, 0, 0, 0, 0, 1> }", "the poly has no term in x, y or z"),
    ("camera { angle 180 }", "between 0 and 180"),
    ("camera { right 0 }", "right vector has zero length"),
    ("global_settings { max_trace_level 0 }", "max_trace_level must be a whole number"),
    ("global_settings { adc_bailout -1 }", "adc_bailout must not be negative"),
])
def test_degenerate_geometry_and_bad_settings(text, words):
    with pytest.raises(errors.DdrValueError) as info:
        ddrlang.parse(text)
    assert words in info.value.message


NOT_DRAWN = [
    ("sphere_sweep { linear_spline 2, 0, 1, x, 1 }", "the object 'sphere_sweep'"),
    ("torus { 0.2, 1 }", "a torus whose minor radius exceeds its major"),
    ("julia_fractal { <0, 0, 0, 1> hypercomplex exp }", "the julia_fractal's function 'exp'"),
    ("difference { box { 0, 1 } sphere_sweep { linear_spline 2, 0, 1, x, 1 } }",
     "the object 'sphere_sweep'"),
    ("sphere { 0, 1 clipped_by { sphere_sweep { linear_spline 2, 0, 1, x, 1 } } }",
     "the object 'sphere_sweep'"),
    ("sphere { 0, 1 bounded_by { sphere_sweep { linear_spline 2, 0, 1, x, 1 } } }",
     "the object 'sphere_sweep'"),
    ("mesh { triangle { 0, x, y interior_texture { pigment { rgb 1 } } } }",
     "'interior_texture' in a mesh's triangle"),
    ("sphere { 0, 1 normal { facets 0.5 } }", "the normal pattern 'facets'"),
    ("sphere { 0, 1 interior { ior 1.5 caustics 0.5 } }", "'caustics'"),
    ("sphere { 0, 1 pigment { julia <0.3, 0.2>, 50 } }", "the pigment pattern 'julia'"),
    ("sphere { 0, 1 pigment { julia <0.3, 0.2>, 50 interior 1, 200 exterior 5, 1 } }",
     "the pigment pattern 'julia'"),
    ("sphere { 0, 1 texture { pigment { rgbt 0.5 } } texture { pigment { rgbf 0.5 } } "
     "interior { ior 1.5 } }", "a layered texture on an object with an ior"),
    ("#version 3.1; sphere { 0, 1 texture { pigment { rgb 1 } } texture { pigment { rgbf 0.5 } } }",
     "a layered texture under #version 3.1 or older"),
    ("sphere { 0, 1 texture { pigment { julia <0.3, 0.2>, 50 } } texture { pigment "
     "{ rgbt 0.5 } } }", "the pigment pattern 'julia'"),
    ("sphere { 0, 1 texture { gradient x turbulence 0.3 texture_map { [0 pigment { checker }] "
     "[1 pigment { rgb 1 }] } } }", "turbulence in a texture pattern of patterned textures"),
    ("media { }", "'media'"),
    ("global_settings { radiosity { } }", "'radiosity'"),
    ("global_settings { photons { count 10 } }", "'photons'"),
    ("camera { fisheye location -z normal { bumps 0.5 } }", "a normal on a fisheye camera"),
    ("light_source { 0, rgb 1 projected_through { sphere { 0, 1 } } area_light x, z, 2, 2 }",
     "projected_through on an area light"),
    # ComputeShadowMedia: the fog dims each of an area light's shadow rays
    ("light_source { <0, 5, 0>, rgb 1 area_light x, z, 2, 2 media_attenuation on } "
     "fog { distance 5 rgb 0.5 }", "an area light's media_attenuation in fog"),
    ("sphere { 0, 1 finish { reflection { 0.5 exponent 2 } } }", "'exponent'"),
    # random in POV-Ray 3.7 (its jitter and sample order), never reproduced exactly
    ("camera { location -5*z look_at 0 focal_point 0 aperture 0.4 blur_samples 20 }",
     "'focal_point'"),
    ("camera { location -5*z look_at 0 aperture 0.4 blur_samples 20 }", "'aperture'"),
    ("sphere { 0, 1 pigment { rgb 1 } finish { crand 0.2 } }", "'crand'"),
]


@pytest.mark.parametrize("body,name", NOT_DRAWN, ids=[b for b, _ in NOT_DRAWN])
def test_parts_not_drawn_yet_load_and_are_named_before_rendering(body, name):
    from ddrc.pipeline import check_drawable

    text = f"#version 3.7;\nsphere {{ 0, 1 }}\n{body}"
    scene = ddrlang.parse(text)  # the front end reads it
    with pytest.raises(errors.DdrUnsupportedError) as info:
        check_drawable(scene)
    never = name in ("'media'", "'radiosity'", "'photons'", "'focal_point'", "'aperture'",
                     "'crand'")  # ddrc will never do them exactly
    assert info.value.message == (f"{name} is not drawn by ddrc: it cannot reproduce it exactly"
                                  if never else f"{name} is not drawn by ddrc yet")
    assert info.value.line == 3


def test_an_unknown_directive_is_a_syntax_error():
    with pytest.raises(errors.DdrSyntaxError) as info:
        ddrlang.parse("sphere { 0, 1 }\n  #frobnicate")
    assert info.value.message == "unknown directive '#frobnicate'"
    assert (info.value.line, info.value.column) == (2, 3)


def test_syntax_error_names_what_was_expected_in_words():
    with pytest.raises(errors.DdrSyntaxError) as info:
        ddrlang.parse("camera { location <0, 0, -1> zoom 2 }")
    message = info.value.message
    assert "unexpected 'zoom'" in message
    assert "'location'" in message and "'look_at'" in message
    assert "LOOK_AT" not in message and "RBRACE" not in message


def test_unexpected_end_of_file_points_at_the_last_character():
    with pytest.raises(errors.DdrSyntaxError) as info:
        ddrlang.parse("sphere { 0, 1\n\n")
    assert "end of file" in info.value.message
    assert (info.value.line, info.value.column) == (1, 14)  # just after the last character


def test_directive_naming_a_float_is_an_error():
    with pytest.raises(errors.DdrNameError) as info:
        ddrlang.parse("// ddr: lock R\n#declare R = 1.2;\nsphere { 0, R }")
    assert "'R' is not a declared colour" in info.value.message
    assert (info.value.line, info.value.column) == (1, 14)


@pytest.mark.parametrize("text,words", [
    ("// ddr:\n", "empty ddr: directive"),
    ("// ddr: lock\n", "'lock' needs the names"),
    ("// ddr: weight A\n", "'weight' needs a colour name and a number"),
    ("// ddr: weight A ten\n", "the weight 'ten' is not a number"),
    ("// ddr: weight A inf\n", "positive finite number"),
    ("// ddr: weight A nan\n", "positive finite number"),
    ("// ddr: working-space\n", "'working-space' needs one name"),
])
def test_malformed_directives(text, words):
    with pytest.raises(errors.DdrError) as info:
        ddrlang.parse(text + "#declare A = rgb 1;\nsphere { 0, 1 pigment { A } }")
    assert words in info.value.message
    assert info.value.line == 1


@pytest.mark.parametrize("text,position", [
    ("sphere { <1,\n 2,\n 3>, /* two\nlines */ foo }", (4, 10)),
    ("/* a\n\n*/ sphere { 0, 1 }\n\n   bar", (5, 4)),
    ("sphere { 0, 1 }\r\n  baz", (2, 3)),
    ("\tsphere { 0, 1 } qux", (1, 18)),
])
def test_positions_after_multi_line_tokens(text, position):
    with pytest.raises(errors.DdrError) as info:
        ddrlang.parse(text)
    assert (info.value.line, info.value.column) == position


@pytest.mark.parametrize("text", ["sphere2 { 0, 1 }", "spheres { 0, 1 }"])
def test_names_that_start_like_keywords_are_names(text):
    with pytest.raises(errors.DdrSyntaxError) as info:
        ddrlang.parse(text)
    assert info.value.message.startswith(f"unexpected '{text.split()[0]}'")


@pytest.mark.parametrize("text,words,column", [
    ("#declare A rgb 1;", "missing '=' in a #declare (found 'rgb')", 12),
    ("sphere 0, 1 }", "missing '{' after the object's keyword (found '0')", 8),
    ("#declare A = 1 #declare B = 2;", "missing ';' after a #declare", 16),
])
def test_common_mistakes_are_named(text, words, column):
    with pytest.raises(errors.DdrSyntaxError) as info:
        ddrlang.parse(text)
    assert info.value.message.startswith(words)
    assert (info.value.line, info.value.column) == (1, column)


def test_nested_block_comments_are_rejected():
    # POV-Ray nests /* */ comments: "/* /* */ sphere {0,1} // */" has no sphere for it
    with pytest.raises(errors.DdrUnsupportedError) as info:
        ddrlang.parse("box { 0, 1 }\n/* a\n  /* */ sphere { 0, 1 } // */")
    assert "inside a '/* */' comment" in info.value.message
    assert (info.value.line, info.value.column) == (3, 3)
