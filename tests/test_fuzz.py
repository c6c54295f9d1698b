"""Fuzzing the front end: mutated scenes give a Scene or a DdrError, nothing else.

Mutations of real scenes (the examples and tests/data) at the token and byte
level: delete, duplicate or swap tokens, insert random bytes or keywords.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ddrlang
from ddrlang.errors import DdrError

ROOT = Path(__file__).resolve().parent.parent
SEEDS = [p.read_text() for p in sorted((ROOT / "examples").glob("**/*.pov"))]
SEEDS += [p.read_text() for p in sorted((ROOT / "tests" / "scenes").glob("*.ddr"))]
SEEDS += ["#version 3.7;\n#declare C = rgb <0.5, 0.2, 0.1> * 2;\n// ddr: lock C\n"
          "camera { location <0, 1, -4> look_at 0 angle 40 }\nlight_source { <2, 4, -3> C }\n"
          "union { sphere { 0, 1 } box { -1, 1 } pigment { C } rotate y*20 }\n"]
_TOKEN = re.compile(r"\s+|//[^\n]*|/\*.*?\*/|[A-Za-z_]\w*|\d*\.?\d+(?:[eE][+-]?\d+)?|.", re.S)
WORDS = ["sphere", "{", "}", "<", ">", ",", ";", "rgb", "color", "#declare", "union", "pigment",
         "finish", "1e999", "0", "-", "/", "*", "(", ")", "// ddr: lock C", "// ddr: weight C 0",
         "isosurface", "#include", "\x00", "\xff", "object", "x", "look_at", "camera", "/*"]


def tokens(text: str) -> list[str]:
    return _TOKEN.findall(text)


@st.composite
def mutated_scene(draw):
    parts = tokens(draw(st.sampled_from(SEEDS)))
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["delete", "duplicate", "swap", "insert", "bytes"]))
        i = draw(st.integers(0, len(parts) - 1))
        if kind == "delete":
            del parts[i]
        elif kind == "duplicate":
            parts.insert(i, parts[i])
        elif kind == "swap":
            j = draw(st.integers(0, len(parts) - 1))
            parts[i], parts[j] = parts[j], parts[i]
        elif kind == "insert":
            parts.insert(i, " " + draw(st.sampled_from(WORDS)) + " ")
        else:
            parts.insert(i, draw(st.binary(min_size=1, max_size=8)).decode("latin-1"))
        if not parts:
            parts = [""]
    return "".join(parts)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_scene())
def test_mutated_scenes_parse_or_raise_ddr_error(text):
    try:
        scene = ddrlang.parse(text, filename="fuzz.ddr")
    except DdrError as err:
        assert err.filename == "fuzz.ddr"
        assert err.message
        str(err)  # the report (with its caret line) must build
    else:
        assert scene.objects is not None


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=200))
def test_random_bytes_loaded_as_a_file(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("fuzz") / "random.ddr"
    path.write_bytes(data)
    try:
        ddrlang.load(path)
    except DdrError as err:
        assert str(path) in str(err)


@pytest.mark.parametrize("depth", [50, 2000])
def test_deep_nesting_is_a_scene_or_an_error(depth):
    text = "sphere { 0, " + "(" * depth + "1" + ")" * depth + " }"
    try:
        ddrlang.parse(text)
    except DdrError as err:
        assert "too deeply" in err.message
