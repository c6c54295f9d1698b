"""Reflection that varies with the angle: ``reflection { MIN, MAX fresnel falloff metallic }``.

POV-Ray 3.7, ``source/backend/render/trace.cpp`` (ComputeReflectivity,
ComputeRelativeIOR, and ComputeLightedTexture's metallic reflection).  With
``c = -D.N`` the cosine of incidence, the reflection is ``a*MAX + b*MIN``:

- standard: ``frac = (1 - c)^falloff`` (MIN where ``frac`` is 0, MAX where 1),
  ``a = frac``, ``b = 1 - frac``; the ray weight is multiplied by the largest
  component of MIN and MAX;
- ``fresnel``: ``a = F``, ``b = 1 - F`` with Fresnel's reflectance of unpolarised
  light for the ratio ``n`` of the indices of refraction (``F`` from
  ``g = sqrt(n^2 + c^2 - 1)``; ``a = 1``, ``b = 0`` where there is no ``g``); the
  weight is multiplied by the largest component of the reflection at the point;
- ``metallic m``: the reflection times ``(1 - k) + k*C`` with ``k = m (1 - F')`` and
  ``F'`` the metallic highlight's Fresnel term, so that part of it takes the
  pigment's colour.

``a`` and ``b`` are per-ray scalars, MIN, MAX and ``C`` colour polynomials: the
reflection is a sum of at most four (scalar, polynomial) terms, and each term sends
a ray of its own along the mirror direction (the same geometry, traced once per
term), so that every path stays one polynomial.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ddrlang.scene import EPSILON, Finish, Scene
from renderer import polynomial as poly
from renderer.polynomial import Polynomial
from renderer.shading import metallic_fraction


@dataclass(frozen=True)
class Amount:
    """A reflection amount: a float times a colour polynomial (None: the float alone)
    and its rgb at render time."""

    scale: float
    poly: Polynomial | None
    value: np.ndarray

    @classmethod
    def of(cls, amount, scene: Scene) -> "Amount":
        if isinstance(amount, float | int):
            return cls(float(amount), None, np.full(3, float(amount)))
        return cls(1.0, poly.from_color(amount), amount.value(scene.symbols))


@dataclass(frozen=True)
class VaryingReflection:
    """An object's reflection that varies with the angle of incidence."""

    high: Amount  # at grazing incidence (MAX)
    low: Amount  # at normal incidence (MIN)
    fresnel: bool
    falloff: float
    metallic: float
    #: the colour polynomials the pigment mixes (one for a plain pigment, a pattern's
    #: leaves) and their render-time rgb, (L, 3)
    pigments: tuple[Polynomial, ...]
    pigment_values: np.ndarray

    @classmethod
    def of(cls, finish: Finish, pigments: tuple[Polynomial, ...], pigment_values: np.ndarray,
           scene: Scene) -> "VaryingReflection | None":
        """The finish's varying reflection, or None when it is one amount at every angle.
        ``pigments``, ``pigment_values``: the colours the object's pigment mixes (a
        pattern's weights them differently at every point)."""
        if finish.reflection_min is None and finish.reflection_metallic == 0.0:
            return None
        low = finish.reflection if finish.reflection_min is None else finish.reflection_min
        return cls(Amount.of(finish.reflection, scene), Amount.of(low, scene), finish.fresnel,
                   float(finish.reflection_falloff), float(finish.reflection_metallic),
                   tuple(pigments), np.asarray(pigment_values, dtype=np.float64))

    def _shares(self, cosine: np.ndarray, ior: np.ndarray | None
                ) -> tuple[np.ndarray, np.ndarray]:
        """The shares ``a`` of MAX and ``b`` of MIN at each ray (ComputeReflectivity)."""
        if self.fresnel:
            a = _fresnel(cosine, ior)
        else:
            if abs(self.falloff - 1.0) > EPSILON:
                fraction = (1.0 - cosine) ** self.falloff
            else:
                fraction = 1.0 - cosine
            a = np.where(np.abs(fraction) < EPSILON, 0.0,
                         np.where(np.abs(fraction - 1.0) < EPSILON, 1.0, fraction))
        return a, 1.0 - a

    def value(self, cosine: np.ndarray, ior: np.ndarray | None,
              weights: np.ndarray | None = None) -> np.ndarray:
        """``(n, 3)``: the reflection's render-time rgb at each ray (POV-Ray's
        ``reflec``, the metallic tint included), arguments as :meth:`terms` takes them."""
        a, b = self._shares(cosine, ior)
        value = a[:, None] * self.high.value + b[:, None] * self.low.value
        if self.metallic:
            tint = metallic_fraction(cosine, np.full(len(cosine), self.metallic))
            colour = self.pigment_values[0] if weights is None else weights @ self.pigment_values
            value = value * (1.0 + tint[:, None] * (colour - 1.0))
        return value

    def terms(self, cosine: np.ndarray, ior: np.ndarray | None,
              weights: np.ndarray | None = None
              ) -> tuple[list[tuple[int, np.ndarray, Polynomial | None]], np.ndarray, np.ndarray]:
        """For rays meeting the surface at ``cosine`` (and the ratio ``ior`` of the
        indices, for Fresnel; ``weights`` (n, L) of the pigment's leaves under a
        pattern): the reflection's (number, scalar per ray, polynomial) terms (the
        number names the term's polynomial whatever the rays), the factor of the ray
        weight, and whether the reflection is zero (no ray)."""
        a, b = self._shares(cosine, ior)
        value = self.value(cosine, ior, weights)
        if self.fresnel:  # of the reflection before its metallic tint
            weight = (a[:, None] * self.high.value + b[:, None] * self.low.value).max(axis=1)
        else:
            weight = np.full(len(cosine), max(self.high.value.max(), self.low.value.max()))
        terms = []
        if self.high.poly is None and self.low.poly is None:
            terms.append((a * self.high.scale + b * self.low.scale, None))
        else:
            for scalars, amount in ((a, self.high), (b, self.low)):
                terms.append((scalars * amount.scale, amount.poly))
        if self.metallic:
            tint = metallic_fraction(cosine, np.full(len(cosine), self.metallic))
            tinted = []
            for s, p in terms:  # the tinted share takes each colour the pigment mixes
                for leaf, pigment in enumerate(self.pigments):
                    share = s * tint if weights is None else s * tint * weights[:, leaf]
                    tinted.append((share, poly.multiply(p, pigment) if p is not None else pigment))
            terms = [(s * (1.0 - tint), p) for s, p in terms] + tinted
        zero = ~np.any(value != 0.0, axis=1)
        kept = [(k, s, p) for k, (s, p) in enumerate(terms)
                if (s != 0.0).any() and (p is None or p)]
        return kept, weight, zero


def _fresnel(cosine: np.ndarray, ior: np.ndarray) -> np.ndarray:
    """Fresnel's reflectance for unpolarised light, clipped to [0, 1]; 1 where
    ``ior^2 + cos^2 - 1 <= 0`` (ComputeReflectivity)."""
    squared = ior * ior + cosine * cosine - 1.0
    ok = squared > 0.0
    g = np.sqrt(np.where(ok, squared, 1.0))
    c = cosine
    f = 0.5 * (g - c) ** 2 / (g + c) ** 2
    f = f * (1.0 + (c * (g + c) - 1.0) ** 2 / (c * (g - c) + 1.0) ** 2)
    return np.where(ok, np.clip(f, 0.0, 1.0), 1.0)
