"""Scene fragments whose values are POV-Ray's own: objects' extents, ``trace``,
``vstr``, comparisons, vectors and macro arguments without commas, scopes.

tests/test_povray_values.py prints one expression per case in one scene; here each
case is a fragment of its own (loops, macros, declared objects) that writes values
with ``#debug "VAL ..."``; ddrc's notes (``Scene.warnings``) and the lines POV-Ray
prints for the same text must be the same lines.  Each case is also checked to print something, so that a case whose
``#debug`` POV-Ray never reaches cannot pass.
"""
from __future__ import annotations

import re
import subprocess

import pytest

import ddrlang
from ddrc.geometry import RendererGeometry
from ddrlang.parser import default_library_paths
from renderer.povray import povray_executable

HEAD = "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n"


def show(*expressions: str) -> str:
    """A ``#debug`` line writing the string expressions, separated by blanks."""
    return '#debug concat("VAL ", ' + ', " ", '.join(expressions) + ', "\\n")\n'


def vector_text(expression: str) -> str:
    return f'vstr(3, {expression}, ",", 0, 6)'


CASES = {
    "str with a negative precision writes 6 decimals": show(
        "str(1, 0, -1)", "str(1.25, 0, -1)", "str(2.5, -6, 2)", "str(-3, 5, 0)"),
    "vstr pads, promotes and clamps its count": show(
        'vstr(3, <1, 2.5, 3>, ",", 0, -1)', 'vstr(2, <1, 2, 3>, ",", -5, 1)',
        'vstr(3, <1, 2, 3>, ", ", 5, 1)', 'vstr(4, <1, 2, 3>, ",", 0, 0)',
        'vstr(5, 2, "/", 0, 1)', 'vstr(9, <1, 2, 3>, ",", 0, 0)', 'vstr(1, x, ",", 0, 0)'),
    "comparisons chain from the left": (
        "#declare M = 200;\n"
        "#if (0 < M < 360) #debug \"VAL a\\n\" #end\n"
        "#if (3 < 2 < 3) #debug \"VAL b\\n\" #end\n"
        "#if (1 < 0 < 0.5) #debug \"VAL c\\n\" #end\n"
        "#if (5 > 4 > 0.5) #debug \"VAL d\\n\" #end\n"
        "#if (2 = 2 = 1) #debug \"VAL e\\n\" #end\n"),
    "strings compare by their characters": (
        "#declare F = \"\";\n"
        "#if (F != \"\") #debug \"VAL a\\n\" #end\n"
        "#if (F = \"\") #debug \"VAL b\\n\" #end\n"
        "#if (\"b\" < \"a\") #debug \"VAL c\\n\" #end\n"
        "#if (\"ab\" < \"b\") #debug \"VAL d\\n\" #end\n"
        "#if (\"Z\" < \"a\") #debug \"VAL e\\n\" #end\n"
        "#if (\"abc\" >= \"abc\") #debug \"VAL f\\n\" #end\n"),
    "vectors without commas": (
        "#declare A = 1; #declare B = 2;\n"
        + show(vector_text("<A B 3>"), vector_text("<A -B 3>"), vector_text("<A, -B 3>"),
               vector_text("<A*2 (B) A+B>"), vector_text("<-A B>"))),
    "min_extent and max_extent of the shapes ddrc knows": (
        "#declare Objects = array[10] {\n"
        "  sphere { <1, 2, 3>, 1 scale 2 },\n"
        "  sphere { <1, 2, 3>, 0.5 rotate <10, 20, 30> scale 1.5 translate <0.1, 0.2, 0.3> },\n"
        "  sphere { 0, 1 scale <1, 2, 3> rotate 30*z },\n"
        "  box { <-1, -2, -3>, <4, 5, 6> rotate 30*y translate x },\n"
        "  cylinder { <0, 0, 0>, <0, 3, 0>, 0.5 },\n"
        "  cylinder { <1, 2, 3>, <1, -1, 3>, 0.7 rotate <5, 10, 15> },\n"
        "  cylinder { <0, 0, 1>, <0, 0, -2>, 0.3 },\n"
        "  triangle { <0, 0, 0>, <1, 2, 0>, <3, -1, 2> scale 0.3 },\n"
        "  superellipsoid { <0.3, 2> scale <1, 2, 0.5> rotate 25*y translate z },\n"
        "  plane { y, 1 } }\n"
        "#for (I, 0, 9)\n"
        + show(vector_text("min_extent(Objects[I])"), vector_text("max_extent(Objects[I])"))
        + "#end\n"
        "#declare U = union { sphere { 0, 1 } box { <-1, -2, -3>, <4, 5, 6> rotate 30*y }"
        " translate x rotate 10*z }\n"
        + show(vector_text("min_extent(U)"), vector_text("max_extent(U)"))
        + "#declare T = torus { 2, 0.5 rotate <20, 30, 40> translate y }\n"
        + show(vector_text("min_extent(T)"), vector_text("max_extent(T)"))
        + "#declare B = blob { threshold 0.6 sphere { <-1, 0.5, 2>, 2.5, 3 }"
        " component -1, 4, <3, 3, 3> sphere { <2, -1, 0>, 1.5, 1 scale 2 translate x }"
        " rotate 20*y translate -z }\n"
        + show(vector_text("min_extent(B)"), vector_text("max_extent(B)"))
        + "#declare Cones = array[4] { cone { 0.15*x, 0, 0.20*x, 0.015 rotate 27*z },\n"
        "  cone { <0, 1, 0>, 0.5, <0, 3, 0>, 0.2 }, cone { <0, 0, 2>, 0.3, <0, 0, -1>, 0.3 },\n"
        "  cone { <1, 0, 0>, 0, <3, 0, 0>, 1 scale 2 } }\n"
        "#for (I, 0, 3)\n"
        + show(vector_text("min_extent(Cones[I])"), vector_text("max_extent(Cones[I])"))
        + "#end\n"),
    "min_extent and max_extent of intersections and differences": (
        "#declare Objects = array[6] {\n"
        "  intersection { sphere { 0, 2 } box { <-1, -3, -0.5>, <4, 1, 3> } translate x },\n"
        "  difference { box { -2, 2 } sphere { x, 1 } rotate 20*y },\n"
        "  intersection { sphere { <1, 2, 3>, 2 } plane { y, 2.5 } plane { -x, 0.5 translate 0.2*x } },\n"
        "  intersection { box { -1, 1 } cylinder { -2*y, 2*y, 0.5 } plane { z, 0 } scale 2 },\n"
        "  intersection { box { -3, 3 } plane { y, 1 rotate 90*z scale 2 } height_field { function 4, 4"
        " { x } } },\n"
        "  intersection { sphere { 0, 1 } sphere { 3*x, 1 } } }\n"
        "#for (I, 0, 5)\n"
        + show(vector_text("min_extent(Objects[I])"), vector_text("max_extent(Objects[I])"))
        + "#end\n"),
    "a blob's components read in the text's order (rand)": (
        "#declare R = seed(0);\n"
        "#declare B = blob { threshold 0.6\n"
        "  #for (I, 1, 6) sphere { <-5 + rand(R) * 10, rand(R), rand(R) * 3>, 2 + rand(R), 5 }"
        " #end\n"
        "  component rand(R) + 1, rand(R) + 1, <rand(R), 0, 0> }\n"
        + show(vector_text("min_extent(B)"), "str(rand(R), 0, 9)")),
    "trace on the shapes ddrc knows, with the normal": (
        "#declare N = <9, 9, 9>;\n"
        "#declare Objects = array[8] {\n"
        "  union { sphere { 0, 1 } box { <-1, -2, -3>, <4, 5, 6> rotate 30*y } translate x },\n"
        "  sphere { <0.2, 0.1, 0>, 1.5 scale <1, 2, 1> rotate 20*x },\n"
        "  box { <-1, -1, -1>, <1, 1, 1> rotate <10, 20, 30> },\n"
        "  cylinder { <0, -1, 0>, <0, 1, 0.5>, 0.7 },\n"
        "  cylinder { <0, -1, 0>, <0, 1, 0>, 0.7 open },\n"
        "  triangle { <-1, -1, 0>, <1, -1, 0.5>, <0, 2, 0> },\n"
        "  plane { <0.3, 0.2, -1>, 0.5 },\n"
        "  union { cylinder { -2.2*x, <-2.2, 2, 0>, 0.2 } cylinder { 0, 2*y, 0.2 }"
        " plane { y, 0 } translate -0.02*y } }\n"
        "#declare Starts = array[3] { <0.1, 0.2, -10>, <0.3, 0.25, 0>, <0.1, 5, -0.1> }\n"
        "#declare Directions = array[3] { <0, 0, 1>, <0.2, -0.1, 1>, <0, -1, 0.01> }\n"
        "#for (I, 0, 7) #for (J, 0, 2)\n"
        "  #declare N = <9, 9, 9>;\n"
        "  #declare P = trace(Objects[I], Starts[J], Directions[J], N);\n"
        + show(vector_text("P"), vector_text("N"))
        + "#end #end\n"
        "#declare P = trace(Objects[1], <0, 0, -10>, <0, 1, 0>);\n"
        + show(vector_text("P"))),
    "trace through CSG keeps the hits POV-Ray keeps": (
        "#declare N = <9, 9, 9>;\n"
        "#declare Objects = array[7] {\n"
        "  difference { union { box { <-1.5, -0.6, -0.001>, <1.5, 0, 0.1> }"
        " cylinder { <-1, 0, -0.003>, <-1, 0, 0.11>, 0.5 } } cylinder { <0, 0, -0.003>,"
        " <0, 0, 0.11>, 0.5 } },\n"
        "  intersection { sphere { 0, 1 } box { <-0.5, -2, -2>, <2, 0.3, 2> } rotate 15*z },\n"
        "  merge { sphere { 0, 1 } sphere { 0.8*y, 0.7 } cylinder { -2*y, 2*y, 0.3 open } },\n"
        "  difference { box { -1, 1 } plane { y, 0.2 inverse } plane { z, 0 } },\n"
        "  difference { sphere { 0, 1.2 } union { box { <-2, -0.3, -2>, <2, 0.3, 2> }"
        " sphere { 0.5*y, 0.4 } } },\n"
        "  intersection { plane { x, 0.3 } plane { -x, 0.3 } sphere { 0, 1 inverse }"
        " box { -2, 2 } },\n"
        "  union { difference { box { -1, 1 } sphere { z, 0.8 } } sphere { 3*x, 0.5 } } }\n"
        "#declare Starts = array[4] { <0.1, 2, 0.05>, <0.1, 0.2, -10>, <1.3, 5, 0.3>,"
        " <-0.2, 0.1, 3> }\n"
        "#declare Directions = array[4] { <0, -1, 0>, <0, 0, 1>, <-0.1, -1, 0.05>,"
        " <0.1, 0, -1> }\n"
        "#for (I, 0, 6) #for (J, 0, 3)\n"
        "  #declare N = <9, 9, 9>;\n"
        "  #declare P = trace(Objects[I], Starts[J], Directions[J], N);\n"
        + show(vector_text("P"), vector_text("N"))
        + "#end #end\n"),
    "a '#' that starts no directive is skipped": (
        "#declare A = 1; # #declare B = A + 1;\n#declare S = sphere { 0, B # }\n"
        + show(vector_text("max_extent(S)"))),
    "macro arguments without a comma after an object": (
        "#macro M(O, V, F) " + show(vector_text("max_extent(O)"), vector_text("V"), "str(F, 0, 1)")
        + "#end\n#macro One(F) " + show("str(F, 0, 1)") + "#end\n"
        "M(sphere { 0, 2 } -y, 0.5) One(1 -2)\n"),
    "a #local whose value ends inside a macro binds where it stands": (
        "#macro Twice(A) #local Q = A * 2; #if (1) Q; #else 0; #end #end\n"
        "#macro Use(B) #local R = Twice(B) " + show("str(R, 0, 1)") + "#end\n"
        "Use(3)\n"),
    "a #declare of a name a macro holds changes the macro's own": (
        "#declare W = 100;\n"
        "#macro M() #local W = 5; #declare W = W - 1; " + show("str(W, 0, 0)") + "#end\n"
        "M()\n" + show("str(W, 0, 0)")
        + "#macro P(A) #declare A = A * 2; " + show("str(A, 0, 0)") + "#end\n"
        "P(3)\n#declare Fresh = 1;\n#macro Q() #declare Fresh = Fresh + 1; #declare New = 7;"
        " #end\nQ()\n" + show("str(Fresh, 0, 0)", "str(New, 0, 0)")),
    "array items are not comparisons": (
        "#declare P = array[4] { <1, 2> <3, 4>, <5, 6> <7, 8> }\n"
        + show(vector_text("P[1]"), vector_text("P[3]"))),
}


