"""Scene shapes built without a parser: what the evaluator's entries return,
for the renderer's tests (test_render, test_shapes)."""
import numpy as np

from ddrlang import fonts, prisms
from ddrlang.scene import Function, FunctionCall, FunctionParameter, ShapeSpec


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


def cone(base, base_radius, cap, cap_radius, open=False) -> ShapeSpec:
    return ShapeSpec("cone", {"base": vector(base), "base_radius": float(base_radius),
                              "cap": vector(cap), "cap_radius": float(cap_radius), "open": open})


def disc(center, normal, radius, hole=0.0) -> ShapeSpec:
    normal = vector(normal)
    return ShapeSpec("disc", {"center": vector(center), "normal": normal / np.linalg.norm(normal),
                              "radius": float(radius), "hole": float(hole)})


def torus(major, minor) -> ShapeSpec:
    return ShapeSpec("torus", {"major": float(major), "minor": float(minor)})


def quadric(squares, mixed, linear, constant) -> ShapeSpec:
    return ShapeSpec("quadric", {"squares": vector(squares), "mixed": vector(mixed),
                                 "linear": vector(linear), "constant": float(constant)})


def poly(order, terms: dict) -> ShapeSpec:
    """A poly from ``{(i, j, k): coefficient of x^i y^j z^k}``, in POV-Ray's term order."""
    powers = [(i, j, k) for i in range(order, -1, -1) for j in range(order - i, -1, -1)
              for k in range(order - i - j, -1, -1)]
    return ShapeSpec("poly", {"order": float(order),
                              "coefficients": vector([terms.get(t, 0.0) for t in powers])})


def polygon(points) -> ShapeSpec:
    return ShapeSpec("polygon", {"points": vector(points)})


def superellipsoid(e, n) -> ShapeSpec:
    return ShapeSpec("superellipsoid", {"power": vector([2.0 / e, e / n, 2.0 / n])})


def lathe(spline, points) -> ShapeSpec:
    return ShapeSpec("lathe", {"spline": spline, "points": vector(points)})


def sor(points, open=False) -> ShapeSpec:
    return ShapeSpec("sor", {"points": vector(points), "open": open})


def blob(threshold, spheres=(), cylinders=()) -> ShapeSpec:
    """A blob of ``(centre, radius, strength)`` spheres and ``(base, apex, radius,
    strength)`` cylinders, as the evaluator leaves them."""
    rows = []
    for centre, radius, strength in spheres:
        rows.append((False, centre, [0.0, 0.0, 0.0], radius, strength, 0.0))
    for base, apex, radius, strength in cylinders:
        axis = vector(apex) - vector(base)
        length = float(np.linalg.norm(axis))
        rows.append((True, base, axis / length, radius, strength, length))
    return ShapeSpec("blob", {
        "threshold": float(threshold), "cylinder": np.array([r[0] for r in rows]),
        "centre": vector([r[1] for r in rows]), "axis": vector([r[2] for r in rows]),
        "radius2": vector([r[3] ** 2 for r in rows]), "strength": vector([r[4] for r in rows]),
        "length": vector([r[5] for r in rows]), "transform": np.array([np.eye(4)] * len(rows))})


def height_field_image() -> str:
    """A 13x9 16-bit grey PNG of smooth hills, written once to a temporary folder."""
    import atexit
    import shutil
    import tempfile

    import OpenImageIO as oiio
    folder = tempfile.mkdtemp(prefix="ddrc-hf-")
    atexit.register(shutil.rmtree, folder, True)
    path = f"{folder}/hills.png"
    z, x = np.mgrid[0:9, 0:13]
    hills = 0.5 + 0.3 * np.sin(0.7 * x) * np.cos(0.9 * z) + 0.15 * np.sin(0.3 * x * z)
    pixels = np.round(hills * 65535.0).astype(np.uint16)
    out = oiio.ImageOutput.create(path)
    out.open(path, oiio.ImageSpec(13, 9, 1, oiio.UINT16))
    out.write_image(pixels)
    out.close()
    return path


HILLS = height_field_image()

def bicubic_patch(points, flatness, u_steps, v_steps) -> ShapeSpec:
    return ShapeSpec("bicubic_patch", {"points": vector(points), "flatness": float(flatness),
                                       "u_steps": int(u_steps), "v_steps": int(v_steps)})


def prism(sweep, spline, height1, height2, points) -> ShapeSpec:
    return ShapeSpec("prism", prisms.shape_params(vector(points), spline, sweep,
                                                  float(height1), float(height2)))


