"""Printers: a print process, the convex hull of its measured colours.

``printer`` is coated offset print, FOGRA39 (ISO 12647-2:2004): the 1,617
patches of the whole FOGRA39L characterisation in media-relative XYZ
(ICC.1:2010, D50), with black point compensation on by default.  See
docs/devices.md for the measured facts, and for why the boundary is the
convex hull.
"""
from functools import lru_cache
from importlib import resources

import numpy as np

from ..gamut import as_points
from ..gamut import readonly as _readonly
from . import PolytopeDevice

#: The printer's characterisation data (see solver/data/PROVENANCE.md).
PRINTER_DATA = "fogra39l_1617.ti3"


class Printer(PolytopeDevice):
    """A print process: the convex hull of its measured colours in media-relative XYZ.

    ``patches_cmyk`` (N, 4) in percent and ``patches_XYZ`` (N, 3) media-relative
    XYZ (D50) hold the characterisation data; ``polytope`` the gamut;
    ``black_point`` = t_bk, the darkest neutral t_bk * white inside the gamut;
    ``bpc`` whether scene black maps to it.
    """

    kind = "printer"

    def __init__(self, name, description, cmyk, XYZ, polytope, *, bpc):
        from .. import colorimetry
        super().__init__(name, description, "media-relative XYZ (D50)", colorimetry.D50_XYZ)
        self.patches_cmyk = _readonly(cmyk)
        self.patches_XYZ = _readonly(XYZ)
        paper = np.flatnonzero((cmyk == 0).all(axis=1))
        self.paper_patch = int(paper[0]) if len(paper) else None
        self.polytope = polytope
        self.black_point = self.polytope.ray_interval(self.white)[0]
        self.bpc = bpc
        self.profile_path = None  # an ICC profile's file (solver.devices.icc)
        self._to_display_srgb = _readonly(
            np.linalg.inv(colorimetry.matrix_RGB_to_XYZ("srgb"))
            @ colorimetry.matrix_Bradford(self.white, colorimetry.white_XYZ("srgb")))

    def _build_affine(self, working_space):
        """Working rgb -> XYZ (its white) -> Bradford to D50 (= paper), then
        black point compensation x' = t_bk W + (1 - t_bk) x."""
        from .. import colorimetry
        matrix = (colorimetry.matrix_Bradford(colorimetry.white_XYZ(working_space), self.white)
                  @ colorimetry.matrix_RGB_to_XYZ(working_space))
        matrix *= (self.white / matrix.sum(axis=1))[:, None]  # white -> paper exactly
        t = self.black_point if self.bpc else 0.0
        return (1.0 - t) * matrix, t * self.white

    def to_lab(self, x):
        """CIELAB of media-relative XYZ with the D50 white (= paper) as reference."""
        from .. import colorimetry
        return colorimetry.XYZ_to_Lab(as_points(x, "device colours"), self.white)

    def to_display_srgb(self, x):
        """Linear sRGB of media-relative XYZ (Bradford D50 -> sRGB white): a soft proof."""
        return as_points(x, "device colours") @ self._to_display_srgb.T


def build(name, description, *, bpc):
    """The FOGRA39 printer, with or without black point compensation (one hull for both)."""
    return Printer(name, description, *_printer_gamut(), bpc=bpc)


@lru_cache(maxsize=None)
def _printer_gamut():
    """(CMYK %, media-relative XYZ, hull) of the FOGRA39L characterisation.

    The gamut is built from the CIELAB columns (D50, absolute), the data set's
    defining values (its XYZ columns are computed from them and rounded);
    media-relative colorimetry (ICC.1:2010) scales XYZ per component so that
    the paper (CMYK 0 0 0 0) becomes the D50 white.
    """
    from .. import colorimetry
    from ..cgats import read_cgats
    from ..gamut import ConvexPolytope
    text = resources.files("solver.data").joinpath(PRINTER_DATA).read_text(encoding="ascii")
    table = read_cgats(text)[0]
    cmyk = table.columns(["CMYK_C", "CMYK_M", "CMYK_Y", "CMYK_K"])
    Lab = table.columns(["LAB_L", "LAB_A", "LAB_B"])
    paper = np.flatnonzero((cmyk == 0).all(axis=1))
    # the IT8.7/4 chart repeats some patches, the paper among them
    if paper.size == 0 or np.ptp(Lab[paper], axis=0).max() > 0:
        raise ValueError(f"{PRINTER_DATA}: expected one paper colour (CMYK 0 0 0 0)")
    absolute_XYZ = colorimetry.Lab_to_XYZ(Lab, colorimetry.D50_XYZ)
    XYZ = absolute_XYZ * (colorimetry.D50_XYZ / absolute_XYZ[paper[0]])
    XYZ[paper] = colorimetry.D50_XYZ  # exact, not merely to rounding
    return cmyk, XYZ, ConvexPolytope(XYZ)
