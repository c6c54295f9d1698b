"""The loose shapes of a :class:`~renderer.bvh.ShapeSet`: the shapes tested on every
ray (all of them in a scene of few shapes, the unbounded ones beside a hierarchy),
in numpy or in compiled loops.

In numpy each shape's test is a few dozen passes over the batch of rays: the
showroom at 1920x1080 spends most of its trace there.  Boxes, spheres, cylinders
and triangles have compiled twins (:mod:`renderer.shapes._loose_kernel`, the same
depths and parts to the last bit), one loop per shape over the rays; the other
shapes keep numpy's test.  numba's import costs about 0.7 s of CPU, more than a
small render takes, so a set of shapes turns to the loops only once it has made
:data:`COMPILED_AFTER` ray-shape tests, or at once where numba is loaded already
(by a mesh, a noise pattern, the hierarchy).  Both give the same results, so when
a set turns does not show in the picture.
"""
from __future__ import annotations

import sys
import threading

import numpy as np

from renderer.shapes.base import Bounded
from renderer.vectors import take_rows

#: Ray-shape tests (rays times loose shapes, summed over a set's calls) after which
#: the set's shapes are tested by the compiled loops (measured: docs/scale.md).
COMPILED_AFTER = 4_000_000
#: The compiled loops' module.
KERNEL = "renderer.shapes._loose_kernel"
#: Numbers a kernel form holds at most (a triangle's).
VALUES = 18


class LooseShapes:
    """Shapes tested on every ray, each with its scene object's index."""

    def __init__(self, shapes: list, index: np.ndarray):
        self.shapes = shapes
        self.index = np.asarray(index, dtype=np.int64)
        self._tested = 0  # ray-shape tests made in numpy so far (a count; races only delay)
        self._compiled: _CompiledShapes | None = None
        self._undecided = True  # whether the compiled loops may still be taken
        self._lock = threading.Lock()

    def __len__(self):
        return len(self.shapes)

    def nearest(self, origin, direction, t_min: float, through, best, obj, part) -> None:
        """Fold each ray's nearest hit beyond ``t_min`` into ``best``, ``obj``, ``part``
        (a smaller depth wins, or the same with a lower object index)."""
        compiled = self._compiled_for(len(origin))
        numpy_shapes = range(len(self.shapes)) if compiled is None else compiled.numpy_shapes
        # masked assignments lose to where/putmask/copyto here (docs/design.md)
        for k in numpy_shapes:
            t, p = self.shapes[k].intersect(origin, direction, t_min, through)
            k = self.index[k]
            closer = (t < best) | ((t == best) & (k < obj))
            np.copyto(best, t, where=closer)
            np.putmask(obj, closer, k)
            np.copyto(part, 0 if p is None else p, where=closer)
        if compiled is not None:
            compiled.nearest(origin, direction, t_min, through, best, obj, part)

    def block(self, origin, direction, t_min: float, reach, through, blocked) -> None:
        """Set in ``blocked`` the rays not blocked yet that a shape hits at
        ``t_min < t < reach``, each shape tested in order on the rays still open."""
        open_rays = np.flatnonzero(~blocked)
        compiled = self._compiled_for(len(open_rays))
        if compiled is None:
            self._numpy_block(range(len(self.shapes)), origin, direction, t_min, reach,
                              through, blocked, open_rays)
            return
        for compiled_run, shapes in compiled.runs:
            if open_rays.size == 0:
                break
            if compiled_run:
                open_rays = compiled.block(shapes, origin, direction, t_min, reach, through,
                                           blocked, open_rays)
            else:
                open_rays = self._numpy_block(shapes, origin, direction, t_min, reach,
                                              through, blocked, open_rays)

    def _numpy_block(self, shapes, origin, direction, t_min, reach, through, blocked,
                     open_rays) -> np.ndarray:
        """:meth:`block` of the ``shapes`` (positions) in numpy; the rays left open."""
        sub_origin, sub_direction, sub_reach = (take_rows(origin, open_rays),
                                                take_rows(direction, open_rays),
                                                reach[open_rays])
        for k in shapes:
            if open_rays.size == 0:
                break
            t, _ = self.shapes[k].intersect(sub_origin, sub_direction, t_min, through)
            hit = t < sub_reach
            if hit.any():  # keep testing only the rays still open
                blocked[open_rays[hit]] = True
                keep = np.flatnonzero(~hit)  # indices: faster than a mask on (n, 3) arrays
                open_rays, sub_origin, sub_direction, sub_reach = (
                    open_rays[keep], take_rows(sub_origin, keep),
                    take_rows(sub_direction, keep), sub_reach[keep])
        return open_rays

    def _compiled_for(self, rays: int) -> _CompiledShapes | None:
        """The compiled loops, where they are taken from this call on (None: numpy)."""
        if self._compiled is not None or not self._undecided:
            return self._compiled
        self._tested += rays * len(self.shapes)
        if self._tested < COMPILED_AFTER and "numba" not in sys.modules:
            return None
        with self._lock:
            if self._undecided:
                self._compiled = _CompiledShapes.of(self.shapes, self.index)
                self._undecided = False
        return self._compiled


