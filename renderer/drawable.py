"""What the renderer draws, and the parts of a scene it does not draw yet.

The front end reads the whole language and keeps, as ``ddrlang.scene.Feature``
records with their places, what ddrc does not model yet (a pattern, a normal,
CSG, radiosity).  The renderer draws a scene only when it has none:
:func:`check_drawable` names the first one, so the user learns exactly what
stands in the way and where.
"""
from __future__ import annotations

from ddrlang.scene import Feature, PatternPigment, Scene, Texture, pigment_leaves

from renderer.patterns import drawn
from renderer.patterns.noisy import OWN_TURBULENCE
from renderer.scene_columns import ObjectColumns
from renderer.patterns.normals import drawn_normal
from renderer.shapes import SHAPES


#: What ddrc will never draw exactly: its result is random (``crand``, jittered area
#: lights, focal blur) or global illumination (radiosity, photons, media), which a
#: picture of polynomials in the scene's colours cannot hold.
NEVER_EXACT = ("'radiosity'", "'photons'", "'media'", "'crand'", "'jitter'", "'focal_point'",
               "'aperture'", "'subsurface'")


#: The shapes whose own uv coordinates (POV-Ray 3.7's UVCoord, for uv_mapping) ddrc does
#: not have yet; the others' are their Shape.uv (a cone's and a cylinder's ObjectBase's:
#: POV-Ray 3.7 gives them none of their own).
UV_NOT_DRAWN = frozenset({"bicubic_patch", "lathe", "sor"})

#: How to draw a scene without a part ddrc never draws exactly, where there is a way.
WITHOUT = {"'jitter'": "; '// ddr: ignore jitter' in the scene draws its area lights and "
                       "rainbows unjittered (as POV-Ray does without 'jitter')"}


def describe(feature: Feature) -> str:
    """What stands in the way, in a user's words."""
    if feature.name in NEVER_EXACT:
        if feature.name in WITHOUT:
            return (f"{feature.name} is not drawn by ddrc: it is random, so ddrc cannot "
                    f"reproduce it{WITHOUT[feature.name]}")
        return f"{feature.name} is not drawn by ddrc: it cannot reproduce it exactly"
    return f"{feature.name} is not drawn by ddrc yet"


class NotDrawnError(Exception):
    """The scene has a part the renderer does not draw yet (``feature``)."""

    def __init__(self, feature: Feature):
        self.feature = feature
        super().__init__(describe(feature))


def undrawn(scene: Scene, columns: ObjectColumns | None = None) -> list[Feature]:
    """Every part of ``scene`` the renderer does not draw, scene-wide ones first,
    then the objects' in order (each feature once).  A texture is looked at once
    however many objects share it.  ``columns``: the objects' (read here if None)."""
    found: list[Feature] = list(scene.features)
    if scene.fogs:  # ComputeShadowMedia fogs each shadow ray of such a light
        found.extend(Feature("an area light's media_attenuation in fog", light.span)
                     for light in scene.lights
                     if light.fogged and not light.shadowless and light.area is not None)
    if columns is None:
        columns = ObjectColumns.of(scene.objects)
    distinct = {id(texture): texture  # each texture once, by identity
                for texture in columns.textures_by_identity()[0]}
    inside = columns.interior_textures
    if inside.count(None) < len(inside):  # and each interior texture
        distinct.update((id(texture), texture) for texture in inside if texture is not None)
    area_lights = any(light.area is not None for light in scene.lights)
    of_texture = {key: _undrawn_in_texture(texture, area_lights) + (_uses_uv(texture),)
                  for key, texture in distinct.items()}
    # the objects one by one only where one of them may have something undrawn
    if (any(any(parts) for parts in of_texture.values())
            or any(columns.features) or not set(columns.kinds) <= SHAPES.keys()):
        found.extend(_undrawn_objects(scene, of_texture))
    if scene.sky is not None:
        for pigment in scene.sky.pigments:
            found.extend(_undrawn_patterns(pigment))
            if _uses_uv(Texture(pigment=pigment)):  # a sky has no surface
                found.append(Feature("uv_mapping in a sky_sphere", pigment.span))
    return list(dict.fromkeys(found))


