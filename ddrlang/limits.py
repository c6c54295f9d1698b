"""The ranges of the numbers a scene gives, inside which POV-Ray's geometry and
ddrc's arithmetic stay finite (docs/limits.md, "Numbers").

A coordinate squared, times another, stays far inside float64 at these sizes; a
pixel is a product of a few finish amounts and colours, and a ray's weight a
product of reflections, one per bounce.  The evaluator checks each number where
it is used and reports one out of range at its position.
"""
from __future__ import annotations

#: Positions, sizes, radii, distances, translations, scale factors: at most this in magnitude.
COORDINATE_LIMIT = 1e15
#: A scale factor other than 0 (which POV-Ray replaces by 1): at least this in magnitude.
SMALLEST_SCALE = 1e-15
#: What an object's transforms may compose to: no entry of the matrix or its
#: inverse above this in magnitude.
TRANSFORM_LIMIT = 1e30
#: Finish amounts and exponents, fade_power, and colour components.
AMOUNT_LIMIT = 1e6
#: The product of the reflections along the deepest path (reflection ^ max_trace_level).
REFLECTION_PRODUCT_LIMIT = 1e30
