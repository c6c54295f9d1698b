"""Output devices: a gamut in a linear colour space, and the map into it.

A device answers, for each colour, "is it in gamut, and what is the nearest
colour that is?". Scene colours are linear RGB in the scene's working space
(``// ddr: working-space NAME``, linear sRGB by default); scene white
rgb <1,1,1> maps to the device white (a monitor's white, a printer's paper),
with Bradford adaptation between the whites.

- Monitors (``srgb``, ``p3``, ``adobergb``, ``rec2020``, ``crt``;
  ``solver.devices.monitor``): the unit cube of the device's linear RGB;
  projection is clipping per component (Glassner et al., "Device-Directed
  Rendering", ACM TOG 14(1), 1995).
- ``printer`` (``solver.devices.printer``): coated offset print, FOGRA39
  (ISO 12647-2:2004), the convex hull of the 1,617 FOGRA39L patches in
  media-relative XYZ (ICC.1:2010, D50), with black point compensation on by
  default.

``Device`` is the protocol the solver and the command line use; ``DEVICES``
the registry of device factories, one ``register`` line per device at the end
of this module (docs/design.md, "Adding a device"). See docs/devices.md for the
measured facts of each gamut. ``list_devices`` needs neither colour-science nor
any hull; ``get`` builds a device once. Unknown names raise
``UnknownNameError``; non-finite colours raise ValueError.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Callable, NamedTuple, Protocol, runtime_checkable

import numpy as np

from ..colorimetry import COLOURSPACE_NAMES
from ..gamut import INSIDE_TOL, add_offset, as_points
from ..gamut import readonly as _readonly

if TYPE_CHECKING:
    from ..constraints import Halfspaces

#: Working spaces a scene may declare (linear RGB of these colourspaces).
WORKING_SPACES = tuple(COLOURSPACE_NAMES)


class UnknownNameError(ValueError, KeyError):
    """An unknown name in a registry: a device, working space, method or target
    (a ValueError; also a KeyError, since it is a failed lookup by name)."""

    def __str__(self):
        return str(self.args[0])


def check_name(name, known, what: str, listing: str = "known") -> None:
    """Raise ``UnknownNameError`` naming ``known`` if ``name`` is not one of them."""
    if name not in known:
        raise UnknownNameError(f"unknown {what} {name!r}; {listing}: {', '.join(known)}")


@runtime_checkable
class Device(Protocol):
    """What the solver and the command line use of a device.

    Attributes: ``name``, ``description`` (its line in ``list_devices``),
    ``kind`` ("monitor" | "printer" | ...), ``space`` (the device-linear
    space), ``white`` (device white in it).  Colours are float64 arrays
    (..., 3).
    """

    name: str
    description: str
    kind: str
    space: str
    white: np.ndarray

    def affine(self, working_space: str = "srgb") -> tuple[np.ndarray, np.ndarray]:
        """(M (3,3), b (3,)): device-linear x = rgb @ M.T + b for scene rgb."""

    def to_device(self, rgb, working_space: str = "srgb") -> np.ndarray:
        """Scene colours in linear ``working_space`` RGB -> device-linear."""

    def to_lab(self, x) -> np.ndarray:
        """CIELAB of device colours, the device white as reference white."""

    def delta_e(self, x, projected=None) -> np.ndarray:
        """CIEDE2000 (...) between each device colour and its projection."""

    def project(self, x) -> np.ndarray:
        """The nearest point of the gamut to each device colour."""

    def contains(self, x, tol: float = INSIDE_TOL) -> np.ndarray:
        """Boolean (...): is each device colour in the gamut, up to ``tol``?"""

    def halfspaces(self) -> Halfspaces | None:
        """The gamut as rows ``N x <= h`` (``solver.constraints.Halfspaces``), or
        None when it has no half-space form (methods that need one refuse it)."""

    def to_display_srgb(self, x) -> np.ndarray:
        """Linear sRGB of device colours, to show them on a screen."""


class DeviceEntry(NamedTuple):
    """A registered device: its one-line description and how to build it.

    ``factory(name, description, **options)`` returns the ``Device``;
    ``options`` names the keywords of ``get`` it takes (``"bpc"``).
    """

    description: str
    factory: Callable[..., Device]
    options: tuple[str, ...] = ()


#: name -> DeviceEntry, in registration order (the order of ``list_devices``).
DEVICES: dict[str, DeviceEntry] = {}

_BUILT: dict[tuple, Device] = {}


def register(name: str, description: str, factory: Callable[..., Device],
             options: tuple[str, ...] = ()) -> None:
    """Add a device to ``DEVICES`` (``get(name)`` builds it on first use)."""
    if name in DEVICES:
        raise ValueError(f"device {name!r} is registered already")
    DEVICES[name] = DeviceEntry(description, factory, tuple(options))


def unregister(name: str) -> None:
    """Remove a device from ``DEVICES`` and forget its built instances."""
    del DEVICES[name]
    for key in [key for key in _BUILT if key[0] == name]:
        del _BUILT[key]


def list_devices():
    """[(name, one-line description)] of every device, without building any."""
    return [(name, entry.description) for name, entry in DEVICES.items()]


def get(name, *, bpc=True):
    """The device called ``name`` (see ``list_devices``), built once.

    Parameters
    ----------
    name : str
        A registered device name: ``srgb``, ``p3``, ``adobergb``, ``rec2020``,
        ``crt`` or ``printer``.
    bpc : bool, optional
        Black point compensation (printers only; a monitor's black is already
        its darkest colour, so monitors ignore it).

    Returns
    -------
    Device
        The same object for the same arguments.

    Raises
    ------
    UnknownNameError
        For a name not in ``DEVICES`` (a ValueError and a KeyError).

    Examples
    --------
    >>> from solver.devices import get
    >>> srgb = get("srgb")
    >>> srgb.contains([[0.5, 0.5, 0.5], [1.2, 0.5, 0.0]]).tolist()
    [True, False]
    >>> srgb.project([1.2, 0.5, -0.1]).tolist()
    [1.0, 0.5, 0.0]
    >>> get("printr")
    Traceback (most recent call last):
    ...
    solver.devices.UnknownNameError: unknown device 'printr'; known devices: srgb, p3, adobergb, rec2020, crt, printer
    """
    check_name(name, DEVICES, "device", "known devices")
    entry = DEVICES[name]
    options = {"bpc": bool(bpc)} if "bpc" in entry.options else {}
    key = (name, *sorted(options.items()))
    if key not in _BUILT:
        _BUILT[key] = entry.factory(name, entry.description, **options)
    return _BUILT[key]


#: File endings that make a device name an ICC profile's path.
PROFILE_ENDINGS = (".icc", ".icm")


def is_profile_path(name: str) -> bool:
    """Whether a device name is an ICC profile's file (it ends .icc or .icm)."""
    return name.lower().endswith(PROFILE_ENDINGS)


