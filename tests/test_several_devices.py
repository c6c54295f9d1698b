"""Several devices in one fit (solver.devices.intersection, docs/devices.md
"Several devices"): the gamut is each member's, the fit satisfies all of them,
and POV-Ray's own render of the written scene is inside every one."""
import numpy as np
import pytest

import ddrc
from solver import devices
from solver.devices.intersection import EmptyIntersectionError, IntersectionDevice
from tests.conftest import EXAMPLES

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


@pytest.mark.povray
def test_povray_render_of_the_fit_is_inside_each_device(saturated_on_both):
    """Each device checks POV-Ray's pixels on its own, without the intersection."""
    from renderer.povray import render_povray
    image = render_povray(saturated_on_both.text, 160, 120).image.reshape(-1, 3)
    for name in ("srgb", "printer"):
        device = devices.get(name)
        de = device.delta_e(device.to_device(image, "srgb"))
        # POV-Ray writes half floats (relative precision ~5e-4): allow for that rounding
        assert de.max() <= 0.5 + 0.1, f"{name}: max ΔE00 {de.max():.3f} on POV-Ray's pixels"
