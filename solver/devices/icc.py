"""Devices from ICC profiles: ``from_icc(path)``, what ``--device PATH.icc`` names.

An output (CMYK, RGB or grey printer) or display profile gives a gamut in the
profile connection space: device values -> PCS XYZ (D50) through the
profile's AToB (or matrix/TRC) transform, relative colorimetric, computed by
LittleCMS in doubles (``solver.devices.lcms``).  The device values sampled are
the surface of the device cube (a grid on every face where one channel is at
0 or its maximum), whose image bounds the gamut; the gamut is the convex hull
of their PCS colours.  The grid is refined until a finer one moves the
boundary by less than ``BOUNDARY_DE`` ΔE00.  A grey profile's gamut is its
neutral axis, given the thickness of ``GREY_HALF_WIDTH`` so that it is a solid.

The device is a ``Printer`` (media-relative XYZ, the paper or display white
at D50): scene colours map to it the same way, with black point compensation
scaling scene black to the profile's black point as LittleCMS detects it.
Samples are cached per profile file in ``cache_dir()``, keyed by the file's
SHA-256 and the intent, as ``.npz`` read with ``allow_pickle=False``.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np

from . import lcms
from .printer import Printer

#: A finer grid must move the boundary by less than this (ΔE00) for a grid to be kept.
BOUNDARY_DE = 0.1

#: The gamut is the sampled hull simplified (``solver.gamut.simplify_inside``) to a
#: hull inside it that no sampled vertex is farther than this from (ΔE00): fewer
#: facets, so a faster projection, and a gamut that errs only inwards.
SIMPLIFY_DE = 0.1

#: Grid steps per channel tried in turn on the faces of the device cube.
GRID_STEPS = (9, 17, 33, 65)

#: Half-width (media-relative XYZ, white Y 1) of the prism a grey gamut becomes.
GREY_HALF_WIDTH = 2e-4

#: Profile classes that describe a device a picture can be shown or printed on.
DEVICE_CLASSES = {"prtr": "output", "mntr": "display"}

#: Colour spaces of those devices, as LittleCMS names them, and their channels' maximum.
SPACES = {"CMYK": ("CMYK", 100.0), "RGB ": ("RGB", 1.0), "GRAY": ("GRAY", 1.0)}

CHANNELS = {"CMYK": 4, "RGB": 3, "GRAY": 1}

#: Bump when the cached samples change meaning.
CACHE_VERSION = 3


class IccProfileError(ValueError):
    """A file that is not a usable ICC device profile (the message says why)."""


def cache_dir() -> Path:
    """Where sampled gamuts are kept: ``$DDRC_CACHE_DIR``, else the user's cache
    folder (``$XDG_CACHE_HOME`` or ``~/.cache``) / ddrc / icc."""
    if os.environ.get("DDRC_CACHE_DIR"):
        return Path(os.environ["DDRC_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "ddrc" / "icc"


def read_profile(path) -> tuple[bytes, object]:
    """(bytes, Pillow ImageCmsProfile) of an ICC device profile; IccProfileError for a
    missing, unreadable, truncated or non-profile file, or a profile of another class."""
    from PIL import ImageCms
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise IccProfileError(f"cannot read ICC profile '{path}': {error.strerror}") from None
    if len(data) < 132 or data[36:40] != b"acsp":
        raise IccProfileError(f"'{path}' is not an ICC profile (no 'acsp' signature in its header)")
    declared = int.from_bytes(data[0:4], "big")
    if declared > len(data):
        raise IccProfileError(f"ICC profile '{path}' is truncated: its header says "
                              f"{declared} bytes, the file has {len(data)}")
    try:
        profile = ImageCms.ImageCmsProfile(ImageCms.core.profile_frombytes(data))
    except (OSError, ImageCms.PyCMSError, ValueError) as error:
        raise IccProfileError(f"LittleCMS cannot read ICC profile '{path}': {error}") from None
    device_class = profile.profile.device_class
    if device_class not in DEVICE_CLASSES:
        raise IccProfileError(
            f"ICC profile '{path}' is of class '{device_class}', not an output ('prtr') or "
            f"display ('mntr') profile: it describes no device to fit a picture to")
    if profile.profile.xcolor_space not in SPACES:
        raise IccProfileError(f"ICC profile '{path}' has colour space "
                              f"'{profile.profile.xcolor_space.strip()}'; ddrc takes CMYK, RGB "
                              f"or grey devices")
    return data, profile


def from_icc(path, intent: str = "relative", bpc: bool = True) -> Printer:
    """The device an ICC output or display profile describes.

    Parameters
    ----------
    path : str or Path
        The ``.icc``/``.icm`` file.
    intent : str, optional
        "relative" (relative colorimetric), the one intent whose gamut is the
        device's own in media-relative XYZ.
    bpc : bool, optional
        Black point compensation: scene black maps to the profile's black point.

    Returns
    -------
    Printer
        ``kind`` "printer" for an output profile and "display" for a display
        one; ``name`` the file's name; ``profile_path`` and ``profile_space``
        ("CMYK", "RGB", "GRAY") say where it came from.

    Raises
    ------
    IccProfileError
        For a bad, truncated or non-profile file, or a profile of another class
        (a ValueError).
    """
    if intent != "relative":
        raise IccProfileError(f"unknown intent {intent!r}; ddrc's gamuts are relative "
                              "colorimetric")
    path = Path(path)
    data, profile = read_profile(path)
    space, top = SPACES[profile.profile.xcolor_space]
    samples, black, white = _cached_samples(data, space, top)
    # media-relative as for the printer's data: the device white (paper) maps to the
    # D50 white exactly, whatever D50 the profile and LittleCMS use
    from .. import colorimetry
    scale = colorimetry.D50_XYZ / white
    samples, black = samples * scale, black * scale
    return _device(path, profile, samples, black, space, bpc)


def _device(path, profile, samples, black, space, bpc):
    from ..gamut import ConvexPolytope, simplify_inside
    kind = "printer" if profile.profile.device_class == "prtr" else "display"
    description = (f"{profile.profile.profile_description.strip() or path.name} "
                   f"({space} {DEVICE_CLASSES[profile.profile.device_class]} profile {path})")
    XYZ = samples
    if space == "GRAY":
        XYZ = _grey_prism(samples)
    sampled = ConvexPolytope(XYZ)
    polytope, simplification_de = simplify_inside(sampled, _d50_delta_e,
                                                  SIMPLIFY_DE)
    device = Printer(path.name, description, np.zeros((0, 4)), XYZ, polytope, bpc=bpc)
    device.sampled_polytope = sampled
    device.simplification_de = simplification_de
    device.kind = kind
    device.profile_path = str(path)
    device.profile_space = space
    # LittleCMS's black point, as its BPC uses it, where the hull holds it
    lightest_black = black[1] / device.white[1]
    if polytope.contains(lightest_black * device.white):
        device.black_point = float(lightest_black)
    device._affine_cache.clear()
    return device


def _d50_delta_e(XYZ, other_XYZ):
    """CIEDE2000 between XYZ colours, the D50 white as reference white (the PCS's, and
    media-relative XYZ's, where it is the device white)."""
    from .. import colorimetry
    return colorimetry.delta_E_2000(colorimetry.XYZ_to_Lab(XYZ, colorimetry.D50_XYZ),
                                    colorimetry.XYZ_to_Lab(other_XYZ, colorimetry.D50_XYZ))


def _grey_prism(axis_XYZ: np.ndarray) -> np.ndarray:
    """The corners of a thin square prism around a grey profile's neutral axis."""
    dark, light = axis_XYZ[np.argmin(axis_XYZ[:, 1])], axis_XYZ[np.argmax(axis_XYZ[:, 1])]
    across = np.array([[1.0, 0.0, -1.0], [1.0, -2.0, 1.0]])
    across /= np.linalg.norm(across, axis=1)[:, None]
    corners = [end + GREY_HALF_WIDTH * (s * across[0] + t * across[1])
               for end in (dark, light) for s in (-1, 1) for t in (-1, 1)]
    return np.array(corners)


def cube_surface(channels: int, steps: int, top: float, ink_limit: float = np.inf) -> np.ndarray:
    """Device values on a grid of ``steps`` per channel over every face of the cube
    [0, top]^channels (each point has a channel at 0 or ``top``).  With an
    ``ink_limit`` (CMYK: the total of the four, percent), points over it move onto
    it by scaling C, M and Y down, keeping K, as a separation under an ink limit does."""
    grid = np.linspace(0.0, top, steps)
    points = np.stack(np.meshgrid(*[grid] * channels, indexing="ij"), axis=-1).reshape(-1, channels)
    points = points[((points == 0.0) | (points == top)).any(axis=1)]
    over = points.sum(axis=1) > ink_limit
    if over.any():
        colour = points[over, :3]
        room = np.maximum(ink_limit - points[over, 3], 0.0)
        points[over, :3] = colour * (room / colour.sum(axis=1))[:, None]
    return points


def sample_boundary(profile: "lcms.Profile", space: str, top: float) -> tuple[np.ndarray, int]:
    """(hull vertices of the PCS XYZ of the cube's surface, grid steps used): the
    coarsest grid of ``GRID_STEPS`` whose hull a finer grid moves by less than
    ``BOUNDARY_DE`` ΔE00 (the finer grid's vertices, measured to the coarser hull)."""
    from ..gamut import ConvexPolytope
    channels = CHANNELS[space]
    if channels == 1:
        values = np.linspace(0.0, top, 1025)[:, None]
        return lcms.to_pcs(profile, values, space), 1025
    hulls = []
    # LittleCMS's estimate of the profile's ink limit: its BToA tables never print more
    # ink, so colours that need more are not in the printer's gamut
    ink_limit = profile.total_area_coverage() if space == "CMYK" else 0.0
    ink_limit = ink_limit if 0.0 < ink_limit < 4 * top else np.inf
    for steps in GRID_STEPS:
        XYZ = lcms.to_pcs(profile, cube_surface(channels, steps, top, ink_limit), space)
        hull = ConvexPolytope(XYZ)
        hulls.append((hull, steps))
        if len(hulls) > 1:
            coarse = hulls[-2][0]
            fine = hull.vertices
            moved = _d50_delta_e(fine, coarse.project(fine))
            if moved.max() < BOUNDARY_DE:
                return coarse.vertices, hulls[-2][1]
    return hulls[-1][0].vertices, hulls[-1][1]


def _cached_samples(data: bytes, space: str, top: float) -> tuple[np.ndarray, np.ndarray]:
    """(boundary samples, LittleCMS black point, the device white's PCS XYZ) of the
    profile ``data``, from the cache when it has them."""
    key = hashlib.sha256(data).hexdigest()
    path = cache_dir() / f"{key}-v{CACHE_VERSION}.npz"
    if path.exists():
        try:
            with np.load(path, allow_pickle=False) as cached:
                return cached["samples"], cached["black_point"], cached["white"]
        except (OSError, ValueError, KeyError):
            pass  # a damaged cache file is rebuilt below
    profile = lcms.Profile(data)
    samples, steps = sample_boundary(profile, space, top)
    black = profile.black_point("relative")
    channels = CHANNELS[space]
    no_ink = np.zeros((1, 4)) if space == "CMYK" else np.full((1, channels), top)
    white = lcms.to_pcs(profile, no_ink, space)[0]
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(f".{os.getpid()}.tmp.npz")
        np.savez(partial, samples=samples, black_point=black, white=white, grid_steps=steps)
        os.replace(partial, path)
    except OSError:
        pass  # no cache: the next run samples again
    return samples, black, white
