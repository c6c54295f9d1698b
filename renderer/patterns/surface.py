"""The patterns of the surface: their values depend on the normal at the point
(POV-Ray 3.7's slope_pattern, ``source/backend/pattern/pattern.cpp``)."""
from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ddrlang.scene import EPSILON
from renderer.patterns.registry import SURFACE_PATTERNS, PatternSettings, Surface


def _dot(vectors: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """POV-Ray's VDot of each row with ``direction``, in its order of operations."""
    return (vectors[:, 0] * direction[0] + vectors[:, 1] * direction[1]
            + vectors[:, 2] * direction[2])


def _wrapped(value: np.ndarray) -> np.ndarray:
    """A value taken into [0, 1) as slope_pattern takes it (``fmod``, negatives from 1)."""
    return np.where(value < 0.0, 1.0 + np.fmod(value, 1.0), np.fmod(value, 1.0))


def _ranged(value: np.ndarray, params: Mapping, name: str) -> np.ndarray:
    """``value`` over its range (``low``, ``high``) when the pattern gives one."""
    span = params[f"{name}_span"]
    return value if span == 0.0 else (value - params[f"{name}_low"]) / span


def slope(points: np.ndarray, params: Mapping, surface: Surface | None,
          settings: PatternSettings) -> np.ndarray:
    """The slope pattern: the angle between the surface's normal and the slope vector,
    ``(asin(N.S) / (pi/2) + 1) / 2`` (with ``point_at``: the direction from the hit
    point to the point), mixed by their shares of length with the altitude, the point
    (in pattern space) along the altitude vector; each over its range if given.  0
    without a surface, as POV-Ray's without an Intersection; ``settings`` (the scene's)
    change nothing."""
    if surface is None:
        return np.zeros(len(points))
    normals = surface.normals
    if params["point_at"]:
        towards = params["slope"] - surface.points
        with np.errstate(divide="ignore", invalid="ignore"):
            towards = towards * (1.0 / np.sqrt(_dot(towards * towards, np.ones(3))))[:, None]
        cosine = (normals[:, 0] * towards[:, 0] + normals[:, 1] * towards[:, 1]
                  + normals[:, 2] * towards[:, 2])
        cosine = np.nan_to_num(cosine, nan=0.0)
    else:
        cosine = _dot(normals, params["slope"])
    cosine = np.clip(cosine, -1.0, 1.0)
    value = _ranged((np.arcsin(cosine) / np.pi * 2.0 + 1.0) * 0.5, params, "slope")
    if not params["altitude_len"]:
        return np.where(value == 1.0, value - EPSILON, _wrapped(value))
    altitude = _ranged(_dot(points, params["altitude"]), params, "altitude")
    value = params["slope_len"] * value + params["altitude_len"] * altitude
    # "1.0 is a very common value to get exactly": kept at the top of the map
    return np.where((value - 1.0 < EPSILON) & (value >= 1.0), value - EPSILON, _wrapped(value))


SURFACE_PATTERNS["slope"] = slope
