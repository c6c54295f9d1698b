"""The sky_sphere: what a ray that hits nothing sees, as POV-Ray 3.7 composes it.

``source/backend/render/trace.cpp`` (ComputeSky).  The sky's pigments are layers, the
last written on top, over the background; at a ray's direction each layer ``k`` has
a colour ``c_k`` with filter ``f_k`` and transmit ``t_k`` (its pattern's leaf
colours weighted).  A scene of language version 3.7 or later composes them as a
layered texture does::

    colour = sum_k E (1 - f_k - t_k) c_k prod_{m above k} (f_m c_m + t_m)
             + B prod_m (f_m c_m + t_m)

and an older scene (no ``#version``, or one below 3.7) as POV-Ray 3.6 did::

    colour = E sum_k (1 - f_k - t_k) c_k (|prod_{m above k} f_m| + |prod_{m above k} t_m|)
             + B (prod_m c_m prod_m f_m + prod_m t_m)

with ``E`` the sky's emission and ``B`` the background's rgb.  Each is a sum of
products of colours whose coefficients depend on the ray only: a product is a
*key*, a sorted tuple of factor indices (:data:`EMISSION`, :data:`BACKGROUND`, then
the leaves of the layers in order), and a ray's colour a dict from keys to per-ray
scalars.  A layer that is opaque everywhere hides what lies below it, so those
layers are left out.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ddrlang.scene import Color, PatternPigment, Scene, pigment_leaves
from renderer import polynomial as poly
from renderer.patterns import leaf_weights
from renderer.patterns.registry import PatternSettings
from renderer.polynomial import Polynomial

#: The factor indices of the sky's emission and of the background colour.
EMISSION, BACKGROUND = 0, 1

Key = tuple[int, ...]
#: Per-ray scalars of products of factors: what a batch of rays sees.
Expansion = dict[Key, np.ndarray]


def _times(first: Expansion, second: Expansion) -> Expansion:
    """The product of two expansions, without products that vanish on every ray."""
    product: Expansion = {}
    for key1, scalars1 in first.items():
        for key2, scalars2 in second.items():
            scalars = scalars1 * scalars2
            if not scalars.any():
                continue
            key = tuple(sorted(key1 + key2))
            product[key] = product[key] + scalars if key in product else scalars
    return product


def _plus(total: Expansion, more: Expansion) -> None:
    """Add ``more`` into ``total``."""
    for key, scalars in more.items():
        total[key] = total[key] + scalars if key in total else scalars


@dataclass(frozen=True)
class SkyLayer:
    """One pigment of the sky: its pattern (None for one colour), and its leaf colours'
    factor indices, filters and transmits."""

    pattern: PatternPigment | None
    factors: tuple[int, ...]
    filters: np.ndarray
    transmits: np.ndarray

    def weights(self, directions: np.ndarray, settings: PatternSettings) -> np.ndarray:
        """``(n, L)``: the weight of each leaf colour in each direction."""
        if self.pattern is None:
            return np.ones((len(directions), 1))
        return leaf_weights(self.pattern, directions, settings)


@dataclass
class SkyModel:
    """The sky, prepared: its layers (the top one first), its factors' polynomials
    and whether it composes them as POV-Ray 3.6 did (``legacy``)."""

    layers: list[SkyLayer]
    factors: list[Polynomial]
    legacy: bool
    _products: dict[Key, Polynomial] = field(default_factory=dict)

    @classmethod
    def of(cls, scene: Scene) -> "SkyModel":
        """The model of ``scene.sky`` (which is not None)."""
        sky = scene.sky
        factors = [poly.from_color(sky.emission), poly.from_color(scene.background)]
        layers = []
        for pigment in reversed(sky.pigments):
            leaves = pigment_leaves(pigment)
            amounts = np.array([leaf.filter_transmit(scene.symbols) for leaf in leaves],
                               dtype=np.float64)
            first = len(factors)
            factors.extend(poly.from_color(leaf) for leaf in leaves)
            layers.append(SkyLayer(pigment if isinstance(pigment, PatternPigment) else None,
                                   tuple(range(first, len(factors))), amounts[:, 0],
                                   amounts[:, 1]))
            if not amounts.any():  # opaque everywhere: nothing below shows
                break
        return cls(layers, factors, sky.legacy)

    def polynomial(self, key: Key) -> Polynomial:
        """The product of the factors ``key`` names."""
        if key not in self._products:
            self._products[key] = poly.multiply(*(self.factors[i] for i in key))
        return self._products[key]

    def expansion(self, directions: np.ndarray, settings: PatternSettings) -> Expansion:
        """What rays in ``directions`` (unit vectors) see, per product of factors."""
        n = len(directions)
        ones = np.ones(n)
        total: Expansion = {}
        if self.legacy:
            beneath, filters, transmits = ones, ones, ones  # |prod f| + |prod t| above
            colours: Expansion = {(): ones}  # prod c above
        else:
            through: Expansion = {(): ones}  # prod (f c + t) above
        for layer in self.layers:
            weights = layer.weights(directions, settings)
            filter_, transmit = weights @ layer.filters, weights @ layer.transmits
            opacity = 1.0 - filter_ - transmit
            colour = {(factor,): weights[:, j] for j, factor in enumerate(layer.factors)}
            if self.legacy:
                _plus(total, _times(colour, {(EMISSION,): beneath * opacity}))
                filters, transmits = filters * filter_, transmits * transmit
                beneath = np.abs(filters) + np.abs(transmits)
                colours = _times(colours, colour)
            else:
                _plus(total, _times(_times(colour, through), {(EMISSION,): opacity}))
                passed = {key: scalars * filter_ for key, scalars in colour.items()}
                _plus(passed, {(): transmit})
                through = _times(through, passed)
        if self.legacy:
            _plus(total, _times(colours, {(BACKGROUND,): filters}))
            _plus(total, {(BACKGROUND,): transmits})
        else:
            _plus(total, _times(through, {(BACKGROUND,): ones}))
        return total

