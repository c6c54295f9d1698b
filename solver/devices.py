"""Output devices: a gamut in a linear colour space, and the map into it.

A device answers, for each colour, "is it in gamut, and what is the nearest
colour that is?". Scene colours are linear RGB in the scene's working space
(``// ddr: working-space NAME``, linear sRGB by default); scene white
rgb <1,1,1> maps to the device white (a monitor's white, a printer's paper),
with Bradford adaptation between the whites.

- Monitors (``srgb``, ``p3``, ``adobergb``, ``rec2020``, ``crt``): the unit
  cube of the device's linear RGB; projection is clipping per component
  (Glassner et al., "Device-Directed Rendering", ACM TOG 14(1), 1995).
- ``printer``: coated offset print, FOGRA39 (ISO 12647-2:2004), the convex hull
  of the 72 Media Wedge V3 patches in media-relative XYZ (ICC.1:2010, D50),
  with black point compensation on by default.

See docs/devices.md for the measured facts of each gamut. ``list_devices``
needs neither colour-science nor any hull; ``get`` builds a device once.
Unknown names raise ``UnknownNameError``; non-finite colours raise ValueError.
"""
from functools import lru_cache
from importlib import resources

import numpy as np

from .gamut import add_offset, as_points
from .gamut import readonly as _readonly

#: Working spaces a scene may declare (linear RGB of these colourspaces).
WORKING_SPACES = ("srgb", "p3", "adobergb", "rec2020", "crt")

_DESCRIPTIONS = {
    "srgb": "sRGB monitor (IEC 61966-2-1, D65): linear RGB unit cube",
    "p3": "Display P3 monitor (DCI-P3 primaries, D65): linear RGB unit cube",
    "adobergb": "Adobe RGB (1998) monitor (D65): linear RGB unit cube",
    "rec2020": "ITU-R BT.2020 wide-gamut display (D65): linear RGB unit cube",
    "crt": "CRT monitor, SMPTE C phosphors (SMPTE RP 145, D65): linear RGB unit cube",
    "printer": "coated offset print, FOGRA39 / ISO 12647-2 (72-patch hull, "
               "media-relative XYZ D50, black point compensation)",
}

#: The printer's characterisation data (see solver/data/PROVENANCE.md).
PRINTER_DATA = "fogra39_media_wedge_v3.csv"


class UnknownNameError(ValueError, KeyError):
    """An unknown device or working-space name (a ValueError; also a KeyError,
    since it is a failed lookup by name)."""

    def __str__(self):
        return str(self.args[0])


def list_devices():
    """[(name, one-line description)] of every device, without building any."""
    return list(_DESCRIPTIONS.items())


def get(name, *, bpc=True):
    """The device called ``name`` (see ``list_devices``).

    ``bpc``: black point compensation (printers only; a monitor's black is
    already its darkest colour, so monitors ignore it).
    """
    if name not in _DESCRIPTIONS:
        raise UnknownNameError(f"unknown device {name!r}; "
                               f"known devices: {', '.join(_DESCRIPTIONS)}")
    if name == "printer":
        return _printer(bool(bpc))
    return _monitor(name)


def _check_working_space(working_space):
    if working_space not in WORKING_SPACES:
        raise UnknownNameError(f"unknown working space {working_space!r}; "
                               f"known: {', '.join(WORKING_SPACES)}")


class Device:
    """Common behaviour; subclasses supply the gamut and the colorimetry.

    Attributes: ``name``, ``description``, ``kind`` ("monitor" | "printer"),
    ``space`` (the device-linear space), ``white`` (device white in it).
    """

    kind = None

    def __init__(self, name, space, white):
        self.name = name
        self.description = _DESCRIPTIONS[name]
        self.space = space
        self.white = _readonly(white)
        self._affine_cache = {}

    def __repr__(self):
        return f"<{type(self).__name__} {self.name}: {self.space}>"

    def affine(self, working_space="srgb"):
        """(M (3,3), b (3,)): device-linear x = rgb @ M.T + b for scene rgb."""
        _check_working_space(working_space)
        if working_space not in self._affine_cache:
            matrix, offset = self._build_affine(working_space)
            self._affine_cache[working_space] = (_readonly(matrix), _readonly(offset))
        return self._affine_cache[working_space]

    def to_device(self, rgb, working_space="srgb"):
        """Scene colours (..., 3) in linear ``working_space`` RGB -> device-linear."""
        matrix, offset = self.affine(working_space)
        return add_offset(as_points(rgb, "scene colours") @ matrix.T, offset)

    def delta_e(self, x, projected=None):
        """CIEDE2000 (...) between each device colour and its projection.

        ``projected``: ``project(x)`` if already computed. In-gamut colours
        get exactly 0 without any colour work. Raises ValueError for NaN/inf.
        """
        from . import colorimetry
        x = as_points(x, "device colours")
        target = self.project(x) if projected is None else as_points(projected)
        moved = np.any(target != x, axis=-1)
        result = np.zeros(x.shape[:-1])
        if moved.any():
            # np.compress: a boolean mask on (n, 3) rows is slower (renderer/vectors.py)
            flat = moved.ravel()
            colours, projections = (np.compress(flat, a.reshape(-1, 3), axis=0) for a in (x, target))
            result[moved] = colorimetry.delta_E_2000(
                self.to_lab(colorimetry.bound_magnitude(colours)), self.to_lab(projections))
        return result


