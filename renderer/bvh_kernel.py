"""The compiled traversal of :class:`renderer.bvh.Hierarchy` (numba).

numpy cannot walk a tree ray by ray, nearest box first, stopping where the
nearest hit so far lies; a compiled loop can (docs/design.md, "The hierarchy's
traversal").  This module is imported only when a scene has enough shapes for
the hierarchy, so ``import ddrc`` and a scene's start-up never load numba.  The
compiled code is cached in the user's cache folder (``~/.cache/ddrc/numba``); the first compilation, about ten seconds,
is announced on stderr.

Estimates, not answers: the traversal's sphere and triangle hits only decide
which pairs to keep, with margins of 1e-9 relative to the magnitudes involved
(rounding differs at 1e-16), so that a pair whose exact hit is the nearest is
always kept; numpy then computes the exact ones.
"""
from __future__ import annotations

from renderer.compiled import announce_first_compilation  # before numba: its cache folder

announce_first_compilation("bvh_kernel.traverse", "the ray traversal")

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

# the shapes' tolerances (renderer.shapes.base), repeated as constants numba inlines
EPSILON = 1e-10
DEPTH_TOLERANCE = 1e-6
MAX_DISTANCE = 1e7
#: the margin of the estimates, relative to the magnitudes in each expression
MARGIN = 1e-9
SPHERE, TRIANGLE = 1, 2
STACK = 128  # the tree's depth is log2(primitives / 4) + 1: far below


@njit(cache=True, nogil=True, inline="always")
def _inverse(d):
    if abs(d) > 1e-300:
        return 1.0 / d
    return 1e300 if d >= 0.0 else -1e300


@njit(cache=True, nogil=True, inline="always")
def _box_entry(box, k, ox, oy, oz, ix, iy, iz):
    """Where the ray enters box ``k`` (0 if it starts inside), inf if it misses.
    ``box[k]``: the lower corner, then the upper one (one cache line a box)."""
    a = (box[k, 0] - ox) * ix
    b = (box[k, 3] - ox) * ix
    near, far = min(a, b), max(a, b)
    a = (box[k, 1] - oy) * iy
    b = (box[k, 4] - oy) * iy
    near, far = max(near, min(a, b)), min(far, max(a, b))
    a = (box[k, 2] - oz) * iz
    b = (box[k, 5] - oz) * iz
    near, far = max(near, min(a, b)), min(far, max(a, b))
    if near > far or far < 0.0:
        return np.inf
    return max(near, 0.0)


@njit(cache=True, nogil=True, inline="always")
def _sphere(spheres, s, ox, oy, oz, dx, dy, dz, lowest):
    """(key, bound): a lower bound on the sphere's exact hit (inf: certainly none)
    and an upper bound where a hit is certain (else inf)."""
    cx, cy, cz = spheres[s, 0] - ox, spheres[s, 1] - oy, spheres[s, 2] - oz
    r2 = spheres[s, 3]
    oc2 = cx * cx + cy * cy + cz * cz
    closest = cx * dx + cy * dy + cz * dz
    half2 = r2 - oc2 + closest * closest
    m = MARGIN * (r2 + oc2 + closest * closest) + 1e-300
    mc = MARGIN * (abs(cx) + abs(cy) + abs(cz)) + 1e-300
    if half2 <= EPSILON - m or (oc2 >= r2 + m and closest < EPSILON - mc):
        return np.inf, np.inf
    certain = half2 > EPSILON + m and (oc2 < r2 - m or closest >= EPSILON + mc)
    half = np.sqrt(max(half2, 0.0))
    dm = 10.0 * MARGIN * (abs(closest) + half + np.sqrt(r2)) + 1e-300
    near, far = closest - half, closest + half
    for root in (near, far):
        if lowest - dm < root < MAX_DISTANCE + dm:
            if certain and lowest + dm < root < MAX_DISTANCE - dm:
                return root - dm, root + dm
            if certain and root == near and lowest + dm < far < MAX_DISTANCE - dm:
                return root - dm, far + dm
            return root - dm, np.inf
    return np.inf, np.inf


