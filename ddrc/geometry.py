"""The geometry ddrc reads scenes with: the renderer's (renderer.geometry), loaded at
the first ``trace`` or ``inside`` a scene calls, so that reading a scene without them
(a bad scene's error report above all) does not wait for the renderer's import."""
from __future__ import annotations


class RendererGeometry:
    """:class:`ddrlang.scene.Geometry` by :class:`renderer.geometry.ShapeGeometry`,
    made when first asked."""

    def __init__(self):
        self._geometry = None

    def _loaded(self):
        if self._geometry is None:
            from renderer.geometry import ShapeGeometry
            self._geometry = ShapeGeometry()
        return self._geometry

    def trace(self, objects, start, direction):
        return self._loaded().trace(objects, start, direction)

    def inside(self, region, point):
        return self._loaded().inside(region, point)

    def function_internals(self, number_of_waves, noise_generator):
        return self._loaded().function_internals(number_of_waves, noise_generator)
