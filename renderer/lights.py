"""Point lights: direction, distance attenuation (fade) and shadow rays.

POV-Ray 3.7, ``source/backend/render/trace.cpp`` (ComputeOneWhiteLightRay,
Attenuate_Light, TracePointLightShadowRay) and docs/povray-shading.md:

- ``L = (Lp - P)/d`` with ``d = |Lp - P|``;
- fade: ``2 / (1 + (d/fade_distance)^fade_power)`` when ``fade_power > 0`` and
  ``|fade_distance| > EPSILON``, else 1;
- a shadow ray from ``P`` towards the light is blocked by the nearest hit with
  ``SHADOW_TOLERANCE < s < d - SHADOW_TOLERANCE`` (Level 1 objects are opaque,
  so one blocker suffices).  Shadowless lights get no shadow ray at all.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ddrlang.scene import EPSILON, Light
from renderer.bvh import ShapeSet
from renderer.vectors import norm

SHADOW_TOLERANCE = 1e-3


@dataclass
class LightRays:
    """For ``n`` surface points: unit direction to the light, distance, fade."""

    direction: np.ndarray  # (n,3)
    distance: np.ndarray  # (n,)
    fade: np.ndarray | None  # (n,), None when the light does not fade


def light_rays(light: Light, point: np.ndarray) -> LightRays:
    """Direction, distance and fade factor from each point to ``light``."""
    to_light = np.asarray(light.position, dtype=np.float64)[None, :] - point
    distance = norm(to_light)
    direction = to_light / distance[:, None]
    fade = None
    if light.fade_power > 0.0 and abs(light.fade_distance) > EPSILON:
        with np.errstate(over="ignore"):  # far beyond fade_distance the power is inf: no light
            fade = 2.0 / (1.0 + (distance / light.fade_distance) ** light.fade_power)
    return LightRays(direction, distance, fade)


def unshadowed(casters: ShapeSet, light: Light, point: np.ndarray, rays: LightRays,
               stats=None) -> np.ndarray:
    """Bool ``(n,)``: True where no shadow caster blocks the segment from ``point``
    to ``light``; ``stats`` (a dict, optional) counts the shadow rays traced."""
    if stats is not None:
        stats["shadow_rays"] = stats.get("shadow_rays", 0) + len(point)
    through = np.asarray(light.position, dtype=np.float64)  # every shadow ray ends there
    return ~casters.blocked_rays(point, rays.direction, SHADOW_TOLERANCE,
                                 rays.distance - SHADOW_TOLERANCE, through)
