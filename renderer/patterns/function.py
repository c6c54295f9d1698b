"""POV-Ray's function language in the renderer, and its function pattern: a ``ddrlang.scene.Function`` of
x, y, z at an array of points, with the internal functions of functions.inc that
need POV-Ray's noise (``source/vm/fnintern.cpp``: f_noise3d, f_noise_generator,
f_ridged_mf), written from their formulas over this renderer's noise, and the
colours of functions of pigments (f_pigment) and the values of functions of patterns
(f_pattern) from this renderer's patterns.
"""
from __future__ import annotations

from functools import lru_cache, partial

import numpy as np

from ddrlang.scene import Function, FunctionPattern, FunctionPigment, PatternPigment
from renderer.patterns.blend import leaf_weights, pattern_points, pattern_value
from renderer.patterns.noise import dturbulence, noise
from renderer.patterns.registry import (DEFAULT_SETTINGS, NOISE_GENERATOR, PatternSettings,
                                        register)


def _points(x, y, z) -> np.ndarray:
    x, y, z = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float),
                                  np.asarray(z, float))
    return np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1), x.shape


def _noise(x, y, z, generator=0, scene_generator=NOISE_GENERATOR) -> np.ndarray:
    """POV-Ray's Noise at the points, by the generator; 0 is the scene's."""
    points, shape = _points(x, y, z)
    generators = np.broadcast_to(np.asarray(generator, float), shape).ravel()
    values = np.empty(len(points))
    for code in np.unique(generators):
        chosen = generators == code
        number = int(code) & 0x03
        values[chosen] = noise(points[chosen], number or scene_generator)
    return values.reshape(shape)


def _ridged_mf(x, y, z, h, lacunarity, octaves, offset, gain, generator,
               scene_generator=NOISE_GENERATOR):
    """f_ridged_mf: Musgrave's ridged multifractal, of ``octaves`` octaves (one value
    for all points, as POV-Ray computes its exponents once per function)."""
    h, lacunarity, octaves, offset, gain = (float(np.ravel(v)[0]) for v in
                                             (h, lacunarity, octaves, offset, gain))
    exponents, frequency = [], 1.0
    for _ in range(int(octaves) + 1):
        exponents.append(frequency ** -h)
        frequency *= lacunarity
    x, y, z = (np.asarray(v, float) for v in (x, y, z))

    def ridge(scale):
        signal = offset - np.abs(_noise(x * scale, y * scale, z * scale, generator,
                                        scene_generator) * 2.0 - 1.0)
        return signal * signal

    signal = ridge(1.0)
    result, scale = signal, 1.0
    for octave in range(1, int(np.ceil(octaves))):
        scale *= lacunarity
        weight = np.clip(signal * gain, 0.0, 1.0)
        signal = ridge(scale) * weight
        result = result + signal * exponents[octave]
    return result


def _pigment(body: FunctionPigment, x, y, z,
             settings: PatternSettings = DEFAULT_SETTINGS) -> np.ndarray:
    """The colour of a function's pigment at the points: ``(..., 5)`` rgb, filter,
    transmit (f_pigment); ``settings``: the scene's, for its patterns."""
    points, shape = _points(x, y, z)
    if isinstance(body.pigment, PatternPigment):
        channels = leaf_weights(body.pigment, points, settings) @ body.leaf_values
    else:
        channels = np.broadcast_to(body.leaf_values[0], (len(points), 5))
    return channels.reshape(shape + (5,))


def _pattern(body: FunctionPattern, x, y, z,
             settings: PatternSettings = DEFAULT_SETTINGS) -> np.ndarray:
    """The value of a function's pattern at the points (f_pattern: Warp_EPoint, then
    Evaluate_TPat); ``settings``: the scene's."""
    points, shape = _points(x, y, z)
    pigment = body.pattern
    return pattern_value(pigment, pattern_points(pigment, points), settings).reshape(shape)


def _vturbulence(lambda_: float, omega: float, octaves: int, point) -> np.ndarray:
    """``vturbulence(lambda, omega, octaves, P)``: the vector turbulence at one point."""
    return dturbulence(np.array([point], dtype=np.float64), octaves, omega, lambda_)[0]


@lru_cache(maxsize=None)
def function_internals(settings: PatternSettings = DEFAULT_SETTINGS) -> dict:
    """number -> the internal functions that need the noise; "pigment" and "pattern":
    the colours of pigments and the values of patterns; "vturbulence": the scene's
    function; as a scene of ``settings`` has them (its noise generator is f_noise3d's
    and that of the patterns naming none)."""
    scene = settings.noise_generator
    return {59: partial(_ridged_mf, scene_generator=scene),
            76: lambda x, y, z: _noise(x, y, z, 0, scene),
            78: lambda x, y, z, g: _noise(x, y, z, g, scene),
            "pigment": partial(_pigment, settings=settings),
            "pattern": partial(_pattern, settings=settings), "vturbulence": _vturbulence}


def function_at(function: Function, points: np.ndarray,
                settings: PatternSettings = DEFAULT_SETTINGS) -> np.ndarray:
    """``function`` (of x, y, z) at the ``(n, 3)`` points, in a scene of ``settings``:
    ``(n,)`` float64."""
    points = np.asarray(points, dtype=float)
    values = function.evaluate((points[:, 0], points[:, 1], points[:, 2]),
                               function_internals(settings))
    return values if values.shape == (len(points),) else np.full(len(points), float(values))


@register("function")
def function_pattern(points: np.ndarray, params) -> np.ndarray:
    """POV-Ray's function pattern: the function's value, less its whole part above 1
    (FunctionPattern::EvaluateRaw)."""
    generator = int(params.get("noise_generator", NOISE_GENERATOR))
    values = function_at(params["function"], points, PatternSettings(noise_generator=generator))
    return np.where(values > 1.0, np.fmod(values, 1.0), values)
