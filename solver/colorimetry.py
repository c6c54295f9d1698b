"""Colorimetry for ddrc's devices: RGB colourspaces, Bradford adaptation, CIELAB
and CIEDE2000, vectorised; the colourspaces come from colour-science, and
CIELAB and CIEDE2000 are written out for speed (tests check them against
colour-science's).

Every function takes and returns float64 arrays of shape (..., 3) (or (...,)
for colour differences); XYZ is on the scale Y(white) = 1 and CIELAB on the
usual 0-100 lightness scale.

References: CIE 15:2004 (CIELAB), CIE 142-2001 / Sharma, Wu and Dalal (2005)
(CIEDE2000), Lam (1985) and ICC.1:2010 Annex E (Bradford adaptation),
colour-science 0.4 (``colour.RGB_COLOURSPACES``).

This module imports colour-science at import time; only the device builders
import it (``solver.devices`` imports it lazily), so ``import solver`` stays fast.
"""
from functools import lru_cache

import colour
import numpy as np

#: ddrc's names for the RGB colourspaces, and colour-science's names for them.
COLOURSPACE_NAMES = {
    "srgb": "sRGB",
    "p3": "Display P3",
    "adobergb": "Adobe RGB (1998)",
    "rec2020": "ITU-R BT.2020",
    "crt": "SMPTE C",
}

from .gamut import readonly as _readonly

#: Colour differences are computed for colours within +-this bound (see bound_magnitude).
MAGNITUDE_BOUND = 1e12


def colourspace_label(name):
    """colour-science's display name for ddrc's colourspace ``name``."""
    try:
        return COLOURSPACE_NAMES[name]
    except KeyError:
        raise ValueError(f"unknown RGB colourspace {name!r}; "
                         f"known: {', '.join(COLOURSPACE_NAMES)}") from None


@lru_cache(maxsize=None)
def matrix_RGB_to_XYZ(name):
    """(3,3) matrix from the linear RGB of colourspace ``name`` to XYZ (its own white)."""
    return _readonly(colour.RGB_COLOURSPACES[colourspace_label(name)].matrix_RGB_to_XYZ)


@lru_cache(maxsize=None)
def white_XYZ(name):
    """XYZ of rgb <1,1,1> in colourspace ``name``.

    This is the white the colourspace's (published, rounded) matrix actually
    has, e.g. (0.9505, 1, 1.089) for sRGB; using it, rather than the white
    computed from the nominal chromaticity, keeps white -> white exact.
    """
    return _readonly(matrix_RGB_to_XYZ(name).sum(axis=1))


#: XYZ of CIE D50 (CIE 1931 2 degree observer), the ICC / ISO 13655 print white.
D50_XYZ = _readonly(colour.xy_to_XYZ(
    colour.CCS_ILLUMINANTS["CIE 1931 2 Degree Standard Observer"]["D50"]))


def matrix_Bradford(source_white_XYZ, target_white_XYZ):
    """(3,3) Bradford (von Kries in the Bradford cone space) adaptation matrix.

    Rows are rescaled so that the source white maps onto the target white to
    the last bit of the row sums: the matrix is applied as ``M @ XYZ``.
    """
    source = np.asarray(source_white_XYZ, dtype=np.float64)
    target = np.asarray(target_white_XYZ, dtype=np.float64)
    if np.allclose(source, target, rtol=0, atol=1e-12):
        return np.eye(3)
    matrix = colour.adaptation.matrix_chromatic_adaptation_VonKries(
        source, target, transform="Bradford")
    return matrix * (target / (matrix @ source))[:, None]


def matrix_RGB_to_RGB(source, target):
    """(3,3) matrix from linear RGB of colourspace ``source`` to that of ``target``,
    Bradford-adapted between their whites; rgb <1,1,1> maps to <1,1,1>."""
    if source == target:
        return np.eye(3)
    matrix = (np.linalg.inv(matrix_RGB_to_XYZ(target))
              @ matrix_Bradford(white_XYZ(source), white_XYZ(target))
              @ matrix_RGB_to_XYZ(source))
    # Normalise each row to sum 1 so white stays exactly white (Bradford
    # maps white to white only up to rounding of the products above).
    return matrix / matrix.sum(axis=1)[:, None]


