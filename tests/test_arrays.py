"""Arrays (issue 20): ``array[N][M] { ... }``, ``A[i][j]``, ``#declare A[i] = ...``,
``dimensions``, ``dimension_size``, ``defined``; their errors, and the values of
arrays filled in loops against POV-Ray's own ``#debug`` output."""
from __future__ import annotations

import re
import subprocess

import pytest

import ddrlang
from ddrlang import errors
from renderer.povray import povray_executable
from tests.test_directives import HEAD, centres

SPHERES = {
    "an initialiser, read by index":
        ("#declare P = array[3] { <1, 0, 0>, <2, 0, 0>, <3, 0, 0> }\n"
         "sphere { P[2], 0.2 } sphere { P[0], 0.2 }", [(3, 0, 0), (1, 0, 0)]),
    "2-D, nested braces, indices truncated":
        ("#declare M = array[2][3] { {1, 2, 3}, {4, 5, 6} }\n"
         "sphere { <M[1][2], M[1.9][0.5], M[0][1]>, 0.2 }", [(6, 4, 2)]),
    "commas between items left out, as POV-Ray allows":
        ("#declare A = array[3] { 1 2, 3 -1 }\nsphere { <A[0], A[1], A[2]>, 0.2 }"
         " sphere { <dimension_size(A, 1), 0, 0>, 0.2 }", [(1, 2, 2), (3, 0, 0)]),
    "a comma after the last item":
        ("#declare A = array[2] { 1, 2, }\nsphere { <A[1], 0, 0>, 0.2 }", [(2, 0, 0)]),
    "filled in a #while, each element read in its turn":
        ("#declare A = array[4]; #declare A[0] = 1; #declare I = 1;\n"
         "#while (I < 4) #declare A[I] = A[I - 1] * 2; sphere { <A[I], 0, 0>, 0.2 }"
         " #declare I = I + 1; #end", [(2, 0, 0), (4, 0, 0), (8, 0, 0)]),
    "filled in #for loops inside a union":
        ("#declare G = array[2][2];\nunion {\n #for (I, 0, 1) #for (J, 0, 1)"
         " #declare G[I][J] = <I, J, 0>; sphere { G[I][J], 0.2 } #end #end\n}",
         [(0, 0, 0), (0, 1, 0), (1, 0, 0), (1, 1, 0)]),
    "objects in an array":
        ("#declare S = array[2] { sphere { <1, 0, 0>, 0.2 }, sphere { <2, 0, 0>, 0.2 } }\n"
         "object { S[1] translate y } object { S[0] }", [(2, 1, 0), (1, 0, 0)]),
    "#local A[i] in a macro":
        ("#macro Fill(N) #local L = array[N]; #for (K, 0, N - 1) #local L[K] = K; #end"
         " sphere { <L[N - 1], 0, 0>, 0.2 } #end\nFill(3)", [(2, 0, 0)]),
    "a macro's parameter is the caller's array":
        ("#macro Set(X) #declare X[1] = 7; #end\n#declare A = array[2] { 1, 2 }\n"
         "Set(A) sphere { <A[1], 0, 0>, 0.2 }", [(7, 0, 0)]),
    "#declare B = A copies the array":
        ("#declare A = array[1] { 1 } #declare B = A; #declare B[0] = 9;\n"
         "sphere { <A[0], B[0], 0>, 0.2 }", [(1, 9, 0)]),
    "an array of arrays":
        ("#declare A = array[2] { 1, 2 } #declare B = array[2] { A, A }\n"
         "#declare B[1][0] = 5; sphere { <B[0][0], B[1][0], A[0]>, 0.2 }", [(1, 5, 1)]),
    "#ifdef and defined() of an element":
        ("#declare A = array[3]; #declare A[1] = 1;\n"
         "#ifdef (A[1]) sphere { <1, 0, 0>, 0.2 } #end #ifndef (A[2]) sphere { <2, 0, 0>, 0.2 } #end\n"
         "sphere { <defined(A[0]), defined(A[1]), defined(A) + defined(Nothing)>, 0.2 }",
         [(1, 0, 0), (2, 0, 0), (0, 1, 1)]),
    "dimensions and dimension_size":
        ("#declare M = array[2][3.7];\nsphere { <dimensions(M), dimension_size(M, 1), "
         "dimension_size(M, 2.5)>, 0.2 } sphere { <dimension_size(M, 0), dimension_size(M, 3), 0>, 0.2 }",
         [(2, 2, 3), (0, 0, 0)]),
    "an index with blanks":
        ("#declare A = array[2] { 1, 2 }\nsphere { <A [ 1 ], 0, 0>, 0.2 }", [(2, 0, 0)]),
}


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


ERRORS = {
    "an index out of range": ("#declare A = array[3]; #declare X = A[3];",
                              errors.DdrValueError, "out of range", 38),
    "a negative index (before truncation)": ("#declare A = array[3] { 1, 2, 3 } #declare X = A[-0.5];",
                                             errors.DdrValueError, "negative", 49),
    "an element never given a value": ("#declare A = array[3]; #declare X = A[1];",
                                       errors.DdrValueError, "has no value", 37),
    "assignment out of range": ("#declare A = array[2]; #declare A[2] = 1;",
                                errors.DdrValueError, "out of range", 34),
    "a size under 1": ("#declare A = array[0];", errors.DdrValueError, "at least 1", 19),
    "a negative size": ("#declare A = array[-1];", errors.DdrValueError, "at least 1", 19),
    "too few initialisers": ("#declare A = array[3] { 1, 2 }", errors.DdrValueError,
                             "gives 2 item(s)", 25),
    "too many initialisers": ("#declare A = array[2] { 1, 2, 3 }", errors.DdrValueError,
                              "gives 3 item(s)", 25),
    "an empty initialiser": ("#declare A = array[2] {}", errors.DdrValueError, "gives 0 item(s)", 14),
    "a 2-D initialiser without its inner braces": ("#declare A = array[2][2] { 1, 2 }",
                                                  errors.DdrValueError, "nest 2 deep", 28),
    "elements of two types": ("#declare A = array[2]; #declare A[0] = 1; #declare A[1] = <1, 2, 3>;",
                              errors.DdrTypeError, "holds a float, not a vector", 52),
    "an object and a pigment": ("#declare A = array[2] { sphere { 0, 1 }, pigment { rgb 1 } }",
                                errors.DdrTypeError, "holds an object, not a pigment", 52),
    "fewer indices than dimensions": ("#declare A = array[2][2]; #declare X = A[1];",
                                      errors.DdrValueError, "2 dimensions", 40),
    "an index of a float": ("#declare A = 1; #declare X = A[0];", errors.DdrTypeError,
                            "not an array", 31),
    "a vector as index": ("#declare A = array[2] { 1, 2 } #declare X = A[<1, 0, 0>];",
                          errors.DdrTypeError, "expected a float", 47),
    "an array in arithmetic": ("#declare A = array[2] { 1, 2 } #declare X = A + 1;",
                               errors.DdrTypeError, "an array", 45),
    "dimensions of a float": ("#declare A = 1; #declare X = dimensions(A);",
                              errors.DdrTypeError, "needs an array", 41),
    "defined() of an element out of range": ("#declare A = array[2]; #declare X = defined(A[5]);",
                                             errors.DdrValueError, "out of range", 46),
    "#ifdef of an element out of range": ("#declare A = array[2]; #ifdef (A[5]) #end",
                                          errors.DdrValueError, "out of range", 33),
    "an element of an undeclared name": ("#declare B[0] = 1;", errors.DdrNameError,
                                         "undefined identifier 'B'", 10),
}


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
