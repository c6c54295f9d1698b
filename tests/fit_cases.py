"""Hand-built fitting problems: Scene symbol tables and PixelExpressions made directly.

A case lists its colours (name, value, role, lock, weight) and, per picture
region, the monomials that light it with their coefficient ramps; the
renderer is not involved, so each stiff or extreme situation can be set up
exactly.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ddrlang.scene import Camera, ColorSymbol, Scene, Settings
from renderer.expressions import PixelExpressions, Symbol


def colour(name, value, role="pigment", *, locked=False, weight=1.0, declared=True):
    """A symbol spec: declared variables by default, ``declared=False`` for a constant."""
    return dict(key=name, name=name if declared else None, value=np.array(value, dtype=float) * np.ones(3),
                role=role, locked=locked, weight=weight, declared=declared)


def build(colours, regions, width=64, height=48):
    """(expressions, scene) for ``colours`` (list of ``colour`` specs) and ``regions``.

    ``regions`` is a list of ``(pixel_indices, terms)``; ``terms`` a list of
    ``(monomial as a tuple of colour names, coefficient)`` where the
    coefficient is a float or an array over the region's pixels.  Every pixel
    not in a region is black.
    """
    symbols = []
    for i, spec in enumerate(colours):
        symbols.append(ColorSymbol(id=i, value=spec["value"], name=spec["name"],
                                   declared=spec["declared"], roles={spec["role"]},
                                   locked=spec["locked"], weight=spec["weight"]))
    index = {spec["key"]: i for i, spec in enumerate(colours)}
    monomials: list[tuple[int, ...]] = []
    rows, cols, data = [], [], []
    for pixels, terms in regions:
        pixels = np.asarray(pixels)
        for names, coefficient in terms:
            mono = tuple(sorted(index[n] for n in names))
            if mono not in monomials:
                monomials.append(mono)
            k = monomials.index(mono)
            rows.append(pixels)
            cols.append(np.full(len(pixels), k))
            data.append(np.broadcast_to(np.asarray(coefficient, dtype=float), pixels.shape))
    A = sp.csr_matrix((np.concatenate(data), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(width * height, len(monomials)))
    used = sorted({s for m in monomials for s in m})
    renumber = {s: c for c, s in enumerate(used)}
    expressions = PixelExpressions(
        width=width, height=height, symbols=tuple(Symbol.of(symbols[s]) for s in used),
        monomials=[tuple(renumber[s] for s in m) for m in monomials], coefficients=A)
    camera = Camera(np.zeros(3), np.array([0, 0, 1.0]), np.array([1.33, 0, 0]), np.array([0, 1.0, 0]))
    scene = Scene(camera=camera, lights=[], objects=[], background=None, settings=Settings(),
                  symbols=symbols, colors={s.name: s for s in symbols if s.declared},
                  width=width, height=height)
    return expressions, scene


def ramp(n, low, high):
    """``n`` coefficients from ``low`` to ``high``: shading across a region."""
    return np.linspace(low, high, n)


def spheres_case(width=64, height=48, light=1.3, red=(0.95, 0.02, 0.02)):
    """A light on two surfaces and a floor reflecting both (monomials L*C and L*C1*C2)."""
    n = width * height
    pixels = np.arange(n)
    left, right = pixels[: n // 3], pixels[n // 3: 2 * n // 3]
    floor = pixels[2 * n // 3:]
    colours = [colour("Lamp", light, "light"), colour("Red", red),
               colour("Green", (0.03, 0.9, 0.05)), colour("Floor", 0.5),
               colour("amb", 1.0, "ambient_light", declared=False)]
    regions = [
        (left, [(("Lamp", "Red"), ramp(len(left), 0.05, 0.95)), (("amb", "Red"), 0.1)]),
        (right, [(("Lamp", "Green"), ramp(len(right), 0.1, 0.9)), (("amb", "Green"), 0.1)]),
        (floor, [(("Lamp", "Floor"), ramp(len(floor), 0.2, 0.7)), (("amb", "Floor"), 0.1),
                 (("Lamp", "Floor", "Red"), 0.15), (("Lamp", "Floor", "Green"), 0.1)]),
    ]
    return build(colours, regions, width, height)


def dense_jacobian(problem, z):
    """(N*3, 3V) by central differences of problem.pixels."""
    columns = []
    for j in range(z.size):
        step = np.zeros(z.size)
        step[j] = 1e-6
        plus = problem.pixels(z + step.reshape(z.shape))
        minus = problem.pixels(z - step.reshape(z.shape))
        columns.append(((plus - minus) / 2e-6).ravel())
    return np.stack(columns, axis=1)
