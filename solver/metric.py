"""A per-pixel quadratic form that approximates CIEDE2000 near a colour.

For small differences, CIEDE2000 (Sharma, Wu and Dalal, "The CIEDE2000
color-difference formula", Color Res. Appl. 30(1), 2005, eq. 1-21) is a
quadratic form in the CIELAB difference: with the a* axis stretched by
``1 + G`` and the difference split into lightness, chroma and hue parts,

    ΔE00^2 = (ΔL/S_L)^2 + (ΔC'/S_C)^2 + (ΔH'/S_H)^2 + R_T (ΔC'/S_C)(ΔH'/S_H).

``lab_metric`` gives that form at each colour as a 3x3 matrix over (L*, a*,
b*); ``device_metric`` pulls it back to device space through the Jacobian of
``device.to_lab`` (forward differences), so that ``dx^T Q dx`` is the squared
CIEDE2000 of a small device-space change dx.  The solver measures picture
change with it: cheap (a quadratic form per pixel) and perceptual (a chroma
change of a saturated colour costs less than the same change in lightness).
"""
from __future__ import annotations

import numpy as np

from solver.constraints import in_chunks

#: Relative forward-difference step of the CIELAB Jacobian.
LAB_STEP = 1e-6

#: ``device_metric`` evaluates the form once per cell of this size (device units):
#: a rendered picture has a few thousand distinct colours at this resolution, and
#: the form varies by a few percent across a cell.
CELL = 1.0 / 1024.0


def lab_metric(Lab: np.ndarray) -> np.ndarray:
    """(..., 3, 3): the CIEDE2000 quadratic form at CIELAB colours ``Lab`` (..., 3)."""
    L, a, b = Lab[..., 0], Lab[..., 1], Lab[..., 2]
    C = np.hypot(a, b)
    C7 = C ** 7
    G = 0.5 * (1.0 - np.sqrt(C7 / (C7 + 25.0 ** 7)))
    a_prime = (1.0 + G) * a
    C_prime = np.hypot(a_prime, b)
    grey = C_prime < 1e-12
    safe = np.where(grey, 1.0, C_prime)
    # unit chroma and hue directions in the (a', b) plane; any basis for greys
    u = np.stack([np.where(grey, 1.0, a_prime / safe), np.where(grey, 0.0, b / safe)], axis=-1)
    w = np.stack([-u[..., 1], u[..., 0]], axis=-1)
    h = np.degrees(np.arctan2(b, a_prime)) % 360.0
    T = (1.0 - 0.17 * np.cos(np.radians(h - 30.0)) + 0.24 * np.cos(np.radians(2.0 * h))
         + 0.32 * np.cos(np.radians(3.0 * h + 6.0)) - 0.20 * np.cos(np.radians(4.0 * h - 63.0)))
    S_L = 1.0 + 0.015 * (L - 50.0) ** 2 / np.sqrt(20.0 + (L - 50.0) ** 2)
    S_C = 1.0 + 0.045 * C_prime
    S_H = 1.0 + 0.015 * C_prime * T
    C_prime7 = C_prime ** 7
    R_T = (-np.sin(np.radians(60.0 * np.exp(-(((h - 275.0) / 25.0) ** 2))))
           * 2.0 * np.sqrt(C_prime7 / (C_prime7 + 25.0 ** 7)))
    # rows of the (a*, b*) -> (ΔC'/S_C, ΔH'/S_H) map, with a' = (1 + G) a
    stretch = np.stack([1.0 + G, np.ones_like(G)], axis=-1)
    chroma = u * stretch / S_C[..., None]
    hue = w * stretch / S_H[..., None]
    out = np.zeros(Lab.shape[:-1] + (3, 3))
    out[..., 0, 0] = 1.0 / S_L ** 2
    plane = (np.einsum("...i,...j->...ij", chroma, chroma) + np.einsum("...i,...j->...ij", hue, hue)
             + 0.5 * R_T[..., None, None] * (np.einsum("...i,...j->...ij", chroma, hue)
                                              + np.einsum("...i,...j->...ij", hue, chroma)))
    out[..., 1:, 1:] = plane
    return out


def lab_jacobian(device, x: np.ndarray, Lab: np.ndarray) -> np.ndarray:
    """(N, 3, 3): d Lab / d x of ``device.to_lab`` at device colours ``x`` (N, 3)."""
    step = LAB_STEP * np.maximum(1.0, np.abs(x).max(axis=1))
    out = np.empty(x.shape + (3,))
    for j in range(3):
        shifted = x.copy()
        shifted[:, j] += step
        out[:, :, j] = (in_chunks(device.to_lab, shifted) - Lab) / step[:, None]
    return out


def device_metric(device, x: np.ndarray) -> np.ndarray:
    """(N, 3, 3): ``J^T Q_Lab J``, squared CIEDE2000 per device-space change at ``x``.

    Computed once per cell of size ``CELL`` (at the cell's centre), so the
    result does not depend on the order of the pixels.
    """
    cells = np.round(x / CELL).astype(np.int64)
    low = cells.min(axis=0, initial=0)
    span = cells.max(axis=0, initial=0) - low + 1
    if float(np.prod(span.astype(np.float64))) < 2.0 ** 62:
        keys = ((cells[:, 0] - low[0]) * span[1] + (cells[:, 1] - low[1])) * span[2] + (cells[:, 2] - low[2])
        _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    else:
        _, first, inverse = np.unique(cells, axis=0, return_index=True, return_inverse=True)
    centres = cells[first] * CELL
    Lab = in_chunks(device.to_lab, centres)
    J = lab_jacobian(device, centres, Lab)
    Q = np.einsum("nai,nab->nib", J, lab_metric(Lab))
    return np.take(np.einsum("nib,nbj->nij", Q, J), inverse.ravel(), axis=0)