@njit(cache=True, nogil=True, inline="always")
def _triangle(data, s, ox, oy, oz, dx, dy, dz, lowest):
    """(key, bound) as :func:`_sphere`, for a triangle as POV-Ray tests it."""
    nx, ny, nz, distance = data[s, 0], data[s, 1], data[s, 2], data[s, 3]
    n_dot_d = nx * dx + ny * dy + nz * dz
    if abs(n_dot_d) < EPSILON * (1.0 - 1e-6):
        return np.inf, np.inf
    if abs(n_dot_d) < EPSILON * (1.0 + 1e-6):
        return -np.inf, np.inf  # next to parallel: the exact test decides
    terms = abs(distance) + abs(nx * ox) + abs(ny * oy) + abs(nz * oz)
    depth = -(distance + nx * ox + ny * oy + nz * oz) / n_dot_d
    dm = MARGIN * (abs(depth) + terms / abs(n_dot_d)) + 1e-300
    if not (lowest - dm <= depth <= MAX_DISTANCE + dm):
        return np.inf, np.inf
    u, v = int(data[s, 4]), int(data[s, 5])
    o_u = ox if u == 0 else (oy if u == 1 else oz)
    o_v = ox if v == 0 else (oy if v == 1 else oz)
    d_u = dx if u == 0 else (dy if u == 1 else dz)
    d_v = dx if v == 0 else (dy if v == 1 else dz)
    su, tv = o_u + depth * d_u, o_v + depth * d_v
    error = MARGIN * (abs(o_u) + abs(o_v) + abs(depth)) + dm
    certain = lowest + dm < depth < MAX_DISTANCE - dm
    for edge in range(3):
        a, b = (edge + 1) % 3, edge
        au, av = data[s, 6 + 2 * a], data[s, 7 + 2 * a]
        bu, bv = data[s, 6 + 2 * b], data[s, 7 + 2 * b]
        left, right = (au - su) * (av - bv), (av - tv) * (au - bu)
        m = MARGIN * (abs(left) + abs(right)) + (abs(av - bv) + abs(au - bu)) * error + 1e-300
        if left - right < -m:
            return np.inf, np.inf
        if left - right <= m:
            certain = False
    return depth - dm, (depth + dm) if certain else np.inf


@njit(cache=True, nogil=True, error_model="numpy")
def traverse(node_box, children, first, count, root, kind, spheres, data, prim_box,
             origin, direction, t_min, t_max, any_hit):
    """(rays, slots): every (ray, primitive slot) pair that may hold the ray's
    nearest hit in ``(t_min[ray], t_max[ray])``; with ``any_hit``, a single pair
    where a hit there is certain.  ``spheres``: the spheres' centres and squared
    radii by slot, ``data`` the triangles' planes and corners (four doubles a
    sphere: a scene of many spheres stays in the caches)."""
    n = origin.shape[0]
    capacity = max(64, 2 * n)
    out_ray = np.empty(capacity, np.int64)
    out_slot = np.empty(capacity, np.int64)
    out_key = np.empty(capacity)
    size = 0
    stack_node = np.empty(STACK, np.int64)
    stack_entry = np.empty(STACK)
    for i in range(n):
        lowest = max(t_min[i], DEPTH_TOLERANCE)
        ox, oy, oz = origin[i, 0], origin[i, 1], origin[i, 2]
        dx, dy, dz = direction[i, 0], direction[i, 1], direction[i, 2]
        ix, iy, iz = _inverse(dx), _inverse(dy), _inverse(dz)
        limit = t_max[i]
        best = limit * (1.0 + MARGIN) + MARGIN if limit < np.inf else np.inf
        start = size
        certain = False
        depth = 0
        entry = _box_entry(node_box, root, ox, oy, oz, ix, iy, iz)
        if entry < np.inf and entry <= best:
            stack_node[0], stack_entry[0] = root, entry
            depth = 1
        while depth > 0 and not certain:
            depth -= 1
            node, entry = stack_node[depth], stack_entry[depth]
            if entry > best:
                continue
            if count[node] > 0:
                for s in range(first[node], first[node] + count[node]):
                    if kind[s] == SPHERE:
                        key, bound = _sphere(spheres, s, ox, oy, oz, dx, dy, dz, lowest)
                    elif kind[s] == TRIANGLE:
                        key, bound = _triangle(data, s, ox, oy, oz, dx, dy, dz, lowest)
                    else:
                        key = _box_entry(prim_box, s, ox, oy, oz, ix, iy, iz)
                        bound = np.inf
                    if key == np.inf or key > best:
                        continue
                    if size == capacity:
                        capacity *= 2
                        out_ray = _grown(out_ray, capacity)
                        out_slot = _grown(out_slot, capacity)
                        out_key = _grown(out_key, capacity)
                    out_ray[size], out_slot[size], out_key[size] = i, s, key
                    size += 1
                    if bound < best:
                        best = bound
                    if any_hit and bound < limit:
                        out_ray[start], out_slot[start], out_key[start] = i, s, key
                        size = start + 1
                        certain = True
                        break
                continue
            left, right = children[node, 0], children[node, 1]
            near_entry = _box_entry(node_box, left, ox, oy, oz, ix, iy, iz)
            far_entry = np.inf
            if right >= 0:
                far_entry = _box_entry(node_box, right, ox, oy, oz, ix, iy, iz)
            if far_entry < near_entry:
                left, right = right, left
                near_entry, far_entry = far_entry, near_entry
            if far_entry < np.inf and far_entry <= best:  # the farther child first: the nearer is popped next
                stack_node[depth], stack_entry[depth] = right, far_entry
                depth += 1
            if near_entry < np.inf and near_entry <= best:
                stack_node[depth], stack_entry[depth] = left, near_entry
                depth += 1
        if not certain:  # keep the pairs that can still be the nearest
            kept = start
            for q in range(start, size):
                if out_key[q] <= best:
                    out_ray[kept], out_slot[kept], out_key[kept] = out_ray[q], out_slot[q], out_key[q]
                    kept += 1
            size = kept
    return out_ray[:size].copy(), out_slot[:size].copy()


