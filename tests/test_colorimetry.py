"""solver.colorimetry: its constants are colour-science's, and CIELAB, its inverse,
Bradford and CIEDE2000, written out, are the standard ones."""
import colour
import numpy as np
import pytest

from solver.colorimetry import (COLOURSPACE_NAMES, D50_XYZ, Lab_to_XYZ, XYZ_to_Lab,
                                delta_E_2000, matrix_Bradford, matrix_RGB_to_XYZ, white_XYZ)

#: Sharma, Wu and Dalal (2005), Table 1: the 34 test pairs and their CIEDE2000
#: (4 decimals), as colour-science's own tests give them.
SHARMA_2005 = [
    ((50.0000, 2.6772, -79.7751), (50.0000, 0.0000, -82.7485), 2.0425),
    ((50.0000, 3.1571, -77.2803), (50.0000, 0.0000, -82.7485), 2.8615),
    ((50.0000, 2.8361, -74.0200), (50.0000, 0.0000, -82.7485), 3.4412),
    ((50.0000, -1.3802, -84.2814), (50.0000, 0.0000, -82.7485), 1.0000),
    ((50.0000, -1.1848, -84.8006), (50.0000, 0.0000, -82.7485), 1.0000),
    ((50.0000, -0.9009, -85.5211), (50.0000, 0.0000, -82.7485), 1.0000),
    ((50.0000, 0.0000, 0.0000), (50.0000, -1.0000, 2.0000), 2.3669),
    ((50.0000, -1.0000, 2.0000), (50.0000, 0.0000, 0.0000), 2.3669),
    ((50.0000, 2.4900, -0.0010), (50.0000, -2.4900, 0.0009), 7.1792),
    ((50.0000, 2.4900, -0.0010), (50.0000, -2.4900, 0.0010), 7.1792),
    ((50.0000, 2.4900, -0.0010), (50.0000, -2.4900, 0.0011), 7.2195),
    ((50.0000, 2.4900, -0.0010), (50.0000, -2.4900, 0.0012), 7.2195),
    ((50.0000, -0.0010, 2.4900), (50.0000, 0.0009, -2.4900), 4.8045),
    ((50.0000, -0.0010, 2.4900), (50.0000, 0.0010, -2.4900), 4.8045),
    ((50.0000, -0.0010, 2.4900), (50.0000, 0.0011, -2.4900), 4.7461),
    ((50.0000, 2.5000, 0.0000), (50.0000, 0.0000, -2.5000), 4.3065),
    ((50.0000, 2.5000, 0.0000), (73.0000, 25.0000, -18.0000), 27.1492),
    ((50.0000, 2.5000, 0.0000), (61.0000, -5.0000, 29.0000), 22.8977),
    ((50.0000, 2.5000, 0.0000), (56.0000, -27.0000, -3.0000), 31.9030),
    ((50.0000, 2.5000, 0.0000), (58.0000, 24.0000, 15.0000), 19.4535),
    ((50.0000, 2.5000, 0.0000), (50.0000, 3.1736, 0.5854), 1.0000),
    ((50.0000, 2.5000, 0.0000), (50.0000, 3.2972, 0.0000), 1.0000),
    ((50.0000, 2.5000, 0.0000), (50.0000, 1.8634, 0.5757), 1.0000),
    ((50.0000, 2.5000, 0.0000), (50.0000, 3.2592, 0.3350), 1.0000),
    ((60.2574, -34.0099, 36.2677), (60.4626, -34.1751, 39.4387), 1.2644),
    ((63.0109, -31.0961, -5.8663), (62.8187, -29.7946, -4.0864), 1.2630),
    ((61.2901, 3.7196, -5.3901), (61.4292, 2.2480, -4.9620), 1.8731),
    ((35.0831, -44.1164, 3.7933), (35.0232, -40.0716, 1.5901), 1.8645),
    ((22.7233, 20.0904, -46.6940), (23.0331, 14.9730, -42.5619), 2.0373),
    ((36.4612, 47.8580, 18.3852), (36.2715, 50.5065, 21.2231), 1.4146),
    ((90.8027, -2.0831, 1.4410), (91.1528, -1.6435, 0.0447), 1.4441),
    ((90.9257, -0.5406, -0.9208), (88.6381, -0.8985, -0.7239), 1.5381),
    ((6.7747, -0.2908, -2.4247), (5.8714, -0.0985, -2.2286), 0.6377),
    ((2.0776, 0.0795, -1.1350), (0.9033, -0.0636, -0.5514), 0.9082),
]


@pytest.mark.parametrize("Lab_1, Lab_2, expected", SHARMA_2005)
def test_ciede2000_of_sharma_wu_dalal_test_pairs(Lab_1, Lab_2, expected):
    assert float(delta_E_2000(Lab_1, Lab_2)) == pytest.approx(expected, abs=5e-5)
    assert float(delta_E_2000(Lab_2, Lab_1)) == pytest.approx(expected, abs=5e-5)


