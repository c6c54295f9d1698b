"""Lights: direction, distance, attenuation and shadow rays.

POV-Ray 3.7, ``source/backend/render/trace.cpp`` (ComputeOneWhiteLightRay,
TracePointLightShadowRay, TraceAreaLightShadowRay) and
``source/backend/lighting/point.cpp`` (Attenuate_Light); docs/povray-shading.md:

- ``L = (Lp - P)/d`` with ``d = |Lp - P|``; a parallel light (and a cylinder light)
  shines along ``-direction`` and ``d`` is ``(Lp - P) . L``;
- a spotlight scales by ``cos^tightness`` of the angle from its axis, times the
  cubic ``(3 - 2t) t^2`` from ``falloff`` to ``radius``, zero outside; a cylinder
  light the same of ``1 - r/falloff`` for the distance ``r`` from its axis;
- fade: ``2 / (1 + (d/fade_distance)^fade_power)`` when ``fade_power > 0`` and
  ``|fade_distance| > EPSILON``, else 1;
- a shadow ray from ``P`` towards the light is blocked by the nearest hit with
  ``SHADOW_TOLERANCE < s < d - SHADOW_TOLERANCE`` (Level 1 objects are opaque,
  so one blocker suffices).  Shadowless lights get no shadow ray at all.  An area
  light's shadow is the average of its grid points' shadow rays as POV-Ray's
  recursive subdivision of the grid weighs them (grid_weights).

Every factor is geometric: the light's colour stays a symbol.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ddrlang.scene import EPSILON, AreaLight, Light
from renderer.bvh import ShapeSet
from renderer.vectors import dot, norm

SHADOW_TOLERANCE = 1e-3
#: POV-Ray's SMALL_TOLERANCE: a projected_through object's hit shadows nothing beyond
#: this much before it (TracePointLightShadowRay).
SMALL_TOLERANCE = 1e-3
#: POV-Ray subdivides an adaptive area light's region where two neighbouring
#: corner samples differ by more than this (sum of the channels' differences).
ADAPTIVE_THRESHOLD = 0.1


@dataclass
class LightRays:
    """For ``n`` surface points: unit direction to the light, the length of the
    shadow ray, and the attenuation (spot, cylinder, fade; None: 1 everywhere)."""

    direction: np.ndarray  # (n,3)
    distance: np.ndarray  # (n,)
    attenuation: np.ndarray | None  # (n,)


def white_rays(light: Light, point: np.ndarray, offset=None) -> tuple[np.ndarray, np.ndarray]:
    """ComputeOneWhiteLightRay: unit direction from each point towards the light
    moved by ``offset`` (an area light's grid point: (3,) or one per point), and the
    shadow ray's length."""
    centre = np.asarray(light.position, dtype=np.float64)
    if offset is not None:
        centre = centre + offset
    to_light = centre - point
    if light.kind == "cylinder" or (light.parallel and offset is not None):
        direction = np.broadcast_to(centre - np.asarray(light.point_at, dtype=np.float64),
                                    point.shape)
        direction = direction / norm(direction)[:, None]
    elif light.parallel:
        direction = np.broadcast_to(-np.asarray(light.direction, dtype=np.float64), point.shape)
    else:
        distance = norm(to_light)
        return to_light / distance[:, None], distance
    return direction, dot(to_light, direction)


def end_point(light: Light, offset=None) -> np.ndarray | None:
    """The point every shadow ray of ``light`` (moved by a (3,) ``offset``) ends at,
    which the shapes can use; None when they end apart (parallel, per-point offsets)."""
    if light.parallel or light.kind == "cylinder" or (offset is not None and offset.ndim > 1):
        return None
    position = np.asarray(light.position, dtype=np.float64)
    return position if offset is None else position + offset


def light_rays(light: Light, point: np.ndarray) -> LightRays:
    """Direction, distance and attenuation from each point to ``light``."""
    direction, distance = white_rays(light, point)
    attenuation = None
    if light.kind == "spot":
        attenuation = _spot(light, direction, distance)
    elif light.kind == "cylinder":
        attenuation = _cylinder(light, point)
    if light.fade_power > 0.0 and abs(light.fade_distance) > EPSILON:
        with np.errstate(over="ignore", invalid="ignore"):  # far beyond: no light
            fade = 2.0 / (1.0 + (distance / light.fade_distance) ** light.fade_power)
        fade = np.nan_to_num(fade, nan=0.0, posinf=0.0)
        attenuation = fade if attenuation is None else attenuation * fade
    return LightRays(direction, distance, attenuation)


def _cubic(low: float, high: float, value: np.ndarray) -> np.ndarray:
    """POV-Ray's cubic_spline: 0 below ``low``, 1 from ``high``, ``(3 - 2t) t^2`` between."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (value - low) / (high - low)
    return np.where(value < low, 0.0, np.where(value >= high, 1.0, (3.0 - 2.0 * t) * t * t))


def _spot(light: Light, direction: np.ndarray, distance: np.ndarray) -> np.ndarray:
    """The spotlight's factor: ``cos^tightness`` inside the cone, the cubic from
    ``falloff`` to ``radius`` (both cosines), 0 outside (``cos <= 0``)."""
    cos = dot(direction, np.asarray(light.direction, dtype=np.float64)[None, :])
    cos = np.where(distance > 0.0, -cos, cos)
    inside = cos > 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(inside, np.power(np.where(inside, cos, 1.0), light.tightness), 0.0)
    if light.radius > 0.0:
        factor = np.where(cos < light.radius, factor * _cubic(light.falloff, light.radius, cos),
                          factor)
    return factor


def _cylinder(light: Light, point: np.ndarray) -> np.ndarray:
    """The cylinder light's factor: ``(1 - r/falloff)^tightness`` for the distance
    ``r`` from its axis, times the cubic from the axis out to ``radius``; 0 beyond
    ``falloff`` and behind the light."""
    if light.falloff <= 0.0:  # no point is nearer the axis than that
        return np.zeros(len(point))
    axis = np.asarray(light.direction, dtype=np.float64)
    offset = point - np.asarray(light.position, dtype=np.float64)[None, :]
    along = dot(offset, axis[None, :])
    r = norm(offset - along[:, None] * axis[None, :])
    lit = (along > 0.0) & (r < light.falloff)
    with np.errstate(divide="ignore", invalid="ignore"):
        closeness = 1.0 - r / light.falloff
        factor = np.where(lit, np.power(np.where(lit, closeness, 1.0), light.tightness), 0.0)
        if light.radius > 0.0:
            spread = _cubic(0.0, 1.0 - light.radius / light.falloff, closeness)
            factor = np.where(r > light.radius, factor * spread, factor)
    return np.where(lit, factor, 0.0)  # unlit rows: the spread may be NaN (falloff 0)


def unshadowed(casters: ShapeSet, point: np.ndarray, rays: LightRays, through=None,
               stats=None) -> np.ndarray:
    """Bool ``(n,)``: True where no shadow caster blocks the shadow rays ``rays``
    from ``point`` (ending at ``through`` if they share an end point: end_point);
    ``stats`` (a dict, optional) counts the shadow rays traced."""
    if stats is not None:
        stats["shadow_rays"] = stats.get("shadow_rays", 0) + len(point)
    return ~casters.blocked_rays(point, rays.direction, SHADOW_TOLERANCE,
                                 rays.distance - SHADOW_TOLERANCE, through)


def area_grid(light: Light, point: np.ndarray, direction: np.ndarray):
    """An area light's samples from each point: per grid point ``(u, v)``, its
    shadow rays (LightRays without attenuation) and their end point (end_point);
    ``direction``: the rays to the light's centre (which ``orient`` faces)."""
    area = light.area
    axis1, axis2 = _area_axes(light, area, point, direction)
    for u in range(area.size1):
        for v in range(area.size2):
            offset = _grid_offset(area, u, v, axis1, axis2)
            sample, distance = white_rays(light, point, offset)
            yield u, v, LightRays(sample, distance, None), end_point(light, offset)


def grid_weights(area: AreaLight, colours: np.ndarray) -> np.ndarray:
    """``(size1, size2, n)``: the weight of each grid point's sample in the light
    reaching each of ``n`` points, as TraceAreaLightSubsetShadowRay averages them:
    the four corners of a region, or of its four sub-regions where it is split
    (always below the ``adaptive`` depth, else where two neighbouring corners'
    ``colours``, ``(size1, size2, n, 3)``, differ by more than ADAPTIVE_THRESHOLD,
    summed over the channels)."""
    weights = np.zeros(colours.shape[:3])

    def region(u1, v1, u2, v2, level, rows, share):
        corners = ((u1, v1), (u2, v1), (u1, v2), (u2, v2))
        split = np.zeros(len(rows), dtype=bool)
        if u2 - u1 > 1 or v2 - v1 > 1:
            if level < area.adaptive:
                split[:] = True
            else:
                corner = [colours[u, v, rows] for u, v in corners]
                for a, b in ((0, 1), (1, 3), (3, 2), (2, 0)):
                    split |= np.abs(corner[a] - corner[b]).sum(axis=1) > ADAPTIVE_THRESHOLD
        whole = rows[~split]
        for u, v in corners:  # a corner written twice (one point wide) counts twice
            weights[u, v, whole] += 0.25 * share
        inner = rows[split]
        if inner.size:
            lower_u, upper_u = (u1 + u2) // 2, -(-(u1 + u2) // 2)
            lower_v, upper_v = (v1 + v2) // 2, -(-(v1 + v2) // 2)
            for box in ((u1, v1, lower_u, lower_v), (upper_u, v1, u2, lower_v),
                        (u1, upper_v, lower_u, v2), (upper_u, upper_v, u2, v2)):
                region(*box, level + 1, inner, 0.25 * share)

    region(0, 0, area.size1 - 1, area.size2 - 1, 0, np.arange(colours.shape[2]), 1.0)
    return weights


def _area_axes(light: Light, area: AreaLight, point, direction):
    """The grid's axes: as written, or with ``orient`` turned to face each point
    (axis 1 across the ray and the z axis, or the y axis near vertical; axis 2
    across both; both as long as axis 1)."""
    axis1, axis2 = (np.asarray(area.axis1, dtype=np.float64),
                    np.asarray(area.axis2, dtype=np.float64))
    if not area.orient:
        return axis1, axis2
    length = float(np.linalg.norm(axis1))
    near_vertical = np.abs(np.abs(direction[:, 2]) - 1.0) < 0.01
    helper = np.where(near_vertical[:, None], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0])
    first = np.cross(direction, helper)
    first = first / norm(first)[:, None]
    second = np.cross(direction, first)
    second = second / norm(second)[:, None]
    return first * length, second * length


def _grid_offset(area: AreaLight, u: int, v: int, axis1, axis2) -> np.ndarray:
    """Grid point ``(u, v)`` relative to the light's position (POV-Ray's unjittered
    sample; a circular light maps its square shells onto circles)."""
    if area.circular:
        a = u / (area.size1 - 1) - 0.5 + 0.001
        b = v / (area.size2 - 1) - 0.5 + 0.001
        shell = max(abs(a), abs(b)) / np.sqrt(a * a + b * b)
        return axis1 * (a * shell) + axis2 * (b * shell)
    a = u / (area.size1 - 1) - 0.5 if area.size1 > 1 else 0.0
    b = v / (area.size2 - 1) - 0.5 if area.size2 > 1 else 0.0
    return axis1 * a + axis2 * b
