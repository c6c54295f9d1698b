"""``julia_fractal { <c> quaternion | hypercomplex sqr | cube | reciprocal ... }``: POV-Ray
3.7's fractal.cpp, quatern.cpp and hcmplx.cpp.

The 3-D slice of a 4-D Julia set: the points ``(x, y, z, w)``, ``w`` on the slice,
whose iteration ``q -> f(q) + c`` stays within the escape radius for
``max_iteration`` steps.  A ray is marched through the set's bounding sphere (radius
``min(1 + |c|, 2)`` for quaternions, 4 for hypercomplex numbers) by steps of a
distance estimate, never shorter than ``1 / precision``, until the point's side
changes; the step is then halved to ``1e-7`` (the compiled loop of
``_julia_kernel``).  The hit is the inside end of the last interval, and its normal
is the gradient of the iterate's norm there (CalcNormal).  As in POV-Ray, a fractal
reports its first hit only, unless it is a CSG part or clipped (:meth:`as_region_part`):
a shadow ray that starts just inside it then sees nothing of it.
"""
from __future__ import annotations


import numpy as np

from renderer.shapes.base import HitList, Shape, Transformed, box_bounds, box_sphere, register

#: fractal.cpp's Fractal_Tolerance: the end of the halving, and the slack on the radius.
FRACTAL_TOLERANCE = 1e-7
#: The most hits along a ray kept for a CSG part (POV-Ray keeps all of them).
MOST_HITS = 16
_RULES = {("quaternion", "sqr"): 0, ("quaternion", "cube"): 1, ("hypercomplex", "sqr"): 2,
          ("hypercomplex", "cube"): 3, ("hypercomplex", "reciprocal"): 4}


@register("julia_fractal")
class JuliaFractal(HitList, Transformed, Shape):
    """A julia_fractal in its object space (Fractal: Julia_Parm, Slice, SliceDist,
    Num_Iterations, Precision)."""

    most_hits = MOST_HITS

    def __init__(self, params, to_world: np.ndarray, every_hit: bool = False):
        self._to_world = to_world
        self._set_transform(to_world)
        self.params = params
        self.every_hit = every_hit
        self.rule = _RULES[params["algebra"], params["function"]]
        self.julia = np.asarray(params["julia"], dtype=np.float64)
        self.slice = np.asarray(params["slice"], dtype=np.float64)
        self.slice_distance = float(params["slice_distance"])
        self.iterations = int(params["max_iteration"])
        self.precision = float(params["precision"])
        if params["algebra"] == "quaternion":  # Compute_BBox
            radius = min(1.0 + float(np.sqrt(self.julia @ self.julia)) + FRACTAL_TOLERANCE, 2.0)
            self.exit_value = radius * radius + FRACTAL_TOLERANCE
        else:
            radius, self.exit_value = 4.0, 16.0
        self.radius = radius
        self.radius2 = radius * radius

    @classmethod
    def create(cls, params, to_world):
        return cls(params, to_world)

    def as_region_part(self) -> JuliaFractal:
        return JuliaFractal(self.params, self._to_world, every_hit=True)

    def bounds(self):
        reach = np.full(3, self.radius)
        return box_bounds(self._to_world, -reach, reach)

    def bounding_sphere(self):
        reach = np.full(3, self.radius)
        return box_sphere(self._to_world, -reach, reach)

    def _set(self):
        """The iteration's arguments the kernels share."""
        return self.julia, self.slice, self.slice_distance, self.iterations, self.exit_value

    def _hits(self, origin, direction):
        from renderer.shapes import _julia_kernel
        p, d = self._ray_to_object(origin, direction)
        depths = _julia_kernel.march(
            self.rule, np.ascontiguousarray(p), np.ascontiguousarray(d), *self._set(),
            self.precision, self.radius2, self.every_hit, MOST_HITS if self.every_hit else 1)
        return depths, np.zeros(depths.shape, dtype=np.int8)

    def normal(self, point, part):
        from renderer.shapes import _julia_kernel
        local = np.ascontiguousarray(self._point_to_object(point))
        return self._normal_to_world(_julia_kernel.normals(self.rule, local, *self._set()))

    def contains(self, point):
        from renderer.shapes import _julia_kernel
        local = np.ascontiguousarray(self._point_to_object(point))
        return _julia_kernel.contains(self.rule, local, *self._set())