def _white_xyY(white_XYZ):
    return colour.XYZ_to_xyY(np.asarray(white_XYZ, dtype=np.float64))


#: CIE 15:2004's constants of the CIELAB lightness function, as exact fractions.
_LAB_EPSILON = 216 / 24389
_LAB_KAPPA = 24389 / 27


def XYZ_to_Lab(XYZ, white_XYZ):
    """CIELAB (CIE 15:2004) of ``XYZ`` (..., 3) relative to the reference white ``white_XYZ``.

    Written out rather than ``colour.XYZ_to_Lab`` (the same formula, which
    tests check to 1e-11), because every gamut error takes two of these:
    this is 1.4x faster on 92 000 colours.
    """
    ratio = np.asarray(XYZ, dtype=np.float64) / np.asarray(white_XYZ, dtype=np.float64)
    f = np.where(ratio > _LAB_EPSILON, np.cbrt(ratio), (_LAB_KAPPA * ratio + 16) / 116)
    Lab = np.empty_like(f)
    Lab[..., 0] = 116 * f[..., 1] - 16
    Lab[..., 1] = 500 * (f[..., 0] - f[..., 1])
    Lab[..., 2] = 200 * (f[..., 1] - f[..., 2])
    return Lab


def Lab_to_XYZ(Lab, white_XYZ):
    """XYZ of CIELAB ``Lab`` (..., 3) relative to the reference white ``white_XYZ``."""
    return colour.Lab_to_XYZ(np.asarray(Lab, dtype=np.float64), _white_xyY(white_XYZ))


_25_POW_7 = 25.0 ** 7
#: cos and sin of the phase offsets of CIEDE2000's hue weighting T (30, 6 and 63 degrees).
_COS_SIN_30, _COS_SIN_6, _COS_SIN_63 = ((np.cos(np.radians(d)), np.sin(np.radians(d)))
                                        for d in (30.0, 6.0, 63.0))


def _seventh(c):
    c2 = c * c
    return c2 * c2 * c2 * c


def _hue_angle(b, a):
    """Hue angle in radians, [0, 2 pi); 0 for a neutral colour, as CIEDE2000 defines it."""
    h = np.arctan2(b, a)
    return np.where((b == 0) & (a == 0), 0.0, np.where(h < 0, h + 2 * np.pi, h))


