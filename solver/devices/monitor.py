"""Monitors: an additive RGB display, the unit cube of its linear RGB.

Projection is clipping per component (Glassner et al., "Device-Directed
Rendering", ACM TOG 14(1), 1995); the colorimetry is ``solver.colorimetry``'s
colourspace of the same name.
"""
import numpy as np

from ..gamut import INSIDE_TOL, as_points
from ..gamut import readonly as _readonly
from . import BaseDevice


class Monitor(BaseDevice):
    """An additive RGB display: the unit cube of its linear RGB.

    ``name`` is one of ``solver.colorimetry.COLOURSPACE_NAMES``.
    """

    kind = "monitor"

    def __init__(self, name, description):
        from .. import colorimetry
        label = colorimetry.colourspace_label(name)
        super().__init__(name, description, f"linear {label} RGB", np.ones(3))
        self._RGB_to_XYZ = colorimetry.matrix_RGB_to_XYZ(name)
        self._white_XYZ = colorimetry.white_XYZ(name)
        self._to_display_srgb = _readonly(colorimetry.matrix_RGB_to_RGB(name, "srgb"))
        self._halfspaces = None

    def _build_affine(self, working_space):
        from .. import colorimetry
        return colorimetry.matrix_RGB_to_RGB(working_space, self.name), np.zeros(3)

    def project(self, x):
        """Nearest point of the unit cube: clipping each component to [0, 1]."""
        return np.clip(as_points(x, "device colours"), 0.0, 1.0)

    def contains(self, x, tol=INSIDE_TOL):
        x = as_points(x, "device colours")
        return ((x >= -tol) & (x <= 1.0 + tol)).all(axis=-1)

    def halfspaces(self):
        """The unit cube's six faces ``x_i <= 1``, ``-x_i <= 0``."""
        if self._halfspaces is None:
            from ..constraints import Halfspaces
            eye = np.eye(3)
            self._halfspaces = Halfspaces(np.vstack([eye, -eye]),
                                          np.concatenate([np.ones(3), np.zeros(3)]),
                                          unit_cube=True)
        return self._halfspaces

    def to_lab(self, x):
        """CIELAB of device RGB, with the monitor's white as reference white."""
        from .. import colorimetry
        XYZ = as_points(x, "device colours") @ self._RGB_to_XYZ.T
        return colorimetry.XYZ_to_Lab(XYZ, self._white_XYZ)

    def to_display_srgb(self, x):
        """Linear sRGB of device RGB (Bradford-adapted to the sRGB white)."""
        return as_points(x, "device colours") @ self._to_display_srgb.T
