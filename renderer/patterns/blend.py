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

import numpy as np

from ddrlang.scene import Normal, PatternPigment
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
        return SURFACE_PATTERNS[kind](points, params, surface)
    return PATTERNS[kind](points, settings.completed(kind, params))


def drawn(kind: str) -> bool:
    """Whether the renderer draws the pattern ``kind`` (a function of PATTERNS, a mix or
    a colour pattern)."""
    return (kind in PATTERNS or kind in SURFACE_PATTERNS or kind in MIXES
            or kind in COLOUR_PATTERNS)


def reads_surface(pigment: PatternPigment) -> bool:
    """Whether the pigment's pattern, or one nested in it, reads the surface (SURFACE_PATTERNS)."""
    return any(p.pattern.kind in READS_SURFACE for p in pigment.patterns())


def average_weights(n: int, entry_values: np.ndarray) -> np.ndarray:
    """``average``: every entry weighted by its value over their float32 total."""
    total = np.float32(0.0)
    for v in entry_values:
        total = np.float32(total + np.float32(v))
    return np.broadcast_to(entry_values / float(total), (n, len(entry_values)))


def pigment_pattern(points: np.ndarray, params, surface: Surface | None) -> np.ndarray:
    """POV-Ray's pigment_pattern: the grey (0.297 r + 0.589 g + 0.114 b) of its pigment
    at the points (on the ``surface`` there), its colours at their render-time values
    (``params["values"]``)."""
    pigment, values = params["pigment"], params["values"] @ GREY
    if not isinstance(pigment, PatternPigment):
        return np.full(len(points), float(values[0]))
    return leaf_weights(pigment, points, surface=surface) @ values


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


def leaf_weights(pigment: PatternPigment, points: np.ndarray,
                 settings: PatternSettings = DEFAULT_SETTINGS,
                 surface: Surface | None = None) -> np.ndarray:
    """``(n, L)`` weights of the pigment's ``L`` leaf colours (a texture pattern's: its
    textures) at ``n`` points of its parent's space (world space for a texture's own
    pigment); ``settings``: the scene's (``global_settings``); ``surface``: the
    surface at the points, for the patterns that read it (None: none there)."""
    local = pattern_points(pigment, points)
    kind, params = pigment.pattern.kind, pigment.pattern.params
    entry_values = np.array([v for v, _ in pigment.entries], dtype=np.float64)
    if pigment.pattern.kind in MIXES:
        weights = average_weights(len(points), entry_values)
    elif kind in COLOUR_PATTERNS:
        weights = COLOUR_PATTERNS[kind](local, params, len(pigment.entries))
    else:
        weights = entry_weights(pattern_value(pigment, local, settings, surface),
                                entry_values)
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
    normals = surface.normals.copy()
    return _visited(pigment, points, np.arange(len(points)), 0, settings, surface.points,
                    normals, bend)


def _visited(pigment: PatternPigment, points: np.ndarray, rows: np.ndarray, first_leaf: int,
             settings: PatternSettings, world: np.ndarray, normals: np.ndarray,
             bend: NormalBend) -> np.ndarray:
    """The weights of the pigment's leaves at the points ``rows`` (of its parent's space),
    its entries visited in POV-Ray's order, ``normals`` (every row's) updated in place
    by the textures visited; its leaves are the texture pattern's from ``first_leaf``."""
    local = pattern_points(pigment, points)
    kind, params = pigment.pattern.kind, pigment.pattern.params
    entry_values = np.array([v for v, _ in pigment.entries], dtype=np.float64)
    count = len(pigment.entries)
    if kind in MIXES:
        share = average_weights(len(rows), entry_values)
        order = [(j, np.arange(len(rows))) for j in range(count)]
    else:
        if kind in COLOUR_PATTERNS:
            share = COLOUR_PATTERNS[kind](local, params, count)
            current = np.argmax(share, axis=1)
            previous = current
        else:
            value = pattern_value(pigment, local, settings,
                                  Surface(world[rows], normals[rows]))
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
                entry, local[at], rows[at], first_leaf + start, settings, world, normals, bend)
            continue
        weights[at, start] += share[at, j]
        bent = bend(first_leaf + start, rows[at])
        if bent is not None:
            updated, perturbed = bent
            normals[rows[at][updated]] = perturbed[updated]
    return weights
