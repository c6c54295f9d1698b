"""Perturbed shading normals: POV-Ray 3.7's Perturb_Normal (``source/backend/texture/normal.cpp``).

A ``normal { }`` changes only the normal a hit is shaded with, never a colour, so a
pixel stays a polynomial in the scene's colours: the perturbed normal is one more
per-hit geometric quantity.  At a hit, the surface's normal (already turned
towards the ray) is carried into the pattern's space (Warp_Normal: times the
transpose of the pattern-to-world matrix, made unit unless ``no_bump_scale``),
perturbed there, and carried back (UnWarp_Normal).  The perturbation is

- bumps, dents, wrinkles, ripples, waves, quilted: their own formulas, with
  POV-Ray's DNoise and its seeded wave sources; bump_map: the image's heights
  (``renderer.patterns.image_map``);
- any other pattern: its numerical gradient, the pattern (through frequency,
  phase, wave and ``slope_map``) sampled at the four corners of a tetrahedron
  ``accuracy`` away from the point, each corner's direction weighted by
  ``-5 bump_size (0.02 / accuracy)`` times the value there;
- ``normal_map``: the pattern picks, or mixes, the perturbed normals of its
  entries, evaluated in its space; ``average`` mixes them by their weights.
"""
from __future__ import annotations

import numpy as np

from ddrlang.scene import Normal, PatternPigment
from renderer.patterns.blend import (blend_map_search, pattern_points, pattern_values,
                                     reads_surface, waved)
from renderer.patterns.geometric import quilt_offsets
from renderer.patterns.image_map import bumped_normals
from renderer.patterns.noise import checked_generator, dnoise, noise, single
from renderer.patterns.noisy import cycloidal, wave_sources
from renderer.patterns.registry import (DEFAULT_SETTINGS, PATTERNS, READS_SURFACE,
                                        SURFACE_PATTERNS, PatternSettings, Surface)
from renderer.patterns.warps import warped_linear
from renderer.vectors import dot, normalize

#: POV-Ray's Pyramid_Vect: the corners of a regular tetrahedron around the point.
PYRAMID = np.array([[0.942809041, -0.333333333, 0.0],
                    [-0.471404521, -0.333333333, 0.816496581],
                    [-0.471404521, -0.333333333, -0.816496581],
                    [0.0, 1.0, 0.0]])
#: POV-Ray's "fudge factor" of the numerical gradient, and its accuracy of reference.
GRADIENT_FACTOR = -5.0
REFERENCE_ACCURACY = 0.02


def shading_normals(normal: Normal, points: np.ndarray, raw: np.ndarray,
                    settings: PatternSettings = DEFAULT_SETTINGS) -> np.ndarray:
    """The unit shading normals at ``points`` (n, 3, world space) of surfaces whose
    normals ``raw`` (n, 3, unit, turned towards the ray) ``normal`` perturbs;
    ``settings``: the scene's (``global_settings``)."""
    reads = any(n.pattern.kind in READS_SURFACE or (
        n.pattern.kind == "pigment_pattern"
        and isinstance(n.pattern.params["pigment"], PatternPigment)
        and reads_surface(n.pattern.params["pigment"])) for n in normal.normals())
    perturbed = _perturbed(normal, points, raw, settings,
                           Surface(points, raw) if reads else None)
    # UnWarp_Normal leaves the normal unit, but without bump scaling, and after a
    # normal_map, POV-Ray makes it unit at the end
    return normalize(perturbed)


def _perturbed(normal: Normal, points: np.ndarray, layer: np.ndarray,
               settings: PatternSettings, surface: Surface | None) -> np.ndarray:
    """POV-Ray's Perturb_Normal of ``layer`` by ``normal`` at ``points`` of its parent's
    space; ``surface``: the surface there, for the patterns that read it (slope reads
    the normal before any perturbation)."""
    local = pattern_points(normal, points)  # Warp_EPoint, as for a pigment
    linear = warped_linear(normal.to_pattern[:3, :3], normal.warps)
    kind, params = normal.pattern.kind, normal.pattern.params
    to_world = np.linalg.inv(linear)
    warped = _warped(layer, to_world.T, normal.scale_bumps)  # Warp_Normal: A^T n
    if kind == "average":
        bent = _average(normal, local, warped, settings, surface)
    elif normal.normal_map:
        values = waved(pattern_values(kind, local, params, settings, surface), normal)
        bent = _mapped(normal.normal_map, values, local, warped, settings, surface)
    elif kind in OWN_FORMULAS:
        bent = warped + OWN_FORMULAS[kind](local, normal, settings)
    elif kind == "bump_map":
        bent = bumped_normals(local, warped, normal.pattern.params, normal.amount)
    else:
        bent = _gradient_perturbed(normal, local, warped, settings, surface)
    unwarped = _warped(bent, linear.T, normal.scale_bumps)  # UnWarp_Normal: A^-T n
    return normalize(unwarped) if normal.normal_map and kind != "average" else unwarped


def _warped(vectors: np.ndarray, matrix: np.ndarray, unit: bool) -> np.ndarray:
    """``matrix @ v`` for each row, made unit before and after when ``unit`` (POV-Ray's
    Warp_Normal and UnWarp_Normal without and with ``no_bump_scale``)."""
    if unit:
        vectors = normalize(vectors)
    moved = vectors @ matrix.T
    return normalize(moved) if unit else moved


