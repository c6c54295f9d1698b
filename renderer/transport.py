"""Light through transparent surfaces: transmitted and refracted rays, coloured shadows.

POV-Ray 3.7, ``source/backend/render/trace.cpp`` (ComputeLightedTexture,
ComputeRefraction, TraceRefractionRay, TracePointLightShadowRay,
ComputeShadowColour, ComputeShadowTexture) and docs/povray-shading.md,
"Transparency".  A pigment with filter ``f`` and transmit ``t`` lets through
``filCol = C*f + t`` of what lies behind it: a polynomial in the pigment's
colours, so the path polynomial of a transmitted ray is the ray's path times
``filCol`` and the picture stays a polynomial in the scene's colours.

- ComputeRefraction runs where ``trans = min(1, |grey(filCol)|)`` exceeds
  ``adc_bailout``; the transmitted ray's weight is the ray's times ``max |filCol|``,
  and TraceRay drops it below ``adc_bailout`` or at ``max_trace_level`` (a total
  internal reflection still replaces the surface's own reflection then).
- Every ray carries the interiors it is in (an ordered list, as POV-Ray's
  ``Ray::GetInteriors``); at a hit the list and the ratio of indices of
  refraction follow ComputeRefraction.  A ratio of 1 continues the ray in the
  same direction without a new trace level; any other refracts it by Heckbert's
  method, or reflects it totally (then unfiltered, and the surface's own
  reflection is not traced: it is the same ray).
- Inside an interior with ``fade_distance``, the light is multiplied by
  ``1 / (1 + (d/fade_distance)^fade_power)`` (``exp(-d/fade_distance)`` for
  ``fade_power >= 1000``) over the distance ``d`` it travelled inside.
- A shadow ray passes transparent objects: each surface it crosses multiplies
  the light by that surface's ``filCol`` and, where the shadow ray is inside the
  object, by the fade of the distance since the previous crossing (here
  ComputeShadowTexture asks for ``fade_power > 0``).  The shadow ray starts in the
  interiors of the ray that hit the lit point and enters or leaves an interior at
  each crossing (ComputeShadowMedia).  Opaque objects block it, and so does a
  crossing whose light (``filCol`` times the fade) has a mean magnitude of its rgb
  below ``adc_bailout`` (ComputeShadowColour).

The tree is fixed at render time, as for reflections: which rays exist depends on
the render-time colours through ``adc_bailout`` and the ``trans`` test.  The camera
is taken to be outside every object (POV-Ray starts camera rays inside the objects
that contain the camera; that changes only where such an object has an ``ior``
other than 1 or a fade).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ddrlang.scene import EPSILON, Interior, Scene
from renderer.lights import SHADOW_TOLERANCE
from renderer.shading import reflect, reflect_above
from renderer.vectors import GREY, dot, normalize, take_rows
#: ``fade_power`` from which the fade is exponential (ComputeLightedTexture).
EXPONENTIAL_FADE_POWER = 1000.0
#: The atmosphere's index of refraction.
ATMOSPHERE_IOR = 1.0


@dataclass(frozen=True)
class Transition:
    """What crossing one surface does to a ray's interiors: the list after it and the
    ratio of the indices of refraction (ComputeRefraction)."""

    inside: int  # index of the interiors after the crossing
    ior: float


class Transport:
    """The scene's transparent objects and interiors, and the per-tile table of the
    interior lists that rays are in."""

    def __init__(self, scene: Scene, materials, material_of: np.ndarray, owner: np.ndarray):
        """``materials``: the distinct materials, ``material_of`` each object's index
        into them (the layers of a layered texture count as objects, ``owner`` giving
        the scene's object each belongs to).  A tracer of the same scene takes a
        shallow copy: everything but the per-tile tables stays shared."""
        objects = scene.objects
        #: per object: the index of its interior (objects of a union share theirs)
        self.interior_of = np.empty(len(objects), dtype=np.int64)
        self.interiors: list[Interior] = []
        numbers: dict[int, int] = {}
        hollow: list[bool] = []  # each object makes its interior hollow or not (Post_Process)
        for k, obj in enumerate(objects):
            key = id(obj.interior) if obj.interior is not None else -1 - k
            if key not in numbers:
                numbers[key] = len(self.interiors)
                self.interiors.append(obj.interior or Interior())
                hollow.append(obj.hollow)
            self.interior_of[k] = numbers[key]
            hollow[numbers[key]] = obj.hollow
        self.hollow_interior = np.array(hollow, dtype=bool)
        self.interior_of = self.interior_of[owner]
        self.transmits = np.array([m.transparent for m in materials], dtype=bool)[material_of]
        values = [m.transmission_value if m.transmission is not None else np.zeros(3)
                  for m in materials]
        #: render-time rgb of each object's ``filCol`` (a pattern's varies over the
        #: surface: the tracer gives it per ray)
        self.transmission_value = np.array(values).reshape(len(materials), 3)[material_of]
        self.trans = np.minimum(1.0, np.abs(self.transmission_value @ GREY))
        self.transmission_weight = np.abs(self.transmission_value).max(axis=1,
                                                                        initial=0.0)
        self.start_tile()

    def start_tile(self) -> None:
        """Forget the interior lists (renderer.render.Tracer.start_tile)."""
        self.inside_lists: list[tuple[int, ...]] = [()]
        self._list_index: dict[tuple[int, ...], int] = {(): 0}
        self._transitions: dict[tuple[int, int], Transition] = {}

    def list_index(self, interiors: tuple[int, ...]) -> int:
        """The index of the interior list ``interiors`` in this tile's table."""
        index = self._list_index.get(interiors)
        if index is None:
            index = self._list_index[interiors] = len(self.inside_lists)
            self.inside_lists.append(interiors)
        return index

    def transition(self, inside: int, interior: int) -> Transition:
        """ComputeRefraction's rules for a ray in interiors ``inside`` crossing a surface
        of ``interior``: nested objects count as outside their container, the overlap
        of two as the one entered last."""
        key = (inside, interior)
        found = self._transitions.get(key)
        if found is not None:
            return found
        current = self.inside_lists[inside]
        ior_of = self.interiors
        own = ior_of[interior].ior
        if not current:  # entering from the atmosphere
            after, ratio = (interior,), ATMOSPHERE_IOR / own
        elif current[-1] == interior:  # leaving the innermost object
            after = current[:-1]
            ratio = own / (ior_of[after[-1]].ior if after else ATMOSPHERE_IOR)
        elif interior in current:  # leaving an overlap
            position = current.index(interior)
            after, ratio = current[:position] + current[position + 1:], 1.0
        else:  # entering an object inside another
            after, ratio = current + (interior,), ior_of[current[-1]].ior / own
        found = self._transitions[key] = Transition(self.list_index(after), ratio)
        return found

    def toggled(self, inside: np.ndarray, objects: np.ndarray) -> np.ndarray:
        """The interiors of shadow rays after crossing a surface of each of ``objects``:
        ComputeShadowMedia leaves an interior the ray is in and enters any other."""
        after = np.empty_like(inside)
        keys = inside * len(self.interiors) + self.interior_of[objects]
        for key in np.unique(keys):
            current = self.inside_lists[int(key // len(self.interiors))]
            interior = int(key % len(self.interiors))
            if interior in current:
                position = current.index(interior)
                changed = current[:position] + current[position + 1:]
            else:
                changed = current + (interior,)
            after[keys == key] = self.list_index(changed)
        return after

    def hollow(self, inside: np.ndarray) -> np.ndarray:
        """Bool per ray: whether every interior the ray is in is hollow (so that fog
        reaches the ray: POV-Ray's IsHollowRay)."""
        lists = self.inside_lists
        per_list = np.array([bool(self.hollow_interior[list(members)].all()) if members else True
                             for members in lists])
        return per_list[inside]

    def relative_ior(self, inside: np.ndarray, obj: int) -> np.ndarray:
        """Per ray: the ratio of indices Fresnel reflection uses (ComputeRelativeIOR)."""
        interior = int(self.interior_of[obj])
        own = self.interiors[interior].ior
        ratio = np.empty(len(inside))
        for key in np.unique(inside):
            current = self.inside_lists[int(key)]
            if not current:  # entering from the atmosphere
                value = own / ATMOSPHERE_IOR
            elif interior in current:
                value = (ATMOSPHERE_IOR / own if len(current) == 1
                         else self.interiors[current[-1]].ior / own)
            else:
                value = own / self.interiors[current[-1]].ior
            ratio[inside == key] = value
        return ratio

    def is_inside(self, inside: np.ndarray, objects: np.ndarray) -> np.ndarray:
        """Bool per ray: whether interiors ``inside[i]`` hold object ``objects[i]``'s."""
        interior = self.interior_of[objects]
        result = np.zeros(len(inside), dtype=bool)
        for key in np.unique(inside):
            mine = inside == key
            members = self.inside_lists[int(key)]
            if members:
                result[mine] = np.isin(interior[mine], members)
        return result

    def fade(self, objects: np.ndarray, distance: np.ndarray, inside_mask: np.ndarray,
             shadow: bool) -> np.ndarray | None:
        """The fade factor over ``distance`` travelled inside each ray's object (1 where
        the ray is not inside it or it does not fade); None when nothing fades."""
        factor = None
        for number in np.unique(self.interior_of[objects]):
            interior = self.interiors[int(number)]
            if abs(interior.fade_distance) <= EPSILON or (shadow and interior.fade_power <= 0.0):
                continue
            mine = np.flatnonzero(inside_mask & (self.interior_of[objects] == number))
            if mine.size == 0:
                continue
            if factor is None:
                factor = np.ones(len(objects))
            depth = distance[mine] / interior.fade_distance
            with np.errstate(over="ignore"):  # far inside: no light
                if interior.fade_power >= EXPONENTIAL_FADE_POWER:
                    factor[mine] = np.exp(-depth)
                else:
                    factor[mine] = 1.0 / (1.0 + depth ** interior.fade_power)
        return factor


@dataclass
class Transmitted:
    """The rays a batch of hits sends on through transparent surfaces."""

    source: np.ndarray  # (m,) rows of the hits that send them
    origin: np.ndarray
    direction: np.ndarray
    inside: np.ndarray  # (m,) interiors of the new rays
    scale_factor: np.ndarray  # (m,) fade inside the object just left
    weight_factor: np.ndarray  # (m,) max |filCol|
    filtered: np.ndarray  # (m,) bool: the ray carries filCol (False: total reflection)
    new_level: np.ndarray  # (m,) bool: the ray is a new trace level (refracted, reflected)
    total_reflection: np.ndarray  # (n,) bool over the hits: their reflection is this ray


def transmitted_rays(transport: Transport, direction, point, normal, depth, obj, inside,
                     level, weight, max_trace_level: int, adc_bailout: float,
                     value: np.ndarray | None = None, raw=None) -> Transmitted | None:
    """The transmitted, refracted and totally reflected rays of the hits (all
    arrays per hit; ``normal`` faces the ray), or None when there are none.
    ``value``: the render-time rgb of ``filCol`` per hit, where it varies over a
    surface (None: each object's).  ``raw``: the surfaces' own normals (facing the
    ray) where ``normal`` is a perturbed one, which may face away: it refracts turned
    towards the ray, and a totally reflected ray is kept on the ray's side, as
    POV-Ray's ComputeRefraction and ComputeReflection do."""
    if value is None:
        w1, trans = transport.transmission_weight[obj], transport.trans[obj]
    else:
        w1 = np.abs(value).max(axis=1)
        trans = np.minimum(1.0, np.abs(value @ GREY))
    # ComputeRefraction runs wherever the surface lets light through: a total internal
    # reflection there replaces the surface's own reflection even where the trace limits
    # then stop its ray (TraceRay tests them)
    candidates = np.flatnonzero(transport.transmits[obj] & (trans > adc_bailout))
    if candidates.size == 0:
        return None
    o = obj[candidates]
    ray_inside = inside[candidates]
    n_rays = len(candidates)
    new_inside = np.empty(n_rays, dtype=np.int64)
    ratio = np.empty(n_rays)
    keys = ray_inside * len(transport.interiors) + transport.interior_of[o]
    for key in np.unique(keys):
        mine = keys == key
        crossing = transport.transition(int(key // len(transport.interiors)),
                                        int(key % len(transport.interiors)))
        new_inside[mine] = crossing.inside
        ratio[mine] = crossing.ior
    d = take_rows(direction, candidates)
    n = take_rows(normal, candidates)
    if raw is not None:
        perturbed = n
        n = perturbed * np.where(dot(perturbed, d) > 0.0, -1.0, 1.0)[:, None]
    new_direction = d.copy()
    refracts = np.abs(ratio - 1.0) >= EPSILON
    total = np.zeros(n_rays, dtype=bool)
    r = np.flatnonzero(refracts)
    if r.size:
        cos = -dot(take_rows(d, r), take_rows(n, r))  # >= 0: the normal faces the ray
        eta = ratio[r]
        root = 1.0 + eta * eta * (cos * cos - 1.0)
        total[r] = root < 0.0
        bent = r[root >= 0.0]
        ok = root >= 0.0
        t = eta[ok] * cos[ok] - np.sqrt(root[ok])
        new_direction[bent] = eta[ok][:, None] * take_rows(d, bent) + t[:, None] * take_rows(n, bent)
        mirrored = r[~ok]
        if mirrored.size:  # total internal reflection: ComputeReflection's ray, unfiltered
            d_mirrored = take_rows(d, mirrored)
            new_direction[mirrored] = normalize(
                reflect(d_mirrored, take_rows(n, mirrored)) if raw is None else
                reflect_above(d_mirrored, take_rows(perturbed, mirrored),
                              take_rows(raw, candidates[mirrored])))
            new_inside[mirrored] = ray_inside[mirrored]
    total_reflection = np.zeros(len(obj), dtype=bool)
    total_reflection[candidates[total]] = True
    traced = np.flatnonzero((level[candidates] < max_trace_level)
                            & (weight[candidates] * w1[candidates] >= adc_bailout))
    source, o = candidates[traced], o[traced]
    was_inside = transport.is_inside(ray_inside[traced], o)
    fade = transport.fade(o, depth[source], was_inside, shadow=False)
    return Transmitted(source=source, origin=take_rows(point, source),
                       direction=take_rows(new_direction, traced), inside=new_inside[traced],
                       scale_factor=np.ones(len(source)) if fade is None else fade,
                       weight_factor=w1[source], filtered=~total[traced],
                       new_level=refracts[traced], total_reflection=total_reflection)


def shadow_crossings(transport: Transport, shapes, objects: list[int], through,
                     point, direction, distance, inside):
    """The transparent surfaces the shadow rays cross on their way to the light.

    ``shapes``/``objects``: the transparent shadow casters and their object indices;
    ``through``: the point every ray ends at (renderer.lights.end_point) or None.
    Yields, surface after surface along the rays, ``(rays, objects, fade, points,
    parts, depths, interiors)``: the rays that cross one more surface, its object, the
    fade over the distance travelled inside it up to the crossing (None when none
    fades), the crossing points, the parts of the shapes crossed, the distances from
    the previous crossings and the interiors the rays were in on the way.  TracePointLightShadowRay
    moves the ray to each crossing; its interiors start as those of the ray that hit
    the lit point (``inside``) and change at each crossing.
    """
    active = np.arange(len(point))
    origin, remaining = point, distance
    object_index = np.asarray(objects, dtype=np.int64)
    while active.size:
        best = np.full(len(active), np.inf)
        which = np.full(len(active), -1, dtype=np.int64)
        part = np.zeros(len(active), dtype=np.int64)
        for k, shape in enumerate(shapes):
            t, shape_part = shape.intersect(origin, direction, SHADOW_TOLERANCE, through)
            closer = t < best
            best = np.where(closer, t, best)
            np.putmask(which, closer, k)
            if shape_part is not None:  # a shape of one part gives none
                np.putmask(part, closer, shape_part)
        crossed = np.flatnonzero((which >= 0) & (best < remaining - SHADOW_TOLERANCE)
                                 & (best > SHADOW_TOLERANCE))
        if crossed.size == 0:
            return
        rays = active[crossed]
        hit_objects = object_index[which[crossed]]
        depth = best[crossed]
        inside = inside[crossed]
        direction = take_rows(direction, crossed)
        origin = take_rows(origin, crossed) + depth[:, None] * direction
        yield rays, hit_objects, transport.fade(
            hit_objects, depth, transport.is_inside(inside, hit_objects), shadow=True), origin, \
            part[crossed], depth, inside
        inside = transport.toggled(inside, hit_objects)
        remaining = remaining[crossed] - depth
        active = rays
