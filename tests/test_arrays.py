"""Arrays (issue 20): ``array[N][M] { ... }``, ``A[i][j]``, ``#declare A[i] = ...``,
``dimensions``, ``dimension_size``, ``defined``; their errors, and the values of
arrays filled in loops against POV-Ray's own ``#debug`` output."""
from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import pytest

import ddrlang
from ddrlang import errors
from renderer.povray import povray_executable
from tests.test_directives import HEAD, centres

#: The cases: scenes and what they give, or the error they end in.
CASES = json.loads((Path(__file__).parent / "data" / "array_cases.json").read_text())
SPHERES = {name: (case["scene"], case["centres"]) for name, case in CASES["spheres"].items()}
ERRORS = {name: (case["scene"], getattr(errors, case["error"]), case["words"], case["column"])
          for name, case in CASES["errors"].items()}


@pytest.mark.parametrize("body, expected", SPHERES.values(), ids=list(SPHERES))
def test_arrays_place_the_spheres(body, expected):
    assert centres(ddrlang.parse(HEAD + body)) == [tuple(map(float, c)) for c in expected]


def test_elements_of_textures_pigments_and_finishes():
    sc = ddrlang.parse(HEAD + "#declare P = array[1] { pigment { rgb <1, 0, 0> } }\n"
                       "#declare F = array[1] { finish { ambient 0.3 } }\n"
                       "#declare T = array[1] { texture { pigment { rgb <0, 1, 0> } } }\n"
                       "sphere { 0, 1 pigment { P[0] } finish { F[0] } }\n"
                       "sphere { 0, 1 texture { T[0] } }\n")
    first, second = sc.objects
    assert list(first.texture.pigment.value(sc.symbols)) == [1, 0, 0]
    assert first.texture.finish.ambient == 0.3
    assert list(second.texture.pigment.value(sc.symbols)) == [0, 1, 0]


@pytest.mark.parametrize("body, cls, words, column", ERRORS.values(), ids=list(ERRORS))
def test_array_errors_are_located(body, cls, words, column):
    with pytest.raises(cls) as info:
        ddrlang.parse("#version 3.7;\n" + body)
    assert words in info.value.message
    assert (info.value.line, info.value.column) == (2, column)


# --- against POV-Ray -------------------------------------------------------------------
def povray_debug(text: str, tmp_path) -> list[str]:
    """The ``#debug`` lines POV-Ray writes for ``text`` that start with "ARR " (or
    its first parse error)."""
    scene = tmp_path / "arrays.pov"
    scene.write_text(text)
    run = subprocess.run([povray_executable(), f"+I{scene}", "-D", "+W1", "+H1",
                          "+O/dev/null"], capture_output=True, text=True, timeout=60,
                         cwd=tmp_path)
    output = run.stdout + run.stderr
    error = re.search(r"(?<!Possible )Parse Error: (.*)", output)
    return [error.group(1)] if error else re.findall(r"^ARR (.*)$", output, re.MULTILINE)


LOOPS = ("#version 3.7;\nglobal_settings { assumed_gamma 1 }\n"
         "#declare N = 6; #declare Fib = array[N]; #declare Fib[0] = 1; #declare Fib[1] = 1;\n"
         "#for (I, 2, N - 1) #declare Fib[I] = Fib[I - 1] + Fib[I - 2]; #end\n"
         "#for (I, 0, N - 1) #debug concat(\"ARR \", str(Fib[I], 0, 0), \"\\n\") #end\n"
         "#declare G = array[3][2];\n"
         "#declare I = 0; #while (I < 3) #declare J = 0; #while (J < 2)\n"
         "  #declare G[I][J] = <I, J, I * J> * 0.5; #declare J = J + 1; #end #declare I = I + 1; #end\n"
         "#debug concat(\"ARR \", str(G[2][1].x, 0, 2), \",\", str(G[2][1].z, 0, 2), \" \", str(G[1.7][0.2].x, 0, 2), \"\\n\")\n"
         "#debug concat(\"ARR \", str(dimensions(G), 0, 0), \" \", str(dimension_size(G, 1), 0, 0),"
         " \" \", str(dimension_size(G, 2), 0, 0), \" \", str(dimension_size(G, 3), 0, 0), \"\\n\")\n"
         "#declare H = G; #declare H[0][0] = <9, 9, 9>;\n"
         "#debug concat(\"ARR \", str(G[0][0].y, 0, 1), \" \", str(defined(G[0][1]), 0, 0), \"\\n\")\n"
         "#declare U = array[2]; #ifdef (U[1]) #debug \"ARR set\\n\" #else #debug \"ARR unset\\n\" #end\n"
         "#macro Put(Arr, K, V) #declare Arr[K] = V; #end Put(U, 1, 3)\n"
         "#debug concat(\"ARR \", str(U[1], 0, 0), \" \", str(defined(U[0]), 0, 0), \"\\n\")\n")


@pytest.mark.povray
def test_arrays_filled_in_loops_read_as_povray_reads_them(tmp_path):
    ours = [re.sub(r"^.*?debug: ARR ", "", w) for w in ddrlang.parse(LOOPS).warnings
            if "debug: ARR " in w]
    theirs = povray_debug(LOOPS, tmp_path)
    assert ours == theirs
    assert theirs[:6] == ["1", "1", "2", "3", "5", "8"]


@pytest.mark.povray
@pytest.mark.parametrize("body", [v[0] for v in ERRORS.values()], ids=list(ERRORS))
def test_povray_refuses_the_same_scenes(body, tmp_path):
    assert povray_debug("#version 3.7;\n" + body + '\n#debug "ARR read"\n', tmp_path) != ["read"]
