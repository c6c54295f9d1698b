"""The registry of pattern functions by keyword."""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from renderer.vectors import take_rows

#: ``f(points (n, 3), params) -> (n,) values``
PatternFunction = Callable[[np.ndarray, Mapping], np.ndarray]

#: keyword -> pattern function (``ddrlang.scene.Pattern.kind``)
PATTERNS: dict[str, PatternFunction] = {}


#: ``uv_of(points (n, 3), shapes (n,), parts (n,)) -> (n, 3)`` points ``(u, v, 0)``: the
#: uv coordinates of hits on the shapes' parts (the tracer's ShapeSet.uv_points)
UVFunction = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Surface:
    """Where a batch of hit points lie on their objects, for the patterns that read more
    than the point (:data:`READS_SURFACE`, POV-Ray's Intersection): the hit points in
    world space and the normals there, ``(n, 3)`` each (the shading normal, turned
    towards the ray), the shape each hit is on and its part there (a mesh's triangle),
    ``(n,)`` each (None for a normal's patterns, which read the normal alone); the uv
    coordinates are computed only when a pattern asks (:meth:`uv`)."""

    points: np.ndarray
    normals: np.ndarray
    shapes: np.ndarray | None = None
    parts: np.ndarray | None = None
    uv_of: UVFunction | None = None

    def taken(self, rows: np.ndarray) -> "Surface":
        """The surface at the points ``rows`` only."""
        return Surface(take_rows(self.points, rows), take_rows(self.normals, rows),
                       None if self.shapes is None else self.shapes[rows],
                       None if self.parts is None else self.parts[rows], self.uv_of)

    def uv(self) -> np.ndarray:
        """``(n, 3)`` points ``(u, v, 0)``: where POV-Ray's UVCoord puts the hits."""
        return self.uv_of(self.points, self.shapes, self.parts)


#: ``f(points (n, 3), params, surface | None, settings) -> (n,) values``
SurfacePatternFunction = Callable[[np.ndarray, Mapping, "Surface | None", "PatternSettings"],
                                  np.ndarray]
#: keyword -> the patterns given the surface at their points (None where there is
#: none: a sky, a function): slope, and pigment_pattern for its pigment
SURFACE_PATTERNS: dict[str, SurfacePatternFunction] = {}
#: The patterns whose values depend on the surface (the tracer then gives it): slope
#: (the normal), and the pigments that place their entries by where on its object a hit
#: is: ``uv_mapping`` (its one entry at the uv coordinates) and the textures of a mesh's
#: triangles (``mesh_textures``, by the triangle)
READS_SURFACE = frozenset({"slope", "uv_mapping", "mesh_textures"})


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
#: POV-Ray's adc_bailout when global_settings gives none.
ADC_BAILOUT = 1.0 / 255.0
#: The patterns that sum ``number_of_waves`` wave sources.
WAVE_SOURCES = frozenset({"ripples", "waves"})


@dataclass(frozen=True)
class PatternSettings:
    """The scene-wide settings that patterns read (``global_settings``): how many wave
    sources ripples and waves sum, the noise generator of every pattern (and fog)
    that names none of its own (POV-Ray's GetNoiseGen), and ``adc_bailout``, below
    which a mesh's triangle texture is left out (ComputeTextureColour)."""

    number_of_waves: int = NUMBER_OF_WAVES
    noise_generator: int = NOISE_GENERATOR
    adc_bailout: float = ADC_BAILOUT

    @classmethod
    def of(cls, settings) -> "PatternSettings":
        """The pattern settings of a ``ddrlang.scene.Settings``."""
        return cls(int(settings.number_of_waves), int(settings.noise_generator),
                   float(settings.adc_bailout))

    @classmethod
    def of_shape(cls, params: Mapping) -> "PatternSettings":
        """The settings a shape of functions carries in its ``params`` (a height field's,
        an isosurface's, a parametric's): those the scene had read before the shape."""
        return cls(int(params["number_of_waves"]), int(params["noise_generator"]))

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
