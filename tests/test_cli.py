"""The ddrc command: exit codes, files written (or not), messages, start-up."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from ddrc.cli import main

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
BAD_SCENES = sorted((ROOT / "tests" / "data" / "bad").glob("*.ddr"))
SMALL = ["--width", "64", "--height", "48"]


def ddrc(*args, cwd=None):
    """Run the real command in a child process, as a user would."""
    return subprocess.run([sys.executable, "-m", "ddrc", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=300,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)))


def test_exit_0_when_written_and_in_gamut(tmp_path):
    out = tmp_path / "fixed.pov"
    assert main([str(EXAMPLES / "highlight.pov"), "-o", str(out), "-q", *SMALL]) == 0
    assert out.read_text() != (EXAMPLES / "highlight.pov").read_text()


def test_exit_1_when_best_effort_is_written(tmp_path):
    out = tmp_path / "fixed.pov"
    code = main([str(EXAMPLES / "saturated.pov"), "--device", "printer", "--max-iter", "0",
                 "-o", str(out), "-q", *SMALL])
    assert code == 1
    assert out.exists()


@pytest.mark.parametrize("args,words", [
    (["--device", "etch-a-sketch"], "unknown device 'etch-a-sketch'"),
    (["--width", "0"], "--width must be at least 1"),
    (["--tolerance", "nan"], "--tolerance must be a positive number"),
    (["--allowance", "0.9"], "--allowance must be at least 0 and below 0.9"),
    (["--allowance", "-0.1"], "--allowance must be at least 0 and below 0.9"),
    (["--allowance", "nan"], "--allowance must be at least 0 and below 0.9"),
    (["--method", "paper", "--allowance", "0.5"], "--allowance is an option of --method ddr"),
    (["--method", "paper", "--least-change"], "--least-change is an option of --method ddr"),
    (["--least-change", "--allowance", "0.9"], "--allowance must be at least 0 and below 0.9"),
    ([], "no output given"),
])
def test_exit_2_for_bad_usage(tmp_path, capsys, args, words):
    output = [] if args == [] else ["-o", str(tmp_path / "out.ddr")]
    assert main([str(EXAMPLES / "highlight.pov"), *output, *args, "-q"]) == 2
    assert words in capsys.readouterr().err
    assert not (tmp_path / "out.ddr").exists()


def test_exit_2_for_a_missing_scene(tmp_path, capsys):
    assert main([str(tmp_path / "nope.ddr"), "-o", str(tmp_path / "out.ddr")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_exit_2_and_nothing_written_for_an_unwritable_output(capsys):
    # /sys refuses new files even to root, so this runs the same for every user.
    assert main([str(EXAMPLES / "highlight.pov"), "-o", "/sys/ddrc-out.ddr", "-q", *SMALL]) == 2
    assert "cannot write '/sys/ddrc-out.ddr'" in capsys.readouterr().err
    assert not Path("/sys/ddrc-out.ddr").exists()


def test_exit_2_for_an_output_in_a_missing_folder(tmp_path, capsys):
    out = tmp_path / "no" / "such" / "folder" / "out.ddr"
    assert main([str(EXAMPLES / "highlight.pov"), "-o", str(out), "-q"]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert not out.exists()


def test_exit_2_for_an_output_that_is_a_directory(tmp_path, capsys):
    assert main([str(EXAMPLES / "highlight.pov"), "-o", str(tmp_path), "-q"]) == 2
    assert "is a directory" in capsys.readouterr().err


def test_output_equal_to_input_overwrites_it_only_when_asked(tmp_path):
    scene = tmp_path / "scene.ddr"
    scene.write_text((EXAMPLES / "highlight.pov").read_text())
    assert main([str(scene), "-o", str(scene), "-q", *SMALL]) == 0
    assert scene.read_text() != (EXAMPLES / "highlight.pov").read_text()
    assert [p.name for p in tmp_path.iterdir()] == ["scene.ddr"]  # no temporary left behind


def test_bad_input_leaves_an_existing_output_alone(tmp_path):
    out = tmp_path / "out.ddr"
    out.write_text("precious")
    bad = tmp_path / "bad.ddr"
    bad.write_text("sphere { <0,0,0>, }\n")
    assert main([str(bad), "-o", str(out), "-q"]) == 2
    assert out.read_text() == "precious"


def test_scene_warnings_are_shown(tmp_path, capsys):
    scene = tmp_path / "scene.ddr"
    scene.write_text((EXAMPLES / "in_gamut.pov").read_text().replace("#version 3.7;", ""))
    main([str(scene), "-o", str(tmp_path / "out.ddr"), *SMALL])
    assert "warning: no '#version 3.7;'" in capsys.readouterr().err


def test_check_says_in_gamut_with_exit_0(capsys):
    assert main([str(EXAMPLES / "in_gamut.pov"), "--check", *SMALL]) == 0
    assert "in gamut" in capsys.readouterr().err


def test_check_says_out_of_gamut_with_exit_1(capsys):
    assert main([str(EXAMPLES / "saturated.pov"), "--device", "printer", "--check", *SMALL]) == 1
    assert "NOT in gamut" in capsys.readouterr().err


def test_report_has_the_documented_keys(tmp_path):
    report = tmp_path / "report.json"
    main([str(EXAMPLES / "brand.pov"), "--device", "printer", "-o", str(tmp_path / "o.ddr"),
          "--report", str(report), "-q", *SMALL])
    data = json.loads(report.read_text())
    assert {"device", "status", "iterations", "seconds", "history", "colors", "unused",
            "locked"} <= data.keys()
    assert isinstance(data["iterations"], int)
    assert {"iteration", "seconds", "max_de", "mean_de", "fraction_out", "step",
            "picture_change_mean", "picture_change_p95"} <= data["history"][0].keys()
    assert data["history"][-1]["picture_change_mean"] > 0
    assert data["locked"] == ["Brand"]
    assert all({"before", "after", "delta_e"} <= c.keys() for c in data["colors"].values())


def test_an_allowance_leaves_pixels_just_outside_and_the_report_says_so(tmp_path):
    def run(*args):
        report = tmp_path / "report.json"
        assert main([str(EXAMPLES / "saturated.pov"), "-o", str(tmp_path / "o.ddr"),
                     "--report", str(report), "-q", *SMALL, *args]) == 0
        return json.loads(report.read_text())

    inside, allowed = run(), run("--allowance", "0.8")
    assert (inside["allowance"], allowed["allowance"]) == (0.0, 0.8)
    assert inside["history"][-1]["max_de"] < 0.05 < 0.2 < allowed["history"][-1]["max_de"] <= 0.5
    assert allowed["history"][-1]["picture_change_mean"] < inside["history"][-1]["picture_change_mean"]


@pytest.mark.parametrize("args,allowance", [(["--least-change"], 0.8),
                                             (["--least-change", "--allowance", "0"], 0.0)])
def test_least_change_moves_the_picture_less_and_the_report_says_so(tmp_path, args, allowance):
    """--least-change: reweighted rounds, with the allowance 0.8 unless one is given."""
    def run(*args):
        report = tmp_path / "report.json"
        assert main([str(EXAMPLES / "saturated.pov"), "-o", str(tmp_path / "o.ddr"),
                     "--report", str(report), "-q", *SMALL, *args]) == 0
        return json.loads(report.read_text())

    default, least = run(), run(*args)
    assert (default["least_change"], least["least_change"]) == (False, True)
    assert least["allowance"] == allowance and least["history"][-1]["max_de"] <= 0.5
    assert least["history"][-1]["picture_change_mean"] < default["history"][-1]["picture_change_mean"]


def test_without_a_report_no_picture_change_is_measured(tmp_path, monkeypatch):
    from solver.report import PictureChange

    def measure(self, sampled):
        raise AssertionError("picture change measured without --report")

    monkeypatch.setattr(PictureChange, "__call__", measure)
    assert main([str(EXAMPLES / "brand.pov"), "-o", str(tmp_path / "o.ddr"), "-q", *SMALL]) == 0


def test_images_are_written(tmp_path):
    images = tmp_path / "images"
    assert main([str(EXAMPLES / "highlight.pov"), "-o", str(tmp_path / "o.ddr"),
                 "--images", str(images), "-q", *SMALL]) == 0
    names = {p.name for p in images.iterdir()}
    assert {"before.exr", "after.exr", "before.png", "after.png", "clipped.png",
            "comparison.png", "error_vs_time.png"} <= names


def test_list_devices_names_every_device(capsys):
    assert main(["--list-devices"]) == 0
    table = capsys.readouterr().out.split("\n\n")[0]
    listed = [line.split()[0] for line in table.splitlines()]
    assert listed == ["srgb", "p3", "adobergb", "rec2020", "crt", "printer"]


def test_list_devices_says_how_to_name_a_profile_and_several(capsys):
    assert main(["--list-devices"]) == 0
    out = capsys.readouterr().out
    assert "--device press.icc" in out and "--device srgb,printer" in out


def bad_profile(tmp_path):
    path = tmp_path / "garbage.icc"
    path.write_bytes(b"\x00" * 40 + b"not a profile" * 20)
    return path


def test_a_bad_profile_is_exit_2_and_says_why(tmp_path, capsys):
    code = main([str(EXAMPLES / "saturated.pov"), "--device", str(bad_profile(tmp_path)),
                 "-o", str(tmp_path / "out.ddr"), "-q", *SMALL])
    assert code == 2
    assert "is not an ICC profile" in capsys.readouterr().err
    assert not (tmp_path / "out.ddr").exists()


@pytest.mark.parametrize("devices", [["--device", "srgb,printer"],
                                     ["--device", "srgb", "--device", "printer"]])
def test_several_devices_report_the_error_on_each(tmp_path, devices):
    report = tmp_path / "report.json"
    assert main([str(EXAMPLES / "saturated.pov"), *devices, "-o", str(tmp_path / "out.ddr"),
                 "--report", str(report), "-q", *SMALL]) == 0
    written = json.loads(report.read_text())
    assert written["devices"] == ["srgb", "printer"]
    assert all(set(h["per_device"]) == {"srgb", "printer"} for h in written["history"])
    assert written["history"][0]["per_device"]["printer"]["max_de"] > 10
    assert max(e["max_de"] for e in written["history"][-1]["per_device"].values()) <= 0.5


def last_line_printed_by(probe: str, *args) -> str:
    """The last line a fresh ``python -c probe args...`` prints (it must exit 0)."""
    out = subprocess.run([sys.executable, "-c", probe, *map(str, args)], capture_output=True,
                         text=True, cwd=ROOT, check=True).stdout
    return out.strip().splitlines()[-1]


def test_list_devices_imports_nothing_heavy():
    probe = ("import sys; from ddrc.cli import main; main(['--list-devices']); "
             "heavy = {'colour', 'scipy', 'OpenImageIO', 'matplotlib', 'lark', 'renderer'}; "
             "print(sorted(heavy & {m.split('.')[0] for m in sys.modules}))")
    assert last_line_printed_by(probe) == "[]"


def test_a_bad_scene_is_reported_before_anything_heavy_is_imported(tmp_path):
    bad = tmp_path / "bad.ddr"
    bad.write_text("sphere { <0,0,0> 1 pigment { rgb Skyy } }\n")
    probe = ("import sys; from ddrc.cli import main; main([sys.argv[1], '-o', sys.argv[2]]); "
             "heavy = {'colour', 'scipy', 'OpenImageIO', 'matplotlib', 'renderer', 'solver'}; "
             "print(sorted(heavy & {m.split('.')[0] for m in sys.modules}))")
    assert last_line_printed_by(probe, bad, tmp_path / "o.ddr") == "[]"


def test_a_fit_imports_neither_colour_science_nor_matplotlib(tmp_path):
    # colour-science imports its plotting and matplotlib: 0.8 s, more than the fit
    probe = ("import sys; from ddrc.cli import main; "
             "code = main([sys.argv[1], '--device', 'printer', '--width', '32', '--height', '24', "
             "'-o', sys.argv[2]]); "
             "print(code, sorted({'colour', 'matplotlib'} & {m.split('.')[0] for m in sys.modules}))")
    assert last_line_printed_by(probe, EXAMPLES / "wide_gamut.pov", tmp_path / "o.ddr") == "0 []"


def test_the_command_sets_openblas_to_one_thread_before_numpy_loads():
    probe = ("import os, sys; os.environ.pop('OPENBLAS_NUM_THREADS', None); "
             "import ddrc.cli; loaded_early = 'numpy' in sys.modules; "
             "ddrc.cli.main(['--list-devices']); import numpy; "
             "print(loaded_early, os.environ['OPENBLAS_NUM_THREADS'], "
             "len(os.listdir('/proc/self/task')) if os.path.isdir('/proc/self/task') else 1)")
    # numpy loads after main has set the variable, so OpenBLAS starts no threads of its own
    assert last_line_printed_by(probe) == "False 1 1"


def test_a_users_own_openblas_setting_is_kept(monkeypatch):
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "2")
    assert main(["--list-devices"]) == 0
    assert os.environ["OPENBLAS_NUM_THREADS"] == "2"


@pytest.mark.skipif(not BAD_SCENES, reason="no bad scenes in tests/data/bad yet")
@pytest.mark.parametrize("bad", BAD_SCENES, ids=[p.name for p in BAD_SCENES])
def test_no_traceback_for_any_bad_scene(tmp_path, bad):
    result = ddrc(bad, "-o", tmp_path / "out.ddr")
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert f"{bad.name}:" in result.stderr  # names the file (and line:column after it)
    assert not (tmp_path / "out.ddr").exists()


@pytest.mark.parametrize("flag,value", [("--method", "newton"), ("--target", "sliding")])
def test_an_unknown_method_or_target_is_refused_with_the_registry_names(tmp_path, capsys, flag,
                                                                         value):
    from solver.fit import METHODS, TARGETS

    out = tmp_path / "out.ddr"
    assert main([str(EXAMPLES / "highlight.pov"), flag, value, "-o", str(out), "-q", *SMALL]) == 2
    err = capsys.readouterr().err
    assert f"'{value}'" in err and ", ".join(METHODS if flag == "--method" else TARGETS) in err
    assert not out.exists()


def test_python_dash_m_ddrc_is_the_same_command(tmp_path):
    result = ddrc("--list-devices")
    assert result.returncode == 0 and "printer" in result.stdout


def test_exit_3_for_an_internal_error_without_traceback(tmp_path, capsys, monkeypatch):
    import renderer

    def broken_render(*args, **kwargs):
        raise RuntimeError("simulated bug")

    monkeypatch.setattr(renderer, "render", broken_render)
    out = tmp_path / "out.ddr"
    assert main([str(EXAMPLES / "highlight.pov"), "-o", str(out), "-q"]) == 3
    err = capsys.readouterr().err
    assert "internal error (RuntimeError: simulated bug)" in err and "Traceback" not in err
    assert not out.exists()


def test_a_file_that_is_not_utf8_is_reported_like_the_library_does(tmp_path, capsys):
    import ddrlang

    scene = tmp_path / "latin1.ddr"
    scene.write_bytes("// caf\u00e9\nsphere { 0, 1 }\n".encode("latin-1"))
    with pytest.raises(ddrlang.DdrError) as library:
        ddrlang.load(scene)
    assert main([str(scene), "-o", str(tmp_path / "out.ddr"), "-q"]) == 2
    err = capsys.readouterr().err
    assert f"{scene}:1:7: the file is not UTF-8 text" in err
    assert str(library.value) in err


def test_images_for_a_printer_include_its_soft_proof(tmp_path):
    images = tmp_path / "images"
    assert main([str(EXAMPLES / "saturated.pov"), "--device", "srgb,printer", "-o",
                 str(tmp_path / "out.ddr"), "--images", str(images), "-q", *SMALL]) == 0
    assert (images / "proof.png").stat().st_size > 0


def test_check_lists_every_part_the_scene_has_that_ddrc_does_not_draw(tmp_path, capsys):
    scene = tmp_path / "scene.pov"
    scene.write_text("#version 3.7;\nglobal_settings { assumed_gamma 1.0 radiosity { } }\n"
                     "camera { location <0, 1, -4> look_at <0, 1, 0> }\n"
                     "light_source { <3, 5, -3> color rgb 1 }\n"
                     "sphere { <0, 1, 0>, 1 pigment { julia <0.3, 0.2>, 50 } }\n"
                     "sphere_sweep { linear_spline 2, 0, 1, x, 1 }\n")
    assert main([str(scene), "--check"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [f"ddrc: {scene}:2:37: 'radiosity' is not drawn by ddrc: it cannot reproduce "
                   "it exactly",
                   f"ddrc: {scene}:5:33: the pigment pattern 'julia' is not drawn by ddrc yet",
                   f"ddrc: {scene}:6:1: the object 'sphere_sweep' is not drawn by ddrc yet"]