class Monitor(Device):
    """An additive RGB display: the unit cube of its linear RGB."""

    kind = "monitor"

    def __init__(self, name):
        from . import colorimetry
        label = colorimetry.colourspace_label(name)
        super().__init__(name, f"linear {label} RGB", np.ones(3))
        self._RGB_to_XYZ = colorimetry.matrix_RGB_to_XYZ(name)
        self._white_XYZ = colorimetry.white_XYZ(name)
        self._to_display_srgb = _readonly(colorimetry.matrix_RGB_to_RGB(name, "srgb"))

    def _build_affine(self, working_space):
        from . import colorimetry
        return colorimetry.matrix_RGB_to_RGB(working_space, self.name), np.zeros(3)

    def project(self, x):
        """Nearest point of the unit cube: clipping each component to [0, 1]."""
        return np.clip(as_points(x, "device colours"), 0.0, 1.0)

    def contains(self, x, tol=1e-9):
        x = as_points(x, "device colours")
        return ((x >= -tol) & (x <= 1.0 + tol)).all(axis=-1)

    def to_lab(self, x):
        """CIELAB of device RGB, with the monitor's white as reference white."""
        from . import colorimetry
        XYZ = as_points(x, "device colours") @ self._RGB_to_XYZ.T
        return colorimetry.XYZ_to_Lab(XYZ, self._white_XYZ)

    def to_display_srgb(self, x):
        """Linear sRGB of device RGB (Bradford-adapted to the sRGB white)."""
        return as_points(x, "device colours") @ self._to_display_srgb.T


class Printer(Device):
    """A print process: the convex hull of its measured colours in media-relative XYZ.

    ``patches_cmyk`` (N, 4) in percent and ``patches_XYZ`` (N, 3) media-relative
    XYZ (D50) hold the characterisation data; ``polytope`` the gamut;
    ``black_point`` = t_bk, the darkest neutral t_bk * white inside the gamut;
    ``bpc`` whether scene black maps to it.
    """

    kind = "printer"

    def __init__(self, name, cmyk, XYZ, polytope, *, bpc):
        from . import colorimetry
        super().__init__(name, "media-relative XYZ (D50)", colorimetry.D50_XYZ)
        self.patches_cmyk = _readonly(cmyk)
        self.patches_XYZ = _readonly(XYZ)
        self.paper_patch = int(np.flatnonzero((cmyk == 0).all(axis=1))[0])
        self.polytope = polytope
        self.black_point = self.polytope.ray_interval(self.white)[0]
        self.bpc = bpc
        self._to_display_srgb = _readonly(
            np.linalg.inv(colorimetry.matrix_RGB_to_XYZ("srgb"))
            @ colorimetry.matrix_Bradford(self.white, colorimetry.white_XYZ("srgb")))

    def _build_affine(self, working_space):
        """Working rgb -> XYZ (its white) -> Bradford to D50 (= paper), then
        black point compensation x' = t_bk W + (1 - t_bk) x."""
        from . import colorimetry
        matrix = (colorimetry.matrix_Bradford(colorimetry.white_XYZ(working_space), self.white)
                  @ colorimetry.matrix_RGB_to_XYZ(working_space))
        matrix *= (self.white / matrix.sum(axis=1))[:, None]  # white -> paper exactly
        t = self.black_point if self.bpc else 0.0
        return (1.0 - t) * matrix, t * self.white

    def project(self, x):
        """Exact nearest point of the gamut polytope (Euclidean, media-relative XYZ)."""
        return self.polytope.project(x)

    def contains(self, x, tol=1e-9):
        return self.polytope.contains(x, tol)

    def to_lab(self, x):
        """CIELAB of media-relative XYZ with the D50 white (= paper) as reference."""
        from . import colorimetry
        return colorimetry.XYZ_to_Lab(as_points(x, "device colours"), self.white)

    def to_display_srgb(self, x):
        """Linear sRGB of media-relative XYZ (Bradford D50 -> sRGB white): a soft proof."""
        return as_points(x, "device colours") @ self._to_display_srgb.T


@lru_cache(maxsize=None)
def _monitor(name):
    return Monitor(name)


@lru_cache(maxsize=None)
def _printer(bpc):
    return Printer("printer", *_printer_gamut(), bpc=bpc)


@lru_cache(maxsize=None)
def _printer_gamut():
    """(CMYK %, media-relative XYZ, hull) of the FOGRA39 Media Wedge V3 patches.

    The data are CIELAB D50, absolute; media-relative colorimetry (ICC.1:2010)
    scales XYZ per component so that the paper (CMYK 0 0 0 0) becomes the D50 white.
    """
    from . import colorimetry
    from .gamut import ConvexPolytope
    text = resources.files("solver.data").joinpath(PRINTER_DATA).read_text()
    table = np.loadtxt(text.splitlines(), delimiter=",", skiprows=1)
    cmyk, Lab = table[:, 1:5], table[:, 5:8]
    paper = np.flatnonzero((cmyk == 0).all(axis=1))
    if paper.size != 1:
        raise ValueError(f"{PRINTER_DATA}: expected exactly one paper patch (CMYK 0 0 0 0)")
    absolute_XYZ = colorimetry.Lab_to_XYZ(Lab, colorimetry.D50_XYZ)
    XYZ = absolute_XYZ * (colorimetry.D50_XYZ / absolute_XYZ[paper[0]])
    XYZ[paper[0]] = colorimetry.D50_XYZ  # exact, not merely to rounding
    return cmyk, XYZ, ConvexPolytope(XYZ)
