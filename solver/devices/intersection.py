"""Several devices at once: the colours every one of them can show.

``IntersectionDevice(members, working_space)`` is the device whose gamut is
the intersection of its members' gamuts.  The members' spaces differ (linear
RGB of a monitor, media-relative XYZ of a printer), but each maps scene
colours affinely, ``x_d = A_d y + c_d`` (``member.affine(working_space)``),
so each gamut ``N_d x <= h_d`` pulled back into the scene's linear rgb is the
polytope ``(N_d A_d) y <= h_d - N_d c_d``.  The intersection device lives in
the scene's working space: its half-spaces are all the members' pulled-back
ones, and its polytope (for the exact projection) is the hull of their
intersection's vertices.  docs/design.md ("Several devices") says why.

Its gamut error is each member's own: ``delta_e`` is the largest of the
members' ``delta_e`` (CIEDE2000 to that member's gamut, in that member's
colorimetry), and ``member_errors`` gives them apart.  Its CIELAB, with which
the solver measures the picture's change, is the first member's.
"""
from __future__ import annotations

import numpy as np

from ..gamut import as_points
from ..gamut import readonly as _readonly
from . import PolytopeDevice


class EmptyIntersectionError(ValueError):
    """The devices' gamuts have no solid in common."""


class IntersectionDevice(PolytopeDevice):
    """The gamut every member can show, in the scene's linear ``working_space`` rgb.

    Parameters
    ----------
    members : sequence of Device
        Two or more devices with half-spaces (``device.halfspaces()``).
    working_space : str
        The scene's working space: this device's space.
    """

    kind = "intersection"

    def __init__(self, members, working_space: str = "srgb"):
        from .. import colorimetry
        from ..gamut import ConvexPolytope
        self.members = tuple(members)
        if len(self.members) < 2:
            raise ValueError("an intersection needs two or more devices")
        name = ",".join(member.name for member in self.members)
        label = colorimetry.colourspace_label(working_space)
        super().__init__(name, "the colours that " + " and ".join(
            member.name for member in self.members) + " can all show",
            f"scene linear {label} RGB", np.ones(3))
        self.working_space = working_space
        normals, offsets = self.pulled_back_halfspaces()
        vertices = _intersection_vertices(normals, offsets, name)
        self.polytope = ConvexPolytope(vertices)
        self._to_display_srgb = _readonly(colorimetry.matrix_RGB_to_RGB(working_space, "srgb"))

    def pulled_back_halfspaces(self) -> tuple[np.ndarray, np.ndarray]:
        """(normals (F, 3) unit, offsets (F,)): every member's facets in scene rgb."""
        normals, offsets = [], []
        for member in self.members:
            gamut = member.halfspaces()
            if gamut is None:
                raise ValueError(f"device {member.name!r} has no half-spaces to intersect")
            matrix, offset = member.affine(self.working_space)
            pulled = gamut.normals @ matrix
            length = np.linalg.norm(pulled, axis=1)
            normals.append(pulled / length[:, None])
            offsets.append((gamut.offsets - gamut.normals @ offset) / length)
        return np.vstack(normals), np.concatenate(offsets)

    def _build_affine(self, working_space):
        from .. import colorimetry
        if working_space == self.working_space:
            return np.eye(3), np.zeros(3)
        return colorimetry.matrix_RGB_to_RGB(working_space, self.working_space), np.zeros(3)

    def member_colours(self, member, x) -> np.ndarray:
        """Colours ``x`` of this device (scene rgb) in ``member``'s space."""
        return member.to_device(as_points(x, "device colours"), self.working_space)

    def member_errors(self, x) -> dict[str, np.ndarray]:
        """{member name: CIEDE2000 of each colour to that member's gamut}."""
        return {member.name: member.delta_e(self.member_colours(member, x))
                for member in self.members}

    def delta_e(self, x, projected=None):
        """The largest member gamut error of each colour (``projected`` is not needed:
        each member measures to its own gamut)."""
        x = as_points(x, "device colours")
        return np.max(np.stack(list(self.member_errors(x).values())), axis=0)

    def to_lab(self, x):
        """CIELAB as the first member shows the colours (the picture change's measure)."""
        first = self.members[0]
        return first.to_lab(self.member_colours(first, x))

    def to_display_srgb(self, x):
        """Linear sRGB of scene colours."""
        return as_points(x, "device colours") @ self._to_display_srgb.T


def _intersection_vertices(normals, offsets, name) -> np.ndarray:
    """The vertices of ``{y : normals y <= offsets}``; EmptyIntersectionError when it
    holds no ball (the gamuts share no solid)."""
    from scipy.optimize import linprog
    from scipy.spatial import HalfspaceIntersection
    # Chebyshev centre: the deepest point, max r with n_f y + r <= h_f (unit normals)
    system = np.column_stack([normals, np.ones(len(normals))])
    found = linprog([0, 0, 0, -1], A_ub=system, b_ub=offsets,
                    bounds=[(None, None)] * 3 + [(0, None)], method="highs")
    if not found.success or found.x[3] <= 1e-9:
        raise EmptyIntersectionError(f"the gamuts of {name} have no colours in common")
    halfspaces = np.column_stack([normals, -offsets])
    return HalfspaceIntersection(halfspaces, found.x[:3]).intersections