@njit(cache=True, nogil=True)
def _grown(array, capacity):
    bigger = np.empty(capacity, array.dtype)
    bigger[:array.shape[0]] = array
    return bigger


@njit(cache=True, nogil=True)
def build_tree(codes, lower, upper, leaf_size):
    """The tree over primitives sorted by their Morton ``codes`` (with their boxes
    ``lower``, ``upper`` in that order): each node split where the codes' highest
    differing bit changes (a radix tree: the halves are cells of the Morton grid, so
    siblings' boxes hardly overlap), at most ``leaf_size`` primitives to a leaf.
    Node 0 is the root, siblings are neighbours, every child follows its parent.
    Returns node boxes (lower, upper), children (-1 in a leaf), first and count (0 in
    an inner node)."""
    n = codes.shape[0]
    capacity = max(1, 2 * n)
    children = np.full((capacity, 2), -1, np.int64)
    first = np.zeros(capacity, np.int64)
    count = np.zeros(capacity, np.int64)
    stack_lo = np.empty(256, np.int64)
    stack_hi = np.empty(256, np.int64)
    stack_node = np.empty(256, np.int64)
    stack_lo[0], stack_hi[0], stack_node[0] = 0, n, 0
    depth, nodes = 1, 1
    while depth > 0:
        depth -= 1
        lo, hi, node = stack_lo[depth], stack_hi[depth], stack_node[depth]
        if hi - lo <= leaf_size:
            first[node], count[node] = lo, hi - lo
            continue
        differ = codes[lo] ^ codes[hi - 1]
        if differ == 0:  # equal codes: halves
            split = (lo + hi) // 2
        else:
            bit = np.uint64(63)
            while (differ >> bit) & np.uint64(1) == 0:
                bit -= np.uint64(1)
            a, b = lo, hi - 1  # codes[a] has the bit clear, codes[b] set: find the first set
            while b - a > 1:
                middle = (a + b) // 2
                if (codes[middle] >> bit) & np.uint64(1):
                    b = middle
                else:
                    a = middle
            split = b
        left = nodes
        nodes += 2
        children[node, 0], children[node, 1] = left, left + 1
        stack_lo[depth], stack_hi[depth], stack_node[depth] = split, hi, left + 1
        stack_lo[depth + 1], stack_hi[depth + 1], stack_node[depth + 1] = lo, split, left
        depth += 2
    node_lower = np.empty((nodes, 3))
    node_upper = np.empty((nodes, 3))
    for node in range(nodes - 1, -1, -1):  # children before parents
        if count[node] > 0:
            for axis in range(3):
                low, high = np.inf, -np.inf
                for s in range(first[node], first[node] + count[node]):
                    low = min(low, lower[s, axis])
                    high = max(high, upper[s, axis])
                node_lower[node, axis], node_upper[node, axis] = low, high
        else:
            left, right = children[node, 0], children[node, 1]
            for axis in range(3):
                node_lower[node, axis] = min(node_lower[left, axis], node_lower[right, axis])
                node_upper[node, axis] = max(node_upper[left, axis], node_upper[right, axis])
    return node_lower, node_upper, children[:nodes].copy(), first[:nodes].copy(), \
        count[:nodes].copy()