def resolve(spec: str, *, bpc=True, working_space="srgb"):
    """The device a name, an ICC profile's path, or several of them joined by commas
    name (``"srgb,printer"``, ``"printer,press.icc"``).

    Several devices make one ``IntersectionDevice`` in the scene's
    ``working_space``: a picture inside it is inside every one of them.

    Raises
    ------
    UnknownNameError
        For an unknown device name.
    solver.devices.icc.IccProfileError
        For a profile that cannot be used (a ValueError).
    solver.devices.intersection.EmptyIntersectionError
        When the gamuts have no colours in common (a ValueError).
    """
    names = [name.strip() for name in spec.split(",")]
    if not all(names):
        raise UnknownNameError(f"empty device name in {spec!r}")
    members = []
    for name in names:
        if is_profile_path(name):
            members.append(from_icc(name, bpc=bpc))
        else:
            members.append(get(name, bpc=bpc))
    if len(members) == 1:
        return members[0]
    from .intersection import IntersectionDevice
    return IntersectionDevice(members, working_space)


def from_icc(path, intent="relative", bpc=True):
    """The device an ICC output or display profile describes (``solver.devices.icc``)."""
    from .icc import from_icc as build
    return build(path, intent=intent, bpc=bpc)


def check_working_space(working_space):
    check_name(working_space, WORKING_SPACES, "working space")


class BaseDevice:
    """Common behaviour of ddrc's devices; subclasses supply the gamut and the
    colorimetry (``project``, ``contains``, ``to_lab``, ``halfspaces``,
    ``to_display_srgb`` and ``_build_affine``)."""

    kind = None

    def __init__(self, name, description, space, white):
        self.name = name
        self.description = description
        self.space = space
        self.white = _readonly(white)
        self._affine_cache = {}

    def __repr__(self):
        return f"<{type(self).__name__} {self.name}: {self.space}>"

    def affine(self, working_space="srgb"):
        """(M (3,3), b (3,)): device-linear x = rgb @ M.T + b for scene rgb."""
        check_working_space(working_space)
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
        from .. import colorimetry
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


class PolytopeDevice(BaseDevice):
    """A device whose gamut is a ``ConvexPolytope`` in its space, ``self.polytope``."""

    _halfspaces = None

    def project(self, x):
        """Exact Euclidean nearest point of the gamut polytope, in the device space."""
        return self.polytope.project(x)

    def contains(self, x, tol=INSIDE_TOL):
        return self.polytope.contains(x, tol)

    def halfspaces(self):
        """The polytope's facets ``n_f . x <= h_f`` (unit outward normals)."""
        if self._halfspaces is None:
            from ..constraints import Halfspaces
            self._halfspaces = Halfspaces(self.polytope.normals, self.polytope.offsets)
        return self._halfspaces


# -- the registry: one line per device, in the order of ``list_devices`` ----------
from . import monitor, printer  # noqa: E402  (they subclass BaseDevice)
from .monitor import Monitor  # noqa: E402,F401
from .printer import PRINTER_DATA, Printer  # noqa: E402,F401

register("srgb", "sRGB monitor (IEC 61966-2-1, D65): linear RGB unit cube", monitor.Monitor)
register("p3", "Display P3 monitor (DCI-P3 primaries, D65): linear RGB unit cube", monitor.Monitor)
register("adobergb", "Adobe RGB (1998) monitor (D65): linear RGB unit cube", monitor.Monitor)
register("rec2020", "ITU-R BT.2020 wide-gamut display (D65): linear RGB unit cube", monitor.Monitor)
register("crt", "CRT monitor, SMPTE C phosphors (SMPTE RP 145, D65): linear RGB unit cube",
         monitor.Monitor)
register("printer", "coated offset print, FOGRA39 / ISO 12647-2 (1,617-patch hull, "
         "media-relative XYZ D50, black point compensation)", printer.build, options=("bpc",))
