"""The attributes of a scene's objects as columns, read in one pass.

The set-up of a render (the drawable check, the shapes, the materials) reads a few
attributes of every object.  Read one attribute at a time, each pass visits every
object in memory again; a scene of 100,000 objects spread over the heap by the
parser then spends most of its set-up on those visits.  One pass gathers what the
set-up reads into lists (docs/renderer.md, "Speed").
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from itertools import chain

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
    #: :func:`distinct_by_identity` of ``textures``, taken when first asked for
    _textures_by_identity: tuple[list[Texture], np.ndarray] | None = field(
        default=None, init=False, repr=False)

    def textures_by_identity(self) -> tuple[list[Texture], np.ndarray]:
        """The distinct textures by identity and each object's index among them
        (:func:`distinct_by_identity`): the drawable check and the materials read both."""
        if self._textures_by_identity is None:
            self._textures_by_identity = distinct_by_identity(self.textures)
        return self._textures_by_identity

    @classmethod
    def of(cls, objects: Sequence[Object]) -> "ObjectColumns":
        kinds, params, transforms, textures = [], [], [], []
        add_kind, add_params, add_transform, add_texture = (
            kinds.append, params.append, transforms.append, textures.append)
        unusual = []  # the first object with an attribute that is not Object's default
        rest = iter(objects)
        with collector_paused():
            # the objects before it: their other columns are the defaults, made whole at
            # the end (an append each was a fifth of this loop: docs/scale.md)
            for obj in rest:
                if (obj.clip is not None or obj.bounds or obj.features or not obj.casts_shadow
                        or obj.flags or obj.interior_texture is not None):
                    unusual.append(obj)
                    break
                shape = obj.shape
                add_kind(shape.kind)
                add_params(shape.params)
                add_transform(obj.transform)
                add_texture(obj.texture)
            plain = len(kinds)
            clips, bounds, features, casts, flags, interior_textures = (
                [None] * plain, [()] * plain, [()] * plain, [True] * plain,
                [frozenset()] * plain, [None] * plain)
            # from it on, every column an append each (one loop: a row tuple per object
            # taken apart column by column after was 1.3x slower)
            (add_clip, add_bounds, add_features, add_casts, add_flags, add_interior) = (
                clips.append, bounds.append, features.append, casts.append, flags.append,
                interior_textures.append)
            for obj in chain(unusual, rest):
                shape = obj.shape
                add_kind(shape.kind)
                add_params(shape.params)
                add_transform(obj.transform)
                add_texture(obj.texture)
                add_clip(obj.clip)
                add_bounds(obj.bounds)
                add_features(obj.features)
                add_casts(obj.casts_shadow)
                add_flags(obj.flags)
                add_interior(obj.interior_texture)
        return cls(kinds, params, transforms, textures, clips, bounds, features,
                   np.array(casts, dtype=bool).reshape(len(kinds)), flags, interior_textures)

def distinct_by_identity(items: Sequence) -> tuple[list, np.ndarray]:
    """The distinct objects of ``items`` by identity, in the order of their first rows,
    and the index of each row's among them (int64).  A loop's objects come one after
    another, so rows of one object mostly come in runs: the runs are told apart (one
    numpy comparison of neighbours), and only their first rows are sorted.

    Examples
    --------
    >>> a, b = [1], [1]
    >>> distinct, index = distinct_by_identity([a, a, b, a, b])
    >>> [x is a for x in distinct], index.tolist()
    ([True, False], [0, 0, 1, 0, 1])
    """
    n = len(items)
    identity = np.fromiter(map(id, items), dtype=np.int64, count=n)
    starts = np.flatnonzero(np.r_[True, identity[1:] != identity[:-1]]) if n else identity
    _, first, run_of = np.unique(identity[starts], return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")  # the distinct ones by their first run
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    index = np.repeat(rank[run_of.reshape(len(starts))], np.diff(np.r_[starts, n]))
    return [items[starts[first[u]]] for u in order.tolist()], index
