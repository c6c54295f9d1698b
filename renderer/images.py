"""Image output through OpenImageIO: linear EXR data and display PNGs.

- :func:`write_exr` keeps the data: 32-bit float, linear, unclamped (values
  above 1 and below 0 survive), with its colour space named in the metadata
  (``oiio:ColorSpace``, and verbatim as ``ddrc:colorspace`` because
  OpenImageIO drops names it does not know, such as SMPTE C's) and, for any
  reader, the primaries and white as the standard EXR ``chromaticities``
  attribute.
- :func:`read_image` reads the pixels a scene names (a height_field's heights, an
  image_map's colours) as stored, with a PNG's chunks that say how to decode them
  (:func:`png_chunks`).
- :func:`write_png` is for looking at: the linear sRGB picture is clipped to
  [0, 1] *for display only* (the caller's array is never changed), encoded
  with the sRGB transfer function (IEC 61966-2-1) and quantised to 8 bits.
  Devices other than sRGB get their PNG preview through
  ``device.to_display_srgb`` first (docs/devices.md).

OpenImageIO is imported lazily: commands that write no image never load it.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Linear colour spaces by OpenImageIO/OCIO interop name: CIE xy of the red,
#: green, blue primaries and of the white (EXR ``chromaticities`` order).
CHROMATICITIES: dict[str, tuple[float, ...]] = {
    "lin_rec709": (0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290),
    "lin_p3d65": (0.680, 0.320, 0.265, 0.690, 0.150, 0.060, 0.3127, 0.3290),
    "lin_adobergb": (0.64, 0.33, 0.21, 0.71, 0.15, 0.06, 0.3127, 0.3290),
    "lin_rec2020": (0.708, 0.292, 0.170, 0.797, 0.131, 0.046, 0.3127, 0.3290),
    "lin_smptec": (0.630, 0.340, 0.310, 0.595, 0.155, 0.070, 0.3127, 0.3290),
}

#: The colour space of a scene's ``// ddr: working-space`` (docs/colours.md).
WORKING_SPACE_COLORSPACE = {"srgb": "lin_rec709", "p3": "lin_p3d65", "adobergb": "lin_adobergb",
                            "rec2020": "lin_rec2020", "crt": "lin_smptec"}


@dataclass(frozen=True)
class StoredImage:
    """An image's pixels as its file stores them: ``(rows, columns, channels)``
    integers, row 0 the file's top row, ``top`` the largest value (255 or 65535),
    and a PNG's chunks (``png_chunks``; empty for other formats)."""

    pixels: np.ndarray
    top: int
    chunks: dict

    @property
    def palette(self) -> np.ndarray | None:
        """A palette PNG's colours (``(k, 3)`` uint8), or None."""
        header, table = self.chunks.get(b"IHDR"), self.chunks.get(b"PLTE")
        if header is None or header[9] != 3 or table is None:
            return None
        return np.frombuffer(table, dtype=np.uint8).reshape(-1, 3)

    def palette_indices(self) -> np.ndarray | None:
        """A palette image's ``(rows, columns)`` indices (each pixel's colour's first
        entry in the palette: OpenImageIO gives the colours), or None."""
        palette = self.palette
        if palette is None:
            return None
        codes = palette.astype(np.int64) @ np.array([65536, 256, 1])
        order = np.argsort(codes, kind="stable")
        colour = self.pixels[..., :3].astype(np.int64) @ np.array([65536, 256, 1])
        return order[np.searchsorted(codes[order], colour)]


#: The PNG chunks read_image keeps (the others are pixels or say nothing ddrc uses).
_KEPT_CHUNKS = frozenset({b"IHDR", b"PLTE", b"gAMA", b"sRGB"})


def png_chunks(path: Path) -> dict:
    """A PNG's IHDR, PLTE, gAMA and sRGB chunks by name (bytes -> data); {} when the
    file is not a PNG."""
    data = path.read_bytes()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return {}
    found, at = {}, 8
    while at + 8 <= len(data):
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        if kind in _KEPT_CHUNKS:
            found[kind] = data[at + 8:at + 8 + length]
        at += 12 + length
    return found


