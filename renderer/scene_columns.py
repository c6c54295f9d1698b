"""The attributes of a scene's objects as columns, read in one pass.

The set-up of a render (the drawable check, the shapes, the materials) reads a few
attributes of every object.  Read one attribute at a time, each pass visits every
object in memory again; a scene of 100,000 objects spread over the heap by the
parser then spends most of its set-up on those visits.  One pass gathers what the
set-up reads into lists (docs/renderer.md, "Speed").
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from operator import itemgetter

import numpy as np

from ddrlang.scene import Feature, Object, Region, RayBound, Texture, collector_paused


@dataclass
class ObjectColumns:
    """Per object, in object order: its shape keyword and parameters, transform,
    texture, clip region, bounds, undrawn features, whether it casts a shadow, its
    flags and its interior texture (None for none)."""

    kinds: list[str]
    params: list[Mapping]
    transforms: list[np.ndarray]
    textures: list[Texture]
    clips: list[Region | None]
    bounds: list[tuple[RayBound, ...]]
    features: list[tuple[Feature, ...]]
    casts_shadow: np.ndarray  # (n,) bool
    flags: list[frozenset[str]]
    interior_textures: list[Texture | None]

    @classmethod
    def of(cls, objects: Sequence[Object]) -> "ObjectColumns":
        with collector_paused():
            rows = [(obj.shape.kind, obj.shape.params, obj.transform, obj.texture, obj.clip,
                     obj.bounds, obj.features, obj.casts_shadow, obj.flags, obj.interior_texture)
                    for obj in objects]
            (kinds, params, transforms, textures, clips, bounds, features, casts, flags,
             interior_textures) = (list(map(itemgetter(column), rows)) for column in range(10))
            del rows  # freed before the collector resumes, which would walk its tuples
        return cls(kinds, params, transforms, textures, clips, bounds, features,
                   np.array(casts, dtype=bool).reshape(len(kinds)), flags, interior_textures)
