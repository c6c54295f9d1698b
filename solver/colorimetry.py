"""Colorimetry for ddrc's devices: RGB colourspaces, Bradford adaptation, CIELAB
and CIEDE2000, as thin vectorised wrappers over colour-science.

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


def XYZ_to_Lab(XYZ, white_XYZ):
    """CIELAB (CIE 15:2004) of ``XYZ`` (..., 3) relative to the reference white ``white_XYZ``."""
    return colour.XYZ_to_Lab(np.asarray(XYZ, dtype=np.float64), _white_xyY(white_XYZ))


def Lab_to_XYZ(Lab, white_XYZ):
    """XYZ of CIELAB ``Lab`` (..., 3) relative to the reference white ``white_XYZ``."""
    return colour.Lab_to_XYZ(np.asarray(Lab, dtype=np.float64), _white_xyY(white_XYZ))


def delta_E_2000(Lab_1, Lab_2):
    """CIEDE2000 colour difference (..., ) between two CIELAB arrays (..., 3).

    Raises ValueError for NaN or infinite input: a colour difference of an
    undefined colour has no meaning, and silently returning NaN would poison
    the solver's maxima and means.
    """
    Lab_1 = np.asarray(Lab_1, dtype=np.float64)
    Lab_2 = np.asarray(Lab_2, dtype=np.float64)
    if not (np.isfinite(Lab_1).all() and np.isfinite(Lab_2).all()):
        raise ValueError("CIEDE2000 of a non-finite (NaN or infinite) colour")
    return colour.difference.delta_E_CIE2000(Lab_1, Lab_2)


def bound_magnitude(x):
    """Clamp linear colours (XYZ or RGB) to +-MAGNITUDE_BOUND before colour differences.

    CIEDE2000 raises chroma to the 7th power; beyond ~1e126 that overflows to
    inf/inf = NaN. Colours that far out are tens of thousands of units away
    from any gamut, so clamping changes no decision and keeps results finite.
    """
    return np.clip(x, -MAGNITUDE_BOUND, MAGNITUDE_BOUND)