def read_image(path: str) -> StoredImage:
    """The pixels of the image file ``path`` (OpenImageIO), unconverted: 8 or 16-bit
    integers as stored, a palette image's colours expanded."""
    import OpenImageIO as oiio

    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)  # a PNG's colours as stored, not times alpha
    image = oiio.ImageInput.open(str(path), config)
    if image is None:
        raise ValueError(f"cannot read the image {path}: {oiio.geterror()}")
    spec = image.spec()
    wide = spec.format == oiio.UINT16
    pixels = image.read_image(format=oiio.UINT16 if wide else oiio.UINT8)
    image.close()
    pixels = np.asarray(pixels).reshape(spec.height, spec.width, spec.nchannels)
    return StoredImage(pixels, 65535 if wide else 255, png_chunks(Path(path)))


class ImageWriteError(OSError):
    """An image could not be written (bad path, bad array, codec failure)."""


def colorspace_for(working_space: str) -> str:
    """The linear colour space name for a working space (``"srgb"`` -> ``"lin_rec709"``)."""
    try:
        return WORKING_SPACE_COLORSPACE[working_space]
    except KeyError:
        raise ValueError(f"unknown working space {working_space!r}; "
                         f"known: {', '.join(WORKING_SPACE_COLORSPACE)}") from None


def linear_to_srgb(linear: np.ndarray) -> np.ndarray:
    """The sRGB transfer function (IEC 61966-2-1) of values in [0, 1]."""
    return np.where(linear <= 0.0031308, 12.92 * linear,
                    1.055 * np.power(np.maximum(linear, 0.0031308), 1 / 2.4) - 0.055)


def _checked(image) -> np.ndarray:
    array = np.asarray(image, dtype=np.float64)
    if array.ndim != 3 or array.shape[2] != 3 or array.shape[0] < 1 or array.shape[1] < 1:
        raise ImageWriteError(f"expected an (height, width, 3) image, got shape {array.shape}")
    return array


def _write(path, pixels: np.ndarray, pixel_type: str, attributes: dict) -> None:
    import OpenImageIO as oiio

    height, width, channels = pixels.shape
    spec = oiio.ImageSpec(width, height, channels, pixel_type)
    for name, value in attributes.items():
        if isinstance(value, tuple):
            spec.attribute(name, oiio.TypeDesc(f"float[{len(value)}]"), value)
        else:
            spec.attribute(name, value)
    out = oiio.ImageOutput.create(str(path))
    if out is None:
        raise ImageWriteError(f"cannot write {path}: {oiio.geterror()}")
    try:
        if not out.open(str(path), spec) or not out.write_image(pixels):
            raise ImageWriteError(f"cannot write {path}: {out.geterror()}")
    finally:
        out.close()


def write_exr(path, image, colorspace: str = "lin_rec709") -> None:
    """Write linear ``(H,W,3)`` pixels as a 32-bit float OpenEXR, data untouched
    (NaN/inf, which a render never produces, are refused).  ``colorspace`` is a
    name of :data:`CHROMATICITIES` or a working-space name (``"srgb"``);
    another name is written as given, without primaries."""
    colorspace = WORKING_SPACE_COLORSPACE.get(colorspace, colorspace)
    pixels = _checked(image)
    if not np.all(np.isfinite(pixels)):
        raise ImageWriteError(f"refusing to write {path}: the image has NaN or inf pixels")
    # OpenImageIO keeps only colour space names it knows: the name is also
    # stored verbatim, and the primaries make the file self-describing.
    attributes: dict = {"oiio:ColorSpace": colorspace, "ddrc:colorspace": colorspace,
                        "compression": "zip"}
    if colorspace in CHROMATICITIES:
        attributes["chromaticities"] = CHROMATICITIES[colorspace]
    _write(path, pixels.astype(np.float32), "float", attributes)


def write_png(path, image_linear_srgb) -> None:
    """Write a display PNG: clip to [0,1] (display only), sRGB-encode, 8 bits."""
    pixels = _checked(image_linear_srgb)
    display = np.clip(np.nan_to_num(pixels, nan=0.0), 0.0, 1.0)
    encoded = np.round(linear_to_srgb(display) * 255.0).astype(np.uint8)
    _write(path, encoded, "uint8", {"oiio:ColorSpace": "srgb_rec709_scene"})