#: Cases compared number by number: POV-Ray keeps bounding boxes in single precision,
#: where its composition of transforms may round the last float32 digit the other
#: way, and a computed zero may come out with either sign (-0.000000).
NUMERIC = {"min_extent and max_extent of the shapes ddrc knows",
           "trace on the shapes ddrc knows, with the normal",
           "trace through CSG keeps the hits POV-Ray keeps"}
_NUMBER = re.compile(r"-?\d+\.\d+")


def numerically_equal(ours: list[str], theirs: list[str]) -> bool:
    """The lines are the same but for numbers a float32 step (or so) apart."""
    if len(ours) != len(theirs):
        return False
    for a, b in zip(ours, theirs):
        if _NUMBER.sub("#", a) != _NUMBER.sub("#", b):
            return False
        for x, y in zip(map(float, _NUMBER.findall(a)), map(float, _NUMBER.findall(b))):
            if abs(x - y) > 2e-7 * max(abs(x), abs(y)) + 2e-6:
                return False
    return True


def ddrc_lines(text: str) -> list[str]:
    scene = ddrlang.parse(text, library_paths=default_library_paths(),
                          geometry=RendererGeometry())
    return [re.sub(r"^.*?debug: VAL ", "", note) for note in scene.warnings
            if "debug: VAL " in note]


