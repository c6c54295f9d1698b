"""POV-Ray 3.7's finish terms, split into scalars and colour polynomials.

docs/povray-shading.md ("Shading") and ``source/backend/render/trace.cpp``
(ComputeLightedTexture, ComputeDiffuseColour, ComputePhongColour,
ComputeSpecularColour, ComputeReflectivity).  With ``C`` the pigment with filter
``f`` and transmit ``t``, ``att = 1 - f - t``, ``I`` a light colour, ``AL`` the
ambient light::

    att * (C*ambient*AL + C*emission)
    + sum over lights:  att * diffuse (N.L)^brilliance * fade * C*I
                        + (phong c^phong_size + specular c^(1/roughness)) * fade * Hc
    + reflection * Trace(reflected ray)
    + (C*f + t) * Trace(transmitted ray)          (renderer.transport)

with ``Hc = I`` or, for ``metallic m``, ``Hc = I (1 - m(1-F)) + m(1-F) I*C``.  Every
term is a per-ray scalar (geometry and finish) times a product of colours: the
functions here compute the scalars, :class:`Material` holds the colour
polynomials of one object.  Terms that are zero are never evaluated.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ddrlang.scene import Color, Normal, PatternPigment, Scene, Texture
from renderer import polynomial as poly
from renderer.polynomial import Polynomial
from renderer.vectors import dot, norm


def _float_or_color(value, symbols) -> tuple[float, Polynomial | None, np.ndarray]:
    """A finish quantity as (scalar, polynomial or None, render-time rgb)."""
    if isinstance(value, Color):
        return 1.0, poly.from_color(value), value.value(symbols)
    return float(value), None, np.full(3, float(value))


@dataclass
class Material:
    """One object's finish numbers and colour polynomials.

    ``base`` is the light-independent part ``att * (C*ambient*AL + C*emission)``
    and ``diffuse`` the finish's times ``att = 1 - filter - transmit``
    (ComputeLightedTexture: a transparent surface shows less of its own colour);
    ``transmission`` is ``C*filter + transmit``, the polynomial by which light
    through the surface is multiplied (None for an opaque pigment), and
    ``transmission_value`` its rgb at render time;
    ``reflection_scale`` the float reflection (1 for a colour reflection, whose
    polynomial is ``reflection_poly``); ``reflection_weight`` the largest
    component of the reflection at render time, by which POV-Ray multiplies
    the ray weight that it compares with ``adc_bailout``.
    """

    pigment: Polynomial
    base: Polynomial
    diffuse: float
    brilliance: float
    phong: float
    phong_size: float
    specular: float
    roughness: float
    metallic: float
    reflection_scale: float
    reflection_poly: Polynomial | None
    reflection_weight: float
    #: the reflection's rgb at render time
    reflection_value: np.ndarray
    reflects: bool
    lit: bool
    transmission: Polynomial | None = None
    #: ``irid``: its amount, the film's thickness and its turbulence
    irid: float = 0.0
    irid_thickness: float = 0.0
    irid_turbulence: float = 0.0
    #: ``diffuse FRONT, BACK``: the diffuse amount (times ``att``) of light from behind
    diffuse_back: float = 0.0
    transmission_value: np.ndarray | None = None
    #: for a pattern pigment (``pattern`` set): one Material per leaf colour, in the
    #: order of ``pattern.leaves()``, whose ``pigment`` and ``base`` are that colour's
    #: (the finish's, not yet times the opacity, which varies over the surface)
    pattern: PatternPigment | None = None
    leaves: tuple["Material", ...] = ()
    #: the perturbed shading normal (``normal { }``), or None
    normal: Normal | None = None
    #: (L, 3) render-time rgb of the leaf colours
    leaf_values: np.ndarray | None = None
    #: (L, 2) filter and transmit of the leaf colours, which a pattern blends as it
    #: blends their rgb; None when every leaf is opaque
    leaf_filter_transmit: np.ndarray | None = None

    @property
    def transparent(self) -> bool:
        """Whether light passes the surface somewhere (it sends transmitted rays and
        filters shadow rays)."""
        return self.transmission is not None or self.leaf_filter_transmit is not None

    @classmethod
    def from_texture(cls, texture: Texture, scene: Scene) -> "Material":
        f = texture.finish
        # a pattern's filter and transmit vary over the surface: the tracer applies them
        patterned = isinstance(texture.pigment, PatternPigment)
        if patterned:
            pigment, filter_, transmit = {}, 0.0, 0.0
        else:
            pigment = _without_black_constants(poly.from_color(texture.pigment), scene.symbols)
            filter_, transmit = texture.pigment.filter_transmit(scene.symbols)
        opacity = 1.0 - filter_ - transmit
        ambient_light = poly.from_color(scene.settings.ambient_light)
        a_scale, a_poly, _ = _float_or_color(f.ambient, scene.symbols)
        e_scale, e_poly, _ = _float_or_color(f.emission, scene.symbols)

        def base(pigment: Polynomial) -> Polynomial:
            """``C*ambient*AL + C*emission`` of the pigment colour ``C``."""
            ambient = poly.scale(poly.multiply(pigment, ambient_light,
                                               *([a_poly] if a_poly else [])), a_scale)
            emission = poly.scale(poly.multiply(pigment, *([e_poly] if e_poly else [])),
                                  e_scale)
            return poly.add(ambient, emission)

        r_scale, r_poly, r_value = _float_or_color(f.reflection, scene.symbols)
        # a varying reflection sends its rays by renderer.reflectivity, not as these
        reflects = (bool(np.any(r_value != 0.0)) and (r_poly is None or bool(r_poly))
                    and f.reflection_min is None and f.reflection_metallic == 0.0)
        transmission = transmission_value = None
        if filter_ or transmit:
            transmission = poly.add(poly.scale(pigment, filter_), poly.scale(poly.ONE, transmit))
            transmission_value = texture.pigment.value(scene.symbols) * filter_ + transmit
        material = cls(pigment=pigment, base=poly.scale(base(pigment), opacity),
                       diffuse=float(f.diffuse) * opacity, brilliance=float(f.brilliance),
                       phong=float(f.phong), phong_size=float(f.phong_size),
                       specular=float(f.specular), roughness=float(f.roughness),
                       metallic=float(f.metallic), reflection_scale=r_scale,
                       reflection_poly=r_poly, reflection_weight=float(np.max(r_value)),
                       reflection_value=r_value, reflects=reflects,
                       # POV-Ray evaluates lights only when diffuse, phong or specular is non-zero
                       lit=(f.diffuse != 0.0 or f.diffuse_back != 0.0 or f.phong != 0.0
                            or f.specular != 0.0),
                       diffuse_back=float(f.diffuse_back) * opacity,
                       transmission=transmission, transmission_value=transmission_value,
                       irid=float(f.irid), irid_thickness=float(f.irid_thickness),
                       irid_turbulence=float(f.irid_turbulence), normal=texture.normal)
        if patterned:
            colours = texture.pigment.leaves()
            leaves = []
            for colour in colours:
                leaf = _without_black_constants(poly.from_color(colour), scene.symbols)
                leaves.append(replace(material, pigment=leaf, base=base(leaf)))
            amounts = np.array([c.filter_transmit(scene.symbols) for c in colours])
            material = replace(material, pattern=texture.pigment, leaves=tuple(leaves),
                               leaf_values=np.array([c.value(scene.symbols) for c in colours]),
                               leaf_filter_transmit=amounts if amounts.any() else None)
        return material


def _without_black_constants(polynomial: Polynomial, symbols) -> Polynomial:
    """``polynomial`` without the terms of transparent black constants: they carry only
    the filter or transmit a colour expression was given (``White filter 0.7``), and
    their colour is zero."""
    def carrier(symbol) -> bool:
        return not symbol.declared and symbol.transparent and not symbol.value.any()
    return {m: c for m, c in polynomial.items() if not any(carrier(symbols[s]) for s in m)}


def reflect(direction: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """``D - 2 (D.N) N`` for ``(n,3)`` directions and normals."""
    d_dot_n = dot(direction, normal)
    return direction - 2.0 * d_dot_n[:, None] * normal


def reflect_above(direction: np.ndarray, normal: np.ndarray, raw: np.ndarray) -> np.ndarray:
    """The mirror of ``direction`` about a perturbed ``normal``, kept on the ray's side of
    the surface (normal ``raw``) as POV-Ray's ComputeReflection keeps it: a ray that
    would leave below the surface is the mirror about ``raw`` if it also goes against
    ``normal``, else it is reflected once more, about ``raw``.  Not unit."""
    mirror = reflect(direction, normal)
    below = dot(mirror, raw)
    fixed = np.flatnonzero(below < 0.0)
    if fixed.size:
        raw_rows = raw[fixed]
        against = dot(mirror[fixed], normal[fixed]) < 0.0
        about_raw = reflect(direction[fixed], raw_rows)
        twice = mirror[fixed] - 2.0 * below[fixed][:, None] * raw_rows
        mirror[fixed] = np.where(against[:, None], about_raw, twice)
    return mirror


def diffuse_factor(cos_incidence: np.ndarray, diffuse: np.ndarray, brilliance: np.ndarray
                   ) -> np.ndarray:
    """``diffuse * (N.L)^brilliance`` (ComputeDiffuseColour)."""
    other = brilliance != 1.0
    if not other.any():  # the default brilliance: no power to take (docs/design.md)
        return diffuse * cos_incidence
    return diffuse * np.where(other, cos_incidence ** brilliance, cos_incidence)


def phong_factor(reflected: np.ndarray, to_light: np.ndarray, phong: np.ndarray,
                 phong_size: np.ndarray) -> np.ndarray:
    """``phong * (R.L)^phong_size`` where ``R.L > 0`` (and > 0.0008 for sizes >= 60)."""
    c = dot(reflected, to_light)
    ok = (c > 0.0) & ((phong_size < 60) | (c > 0.0008))
    return np.where(ok, phong * np.where(ok, c, 1.0) ** phong_size, 0.0)


def specular_factor(normal: np.ndarray, direction: np.ndarray, to_light: np.ndarray,
                    specular: np.ndarray, roughness: np.ndarray) -> np.ndarray:
    """``specular * (N.H/|H|)^(1/roughness)`` with ``H = (L - D)/2`` where positive."""
    halfway = 0.5 * (to_light - direction)
    length = norm(halfway)
    c = dot(halfway, normal) / np.where(length > 0.0, length, 1.0)
    ok = (length > 0.0) & (c > 0.0)
    # roughness 0 is POV-Ray's exponent 0: the highlight's full strength wherever N.H > 0
    exponent = np.divide(1.0, roughness, out=np.zeros_like(roughness, dtype=np.float64),
                         where=roughness != 0.0)
    return np.where(ok, specular * np.where(ok, c, 1.0) ** exponent, 0.0)


def metallic_fraction(cos_incidence: np.ndarray, metallic: np.ndarray) -> np.ndarray:
    """``m (1 - F)``: the share of a highlight tinted by the pigment (ComputePhongColour).

    ``F = clamp(0.014567225/(x-1.12)^2 - 0.011612903, 0, 1)``, ``x = acos(N.L)/(pi/2)``.
    """
    x = np.abs(np.arccos(np.clip(cos_incidence, -1.0, 1.0))) / (np.pi / 2)
    fresnel = np.clip(0.014567225 / (x - 1.12) ** 2 - 0.011612903, 0.0, 1.0)
    return metallic * (1.0 - fresnel)