class _CompiledShapes:
    """The tables of the compiled loops: the shapes that have a kernel form, and the
    rest, which numpy tests."""

    def __init__(self, kernel, positions: list[int], forms: list, shapes: list,
                 index: np.ndarray):
        self.kernel = kernel
        compiled = set(positions)
        self.numpy_shapes = [k for k in range(len(shapes)) if k not in compiled]
        #: the shadow tests' order: runs of (compiled, positions), the compiled ones'
        #: positions their rows in the tables
        self.runs = []
        row = {k: r for r, k in enumerate(positions)}
        for k in range(len(shapes)):
            run = (k in row, row.get(k, k))
            if self.runs and self.runs[-1][0] == run[0]:
                self.runs[-1][1].append(run[1])
            else:
                self.runs.append((run[0], [run[1]]))
        count = len(positions)
        self.kind = np.array([form.kind for form in forms], dtype=np.int64)
        self.obj = index[positions].astype(np.int64)
        self.values = np.zeros((count, VALUES))
        self.mode = np.full(count, kernel.WORLD_RAYS, dtype=np.int64)
        self.linear = np.zeros((count, 3, 3))
        self.offset = np.zeros((count, 3))
        for s, form in enumerate(forms):
            self.values[s, :len(form.values)] = form.values
            if form.offset is not None:
                self.mode[s] = kernel.OFFSET_RAYS if form.linear is None else kernel.LINEAR_RAYS
                self.offset[s] = form.offset
            if form.linear is not None:
                self.linear[s] = form.linear
        bounds = [shapes[k] if isinstance(shapes[k], Bounded) else None for k in positions]
        self.bounded = np.array([b is not None for b in bounds], dtype=bool)
        self.centre = np.array([np.zeros(3) if b is None else b.centre for b in bounds],
                               dtype=np.float64).reshape(count, 3)
        self.radius2 = np.array([0.0 if b is None else b.radius2 for b in bounds])

    @classmethod
    def of(cls, shapes: list, index: np.ndarray) -> _CompiledShapes | None:
        """The tables of ``shapes``, or None where none of them has a kernel form
        (then numba is not loaded)."""
        found = []
        for k, shape in enumerate(shapes):
            inner = shape.shape if isinstance(shape, Bounded) else shape
            form = getattr(inner, "kernel_form", lambda: None)()
            if form is not None:
                found.append((k, form))
        if not found:
            return None
        from renderer.shapes import _loose_kernel as kernel
        found = [(k, form) for k, form in found
                 if form.linear is None or _rounds_as_numpy(kernel, form)]
        return cls(kernel, [k for k, _ in found], [form for _, form in found], shapes,
                   index) if found else None

    def _through(self, through, rows) -> np.ndarray:
        """Per shape ``rows``: for rays through the point ``through``, its bounding
        sphere's centre less the point and that vector's squared length, numpy's
        (Bounded.candidates); else -1 there."""
        towards = np.full((len(self.kind), 4), -1.0)
        if through is not None:
            for s in np.flatnonzero(self.bounded).tolist():
                to_centre = self.centre[s] - through
                towards[s, :3] = to_centre
                towards[s, 3] = to_centre @ to_centre
        return towards[rows]

    def nearest(self, origin, direction, t_min, through, best, obj, part) -> None:
        """Fold the compiled shapes' nearest hits into ``best``, ``obj``, ``part``."""
        everything = slice(None)
        self.kernel.nearest(*self._tables(everything), self._through(through, everything),
                            *_columns(origin, direction), float(t_min), best, obj, part)

    def block(self, rows: list[int], origin, direction, t_min, reach, through, blocked,
              open_rays) -> np.ndarray:
        """The shadow tests of the compiled shapes ``rows`` (of the tables) on
        ``open_rays``; the rays left open."""
        open_rays = np.array(open_rays, dtype=np.int64)
        count = self.kernel.blocked(*self._tables(rows), self._through(through, rows),
                                    *_columns(origin, direction), float(t_min), reach,
                                    open_rays, len(open_rays), blocked)
        return open_rays[:count]

    def _tables(self, rows):
        return (self.kind[rows], self.obj[rows], self.values[rows], self.mode[rows],
                self.linear[rows], self.offset[rows], self.bounded[rows], self.centre[rows],
                self.radius2[rows])


def _columns(*rays: np.ndarray) -> list[np.ndarray]:
    """``(n, 3)`` arrays as the kernel takes them: ``(3, n)``, C-contiguous (the
    tracer's column-major rays are, transposed, without a copy)."""
    return [np.ascontiguousarray(r.T) for r in rays]


#: Rays on which a transformed shape's object-space rays are checked: the kernel's
#: against numpy's, bit for bit, in both memory layouts and in batches of one and many.
_PROBE = np.random.default_rng(23).normal(scale=10.0, size=(2, 67, 3))


def _rounds_as_numpy(kernel, form) -> bool:
    """Whether the kernel moves rays into the space of ``form``'s shape exactly as
    numpy does (the 3x3 products are BLAS's: :mod:`renderer.shapes._loose_kernel`);
    a shape for which it does not stays numpy's."""
    for origin, direction in ((_PROBE[0], _PROBE[1]), (_PROBE[0][:1], _PROBE[1][:1])):
        for layout in (np.ascontiguousarray, np.asfortranarray):
            o, d = layout(origin), layout(direction)
            mine = kernel.object_rays(form.linear, form.offset, *_columns(o, d))
            numpy_rays = [r.T for r in form.to_object(o, d)]
            if not all(np.array_equal(a.view(np.int64), b.view(np.int64))
                       for a, b in zip(mine, numpy_rays)):
                return False
    return True