def _mapped(entries, values: np.ndarray, local: np.ndarray, warped: np.ndarray,
            settings: PatternSettings, surface: Surface | None) -> np.ndarray:
    """A normal_map: the entries' perturbed normals mixed as Search_Blend_Map mixes."""
    entry_values = np.array([v for v, _ in entries], dtype=np.float64)
    previous, current, fraction = blend_map_search(values, entry_values)
    mixed = np.zeros_like(warped)
    for j, (_, entry) in enumerate(entries):
        weight = np.where(current == j, fraction, 0.0) + np.where(
            (previous == j) & (previous != current), 1.0 - fraction, 0.0)
        used = np.flatnonzero(weight)
        if used.size:
            mixed[used] += weight[used, None] * _perturbed(
                entry, local[used], warped[used], settings,
                None if surface is None else surface.taken(used))
    return mixed


def _average(normal: Normal, local: np.ndarray, warped: np.ndarray,
             settings: PatternSettings, surface: Surface | None) -> np.ndarray:
    """``average``: the entries' perturbed normals weighted by their values over
    their float32 total (Do_Average_Normals)."""
    total = np.float32(0.0)
    mixed = np.zeros_like(warped)
    for value, entry in normal.normal_map:
        mixed += value * _perturbed(entry, local, warped, settings, surface)
        total = np.float32(total + np.float32(value))
    return mixed * (1.0 / float(total))


def _gradient_perturbed(normal: Normal, local: np.ndarray, warped: np.ndarray,
                        settings: PatternSettings, surface: Surface | None) -> np.ndarray:
    """The numerical gradient of the pattern (through its slope_map) added to ``warped``."""
    kind, params = normal.pattern.kind, normal.pattern.params
    amount = normal.amount * GRADIENT_FACTOR
    amount *= REFERENCE_ACCURACY / normal.accuracy
    bent = warped.copy()
    for corner in PYRAMID:
        value = waved(pattern_values(kind, local + normal.accuracy * corner, params, settings,
                                     surface), normal)
        if normal.slope_map:
            value = _sloped(value, normal.slope_map)
        bent += (value * amount)[:, None] * corner
    return bent


def _sloped(values: np.ndarray, slope_map) -> np.ndarray:
    """Do_Slope_Map: between two entries, the Hermite cubic of their heights and slopes."""
    entry_values = np.array([v for v, _, _ in slope_map], dtype=np.float64)
    height = np.array([h for _, h, _ in slope_map], dtype=np.float64)
    slope = np.array([s for _, _, s in slope_map], dtype=np.float64)
    previous, current, fraction = blend_map_search(values, entry_values)
    h1, s1, h2, s2 = height[previous], slope[previous], height[current], slope[current]
    t = fraction
    tt = t * t
    ttt = tt * t
    cubic = ttt * (s1 + s2 + 2.0 * (h1 - h2))
    cubic += -tt * (2.0 * s1 + s2 + 3.0 * (h1 - h2))
    cubic += t * s1 + h1
    return np.where(previous == current, h2, cubic)


def _bumps(local: np.ndarray, normal: Normal, settings: PatternSettings) -> np.ndarray:
    return normal.amount * dnoise(local)


def _dents(local: np.ndarray, normal: Normal, settings: PatternSettings) -> np.ndarray:
    params = settings.completed("dents", normal.pattern.params)
    value = noise(local, checked_generator(params.get("noise_generator", 2)))
    value = value * value * value * normal.amount
    return value[:, None] * dnoise(local)


def _wrinkles(local: np.ndarray, normal: Normal, settings: PatternSettings) -> np.ndarray:
    """Ten octaves of ``|DNoise(2^i p) / 2^i|``."""
    result = np.zeros_like(local)
    scale = 1.0
    for _ in range(10):
        result += np.abs(dnoise(local * scale) / scale)
        scale *= 2.0
    return normal.amount * result


def _quilted(local: np.ndarray, normal: Normal, settings: PatternSettings) -> np.ndarray:
    return normal.amount * quilt_offsets(local, normal.pattern.params)


def _ripples(local: np.ndarray, normal: Normal, settings: PatternSettings) -> np.ndarray:
    """Each wave source pushes the normal along the direction from it by
    ``cycloidal(distance * frequency + phase)``."""
    return _wave_sum(local, normal, settings.number_of_waves, with_frequencies=False)


def _waves(local: np.ndarray, normal: Normal, settings: PatternSettings) -> np.ndarray:
    """As ripples, each source with its own frequency ``f_i``, divided by it."""
    return _wave_sum(local, normal, settings.number_of_waves, with_frequencies=True)


def _wave_sum(local: np.ndarray, normal: Normal, count: int,
              with_frequencies: bool) -> np.ndarray:
    centres, frequencies = wave_sources(count)
    frequency, phase = single(normal.frequency), single(normal.phase)
    result = np.zeros_like(local)
    for centre, wave_frequency in zip(centres, frequencies):
        offset = local - centre
        length = np.sqrt(dot(offset, offset))
        length = np.where(length == 0.0, 1.0, length)
        if with_frequencies:
            scalar = (cycloidal(length * frequency * wave_frequency + phase) * normal.amount
                      / wave_frequency)
        else:
            scalar = cycloidal(length * frequency + phase) * normal.amount
        result += (scalar / (length * count))[:, None] * offset
    return result


#: The patterns with a perturbation of their own (POV-Ray's normal-only patterns).
OWN_FORMULAS = {"bumps": _bumps, "dents": _dents, "wrinkles": _wrinkles, "ripples": _ripples,
                "waves": _waves, "quilted": _quilted}


def drawn_normal(kind: str) -> bool:
    """Whether the renderer draws a normal of the pattern ``kind``."""
    return (kind in OWN_FORMULAS or kind in ("average", "bump_map") or kind in PATTERNS
            or kind in SURFACE_PATTERNS)
