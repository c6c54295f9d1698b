"""The symbolic ray tracer: Scene -> PixelExpressions.

One pass over the image, tile by tile.  Rays travel in numpy batches, one
recursion level at a time (camera rays are level 1, each reflection adds 1).
A ray carries, besides origin and direction, its pixel, a scalar ``scale``
(sample weight ``1/aa^2`` times the float reflections along its path), the
POV-Ray ray weight compared with ``adc_bailout``, and a *path*: the index of
the polynomial that is the product of the colour reflections along its path.
At a hit, every finish term is a per-ray scalar times a colour polynomial of
the object (``renderer.shading``); times the path polynomial it gives
``(pixel, monomial, coefficient)`` triplets.  A tile's triplets are summed into
a CSR block; the blocks stack into the ``pixels x monomials`` matrix of
:class:`~renderer.expressions.PixelExpressions`.

What the trace leaves out, as POV-Ray does or because it cannot matter: no
light loop for objects whose diffuse, phong and specular are all zero, no
phong/specular work where they are zero, no shadow rays for shadowless lights
or for points facing away from the light, no reflection rays where the
reflection is zero, beyond ``max_trace_level`` or below ``adc_bailout``.

The tree is fixed at render time: which reflection rays exist depends on the
render-time reflection colours (through ``adc_bailout``), so ``evaluate`` at
other colours is exact for the same tree, which is POV-Ray's picture of the
changed scene unless a changed reflection colour crosses the bailout.
"""
from __future__ import annotations

import copy
import os
import threading
from collections import Counter, deque
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp

from ddrlang.scene import RAY_FLAGS, PatternPigment, Scene, Texture, collector_paused
from renderer import polynomial as poly
from renderer.atmosphere import BOUND_HUGE, fog_models, rainbow_models
from renderer.bvh import ShapeSet
from renderer.camera import primary_rays, shares_origin
from renderer.drawable import check_drawable
from renderer.expressions import PixelExpressions, Symbol, Transfer, stacked
from renderer.lights import (EPSILON, SHADOW_TOLERANCE, SMALL_TOLERANCE, LightRays, area_grid,
                             end_point, grid_weights, light_rays, unshadowed)
from renderer.patterns import leaf_weights
from renderer.patterns.blend import reads_surface, visited_leaf_weights
from renderer.patterns.registry import Surface
from renderer.patterns.normals import shading_normals
from renderer.patterns.noise import turbulence
from renderer.patterns.registry import PatternSettings
from renderer.polynomial import Monomial, Polynomial
from renderer.reflectivity import VaryingReflection
from renderer.scene_columns import ObjectColumns, distinct_by_identity
from renderer.shading import (Material, diffuse_factor, metallic_fraction, phong_factor,
                              reflect, reflect_above, specular_factor)
from renderer.shapes import MIN_ISECT_DEPTH, make_shapes
from renderer.sky import SkyModel
from renderer.transport import Transport, shadow_crossings, transmitted_rays
from renderer.vectors import GREY, dot, normalize, take_rows

#: What numpy does on arithmetic that goes wrong while tracing: raise FloatingPointError
#: rather than warn and go on with infinities (a scene within ddrlang.limits never
#: overflows; underflow to zero is harmless).
ARITHMETIC_ERRORS = {"over": "raise", "divide": "raise", "invalid": "raise", "under": "ignore"}
#: Rays per batch: bounds the tracer's working memory whatever the image size or aa.
#: Batches this small stay in the CPU caches, so they trace faster than larger ones
#: (docs/renderer.md, "Speed").
DEFAULT_BATCH_RAYS = 1 << 15


def render(scene: Scene, width: int | None = None, height: int | None = None, aa: int = 1,
           progress=None, *, stats: dict | None = None, workers: int | None = None,
           batch_rays: int = DEFAULT_BATCH_RAYS) -> PixelExpressions:
    """Trace ``scene`` once and keep every pixel as a polynomial in its colours.

    ``aa=N`` averages an ``N x N`` regular grid of samples per pixel.
    ``progress(rows_done, rows_total)`` is called after every tile.  ``stats``,
    if given, is filled with counts of the rays traced (``camera_rays``,
    ``reflection_rays``, ``shadow_rays``) and of highlight evaluations.
    Arithmetic that overflows raises FloatingPointError (``ARITHMETIC_ERRORS``).
    ``workers`` threads trace the tiles (default: one per CPU this process may
    use); numpy releases the GIL in its array loops, so threads trace tiles
    side by side (docs/renderer.md, "Speed").  The result is bitwise the same for
    any number (every tile is traced from a fresh path table, in its own
    tracer, and the tiles are stacked in order).  A scene with a part the renderer
    does not draw yet raises ``renderer.drawable.NotDrawnError`` naming it.

    Examples
    --------
    >>> import ddrlang, renderer
    >>> scene = ddrlang.load("examples/saturated.pov")
    >>> expressions = renderer.render(scene, 32, 24)
    >>> expressions.evaluate().shape, [s.name for s in expressions.symbols if s.variable][:2]
    ((24, 32, 3), ['Lamp', 'Red'])
    """
    width = scene.width if width is None else int(width)
    height = scene.height if height is None else int(height)
    assembler = _Assembler()
    for _, block in _bands(scene, width, height, aa, progress, stats, workers, batch_rays):
        assembler.add(block)
    with np.errstate(**ARITHMETIC_ERRORS):
        return assembler.expressions(scene, width, height)


def render_selected(scene: Scene, width: int, height: int, keep, aa: int = 1, progress=None, *,
                    workers: int | None = None,
                    batch_rays: int = DEFAULT_BATCH_RAYS) -> PixelExpressions | None:
    """The pixels of ``scene`` at ``width x height`` that ``keep`` selects, one after
    another (a PixelExpressions of ``width`` their count, ``height`` 1), or None if it
    keeps none.  ``keep(band)`` gets each band of rows as a PixelExpressions and
    returns a bool mask of its pixels.  The picture is traced band by band and
    only the kept pixels are held, so memory follows a band, not the picture: a
    check of a print-size picture costs what one band costs.

    Examples
    --------
    >>> import ddrlang, renderer
    >>> scene = ddrlang.load("examples/saturated.pov")
    >>> bright = lambda band: band.evaluate_flat().max(axis=1) > 1.0
    >>> renderer.render_selected(scene, 64, 48, bright).pixel_count
    10
    """
    kept = []
    for rows, block in _bands(scene, width, height, aa, progress, None, workers, batch_rays):
        band = _Assembler()
        band.add(block)
        with np.errstate(**ARITHMETIC_ERRORS):
            expressions = band.expressions(scene, width, len(rows))
        mask = np.asarray(keep(expressions), dtype=bool)
        if mask.any():
            kept.append(expressions.rows(np.flatnonzero(mask)))
    return stacked(kept) if kept else None


