"""An independent FOGRA39 printer, to check ddrc's ``printer`` against: the .ti3
data read line by line, CIELAB -> XYZ, sRGB -> XYZ (Bradford to D50) and CIEDE2000
by colour-science, the gamut as Qhull's own facet equations (scipy's ConvexHull),
and the nearest in-gamut colour by NNLS over the hull's vertices.  Nothing here
uses solver.cgats, solver.colorimetry or solver.gamut."""
from functools import cached_property
from importlib import resources

import colour
import numpy as np
from scipy.optimize import nnls
from scipy.spatial import ConvexHull

D50_xy = colour.CCS_ILLUMINANTS["CIE 1931 2 Degree Standard Observer"]["D50"]
D50_XYZ = colour.xy_to_XYZ(D50_xy)

#: Slack (media-relative XYZ, white Y 1) under which a colour counts as inside.
INSIDE = 1e-9


def read_ti3(name="fogra39l_1617.ti3"):
    """(CMYK %, CIELAB) columns of the data set, from its CGATS text."""
    lines = resources.files("solver.data").joinpath(name).read_text(encoding="ascii").splitlines()
    fields = lines[lines.index("BEGIN_DATA_FORMAT") + 1].split()
    rows = np.array([line.split() for line in lines[lines.index("BEGIN_DATA") + 1:
                                                    lines.index("END_DATA")]], dtype=float)
    column = dict(zip(fields, rows.T))
    return (np.column_stack([column[f"CMYK_{c}"] for c in "CMYK"]),
            np.column_stack([column[f"LAB_{c}"] for c in "LAB"]))


class IndependentPrinter:
    """The FOGRA39L patches' gamut in media-relative XYZ (paper -> D50)."""

    def __init__(self, bpc=True):
        self.cmyk, self.Lab = read_ti3()
        absolute = colour.Lab_to_XYZ(self.Lab, D50_xy)
        self.paper = np.flatnonzero((self.cmyk == 0).all(axis=1))
        self.patches = absolute * (D50_XYZ / absolute[self.paper[0]])
        self.hull = ConvexHull(self.patches)
        self.bpc = bpc

    @cached_property
    def black_point(self):
        """The smallest t with t * white inside: every facet n . (t W) + d <= 0."""
        normals, offsets = self.hull.equations[:, :3], self.hull.equations[:, 3]
        rate = normals @ D50_XYZ
        return float(np.max(-offsets[rate < 0] / rate[rate < 0]))

    def to_printer(self, rgb):
        """Linear sRGB -> media-relative XYZ: sRGB's XYZ, Bradford to D50, white onto
        the paper exactly, then black point compensation."""
        def XYZ(values):
            return colour.RGB_to_XYZ(values, "sRGB", illuminant=D50_xy,
                                     chromatic_adaptation_transform="Bradford")
        x = XYZ(rgb) * (D50_XYZ / XYZ(np.ones(3)))
        t = self.black_point if self.bpc else 0.0
        return t * D50_XYZ + (1.0 - t) * x

    def slack(self, x):
        """The largest facet slack of each colour: > INSIDE outside."""
        return (np.asarray(x) @ self.hull.equations[:, :3].T + self.hull.equations[:, 3]).max(axis=-1)

    def nearest(self, x):
        """The nearest point of the hull to each colour (NNLS over convex weights)."""
        vertices = self.patches[self.hull.vertices]
        weight = 1e5
        system = np.vstack([vertices.T, np.full(len(vertices), weight)])
        return np.array([vertices.T @ nnls(system, np.r_[xi, weight], maxiter=5000)[0]
                         for xi in np.atleast_2d(x)])

    def delta_e(self, x):
        """CIEDE2000 from each colour to the hull (0 inside), colour-science's formula."""
        x = np.atleast_2d(x)
        distance = np.zeros(len(x))
        outside = np.flatnonzero(self.slack(x) > INSIDE)
        if outside.size:
            distance[outside] = colour.delta_E(
                colour.XYZ_to_Lab(x[outside], D50_xy),
                colour.XYZ_to_Lab(self.nearest(x[outside]), D50_xy), method="CIE 2000")
        return distance
