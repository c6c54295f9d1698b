"""``blob { threshold T  sphere { C, R, S }  cylinder { B, A, R, S }  component S, R, C }``
(POV-Ray's blob.cpp).

Each component adds the field ``S (1 - r^2/R^2)^2`` within its radius ``R`` (``r``:
the distance from a sphere's centre or a cylinder's axis; a cylinder is three
elements, as Make_Blob makes it: the cylinder and a hemisphere at each end); the
surface is where the field equals the threshold, its inside where it exceeds
it.  Rays are intersected by the compiled sweep of ``_blob_kernel``; the normal
is the field's gradient (Blob::Normal).
"""
from __future__ import annotations

import numpy as np

from renderer.shapes.base import ObjectBox, Shape, Transformed, box_bounds, register
from renderer.shapes.cylinder import canonical_frame

#: blob.cpp's element kinds (as _blob_kernel numbers them) and inside tolerance.
SPHERE, ELLIPSOID, BASE_HEMISPHERE, APEX_HEMISPHERE, CYLINDER = 0, 1, 2, 3, 4
INSIDE_TOLERANCE = 1e-6
_EPSILON = 1e-10


def blob_elements(params) -> dict[str, np.ndarray]:
    """Make_Blob: the elements of the components, a cylinder's hemispheres after it,
    with each element's field coefficients ``(S/R^4, -2S/R^2, S)`` and its space
    (``to_blob``, the inverse ``inverse``)."""
    kinds, centres, rad2, lengths, coefficients, to_blob = [], [], [], [], [], []
    for k, cylinder in enumerate(params["cylinder"]):
        radius2, strength = float(params["radius2"][k]), float(params["strength"][k])
        own = params["transform"][k]
        field = (strength / (radius2 * radius2), -2.0 * strength / radius2, strength)
        if cylinder:
            base, axis = params["centre"][k], params["axis"][k]
            frame = own @ canonical_frame(base, base + axis, 1.0)
            members = (CYLINDER, BASE_HEMISPHERE, APEX_HEMISPHERE)
            centre = np.zeros(3)
        else:
            frame = own
            members = (SPHERE if np.array_equal(own, np.eye(4)) else ELLIPSOID,)
            centre = params["centre"][k]
        for kind in members:
            kinds.append(kind)
            centres.append(centre)
            rad2.append(radius2)
            lengths.append(float(params["length"][k]))
            coefficients.append(field)
            to_blob.append(frame)
    to_blob = np.array(to_blob)
    return {"kinds": np.array(kinds, dtype=np.int64), "centres": np.array(centres),
            "rad2": np.array(rad2), "lengths": np.array(lengths),
            "coefficients": np.array(coefficients), "to_blob": to_blob,
            "inverses": np.ascontiguousarray(np.linalg.inv(to_blob))}


def element_sphere(kind: int, centre, rad2: float, length: float, to_blob) -> tuple:
    """get_element_bounding_sphere: the blob-space (centre, radius^2) of an element."""
    if kind in (SPHERE, ELLIPSOID):
        c, r2 = centre, rad2
    elif kind == BASE_HEMISPHERE:
        c, r2 = np.zeros(3), rad2
    elif kind == APEX_HEMISPHERE:
        c, r2 = np.array([0.0, 0.0, length]), rad2
    else:
        c, r2 = np.array([0.0, 0.0, 0.5 * length]), rad2 + (0.5 * length) ** 2
    if kind == SPHERE:
        return c, r2
    r = np.sqrt(r2)
    corners = box_bounds(to_blob, np.zeros(3), np.full(3, r))
    size = corners[1] - corners[0]
    return to_blob[:3, :3] @ c + to_blob[:3, 3], float(np.max(np.abs(size))) ** 2 + _EPSILON


