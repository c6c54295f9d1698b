"""Camera rays: POV-Ray's perspective camera, pixel centres and regular supersampling.

docs/povray-shading.md ("Rendering headless"): with ``-A`` POV-Ray traces one
ray through each pixel centre, ``x0 = (i+0.5)/W - 0.5``, ``y0 = 0.5 - (j+0.5)/H``,
direction ``normalize(D + x0*Right + y0*Up)`` from the camera location.  ``aa=N``
replaces the centre by an ``N x N`` regular grid of sub-pixel centres,
``(i + (a+0.5)/N)/W - 0.5``; each sample carries weight ``1/N^2``.  The grid is
deterministic (no jitter), so a render is reproducible bit for bit.
"""
from __future__ import annotations

import numpy as np

from ddrlang.scene import Camera
from renderer.vectors import normalize


def primary_rays(camera: Camera, width: int, height: int, rows: range, aa: int = 1
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rays through the pixels of image ``rows`` (j from the top).

    Returns ``(origin (n,3), direction (n,3) unit, pixel (n,))`` where ``pixel``
    is ``j*width + i`` and the ``aa*aa`` samples of a pixel are consecutive
    (row-major in the pixel).  ``x0`` depends only on the column and ``y0``
    only on the row, so each is computed once per column or row and each
    coordinate of the directions is one broadcast sum.
    """
    centres = (np.arange(aa) + 0.5) / aa  # sub-pixel sample positions in [0, 1)
    x0 = (np.arange(width)[:, None] + centres) / width - 0.5  # (column, sample column)
    y0 = 0.5 - (np.arange(rows.start, rows.stop)[:, None] + centres) / height  # (row, sample row)
    # column-major (renderer/vectors.py), one coordinate at a time over the axes
    # row, column, sample row, sample column, which beats a broadcast over xyz
    # (docs/design.md, "Measured speed ratios")
    direction = np.empty((len(rows) * width * aa * aa, 3), order="F")
    for k in range(3):
        coordinate = direction[:, k].reshape(len(rows), width, aa, aa)  # a view: contiguous
        np.add(x0[None, :, None, :] * camera.right[k], y0[:, None, :, None] * camera.up[k],
               out=coordinate)
        coordinate += camera.direction[k]
    direction = normalize(direction)
    origin = np.empty_like(direction)
    origin[...] = camera.location
    pixel = np.repeat(np.arange(rows.start * width, rows.stop * width), aa * aa)
    return origin, direction, pixel
