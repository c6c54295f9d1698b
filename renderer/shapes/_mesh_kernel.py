"""The compiled exact ray test of a mesh's triangles (numba).

A mesh is always tested through a bounding hierarchy (renderer.bvh), whose
traversal is compiled, so numba is loaded whenever a mesh is drawn; the exact
depths of the (ray, triangle) pairs the traversal keeps are computed here too,
one loop over the pairs instead of a dozen numpy gathers over them.  This is the
only definition of mesh.cpp's ``intersect_mesh_triangle`` in ddrc: the
traversal's estimate (renderer.bvh_kernel) only decides which pairs to keep.
Each product and sum is the one numpy would make in ``renderer.vectors.dot``'s
order, so that a hit's depth is the same to the last bit on any subset of rays.
"""
from __future__ import annotations

import numpy as np

from renderer.compiled import announce_first_compilation  # before numba: its cache folder
from numba import njit  # noqa: E402

announce_first_compilation("_mesh_kernel.pair_depths", "the mesh's triangle test")

# the shapes' tolerances (renderer.shapes.base), repeated as constants numba inlines
EPSILON = 1e-10
DEPTH_TOLERANCE = 1e-6
MAX_DISTANCE = 1e7


@njit(cache=True, nogil=True, error_model="numpy")
def pair_depths(normal, distance, u_axis, v_axis, corners, triangle, origin, direction, t_min):
    """Hit distance ``t > t_min[k]`` of ray ``k`` (``origin[k]``, ``direction[k]``)
    with triangle ``triangle[k]``, inf for a miss: the plane (``normal``,
    ``distance``), then the three edge tests in the plane of the axes ``u_axis``,
    ``v_axis`` with the ``corners`` (T,3,3) in edge-test order."""
    n = triangle.shape[0]
    depths = np.empty(n)
    for k in range(n):
        f = triangle[k]
        ox, oy, oz = origin[k, 0], origin[k, 1], origin[k, 2]
        dx, dy, dz = direction[k, 0], direction[k, 1], direction[k, 2]
        n_dot_d = normal[f, 0] * dx + normal[f, 1] * dy + normal[f, 2] * dz
        depths[k] = np.inf
        if abs(n_dot_d) < EPSILON:
            continue
        depth = -(distance[f] + (normal[f, 0] * ox + normal[f, 1] * oy + normal[f, 2] * oz)) \
            / n_dot_d
        if not (depth >= DEPTH_TOLERANCE and depth <= MAX_DISTANCE and depth > t_min[k]):
            continue
        u, v = u_axis[f], v_axis[f]
        s = origin[k, u] + depth * direction[k, u]
        t = origin[k, v] + depth * direction[k, v]
        inside = True
        for edge in range(3):
            a, b = (edge + 1) % 3, edge
            if ((corners[f, a, u] - s) * (corners[f, a, v] - corners[f, b, v])
                    < (corners[f, a, v] - t) * (corners[f, a, u] - corners[f, b, u])):
                inside = False
                break
        if inside:
            depths[k] = depth
    return depths
