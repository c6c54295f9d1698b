"""A pattern pigment's colours as weights: POV-Ray's Compute_Pigment, linear in its colours.

At a point, POV-Ray evaluates the pattern, applies frequency, phase and the wave
(``Evaluate_TPat``), finds the two map entries around the value
(``Search_Blend_Map``) and mixes their colours, ``prev + f (cur - prev)``
(``source/backend/texture/pigment.cpp``).  Each entry is a colour or a nested
pigment evaluated at the same point in the parent's pattern space; so the colour
at a point is ``sum_j w_j leaf_j`` over the pigment's leaf colours
(``PatternPigment.leaves()``), with weights that depend on geometry alone.
:func:`leaf_weights` computes them.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from ddrlang.scene import EPSILON, Normal, PatternPigment
from renderer.patterns.geometric import triangle_wave
from renderer.patterns.image_map import image_map_weights, material_map_weights
from renderer.patterns.noise import turbulence_warp
from renderer.patterns.noisy import OWN_TURBULENCE
from renderer.patterns.warps import warped
from renderer.patterns.registry import (DEFAULT_SETTINGS, PATTERNS, READS_SURFACE,
                                        SURFACE_PATTERNS, PatternSettings, Surface)
from renderer.patterns import surface as _surface  # noqa: F401  (registers slope)
from renderer.vectors import GREY

#: POV-Ray's modulus after frequency and phase: a value of exactly 1 stays 1.
FREQUENCY_MODULUS = 1.00001
#: Pigments that mix their entries without a pattern function of their own.
MIXES = frozenset({"average"})
#: Pigments whose function gives their leaves' weights at once (an image's colours, a
#: material_map's textures).
COLOUR_PATTERNS = {"image_map": image_map_weights, "material_map": material_map_weights}
#: Pigments that place their entries by where on its object a hit is (they read the
#: :class:`Surface`): ``uv_mapping`` (its one entry at the uv coordinates) and the textures
#: of a mesh's triangles.
SURFACE_MIXES = frozenset({"uv_mapping", "mesh_textures"})
#: Pigments that weight their entries without a pattern value (:func:`_placed_weights`).
PLACED = MIXES | frozenset(COLOUR_PATTERNS) | SURFACE_MIXES


def cycloidal(value: np.ndarray) -> np.ndarray:
    """POV-Ray's cycloidal: ``sin(2 pi value)``, computed its way."""
    positive = np.sin(((value - np.floor(value)) * 50000.0) / 50000.0 * (2.0 * np.pi))
    negative = -np.sin(((0.0 - (value + np.floor(0.0 - value))) * 50000.0) / 50000.0
                       * (2.0 * np.pi))
    return np.where(value >= 0.0, positive, negative)


def waved(value: np.ndarray, pigment: PatternPigment) -> np.ndarray:
    """The pattern's value after frequency, phase and wave (the end of Evaluate_TPat)."""
    if pigment.frequency != 0.0:
        value = np.fmod(value * pigment.frequency + pigment.phase, FREQUENCY_MODULUS)
    value = np.where(value < 0.0, value - np.floor(value), value)
    wave = pigment.wave
    if wave == "ramp":
        return value
    if wave == "sine":
        return (1.0 + cycloidal(value)) * 0.5
    if wave == "triangle":
        return triangle_wave(value)
    if wave == "scallop":
        return np.abs(cycloidal(value * 0.5))
    if wave == "cubic":
        return value * value * ((-2.0 * value) + 3.0)
    return np.power(value, pigment.exponent)  # poly


