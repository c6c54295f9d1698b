"""Convex polytopes in R^3 with an exact, vectorised Euclidean projection.

A printer gamut is the convex hull of measured colours. ``ConvexPolytope``
builds it with Qhull (``scipy.spatial.ConvexHull``), merges coplanar
triangles into planar facets, and projects arrays of millions of points onto
it exactly.

Projection (the nearest point of a convex set is characterised by the normal
cone: p = proj(x) iff x - p lies in the normal cone at p; see Rockafellar,
*Convex Analysis*, 1970, or Boyd and Vandenberghe, *Convex Optimization*,
2004, section 8.1). The space outside the polytope splits into regions, one
per face, and each region test is linear in x:

- facet f: x = p + t n_f with t > 0 and p in the facet: x is inside the prism
  over the facet (the in-plane rim tests m . x <= c of the facet's edges do
  not depend on t, since each rim normal m is perpendicular to n_f). Only the
  most violated facet needs the test: if p is inside facet f, every other
  facet g has slack_g <= n_g . (x - p) < |x - p| = slack_f.
- vertex v: x - v is in the normal cone of v, (x - v) . (q - v) <= 0 for every
  neighbour q. Only the nearest vertex needs the test: if p = v then v is the
  nearest vertex (every other vertex q is farther by at least |q - v|^2, so
  the choice is robust to rounding).
- edge (u, w) between facets f and g: the foot of x on the edge's line lies
  within the segment, and x lies beyond the edge's rim in both f and g (the
  normal cone of an edge is the wedge spanned by n_f and n_g). All edges are
  tested, for the few points left.

Region tests use a tolerance that scales with |x|, so regions overlap slightly
and no point falls between them; at an overlap the candidate points agree to
that tolerance. Work is done in batches so that 1e6 points use bounded memory.
"""
import numpy as np

#: Facet slack above which a point is outside: ``contains``'s tolerance, and the
#: solver's (``solver.report``).
INSIDE_TOL = 1e-9

#: A positive floor for divisors and norms that may be 0 (far below any real value).
TINY = 1e-300

#: Largest m n of an (m, 4) @ (4, n) product (points x facets, edges or
#: vertices) computed at once.  OpenBLAS runs such a product on one thread up to
#: m n of about 2.2e5 on this machine and on two above; on a busy 2-core machine
#: its threads wait for each other, and a threaded product took 30x the wall time
#: of one just below the threshold (docs/devices.md, "Speed").  Half the threshold
#: leaves a margin; the temporaries also stay in cache.
SERIAL_PRODUCT = 2 ** 17

#: Absolute slack under which a point counts as inside in ``project`` (such
#: points are returned unchanged, which makes the projection idempotent).
INSIDE_SLACK = 1e-12

#: Points per batch of ``project``: bounded memory for any number of points, and
#: few enough batches that numpy's per-call overhead stays small (the products
#: inside a batch go in chunks of ``SERIAL_PRODUCT``).
BATCH = 2 ** 15

#: Relative tolerance of the region tests (times 1 + max |x_i|).
REGION_TOL = 1e-12

#: Beyond this max |x_i| the rounding of x - t n (about 1e-16 |x|) may exceed
#: INSIDE_SLACK, so such points get a second projection pass.
FAR = 1e2


def as_points(points, what="points"):
    """``points`` as a float64 array (..., 3); ValueError if not finite."""
    x = np.asarray(points, dtype=np.float64)
    if x.ndim == 0 or x.shape[-1] != 3:
        raise ValueError(f"{what} must have shape (..., 3), got {x.shape}")
    if not np.isfinite(x).all():
        raise ValueError(f"{what} contain NaN or infinite values")
    return x


def add_offset(x, offset):
    """``x += offset`` for points ``x`` (..., 3) and one ``offset`` (3,), a channel at a
    time: numpy broadcasts ``(n, 3) + (3,)`` three values per inner loop, which is
    slower (docs/design.md, "Measured speed ratios").  Returns ``x``."""
    for c in range(3):
        if offset[c]:
            x[..., c] += offset[c]
    return x


def readonly(array):
    """A float64 copy of ``array`` that cannot be written (for cached matrices)."""
    array = np.array(array, dtype=np.float64)
    array.setflags(write=False)
    return array


