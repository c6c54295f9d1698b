"""Colorimetry for ddrc's devices: RGB colourspaces, Bradford adaptation, CIELAB
and CIEDE2000, vectorised.

Every function takes and returns float64 arrays of shape (..., 3) (or (...,)
for colour differences); XYZ is on the scale Y(white) = 1 and CIELAB on the
usual 0-100 lightness scale.

References: CIE 15:2004 (CIELAB), CIE 142-2001 / Sharma, Wu and Dalal (2005)
(CIEDE2000), Lam (1985) and ICC.1:2010 Annex E (Bradford adaptation),
colour-science 0.4.7 (``colour.RGB_COLOURSPACES``, whose matrices are copied
below).

Nothing here imports colour-science: importing it takes 0.8 s (it imports its
plotting and matplotlib), eight times ddrc's whole fit of a 640x480 picture.
The constants are colour-science's, to the last bit, and the functions are
its formulas; tests/test_colorimetry.py checks both against colour-science.
"""
from functools import lru_cache

import numpy as np

from .gamut import readonly as _readonly

#: ddrc's names for the RGB colourspaces, and colour-science's names for them.
COLOURSPACE_NAMES = {
    "srgb": "sRGB",
    "p3": "Display P3",
    "adobergb": "Adobe RGB (1998)",
    "rec2020": "ITU-R BT.2020",
    "crt": "SMPTE C",
}

#: Linear RGB -> XYZ of each colourspace, relative to its own white (D65 for all
#: five), as colour-science 0.4.7 gives them: the published, rounded matrices of
#: IEC 61966-2-1 (sRGB) and Adobe RGB (1998), and the normalised primary matrices
#: of the others' primaries (SMPTE RP 177).
_RGB_TO_XYZ = {
    "srgb": [[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]],
    "p3": [[0.486570948648216, 0.2656676931690931, 0.1982172852343625],
           [0.2289745640697487, 0.6917385218365064, 0.079286914093745],
           [-3.9720755169334855e-17, 0.04511338185890264, 1.0439443689009757]],
    "adobergb": [[0.57667, 0.18556, 0.18823], [0.29734, 0.62736, 0.07529],
                 [0.02703, 0.07069, 0.99134]],
    "rec2020": [[0.6369580483012912, 0.1446169035862084, 0.16888097516417208],
                [0.262700212011267, 0.6779980715188711, 0.05930171646986195],
                [4.994106574466074e-17, 0.028072693049087445, 1.0609850577107909]],
    "crt": [[0.3935209036593897, 0.3652580767176035, 0.19167694667467836],
            [0.21237636070506746, 0.7010598569257228, 0.08656378236920959],
            [0.01873909065044711, 0.11193392673603975, 0.9583847333733916]],
}

#: Lam's (1985) Bradford cone response matrix.
_BRADFORD = np.array([[0.8951, 0.2664, -0.1614], [-0.7502, 1.7135, 0.0367],
                      [0.0389, -0.0685, 1.0296]])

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
    colourspace_label(name)  # an unknown name is refused by name
    return _readonly(np.array(_RGB_TO_XYZ[name], dtype=np.float64))


@lru_cache(maxsize=None)
def white_XYZ(name):
    """XYZ of rgb <1,1,1> in colourspace ``name``.

    This is the white the colourspace's (published, rounded) matrix actually
    has, e.g. (0.9505, 1, 1.089) for sRGB; using it, rather than the white
    computed from the nominal chromaticity, keeps white -> white exact.
    """
    return _readonly(matrix_RGB_to_XYZ(name).sum(axis=1))


def xy_to_XYZ(xy):
    """XYZ with Y = 1 of the chromaticity ``xy`` (..., 2)."""
    x, y = np.moveaxis(np.asarray(xy, dtype=np.float64), -1, 0)
    Y_y = 1 / y
    return np.stack([x * Y_y, np.ones_like(x), (1 - (x + y)) * Y_y], axis=-1)


#: XYZ of CIE D50 (CIE 1931 2 degree observer, x 0.3457, y 0.3585), the ICC /
#: ISO 13655 print white.
D50_XYZ = _readonly(xy_to_XYZ([0.3457, 0.3585]))


def matrix_Bradford(source_white_XYZ, target_white_XYZ):
    """(3,3) Bradford (von Kries in the Bradford cone space) adaptation matrix.

    Rows are rescaled so that the source white maps onto the target white to
    the last bit of the row sums: the matrix is applied as ``M @ XYZ``.
    """
    source = np.asarray(source_white_XYZ, dtype=np.float64)
    target = np.asarray(target_white_XYZ, dtype=np.float64)
    if np.allclose(source, target, rtol=0, atol=1e-12):
        return np.eye(3)
    gains = (_BRADFORD @ target) / (_BRADFORD @ source)
    matrix = (np.linalg.inv(_BRADFORD) * gains) @ _BRADFORD  # inv(B) diag(gains) B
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


#: CIE 15:2004's constants of the CIELAB lightness function, as exact fractions.
_LAB_EPSILON = 216 / 24389
_LAB_KAPPA = 24389 / 27


def XYZ_to_Lab(XYZ, white_XYZ):
    """CIELAB (CIE 15:2004) of ``XYZ`` (..., 3) relative to the reference white ``white_XYZ``.

    Written out rather than ``colour.XYZ_to_Lab`` (the same formula, which
    tests check to 1e-11), because every gamut error takes two of these
    (docs/design.md, "Measured speed ratios").
    """
    ratio = np.asarray(XYZ, dtype=np.float64) / np.asarray(white_XYZ, dtype=np.float64)
    f = np.where(ratio > _LAB_EPSILON, np.cbrt(ratio), (_LAB_KAPPA * ratio + 16) / 116)
    Lab = np.empty_like(f)
    Lab[..., 0] = 116 * f[..., 1] - 16
    Lab[..., 1] = 500 * (f[..., 0] - f[..., 1])
    Lab[..., 2] = 200 * (f[..., 1] - f[..., 2])
    return Lab


def Lab_to_XYZ(Lab, white_XYZ):
    """XYZ of CIELAB ``Lab`` (..., 3) relative to the reference white ``white_XYZ``
    (CIE 15:2004, the inverse of ``XYZ_to_Lab``)."""
    Lab = np.asarray(Lab, dtype=np.float64)
    f_Y = (Lab[..., 0] + 16) / 116
    f = np.stack([Lab[..., 1] / 500 + f_Y, f_Y, f_Y - Lab[..., 2] / 200], axis=-1)
    ratio = np.where(f > 24 / 116, f ** 3, (f - 16 / 116) * (108 / 841))
    return ratio * np.asarray(white_XYZ, dtype=np.float64)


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
    sum formulas instead of four cosines), no ``np.select`` (docs/design.md,
    "Measured speed ratios").  The formula jumps where two hues differ by exactly 180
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