def random_pairs(n=200_000, seed=7):
    """Lab pairs from near-identical to far apart, with neutrals and opposite hues."""
    rng = np.random.default_rng(seed)
    Lab_1 = np.column_stack([rng.uniform(0, 100, n), rng.normal(0, 60, (n, 2))])
    spread = rng.choice([1e-6, 1e-2, 1.0, 30.0, 100.0], n)[:, None]
    Lab_2 = Lab_1 + rng.normal(0, 1, (n, 3)) * spread
    Lab_1[::50, 1:] = 0.0  # neutral
    Lab_2[1::50, 1:] = -Lab_1[1::50, 1:]  # opposite hue, same chroma
    Lab_2[2::50, 1] = 0.0  # on the b axis
    return Lab_1, Lab_2


def hue_difference_degrees(Lab_1, Lab_2):
    hue = [np.degrees(np.arctan2(Lab[:, 2], Lab[:, 1])) for Lab in (Lab_1, Lab_2)]
    return np.abs((hue[1] - hue[0] + 180) % 360 - 180)


def test_ciede2000_is_colour_sciences_away_from_its_jump_at_opposite_hues():
    Lab_1, Lab_2 = random_pairs()
    jump = np.abs(hue_difference_degrees(Lab_1, Lab_2) - 180) < 1e-6
    assert 3000 < jump.sum() < 5000  # the opposite-hue pairs, and only they, are left out
    expected = colour.difference.delta_E_CIE2000(Lab_1[~jump], Lab_2[~jump])
    np.testing.assert_allclose(delta_E_2000(Lab_1[~jump], Lab_2[~jump]), expected,
                               rtol=1e-9, atol=1e-10)


def test_ciede2000_keeps_the_shape_of_its_input():
    Lab_1, Lab_2 = random_pairs(24)
    assert delta_E_2000(Lab_1.reshape(2, 3, 4, 3), Lab_2.reshape(2, 3, 4, 3)).shape == (2, 3, 4)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_ciede2000_of_an_undefined_colour_is_an_error(bad):
    with pytest.raises(ValueError, match="non-finite"):
        delta_E_2000([[50.0, bad, 0.0]], [[50.0, 0.0, 0.0]])


def test_cielab_is_colour_sciences_in_the_cube_root_and_the_linear_part():
    rng = np.random.default_rng(3)
    XYZ = np.vstack([rng.uniform(-0.1, 2.0, (100_000, 3)),  # negative too: out-of-gamut pixels
                     rng.uniform(0.0, 0.01, (10_000, 3))])  # around the 216/24389 knee
    white = np.array([0.9505, 1.0, 1.089])
    expected = colour.XYZ_to_Lab(XYZ, colour.XYZ_to_xyY(white))
    np.testing.assert_allclose(XYZ_to_Lab(XYZ, white), expected, rtol=0, atol=1e-11)


@pytest.mark.parametrize("name", sorted(COLOURSPACE_NAMES))
def test_colourspace_matrices_are_colour_sciences_to_the_last_bit(name):
    expected = colour.RGB_COLOURSPACES[COLOURSPACE_NAMES[name]].matrix_RGB_to_XYZ
    assert np.array_equal(matrix_RGB_to_XYZ(name), expected)


def test_d50_is_colour_sciences_to_the_last_bit():
    xy = colour.CCS_ILLUMINANTS["CIE 1931 2 Degree Standard Observer"]["D50"]
    assert np.array_equal(D50_XYZ, colour.xy_to_XYZ(xy))


@pytest.mark.parametrize("source, target", [("srgb", "d50"), ("rec2020", "srgb"), ("d50", "p3")])
def test_bradford_is_colour_sciences_von_kries_with_white_kept_exactly(source, target):
    def white(name):
        return D50_XYZ if name == "d50" else white_XYZ(name)
    matrix = matrix_Bradford(white(source), white(target))
    expected = colour.adaptation.matrix_chromatic_adaptation_VonKries(
        white(source), white(target), transform="Bradford")
    np.testing.assert_allclose(matrix, expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(matrix @ white(source), white(target), rtol=0, atol=1e-15)


def test_lab_to_xyz_is_colour_sciences_and_inverts_cielab():
    rng = np.random.default_rng(4)
    Lab = np.vstack([rng.uniform([0, -128, -128], [100, 128, 128], (100_000, 3)),
                     rng.uniform([0, -5, -5], [9, 5, 5], (10_000, 3))])  # the linear part near black
    expected = colour.Lab_to_XYZ(Lab, colour.XYZ_to_xyY(D50_XYZ))
    np.testing.assert_allclose(Lab_to_XYZ(Lab, D50_XYZ), expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(XYZ_to_Lab(Lab_to_XYZ(Lab, D50_XYZ), D50_XYZ), Lab,
                               rtol=0, atol=1e-10)
