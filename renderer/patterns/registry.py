"""The registry of pattern functions by keyword."""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

#: ``f(points (n, 3), params) -> (n,) values``
PatternFunction = Callable[[np.ndarray, Mapping], np.ndarray]

#: keyword -> pattern function (``ddrlang.scene.Pattern.kind``)
PATTERNS: dict[str, PatternFunction] = {}


@dataclass(frozen=True)
class Surface:
    """What a pattern of the surface reads at its points besides them (POV-Ray's
    Intersection): the hit points in world space and the normals there, ``(n, 3)``
    each (the shading normal, turned towards the ray)."""

    points: np.ndarray
    normals: np.ndarray

    def taken(self, rows: np.ndarray) -> "Surface":
        """The surface at the points ``rows`` only."""
        return Surface(self.points[rows], self.normals[rows])


#: ``f(points (n, 3), params, surface | None) -> (n,) values``
SurfacePatternFunction = Callable[[np.ndarray, Mapping, "Surface | None"], np.ndarray]
#: keyword -> the patterns given the surface at their points (None where there is
#: none: a sky, a function): slope, and pigment_pattern for its pigment
SURFACE_PATTERNS: dict[str, SurfacePatternFunction] = {}
#: The patterns whose values depend on the surface (the tracer then gives it)
READS_SURFACE = frozenset({"slope"})


def register(name: str):
    """Enter the decorated function in :data:`PATTERNS` as the pattern ``name``."""
    def enter(function: PatternFunction) -> PatternFunction:
        PATTERNS[name] = function
        return function
    return enter


#: POV-Ray's number_of_waves and noise_generator when global_settings gives none (a
#: scene of ``#version`` below 3.5 has generator 1, the original noise).
NUMBER_OF_WAVES = 10
NOISE_GENERATOR = 2
#: The patterns that sum ``number_of_waves`` wave sources.
WAVE_SOURCES = frozenset({"ripples", "waves"})


@dataclass(frozen=True)
class PatternSettings:
    """The scene-wide settings that patterns read (``global_settings``): how many wave
    sources ripples and waves sum, and the noise generator of every pattern (and
    fog) that names none of its own (POV-Ray's GetNoiseGen)."""

    number_of_waves: int = NUMBER_OF_WAVES
    noise_generator: int = NOISE_GENERATOR

    @classmethod
    def of(cls, settings) -> "PatternSettings":
        """The pattern settings of a ``ddrlang.scene.Settings``."""
        return cls(int(settings.number_of_waves), int(settings.noise_generator))

    def completed(self, kind: str, params: Mapping) -> Mapping:
        """``params`` of a ``kind`` pattern with the scene's settings where it has
        none (``params`` itself when the defaults apply)."""
        extra: dict = {}
        if kind in WAVE_SOURCES and self.number_of_waves != NUMBER_OF_WAVES:
            extra["number_of_waves"] = self.number_of_waves
        if self.noise_generator != NOISE_GENERATOR and "noise_generator" not in params:
            extra["noise_generator"] = float(self.noise_generator)
        return {**params, **extra} if extra else params


#: The settings of a scene whose global_settings change none of them.
DEFAULT_SETTINGS = PatternSettings()