class ConvexPolytope:
    """The convex hull of ``points`` (N, 3): {x : normals @ x <= offsets}.

    Attributes
    ----------
    vertices : (V, 3) hull vertices (in the order of the input points).
    normals, offsets : (F, 3), (F,) the planar facets (unit outward normals);
        coplanar hull triangles are merged into one facet.
    facets : list of F arrays of vertex indices (each facet's vertex set).
    edges : (E, 2) vertex indices of the polytope's edges.
    """

    def __init__(self, points, *, coplanar_tol=1e-9):
        from scipy.spatial import ConvexHull, QhullError  # lazily: building hulls is rare
        points = as_points(points)
        try:
            hull = ConvexHull(points)
        except QhullError as error:
            raise ValueError("points do not span a solid (fewer than 4 affinely "
                             f"independent points): {str(error).splitlines()[0]}") from None
        keep = np.sort(hull.vertices)
        renumber = np.full(len(points), -1)
        renumber[keep] = np.arange(len(keep))
        self.vertices = points[keep]
        self.triangles = len(hull.simplices)
        self._merge_triangles(renumber[hull.simplices], hull.equations, coplanar_tol)
        self._build_rims_and_edges()
        self._vertex_sq_norms = np.einsum("ij,ij->i", self.vertices, self.vertices)
        self._build_vertex_cones()

    # -- construction -------------------------------------------------------

    def _merge_triangles(self, simplices, equations, tol):
        """Group Qhull's triangles by plane; each group is one planar facet."""
        planes = np.empty_like(equations)  # [normal, -offset] of each group's first triangle
        members = []  # each group's triangles
        for triangle, plane in zip(simplices, equations):
            same = np.flatnonzero((np.abs(planes[:len(members)] - plane) < tol).all(axis=1))
            if same.size:
                members[same[0]].append(triangle)
            else:
                planes[len(members)] = plane
                members.append([triangle])
        normals = planes[:len(members), :3]
        self.normals = normals / np.linalg.norm(normals, axis=1)[:, None]
        self.facets = [np.unique(np.concatenate(triangles)) for triangles in members]
        # Offsets from the facet's own vertices, so that every vertex satisfies
        # its facets' inequalities to rounding.
        self.offsets = np.array([(self.vertices[f] @ n).max()
                                 for n, f in zip(self.normals, self.facets)])
        self._facet_triangles = [np.array(triangles) for triangles in members]

    def _build_rims_and_edges(self):
        """In-plane rim constraints of every facet, and the polytope's edges."""
        rims = []  # per facet: list of (edge (i, j), rim normal, rim offset)
        edge_sides = {}  # edge -> [(facet, slot), ...]
        for f, triangles in enumerate(self._facet_triangles):
            counts = {}
            for a, b, c in triangles:
                for i, j in ((a, b), (b, c), (c, a)):
                    key = (min(i, j), max(i, j))
                    counts[key] = counts.get(key, 0) + 1
            boundary = [key for key, count in counts.items() if count == 1]
            centre = self.vertices[self.facets[f]].mean(axis=0)
            facet_rims = []
            for slot, (i, j) in enumerate(boundary):
                u, v = self.vertices[i], self.vertices[j]
                rim = np.cross(v - u, self.normals[f])
                rim /= np.linalg.norm(rim)
                if rim @ (centre - u) > 0:
                    rim = -rim
                facet_rims.append((rim, rim @ u))
                edge_sides.setdefault((i, j), []).append((f, slot))
            rims.append(facet_rims)
        self.rims_per_facet = max(len(r) for r in rims)
        n_facets, width = len(rims), self.rims_per_facet
        # Constraints are stored homogeneously, [a, -b] for a . x <= b, so that
        # one product with [x, 1] evaluates them. Padding rims are 0 . x <= 1.
        rims_h = np.zeros((n_facets, width, 4))
        rims_h[:, :, 3] = -1.0
        for f, facet_rims in enumerate(rims):
            for slot, (rim, offset) in enumerate(facet_rims):
                rims_h[f, slot] = (*rim, -offset)
        self._rims_h = rims_h
        self._planes_h = np.ascontiguousarray(np.column_stack([self.normals, -self.offsets]).T)
        self._chunk_rows = max(1, SERIAL_PRODUCT // max(n_facets, len(self.vertices)))
        bad = [e for e, sides in edge_sides.items() if len(sides) != 2]
        if bad:
            raise ValueError(f"hull is not a closed 2-manifold at edges {bad[:5]}")
        self.edges = np.array(sorted(edge_sides))
        starts = self.vertices[self.edges[:, 0]]
        vectors = self.vertices[self.edges[:, 1]] - starts
        self._edge_lengths = np.linalg.norm(vectors, axis=1)
        self._edge_starts = starts
        self._edge_directions = vectors / self._edge_lengths[:, None]
        # along = (x - start) . direction, the foot of x on the edge's line
        self._edges_h = np.ascontiguousarray(np.column_stack(
            [self._edge_directions, -np.einsum("ij,ij->i", starts, self._edge_directions)]).T)
        # Edge region tests, each >= 0 inside the region, as one (4, 4E) matrix:
        # along, length - along, and the edge's rim in each of its two facets
        # (a rim is <= 0 on the facet's side, so its region is rim >= 0).
        sides = np.array([edge_sides[tuple(e)] for e in self.edges])  # (E, 2, [f, slot])
        along_h = self._edges_h
        beyond_h = -along_h.copy()
        beyond_h[3] += self._edge_lengths
        self._edge_tests_h = np.ascontiguousarray(np.hstack(
            [along_h, beyond_h] + [rims_h[sides[:, k, 0], sides[:, k, 1]].T for k in (0, 1)]))

    def _build_vertex_cones(self):
        """Rows [q - v, -(q - v) . v] for each neighbour q of each vertex v
        (padding rows 0 . x <= 1), so that [x, 1] . row = (x - v) . (q - v)."""
        neighbours = [[] for _ in self.vertices]
        for i, j in self.edges:
            neighbours[i].append(j)
            neighbours[j].append(i)
        cones = np.zeros((len(self.vertices), max(map(len, neighbours)), 4))
        cones[:, :, 3] = -1.0
        for v, around in enumerate(neighbours):
            directions = self.vertices[around] - self.vertices[v]
            cones[v, :len(around), :3] = directions
            cones[v, :len(around), 3] = -directions @ self.vertices[v]
        self._vertex_cones_h = cones

    # -- queries ------------------------------------------------------------

    def __repr__(self):
        return (f"ConvexPolytope({len(self.vertices)} vertices, {len(self.edges)} edges, "
                f"{len(self.normals)} facets)")

    def slack(self, points):
        """max_f (normals_f . x - offsets_f): > 0 outside, <= 0 inside; shape (...)."""
        x = as_points(points)
        flat = x.reshape(-1, 3)
        result = np.empty(len(flat))
        rows = self._chunk_rows
        for start in range(0, len(flat), rows):
            result[start:start + rows] = (_homogeneous(flat[start:start + rows])
                                          @ self._planes_h).max(axis=1)
        return result.reshape(x.shape[:-1])

    def contains(self, points, tol=INSIDE_TOL):
        """Boolean array (...): is each point inside, up to ``tol`` per facet plane?"""
        return self.slack(points) <= tol

    def ray_interval(self, direction, origin=(0.0, 0.0, 0.0)):
        """(t_min, t_max) such that origin + t * direction is inside for t in it.

        Raises ValueError when the line misses the polytope.
        """
        direction = np.asarray(direction, dtype=np.float64)
        origin = np.asarray(origin, dtype=np.float64)
        rate = self.normals @ direction
        room = self.offsets - self.normals @ origin
        bounds = np.divide(room, rate, out=np.full_like(room, np.nan), where=rate != 0)
        t_min = bounds[rate < 0].max(initial=-np.inf)
        t_max = bounds[rate > 0].min(initial=np.inf)
        if np.any((rate == 0) & (room < 0)) or t_min > t_max:
            raise ValueError("the line misses the polytope")
        return float(t_min), float(t_max)

    def project(self, points):
        """Exact Euclidean nearest point of the polytope for each point (..., 3).

        Points inside (slack <= INSIDE_SLACK) are returned unchanged, so
        ``project(project(x)) == project(x)``.
        """
        x = as_points(points)
        flat = x.reshape(-1, 3)
        result = flat.copy()
        for start in range(0, len(flat), BATCH):
            batch = _homogeneous(flat[start:start + BATCH])
            facet, worst = self._most_violated(batch)
            outside = np.flatnonzero(worst > INSIDE_SLACK)
            if outside.size:  # np.take: fancy indexing is slower on rows (renderer/vectors.py)
                result[start + outside] = self._project_outside(
                    np.take(batch, outside, axis=0), facet[outside], worst[outside])
        return result.reshape(x.shape)

    def _most_violated(self, xh):
        """(facet, slack) of the most violated facet plane of each [x, 1] row."""
        facet = np.empty(len(xh), dtype=np.intp)
        worst = np.empty(len(xh))
        rows = self._chunk_rows
        for start in range(0, len(xh), rows):
            slack = xh[start:start + rows] @ self._planes_h
            chosen = slack.argmax(axis=1)
            facet[start:start + rows] = chosen
            worst[start:start + rows] = slack[np.arange(len(chosen)), chosen]
        return facet, worst

    def _project_outside(self, xh, facet, slack, refine=True):
        """Project points outside ([x, 1] rows ``xh``) given their most violated
        facet and its slack."""
        x = xh[:, :3]
        size = np.abs(x).max(axis=1)
        tol = REGION_TOL * (1.0 + size)
        # the prism test of the most violated facet finds every facet case
        rim = np.einsum("nkj,nj->nk", np.take(self._rims_h, facet, axis=0), xh)
        on_facet = rim.max(axis=1) <= tol
        result = x - slack[:, None] * np.take(self.normals, facet, axis=0)

        rest = np.flatnonzero(~on_facet)
        if rest.size:
            result[rest] = self._project_onto_skeleton(xh[rest], tol[rest, None])

        far = np.flatnonzero(size > FAR) if refine else ()
        if len(far):
            # Far points lose digits in x - t n; one more pass from the nearby
            # result restores full accuracy and keeps it in gamut.
            near = _homogeneous(result[far])
            facet, slack = self._most_violated(near)
            inexact = np.flatnonzero(slack > INSIDE_SLACK)
            result[far[inexact]] = self._project_outside(
                near[inexact], facet[inexact], slack[inexact], refine=False)
        return result

    def _project_onto_skeleton(self, xh, tol):
        """Projection of points whose nearest point is on an edge or a vertex.

        Vertices first: if the projection is a vertex it is the nearest vertex
        v, and x - v is in the normal cone of v, (x - v) . (q - v) <= 0 for
        each neighbour q; both tests are cheap. The rest are edge points.
        """
        x = xh[:, :3]
        nearest = np.empty(len(x), dtype=np.intp)
        rows = self._chunk_rows
        for start in range(0, len(x), rows):
            nearest[start:start + rows] = (self._vertex_sq_norms
                                           - 2.0 * x[start:start + rows] @ self.vertices.T
                                           ).argmin(axis=1)
        result = self.vertices[nearest]
        cone = np.einsum("nkj,nj->nk", self._vertex_cones_h[nearest], xh)
        rows = np.flatnonzero(cone.max(axis=1) > tol[:, 0])
        step = max(1, SERIAL_PRODUCT // self._edge_tests_h.shape[1])
        for start in range(0, len(rows), step):
            part = rows[start:start + step]
            tests = (xh[part] @ self._edge_tests_h).reshape(len(part), 4, -1)
            margin = tests.min(axis=1)
            edge = margin.argmax(axis=1)
            # rows in no edge region (none, unless rounding defeats the
            # tolerance) keep their nearest vertex
            found = np.flatnonzero(margin[np.arange(len(part)), edge] >= -tol[part, 0])
            edge = edge[found]
            t = np.clip(tests[found, 0, edge], 0.0, self._edge_lengths[edge])
            result[part[found]] = (self._edge_starts[edge]
                                   + t[:, None] * self._edge_directions[edge])
        return result


def simplify_inside(polytope, distance, tolerance):
    """The convex hull of a subset of ``polytope``'s vertices that every vertex is
    within ``tolerance`` of: a polytope inside the given one, with fewer facets.

    Greedy insertion: start from the vertices extreme in the 26 directions of a
    cube's faces, edges and corners; while some vertex lies farther than
    ``tolerance`` from the hull of the chosen ones, add the farthest vertex seen
    by each facet of that hull (the facet whose plane it violates most), and
    build the hull again.  The result is inside ``polytope`` (its vertices are
    the polytope's), so a colour it holds the polytope holds too; and since the
    Euclidean distance to a convex set is convex, the polytope's points farthest
    from the result are among its vertices, which ``distance`` measured.

    Parameters
    ----------
    polytope : ConvexPolytope
    distance : callable
        ``distance(points, projected)`` (n,) for points (n, 3) and their nearest
        points of the candidate hull (e.g. their CIEDE2000).
    tolerance : float
        The largest ``distance`` a vertex may be left at.

    Returns
    -------
    (ConvexPolytope, float)
        The simplified polytope and the largest ``distance`` of a vertex to it.
    """
    vertices = polytope.vertices
    directions = np.array([(i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1)
                           for k in (-1, 0, 1) if (i, j, k) != (0, 0, 0)], dtype=np.float64)
    chosen = np.zeros(len(vertices), dtype=bool)
    chosen[(vertices @ directions.T).argmax(axis=0)] = True
    while True:
        inner = ConvexPolytope(vertices[chosen])
        error = distance(vertices, inner.project(vertices))
        far = np.flatnonzero(error > tolerance)
        if not far.size:
            return inner, float(error.max())
        facet, _ = inner._most_violated(_homogeneous(vertices[far]))
        farthest = {}
        for position in np.argsort(-error[far], kind="stable"):
            farthest.setdefault(facet[position], far[position])
        chosen[list(farthest.values())] = True


def _homogeneous(x):
    """[x, 1] rows (n, 4) for points (n, 3)."""
    xh = np.empty((len(x), 4))
    xh[:, :3] = x
    xh[:, 3] = 1.0
    return xh