def blend_map_search(value: np.ndarray, entry_values: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """POV-Ray's Search_Blend_Map at each value: the indices of the entries before
    and at it, and the value's place between them (1 where they are the same entry):
    at or above the last entry, the last; else the first entry ``c`` whose value is
    not below it, and the one before it."""
    n, m = len(value), len(entry_values)
    last = value >= entry_values[-1]
    if np.all(entry_values[1:] >= entry_values[:-1]):  # a sorted map: a binary search
        first_not_below = np.searchsorted(entry_values, value, side="left")
    else:  # POV-Ray's scan from the first entry, whatever the order
        first_not_below = np.argmax(value[:, None] <= entry_values[None, :], axis=1)
    current = np.where(last, m - 1, np.minimum(first_not_below, m - 1))
    previous = np.where(last | (current == 0) | (value == entry_values[current]),
                        current, current - 1)
    mixed = previous != current
    span = entry_values[current] - entry_values[previous]
    fraction = np.ones(n)
    np.divide(value - entry_values[previous], span, out=fraction, where=mixed)
    return previous, current, fraction


def entry_weights(value: np.ndarray, entry_values: np.ndarray) -> np.ndarray:
    """``(n, m)`` weights of the ``m`` map entries at the values (Search_Blend_Map),
    the entry at a value mixed with the one before it by the value's place."""
    previous, current, fraction = blend_map_search(value, entry_values)
    weights = np.zeros((len(value), len(entry_values)))
    rows = np.arange(len(value))
    weights[rows, previous] = 1.0 - fraction  # zero where previous is current
    weights[rows, current] += fraction
    return weights


def pattern_values(kind: str, points: np.ndarray, params,
                   settings: PatternSettings = DEFAULT_SETTINGS,
                   surface: Surface | None = None) -> np.ndarray:
    """The pattern ``kind`` at the points (PATTERNS, or SURFACE_PATTERNS given the
    ``surface`` there), with the scene's ``settings`` where its ``params`` give none."""
    if kind in SURFACE_PATTERNS:
        return SURFACE_PATTERNS[kind](points, params, surface, settings)
    return PATTERNS[kind](points, settings.completed(kind, params))


def drawn(kind: str) -> bool:
    """Whether the renderer draws the pattern ``kind`` (a function of PATTERNS, a mix or
    a colour pattern)."""
    return kind in PATTERNS or kind in SURFACE_PATTERNS or kind in PLACED


def reads_surface(pigment: PatternPigment) -> bool:
    """Whether the pigment's pattern, or one nested in it, reads the surface
    (READS_SURFACE): the tracer then gives it a :class:`Surface`."""
    return any(p.pattern.kind in READS_SURFACE for p in pigment.patterns())


def average_weights(n: int, entry_values: np.ndarray) -> np.ndarray:
    """``average``: every entry weighted by its value over their float32 total."""
    total = np.float32(0.0)
    for v in entry_values:
        total = np.float32(total + np.float32(v))
    return np.broadcast_to(entry_values / float(total), (n, len(entry_values)))


def pigment_pattern(points: np.ndarray, params, surface: Surface | None,
                    settings: PatternSettings) -> np.ndarray:
    """POV-Ray's pigment_pattern: the grey (0.297 r + 0.589 g + 0.114 b) of its pigment
    at the points (on the ``surface`` there, in a scene of ``settings``), its colours at
    their render-time values (``params["values"]``)."""
    pigment, values = params["pigment"], params["values"] @ GREY
    if not isinstance(pigment, PatternPigment):
        return np.full(len(points), float(values[0]))
    return leaf_weights(pigment, points, settings, surface) @ values


SURFACE_PATTERNS["pigment_pattern"] = pigment_pattern


def pattern_points(pigment: PatternPigment | Normal, points: np.ndarray) -> np.ndarray:
    """The points of the pigment's (or normal's) parent's space in its pattern's own:
    its transform and warps, then POV-Ray's classic turbulence, the last warp
    (Warp_EPoint)."""
    to_pattern = pigment.to_pattern
    local = points @ to_pattern[:3, :3].T + to_pattern[:3, 3]
    if pigment.warps:
        local = warped(local, pigment.warps)
    kind, params = pigment.pattern.kind, pigment.pattern.params
    if "turbulence" in params and kind not in OWN_TURBULENCE:
        local = turbulence_warp(local, params["turbulence"], int(params.get("octaves", 6)),
                                float(params.get("omega", 0.5)), float(params.get("lambda", 2.0)))
    return local


def pattern_value(pigment: PatternPigment, local: np.ndarray,
                  settings: PatternSettings = DEFAULT_SETTINGS,
                  surface: Surface | None = None) -> np.ndarray:
    """The pigment's pattern at points of its own space (:func:`pattern_points`),
    after its frequency, phase and wave: POV-Ray's Evaluate_TPat."""
    return waved(pattern_values(pigment.pattern.kind, local, pigment.pattern.params,
                                settings, surface), pigment)


def mesh_texture_weights(local: np.ndarray, params, triangle: np.ndarray, n_textures: int,
                         adc_bailout: float) -> np.ndarray:
    """``(n, T)`` weights of a mesh's ``T`` triangle textures at points of its object
    space on triangles ``triangle`` (Mesh::Determine_Textures): a triangle of one
    texture has it alone; one of three has its corners' textures weighted by
    ``1 - Calculate_Smooth_T`` each, over their sum (POV-Ray's interpolation, in
    single precision), a corner's weight below ``adc_bailout`` left out and the
    others not made up for it (ComputeTextureColour)."""
    corners = params["corners"][triangle]  # (n, 3, 3): P1, P2, P3
    textures = params["textures"][triangle]  # (n, 3) texture indices of the corners
    p1, p2, p3 = corners[:, 0], corners[:, 1], corners[:, 2]
    corner_weights = np.stack([1.0 - smooth_t(local, p, q, r).astype(np.float32)
                               for p, q, r in ((p1, p2, p3), (p2, p3, p1), (p3, p1, p2))],
                              axis=1).astype(np.float32)
    corner_weights = (corner_weights * (np.float32(1.0) / corner_weights.sum(
        axis=1, keepdims=True, dtype=np.float32))).astype(np.float64)
    corner_weights[corner_weights < adc_bailout] = 0.0
    one = textures[:, 1] < 0
    corner_weights[one] = (1.0, 0.0, 0.0)
    textures = np.where(one[:, None], textures[:, :1], textures)
    weights = np.zeros((len(local), n_textures))
    rows = np.repeat(np.arange(len(local)), 3)
    np.add.at(weights, (rows, textures.reshape(-1)), corner_weights.reshape(-1))
    return weights


def smooth_t(point: np.ndarray, p1: np.ndarray, p2: np.ndarray, p3: np.ndarray) -> np.ndarray:
    """POV-Ray's SmoothTriangle::Calculate_Smooth_T at each row: where along the line
    from ``p1`` through ``point`` the point lies, 0 at ``p1`` and 1 on the edge
    ``p2 p3``; each ratio from the first pair of coordinates whose determinant's
    square is not below EPSILON, 0 where none is."""
    a, d, g = (point - p1).T
    b, e, h = (p2 - p3).T
    c, f, i = (p2 - p1).T
    dm1, dm2, dm3 = a * e - d * b, a * h - g * b, d * h - g * e
    use1 = dm1 * dm1 >= EPSILON
    use2 = ~use1 & (dm2 * dm2 >= EPSILON)
    use3 = ~use1 & ~use2 & (dm3 * dm3 >= EPSILON)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.select([use1, use2, use3], [(a * f - d * c) / dm1, (a * i - g * c) / dm2,
                                           (d * i - g * f) / dm3], 0.0)
        q = p2 + s[:, None] * (p3 - p2) - p1  # Q - P1, Q on the edge p2 p3
        qa, qb, qc = q.T
        along = np.select([qa * qa >= EPSILON, qb * qb >= EPSILON, qc * qc >= EPSILON],
                          [a / qa, d / qb, g / qc], 0.0)
    return np.where(use1 | use2 | use3, along, 0.0)


def _entry_values(pigment: PatternPigment) -> np.ndarray:
    """The values of the pigment's map entries."""
    return np.array([v for v, _ in pigment.entries], dtype=np.float64)


def _placed_weights(pigment: PatternPigment, local: np.ndarray, settings: PatternSettings,
                    surface: Surface | None) -> tuple[np.ndarray, np.ndarray]:
    """``(n, E)`` weights of the entries of a pigment that places them without a pattern
    value (MIXES, COLOUR_PATTERNS, SURFACE_MIXES) at points ``local`` of its own space,
    and the points its entries are evaluated at (a uv_mapping's: the uv coordinates)."""
    kind, params, count = pigment.pattern.kind, pigment.pattern.params, len(pigment.entries)
    if kind == "uv_mapping":  # its one entry at (u, v, 0), not warped (ComputeUVMapped)
        return np.ones((len(local), 1)), surface.uv()
    if kind == "mesh_textures":
        return mesh_texture_weights(local, params, surface.parts, count,
                                    settings.adc_bailout), local
    if kind in MIXES:
        return average_weights(len(local), _entry_values(pigment)), local
    return COLOUR_PATTERNS[kind](local, params, count), local


def leaf_weights(pigment: PatternPigment, points: np.ndarray,
                 settings: PatternSettings = DEFAULT_SETTINGS,
                 surface: Surface | None = None) -> np.ndarray:
    """``(n, L)`` weights of the pigment's ``L`` leaf colours (a texture pattern's: its
    textures) at ``n`` points of its parent's space (world space for a texture's own
    pigment); ``settings``: the scene's (``global_settings``); ``surface``: the
    surface at the points, for the patterns that read it (None: none there)."""
    local = pattern_points(pigment, points)
    if pigment.pattern.kind in PLACED:
        weights, local = _placed_weights(pigment, local, settings, surface)
    else:
        weights = entry_weights(pattern_value(pigment, local, settings, surface),
                                _entry_values(pigment))
    columns = []
    for j, (_, entry) in enumerate(pigment.entries):
        if not isinstance(entry, PatternPigment):  # a colour, or a texture pattern's texture
            columns.append(weights[:, j:j + 1])
            continue
        nested = np.zeros((len(points), len(entry.leaves())))
        used = np.flatnonzero(weights[:, j])
        if used.size:
            nested[used] = (leaf_weights(entry, local[used], settings,
                                         None if surface is None else surface.taken(used))
                            * weights[used, j:j + 1])
        columns.append(nested)
    return np.hstack(columns)


#: ``bend(leaf, rows) -> (updated, normals) | None``: where leaf ``leaf`` of a texture
#: pattern, shaded at the points ``rows``, perturbs the normal, and to what
NormalBend = Callable[[int, np.ndarray], "tuple[np.ndarray, np.ndarray] | None"]


def visited_leaf_weights(pigment: PatternPigment, points: np.ndarray, settings: PatternSettings,
                         surface: Surface, bend: NormalBend) -> np.ndarray:
    """:func:`leaf_weights` of a texture pattern whose patterns read the surface, with
    the normal they read carried from texture to texture as POV-Ray carries PNormal:
    at each point ComputeOneTextureColour shades the entry at or above the pattern's
    value first, then the one below it (``average``: every entry in turn), and a
    texture with a ``normal { }`` leaves its perturbed normal to the patterns read
    after it at that point."""
    carried = replace(surface, normals=surface.normals.copy())
    return _visited(pigment, points, np.arange(len(points)), 0, settings, carried, bend)


def _visited(pigment: PatternPigment, points: np.ndarray, rows: np.ndarray, first_leaf: int,
             settings: PatternSettings, surface: Surface, bend: NormalBend) -> np.ndarray:
    """The weights of the pigment's leaves at the points ``rows`` (of its parent's space),
    its entries visited in POV-Ray's order, the normals of ``surface`` (every row's)
    updated in place by the textures visited; its leaves are the texture pattern's from ``first_leaf``."""
    local = pattern_points(pigment, points)
    count = len(pigment.entries)
    if pigment.pattern.kind in MIXES:
        share = average_weights(len(rows), _entry_values(pigment))
        order = [(j, np.arange(len(rows))) for j in range(count)]
    else:
        if pigment.pattern.kind in PLACED:
            share, local = _placed_weights(pigment, local, settings, surface.taken(rows))
            current = np.argmax(share, axis=1)
            previous = current
        else:
            value, entry_values = (pattern_value(pigment, local, settings, surface.taken(rows)),
                                   _entry_values(pigment))
            previous, current, _ = blend_map_search(value, entry_values)
            share = entry_weights(value, entry_values)
        later = previous != current
        order = [(j, np.flatnonzero(current == j)) for j in range(count)]
        order += [(j, np.flatnonzero(later & (previous == j))) for j in range(count)]
    sizes = [len(e.leaves()) if isinstance(e, PatternPigment) else 1
             for _, e in pigment.entries]
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
    weights = np.zeros((len(rows), int(offsets[-1])))
    for j, at in order:
        if not at.size:
            continue
        entry, start = pigment.entries[j][1], int(offsets[j])
        if isinstance(entry, PatternPigment):
            weights[at, start:start + sizes[j]] += share[at, j:j + 1] * _visited(
                entry, local[at], rows[at], first_leaf + start, settings, surface, bend)
            continue
        weights[at, start] += share[at, j]
        bent = bend(first_leaf + start, rows[at])
        if bent is not None:
            updated, perturbed = bent
            surface.normals[rows[at][updated]] = perturbed[updated]
    return weights
