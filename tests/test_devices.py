"""solver.devices: the device interface (docs/devices.md) and known
facts of the data (docs/devices.md, "Measured facts")."""
import subprocess
import sys

import colour
import numpy as np
import pytest

from solver import devices
from solver.devices import WORKING_SPACES

MONITORS = ["srgb", "p3", "adobergb", "rec2020", "crt"]
ALL_DEVICES = MONITORS + ["printer"]
COLOUR_NAMES = {"srgb": "sRGB", "p3": "Display P3", "adobergb": "Adobe RGB (1998)",
                "rec2020": "ITU-R BT.2020", "crt": "SMPTE C"}


@pytest.fixture(scope="module")
def printer():
    return devices.get("printer")


@pytest.fixture(scope="module")
def printer_no_bpc():
    return devices.get("printer", bpc=False)


def srgb_cube_grid(n=33):
    g = np.linspace(0.0, 1.0, n)
    return np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)


# -- names, listing, import cost ------------------------------------------------

def test_list_devices_names_and_descriptions():
    listed = devices.list_devices()
    assert [name for name, _ in listed] == ALL_DEVICES
    assert all(description and "\n" not in description for _, description in listed)


def test_listing_devices_imports_neither_colour_nor_scipy():
    code = ("import sys, solver, solver.devices; solver.devices.list_devices(); "
            "print(sorted(m for m in ('colour', 'scipy.spatial') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=devices.__file__.rsplit("/solver/", 1)[0])
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("name", ["printr", "SRGB", ""])
def test_unknown_device_is_a_clear_error(name):
    with pytest.raises(ValueError, match="known devices: srgb, p3"):
        devices.get(name)
    with pytest.raises(KeyError):  # a failed lookup by name, for callers that catch KeyError
        devices.get(name)


def test_unknown_working_space_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown working space 'acescg'"):
        devices.get("srgb").affine("acescg")


def test_devices_are_built_once():
    assert devices.get("p3") is devices.get("p3")
    assert devices.get("printer").polytope is devices.get("printer", bpc=False).polytope


@pytest.mark.parametrize("name", ALL_DEVICES)
def test_device_attributes(name):
    device = devices.get(name)
    assert device.name == name
    assert device.kind == ("printer" if name == "printer" else "monitor")
    assert device.description == dict(devices.list_devices())[name]
    expected_space = ("media-relative XYZ (D50)" if name == "printer"
                      else f"linear {COLOUR_NAMES[name]} RGB")
    assert device.space == expected_space


# -- the map from the scene: white -> white, affine ------------------------------

@pytest.mark.parametrize("working_space", WORKING_SPACES)
@pytest.mark.parametrize("name", ALL_DEVICES)
def test_scene_white_maps_to_device_white(name, working_space):
    device = devices.get(name)
    white = device.to_device([1.0, 1.0, 1.0], working_space)
    np.testing.assert_allclose(white, device.white, rtol=4e-16, atol=0)
    np.testing.assert_allclose(device.to_lab(white), [100, 0, 0], atol=1e-9)


@pytest.mark.parametrize("name", ALL_DEVICES)
def test_to_device_is_the_affine_map(name):
    device = devices.get(name)
    rgb = np.random.default_rng(0).uniform(-0.5, 2.0, (50, 3))
    for working_space in WORKING_SPACES:
        matrix, offset = device.affine(working_space)
        np.testing.assert_array_equal(device.to_device(rgb, working_space),
                                      rgb @ matrix.T + offset)


def test_affine_is_read_only():
    matrix, offset = devices.get("printer").affine()
    with pytest.raises(ValueError):
        matrix[0, 0] = 0.0


@pytest.mark.parametrize("working_space", WORKING_SPACES)
@pytest.mark.parametrize("name", MONITORS)
def test_monitor_map_agrees_with_colour_science(name, working_space):
    """ddrc keeps white exact by using each matrix's own white; colour-science
    uses the nominal white, which differs in the 4th decimal for sRGB."""
    rgb = np.random.default_rng(1).random((200, 3))
    expected = colour.RGB_to_RGB(rgb, COLOUR_NAMES[working_space], COLOUR_NAMES[name],
                                 chromatic_adaptation_transform="Bradford")
    got = devices.get(name).to_device(rgb, working_space)
    np.testing.assert_allclose(got, expected, atol=3e-4)


def test_same_space_is_the_identity():
    assert np.array_equal(devices.get("p3").affine("p3")[0], np.eye(3))


def test_printer_map_is_bradford_to_d50_with_bpc(printer, printer_no_bpc):
    rgb = np.random.default_rng(2).random((100, 3))
    XYZ = colour.RGB_to_XYZ(rgb, "sRGB", illuminant=colour.xy_to_xyY(
        colour.CCS_ILLUMINANTS["CIE 1931 2 Degree Standard Observer"]["D50"]),
        chromatic_adaptation_transform="Bradford")
    np.testing.assert_allclose(printer_no_bpc.to_device(rgb), XYZ, atol=3e-4)
    t = printer.black_point
    np.testing.assert_allclose(printer.to_device(rgb),
                               t * printer.white + (1 - t) * printer_no_bpc.to_device(rgb),
                               rtol=0, atol=1e-15)


def test_printer_without_bpc_is_linear(printer_no_bpc):
    assert np.array_equal(printer_no_bpc.affine()[1], np.zeros(3))


# -- monitors --------------------------------------------------------------------

@pytest.mark.parametrize("name", MONITORS)
def test_monitor_projection_is_clipping(name):
    device = devices.get(name)
    x = np.random.default_rng(3).uniform(-1, 2, (1000, 3))
    assert np.array_equal(device.project(x), np.clip(x, 0, 1))
    assert np.array_equal(device.contains(x), ((x >= 0) & (x <= 1)).all(axis=1))


@pytest.mark.parametrize("name", MONITORS)
def test_monitor_lab_uses_its_own_white(name):
    device = devices.get(name)
    rgb = np.random.default_rng(4).random((20, 3))
    XYZ = colour.RGB_to_XYZ(rgb, COLOUR_NAMES[name], chromatic_adaptation_transform=None)
    white = colour.RGB_COLOURSPACES[COLOUR_NAMES[name]].matrix_RGB_to_XYZ.sum(axis=1)
    np.testing.assert_allclose(device.to_lab(rgb),
                               colour.XYZ_to_Lab(XYZ, colour.XYZ_to_xyY(white)), atol=1e-9)


def test_display_p3_red_is_outside_srgb():
    srgb_red = devices.get("p3").to_display_srgb([1.0, 0.0, 0.0])
    assert not devices.get("srgb").contains(srgb_red)


@pytest.mark.parametrize("name", ALL_DEVICES)
def test_display_srgb_of_device_white_is_srgb_white(name):
    device = devices.get(name)
    np.testing.assert_allclose(device.to_display_srgb(device.white), [1, 1, 1], atol=1e-12)


D50_xy = colour.CCS_ILLUMINANTS["CIE 1931 2 Degree Standard Observer"]["D50"]


def test_printer_lab_is_cielab_with_the_d50_white(printer):
    x = np.random.default_rng(12).random((50, 3))
    np.testing.assert_allclose(printer.to_lab(x), colour.XYZ_to_Lab(x, D50_xy), atol=1e-9)


def test_printer_soft_proof_is_bradford_d50_to_srgb(printer):
    x = printer.patches_XYZ
    expected = colour.XYZ_to_RGB(x, "sRGB", illuminant=D50_xy,
                                 chromatic_adaptation_transform="Bradford")
    np.testing.assert_allclose(printer.to_display_srgb(x), expected, atol=3e-4)


# -- the printer: the data and its known facts ------------------------------------

def test_printer_hull_counts(printer):
    """docs/devices.md: 150 vertices and 296 (triangular) facets; hence 444 edges."""
    polytope = printer.polytope
    assert (len(polytope.vertices), len(polytope.normals), len(polytope.edges)) == (150, 296, 444)
    assert polytope.triangles == 296


def test_printer_data_round_trips_to_the_published_lab(printer):
    paper_XYZ = colour.Lab_to_XYZ([95.0, 0.0, -2.0], colour.xy_to_xyY(colour.CCS_ILLUMINANTS[
        "CIE 1931 2 Degree Standard Observer"]["D50"]))
    absolute = printer.patches_XYZ * paper_XYZ / printer.white
    Lab = colour.XYZ_to_Lab(absolute, colour.XYZ_to_xyY(printer.white))
    assert len(Lab) == 1617
    np.testing.assert_allclose(Lab[8], [48.0, 74.0, -3.0], atol=1e-9)  # patch 9, magenta
    np.testing.assert_allclose(Lab[printer.paper_patch], [95.0, 0.0, -2.0], atol=1e-9)


def test_paper_maps_to_device_white(printer):
    assert printer.paper_patch == 0  # patch 1 (the chart repeats it as patch 1367)
    assert np.array_equal(printer.patches_XYZ[printer.paper_patch], printer.white)
    np.testing.assert_allclose(printer.to_lab(printer.white), [100, 0, 0], atol=1e-12)


def test_every_patch_is_in_the_printer_gamut(printer):
    assert printer.contains(printer.patches_XYZ).all()


def test_black_point_is_the_darkest_neutral_in_gamut(printer):
    t = printer.black_point
    assert t == pytest.approx(0.0110, abs=5e-5)  # docs/devices.md
    assert printer.to_lab(t * printer.white)[0] == pytest.approx(9.81, abs=0.01)
    assert printer.contains(t * printer.white)
    assert not printer.contains((t - 1e-6) * printer.white)


def test_full_cyan_of_the_printer_is_outside_srgb(printer):
    cyan = printer.patches_XYZ[(printer.patches_cmyk == [100, 0, 0, 0]).all(axis=1)]
    assert not devices.get("srgb").contains(printer.to_display_srgb(cyan)).any()


def test_196_patches_are_outside_srgb(printer):
    """docs/devices.md: 196 patches, all cyans, yellows and greens, lie outside sRGB."""
    outside = ~devices.get("srgb").contains(printer.to_display_srgb(printer.patches_XYZ))
    assert outside.sum() == 196
    assert (printer.patches_cmyk[outside][:, [0, 2]].max(axis=1) > 0).all()  # all with C or Y


@pytest.mark.parametrize("bpc", [True, False])
def test_srgb_blue_primary_is_outside_the_printer_gamut(bpc):
    printer = devices.get("printer", bpc=bpc)
    blue = printer.to_device([0.0, 0.0, 1.0])
    assert not printer.contains(blue)
    assert printer.delta_e(blue) > 30


@pytest.mark.parametrize("bpc, low, high", [(True, 0.36, 0.40), (False, 0.35, 0.39)])
def test_about_a_third_of_the_srgb_cube_is_inside_the_printer(bpc, low, high):
    printer = devices.get("printer", bpc=bpc)
    fraction = printer.contains(printer.to_device(srgb_cube_grid())).mean()
    assert low < fraction < high


def test_scene_black_is_inside_with_bpc(printer):
    black = printer.to_device([0.0, 0.0, 0.0])
    np.testing.assert_allclose(black, printer.black_point * printer.white, rtol=0, atol=1e-17)
    assert printer.contains(black)
    assert printer.delta_e(black) == 0.0


def test_scene_black_is_about_6_delta_e_outside_without_bpc(printer_no_bpc):
    black = printer_no_bpc.to_device([0.0, 0.0, 0.0])
    assert not printer_no_bpc.contains(black)
    assert printer_no_bpc.delta_e(black) == pytest.approx(6.37, abs=0.01)


# -- projection, contains and delta_e on devices -----------------------------------

@pytest.mark.parametrize("name", ALL_DEVICES)
def test_in_gamut_colours_are_unchanged_and_have_zero_delta_e(name):
    device = devices.get(name)
    rgb = np.random.default_rng(5).random((2000, 3))
    x = device.to_device(rgb)
    inside = x[device.contains(x, tol=0.0)]
    assert len(inside) > 500
    assert np.array_equal(device.project(inside), inside)
    assert np.array_equal(device.delta_e(inside), np.zeros(len(inside)))


@pytest.mark.parametrize("name", ALL_DEVICES)
def test_delta_e_is_ciede2000_to_the_projection(name):
    device = devices.get(name)
    x = device.to_device(np.random.default_rng(6).uniform(-0.3, 1.3, (500, 3)))
    expected = colour.delta_E(device.to_lab(x), device.to_lab(device.project(x)),
                              method="CIE 2000")
    np.testing.assert_allclose(device.delta_e(x), expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(device.delta_e(x, device.project(x)), expected,
                               rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", ALL_DEVICES)
@pytest.mark.parametrize("value", [1e6, -1e6, 1e300, -1e300])
def test_huge_colours_give_finite_results(name, value):
    device = devices.get(name)
    x = np.array([[value, 0.5, 0.2], [0.3, value, value]])
    p = device.project(x)
    assert np.isfinite(p).all() and device.contains(p).all()
    assert np.isfinite(device.delta_e(x)).all() and (device.delta_e(x) > 0).all()


@pytest.mark.parametrize("name", ALL_DEVICES)
@pytest.mark.parametrize("method", ["delta_e", "project", "contains", "to_lab"])
def test_nan_input_raises_value_error(name, method):
    with pytest.raises(ValueError, match="NaN or infinite"):
        getattr(devices.get(name), method)(np.array([[0.5, np.nan, 0.5]]))


@pytest.mark.parametrize("name", ALL_DEVICES)
def test_arrays_keep_their_shape(name):
    device = devices.get(name)
    x = np.random.default_rng(7).uniform(-0.2, 1.2, (3, 4, 3))
    assert device.project(x).shape == (3, 4, 3)
    assert device.contains(x).shape == (3, 4)
    assert device.delta_e(x).shape == (3, 4)
    assert device.to_lab(x).shape == (3, 4, 3)
    assert device.to_display_srgb(x).shape == (3, 4, 3)


def test_the_hull_overstates_the_light_surface_by_under_two_delta_e():
    """docs/devices.md: the gamut is slightly concave; its light-surface patches lie
    up to 1.87 ΔE00 inside the hull (34 of 290 deeper than 0.5)."""
    from bench.device_facts import surface_depth
    depth, surface = surface_depth(devices.get("printer"))
    assert len(depth) == 290
    assert depth.max() == pytest.approx(1.87, abs=0.005)
    assert (depth > 0.5).sum() == 34