@njit(cache=True, nogil=True)
def morton_codes(lower, upper):
    """30-bit Morton codes of the centres of the boxes ``lower``, ``upper`` (P,3) on a
    1024-cell grid over the centres' extent: one pass for the extent, one for the
    codes (as many passes of numpy over (P,3) arrays took most of a 10^6-triangle set-up)."""
    n = lower.shape[0]
    low = np.full(3, np.inf)
    high = np.full(3, -np.inf)
    for i in range(n):
        for axis in range(3):
            centre = 0.5 * (lower[i, axis] + upper[i, axis])
            low[axis] = min(low[axis], centre)
            high[axis] = max(high[axis], centre)
    extent = np.empty(3)
    for axis in range(3):
        extent[axis] = high[axis] - low[axis] if high[axis] > low[axis] else 1.0
    codes = np.empty(n, np.uint64)
    for i in range(n):
        code = np.uint64(0)
        for axis in range(3):
            centre = 0.5 * (lower[i, axis] + upper[i, axis])
            cell = min(max((centre - low[axis]) / extent[axis] * 1023.0, 0.0), 1023.0)
            v = np.uint64(cell)
            v = (v | (v << np.uint64(16))) & np.uint64(0x030000FF)
            v = (v | (v << np.uint64(8))) & np.uint64(0x0300F00F)
            v = (v | (v << np.uint64(4))) & np.uint64(0x030C30C3)
            v = (v | (v << np.uint64(2))) & np.uint64(0x09249249)
            code |= v << np.uint64(axis)
        codes[i] = code
    return codes


@njit(cache=True, nogil=True)
def widened_boxes(lower, upper):
    """(P,6) rows of each box's lower then upper corner, widened by 1e-9 of its size
    and 1e-12 of its coordinates' magnitudes (far beyond rounding), so that the
    traversal's box tests never miss a hit the exact test finds."""
    n = lower.shape[0]
    box = np.empty((n, 6))
    for i in range(n):
        for axis in range(3):
            a, b = lower[i, axis], upper[i, axis]
            pad = 1e-9 * (b - a) + 1e-12 * (abs(a) + abs(b)) + 1e-300
            box[i, axis], box[i, 3 + axis] = a - pad, b + pad
    return box


@njit(cache=True, nogil=True)
def triangle_rows(normal, distance, u_axis, v_axis, corners):
    """The boxes (lower, upper: (T,3)) and estimate data (T,12) of triangles: the
    unit ``normal``, the plane ``distance``, the two axes of the edge tests, then the
    ``corners`` (T,3,3, in edge-test order) on those two axes."""
    n = distance.shape[0]
    lower = np.empty((n, 3))
    upper = np.empty((n, 3))
    data = np.zeros((n, 12))
    for i in range(n):
        for axis in range(3):
            a, b, c = corners[i, 0, axis], corners[i, 1, axis], corners[i, 2, axis]
            lower[i, axis] = min(min(a, b), c)
            upper[i, axis] = max(max(a, b), c)
            data[i, axis] = normal[i, axis]
        u, v = u_axis[i], v_axis[i]
        data[i, 3], data[i, 4], data[i, 5] = distance[i], u, v
        for k in range(3):
            data[i, 6 + 2 * k] = corners[i, k, u]
            data[i, 7 + 2 * k] = corners[i, k, v]
    return lower, upper, data
