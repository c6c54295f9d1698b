"""Camera rays: POV-Ray's perspective camera, pixel centres and regular supersampling.

pov-reference.md ("Rendering a scene headless"): with ``-A`` POV-Ray traces one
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


def subpixel_offsets(aa: int) -> np.ndarray:
    """``(aa*aa, 2)`` sample positions inside a pixel, in [0, 1), row-major."""
    centres = (np.arange(aa) + 0.5) / aa
    sx, sy = np.meshgrid(centres, centres)
    return np.stack([sx.ravel(), sy.ravel()], axis=1)


def primary_rays(camera: Camera, width: int, height: int, rows: range, aa: int = 1
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rays through the pixels of image ``rows`` (j from the top).

    Returns ``(origin (n,3), direction (n,3) unit, pixel (n,))`` where ``pixel``
    is ``j*width + i`` and the ``aa*aa`` samples of a pixel are consecutive.
    """
    j, i = np.meshgrid(np.arange(rows.start, rows.stop), np.arange(width), indexing="ij")
    offsets = subpixel_offsets(aa)
    x0 = (i.ravel()[:, None] + offsets[None, :, 0]) / width - 0.5
    y0 = 0.5 - (j.ravel()[:, None] + offsets[None, :, 1]) / height
    x0, y0 = x0.ravel(), y0.ravel()
    direction = np.multiply.outer(x0, camera.right)
    direction += np.multiply.outer(y0, camera.up)
    direction += camera.direction
    direction = normalize(direction)
    origin = np.broadcast_to(camera.location, direction.shape).copy()
    pixel = np.repeat((j * width + i).ravel(), aa * aa)
    return origin, direction, pixel