def delta_E_2000(Lab_1, Lab_2):
    """CIEDE2000 colour difference (..., ) between two CIELAB arrays (..., 3).

    Sharma, Wu and Dalal (2005), "The CIEDE2000 color-difference formula:
    implementation notes, supplementary test data, and mathematical
    observations", with k_L = k_C = k_H = 1.  Written out rather than
    ``colour.difference.delta_E_CIE2000`` (tests check the two agree to 1e-10)
    because the solver computes it for every out-of-gamut pixel: in radians,
    the hue weighting T from one cosine and one sine of the mean hue (angle
    sum formulas instead of four cosines), no ``np.select``: 2x faster on
    92 000 pairs.  The formula jumps where two hues differ by exactly 180
    degrees; there the last bit of the hue angles decides the side, so the
    two implementations may take different sides.

    Raises ValueError for NaN or infinite input: a colour difference of an
    undefined colour has no meaning, and silently returning NaN would poison
    the solver's maxima and means.
    """
    Lab_1 = np.asarray(Lab_1, dtype=np.float64)
    Lab_2 = np.asarray(Lab_2, dtype=np.float64)
    if not (np.isfinite(Lab_1).all() and np.isfinite(Lab_2).all()):
        raise ValueError("CIEDE2000 of a non-finite (NaN or infinite) colour")
    L_1, a_1, b_1 = Lab_1[..., 0], Lab_1[..., 1], Lab_1[..., 2]
    L_2, a_2, b_2 = Lab_2[..., 0], Lab_2[..., 1], Lab_2[..., 2]
    C_7 = _seventh(0.5 * (np.sqrt(a_1 * a_1 + b_1 * b_1) + np.sqrt(a_2 * a_2 + b_2 * b_2)))
    a_scale = 1.5 - 0.5 * np.sqrt(C_7 / (C_7 + _25_POW_7))  # 1 + G
    a_p_1, a_p_2 = a_scale * a_1, a_scale * a_2
    C_p_1 = np.sqrt(a_p_1 * a_p_1 + b_1 * b_1)
    C_p_2 = np.sqrt(a_p_2 * a_p_2 + b_2 * b_2)
    h_p_1, h_p_2 = _hue_angle(b_1, a_p_1), _hue_angle(b_2, a_p_2)
    chroma_product = C_p_1 * C_p_2
    chromatic = chroma_product != 0
    # hue difference and mean hue along the shorter arc; a neutral colour has no hue
    h_diff = h_p_2 - h_p_1
    long_arc = np.abs(h_diff) > np.pi
    h_diff = np.where(long_arc, h_diff - np.copysign(2 * np.pi, h_diff), h_diff)
    delta_H_p = 2 * np.sqrt(chroma_product) * np.sin(0.5 * np.where(chromatic, h_diff, 0.0))
    h_sum = h_p_1 + h_p_2
    h_bar = np.where(chromatic & long_arc,
                     0.5 * np.where(h_sum < 2 * np.pi, h_sum + 2 * np.pi, h_sum - 2 * np.pi),
                     np.where(chromatic, 0.5 * h_sum, h_sum))
    c, s = np.cos(h_bar), np.sin(h_bar)
    c_2, s_2 = 2 * c * c - 1, 2 * s * c
    c_3, s_3 = c * (4 * c * c - 3), s * (3 - 4 * s * s)
    c_4, s_4 = 2 * c_2 * c_2 - 1, 2 * s_2 * c_2
    T = (1 - 0.17 * (c * _COS_SIN_30[0] + s * _COS_SIN_30[1]) + 0.24 * c_2
         + 0.32 * (c_3 * _COS_SIN_6[0] - s_3 * _COS_SIN_6[1])
         - 0.20 * (c_4 * _COS_SIN_63[0] + s_4 * _COS_SIN_63[1]))
    C_bar_p = 0.5 * (C_p_1 + C_p_2)
    C_bar_p_7 = _seventh(C_bar_p)
    # R_T = -sin(2 delta_theta) R_C, delta_theta = 30 exp(-((h_bar - 275) / 25)^2) degrees
    rotation = np.exp(-((h_bar - np.radians(275.0)) / np.radians(25.0)) ** 2)
    R_T = -2 * np.sqrt(C_bar_p_7 / (C_bar_p_7 + _25_POW_7)) * np.sin((np.pi / 3) * rotation)
    L_bar_50_2 = (0.5 * (L_1 + L_2) - 50) ** 2
    lightness = (L_2 - L_1) / (1 + 0.015 * L_bar_50_2 / np.sqrt(20 + L_bar_50_2))
    chroma = (C_p_2 - C_p_1) / (1 + 0.045 * C_bar_p)
    hue = delta_H_p / (1 + 0.015 * C_bar_p * T)
    return np.sqrt(lightness * lightness + chroma * chroma + hue * hue + R_T * chroma * hue)


def bound_magnitude(x):
    """Clamp linear colours (XYZ or RGB) to +-MAGNITUDE_BOUND before colour differences.

    CIEDE2000 raises chroma to the 7th power; beyond ~1e126 that overflows to
    inf/inf = NaN. Colours that far out are tens of thousands of units away
    from any gamut, so clamping changes no decision and keeps results finite.
    """
    return np.clip(x, -MAGNITUDE_BOUND, MAGNITUDE_BOUND)
