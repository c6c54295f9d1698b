"""How far a picture is from a gamut, how far it moved, and who is responsible.

The gamut error of a pixel is ``device.delta_e``: CIEDE2000 between the pixel
and its Euclidean projection onto the gamut (architecture.md, "Devices").
``GamutState`` computes it for a whole picture while projecting only the
pixels that are outside (``device.contains`` is a cheap linear test), so an
iteration pays the projection for the few pixels that need it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Picture change in the intermediate history records is measured on at most
#: this many pixels (a fixed stride through the image); the last record uses all.
CHANGE_SAMPLE = 16384


@dataclass
class GamutSummary:
    """Gamut error of a picture: CIEDE2000 of its pixels to the gamut."""

    max_de: float
    mean_de: float
    fraction_out: float  # pixels with ΔE00 > tolerance
    pixels_out: int


@dataclass
class GamutState:
    """Per-pixel gamut error of device pixels ``x`` (N, 3)."""

    x: np.ndarray
    de: np.ndarray  # (N,) ΔE00 to the gamut, 0 inside
    outside: np.ndarray  # (n,) indices of the pixels outside the gamut
    projected: np.ndarray  # (n, 3) their projections

    @classmethod
    def of(cls, device, x: np.ndarray) -> "GamutState":
        outside = np.flatnonzero(~device.contains(x))
        de = np.zeros(len(x))
        projected = device.project(x[outside]) if len(outside) else np.zeros((0, 3))
        if len(outside):
            de[outside] = device.delta_e(x[outside], projected)
        return cls(x=x, de=de, outside=outside, projected=projected)

    @property
    def max_de(self) -> float:
        return float(self.de.max(initial=0.0))

    def summary(self, tolerance: float) -> GamutSummary:
        out = int(np.count_nonzero(self.de > tolerance))
        return GamutSummary(max_de=self.max_de, mean_de=float(self.de.mean()) if len(self.de) else 0.0,
                            fraction_out=out / max(len(self.de), 1), pixels_out=out)


class PictureChange:
    """CIEDE2000 of pictures from the original one (device.to_lab of both, unclipped)."""

    def __init__(self, device, x0: np.ndarray, sample: int = CHANGE_SAMPLE):
        from solver.colorimetry import delta_E_2000

        self._delta_E = delta_E_2000
        self.device = device
        self.lab0 = device.to_lab(x0)
        stride = max(1, -(-len(x0) // sample))
        self.sample = np.arange(0, len(x0), stride)

    def full(self, x: np.ndarray) -> np.ndarray:
        """(N,) ΔE00 of every pixel from the original."""
        return self._delta_E(self.device.to_lab(x), self.lab0)

    def sampled(self, x: np.ndarray) -> np.ndarray:
        return self._delta_E(self.device.to_lab(x[self.sample]), self.lab0[self.sample])


def pixel_position(index: int, width: int) -> str:
    """``(i, j)`` image position of a flat pixel index, j from the top."""
    return f"({index % width}, {index // width})"


def describe_out(problem, state: GamutState, tolerance: float, colours_of=None) -> str:
    """What is left out of gamut: count, worst pixel, and the colours reaching those pixels."""
    out = np.flatnonzero(state.de > tolerance)
    if not len(out):
        return ""
    worst = int(out[np.argmax(state.de[out])])
    colours = problem.colours_reaching(out) if colours_of is None else colours_of
    share = 100.0 * len(out) / problem.pixel_count
    return (f"{len(out)} pixels ({share:.2f}%) are still out of gamut, worst ΔE00 "
            f"{state.de[worst]:.3f} at pixel {pixel_position(worst, problem.width)}; "
            f"colours reaching them: {', '.join(colours) if colours else 'none'}")
