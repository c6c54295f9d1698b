"""Several devices in one fit (solver.devices.intersection, docs/devices.md
"Several devices"): the gamut is each member's, the fit satisfies all of them,
and POV-Ray's own render of the written scene is inside every one."""
import json
import subprocess
import sys

import colour
import numpy as np
import pytest

import ddrc
from solver import devices
from solver.devices.intersection import EmptyIntersectionError, IntersectionDevice
from tests.conftest import EXAMPLES
from tests.independent_printer import IndependentPrinter

PAIRS = [("srgb", "printer"), ("printer", "crt"), ("p3", "printer", "srgb")]


@pytest.mark.parametrize("names", PAIRS, ids=",".join)
def test_inside_the_intersection_is_inside_every_member(names):
    both = devices.resolve(",".join(names))
    rgb = np.random.default_rng(0).uniform(-0.2, 1.2, (20000, 3))
    inside = both.contains(rgb)
    for member in both.members:
        member_inside = member.contains(member.to_device(rgb), tol=1e-9)
        assert not (inside & ~member_inside).any()
    every = np.all([m.contains(m.to_device(rgb)) for m in both.members], axis=0)
    assert (inside == every).mean() > 0.9999


@pytest.mark.parametrize("names", PAIRS, ids=",".join)
def test_gamut_error_is_the_worst_member_s(names):
    both = devices.resolve(",".join(names))
    rgb = np.random.default_rng(1).uniform(-0.2, 1.2, (2000, 3))
    worst = np.max([m.delta_e(m.to_device(rgb)) for m in both.members], axis=0)
    np.testing.assert_array_equal(both.delta_e(rgb), worst)


def test_the_lab_is_the_first_member_s():
    both = devices.resolve("printer,srgb")
    rgb = np.random.default_rng(2).random((50, 3))
    printer = devices.get("printer")
    np.testing.assert_allclose(both.to_lab(rgb), printer.to_lab(printer.to_device(rgb)))


def test_one_device_is_that_device():
    assert devices.resolve("printer") is devices.get("printer")


def test_gamuts_with_nothing_in_common_are_a_clear_error():
    class Cube:
        """A monitor whose cube is moved beyond sRGB's."""
        name = "shifted"

        def halfspaces(self):
            return devices.get("srgb").halfspaces()

        def affine(self, working_space):
            return np.eye(3), np.full(3, -5.0)

    with pytest.raises(EmptyIntersectionError, match="no colours in common"):
        IntersectionDevice([devices.get("srgb"), Cube()])


@pytest.fixture(scope="module")
def saturated_on_both():
    source = (EXAMPLES / "saturated.pov").read_text(encoding="utf-8")
    return ddrc.compile(source, device="srgb,printer", width=160, height=120)


def test_the_fit_converges_on_both(saturated_on_both):
    assert saturated_on_both.status.name == "CONVERGED"
    last = saturated_on_both.report["history"][-1]["per_device"]
    assert last["srgb"]["max_de"] <= 0.5 and last["printer"]["max_de"] <= 0.5


@pytest.fixture(scope="module")
def command_on_both(tmp_path_factory):
    """``ddrc examples/saturated.pov --device srgb,printer -o out.pov`` (160x120): the
    written scene, the JSON report and what the command printed (on stderr)."""
    folder = tmp_path_factory.mktemp("both")
    out, report = folder / "out.pov", folder / "report.json"
    done = subprocess.run([sys.executable, "-m", "ddrc", str(EXAMPLES / "saturated.pov"),
                           "--device", "srgb,printer", "-o", str(out), "--width", "160",
                           "--height", "120", "--report", str(report)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return out.read_text(encoding="utf-8"), json.loads(report.read_text()), done.stderr


def test_the_report_gives_each_device_s_error_per_iteration(command_on_both):
    _, report, printed = command_on_both
    history = report["history"]
    assert len(history) >= 2
    for entry in history:
        assert set(entry["per_device"]) == {"srgb", "printer"}
        assert entry["max_de"] == max(d["max_de"] for d in entry["per_device"].values())
    assert history[0]["per_device"]["printer"]["max_de"] > 0.5  # the scene starts out
    assert all(d["max_de"] <= 0.5 for d in history[-1]["per_device"].values())
    for name in ("srgb", "printer"):
        assert f"  on {name:<10} max ΔE00" in printed


def srgb_delta_e_by_colour_science(rgb):
    """CIEDE2000 from linear sRGB colours to their clipping into the unit cube
    (the srgb device's gamut), colour-science's CIELAB and formula."""
    def Lab(values):
        return colour.XYZ_to_Lab(colour.RGB_to_XYZ(values, "sRGB"), colour.CCS_ILLUMINANTS[
            "CIE 1931 2 Degree Standard Observer"]["D65"])
    return colour.delta_E(Lab(rgb), Lab(np.clip(rgb, 0.0, 1.0)), method="CIE 2000")


@pytest.mark.povray
def test_povray_render_of_the_command_s_scene_is_inside_each_device(command_on_both):
    """POV-Ray renders out.pov; each gamut checks its pixels on its own and by code
    that is not ddrc's: sRGB by colour-science, the printer by
    tests/independent_printer.py (Qhull's equations, NNLS, colour-science)."""
    from renderer.povray import render_povray
    text, _, _ = command_on_both
    pixels = np.unique(render_povray(text, 160, 120).image.reshape(-1, 3), axis=0)
    # POV-Ray writes half floats (relative precision ~5e-4): allow 0.1 for that rounding
    limit = 0.5 + 0.1
    srgb = srgb_delta_e_by_colour_science(pixels)
    independent = IndependentPrinter()
    printer = independent.delta_e(independent.to_printer(pixels))
    assert srgb.max() <= limit, f"srgb: max ΔE00 {srgb.max():.3f} on POV-Ray's pixels"
    assert printer.max() <= limit, f"printer: max ΔE00 {printer.max():.3f} on POV-Ray's pixels"
    for name in ("srgb", "printer"):
        device = devices.get(name)
        assert device.delta_e(device.to_device(pixels, "srgb")).max() <= limit