def text(font, string, thickness, offset=(0.0, 0.0, 0.0)) -> ShapeSpec:
    return ShapeSpec("text", fonts.layout(fonts.load(f"/usr/share/povray-3.7/include/{font}"),
                                          string, float(thickness), vector(offset)))


#: The settings a shape of functions carries (global_settings' defaults).
DEFAULT_PATTERN_SETTINGS = {"number_of_waves": 10, "noise_generator": 2}


def isosurface(function: Function, lower, upper, max_trace=1) -> ShapeSpec:
    """An isosurface of ``function`` in the box ``[lower, upper]``, POV-Ray's defaults
    otherwise."""
    return ShapeSpec("isosurface", {
        "function": function, "container": "box", "corner1": vector(lower),
        "corner2": vector(upper), "center": vector([0, 0, 0]), "radius": 1.0,
        "threshold": 0.0, "accuracy": 0.001, "max_gradient": 4.0, "max_trace": max_trace,
        "open": False, **DEFAULT_PATTERN_SETTINGS})


def julia_fractal(julia, algebra="quaternion", function="sqr", iterations=8,
                  precision=15.0) -> ShapeSpec:
    """A julia_fractal on POV-Ray's default slice (w = 0)."""
    return ShapeSpec("julia_fractal", {
        "julia": vector(julia), "algebra": algebra, "function": function,
        "max_iteration": iterations, "precision": 1.0 / precision,
        "slice": vector([0, 0, 0, 1]), "slice_distance": 0.0})


def parametric(functions, u_range, v_range, accuracy=0.05) -> ShapeSpec:
    """A parametric surface of ``functions`` (of u, v) in POV-Ray's default box."""
    return ShapeSpec("parametric", {
        "functions": functions, "u_range": u_range, "v_range": v_range,
        "container": "box", "corner1": vector([-1, -1, -1]), "corner2": vector([1, 1, 1]),
        "center": vector([0, 0, 0]), "radius": 1.0, "accuracy": accuracy, "max_gradient": 1.0,
        "precompute_depth": 0, "precompute": (False, False, False), **DEFAULT_PATTERN_SETTINGS})


def _quadratic_function(weights, constant) -> Function:
    """``sum w * a * b + constant`` over ``((w, a, b), ...)`` of x, y, z by index."""
    axes = [FunctionParameter(i, name) for i, name in enumerate("xyz")]
    body = constant
    for weight, a, b in weights:
        body = FunctionCall("+", (body, FunctionCall("*", (weight, FunctionCall(
            "*", (axes[a], axes[b]))))))
    return Function(("x", "y", "z"), body)


QUARTIC_TEXT = "quartic { <" + ", ".join(["1"] + ["0"] * 33 + ["-1"]) + "> }"

