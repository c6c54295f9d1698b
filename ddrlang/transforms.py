"""POV-Ray's transforms as 4x4 matrices acting on column vectors (``p' = M @ [p, 1]``).

POV-Ray stores the transposed matrices (row vectors, ``source/core/math/matrix.cpp``);
the products below are the same maps.  ``rotate <a, b, c>`` (degrees) turns about
x, then y, then z (``Compute_Rotation_Transform``); each new transform of an
object is applied after the ones before it (``Compose_Transforms``).
"""
from __future__ import annotations

import math

import numpy as np

IDENTITY = np.eye(4)
IDENTITY.flags.writeable = False


def translation(v) -> np.ndarray:
    m = np.eye(4)
    m[0, 3], m[1, 3], m[2, 3] = v
    return m


def scaling(v) -> np.ndarray:
    """``scale v``; the caller has already replaced zero components by 1 (POV-Ray's rule)."""
    m = np.eye(4)
    m[0, 0], m[1, 1], m[2, 2] = v
    return m


def rotation(v) -> np.ndarray:
    """``rotate <a, b, c>``: Rz(c) @ Ry(b) @ Rx(a), angles in degrees."""
    ax, ay, az = (math.radians(a) for a in v)
    cx, sx = math.cos(ax), math.sin(ax)
    cy, sy = math.cos(ay), math.sin(ay)
    cz, sz = math.cos(az), math.sin(az)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]])
    ry = np.array([[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]])
    rz = np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]])
    m = np.eye(4)
    m[:3, :3] = rz @ ry @ rx
    return m
