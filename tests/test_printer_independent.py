"""An independent check of the FOGRA39 printer's gamut (docs/devices.md,
"Independent check of the printer"): ddrc's hull against one built from the same
data with other code (tests/independent_printer.py: the .ti3 read line by line,
colour-science's colorimetry, Qhull's own equations, NNLS for the nearest colour)."""
import numpy as np
import pytest

from solver import devices
from tests.independent_printer import D50_XYZ, INSIDE, IndependentPrinter


@pytest.fixture(scope="module")
def independent():
    return IndependentPrinter()


@pytest.fixture(scope="module")
def printer():
    return devices.get("printer")


def unique_rows(points):
    return np.unique(points, axis=0)


def test_the_patches_are_the_data_s(independent, printer):
    assert len(independent.patches) == len(printer.patches_XYZ) == 1617
    np.testing.assert_allclose(printer.patches_XYZ, independent.patches, rtol=0, atol=1e-15)


def test_the_hull_s_vertices_are_measured_patches_and_qhull_s_own(independent, printer):
    """150 vertices, each a patch of the data; the same set Qhull finds on its own."""
    vertices = unique_rows(printer.polytope.vertices)
    assert len(vertices) == 150
    patches = {tuple(row) for row in printer.patches_XYZ}
    assert all(tuple(row) in patches for row in vertices)
    np.testing.assert_allclose(vertices, unique_rows(independent.patches[independent.hull.vertices]),
                               rtol=0, atol=1e-15)


def test_every_patch_is_inside_or_on_both_hulls(independent, printer):
    assert printer.contains(printer.patches_XYZ).all()
    assert independent.slack(independent.patches).max() <= INSIDE


def test_the_paper_is_the_white_and_the_data_s_two_paper_patches(independent, printer):
    assert list(independent.paper) == [0, 1366]  # patches 1 and 1367: CMYK 0 0 0 0
    np.testing.assert_array_equal(independent.Lab[independent.paper], [[95.0, 0.0, -2.0]] * 2)
    np.testing.assert_allclose(printer.white, D50_XYZ, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(printer.patches_XYZ[independent.paper], [printer.white] * 2)


def test_the_black_point_is_the_independent_hull_s(independent, printer):
    """t_bk 0.011009 (L* 9.805): the darkest neutral of Qhull's own facets."""
    assert printer.black_point == pytest.approx(independent.black_point, rel=1e-12)
    assert printer.black_point == pytest.approx(0.011009, abs=1e-6)


def test_membership_agrees_on_random_colours(independent, printer):
    """Inside/outside of 100,000 colours around the gamut, except within 1e-9 of
    the boundary, where the two hulls' rounding may differ."""
    x = np.random.default_rng(3).uniform(-0.1, 1.1, (100_000, 3)) * D50_XYZ
    slack = independent.slack(x)
    clear = np.abs(slack) > 1e-9
    assert clear.mean() > 0.999
    np.testing.assert_array_equal(printer.contains(x)[clear], (slack <= 0)[clear])


def test_nearest_colours_and_distances_agree_with_nnls(independent, printer):
    """ddrc's exact projection against NNLS over the hull's vertices, and CIEDE2000
    against colour-science's, on 400 colours of a wide sRGB range."""
    x = independent.to_printer(np.random.default_rng(4).uniform(-0.3, 1.3, (400, 3)))
    outside = independent.slack(x) > INSIDE
    assert outside.mean() > 0.8
    np.testing.assert_allclose(printer.project(x[outside]), independent.nearest(x[outside]),
                               rtol=0, atol=1e-8)
    np.testing.assert_allclose(printer.delta_e(x), independent.delta_e(x), rtol=0, atol=1e-6)


def test_scene_colours_map_as_colour_science_maps_them(independent, printer):
    """sRGB -> D50 by Bradford and BPC: colour-science's sRGB matrix is the unrounded
    one, ddrc's IEC 61966-2-1's (4 decimals), hence the 2e-5."""
    rgb = np.random.default_rng(5).random((1000, 3))
    np.testing.assert_allclose(printer.to_device(rgb), independent.to_printer(rgb),
                               rtol=0, atol=2e-5)