#: Every shape kind the grammar has: (the smallest scene text that makes one,
#: a ShapeSpec of that kind with parameters that are not round numbers).
ONE_OF_EACH = {
    "sphere": ("sphere { 0, 1 }", sphere([0.2, 0.5, -0.3], 1.1)),
    "plane": ("plane { y, 0 }", plane([0.0, 0.6, 0.8], -0.4)),
    "box": ("box { 0, 1 }", box([-1.0, -0.5, -0.7], [0.8, 1.2, 0.4])),
    "cylinder": ("cylinder { 0, y, 1 }", cylinder([0.1, -0.8, 0.2], [-0.3, 0.9, 0.5], 0.6)),
    "triangle": ("triangle { 0, x, y }",
                 triangle([-1.0, -0.8, 0.3], [1.1, -0.4, -0.2], [0.2, 1.0, 0.1])),
    "cone": ("cone { 0, 1, y, 0.5 }", cone([0.1, -0.8, 0.2], 0.7, [-0.3, 0.9, 0.5], 0.2)),
    "disc": ("disc { 0, y, 1, 0.5 }", disc([0.2, -0.1, 0.3], [0.3, 1.0, -0.4], 1.3, 0.35)),
    "torus": ("torus { 1, 0.25 }", torus(1.15, 0.4)),
    "quadric": ("quadric { <1, 1, 1>, 0, 0, -1 }",
                quadric([1.0, 0.6, 1.4], [0.3, -0.2, 0.1], [0.2, 0.0, -0.3], -1.1)),
    "poly": (QUARTIC_TEXT, poly(4, {(4, 0, 0): 1.0, (0, 4, 0): 0.8, (0, 0, 4): 1.2,
                                    (1, 1, 0): 0.3, (0, 0, 1): 0.2, (0, 0, 0): -1.1})),
    "mesh": ("mesh { triangle { 0, x, y } smooth_triangle { 0, z, x, y, y, x } }",
             ShapeSpec("mesh", {"corners": vector([[[-1.0, -0.8, 0.3], [1.1, -0.4, -0.2],
                                                    [0.2, 1.0, 0.1]],
                                                   [[-1.0, -0.8, 0.3], [0.9, 0.7, 0.4],
                                                    [0.2, 1.0, 0.1]]]),
                                "normals": vector([[[0, 0, 1]] * 3, [[0.6, 0, 0.8], [0, 0.6, 0.8],
                                                                     [0, 0, 1]]]),
                                "smooth": np.array([False, True]), "single": True})),
    "polygon": ("polygon { 4, <0, 0>, <1, 0>, <0, 1>, <0, 0> }",
                polygon([[x, y, 0.2 + 0.1 * x - 0.05 * y] for x, y in
                         ((-1.2, -1.0), (1.3, -0.9), (1.1, 1.2), (-0.2, 0.4), (-1.0, 1.1),
                          (-1.2, -1.0))])),
    "superellipsoid": ("superellipsoid { <0.5, 0.5> }", superellipsoid(0.35, 1.4)),
    "lathe": ("lathe { 3, <0, 0>, <1, 1>, <0, 2> }",
              lathe("cubic", [[0.2, -1.3], [0.1, -1.0], [1.2, -0.5], [0.5, 0.3], [1.1, 1.0],
                              [0.0, 1.2], [0.3, 1.5]])),
    "sor": ("sor { 4, <0, 0>, <1, 1>, <0.5, 2>, <1, 3> }",
            sor([[0.0, -1.6], [0.6, -1.1], [1.2, -0.4], [0.5, 0.3], [0.9, 1.0], [0.2, 1.5]])),
    "blob": ("blob { sphere { 0, 1, 1 } }",
             blob(0.55, spheres=[([-0.5, 0.1, 0.0], 1.1, 1.0), ([0.6, 0.0, 0.3], 0.9, 1.5),
                                 ([0.0, 0.5, -0.2], 0.5, -0.8)],
                  cylinders=[([-1.0, -0.6, 0.0], [1.0, -0.4, 0.5], 0.6, 1.2)])),
    "height_field": (f'height_field {{ "{HILLS}" }}',
                     ShapeSpec("height_field", {"image": HILLS, "smooth": True,
                                                "water_level": 0.0})),
    "prism": ("prism { 0, 1, 4, <0, 0>, <1, 0>, <0, 1>, <0, 0> }",
              prism("linear_sweep", "cubic_spline", -0.7, 0.9,
                    [[0.1, 1.3], [1.2, 0.6], [0.8, -0.9], [-0.6, -1.1], [-1.3, 0.3], [0.1, 1.3],
                     [1.2, 0.6], [0.8, -0.9]])),
    "text": ('text { ttf "timrom.ttf" "a" 1, 0 }', text("timrom.ttf", "Rg%", 0.65, (0.1, 0, 0))),
    "isosurface": ("isosurface { function { x * x + y * y + z * z - 1 } }",
                   isosurface(_quadratic_function(((1.0, 0, 0), (0.8, 1, 1), (1.3, 2, 2),
                                                   (0.3, 0, 2)), -1.1),
                              [-1.3, -1.4, -1.2], [1.3, 1.4, 0.6], max_trace=3)),
    "julia_fractal": ("julia_fractal { <-0.083, 0, -0.83, -0.025> }",
                      julia_fractal([-0.083, 0.0, -0.83, -0.025])),
    "parametric": ("parametric { function { u } function { v } function { 0 } <0, 0>, <1, 1> }",
                   parametric((_quadratic_function(((0.5, 0, 1),), 0.1),
                               _quadratic_function(((0.8, 1, 1),), -0.3),
                               _quadratic_function(((0.6, 0, 0),), -0.2)),
                              (-0.9, 0.9), (-0.8, 0.8))),
    "bicubic_patch": ("bicubic_patch { type 1 " + ", ".join(
        f"<{i}, {j}, 0>" for i in range(4) for j in range(4)) + " }",
                      bicubic_patch([[[i - 1.5, j - 1.4, 0.3 * (i - 1.5) * (j - 1.5)]
                                      for j in range(4)] for i in range(4)], 0.01, 4, 3)),
}
