"""LittleCMS's floating-point transforms, through ctypes.

Pillow's ``ImageCms`` (the best-kept LittleCMS binding) transforms images of
8 bits a channel only: its Lab is quantised to 100/255 in L* and 1 in a*, b*,
which is too coarse for a gamut boundary meant to be within 0.1 ΔE00
(docs/devices.md, "ICC profiles", measures it).  LittleCMS itself transforms
doubles, so ddrc calls it directly for the gamut: the system's liblcms2 if
there is one, else the copy that Pillow's wheel carries.  Pillow still reads
and validates the profiles and makes the pictures (``solver.devices.icc``,
``ddrc.images``).
"""
from __future__ import annotations

import ctypes
import ctypes.util
from functools import lru_cache
from pathlib import Path

import numpy as np

#: LittleCMS pixel types (lcms2.h: FLOAT_SH(1) | COLORSPACE_SH(pt) | CHANNELS_SH(n) | BYTES_SH(0)).
_PT = {"GRAY": 3, "RGB": 4, "CMYK": 6, "XYZ": 9, "Lab": 10}
_CHANNELS = {"GRAY": 1, "RGB": 3, "CMYK": 4, "XYZ": 3, "Lab": 3}

INTENTS = {"perceptual": 0, "relative": 1, "saturation": 2, "absolute": 3}
BLACK_POINT_COMPENSATION = 0x2000  # cmsFLAGS_BLACKPOINTCOMPENSATION
NO_CACHE = 0x0040  # cmsFLAGS_NOCACHE: no one-pixel cache, so threads could share a transform
NO_OPTIMIZE = 0x0100  # cmsFLAGS_NOOPTIMIZE: evaluate the profile's own tables, not a resampled LUT


def double_type(space: str) -> int:
    """The LittleCMS pixel type of doubles in ``space`` ("CMYK", "RGB", "GRAY", "XYZ", "Lab")."""
    return (1 << 22) | (_PT[space] << 16) | (_CHANNELS[space] << 3)


@lru_cache(maxsize=None)
def library() -> ctypes.CDLL:
    """The LittleCMS 2 shared library (OSError if there is none)."""
    candidates = [ctypes.util.find_library("lcms2")]
    try:
        import PIL
        candidates += sorted(str(p) for p in (Path(PIL.__file__).parent.parent / "pillow.libs")
                             .glob("liblcms2*"))
    except ImportError:
        pass
    for candidate in filter(None, candidates):
        try:
            lib = ctypes.CDLL(candidate)
        except OSError:
            continue
        _declare(lib)
        return lib
    raise OSError("LittleCMS 2 (liblcms2) not found: install Pillow or the system's liblcms2")


def _declare(lib: ctypes.CDLL) -> None:
    handle = ctypes.c_void_p
    lib.cmsOpenProfileFromMem.restype = handle
    lib.cmsOpenProfileFromMem.argtypes = [ctypes.c_char_p, ctypes.c_uint32]
    lib.cmsCloseProfile.argtypes = [handle]
    lib.cmsCreateXYZProfile.restype = handle
    lib.cmsCreateLab4Profile.restype = handle
    lib.cmsCreateLab4Profile.argtypes = [ctypes.c_void_p]
    lib.cmsCreateTransform.restype = handle
    lib.cmsCreateTransform.argtypes = [handle, ctypes.c_uint32, handle, ctypes.c_uint32,
                                       ctypes.c_uint32, ctypes.c_uint32]
    lib.cmsDoTransform.argtypes = [handle, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint32]
    lib.cmsDeleteTransform.argtypes = [handle]
    lib.cmsDetectTAC.restype = ctypes.c_double
    lib.cmsDetectTAC.argtypes = [handle]
    lib.cmsDetectDestinationBlackPoint.restype = ctypes.c_int
    lib.cmsDetectDestinationBlackPoint.argtypes = [ctypes.POINTER(ctypes.c_double * 3), handle,
                                                   ctypes.c_uint32, ctypes.c_uint32]


class Profile:
    """An open LittleCMS profile from the bytes of an ICC file (ValueError if LittleCMS
    cannot read it)."""

    def __init__(self, data: bytes):
        self._lib = library()
        self._data = data  # LittleCMS may read the buffer lazily
        self.handle = self._lib.cmsOpenProfileFromMem(data, len(data))
        if not self.handle:
            raise ValueError("LittleCMS cannot read the profile")

    def __del__(self):
        if getattr(self, "handle", None):
            self._lib.cmsCloseProfile(self.handle)
            self.handle = None

    def total_area_coverage(self) -> float:
        """The largest total ink (percent, 0-400) the profile's output tables produce
        (LittleCMS's estimate; 0 where it has none)."""
        return float(self._lib.cmsDetectTAC(self.handle))

    def black_point(self, intent: str = "relative") -> np.ndarray:
        """LittleCMS's black point of the profile as an output (XYZ, D50, Y of white 1)."""
        point = (ctypes.c_double * 3)()
        if not self._lib.cmsDetectDestinationBlackPoint(ctypes.byref(point), self.handle,
                                                        INTENTS[intent], 0):
            return np.zeros(3)
        return np.array(point[:])


def to_pcs(profile: Profile, device_values: np.ndarray, space: str,
           intent: str = "relative", flags: int = NO_OPTIMIZE) -> np.ndarray:
    """PCS XYZ (D50, white Y 1) of ``device_values`` (n, channels) through the profile,
    in doubles.  CMYK is in percent (0-100); RGB and grey 0-1."""
    lib = library()
    xyz = lib.cmsCreateXYZProfile()
    transform = lib.cmsCreateTransform(profile.handle, double_type(space), xyz,
                                       double_type("XYZ"), INTENTS[intent], flags)
    lib.cmsCloseProfile(xyz)
    if not transform:
        raise ValueError(f"LittleCMS cannot transform {space} through the profile")
    try:
        inputs = np.ascontiguousarray(device_values, dtype=np.float64)
        out = np.empty((len(inputs), 3))
        lib.cmsDoTransform(transform, inputs.ctypes.data, out.ctypes.data, len(inputs))
    finally:
        lib.cmsDeleteTransform(transform)
    return out
