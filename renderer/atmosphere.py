"""Fog (constant and ground fog) and rainbows, as POV-Ray 3.7 blends them into every ray.

``source/backend/render/trace.cpp`` (TraceRay, ComputeFog, ComputeConstantFogColour,
ComputeGroundFogColour).  Every ray that is not inside a non-hollow object (POV-Ray's
``IsHollowRay``) is fogged over the distance ``d`` to what it hits (2e10,
``BOUND_HUGE``, for a miss)::

    att = max(exp(-d * density / distance), transmit)
    colour = sum over fogs (1 - att) * F  +  prod over fogs att * ((1 - filter) + filter * F) * colour

with ``F`` the fog's colour and ``density`` 1 for constant fog; for ground fog the
mean of ``1/(1 + h^2)`` (1 below ``h = 0``) over the ray's heights ``h = (p.up -
fog_offset) / fog_alt``; a fog's ``turbulence`` shortens ``d`` by up to
``turb_depth`` where its noise at the ray's middle is high. ``colour`` is everything
the ray brings back, the rays it spawns included, so the fog is a factor of the
ray's scale (``att``) and path (the filter polynomial) and a term of its own, ``(1 -
att) * F``: exact in the fog's colour.  The shadow rays of a light with
``media_attenuation`` are fogged over each stretch between the transparent surfaces
they cross (ComputeShadowMedia, TraceShadowRay) as shadow test rays: a factor ``att``
and the filter polynomial, no colour of the fog's own.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ddrlang.scene import EPSILON, Fog, Rainbow, Scene
from renderer import polynomial as poly
from renderer.camera import BOUND_HUGE  # POV-Ray's depth of a ray that hits nothing
from renderer.patterns import leaf_weights
from renderer.patterns.noise import turbulence
from renderer.polynomial import Polynomial
from renderer.vectors import dot



@dataclass(frozen=True)
class FogModel:
    """One fog, prepared: its colour polynomial, and the polynomial by which it filters
    what lies behind it (None when its filter is 0, so that it is 1) with its
    render-time rgb."""

    fog: Fog
    color: Polynomial
    transmit: float
    filter_poly: Polynomial | None
    filter_value: np.ndarray | None
    noise_generator: int  # the scene's: a fog's turbulence has none of its own

    @classmethod
    def of(cls, fog: Fog, scene: Scene) -> "FogModel":
        color = poly.from_color(fog.color)
        filter_, transmit = fog.color.filter_transmit(scene.symbols)
        filter_poly = filter_value = None
        if filter_:
            filter_poly = poly.add(poly.scale(poly.ONE, 1.0 - filter_), poly.scale(color, filter_))
            filter_value = 1.0 - filter_ + filter_ * fog.color.value(scene.symbols)
        return cls(fog, color, transmit, filter_poly, filter_value,
                   scene.settings.noise_generator)

    def attenuation(self, origin: np.ndarray, direction: np.ndarray,
                    depth: np.ndarray) -> np.ndarray:
        """``att`` of the rays over ``depth`` (ComputeConstantFogColour,
        ComputeGroundFogColour, and ComputeFog's minimum, the transmit)."""
        fog = self.fog
        width = depth if fog.turbulence is None else self._thinned(origin, direction, depth)
        if fog.ground:
            width = width * self._ground_density(origin, direction, depth)
        att = np.exp(-width / fog.distance)
        return np.maximum(att, self.transmit)

    def _thinned(self, origin, direction, depth) -> np.ndarray:
        """The depths shortened by the fog's turbulence at the rays' middles, the
        less the farther (``k = exp(-depth / distance)``): POV-Ray's
        ``width *= 1 - k min(1, turbulence(p) turb_depth)``."""
        fog = self.fog
        k = np.exp(-depth / fog.distance)
        near = np.flatnonzero(k > 0.0)  # elsewhere nothing changes (a miss's 2e10)
        width = depth.copy()
        if near.size:
            middle = origin[near] + direction[near] * (depth[near] / 2.0)[:, None]
            value = turbulence(middle * fog.turbulence, fog.octaves, fog.omega, fog.lambda_,
                               self.noise_generator)
            width[near] *= 1.0 - k[near] * np.minimum(1.0, value * fog.turb_depth)
        return width

    def _ground_density(self, origin, direction, depth) -> np.ndarray:
        """The mean density along each ray, whose integral over height is ``atan``."""
        fog = self.fog
        start = (dot(origin, np.broadcast_to(fog.up, origin.shape)) - fog.offset) / fog.alt
        end = start + depth * dot(direction, np.broadcast_to(fog.up, direction.shape)) / fog.alt
        density = np.ones(len(depth))
        low_start, low_end = start <= 0.0, end <= 0.0
        rising = low_start & ~low_end
        density[rising] = (np.arctan(end[rising]) - start[rising]) / (end[rising] - start[rising])
        falling = ~low_start & low_end
        density[falling] = ((np.arctan(start[falling]) - end[falling])
                            / (start[falling] - end[falling]))
        high = ~low_start & ~low_end
        delta = start - end
        apart = high & (np.abs(delta) > EPSILON)
        density[apart] = (np.arctan(start[apart]) - np.arctan(end[apart])) / delta[apart]
        level = high & ~apart
        density[level] = 1.0 / (start[level] ** 2 + 1.0)
        return density


def fog_models(scene: Scene) -> list[FogModel]:
    """The scene's fogs, prepared for the tracer."""
    return [FogModel.of(fog, scene) for fog in scene.fogs]


@dataclass(frozen=True)
class RainbowModel:
    """A rainbow, prepared: its colour map's leaf colours (polynomials, filters and
    transmits).  ComputeRainbow, for a ray in direction ``D`` over the distance ``d``
    to what it hits: with ``angle`` the ray's angle from ``up`` in the plane of
    ``up`` and ``right``, within the arc, and ``D`` towards the antisolar point, the
    map's colour ``C`` (filter ``f``, transmit ``t``) at ``index = (acos(D.A) -
    angle) / width`` in [0, 1), the falloff ``fade`` (smoothstep from the falloff
    angle to the arc's end), ``k = max(exp(-d / distance), fade (1 - t) + t)`` and
    ``g = f (1 - k)``, it makes the ray's colour ``k ((1 - g) + g C) colour + (1 - k)
    C``, the mean over the rainbows the ray is in."""

    rainbow: Rainbow
    leaves: tuple[Polynomial, ...]
    filters: np.ndarray
    transmits: np.ndarray

    @classmethod
    def of(cls, rainbow: Rainbow, scene: Scene) -> "RainbowModel":
        leaves = rainbow.pigment.leaves()
        amounts = np.array([leaf.filter_transmit(scene.symbols) for leaf in leaves])
        return cls(rainbow, tuple(poly.from_color(leaf) for leaf in leaves), amounts[:, 0],
                   amounts[:, 1])

    def mix(self, direction: np.ndarray, depth: np.ndarray, settings) -> tuple:
        """For rays in unit ``direction`` over ``depth``: whether each is in the rainbow,
        and for those, the factor of the ray's colour as ``(plain, per_leaf)`` (a
        scalar, and one per leaf colour: ``k ((1 - g) + g C)``) and the colour it
        adds per leaf colour (``(1 - k) C``)."""
        bow = self.rainbow
        x = dot(direction, np.broadcast_to(bow.right, direction.shape))
        y = dot(direction, np.broadcast_to(bow.up, direction.shape))
        length = np.sqrt(x * x + y * y)
        y = np.where(length > 0.0, y / np.where(length > 0.0, length, 1.0), y)
        angle = np.abs(np.arccos(np.clip(y, -1.0, 1.0)))
        towards = dot(direction, np.broadcast_to(bow.antisolar, direction.shape))
        index = np.full(len(direction), -1.0)
        near = (angle <= bow.arc_angle) & (towards >= 0.0)
        index[near] = (np.arccos(np.minimum(towards[near], 1.0)) - bow.angle) / bow.width
        inside = near & (index >= 0.0) & (index <= 1.0 - EPSILON)
        rows = np.flatnonzero(inside)
        points = np.zeros((rows.size, 3))
        points[:, 0] = index[rows]
        weights = leaf_weights(bow.pigment, points, settings)
        filter_, transmit = weights @ self.filters, weights @ self.transmits
        fade = np.zeros(rows.size)
        if bow.falloff_width > 0.0:
            falling = angle[rows] > bow.falloff_angle
            share = (angle[rows][falling] - bow.falloff_angle) / bow.falloff_width
            fade[falling] = (3.0 - 2.0 * share) * share * share
        k = np.maximum(np.exp(-depth[rows] / bow.distance), fade * (1.0 - transmit) + transmit)
        passed = filter_ * (1.0 - k)
        return (inside, k * (1.0 - passed), (k * passed)[:, None] * weights,
                (1.0 - k)[:, None] * weights)


def rainbow_models(scene: Scene) -> list[RainbowModel]:
    """The scene's rainbows, prepared for the tracer."""
    return [RainbowModel.of(rainbow, scene) for rainbow in scene.rainbows]
