"""renderer: Scene -> PixelExpressions (a symbolic ray tracer), evaluation, image output."""
