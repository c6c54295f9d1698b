"""How far a picture is from a gamut, how far it moved, and who is responsible.

The gamut error of a pixel is ``device.delta_e``: CIEDE2000 between the pixel
and its Euclidean projection onto the gamut (docs/devices.md).
``GamutState`` computes it for a whole picture while projecting only the
pixels that are outside (``device.contains`` is a cheap linear test), so an
iteration pays the projection for the few pixels that need it.  Rows of
(n, 3) arrays are gathered with ``np.take``: numpy's fancy indexing is slower
on them and holds the GIL (renderer/vectors.py).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from solver.gamut import INSIDE_TOL

#: Picture change in the history records is measured on at most this many
#: pixels (a fixed stride through the image): a full CIEDE2000 pass over 640x480
#: pixels would cost more than an iteration.  bench/ measures final pictures in full.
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
    outside: np.ndarray  # (n,) increasing indices of the pixels outside the gamut
    projected: np.ndarray  # (n, 3) their projections
    slack: np.ndarray | None = None  # (N,) max facet slack (> 0 outside), an upper bound deep inside

    @classmethod
    def of(cls, device, x: np.ndarray, gamut=None, previous: "GamutState | None" = None,
           exact_above: float = -np.inf) -> "GamutState":
        """The gamut error of ``x``.

        ``gamut``: ``device.halfspaces()``; then one product finds
        the outside pixels and the slacks are kept for the constraints.  With
        ``previous`` (the state of nearby pixels), slacks are recomputed only
        where the bound ``previous.slack + |x - previous.x|`` (slack is
        1-Lipschitz) exceeds ``exact_above``; elsewhere that bound is kept:
        those pixels are certainly inside, deeper than ``-exact_above``.
        """
        slack = distance = None
        if gamut is None:
            outside = np.flatnonzero(~device.contains(x))
        elif previous is None or previous.slack is None:
            slack = gamut.slack(x)
            outside = np.flatnonzero(slack > INSIDE_TOL)
        else:
            moved = x - previous.x
            distance = np.sqrt(np.einsum("ij,ij->i", moved, moved))
            slack = previous.slack + distance
            exact = np.flatnonzero((distance > 0) & (slack > exact_above))
            slack[exact] = gamut.slack(np.take(x, exact, axis=0))
            outside = np.flatnonzero(slack > INSIDE_TOL)
        de = np.zeros(len(x))
        projected = np.zeros((len(outside), 3))
        todo = np.ones(len(outside), dtype=bool)
        if slack is not None and previous is not None and len(outside) and len(previous.outside):
            # pixels that did not move keep their projection and ΔE00
            where = np.searchsorted(previous.outside, outside)
            where = np.minimum(where, len(previous.outside) - 1)
            same = (previous.outside[where] == outside) & (distance[outside] == 0)
            projected[same] = np.take(previous.projected, where[same], axis=0)
            de[outside[same]] = previous.de[outside[same]]
            todo = ~same
        if todo.any():
            from solver.constraints import in_chunks

            moving = np.take(x, outside[todo], axis=0)
            projected[todo] = in_chunks(device.project, moving)
            de[outside[todo]] = in_chunks(device.delta_e, moving, projected[todo])
        return cls(x=x, de=de, outside=outside, projected=projected, slack=slack)

    def expanded(self, of_pixel: np.ndarray) -> "GamutState":
        """The state of pixels that each had the colour of their row ``of_pixel[p]``
        (pixel classes, ``solver.classes``): a ``previous`` for the pixels' own state."""
        where = np.full(len(self.x), -1, dtype=np.int64)
        where[self.outside] = np.arange(len(self.outside))
        outside = np.flatnonzero(where[of_pixel] >= 0)
        return GamutState(x=np.take(self.x, of_pixel, axis=0), de=self.de[of_pixel],
                          outside=outside,
                          projected=np.take(self.projected, where[of_pixel[outside]], axis=0),
                          slack=None if self.slack is None else self.slack[of_pixel])

    @property
    def max_de(self) -> float:
        return float(self.de.max(initial=0.0))

    def summary(self, tolerance: float, counts: np.ndarray | None = None) -> GamutSummary:
        """``counts``: the pixels each row stands for (pixel classes); 1 by default."""
        counts = np.ones(len(self.de)) if counts is None else counts
        pixels = max(float(counts.sum()), 1.0)
        out = float(counts[self.de > tolerance].sum())
        return GamutSummary(max_de=self.max_de, mean_de=float(self.de @ counts) / pixels,
                            fraction_out=out / pixels, pixels_out=int(round(out)))


class PictureChange:
    """CIEDE2000 of a problem's pictures from its original one (device.to_lab of both,
    unclipped), measured on a fixed sample of at most ``sample`` rows (every k-th),
    each weighted by the pixels it stands for (``problem.counts``)."""

    def __init__(self, device, problem, sample: int = CHANGE_SAMPLE):
        self.device = device
        self.sample = strided_sample(problem.pixel_count, sample)
        self.weights = problem.counts[self.sample]
        # the sampled rows as a problem of their own: sliced once, and all a record keeps
        self.rows = replace(problem, A=problem.A[self.sample], counts=self.weights, of_pixel=None)
        self.original = self.rows.pixels(problem.z0)

    @cached_property
    def lab0(self) -> np.ndarray:
        """CIELAB of the sampled rows of the original picture, computed on first use."""
        from solver.constraints import in_chunks

        return in_chunks(self.device.to_lab, self.original)

    def __call__(self, z: np.ndarray) -> tuple[float, float]:
        """(mean, 95th percentile) ΔE00 from the original of the picture at the
        variables ``z``, on the sampled rows."""
        from solver.colorimetry import delta_E_2000
        from solver.constraints import in_chunks

        if not len(self.sample):
            return 0.0, 0.0
        sampled = self.rows.pixels(z)
        de = delta_E_2000(in_chunks(self.device.to_lab, sampled), self.lab0)
        p95 = np.percentile(de, 95, weights=self.weights, method="inverted_cdf")
        return float(de @ self.weights / self.weights.sum()), float(p95)


def strided_sample(n: int, at_most: int) -> np.ndarray:
    """Indices of every k-th of ``n`` rows, the smallest k that takes at most ``at_most``."""
    return np.arange(0, n, max(1, -(-n // at_most)))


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