def povray_lines(text: str, tmp_path) -> list[str]:
    """The ``VAL`` lines POV-Ray writes for ``text`` (or its parse error)."""
    scene = tmp_path / "values.pov"
    scene.write_text(text)
    command = [povray_executable(), f"+I{scene}", "-D", "+W1", "+H1", "+O/dev/null",
               *(f"+L{path}" for path in default_library_paths())]
    run = subprocess.run(command, capture_output=True, text=True, timeout=60, cwd=tmp_path)
    output = run.stdout + run.stderr
    error = re.search(r"(?<!Possible )Parse Error: (.*)", output)
    if error:
        return [error.group(1)]
    # POV-Ray wraps its console at 80 columns: the debug lines are joined again
    text = re.sub(r"\n(?!VAL |File |Possible |-{10}|={4})", "", output)
    return re.findall(r"^VAL (.*)$", text, re.MULTILINE)


@pytest.mark.povray
@pytest.mark.parametrize("name", list(CASES))
def test_values_are_povray_values(name, tmp_path):
    text = HEAD + CASES[name] + "sphere { 0, 1 pigment { rgb 1 } }\n"
    theirs = povray_lines(text, tmp_path)
    assert theirs, "POV-Ray printed nothing: the case tests nothing"
    ours = ddrc_lines(text)
    if name in NUMERIC:
        assert numerically_equal(ours, theirs), (ours, theirs)
    else:
        assert ours == theirs
