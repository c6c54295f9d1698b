"""The camera basis, computed as POV-Ray 3.7 does (``Parse_Camera`` in
``source/parser/parser.cpp``; docs/povray-shading.md).

Defaults: location <0,0,0>, direction <0,0,1>, right <1.33,0,0>, up y, sky y.
``angle`` (horizontal field of view) sets ``|direction| = 0.5 |right| / tan(angle/2)``;
``look_at`` then turns the basis: ``direction`` towards the point (its length kept),
``right = normalize(sky x direction) * |right|`` (sign kept from the handedness of
the given basis; the given right's direction when the camera looks straight along
the sky), ``up = normalize(direction x right) * |up|``.
"""
from __future__ import annotations

import math

import numpy as np

from ddrlang.scene import EPSILON, Camera



class CameraError(Exception):
    """A degenerate camera; ``item`` names the camera keyword to blame."""

    def __init__(self, message: str, item: str):
        super().__init__(message)
        self.message = message
        self.item = item


def camera_basis(location=(0.0, 0.0, 0.0), direction=(0.0, 0.0, 1.0), right=(1.33, 0.0, 0.0),
                 up=(0.0, 1.0, 0.0), sky=(0.0, 1.0, 0.0), angle: float | None = None,
                 look_at=None, warnings: list | None = None) -> Camera:
    """The camera of POV-Ray's camera items; what POV-Ray warns about is appended to
    ``warnings`` as (message, item) pairs."""
    location = np.asarray(location, dtype=np.float64)
    direction = np.asarray(direction, dtype=np.float64)
    right = np.asarray(right, dtype=np.float64)
    up = np.asarray(up, dtype=np.float64)
    sky = np.asarray(sky, dtype=np.float64)
    right_length = float(np.linalg.norm(right))
    up_length = float(np.linalg.norm(up))
    if right_length < EPSILON:
        raise CameraError("the camera's right vector has zero length", "right")
    if up_length < EPSILON:
        raise CameraError("the camera's up vector has zero length", "up")
    if float(np.linalg.norm(direction)) < EPSILON:
        raise CameraError("the camera's direction vector has zero length", "direction")
    if angle is not None:
        if not 0.0 < angle < 180.0:
            raise CameraError(f"the camera angle must be between 0 and 180 degrees, not {angle:g}",
                              "angle")
        length = 0.5 * right_length / math.tan(math.radians(angle) / 2.0)
        direction = direction / np.linalg.norm(direction) * length
    if look_at is not None:
        direction_length = float(np.linalg.norm(direction))
        handedness = float(np.dot(np.cross(up, direction), right))
        new_direction = np.asarray(look_at, dtype=np.float64) - location
        if float(np.dot(new_direction, new_direction)) < EPSILON:
            raise CameraError("the camera looks at its own location: look_at must differ "
                              "from location", "look_at")
        new_direction = new_direction / np.linalg.norm(new_direction)
        new_right = np.cross(sky, new_direction)
        if np.all(np.abs(new_right) < EPSILON):
            # looking straight along the sky: POV-Ray keeps the right vector it had
            new_right = right
            if warnings is not None:
                warnings.append(("the camera looks straight along its sky vector: the right "
                                 "vector given is kept (POV-Ray: 'Camera location to look_at "
                                 "direction and sky direction should be different')", "look_at"))
        new_right = new_right / np.linalg.norm(new_right)
        new_up = np.cross(new_direction, new_right)
        direction = new_direction * direction_length
        right = new_right * (right_length if handedness > 0.0 else -right_length)
        up = new_up * up_length
    return Camera(location=location, direction=direction, right=right, up=up)
