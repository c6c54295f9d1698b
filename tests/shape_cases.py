"""Scene shapes built without a parser: what the evaluator's entries return,
for the renderer's tests (test_render, test_shapes)."""
import numpy as np

from ddrlang.scene import ShapeSpec


def vector(v) -> np.ndarray:
    return np.asarray(v, dtype=np.float64)


def sphere(center, radius) -> ShapeSpec:
    return ShapeSpec("sphere", {"center": vector(center), "radius": float(radius)})


def plane(normal, distance) -> ShapeSpec:
    return ShapeSpec("plane", {"normal": vector(normal), "distance": float(distance)})


def box(corner1, corner2) -> ShapeSpec:
    return ShapeSpec("box", {"corner1": vector(corner1), "corner2": vector(corner2)})


def cylinder(base, cap, radius, open=False) -> ShapeSpec:
    return ShapeSpec("cylinder", {"base": vector(base), "cap": vector(cap),
                                  "radius": float(radius), "open": open})


def triangle(a, b, c) -> ShapeSpec:
    return ShapeSpec("triangle", {"a": vector(a), "b": vector(b), "c": vector(c)})


#: Every shape kind the grammar has: (the smallest scene text that makes one,
#: a ShapeSpec of that kind with parameters that are not round numbers).
ONE_OF_EACH = {
    "sphere": ("sphere { 0, 1 }", sphere([0.2, 0.5, -0.3], 1.1)),
    "plane": ("plane { y, 0 }", plane([0.0, 0.6, 0.8], -0.4)),
    "box": ("box { 0, 1 }", box([-1.0, -0.5, -0.7], [0.8, 1.2, 0.4])),
    "cylinder": ("cylinder { 0, y, 1 }", cylinder([0.1, -0.8, 0.2], [-0.3, 0.9, 0.5], 0.6)),
    "triangle": ("triangle { 0, x, y }",
                 triangle([-1.0, -0.8, 0.3], [1.1, -0.4, -0.2], [0.2, 1.0, 0.1])),
    "mesh": ("mesh { triangle { 0, x, y } smooth_triangle { 0, z, x, y, y, x } }",
             ShapeSpec("mesh", {"corners": vector([[[-1.0, -0.8, 0.3], [1.1, -0.4, -0.2],
                                                    [0.2, 1.0, 0.1]],
                                                   [[-1.0, -0.8, 0.3], [0.9, 0.7, 0.4],
                                                    [0.2, 1.0, 0.1]]]),
                                "normals": vector([[[0, 0, 1]] * 3, [[0.6, 0, 0.8], [0, 0.6, 0.8],
                                                                     [0, 0, 1]]]),
                                "smooth": np.array([False, True]), "single": True})),
}