def _bands(scene: Scene, width: int, height: int, aa: int, progress, stats, workers,
           batch_rays: int):
    """``(rows, TileBlock)`` of every band of rows, in order."""
    columns = ObjectColumns.of(scene.objects)
    check_drawable(scene, columns)
    aa = int(aa)
    if width < 1 or height < 1 or aa < 1:
        raise ValueError(f"render needs width, height, aa >= 1 (got {width}, {height}, {aa})")
    rows_per_tile = max(1, batch_rays // (width * aa * aa))
    tiles = [range(row0, min(height, row0 + rows_per_tile))
             for row0 in range(0, height, rows_per_tile)]
    job = _TileJob(scene, width, height, aa, columns)
    counts: Counter = Counter()
    for rows, (block, tile_counts) in zip(tiles, _tile_results(job, tiles, workers)):
        counts.update(tile_counts)
        yield rows, block
        if progress is not None:
            progress(rows.stop, height)
    if stats is not None:
        stats.update(counts)


def worker_count(workers: int | None, n_tiles: int) -> int:
    """How many threads trace the tiles: ``workers`` (None: the CPUs this
    process may run on), never more than there are tiles."""
    if workers is None:
        workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(1, min(int(workers or 1), n_tiles))


@dataclass
class _TileJob:
    """What every tile needs: the scene, the image geometry and the scene's objects
    as columns (for the set-up)."""

    scene: Scene
    width: int
    height: int
    aa: int
    columns: ObjectColumns

    def run(self, tracer: "Tracer", rows: range):
        """Trace one band of rows: its TileBlock and ray counts."""
        with np.errstate(**ARITHMETIC_ERRORS):  # per thread: numpy's state is the thread's
            return self._run(tracer, rows)

    def _run(self, tracer: "Tracer", rows: range):
        origin, direction, pixel = primary_rays(self.scene.camera, self.width, self.height,
                                                rows, self.aa, tracer.pattern_settings)
        sink = TripletSink()
        tracer.start_tile()
        tracer.trace(RayBatch.camera(origin, direction, pixel - rows.start * self.width, self.aa,
                                     tracer.camera_interiors(), tracer.seen_by is not None,
                                     self.scene.camera.kind == "mesh"), sink)
        counts, tracer.stats = tracer.stats, Counter()
        return sink.block(len(rows) * self.width), counts


def _tile_results(job: _TileJob, tiles: list[range], workers: int | None):
    """Results of ``job.run`` for every tile, in tile order."""
    n_workers = worker_count(workers, len(tiles))
    first = first_tracer(job.scene, job.columns)
    first.hits.expect(job.width * job.aa * job.aa * sum(len(rows) for rows in tiles))
    if n_workers == 1:
        for rows in tiles:
            yield job.run(first, rows)
        return
    # A tracer keeps per-tile state (its path table), so each thread has its own,
    # sharing the first one's geometry and materials.
    local = threading.local()

    def run(rows: range):
        if not hasattr(local, "tracer"):
            local.tracer = Tracer(job.scene, like=first)
        return job.run(local.tracer, rows)

    # at most two tiles a thread in flight: the results wait for their turn in order,
    # and a picture of many tiles is never all in memory at once
    with ThreadPoolExecutor(n_workers, thread_name_prefix="ddrc-trace") as pool:
        pending = deque()
        for rows in tiles:
            pending.append(pool.submit(run, rows))
            if len(pending) >= 2 * n_workers:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()


def first_tracer(scene: Scene, columns: ObjectColumns | None = None) -> "Tracer":
    """The tracer whose geometry and materials the others share, made with Python's
    cyclic collector paused (:func:`~ddrlang.scene.collector_paused`);
    ``columns``: the objects', read here if None."""
    with collector_paused():
        return Tracer(scene, columns=columns)


@dataclass
class RayBatch:
    origin: np.ndarray  # (n,3)
    direction: np.ndarray  # (n,3) unit
    pixel: np.ndarray  # (n,) row inside the current tile
    scale: np.ndarray  # (n,) scalar factor of everything this ray brings back
    weight: np.ndarray  # (n,) POV-Ray's ray weight (adc_bailout test)
    path: np.ndarray  # (n,) index of the path polynomial
    level: np.ndarray  # (n,) POV-Ray's trace level of the ray's hit (camera rays: 1)
    #: (n,) index of the interiors the ray is in (renderer.transport); None in a scene
    #: without transparent objects
    inside: np.ndarray | None = None
    #: (n,) bool: a reflection is on the ray's way (POV-Ray's reflection rays, which
    #: ``no_reflection`` objects hide from; the others are its image rays, which
    #: ``no_image`` ones hide from); None in a scene without such objects
    reflected: np.ndarray | None = None

    @classmethod
    def camera(cls, origin, direction, pixel, aa, inside: int | None = None,
               flagged: bool = False, per_pixel: bool = False):
        """Camera rays, each of weight ``1/aa^2`` (``per_pixel``: one over its pixel's
        number of rays, a mesh camera's TracePixel average), in the interior list
        ``inside`` (None: interiors are not followed)."""
        n = len(origin)
        no_int = np.zeros(n, dtype=np.int64)
        scale = (1.0 / np.bincount(pixel)[pixel] if per_pixel and n
                 else np.full(n, 1.0 / (aa * aa)))
        return cls(origin, direction, pixel, scale, np.ones(n),
                   no_int, np.ones(n, dtype=np.int64),
                   None if inside is None else np.full(n, inside, dtype=np.int64),
                   np.zeros(n, dtype=bool) if flagged else None)

    @classmethod
    def empty(cls):
        no_int, no_float = np.empty(0, dtype=np.int64), np.empty(0)
        return cls(np.empty((0, 3)), np.empty((0, 3)), no_int, no_float, no_float, no_int,
                   no_int)

    def __len__(self):
        return len(self.origin)

    def taken(self, index: np.ndarray) -> "RayBatch":
        """The rays ``index``."""
        return RayBatch(take_rows(self.origin, index), take_rows(self.direction, index),
                        *(getattr(self, name)[index]
                          for name in ("pixel", "scale", "weight", "path", "level")),
                        None if self.inside is None else self.inside[index],
                        self.reflected_at(index))

    def reflected_at(self, index: np.ndarray, reflecting: bool = False) -> np.ndarray | None:
        """The ``reflected`` flags of the rays ``index`` sends on (``reflecting``: by a
        reflection), or None where the scene has no objects that need them."""
        if self.reflected is None:
            return None
        return np.ones(len(index), dtype=bool) if reflecting else self.reflected[index]

    @classmethod
    def joined(cls, first: "RayBatch", second: "RayBatch") -> "RayBatch":
        """The rays of both batches (either may be empty)."""
        if not len(second):
            return first
        if not len(first):
            return second
        inside, reflected = (None if getattr(first, name) is None
                             else np.concatenate([getattr(first, name), getattr(second, name)])
                             for name in ("inside", "reflected"))
        return cls(np.concatenate([first.origin, second.origin]),
                   np.concatenate([first.direction, second.direction]),
                   *(np.concatenate([getattr(first, name), getattr(second, name)])
                     for name in ("pixel", "scale", "weight", "path", "level")), inside,
                   reflected)


# -- finish terms: what a hit (or a miss) contributes, times a per-ray scalar ----
# Frozen, so that a term is a key of the tracer's memo of products.

@dataclass(frozen=True)
class BackgroundTerm:
    """A ray that hits nothing: the background colour."""

    def factor(self, tracer: Tracer, material: Material | None) -> Polynomial:
        return tracer.background


@dataclass(frozen=True)
class BaseTerm:
    """Ambient and emission: the light-independent part, pigment times ambient and emission."""

    def factor(self, tracer: Tracer, material: Material | None) -> Polynomial:
        return material.base


@dataclass(frozen=True)
class PigmentLightTerm:
    """Diffuse light (and metallic highlights): pigment times the light's colour."""

    light: int  # index into the scene's lights
    shadow: int = 0  # path index of the filter colours the light passed (0: none)

    def factor(self, tracer: Tracer, material: Material | None) -> Polynomial:
        if self.shadow:
            return poly.multiply(material.pigment, tracer.light_polys[self.light],
                                 tracer.paths[self.shadow])
        return poly.multiply(material.pigment, tracer.light_polys[self.light])


@dataclass(frozen=True)
class HighlightTerm:
    """Phong and specular highlights in the light's own colour."""

    light: int  # index into the scene's lights
    shadow: int = 0  # path index of the filter colours the light passed (0: none)

    def factor(self, tracer: Tracer, material: Material | None) -> Polynomial:
        if self.shadow:
            return poly.multiply(tracer.light_polys[self.light], tracer.paths[self.shadow])
        return tracer.light_polys[self.light]


@dataclass(frozen=True)
class SkyTerm:
    """A ray that hits nothing, under a sky_sphere: one product of the sky's colours
    (renderer.sky); the scalars carry its weight in the ray's direction."""

    key: tuple[int, ...]  # the product's factors in the sky's model

    def factor(self, tracer: Tracer, material: Material | None) -> Polynomial:
        return tracer.sky.polynomial(self.key)


@dataclass(frozen=True)
class LeafTerm:
    """A pigment term (``BaseTerm`` or ``PigmentLightTerm``) of one leaf colour of a
    pattern pigment; its per-ray scalars carry the leaf's weight at the hit."""

    term: BaseTerm | PigmentLightTerm | ChannelTerm
    leaf: int  # index into the material's leaves

    def factor(self, tracer: Tracer, material: Material | None) -> Polynomial:
        return self.term.factor(tracer, material.leaves[self.leaf])


@dataclass(frozen=True)
class ChannelTerm:
    """One colour channel of a light's term on an iridescent surface (``irid``
    multiplies each channel by its own factor): the term times a unit colour; the
    scalars carry the channel's factor."""

    term: PigmentLightTerm | HighlightTerm
    channel: int  # 0, 1, 2: red, green, blue

    def factor(self, tracer: Tracer, material: Material | None) -> Polynomial:
        return poly.multiply(self.term.factor(tracer, material),
                             tracer.channel_polys[self.channel])


@dataclass(frozen=True)
class FogTerm:
    """The colour a fog adds to a ray (renderer.atmosphere)."""

    fog: int  # index into the scene's fogs

    def factor(self, tracer: Tracer, material: Material | None) -> Polynomial:
        return tracer.fogs[self.fog].color


@dataclass(frozen=True)
class RainbowTerm:
    """The colour a rainbow adds to a ray: one leaf colour of its colour map
    (renderer.atmosphere); the scalars carry its share."""

    rainbow: int  # index into the scene's rainbows
    leaf: int

    def factor(self, tracer: Tracer, material: Material | None) -> Polynomial:
        return tracer.rainbows[self.rainbow].leaves[self.leaf]


Term = (BackgroundTerm | BaseTerm | PigmentLightTerm | HighlightTerm | ChannelTerm | LeafTerm
        | SkyTerm | FogTerm | RainbowTerm)
BACKGROUND, BASE = BackgroundTerm(), BaseTerm()


class Tracer:
    """Scene geometry and materials, prepared once, and the path polynomials."""

    def __init__(self, scene: Scene, like: Tracer | None = None,
                 columns: ObjectColumns | None = None):
        """The tracer of ``scene``; ``like``: a tracer of the same scene whose
        geometry and materials (which tracing never changes) this one shares;
        ``columns``: the scene's objects (read here if None and not ``like``).

        Nothing here walks the objects one by one beyond reading their attributes
        into arrays: objects of one texture share a material and its reflection, the
        translated spheres are columns of centres and radii (docs/renderer.md,
        "Speed")."""
        if like is None:
            self._prepare(scene, ObjectColumns.of(scene.objects) if columns is None else columns)
            #: transparent objects' rays and interiors, per tracer (it keeps per-tile
            #: tables); None: every object is opaque
            self.transport = (Transport(scene, self.materials, self.material_of, self.owner)
                              if self.filtering_casters or any(m.transparent
                                                               for m in self.materials)
                              else None)
        else:
            for name in self._SHARED:
                setattr(self, name, getattr(like, name))
            self.transport = None if like.transport is None else copy.copy(like.transport)
        self.lights = list(scene.lights)
        #: per light: the shapes of its ``projected_through`` object, or None
        self.projected = [ShapeSet(make_shapes(list(light.projected_through)))
                          if light.projected_through else None for light in self.lights]
        self.symbols = scene.symbols
        self.light_polys = [poly.from_color(light.color) for light in self.lights]
        self.background = poly.from_color(scene.background)
        self.sky = None if scene.sky is None else SkyModel.of(scene)
        self.fogs = fog_models(scene)
        self.rainbows = rainbow_models(scene)
        self.max_trace_level = int(scene.settings.max_trace_level)
        self.adc_bailout = float(scene.settings.adc_bailout)
        self.pattern_settings = PatternSettings.of(scene.settings)
        #: the unit colours, red, green and blue (``irid``), and the wavelengths
        self.channel_polys = [poly.from_color(c) for c in scene.settings.channels]
        self.irid_wavelength = scene.settings.irid_wavelength
        #: whether any object has a ``normal { }`` (none: no shading-normal work at all)
        self.bumpy = bool(self.table.bumpy.any())
        self.stats: Counter = Counter()
        self.start_tile()

    #: what a tracer made with ``like`` takes from it
    _SHARED = ("shapes", "hits", "shadow_casters", "filtering_casters", "filtering_shapes",
               "materials", "material_of", "table", "_group_of", "layers", "varying",
               "varies", "conserves", "owner", "double_lit", "ior", "camera_location",
               "camera_inside", "camera_in_solid",
               "seen_by", "see_through", "blend_of", "blend_patterns", "first_mixed",
               "inside_faces", "reads_surface", "surface_blends")

    def _prepare(self, scene: Scene, columns: ObjectColumns) -> None:
        """The geometry and materials of ``scene``, which every tracer of it shares."""
        objects = scene.objects
        self.shapes = make_shapes(objects, columns)
        self.hits = ShapeSet(self.shapes)
        #: the distinct materials, and which one each object has.  Interior textures,
        #: the textures texture patterns mix and the layers under the top one of a
        #: layered texture are objects of their own, numbered after the scene's
        #: (_distinct_materials): ``layers[k]`` lists object k's (-1 where it has
        #: fewer), ``inside_faces[k]`` is the object a ray meeting object k from inside
        #: hits (None: no object has an interior texture), ``blend_of[k]`` the texture
        #: pattern of object k (an index of ``blend_patterns``, -1 for none) and
        #: ``first_mixed[k]`` the object of its first texture, the others after it
        (self.materials, self.material_of, self.layers, textures, self.owner, self.blend_of,
         self.blend_patterns, self.first_mixed, self.inside_faces) = _distinct_materials(
            scene, columns)
        self.table = _FinishTable(self.materials).per_object(self.material_of)
        #: whether a pattern reads the surface (slope its normal, uv_mapping and a mesh's
        #: textures where on their objects the hits are): the tracer then gives the
        #: patterns a Surface (_surface)
        self.surface_blends = [reads_surface(p) for p in self.blend_patterns]
        self.reads_surface = any(self.surface_blends) or any(
            reads_surface(m.pattern) for m in self.materials if m.pattern is not None)
        # the group of a ray's triplets by object index: its material + 1, 0 for a miss
        self._group_of = np.append(self.material_of + 1, 0)
        casts = columns.casts_shadow
        transparent = np.array([m.transparent for m in self.materials], dtype=bool)
        bottom = self.layers[np.arange(len(self.layers)), (self.layers >= 0).sum(axis=1) - 1]
        #: per object a ray can hit: whether light passes its bottom layer
        self.see_through = transparent[self.material_of[bottom]]
        shows = self.see_through.copy()  # per object: whether light passes a texture it shows
        patterned = np.flatnonzero(self.blend_of >= 0)
        if patterned.size:  # a texture pattern's: one of the textures it mixes
            sizes = np.array([len(pattern.leaves()) for pattern in self.blend_patterns],
                             dtype=np.int64)[self.blend_of[patterned]]
            mixed_of = np.repeat(np.arange(len(patterned)), sizes)
            leaf = self.first_mixed[patterned[mixed_of]] + (
                np.arange(len(mixed_of)) - np.repeat(np.cumsum(sizes) - sizes, sizes))
            shows[patterned] = np.bincount(mixed_of, weights=self.see_through[leaf],
                                           minlength=len(patterned)) > 0
        n = len(objects)
        filtering = shows[:n].copy()
        if self.inside_faces is not None:  # and its interior texture's
            filtering |= shows[self.inside_faces[:n]]
        filtering &= casts
        #: the transparent shadow casters, which filter shadow rays (object indices),
        #: and their shapes
        self.filtering_casters = np.flatnonzero(filtering).tolist()
        self.filtering_shapes = [self.shapes[k] for k in self.filtering_casters]
        blocking = np.flatnonzero(casts & ~filtering)
        #: the shapes that block shadow rays (``no_shadow`` objects cast none)
        self.shadow_casters = (self.hits if len(blocking) == len(self.shapes) else
                               ShapeSet(self.shapes.taken(blocking), blocking))
        #: per material: its reflection that varies with the angle, or None
        self.varying = [VaryingReflection.of(texture.finish, *_mixed_colours(m, texture, scene),
                                             scene)
                        for texture, m in zip(textures, self.materials)]
        #: per object: whether its reflection varies with the angle
        self.varies = np.array([v is not None for v in self.varying], dtype=bool)[
            self.material_of]
        #: per object: whether its finish has conserve_energy
        self.conserves = np.array([texture.finish.conserve_energy for texture in textures],
                                  dtype=bool)[self.material_of]
        flagged = set().union(*filter(None, columns.flags))  # the objects that have some
        #: per object: lit from both sides (``double_illuminate``), or None: no object is
        self.double_lit = None
        if "double_illuminate" in flagged:
            self.double_lit = np.array(["double_illuminate" in flags for flags in columns.flags],
                                       dtype=bool)[self.owner]
        #: the shapes image rays and reflection rays see (False, True: see
        #: RayBatch.reflected), or None where every ray sees every object
        self.seen_by = None
        if flagged & set(RAY_FLAGS):
            self.seen_by = {}
            for reflected, hidden in ((False, "no_image"), (True, "no_reflection")):
                seen = [k for k, flags in enumerate(columns.flags) if hidden not in flags]
                self.seen_by[reflected] = ShapeSet(self.shapes.taken(seen), seen)
        #: the index of refraction of each object's interior, for Fresnel reflection
        #: (None: no reflection is Fresnel's)
        self.ior = None
        if any(v is not None and v.fresnel for v in self.varying):
            self.ior = np.array([(obj.interior.ior if obj.interior is not None else 1.0)
                                 for obj in objects])[self.owner]
        #: the point every camera ray starts from (None: they start apart)
        self.camera_location = (np.asarray(scene.camera.location, dtype=np.float64)
                                if shares_origin(scene.camera) else None)
        #: the objects whose inside holds the camera, whose interiors every camera ray
        #: starts in (InitRayContainerState: every object has one, ior 1 unless given),
        #: and whether one is not hollow (then no ray sees fog)
        self.camera_inside = (self.shapes.containing(self.camera_location)
                              if self.camera_location is not None and len(self.shapes)
                              else np.zeros(0, dtype=np.int64))
        self.camera_in_solid = not all(objects[k].hollow for k in self.camera_inside.tolist())

    def camera_interiors(self) -> int | None:
        """The index of the interior list camera rays start in (None: the tracer follows
        no interiors, every object being opaque)."""
        if self.transport is None:
            return None
        interior_of = self.transport.interior_of
        return self.transport.list_index(tuple(dict.fromkeys(
            int(interior_of[k]) for k in self.camera_inside.tolist())))

    def start_tile(self) -> None:
        """Forget the path polynomials: a tile's result must not depend on the
        tiles traced before it by the same process (bitwise, in any order)."""
        self.paths: list[Polynomial] = [poly.ONE]
        self._path_after: dict[tuple, int] = {}
        self._products: dict[tuple[int, int, Term], Polynomial] = {}
        if self.transport is not None:
            self.transport.start_tile()

    # -- polynomials -----------------------------------------------------------
    def _term(self, path: int, material: int, term: Term) -> Polynomial:
        """The path polynomial times a material's term polynomial (-1: none), memoised."""
        key = (path, material, term)
        product = self._products.get(key)
        if product is None:
            material = self.materials[material] if material >= 0 else None
            product = poly.multiply(self.paths[path], term.factor(self, material))
            self._products[key] = product
        return product

    def _reflected_path(self, path: int, material_index: int) -> int:
        """Index of ``paths[path] * reflection colour of a material`` (float
        reflection: same path)."""
        material = self.materials[material_index]
        if material.reflection_poly is None:
            return path
        return self._path_times(path, (path, material_index), material.reflection_poly)

    def _transmitted_path(self, path: int, obj: int) -> int:
        """Index of ``paths[path] * filCol of obj`` (``C*filter + transmit``)."""
        return self._path_times(path, (path, obj, "transmitted"),
                                self.materials[self.material_of[obj]].transmission)

    def _path_times(self, path: int, key: tuple, factor: Polynomial) -> int:
        index = self._path_after.get(key)
        if index is None:
            self.paths.append(poly.multiply(self.paths[path], factor))
            index = self._path_after[key] = len(self.paths) - 1
        return index

    def _paths_after(self, paths: np.ndarray, objects: np.ndarray, step) -> np.ndarray:
        """``step(path, object)`` for every pair, each distinct pair computed once."""
        new_path = np.empty_like(paths)
        n_objects = len(self.material_of)
        keys = paths * n_objects + objects
        for key in np.unique(keys):
            mine = keys == key
            new_path[mine] = step(int(key // n_objects), int(key % n_objects))
        return new_path

    # -- tracing ---------------------------------------------------------------
    def nearest_hit(self, origin, direction, through=None, reflected=None):
        """Nearest object along each ray: (t, object index or -1, part).  ``through``:
        a point on every ray's line, if there is one (``shapes``' interface);
        ``reflected``: the rays' RayBatch.reflected, which says which objects they see."""
        if reflected is None:
            return self.hits.nearest(origin, direction, MIN_ISECT_DEPTH, through)
        t = np.full(len(origin), np.inf)
        obj = np.full(len(origin), -1, dtype=np.int64)
        part = np.zeros(len(origin), dtype=np.int64)
        for kind, shapes in self.seen_by.items():
            rows = np.flatnonzero(reflected == kind)
            if rows.size:
                t[rows], obj[rows], part[rows] = shapes.nearest(
                    take_rows(origin, rows), take_rows(direction, rows), MIN_ISECT_DEPTH,
                    through)
        return t, obj, part

    def trace(self, rays: RayBatch, sink: "TripletSink") -> None:
        """Trace a batch of camera rays and all their reflections into ``sink``."""
        self.stats["camera_rays"] += len(rays)
        from_camera = True
        while len(rays):
            t, obj, part = self.nearest_hit(rays.origin, rays.direction,
                                            self.camera_location if from_camera else None,
                                            rays.reflected)
            from_camera = False
            if self.fogs or self.rainbows:
                atmosphere = self._in_atmosphere(rays)
            if self.fogs:  # TraceRay: the rainbow, then the fog over it
                rays = self._fogged(rays, atmosphere, t, sink)
            if self.rainbows:
                rays, origin = self._rainbowed(rays, atmosphere, t, sink)
                t, obj, part = t[origin], obj[origin], part[origin]
            missed = obj < 0
            if (self.background or self.sky is not None) and missed.any():
                index = np.flatnonzero(missed)
                self._emit_grouped(sink, rays, index, obj, self._miss_terms(rays, index))
            hit = np.flatnonzero(~missed)
            if hit.size == 0:
                break
            rays = self._shade(rays, hit, t[hit], obj[hit], part[hit], sink)

    def _miss_terms(self, rays: RayBatch, missed: np.ndarray):
        """What the rays ``missed`` see: the background, or the sky_sphere in their
        directions, one term per product of its colours (renderer.sky)."""
        if self.sky is None:
            return [(BACKGROUND, rays.scale)]
        terms = []
        for key, weights in self.sky.expansion(take_rows(rays.direction, missed),
                                               self.pattern_settings).items():
            scalars = np.zeros(len(rays))
            scalars[missed] = rays.scale[missed] * weights
            terms.append((SkyTerm(key), scalars))
        return terms

    def _in_atmosphere(self, rays: RayBatch) -> np.ndarray:
        """The rays that fogs and rainbows reach: those inside no non-hollow object
        (POV-Ray's IsHollowRay)."""
        if rays.inside is None:  # no ray leaves the objects the camera is in
            return np.arange(0 if self.camera_in_solid else len(rays))
        return np.flatnonzero(self.transport.hollow(rays.inside))

    def _rainbowed(self, rays: RayBatch, atmosphere, t, sink) -> tuple[RayBatch, np.ndarray]:
        """The rays ``atmosphere`` after the rainbows (renderer.atmosphere): in a
        rainbow, a ray emits its leaf colours' share and is traced on once for the
        plain share of its factor and once per leaf colour (a copy whose path takes
        the colour), the mean over the rainbows it is in.  Returns the rays and the
        row of the given ray each one is."""
        direction = take_rows(rays.direction, atmosphere)
        depth = np.where(np.isinf(t[atmosphere]), BOUND_HUGE, t[atmosphere])
        mixes = [rainbow.mix(direction, depth, self.pattern_settings) for rainbow in self.rainbows]
        count = sum(inside.astype(np.float64) for inside, *_ in mixes)
        seen = count > 0.0
        if not seen.any():
            return rays, np.arange(len(rays))
        share = np.zeros(len(atmosphere))
        share[seen] = 1.0 / count[seen]
        plain = np.where(seen, 0.0, 1.0)
        no_object = np.full(len(rays), -1, dtype=np.int64)
        copies, origin = [rays], [np.arange(len(rays))]
        for index, (inside, kept, passed, added) in enumerate(mixes):
            mine = atmosphere[inside]
            plain[inside] += kept * share[inside]
            for leaf in range(passed.shape[1]):
                emitted = np.zeros(len(rays))
                emitted[mine] = added[:, leaf] * share[inside] * rays.scale[mine]
                self._emit_grouped(sink, rays, mine, no_object,
                                   [(RainbowTerm(index, leaf), emitted)])
                through = np.flatnonzero(passed[:, leaf] != 0.0)
                if through.size == 0:
                    continue
                copy = rays.taken(mine[through])
                factor = self.rainbows[index].leaves[leaf]
                path = np.array([self._path_times(p, (p, "rainbow", index, leaf), factor)
                                 for p in copy.path.tolist()], dtype=np.int64)
                copies.append(replace(copy, path=path, scale=copy.scale * passed[through, leaf]
                                      * share[inside][through]))
                origin.append(mine[through])
        scale = rays.scale.copy()
        scale[atmosphere] *= plain
        copies[0] = replace(rays, scale=scale)
        batch = copies[0]
        for copy in copies[1:]:
            batch = RayBatch.joined(batch, copy)
        return batch, np.concatenate(origin)

    def _fogged(self, rays: RayBatch, fogged, t, sink) -> RayBatch:
        """The rays ``fogged`` after the fogs between them and what they hit
        (renderer.atmosphere): each fog's colour is emitted, and the rays' scales and
        paths take its filter."""
        if fogged.size == 0:
            return rays
        depth = np.where(np.isinf(t[fogged]), BOUND_HUGE, t[fogged])
        origin, direction = take_rows(rays.origin, fogged), take_rows(rays.direction, fogged)
        no_object = np.full(len(rays), -1, dtype=np.int64)
        scale, path = rays.scale.copy(), rays.path.copy()
        for index, fog in enumerate(self.fogs):
            att = fog.attenuation(origin, direction, depth)
            added = np.zeros(len(rays))
            added[fogged] = (1.0 - att) * rays.scale[fogged]
            self._emit_grouped(sink, rays, fogged, no_object, [(FogTerm(index), added)])
            scale[fogged] *= att
            if fog.filter_poly is not None:
                mine = path[fogged]
                for before in map(int, np.unique(mine)):
                    mine[mine == before] = self._path_times(before, (before, "fog", index),
                                                            fog.filter_poly)
                path[fogged] = mine
        return replace(rays, scale=scale, path=path)

    def _shade(self, rays, hit, t, obj, part, sink) -> RayBatch:
        """Shade the rays ``hit``; return the reflected and transmitted rays they spawn."""
        origin, direction = take_rows(rays.origin, hit), take_rows(rays.direction, hit)
        point = origin + t[:, None] * direction
        normal = self.hits.normals(point, obj, part)
        from_inside = dot(normal, direction) > 0.0
        normal *= np.where(from_inside, -1.0, 1.0)[:, None]  # towards the ray
        sub = RayBatch(origin, direction, rays.pixel[hit], rays.scale[hit], rays.weight[hit],
                       rays.path[hit], rays.level[hit],
                       None if rays.inside is None else rays.inside[hit], rays.reflected_at(hit))
        if self.inside_faces is not None:  # an interior texture where the ray meets it
            obj = np.where(from_inside, self.inside_faces[obj], obj)
        if self.blend_patterns:
            sub, point, normal, t, obj, part = self._blended(sub, point, normal, t, obj, part)
        if self.layers.shape[1] == 1:
            return self._shade_surface(sub, point, normal, t, obj, part, sink)
        layered = self.layers[obj, 1] >= 0
        one, stacked = np.flatnonzero(~layered), np.flatnonzero(layered)
        spawned = RayBatch.empty()
        if one.size:
            spawned = self._shade_surface(sub.taken(one), take_rows(point, one),
                                          take_rows(normal, one), t[one], obj[one], part[one],
                                          sink)
        if stacked.size:
            spawned = RayBatch.joined(spawned, self._shade_layers(
                sub.taken(stacked), take_rows(point, stacked), take_rows(normal, stacked),
                t[stacked], obj[stacked], part[stacked], sink))
        return spawned

    def _blended(self, sub: RayBatch, point, normal, t, obj, part):
        """Hits on texture patterns as *items*, one per texture the pattern mixes there
        (ComputeOneTextureColour): each item is a hit on that texture's object, its
        scale times the texture's weight, so that the shaded colour is the weighted sum
        of the textures' shadings; a texture of weight 0 is not shaded.  The ray weight
        (``adc_bailout``) stays the hit's, as POV-Ray passes it on unweighted."""
        rows, objects, shares = self._mixed_at(
            obj, point, self._surface(point, normal, obj, part), shaded=True)
        if rows is None:
            return sub, point, normal, t, obj, part
        items = sub.taken(rows)
        items.scale = items.scale * shares
        return (items, take_rows(point, rows), take_rows(normal, rows), t[rows], objects,
                part[rows])

    def _leaf_bend(self, obj, point, raw):
        """For visited_leaf_weights at hits ``point`` (normals ``raw``) on objects ``obj``:
        where a texture pattern's leaf perturbs the normal, and its perturbed normals."""
        def bend(leaf: int, rows: np.ndarray):
            objects = self.first_mixed[obj[rows]] + leaf
            updated = self.table.bumpy[objects]
            if not updated.any():
                return None
            return updated, self._shading_normals(take_rows(point, rows), take_rows(raw, rows),
                                                  objects)
        return bend

    def _surface(self, point, normal, obj, part) -> Surface | None:
        """The surface at hits ``point`` (of normals ``normal``, turned towards the ray) on
        objects ``obj``, on their shapes' parts ``part``, for the patterns that read it
        (None when none of the scene's does)."""
        if not self.reads_surface:
            return None
        return Surface(point, normal, self.owner[obj], part, self.hits.uv_points)

    def _mixed_at(self, obj, point, surface: Surface | None, shaded: bool = False):
        """Where hits on objects ``obj`` at ``point`` (on ``surface``; ``shaded``: hits to
        shade, whose textures' normals the slope of the textures after them reads) meet
        texture patterns, the textures
        they mix there with their weights: ``(row, object, weight)`` per texture met
        (``row`` the hit's, the plain hits first, weight 1, then the others in the
        order of their objects), or Nones where no hit meets a texture pattern.  Each
        pattern's weights are evaluated once for all the hits on its objects."""
        kinds = self.blend_of[obj]
        blended = kinds >= 0
        if not blended.any():
            return None, None, None
        plain = np.flatnonzero(~blended)
        rows, objects, shares = [plain], [obj[plain]], [np.ones(len(plain))]
        for b in np.unique(kinds[blended]).tolist():
            mine = np.flatnonzero(kinds == b)
            mine_surface = None if surface is None else surface.taken(mine)
            if shaded and self.bumpy and self.surface_blends[b]:
                weights = visited_leaf_weights(
                    self.blend_patterns[b], take_rows(point, mine), self.pattern_settings,
                    mine_surface, self._leaf_bend(obj[mine], mine_surface.points,
                                                  mine_surface.normals))
            else:
                weights = leaf_weights(self.blend_patterns[b], take_rows(point, mine),
                                       self.pattern_settings, mine_surface)
            row, leaf = np.nonzero(weights)
            rows.append(mine[row])
            objects.append(self.first_mixed[obj[mine[row]]] + leaf)
            shares.append(weights[row, leaf])
        row, texture, share = (np.concatenate(rows), np.concatenate(objects),
                               np.concatenate(shares))
        # the hits on texture patterns by their objects (each object's in hit order)
        order = np.concatenate([np.arange(len(plain)), len(plain) + np.argsort(
            obj[row[len(plain):]], kind="stable")])
        return row[order], texture[order], share[order]

    def _surface_terms(self, rays: RayBatch, point, normal, obj, mix: "LeafMix | None"):
        """The finish terms of hits ``rays`` on objects ``obj`` (patterns' leaves in
        ``mix``): ambient and emission, and the lights."""
        opacity = None if mix is None else mix.opacity()
        scale = rays.scale
        terms = [(BASE, scale if opacity is None else scale * opacity)]
        terms += self._light_terms(point, normal, rays.direction, obj, scale, rays.inside,
                                   opacity)
        if mix is not None:
            terms = self._per_leaf(terms, mix.weights, obj)
        return terms

    def _shade_layers(self, rays: RayBatch, point, normal, depth, obj, part, sink
                      ) -> RayBatch:
        """Shade hits on layered textures (ComputeLightedTexture), top layer first.

        Each layer shows its own finish times the ``filCol`` of the layers above it;
        a layer is reached while ``min(1, |grey(filCol)|)`` exceeds ``adc_bailout``.
        A layer's reflection is not filtered by the layers above (its ray weight is
        the ray's times that fraction), and the ray through the bottom layer is
        filtered by every layer's ``filCol``.  The hits travel through the layers as
        *items*: copies of a hit, each with its path and scale, so that a pattern's
        ``filCol`` (a sum over its leaves) keeps every path one polynomial.  Each layer
        shades and reflects with its own perturbed normal; the ray through the bottom
        refracts with the top layer's (``topNormal``)."""
        n = len(obj)
        item = np.arange(n)  # each item's hit
        items = rays
        above = np.ones((n, 3))  # render-time filCol of the layers above each hit
        reached = np.arange(n)  # the hits this layer is reached at
        spawned = RayBatch.empty()
        top_normal, top_raw = normal, None
        # the normal patterns read (POV-Ray's PNormal): a layer's normal { } perturbs it
        # for that layer and for the layers under it that have none
        slope_normal = normal.copy() if self.reads_surface and self.bumpy else None
        for position in range(self.layers.shape[1]):
            layer = self.layers[obj, position]
            at = np.full(n, -1, dtype=np.int64)
            at[reached] = np.arange(len(reached))  # each reached hit's row here
            hit_point, hit_normal = take_rows(point, reached), take_rows(normal, reached)
            raw = None
            if self.bumpy and self.table.bumpy[layer[reached]].any():
                raw, hit_normal = hit_normal, self._shading_normals(hit_point, hit_normal,
                                                                    layer[reached])
                if position == 0:
                    top_normal, top_raw = hit_normal, raw
                if slope_normal is not None:
                    bumped = self.table.bumpy[layer[reached]]
                    slope_normal[reached[bumped]] = hit_normal[bumped]
            surface = self._surface(hit_point, hit_normal if slope_normal is None
                                    else take_rows(slope_normal, reached), obj[reached],
                                    part[reached])
            mix = (self._leaf_mix(hit_point, layer[reached], surface)
                   if self.table.patterned.any() else None)
            item_mix = None if mix is None else mix.taken(at[item])
            item_point, item_normal = take_rows(point, item), take_rows(hit_normal, at[item])
            self._emit_grouped(sink, items, np.arange(len(item)), layer[item],
                               self._surface_terms(items, item_point, item_normal, layer[item],
                                                   item_mix))
            reflecting = rays.taken(reached)
            reflecting.weight = reflecting.weight * np.minimum(1.0, np.abs(above[reached] @ GREY))
            spawned = RayBatch.joined(spawned, self._reflections(
                reflecting, hit_point, hit_normal, layer[reached],
                weights=None if mix is None else mix.weights, raw=raw))
            own = self.transport.transmission_value[layer[reached]]
            if mix is not None and mix.filter is not None:
                see_through = self.table.leaf_transparency[layer[reached]]
                own[see_through] = mix.filter_colour()[see_through]
            below = above[reached] * own
            after = (self.layers[obj[reached], position + 1]
                     if position + 1 < self.layers.shape[1] else np.full(len(reached), -1))
            bottom = np.flatnonzero(after[at[item]] < 0)  # items at their hit's bottom layer
            if bottom.size:
                hits = item[bottom]
                spawned = RayBatch.joined(spawned, self._through_bottom(
                    items.taken(bottom), take_rows(item_point, bottom),
                    take_rows(top_normal, hits), depth[hits], layer[hits],
                    None if item_mix is None else item_mix.taken(bottom),
                    below[at[hits]], None if top_raw is None else take_rows(top_raw, hits)))
            going = (after >= 0) & (np.minimum(1.0, np.abs(below @ GREY)) > self.adc_bailout)
            passing = np.flatnonzero(going[at[item]])
            if passing.size == 0:
                break
            pick, share, path = self._filtered_items(items, passing, layer[item], at[item], mix)
            item = item[pick]
            items = items.taken(pick)
            items.scale = items.scale * share
            items.path = path
            above[reached] = below
            reached = reached[going]
        return spawned

    def _filtered_items(self, items: RayBatch, passing, objects, at, mix: "LeafMix | None"):
        """The items ``passing`` through the layers ``objects`` (``at``: each item's row of
        ``mix``): which of them go on, each one's share and its path."""
        leafy = np.zeros(len(passing), dtype=bool)
        if mix is not None and mix.filter is not None:
            leafy = self.table.leaf_transparency[objects[passing]]
        plain, mixed = passing[~leafy], passing[leafy]
        path = items.path.copy()
        path[plain] = self._paths_after(path[plain], objects[plain], self._transmitted_path)
        if mixed.size == 0:
            return plain, np.ones(len(plain)), path[plain]
        return self._leaf_shares(plain, mixed, at, objects, path, mix)

    def _through_bottom(self, items: RayBatch, point, normal, depth, obj, mix, value,
                        raw=None) -> RayBatch:
        """The rays through the bottom layer of items (``value``: the render-time rgb of
        every layer's filCol at each; ``normal`` the top layer's, perturbed where ``raw``
        is given)."""
        if self.transport is None:
            return RayBatch.empty()
        transmitted = transmitted_rays(self.transport, items.direction, point, normal, depth, obj,
                                       items.inside, items.level, items.weight,
                                       self.max_trace_level, self.adc_bailout, value, raw)
        if transmitted is None:
            return RayBatch.empty()
        self.stats["transmitted_rays"] += len(transmitted.source)
        return self._transmitted(items, obj, transmitted, mix)

    def _shade_surface(self, sub: RayBatch, point, normal, t, obj, part, sink) -> RayBatch:
        """Shade hits of one layer; return the reflected and transmitted rays they spawn.
        Where an object has a ``normal { }``, its hits are shaded with the perturbed
        normal, and their reflections kept to the side of the surface's own (``raw``)."""
        direction, inside = sub.direction, sub.inside
        raw = None
        if self.bumpy and self.table.bumpy[obj].any():
            raw, normal = normal, self._shading_normals(point, normal, obj)
        mix = (self._leaf_mix(point, obj, self._surface(point, normal, obj, part))
               if self.table.patterned.any() else None)
        self._emit_grouped(sink, sub, np.arange(len(obj)), obj,
                           self._surface_terms(sub, point, normal, obj, mix))
        weights = None if mix is None else mix.weights
        if self.transport is None:
            return self._reflections(sub, point, normal, obj, weights=weights, raw=raw)
        energy = (self._energy_kept(sub, normal, obj, weights) if self.conserves[obj].any()
                  else None)
        value = self._filter_values(obj, mix)
        if energy is not None:
            value = (self.transport.transmission_value[obj] if value is None else value)
            value = value * energy.value
        transmitted = transmitted_rays(self.transport, direction, point, normal, t, obj, inside,
                                       sub.level, sub.weight, self.max_trace_level,
                                       self.adc_bailout, value, raw)
        if transmitted is None:
            return self._reflections(sub, point, normal, obj, weights=weights, raw=raw)
        reflected = self._reflections(sub, point, normal, obj, ~transmitted.total_reflection,
                                      weights, raw)
        self.stats["transmitted_rays"] += len(transmitted.source)
        return RayBatch.joined(reflected, self._transmitted(sub, obj, transmitted, mix, energy))

    def _energy_kept(self, rays: RayBatch, normal, obj, weights) -> "EnergyKept":
        """conserve_energy: what of ``filCol`` each hit lets through, ``1 - R`` with
        ``R`` its surface's reflection there (ComputeLightedTexture; 1 on other
        surfaces); ``weights``: the hits' pigment leaf weights (None: no pattern)."""
        energy = EnergyKept(np.ones((len(obj), 3)), np.ones(len(obj)), [])
        for k in np.unique(obj[self.conserves[obj]]):
            mine = np.flatnonzero(obj == k)
            varying = self.varying[self.material_of[k]]
            if varying is None:
                material = self.materials[self.material_of[k]]
                reflection = np.broadcast_to(material.reflection_value, (len(mine), 3))
                terms = [(0, np.full(len(mine), material.reflection_scale),
                          material.reflection_poly)]
            else:
                cosine = -dot(take_rows(rays.direction, mine), take_rows(normal, mine))
                ior = self._fresnel_ior(rays, mine, k)
                leaves = None
                if self.table.patterned[k]:
                    leaves = weights[mine, :len(varying.pigments)]
                reflection = varying.value(cosine, ior, leaves)
                terms, _, _ = varying.terms(cosine, ior, leaves)
            # POV-Ray takes min(1, 1 - R) per channel: the same where R >= 0
            energy.value[mine] = np.minimum(1.0, 1.0 - reflection)
            for index, scalars, factor in terms:
                if factor is None:
                    energy.plain[mine] -= scalars
                else:
                    minus = np.zeros(len(obj))
                    minus[mine] = -scalars
                    energy.parts.append(((int(k), index), minus, factor))
        return energy

    def _conserved(self, batch: RayBatch, hit, filtered, energy: "EnergyKept") -> RayBatch:
        """The transmitted rays ``batch`` (``hit``: each one's hit; ``filtered``:
        whether it carries ``filCol``) times ``1 - R`` (:meth:`_energy_kept`)."""
        parts = [((key, "conserve_energy"), np.where(filtered, scalars[hit], 0.0), factor)
                 for key, scalars, factor in energy.parts]
        return self._split(batch, np.where(filtered, energy.plain[hit], 1.0), parts)[0]

    def _split(self, batch: RayBatch, plain: np.ndarray, parts: list) -> tuple[RayBatch,
                                                                               np.ndarray]:
        """The rays ``batch`` times a sum of shares: their scales take ``plain`` (per
        ray), and a copy of each ray takes each of ``parts``, ``(key, scalars, polynomial)``
        (per ray: its scalar, its path times the polynomial).  Returns the rays and the
        row of ``batch`` each came from."""
        result = replace(batch, scale=batch.scale * plain)
        origin = [np.arange(len(batch.scale))]
        for key, scalars, factor in parts:
            rows = np.flatnonzero(scalars != 0.0)
            if rows.size == 0:
                continue
            copy = batch.taken(rows)
            path = np.array([self._path_times(p, (p, key), factor) for p in copy.path.tolist()],
                            dtype=np.int64)
            result = RayBatch.joined(result, replace(copy, scale=copy.scale * scalars[rows],
                                                     path=path))
            origin.append(rows)
        return result, np.concatenate(origin)

    def _fresnel_ior(self, rays: RayBatch, mine: np.ndarray, k: int) -> np.ndarray | None:
        """The ratio of the indices of refraction at the hits ``mine`` of object ``k``
        whose reflection follows Fresnel's law (None for another reflection)."""
        if not self.varying[self.material_of[k]].fresnel:
            return None
        return (np.full(len(mine), self.ior[k]) if rays.inside is None
                else self.transport.relative_ior(rays.inside[mine], int(k)))

    def _shading_normals(self, point, raw, obj):
        """The normals the hits are shaded with: ``raw`` perturbed by their objects'
        ``normal { }`` (renderer.patterns.normals), material by material."""
        normal = raw.copy()
        material_of = self.material_of[obj]
        for m in np.unique(material_of[self.table.bumpy[obj]]):
            mine = np.flatnonzero(material_of == m)
            normal[mine] = shading_normals(self.materials[m].normal, take_rows(point, mine),
                                           take_rows(raw, mine), self.pattern_settings)
        return normal

    def _filter_values(self, obj, mix: "LeafMix | None") -> np.ndarray | None:
        """The render-time rgb of ``filCol`` at each hit where a pattern varies it
        (None: every hit's is its object's)."""
        if mix is None or mix.filter is None:
            return None
        value = self.transport.transmission_value[obj]
        see_through = self.table.leaf_transparency[obj]
        value[see_through] = mix.filter_colour()[see_through]
        return value

    def _transmitted(self, rays: RayBatch, obj, transmitted, mix: "LeafMix | None",
                     energy: "EnergyKept | None" = None) -> RayBatch:
        """The batch of the rays ``transmitted`` (renderer.transport) sends on.  Through a
        pattern with transparent leaves, ``filCol = F*sum_l w_l C_l + T`` varies over the
        surface: the ray is traced once for ``T`` and once per leaf colour ``C_l`` of
        weight there, each copy's scale carrying its share, so that every path stays
        one polynomial.  ``energy``: conserve_energy's share of ``filCol``
        (:meth:`_conserved`)."""
        source = transmitted.source
        path = rays.path[source]
        objects = obj[source]
        mixed = np.zeros(len(source), dtype=bool)
        if mix is not None and mix.filter is not None:
            mixed = transmitted.filtered & self.table.leaf_transparency[objects]
        plain = np.flatnonzero(transmitted.filtered & ~mixed)
        path[plain] = self._paths_after(path[plain], objects[plain], self._transmitted_path)
        scale = rays.scale[source]
        reflected = rays.reflected_at(source)
        if reflected is not None:  # a total internal reflection is one (ComputeReflection)
            reflected = reflected | ~transmitted.filtered
        if not mixed.any():
            pick = np.arange(len(source))
            batch = RayBatch(transmitted.origin, transmitted.direction, rays.pixel[source], scale,
                             rays.weight[source] * transmitted.weight_factor, path,
                             rays.level[source] + transmitted.new_level, transmitted.inside,
                             reflected)
        else:
            pick, share, new_path = self._leaf_shares(np.flatnonzero(~mixed),
                                                      np.flatnonzero(mixed), source, objects,
                                                      path, mix)
            batch = RayBatch(take_rows(transmitted.origin, pick),
                             take_rows(transmitted.direction, pick), rays.pixel[source][pick],
                             scale[pick] * share,
                             (rays.weight[source] * transmitted.weight_factor)[pick], new_path,
                             (rays.level[source] + transmitted.new_level)[pick],
                             transmitted.inside[pick],
                             None if reflected is None else reflected[pick])
        fade = transmitted.fade
        if fade is not None:  # the fade inside the object left: its share, fade_color's
            batch, rows = self._split(batch, fade.factor[pick],
                                      [(("fade", key), scalars[pick], factor)
                                       for key, scalars, factor in fade.parts])
            pick = pick[rows]
        if energy is None:
            return batch
        return self._conserved(batch, source[pick], transmitted.filtered[pick], energy)

    def _leaf_shares(self, unchanged, mixed, at, objects, path, mix: "LeafMix"):
        """Split items (rays or a light's filter terms) that pass a pattern with transparent
        leaves into one item per part of ``filCol = F*sum_l w_l C_l + T``.

        ``unchanged``: items kept as they are; ``mixed``: items that pass the surface,
        ``at[i]`` the row of ``mix`` where item ``i`` crosses it and ``objects[i]`` its
        object, ``path`` the items' path indices.  Returns the items of the result (as
        indices of the given ones), each one's share and its path."""
        rows = at[mixed]
        transmit = mix.transmit[rows]
        kept = transmit != 0.0
        picks = [unchanged, mixed[kept]]
        shares = [np.ones(len(unchanged)), transmit[kept]]
        paths = [path[unchanged], path[mixed[kept]]]
        for leaf in range(mix.weights.shape[1]):
            share = mix.filter[rows] * mix.weights[rows, leaf]
            kept = share != 0.0
            if not kept.any():
                continue
            items = mixed[kept]
            picks.append(items)
            shares.append(share[kept])
            paths.append(self._paths_after(path[items], objects[items],
                                           lambda p, o, leaf=leaf: self._leaf_path(p, o, leaf)))
        return np.concatenate(picks), np.concatenate(shares), np.concatenate(paths)

    def _light_terms(self, point, normal, direction, obj, scale, inside, opacity=None):
        """Per light: scalars of the ``C*I`` and ``I`` polynomials (zero where unlit).
        ``opacity``: ``1 - filter - transmit`` per hit where a pattern varies it."""
        table = self.table
        lit_objects = table.lit[obj]
        if not lit_objects.any() or not self.lights:
            return []
        terms = []
        reflected = None
        lit = np.flatnonzero(lit_objects)
        if len(lit) < len(obj):
            lit_point, lit_normal = take_rows(point, lit), take_rows(normal, lit)
        else:  # no copies when every object is lit
            lit_point, lit_normal = point, normal
        for index, light in enumerate(self.lights):
            rays = light_rays(light, lit_point)
            cos = dot(lit_normal, rays.direction)
            # rows of rays (of the lit points) that light their point; the rays' own
            # arrays are gathered only where a term needs them
            facing = cos >= EPSILON
            # lit from behind: fully where double_illuminate, by the back diffuse amount
            # alone elsewhere (ComputeOneDiffuseLight)
            behind = None
            if self.double_lit is not None:
                facing |= self.double_lit[obj[lit]]
            if table.diffuse_back[obj[lit]].any():
                behind = ~facing & (table.diffuse_back[obj[lit]] != 0.0)
                facing |= behind
            kept = np.flatnonzero(facing)
            if rays.attenuation is not None:  # outside a spotlight's cone: no light
                kept = kept[rays.attenuation[kept] > 0.0]
            reach = rays.distance  # how far along its ray a shadow caster blocks the light
            if self.projected[index] is not None and kept.size:
                kept, reach = self._projected(self.projected[index], kept,
                                              take_rows(lit_point, kept), rays)
            filters = None  # the light's filter colours at each row of kept (Shares)
            if not light.shadowless and kept.size:
                shadow = LightRays(take_rows(rays.direction, kept), reach[kept], None)
                if light.area is None:
                    kept = kept[unshadowed(self.shadow_casters, take_rows(lit_point, kept),
                                           shadow, end_point(light), self.stats)]
                else:
                    kept, filters = self._area_light(light, kept, lit, lit_point, shadow,
                                                     rays.attenuation, inside)
            fade = rays.attenuation[kept] if rays.attenuation is not None else 1.0
            fogged = light.fogged and bool(self.fogs)
            if (light.area is None and (self.filtering_casters or fogged)
                    and not light.shadowless and kept.size):
                fade = np.broadcast_to(fade, len(kept)).copy()
                rows, filters, fade, _ = self._filtered_light(
                    take_rows(lit_point, kept), take_rows(rays.direction, kept),
                    reach[kept], end_point(light), None if inside is None else inside[lit[kept]],
                    light.color.value(self.symbols) * fade[:, None], fade, fogged)
                kept = kept[rows]
            if kept.size == 0:
                continue
            sel, cos = lit[kept], cos[kept]
            o = obj[sel]
            irid = (self._irid_factors(point, normal, direction, obj, sel,
                                       take_rows(rays.direction, kept))
                    if self.table.irid[o].any() else None)
            with_pigment = np.zeros(len(obj))
            diffuse = table.diffuse[o]
            if behind is not None:
                back = behind[kept]
                diffuse = np.where(back, table.diffuse_back[o], diffuse)
            # ComputeDiffuseColour takes |N.L| (negative only for light from behind)
            with_pigment[sel] = diffuse_factor(
                cos if self.double_lit is None and behind is None else np.abs(cos),
                diffuse, table.brilliance[o]) * fade
            if opacity is not None:  # a transparent surface shows less of its own colour
                with_pigment[sel] *= opacity[sel]
            light_only = None
            # shadowless lights make no highlights (POV-Ray); no work where there are none
            shiny = table.shiny[o] if behind is None else table.shiny[o] & ~back
            if not light.shadowless and shiny.any():
                highlight = np.zeros(len(sel))
                phong = (table.phong[o] > 0.0) & shiny
                if phong.any():
                    if reflected is None:
                        reflected = reflect(direction, normal)
                    p = np.flatnonzero(phong)
                    self.stats["phong_evaluations"] += p.size
                    highlight[p] += phong_factor(take_rows(reflected, sel[p]),
                                                 take_rows(rays.direction, kept[p]),
                                                 table.phong[o[p]], table.phong_size[o[p]])
                specular = (table.specular[o] > 0.0) & shiny
                if specular.any():
                    s = np.flatnonzero(specular)
                    self.stats["specular_evaluations"] += s.size
                    highlight[s] += specular_factor(take_rows(normal, sel[s]),
                                                    take_rows(direction, sel[s]),
                                                    take_rows(rays.direction, kept[s]),
                                                    table.specular[o[s]],
                                                    table.roughness[o[s]])
                highlight *= fade
                metal = np.flatnonzero((table.metallic[o] > 0.0) & (highlight != 0.0))
                if len(metal):  # metallic highlights take the pigment's colour in part
                    tinted = highlight[metal] * metallic_fraction(cos[metal],
                                                                  table.metallic[o[metal]])
                    with_pigment[sel[metal]] += tinted
                    highlight[metal] -= tinted
                light_only = np.zeros(len(obj))
                light_only[sel] = highlight
            if filters is None:
                terms += _by_channel(PigmentLightTerm(index), with_pigment * scale, irid)
                if light_only is not None and light_only.any():
                    terms += _by_channel(HighlightTerm(index), light_only * scale, irid)
                continue
            for shadow in np.unique(filters.path):  # one term per filter the light came through
                mine = filters.path == shadow
                share = np.zeros(len(obj))  # of that filter in each point's light
                np.add.at(share, sel[filters.item[mine]], filters.share[mine])
                for term, scalars in ((PigmentLightTerm(index, int(shadow)), with_pigment),
                                      (HighlightTerm(index, int(shadow)), light_only)):
                    if scalars is not None and scalars.any():
                        terms += _by_channel(term, scalars * scale * share, irid)
        return terms

    @staticmethod
    def _projected(shapes: ShapeSet, kept, point, rays: LightRays):
        """The rows ``kept`` whose light passes the light's ``projected_through`` object
        ``shapes`` (it is met nearer than the light), and the distance along each ray
        within which other objects shadow it: up to the object's hit less
        SMALL_TOLERANCE (TracePointLightShadowRay); ``point``: the points of ``kept``."""
        t, _, _ = shapes.nearest(point, take_rows(rays.direction, kept), MIN_ISECT_DEPTH)
        through = t < rays.distance[kept]
        reach = rays.distance.copy()
        # unshadowed tests up to its distance less SHADOW_TOLERANCE
        reach[kept] = np.minimum(rays.distance[kept],
                                 np.where(through, t, 0.0) - SMALL_TOLERANCE + SHADOW_TOLERANCE)
        return kept[through], reach

    def _irid_factors(self, point, normal, direction, obj, sel, to_light) -> np.ndarray:
        """``irid`` (ComputeIridColour): ``(n, 3)`` factors of each channel of a light's
        contribution at the hits (1 where the finish has none): ``1 + irid cos(2 pi t
        (|N.L| + |N.E|) / wavelength)``, the film's thickness ``t`` varied by the
        turbulence at the point."""
        table = self.table
        factors = np.ones((len(obj), 3))
        o = obj[sel]
        rows = np.flatnonzero(table.irid[o] > 0.0)
        sel, o = sel[rows], o[rows]
        n = take_rows(normal, sel)
        thickness = table.irid_thickness[o].copy()
        turbulent = np.flatnonzero(table.irid_turbulence[o] != 0.0)
        if turbulent.size:
            noise = turbulence(take_rows(point, sel[turbulent]), IRID_OCTAVES, 0.5, 2.0,
                               self.pattern_settings.noise_generator)
            thickness[turbulent] *= 1.0 + (2.0 * noise - 1.0) * table.irid_turbulence[o[turbulent]]
        cosines = (np.abs(dot(n, take_rows(to_light, rows)))
                   + np.abs(dot(n, take_rows(direction, sel))))
        interference = 2.0 * np.pi * thickness * cosines
        factors[sel] = 1.0 + table.irid[o][:, None] * np.cos(
            interference[:, None] / np.asarray(self.irid_wavelength)[None, :])
        return factors

    def _area_light(self, light, kept, lit, lit_point, shadow, attenuation, inside):
        """The lit points ``kept`` that an area light reaches and its filter colours at
        each (Shares): every grid sample's, times its grid weight and the fade inside
        what its ray crosses."""
        point = take_rows(lit_point, kept)
        colour = np.broadcast_to(light.color.value(self.symbols), (len(kept), 3))
        if attenuation is not None:
            colour = colour * attenuation[kept][:, None]
        size = (light.area.size1, light.area.size2)
        colours = np.zeros(size + (len(kept), 3))
        samples = {}  # (u, v) -> (rows of kept it reaches, their Shares, fade) for the weights
        for u, v, sample, through in area_grid(light, point, shadow.direction):
            visible = np.flatnonzero(unshadowed(self.shadow_casters, point, sample, through,
                                                self.stats))
            if self.filtering_casters and visible.size:
                rows, parts, fade, arriving = self._filtered_light(
                    take_rows(point, visible), take_rows(sample.direction, visible),
                    sample.distance[visible], through, inside[lit[kept[visible]]],
                    colour[visible], np.ones(len(visible)))
                colours[u, v, visible[rows]] = arriving
                samples[u, v] = (visible[rows], parts, fade)
            else:
                colours[u, v, visible] = colour[visible]
                samples[u, v] = (visible, None, None)
        weights = grid_weights(light.area, colours)
        # POV-Ray skips a light that reaches the point with all of its colour below EPSILON
        reaching = np.einsum("uvn,uvnc->nc", weights, colours)
        reaches = (np.abs(reaching) >= EPSILON).any(axis=1)
        items, shares, paths = [], [], []
        for (u, v), (rows, parts, fade) in samples.items():
            if parts is None:
                items.append(rows)
                shares.append(weights[u, v, rows])
                paths.append(np.zeros(len(rows), dtype=np.int64))
            else:
                item = rows[parts.item]
                items.append(item)
                shares.append(parts.share * weights[u, v, item] * fade[parts.item])
                paths.append(parts.path)
        item, share, path = (np.concatenate(items), np.concatenate(shares),
                             np.concatenate(paths))
        keep = (share != 0.0) & reaches[item]
        filters = Shares(item[keep], share[keep], path[keep])
        reached = np.flatnonzero(reaches)
        return kept[reached], filters.of_items(reached)

    def _leaf_mix(self, point, obj, surface: Surface | None) -> "LeafMix | None":
        """The leaf weights of the pattern pigments at hits ``point`` on objects ``obj``
        (on ``surface``),
        and where some leaf is transparent the blended filter, transmit and rgb (POV-Ray
        blends all five channels); None when no hit is on a pattern."""
        patterned = self.table.patterned[obj]
        if not patterned.any():
            return None
        n = len(obj)
        mix = LeafMix(np.zeros((n, int(self.table.n_leaves[obj].max()))))
        material_of = self.material_of[obj]
        for m in np.unique(material_of[patterned]):
            mine = np.flatnonzero(material_of == m)
            material = self.materials[m]
            weights = leaf_weights(material.pattern, take_rows(point, mine),
                                   self.pattern_settings,
                                   _taken(surface, mine))
            mix.weights[mine, :len(material.leaves)] = weights
            if material.leaf_filter_transmit is not None:
                if mix.filter is None:
                    mix.filter, mix.transmit = np.zeros(n), np.zeros(n)
                    mix.colour = np.zeros((n, 3))
                amounts = weights @ material.leaf_filter_transmit
                mix.filter[mine], mix.transmit[mine] = amounts[:, 0], amounts[:, 1]
                mix.colour[mine] = weights @ material.leaf_values
        return mix

    def _leaf_path(self, path: int, obj: int, leaf: int) -> int:
        """Index of ``paths[path] *`` leaf colour ``leaf`` of obj's pattern pigment."""
        return self._path_times(path, (path, obj, "leaf", leaf),
                                self.materials[self.material_of[obj]].leaves[leaf].pigment)

    def _per_leaf(self, terms, weights, obj):
        """``terms`` with each pigment term of a patterned hit split into one term per
        leaf colour, its scalars times the leaf's weight there (renderer.patterns)."""
        patterned = self.table.patterned[obj]
        plain = ~patterned
        any_plain = plain.any()
        present = np.flatnonzero(weights.any(axis=0))  # leaves with weight somewhere here
        split = []
        for term, scalars in terms:
            if not _of_pigment(term):
                split.append((term, scalars))
                continue
            if any_plain:
                split.append((term, np.where(plain, scalars, 0.0)))
            split.extend((LeafTerm(term, int(leaf)), scalars * weights[:, leaf])
                         for leaf in present)
        return split

    def _filtered_light(self, point, direction, distance, through, inside, value, fade,
                        fogged=False):
        """A light through transparent objects along the shadow rays from ``point``
        (ending at ``through``, if they share an end point), ``value`` its colour at
        each point and ``fade`` its attenuation: the rows it still reaches, its filter
        colours there (the :class:`Shares` of path polynomials that sum to them), the
        fade times that inside what the rays cross, and the colour that arrives.
        ``fogged``: the light's ``media_attenuation``, by which the fogs dim it over
        each stretch between crossings (:meth:`_fog_light`)."""
        filters = Shares(np.arange(len(point)), np.ones(len(point)),
                         np.zeros(len(point), dtype=np.int64))
        value = value.copy()
        if fogged:  # where each shadow ray's stretch starts, how far it has left
            start, remaining, state = point.copy(), distance.copy(), inside
        rounds = () if not self.filtering_casters else shadow_crossings(
            self.transport, self.filtering_shapes, self.filtering_casters, through, point,
            direction, distance, inside)
        for ray, crossed, crossing_fade, at, part, depth, was_in in rounds:
            self.stats["shadow_crossings"] += len(ray)
            towards_light = take_rows(direction, ray)
            surface = None
            if self.reads_surface:  # ComputeShadowColour turns the normal against the ray
                normal = self.hits.normals(at, crossed, part)
                normal *= np.where(dot(normal, towards_light) > 0.0, -1.0, 1.0)[:, None]
                surface = self._surface(at, normal, crossed, part)
            textures = self._crossed_textures(crossed, at, part, towards_light, surface)
            if textures is None:
                filters, filter_value = self._through_layers(filters, len(point), ray, crossed,
                                                             at, surface)
            else:
                filters, filter_value = self._through_textures(filters, len(point), ray, at,
                                                               *textures, surface)
            if crossing_fade is not None:
                filter_value *= crossing_fade.value
                plain = ~crossing_fade.coloured
                fade[ray[plain]] *= crossing_fade.factor[plain]
                if crossing_fade.parts:
                    filters = self._faded_shares(filters, len(point), ray, crossing_fade)
            # ComputeShadowColour: a crossing that lets through less than adc_bailout (the
            # mean of its colour's magnitudes) is a full shadow
            filter_value[np.abs(filter_value).sum(axis=1) / 3.0 < self.adc_bailout] = 0.0
            value[ray] *= filter_value
            if fogged:  # ComputeShadowColour's ComputeShadowMedia, after the crossing
                filters = self._fog_light(filters, value, fade, ray, take_rows(start, ray),
                                          take_rows(direction, ray), depth, was_in)
                start[ray], remaining[ray] = at, remaining[ray] - depth
                state = state.copy()
                state[ray] = self.transport.toggled(was_in, crossed)
        if fogged:  # TraceShadowRay: the stretch from the last crossing to the light
            rest = np.flatnonzero(remaining > SHADOW_TOLERANCE)
            filters = self._fog_light(filters, value, fade, rest, take_rows(start, rest),
                                      take_rows(direction, rest), remaining[rest],
                                      None if state is None else state[rest])
        # POV-Ray skips a light that reaches the point with all of its colour below EPSILON
        reaches = np.flatnonzero((np.abs(value) >= EPSILON).any(axis=1))
        return reaches, filters.of_items(reaches), fade[reaches], value[reaches]

    def _faded_shares(self, filters: "Shares", n_points: int, ray, crossing_fade) -> "Shares":
        """A light's ``filters`` after its shadow rays ``ray`` travelled inside interiors
        with a ``fade_color`` (``crossing_fade``, renderer.transport.Fade, per ray): on
        those rays each part keeps the fade's own share, and a copy of it takes each
        colour's share, its path times the colour."""
        row = np.full(n_points, -1, dtype=np.int64)
        row[ray] = np.arange(len(ray))
        at = row[filters.item]
        faded = np.flatnonzero(at >= 0)
        faded = faded[crossing_fade.coloured[at[faded]]]
        share = filters.share.copy()
        share[faded] *= crossing_fade.factor[at[faded]]
        items, shares, paths = [filters.item], [share], [filters.path]
        for key, scalars, factor in crossing_fade.parts:
            mine = faded[scalars[at[faded]] != 0.0]
            items.append(filters.item[mine])
            shares.append(filters.share[mine] * scalars[at[mine]])
            paths.append(np.array([self._path_times(p, (p, ("fade", key)), factor)
                                   for p in filters.path[mine].tolist()], dtype=np.int64))
        return Shares(np.concatenate(items), np.concatenate(shares), np.concatenate(paths))

    def _fog_light(self, filters: "Shares", value, fade, rows, origin, direction, depth,
                   inside) -> "Shares":
        """A fogged light's shadow rays ``rows`` over a stretch of ``depth`` from
        ``origin`` (``inside``: the interiors they are in; None: the camera's): where no
        non-hollow object holds them, each fog dims the light by its attenuation (into
        ``fade`` and ``value``) and its filter polynomial (into the paths of
        ``filters``).  A shadow ray is a shadow test ray: the fog adds no colour of its
        own (ComputeFog)."""
        if inside is None:
            hollow = np.full(len(rows), not self.camera_in_solid)
        else:
            hollow = self.transport.hollow(inside)
        mine = np.flatnonzero(hollow)
        if mine.size == 0:
            return filters
        rows = rows[mine]
        origin, direction, depth = take_rows(origin, mine), take_rows(direction, mine), depth[mine]
        for index, fog in enumerate(self.fogs):
            att = fog.attenuation(origin, direction, depth)
            fade[rows] *= att
            value[rows] *= att[:, None]
            if fog.filter_poly is not None:
                value[rows] *= fog.filter_value
                parts = np.flatnonzero(np.isin(filters.item, rows))
                path = filters.path.copy()
                path[parts] = [self._path_times(int(before), (int(before), "fog", index),
                                                fog.filter_poly) for before in path[parts]]
                filters = replace(filters, path=path)
        return filters

    def _through_layers(self, filters: "Shares", n_points: int, ray, crossed, at, surface):
        """A light's ``filters`` after its shadow rays ``ray`` cross the surfaces of
        objects ``crossed`` at ``at`` (on ``surface``, None unless a pattern reads it),
        filtered by every layer (ComputeShadowTexture), and the render-time rgb of
        each crossing's filter colour."""
        filter_value = np.ones((len(ray), 3))
        for position in range(self.layers.shape[1]):
            layer = self.layers[crossed, position]
            has = np.flatnonzero(layer >= 0)
            if has.size == 0:
                break
            filters, layer_value = self._crossed(filters, n_points, ray[has], layer[has],
                                                 take_rows(at, has), _taken(surface, has))
            filter_value[has] *= layer_value
        return filters, filter_value

    def _crossed_textures(self, crossed, at, part, direction, surface):
        """The textures shadow rays meet where they cross objects ``crossed`` at ``at``
        (on ``surface``; ``direction``: towards the light), as ComputeShadowColour picks them: an
        interior texture where a ray leaves the object, and the textures a texture
        pattern mixes there with their weights.  ``(row, object, weight)`` per texture
        met, ``row`` the crossing's; None where every crossing meets its object's own."""
        objects = crossed
        if self.inside_faces is not None:
            leaving = dot(self.hits.normals(at, crossed, part), direction) > 0.0
            objects = np.where(leaving, self.inside_faces[crossed], crossed)
        row, texture, weight = (None, None, None) if not self.blend_patterns else \
            self._mixed_at(objects, at, surface)
        if row is None:
            if np.array_equal(objects, crossed):
                return None
            row, texture, weight = np.arange(len(objects)), objects, np.ones(len(objects))
        # an opaque texture lets none of its share through
        see_through = self.see_through[texture]
        return row[see_through], texture[see_through], weight[see_through]

    def _through_textures(self, filters: "Shares", n_points: int, ray, at, row, textures,
                          weight, surface):
        """:meth:`_through_layers` where crossings meet other textures than their
        objects' (:meth:`_crossed_textures`): each part of a crossing point's light is
        copied once per texture met there, its share times the texture's weight, and
        filtered by that texture's layers; the crossing's filter colour is their sum
        (ComputeShadowColour)."""
        crossing = np.full(n_points, -1, dtype=np.int64)
        crossing[ray] = np.arange(len(ray))
        at_crossing = crossing[filters.item]  # each part's crossing row, or -1
        moving = np.flatnonzero(at_crossing >= 0)
        by_row = np.argsort(row, kind="stable")
        first = np.searchsorted(row[by_row], at_crossing[moving], side="left")
        count = np.searchsorted(row[by_row], at_crossing[moving], side="right") - first
        part = np.repeat(moving, count)  # each copy's part of filters
        offset = np.arange(len(part)) - np.repeat(np.cumsum(count) - count, count)
        copy_row = by_row[np.repeat(first, count) + offset]  # each copy's texture row
        copies = Shares(copy_row, filters.share[part] * weight[copy_row], filters.path[part])
        copies, value = self._through_layers(copies, len(row), np.arange(len(row)), textures,
                                             take_rows(at, row), _taken(surface, row))
        filter_value = np.zeros((len(ray), 3))
        np.add.at(filter_value, row, value * weight[:, None])
        kept = np.flatnonzero(at_crossing < 0)
        return Shares(np.concatenate([filters.item[kept], ray[row[copies.item]]]),
                      np.concatenate([filters.share[kept], copies.share]),
                      np.concatenate([filters.path[kept], copies.path])), filter_value

    def _crossed(self, filters: "Shares", n_points: int, ray, crossed, at, surface):
        """A light's ``filters`` at its ``n_points`` lit points after its shadow rays
        ``ray`` cross surfaces of objects ``crossed`` at points ``at`` (on ``surface``),
        and the render-time rgb of each crossing's filCol."""
        object_of = np.full(n_points, -1, dtype=np.int64)
        object_of[ray] = crossed
        objects = object_of[filters.item]
        mix = None
        value = self.transport.transmission_value[crossed]
        patterned = self.table.leaf_transparency[crossed]
        if patterned.any():
            rows = np.flatnonzero(patterned)
            mix = self._leaf_mix(take_rows(at, rows), crossed[rows], _taken(surface, rows))
            value[rows] = mix.filter_colour()
        crossing = objects >= 0
        mixed = crossing & self.table.leaf_transparency[objects] if mix is not None else None
        plain = np.flatnonzero(crossing if mixed is None else crossing & ~mixed)
        path = filters.path.copy()
        path[plain] = self._paths_after(path[plain], objects[plain], self._transmitted_path)
        if mixed is None:
            return replace(filters, path=path), value
        row_of = np.full(n_points, -1, dtype=np.int64)
        row_of[ray[rows]] = np.arange(len(rows))  # each ray's row of ``mix``
        pick, share, path = self._leaf_shares(np.flatnonzero(~mixed), np.flatnonzero(mixed),
                                              row_of[filters.item], objects, path, mix)
        return Shares(filters.item[pick], filters.share[pick] * share, path), value

    def _reflections(self, rays: RayBatch, point, normal, obj, allowed=None, weights=None,
                     raw=None) -> RayBatch:
        """Reflected rays for surfaces that reflect, within max_trace_level and adc_bailout
        (and where ``allowed``: a total internal reflection is already that ray).
        ``weights``: the hits' pattern leaf weights (a metallic reflection takes the
        pigment's colour).  ``raw``: the surfaces' own normals where ``normal`` is
        perturbed (None: it is not)."""
        table = self.table
        weight = rays.weight * table.reflection_weight[obj]
        spawn = (table.reflects[obj] & (rays.level < self.max_trace_level)
                 & (weight >= self.adc_bailout))
        if allowed is not None:
            spawn &= allowed
        s = np.flatnonzero(spawn)
        reflected = RayBatch.empty()
        if s.size:
            direction = normalize(self._mirror(take_rows(rays.direction, s),
                                               take_rows(normal, s), raw, s))
            o = obj[s]
            path = rays.path[s]
            new_path = np.empty_like(path)
            n_materials = len(self.materials)
            keys = path * n_materials + self.material_of[o]
            for key in np.unique(keys):
                mine = keys == key
                new_path[mine] = self._reflected_path(int(key // n_materials),
                                                      int(key % n_materials))
            reflected = RayBatch(take_rows(point, s), direction, rays.pixel[s],
                                 rays.scale[s] * table.reflection_scale[o], weight[s], new_path,
                                 rays.level[s] + 1,
                                 None if rays.inside is None else rays.inside[s],
                                 rays.reflected_at(s, reflecting=True))
        if self.varies[obj].any():
            reflected = RayBatch.joined(reflected, self._varying_reflections(
                rays, point, normal, obj, allowed, weights, raw))
        self.stats["reflection_rays"] += len(reflected)
        return reflected

    @staticmethod
    def _mirror(direction, normal, raw, rows):
        """The mirror directions about the normals of the hits ``rows`` (not unit)."""
        if raw is None:
            return reflect(direction, normal)
        return reflect_above(direction, normal, take_rows(raw, rows))

    def _varying_reflections(self, rays: RayBatch, point, normal, obj, allowed, weights,
                             raw=None) -> RayBatch:
        """The reflected rays of surfaces whose reflection varies with the angle
        (renderer.reflectivity): one ray per term of the reflection."""
        candidates = self.varies[obj] & (rays.level < self.max_trace_level)
        if allowed is not None:
            candidates &= allowed
        batches = RayBatch.empty()
        for k in np.unique(obj[candidates]):
            mine = np.flatnonzero(candidates & (obj == k))
            direction = take_rows(rays.direction, mine)
            mirror = normalize(self._mirror(direction, take_rows(normal, mine), raw, mine))
            cosine = -dot(direction, take_rows(normal, mine))
            reflection = self.varying[self.material_of[k]]
            ior = self._fresnel_ior(rays, mine, k)
            leaves = None
            if self.table.patterned[k]:
                leaves = weights[mine, :len(reflection.pigments)]
            terms, weight_factor, zero = reflection.terms(cosine, ior, leaves)
            weight = rays.weight[mine] * weight_factor
            spawn = ~zero & (weight >= self.adc_bailout)
            for index, scalars, factor in terms:
                ray = np.flatnonzero(spawn & (scalars != 0.0))
                if ray.size == 0:
                    continue
                path = rays.path[mine[ray]]
                if factor is not None:
                    path = self._paths_after(path, np.full(len(ray), k), lambda p, o: self._path_times(
                        p, (p, o, "varying reflection", index), factor))
                batches = RayBatch.joined(batches, RayBatch(
                    take_rows(point, mine[ray]), take_rows(mirror, ray), rays.pixel[mine[ray]],
                    rays.scale[mine[ray]] * scalars[ray], weight[ray], path,
                    rays.level[mine[ray]] + 1,
                    None if rays.inside is None else rays.inside[mine[ray]],
                    rays.reflected_at(mine[ray], reflecting=True)))
        return batches

    def _emit_grouped(self, sink, rays: RayBatch, index, obj, terms) -> None:
        """Triplets of ``terms`` for rays ``index``, grouped by (path, material)."""
        n_groups = len(self.materials) + 1
        keys = rays.path[index] * n_groups + self._group_of[obj[index]]
        order = np.argsort(keys, kind="stable")
        sorted_keys = keys[order]
        starts = np.flatnonzero(np.r_[True, sorted_keys[1:] != sorted_keys[:-1]])
        ends = np.r_[starts[1:], len(order)]
        for start, end in zip(starts, ends):
            members = index[order[start:end]]
            key = int(sorted_keys[start])
            path, k = key // n_groups, key % n_groups - 1
            pixels = rays.pixel[members]
            for term, scalars in terms:
                values = scalars[members]
                nonzero = values != 0.0
                if not nonzero.any():
                    continue
                product = self._term(path, k, term)
                if product:
                    sink.add(pixels[nonzero], values[nonzero], product)


@dataclass
class LeafMix:
    """The pattern pigments at a batch of hits: each hit's leaf weights (zero on other
    objects) and, where a pattern has transparent leaves, its blended filter, transmit
    and rgb (zero elsewhere; None when no hit's pattern has one)."""

    weights: np.ndarray  # (n, L)
    filter: np.ndarray | None = None  # (n,)
    transmit: np.ndarray | None = None  # (n,)
    colour: np.ndarray | None = None  # (n, 3)

    def opacity(self) -> np.ndarray | None:
        """``1 - filter - transmit`` per hit (None: 1 everywhere)."""
        return None if self.filter is None else 1.0 - self.filter - self.transmit

    def filter_colour(self) -> np.ndarray:
        """The render-time rgb of ``filCol = filter*C + transmit`` per hit."""
        return self.filter[:, None] * self.colour + self.transmit[:, None]

    def taken(self, index: np.ndarray) -> "LeafMix":
        """The hits ``index``."""
        if self.filter is None:
            return LeafMix(self.weights[index])
        return LeafMix(self.weights[index], self.filter[index], self.transmit[index],
                       self.colour[index])


@dataclass
class EnergyKept:
    """conserve_energy at a batch of hits: ``1 - R``, with ``R`` the reflection, as the
    render-time rgb ``value`` (n, 3), the float part ``plain`` (n,) and the colour
    ``parts``, ``(key, scalars (n,), polynomial)`` each (renderer.reflectivity's terms
    with their signs turned)."""

    value: np.ndarray
    plain: np.ndarray
    parts: list


@dataclass(frozen=True)
class Shares:
    """What reaches some items (a light's lit points) as a sum of parts: part ``j`` is
    ``share[j]`` times path polynomial ``path[j]`` at item ``item[j]``."""

    item: np.ndarray
    share: np.ndarray
    path: np.ndarray

    def of_items(self, items: np.ndarray) -> "Shares":
        """The parts of ``items``, renumbered by their place in it."""
        number = np.full(int(self.item.max(initial=-1)) + 1, -1, dtype=np.int64)
        number[items] = np.arange(len(items))
        kept = number[self.item] >= 0
        return Shares(number[self.item[kept]], self.share[kept], self.path[kept])


def _of_pigment(term) -> bool:
    """Whether a term carries the pigment's colour (a pattern splits it by leaf)."""
    if isinstance(term, ChannelTerm):
        term = term.term
    return isinstance(term, (BaseTerm, PigmentLightTerm))


def _by_channel(term, scalars: np.ndarray, irid: np.ndarray | None) -> list:
    """``(term, scalars)``, or where ``irid`` factors differ from 1 its three channel
    terms, each with its factor."""
    if irid is None:
        return [(term, scalars)]
    tinted = (irid != 1.0).any(axis=1)
    split = [(term, np.where(tinted, 0.0, scalars))] if (~tinted).any() else []
    return split + [(ChannelTerm(term, c), np.where(tinted, scalars * irid[:, c], 0.0))
                    for c in range(3)]


def _mixed_colours(material: Material, texture, scene: Scene
                   ) -> tuple[tuple[Polynomial, ...], np.ndarray]:
    """The colour polynomials a texture's pigment mixes and their render-time rgb (L, 3):
    a pattern's leaves, or its one colour."""
    if material.pattern is not None:
        return tuple(leaf.pigment for leaf in material.leaves), material.leaf_values
    return (material.pigment,), texture.pigment.value(scene.symbols)[None, :]


def _distinct_materials(scene: Scene, columns: ObjectColumns):
    """The scene's distinct materials, the index of each object's, each object's layers,
    the texture each material was made from, the real object of each object, the
    texture patterns and the objects of the inside faces (``columns``: the scene
    objects', their textures and interior textures).  Objects of equal textures share
    one material: its polynomials are made once, and the tracer groups their rays.

    The textures are told apart by identity first (the front end gives the objects
    of equal textures one texture), by value only among distinct ones; what a
    texture is made of (the textures it mixes, its layers) is read once per
    distinct texture, and the objects' rows are numpy indexing of those.

    An interior texture is an object of its own, numbered after the scene's
    (``inside_faces[k]``: the object a ray meeting object k from inside hits; None
    when no object has one).  The textures a texture pattern mixes are objects of
    their own after those: ``blend_of[k]`` is object k's pattern, an index of
    ``blend_patterns`` (-1: none), and its textures are the objects from
    ``first_mixed[k]`` on, in the order of the pattern's leaves.  The layers under
    the top one of a layered texture are objects of their own after those:
    ``layers[k]`` is object k and then its layers, -1 where it has fewer than the
    most layered texture.  ``owner`` is the scene object each object belongs to (a
    layer's the one it covers)."""
    materials: list[Material] = []
    made_from: list = []
    by_value: dict = {}
    material_by_identity: dict[int, int] = {}

    def material(texture) -> int:
        found = material_by_identity.get(id(texture))
        if found is not None:
            return found
        try:
            found = by_value.get(texture)
        except TypeError:  # a texture that cannot be a key is its own material
            pass
        if found is None:
            found = len(materials)
            materials.append(Material.from_texture(texture, scene))
            made_from.append(texture)
            try:
                by_value[texture] = found
            except TypeError:
                pass
        material_by_identity[id(texture)] = found
        return found

    distinct: list = []  # the distinct texture objects, by identity
    number: dict[int, int] = {}

    def numbered(row_textures, known: tuple[list, np.ndarray] | None = None) -> np.ndarray:
        """Each texture's index in ``distinct``: one look-up per distinct texture
        object, in the order of their first rows (``known``: the rows'
        :func:`~renderer.scene_columns.distinct_by_identity`, if it was taken already)."""
        textures_here, which = distinct_by_identity(row_textures) if known is None else known
        index = np.empty(len(textures_here), dtype=np.int64)
        for u, texture in enumerate(textures_here):
            found = number.get(id(texture))
            if found is None:
                found = number[id(texture)] = len(distinct)
                distinct.append(texture)
            index[u] = found
        return index[which]

    def expanded(kinds: np.ndarray, parts):
        """The rows of the textures ``parts(texture)`` gives of each row's (``kinds``:
        the rows' distinct textures): each new row's parent row, its place among its
        parent's, its distinct texture, and the number of each row's."""
        lists = {}
        for d in _distinct_values(kinds)[0].tolist():
            found = parts(distinct[d])
            if found:
                lists[d] = numbered(list(found))
        size = np.zeros(len(distinct), dtype=np.int64)
        start = np.zeros(len(distinct), dtype=np.int64)
        total = 0
        for d, found in lists.items():
            size[d], start[d] = len(found), total
            total += len(found)
        flat = np.concatenate(list(lists.values())) if lists else np.zeros(0, dtype=np.int64)
        count = size[kinds]
        parent = np.repeat(np.arange(len(kinds)), count)
        place = np.arange(len(parent)) - np.repeat(np.cumsum(count) - count, count)
        return parent, place, flat[start[kinds[parent]] + place], count

    textures, interior_textures = columns.textures, columns.interior_textures
    n = len(textures)
    kind = numbered(textures, columns.textures_by_identity())  # each object's distinct texture
    owner = np.arange(n)
    inner = np.zeros(0, dtype=np.int64)  # the objects with an interior texture
    if interior_textures.count(None) < n:
        inner = np.flatnonzero(np.fromiter((t is not None for t in interior_textures),
                                           dtype=bool, count=n))
        kind = np.concatenate([kind, numbered([interior_textures[k] for k in inner.tolist()])])
        owner = np.concatenate([owner, inner])
    faces = len(kind)
    parent, _, mixed, count = expanded(kind, Texture.blended)
    blend_of = np.full(faces, -1, dtype=np.int64)
    first_mixed = np.full(faces, -1, dtype=np.int64)
    blend_patterns: list[PatternPigment] = []
    if len(parent):
        patterned = np.flatnonzero(count)
        pattern_kinds, blend_of[patterned] = np.unique(kind[patterned], return_inverse=True)
        blend_patterns = [distinct[d].blend for d in pattern_kinds.tolist()]
        first_mixed[patterned] = faces + (np.cumsum(count) - count)[patterned]
    kind = np.concatenate([kind, mixed])
    owner = np.concatenate([owner, owner[parent]])
    hit = len(kind)  # the textures a ray can hit: objects' and the ones patterns mix
    parent, place, below, count = expanded(kind, lambda texture: texture.below)
    layers = np.full((hit, int(count.max(initial=0)) + 1), -1, dtype=np.int64)
    layers[:, 0] = np.arange(hit)
    layers[parent, place + 1] = hit + np.arange(len(parent))
    kind = np.concatenate([kind, below])
    owner = np.concatenate([owner, owner[parent]])
    extra = len(kind) - faces
    blend_of = np.concatenate([blend_of, np.full(extra, -1, dtype=np.int64)])
    first_mixed = np.concatenate([first_mixed, np.full(extra, -1, dtype=np.int64)])
    # one material per distinct texture, made in the order of their first objects
    used, first = _distinct_values(kind)
    material_of = np.zeros(len(distinct), dtype=np.int64)
    for u in np.argsort(first, kind="stable").tolist():
        material_of[used[u]] = material(distinct[used[u]])
    inside_faces = None
    if len(inner):
        inside_faces = np.arange(len(kind))
        inside_faces[inner] = n + np.arange(len(inner))
    return (materials, material_of[kind], layers, made_from, owner, blend_of, blend_patterns,
            first_mixed, inside_faces)


def _distinct_values(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(values, return_index=True)``: the distinct values, ascending, and
    the first row of each.  The rows (a loop's objects) mostly come in runs of one
    value, so only the first row of each run is sorted."""
    starts = np.flatnonzero(np.r_[True, values[1:] != values[:-1]]) if len(values) else values
    distinct, first_run = np.unique(values[starts], return_index=True)
    return distinct, starts[first_run]


#: The octaves of irid's turbulence (ComputeIridColour: omega 0.5, lambda 2).
IRID_OCTAVES = 5


class _FinishTable:
    """Finish numbers of materials as arrays, to gather per ray by object index."""

    def __init__(self, materials: list[Material]):
        def column(name, dtype=np.float64):
            return np.array([getattr(m, name) for m in materials], dtype=dtype)
        self.diffuse = column("diffuse")
        self.diffuse_back = column("diffuse_back")
        self.brilliance = column("brilliance")
        self.phong = column("phong")
        self.phong_size = column("phong_size")
        self.specular = column("specular")
        self.roughness = column("roughness")
        self.metallic = column("metallic")
        self.reflection_scale = column("reflection_scale")
        self.reflection_weight = column("reflection_weight")
        self.reflects = column("reflects", bool)
        self.irid = column("irid")
        self.irid_thickness = column("irid_thickness")
        self.irid_turbulence = column("irid_turbulence")
        self.shiny = (self.phong > 0.0) | (self.specular > 0.0)  # has highlights
        self.lit = column("lit", bool)
        self.patterned = np.array([m.pattern is not None for m in materials], dtype=bool)
        self.bumpy = np.array([m.normal is not None for m in materials], dtype=bool)
        self.n_leaves = np.array([len(m.leaves) for m in materials], dtype=np.int64)
        #: a pattern with transparent leaves: filter and transmit vary over the surface
        self.leaf_transparency = np.array([m.leaf_filter_transmit is not None
                                           for m in materials], dtype=bool)

    def per_object(self, material_of: np.ndarray) -> "_FinishTable":
        """This table by object: row ``k`` is object ``k``'s material's."""
        for name, column in vars(self).items():
            setattr(self, name, column[material_of])
        return self


class TripletSink:
    """Collects one tile's (pixel, monomial, coefficient) triplets."""

    def __init__(self):
        self.columns: dict[Monomial, int] = {}
        self._rows: list[np.ndarray] = []
        self._cols: list[np.ndarray] = []
        self._vals: list[np.ndarray] = []

    def add(self, pixels: np.ndarray, coefficients: np.ndarray, product: Polynomial) -> None:
        for monomial, c in product.items():
            column = self.columns.setdefault(monomial, len(self.columns))
            self._rows.append(pixels)
            self._cols.append(np.full(len(pixels), column, dtype=np.int32))
            self._vals.append(coefficients * c)

    def block(self, n_pixels: int) -> TileBlock:
        """The triplets summed into a CSR block of ``n_pixels`` rows."""
        if self._rows:
            rows = np.concatenate(self._rows)
            cols = np.concatenate(self._cols)
            vals = np.concatenate(self._vals)
        else:
            rows = cols = np.empty(0, dtype=np.int32)
            vals = np.empty(0)
        block = sp.csr_matrix((vals, (rows, cols)), shape=(n_pixels, len(self.columns)))
        block.sum_duplicates()
        block.eliminate_zeros()
        if not np.all(np.isfinite(block.data)):
            # every coefficient is a product of finite geometry and finish terms
            raise FloatingPointError("renderer produced a non-finite coefficient (a bug)")
        return TileBlock(block, sorted(self.columns, key=self.columns.get),
                         np.bincount(block.indices, minlength=len(self.columns)) > 0)


@dataclass
class TileBlock:
    """A tile's triplets summed: a CSR block (its indices sorted in every row) whose
    columns are ``monomials``, and which of them hold a nonzero coefficient."""

    matrix: sp.csr_matrix
    monomials: list[Monomial]
    used: np.ndarray  # (columns,) bool


class _Assembler:
    """Stacks the tiles' blocks under one numbering of the monomials, in the order
    they first appear tile by tile; the monomials no pixel holds are dropped at the
    end.  Each block is renumbered as it arrives (while the next tiles are traced),
    so that the end is one concatenation."""

    def __init__(self):
        self.columns: dict[Monomial, int] = {}
        #: each block's data, indices in the global numbering, row pointers
        self.blocks: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self.used: set[int] = set()  # the global columns with a nonzero coefficient

    def add(self, block: TileBlock) -> None:
        to_global = np.array([self.columns.setdefault(m, len(self.columns))
                              for m in block.monomials], dtype=np.int32)
        matrix = block.matrix
        used = to_global[block.used]
        self.used.update(used.tolist())
        indices = np.take(to_global, matrix.indices)
        if np.any(used[1:] < used[:-1]):  # renumbered out of order: sort each row again
            matrix = sp.csr_matrix((matrix.data, indices, matrix.indptr), shape=matrix.shape)
            matrix.sort_indices()
            indices = matrix.indices
        self.blocks.append((matrix.data, indices, matrix.indptr))

    def expressions(self, scene: Scene, width: int, height: int) -> PixelExpressions:
        """Stack the blocks; keep only monomials and symbols that reach a pixel."""
        n_monomials = max(1, len(self.columns))
        blocks, self.blocks = self.blocks, []  # the stacked copy replaces them
        data = np.concatenate([b[0] for b in blocks]) if blocks else np.empty(0)
        indices = (np.concatenate([b[1] for b in blocks]) if blocks
                   else np.empty(0, dtype=np.int32))
        ends = np.cumsum([len(b[0]) for b in blocks], dtype=np.int64)
        indptr = np.concatenate([np.zeros(1, np.int64)] + [
            b[2][1:].astype(np.int64) + (end - len(b[0])) for b, end in zip(blocks, ends)])
        del blocks
        by_column = sorted(self.columns, key=self.columns.get)
        used = np.array(sorted(self.used), dtype=np.int64)
        monomials = [by_column[k] for k in used]
        symbol_ids = np.array(sorted({s for m in monomials for s in m}), dtype=np.int64)
        column_of = {int(s): c for c, s in enumerate(symbol_ids)}
        if len(used) < n_monomials:  # renumbered in the same order: rows stay sorted
            remap = np.full(n_monomials, -1, dtype=np.int32)
            remap[used] = np.arange(len(used), dtype=np.int32)
            indices = np.take(remap, indices)
        matrix = sp.csr_matrix((data, indices, indptr), shape=(width * height, len(used)))
        matrix.sort_indices()
        return PixelExpressions(
            width=width, height=height,
            symbols=tuple(Symbol.of(scene.symbols[s]) for s in symbol_ids),
            monomials=[tuple(sorted(column_of[s] for s in m)) for m in monomials],
            coefficients=matrix, working_space=scene.working_space,
            transfer=Transfer.of(scene.settings.gamma))


def _taken(surface: Surface | None, rows: np.ndarray) -> Surface | None:
    """The ``rows`` of ``surface``, or None for None (a scene whose patterns read none)."""
    return None if surface is None else surface.taken(rows)
