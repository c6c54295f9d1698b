"""The loose shapes of a :class:`~renderer.bvh.ShapeSet`: the shapes tested on every
ray (all of them in a scene of few shapes, the unbounded ones beside a hierarchy),
in numpy or in compiled loops.

In numpy each shape's test is a few dozen passes over the batch of rays: the
showroom at 1920x1080 spends most of its trace there.  Boxes, spheres, cylinders
and triangles have compiled twins (:mod:`renderer.shapes._loose_kernel`, the same
depths and parts to the last bit), one loop per shape over the rays; the other
shapes keep numpy's test.  Loading numba and the loops costs more CPU than a
small render takes, so the process turns to them only once its sets of shapes
have made, or are known to be about to make (:meth:`LooseShapes.expect`),
:data:`COMPILED_AFTER` ray-shape tests in numpy: the load over what a test in
the loops saves.  Both give the same results, so when the process turns does
not show in the picture.
"""
from __future__ import annotations

import threading

import numpy as np

from renderer.shapes.base import Bounded
from renderer.vectors import take_rows

#: Ray-shape tests (rays times loose shapes, summed over every set's calls) after
#: which the process tests loose shapes by the compiled loops: the load of numba and
#: the loops over what a test in them saves (measured: docs/scale.md).
COMPILED_AFTER = 19_000_000
#: The ray-shape tests the process has made in numpy so far, or expects to make (a
#: count, which threads may race on: that only delays the turn).
_numpy_tests = 0
#: Numbers a kernel form holds at most (a triangle's).
VALUES = 18


class LooseShapes:
    """Shapes tested on every ray, each with its scene object's index."""

    def __init__(self, shapes: list, index: np.ndarray, compiled: bool | None = None):
        """``shapes`` (intersectors: renderer.shapes.make_shape's) and the scene
        index of each; ``compiled``: whether to use the compiled loops from the
        first call (True) or never (False); None: once the process has made
        :data:`COMPILED_AFTER` tests in numpy."""
        self.shapes = shapes
        self.index = np.asarray(index, dtype=np.int64)
        #: (position, kernel form) of the shapes the compiled loops can test
        self._forms = []
        for k, shape in enumerate(shapes):
            inner = shape.shape if isinstance(shape, Bounded) else shape
            form = getattr(inner, "kernel_form", lambda: None)()
            if form is not None:
                self._forms.append((k, form))
        self._compiled: _CompiledShapes | None = None
        #: whether the compiled loops may still be taken, and whether they must be
        self._undecided = compiled is not False and bool(self._forms)
        self._forced = compiled is True
        self._lock = threading.Lock()

    def __len__(self):
        return len(self.shapes)

    def expect(self, rays: int) -> None:
        """Count ahead the tests of ``rays`` rays that these shapes will be asked about
        (a render's camera rays), so that a render that will make enough tests turns
        to the loops from its first rays."""
        global _numpy_tests
        if self._undecided:
            _numpy_tests += rays * len(self._forms)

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
        global _numpy_tests
        if not self._undecided:
            return self._compiled
        if _numpy_tests < COMPILED_AFTER and not self._forced:
            _numpy_tests += rays * len(self._forms)
            return None
        with self._lock:
            if self._undecided:
                self._compiled = _CompiledShapes.of(self._forms, self.shapes, self.index)
                self._undecided = False
                # the loops are loaded: every other set of the process takes them now
                _numpy_tests = max(_numpy_tests, COMPILED_AFTER)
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
    def of(cls, found: list, shapes: list, index: np.ndarray) -> _CompiledShapes | None:
        """The tables of ``shapes``, of which ``found`` lists (position, kernel form);
        None where none is left to them (a transformed shape whose rays numpy's BLAS
        moves otherwise than the loops would stays numpy's)."""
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
                                    *_columns(origin, direction), float(t_min),
                                    np.ascontiguousarray(reach, dtype=np.float64), open_rays,
                                    len(open_rays), blocked)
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
