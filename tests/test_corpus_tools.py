"""The corpus measurement's own parts (bench/corpus.py), on small made-up scenes:
the comment stripper, the construct scan, the blocker names and the load pool."""
from __future__ import annotations

import pytest

from bench import corpus


def test_comments_are_blanked_nested_and_outside_strings_only():
    text = 'a /* b /* c */ d */ e // f\n"g // h" /* i\nj */ k'
    stripped = corpus.without_comments(text)
    assert stripped.split() == ["a", "e", '"g', '//', 'h"', "k"]
    assert stripped.count("\n") == text.count("\n") and len(stripped) == len(text)


def test_the_scan_finds_keywords_as_words_and_objects_by_their_brace():
    text = corpus.without_comments(
        '#include "colors.inc"\n#declare My_text = 1;\n// isosurface { }\n'
        'text { ttf "crystal.ttf" "x" 1, 0 }\n'
        'camera { orthographic location -z normal { bumps 0.1 } }\n'
        'sphere { 0, 1 pigment { checker rgbt 1 } }\n')
    found = corpus.scene_features(text)
    assert {"#include", "#declare", "text", "sphere", "pattern checker", "pattern bumps",
            "transparency (filter, transmit, rgbf, rgbt)", "camera orthographic"} <= found
    assert "isosurface" not in found  # in a comment
    assert corpus.included_files(text) == {"colors.inc"}
    assert corpus.camera_types("camera { location -z }") == {"perspective"}
    assert corpus.camera_types("camera { spherical angle 360 }") == {"spherical"}


def test_radiosity_photons_and_media_are_found_by_their_blocks():
    text = "global_settings { radiosity { } }\n#declare photons = 1;\ninterior { media { } }"
    assert corpus.expensive_features(text) == {"radiosity": True, "photons": False, "media": True}


@pytest.mark.parametrize("message, construct", [
    ("POV-Ray feature '#include' is not supported by ddrc (declare the colours)", "#include"),
    ("POV-Ray feature 'isosurface' is not supported by ddrc", "keyword 'isosurface'"),
    ("'Foo' is not declared (line 12)", "'…' is not declared (line N)"),
])
def test_a_blocker_is_the_construct_the_message_names(message, construct):
    assert corpus.blocker({"message": message}) == construct


def test_povray_errors_are_unwrapped_to_their_first_line():
    output = ("==== [Parsing...] ====\nFile 'a.pov' line 2: Possible Parse Error: PNG input\n"
              " image default gamma handling has changed\n"
              "File 'a.pov' line 3: Parse Error: No matching } in\n"
              " 'pigment'\nFatal error in parser: Cannot parse input.\nRender failed\n")
    assert corpus.povray_error_message(output) == \
        "File 'a.pov' line 3: Parse Error: No matching } in 'pigment'"
    assert corpus.povray_error_message("Fatal error in parser: Cannot open file.\nRender failed\n") \
        == "Fatal error in parser: Cannot open file."


def test_the_load_pool_classifies_each_scene_and_replaces_a_killed_worker(tmp_path):
    good = tmp_path / "good.pov"
    good.write_text("camera { location <0, 0, -3> look_at 0 }\n"
                    "light_source { <0, 5, -5>, rgb 1 }\nsphere { 0, 1 pigment { rgb 1 } }\n")
    bad = tmp_path / "bad.pov"
    bad.write_text('#include "no_such_file.inc"\nsphere { 0, 1 }\n')
    large = tmp_path / "large.pov"
    large.write_text("// generated\n" + " " * corpus.LARGE_SCENE_BYTES)
    # Reading thousands of objects takes far longer than the limit given here, and the
    # small scenes far less, so the slow one's worker is killed and a new one loads the rest.
    slow = tmp_path / "slow.pov"
    slow.write_text(good.read_text() + "sphere { <1, 2, 3>, 0.5 pigment { rgb <1, 0, 0> } }\n" * 15000)
    results = corpus.load_scenes([bad, slow, good, large], timeout=0.05, workers=1)
    assert [r["outcome"] for r in results.values()] == ["ddr_error", "timeout", "loaded",
                                                        "skipped_large"]
    assert results[bad]["line"] == 1 and results[bad]["message"].startswith("cannot find the include")
    assert corpus.load_scene(good)["outcome"] == "loaded"
