"""A pattern's warps: POV-Ray 3.7's Warp_EPoint (``source/backend/pattern/warps.cpp``).

``PatternPigment.warps`` holds each warp with the transform written before it; the
point, already through ``to_pattern``, goes through each warp and then its
transform, in the list's order (POV-Ray's: the warp written last first).

- ``turbulence``: ``p + DTurbulence(p) * T`` per axis, with the warp's own octaves,
  omega and lambda (the same as classic turbulence, but where it is written);
- ``repeat``: the block of width ``w`` along the axis that holds the point is
  moved back to the first one, every other block mirrored by ``flip`` and each
  moved by the block's number times ``offset``.
"""
from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from renderer.patterns.noise import turbulence_warp


def _turbulence(points: np.ndarray, params: Mapping) -> np.ndarray:
    return turbulence_warp(points, params["turbulence"], int(params["octaves"]),
                           float(params["omega"]), float(params["lambda"]))


def _repeat(points: np.ndarray, params: Mapping) -> np.ndarray:
    axis, width = int(params["axis"]), float(params["width"])
    block = np.floor(points[:, axis] / width).astype(np.float32).astype(np.float64)
    moved = points.copy()
    moved[:, axis] = points[:, axis] - block * width
    odd = (block.astype(np.int64) & 1) == 1
    flip = np.asarray(params["flip"], dtype=np.float64)
    flipped = moved[odd] * flip
    if flip[axis] < 0.0:
        flipped[:, axis] = width + flipped[:, axis]
    moved[odd] = flipped
    return moved + block[:, None] * np.asarray(params["offset"], dtype=np.float64)


#: warp kind -> ``f(points, params) -> points``
WARPS = {"turbulence": _turbulence, "repeat": _repeat}


def warped(points: np.ndarray, warps) -> np.ndarray:
    """``points`` through each ``(Warp, transform)`` of a pattern's warps in turn."""
    for warp, matrix in warps:
        points = WARPS[warp.kind](points, warp.params)
        points = points @ matrix[:3, :3].T + matrix[:3, 3]
    return points