@register("blob")
class Blob(ObjectBox, Transformed, Shape):
    """The blob's elements in its space; its box holds the positive components'
    bounding spheres (Compute_BBox)."""

    def __init__(self, params, to_world: np.ndarray):
        self._to_world = to_world
        self._set_transform(to_world)
        self.threshold = float(params["threshold"])
        self.elements = blob_elements(params)
        e = self.elements
        self.most_hits = 4 * len(e["kinds"])
        lower, upper = np.full(3, np.inf), np.full(3, -np.inf)
        for k, kind in enumerate(e["kinds"]):
            if e["coefficients"][k, 2] > 0.0:
                centre, r2 = element_sphere(kind, e["centres"][k], e["rad2"][k], e["lengths"][k],
                                            e["to_blob"][k])
                lower = np.minimum(lower, centre - np.sqrt(r2))
                upper = np.maximum(upper, centre + np.sqrt(r2))
        if not np.all(lower <= upper):  # no positive component: an empty blob
            lower = upper = np.zeros(3)
        self._lower, self._upper = lower, upper

    @classmethod
    def create(cls, params, to_world):
        return cls(params, to_world)

    def intersect(self, origin, direction, t_min, through=None):
        from renderer.shapes import _blob_kernel
        p, d = self._ray_to_object(origin, direction)
        floor = np.broadcast_to(np.asarray(t_min, dtype=np.float64), (len(p),))
        e = self.elements
        return _blob_kernel.intersect(np.ascontiguousarray(p), np.ascontiguousarray(d),
                                      np.ascontiguousarray(floor), self.threshold, e["kinds"],
                                      e["centres"], e["rad2"], e["lengths"], e["coefficients"],
                                      e["inverses"]), None

    def _element_terms(self, local: np.ndarray):
        """For each element: where it has influence at blob-space points, its r^2 there
        and the vector (in blob space) whose multiple its gradient is."""
        e = self.elements
        for k, kind in enumerate(e["kinds"]):
            inverse = e["inverses"][k]
            if kind == SPHERE:
                v = local - e["centres"][k]
            else:
                v = local @ inverse[:3, :3].T + inverse[:3, 3]
                if kind == ELLIPSOID:
                    v = v - e["centres"][k]
                elif kind == APEX_HEMISPHERE:
                    v[:, 2] -= e["lengths"][k]
            rad2 = e["rad2"][k]
            if kind == CYLINDER:
                r2 = v[:, 0] ** 2 + v[:, 1] ** 2
                within = (v[:, 2] >= 0.0) & (v[:, 2] <= e["lengths"][k]) & (r2 <= rad2)
                v = v.copy()
                v[:, 2] = 0.0
            else:
                r2 = np.sum(v * v, axis=1)
                within = r2 <= rad2
                if kind == BASE_HEMISPHERE:
                    within &= v[:, 2] <= 0.0
                elif kind == APEX_HEMISPHERE:
                    within &= v[:, 2] >= 0.0
            yield k, kind, within, r2, v

    def field(self, local: np.ndarray) -> np.ndarray:
        """calculate_field_value at blob-space points (a sphere's edge not included)."""
        c = self.elements["coefficients"]
        total = np.zeros(len(local))
        for k, kind, within, r2, _ in self._element_terms(local):
            if kind in (SPHERE, ELLIPSOID):
                within &= r2 < self.elements["rad2"][k]
            total += np.where(within, r2 * (r2 * c[k, 0] + c[k, 1]) + c[k, 2], 0.0)
        return total

    def normal(self, point, part):
        local = self._point_to_object(point)
        c = self.elements["coefficients"]
        gradient = np.zeros_like(local)
        for k, kind, within, r2, v in self._element_terms(local):
            weight = np.where(within, -2.0 * c[k, 0] * r2 - c[k, 1], 0.0)
            if kind != SPHERE:  # element_normal: the vector back by the element's normal map
                v = v @ self.elements["inverses"][k][:3, :3]
            gradient += weight[:, None] * v
        flat = np.all(gradient == 0.0, axis=1)
        gradient[flat] = (1.0, 0.0, 0.0)
        return self._normal_to_world(gradient / np.linalg.norm(gradient, axis=1)[:, None])

    def contains(self, point):
        return self.field(self._point_to_object(point)) > self.threshold - INSIDE_TOLERANCE