def _undrawn_objects(scene: Scene, of_texture: dict) -> list[Feature]:
    """The objects' undrawn parts in order, ``of_texture`` giving each texture's (by
    identity)."""
    found: list[Feature] = []
    for obj in scene.objects:
        if obj.shape.kind not in SHAPES and not obj.features:
            found.append(Feature(f"the object '{obj.shape.kind}'", obj.span))
        found.extend(obj.features)
        for texture in (obj.texture, obj.interior_texture):  # its own, then its inside's
            if texture is None:
                continue
            features, at_object, layered, uv = of_texture[id(texture)]
            found.extend(features)
            found.extend(Feature(name, obj.span) for name in at_object)
            if uv and obj.shape.kind in UV_NOT_DRAWN:
                found.append(Feature(f"uv_mapping on the object '{obj.shape.kind}'", obj.span))
            if any(_refracts_through_layers(layers, obj, scene) for layers in layered):
                found.append(Feature("a layered texture on an object with an ior", obj.span))
    return found


def _undrawn_in_texture(texture: Texture,
                        area_lights: bool) -> tuple[list[Feature], list[str], list[Texture]]:
    """What the renderer does not draw in ``texture`` (of each texture a texture
    pattern mixes, too), the names of what it does not draw on an object of it
    (which the object's place names), and its layered textures (itself, or those a
    pattern mixes), which an object's interior may not refract through;
    ``area_lights``: whether the scene has one."""
    if texture.blend is not None:
        found = _undrawn_patterns(texture.blend) + list(texture.features)
        at_object: list[str] = []
        layered: list[Texture] = []
        for mixed in texture.blend.leaves():
            features, names, layers = _undrawn_in_texture(mixed, area_lights)
            found.extend(features)
            at_object.extend(names)
            layered.extend(layers)
        if _warped_textures(texture.blend):
            found.append(Feature("turbulence in a texture pattern of patterned textures",
                                 texture.blend.span))
        return found, list(dict.fromkeys(at_object)), layered
    found = []
    layers = texture.layers()
    for layer in layers:  # the patterns before the modifiers they have
        found.extend(_undrawn_patterns(layer.pigment))
    found.extend(texture.undrawn())
    if texture.normal is not None:
        found.extend(Feature(f"the normal pattern '{n.pattern.kind}'", n.span)
                     for n in texture.normal.normals() if not drawn_normal(n.pattern.kind))
    at_object = []
    if texture.below and any(layer.finish.conserve_energy for layer in layers):
        at_object.append("'conserve_energy' in a layered texture")
    if area_lights and any(layer.finish.irid for layer in layers):
        # POV-Ray's irid takes each area light sample's own direction
        at_object.append("'irid' under an area light")
    return found, at_object, [texture] if texture.below else []


def _uses_uv(texture: Texture) -> bool:
    """Whether a pigment of the texture (of a layer, or of a texture it mixes) is
    uv_mapped."""
    if texture.blend is not None:
        return any(map(_uses_uv, texture.blend.leaves()))
    return any(isinstance(layer.pigment, PatternPigment) and any(
        p.pattern.kind == "uv_mapping" for p in layer.pigment.patterns())
        for layer in texture.layers())


def _warped_textures(pattern: PatternPigment, warped: bool = False) -> bool:
    """Whether a texture pattern (or one it is nested in: ``warped``) moves the point by
    classic turbulence (a warp, not part of its pattern) before textures with a pattern
    or a normal of their own are evaluated there: the renderer evaluates those in world
    space."""
    warped = warped or bool(pattern.warps) or ("turbulence" in pattern.pattern.params
                                               and pattern.pattern.kind not in OWN_TURBULENCE)
    for _, entry in pattern.entries:
        if isinstance(entry, PatternPigment):
            if _warped_textures(entry, warped):
                return True
        elif warped and any(isinstance(layer.pigment, PatternPigment) or layer.normal is not None
                            for layer in entry.layers()):
            return True
    return False


def _undrawn_patterns(pigment) -> list[Feature]:
    """The patterns of ``pigment`` that renderer.patterns does not draw yet."""
    if not isinstance(pigment, PatternPigment):
        return []
    return [Feature(f"the pigment pattern '{p.pattern.kind}'", p.span)
            for p in pigment.patterns() if not drawn(p.pattern.kind)]


def check_drawable(scene: Scene, columns: ObjectColumns | None = None) -> None:
    """Raise NotDrawnError for the first part of ``scene`` the renderer does not draw
    (``columns``: the objects', as :func:`undrawn` takes them)."""
    missing = undrawn(scene, columns)
    if missing:
        raise NotDrawnError(missing[0])


def _refracts_through_layers(texture: Texture, obj, scene: Scene) -> bool:
    """Whether light may pass a layered texture into an interior that bends it: a total
    internal reflection there is unfiltered and replaces every layer's reflection,
    which the tracer does not do for layers."""
    if not texture.below or obj.interior is None or obj.interior.ior == 1.0:
        return False
    bottom = texture.below[-1]
    return any(any(leaf.filter_transmit(scene.symbols)) for leaf in pigment_leaves(bottom.pigment))
