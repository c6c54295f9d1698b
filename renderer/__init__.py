"""renderer: Scene -> PixelExpressions (a symbolic ray tracer), evaluation, image output."""
from renderer.render import render

__all__ = ["render"]
