"""POV-Ray 3.7's ``spline { ... }``: a curve through points at parameter values,
evaluated as its splines.cpp (``Get_Spline_Val``) evaluates it.

A spline holds its entries sorted by parameter (an entry at a parameter already
present replaces it, as ``Insert_Spline_Entry`` does), each a value of up to five
terms, and the number of terms its values were written with (at least 2).  Before
the first parameter it is the first value, after the last the last value;
between, by its kind:

- ``linear``: the straight line between the two entries around the parameter;
- ``quadratic``: the parabola through that segment's ends and the entry before
  it (the entry after, in the first segment);
- ``cubic``: Catmull-Rom between the two entries (POV-Ray's ``cubic_spline``),
  which needs an entry on each side: before the second entry it is the second
  value, from the next-to-last on the next-to-last value, and a spline of two
  entries is their mean everywhere;
- ``natural``: the natural cubic spline (second derivatives 0 at the ends).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The kinds of spline, by the keyword that names them.
KINDS = {"linear_spline": "linear", "quadratic_spline": "quadratic",
         "cubic_spline": "cubic", "natural_spline": "natural"}


@dataclass(frozen=True, eq=False)
class Spline:
    """``parameters`` (n,) ascending, ``values`` (n, 5), their ``terms`` (2 to 5) and
    the ``kind`` (one of :data:`KINDS`' values)."""

    kind: str
    parameters: np.ndarray
    values: np.ndarray
    terms: int

    def with_entry(self, parameter: float, value, terms: int) -> "Spline":
        """This spline with the entry ``(parameter, value)`` inserted in order, or
        replacing the entry of an equal parameter."""
        row = np.zeros(5)
        row[:len(value)] = value
        parameters, values = self.parameters, self.values
        same = np.flatnonzero(parameters == parameter)
        if same.size:
            values = values.copy()
            values[same[0]] = row
        else:
            at = int(np.searchsorted(parameters, parameter))
            parameters = np.insert(parameters, at, parameter)
            values = np.insert(values, at, row, axis=0)
        return Spline(self.kind, parameters, values, max(self.terms, terms))

    def evaluate(self, t) -> np.ndarray:
        """The spline's value at ``t`` (a float or an array): ``t``'s shape + (5,)."""
        t = np.asarray(t, dtype=np.float64)
        flat = t.reshape(-1)
        out = np.empty((flat.size, 5))
        pars, vals = self.parameters, self.values
        last = len(pars) - 1
        if last == 0:
            out[:] = vals[0]
            return out.reshape(t.shape + (5,))
        # findt: the first entry whose parameter is not below t (0 at or before the
        # first, n at or after the last)
        end = np.searchsorted(pars, flat, side="left")
        end = np.where(flat <= pars[0], 0, np.where(flat >= pars[last], last + 1, end))
        if self.kind == "cubic":
            out[:] = _catmull_rom(pars, vals, end, flat, last)
        else:
            segment = np.clip(end - 1, 0, last - 1)
            with np.errstate(all="ignore"):
                out[:] = _INTERPOLATE[self.kind](self, segment, flat)
            out[end == 0] = vals[0]
            out[end > last] = vals[last]
        return out.reshape(t.shape + (5,))

    def natural_coefficients(self) -> np.ndarray:
        """The second derivatives at the entries (Precompute_Cubic_Coeffs: the
        tridiagonal system solved in its own order), (n, 5)."""
        pars, vals = self.parameters, self.values
        n = len(pars)
        coeff = np.zeros((n, 5))
        if n < 3:
            return coeff
        h = np.diff(pars)
        b = np.diff(vals, axis=0) / h[:, None]
        u = np.zeros(n)
        v = np.zeros((n, 5))
        u[1] = 2 * (h[0] + h[1])
        v[1] = 6 * (b[1] - b[0])
        for i in range(2, n - 1):
            u[i] = 2 * (h[i] + h[i - 1]) - (h[i - 1] * h[i - 1]) / u[i - 1]
            v[i] = 6 * (b[i] - b[i - 1]) - (h[i - 1] * v[i - 1]) / u[i - 1]
        for i in range(n - 2, 0, -1):
            coeff[i] = (v[i] - h[i] * coeff[i + 1]) / u[i]
        return coeff


def _linear(spline: Spline, i: np.ndarray, p: np.ndarray) -> np.ndarray:
    pars, vals = spline.parameters, spline.values
    p1, p2 = pars[i][:, None], pars[i + 1][:, None]
    v1, v2 = vals[i], vals[i + 1]
    return (p[:, None] - p1) * (v2 - v1) / (p2 - p1) + v1


def _quadratic(spline: Spline, segment: np.ndarray, p: np.ndarray) -> np.ndarray:
    if len(spline.parameters) == 2:  # too few entries: the order drops to linear
        return _linear(spline, segment, p)
    # the middle of the three entries: the segment's start, or its end in the first
    i = np.where(segment >= 1, segment, 1)
    pars, vals = spline.parameters, spline.values
    p1, p2, p3 = (pars[j][:, None] for j in (i - 1, i, i + 1))
    v1, v2, v3 = vals[i - 1], vals[i], vals[i + 1]
    n = (p2 - p1) * (p3 - p1) * (p3 - p2)
    a = (-p2 * v1 + p3 * v1 + p1 * v2 - p3 * v2 - p1 * v3 + p2 * v3) / n
    b = (p2 * p2 * v1 - p3 * p3 * v1 - p1 * p1 * v2 + p3 * p3 * v2 + p1 * p1 * v3
         - p2 * p2 * v3) / n
    c = (-p2 * p2 * p3 * v1 + p2 * p3 * p3 * v1 + p1 * p1 * p3 * v2 - p1 * p3 * p3 * v2
         - p1 * p1 * p2 * v3 + p1 * p2 * p2 * v3) / n
    q = p[:, None]
    return (a * q + b) * q + c


def _natural(spline: Spline, i: np.ndarray, p: np.ndarray) -> np.ndarray:
    pars, vals = spline.parameters, spline.values
    coeff = spline.natural_coefficients()
    h = (pars[i + 1] - pars[i])[:, None]
    d = (p - pars[i])[:, None]
    tmp = coeff[i] / 2.0 + (d * (coeff[i + 1] - coeff[i])) / (6.0 * h)
    tmp = -(h / 6.0) * (coeff[i + 1] + 2.0 * coeff[i]) + (vals[i + 1] - vals[i]) / h + d * tmp
    return vals[i] + d * tmp


def _catmull_rom(pars, vals, end, p, last) -> np.ndarray:
    if last == 1:
        return np.broadcast_to((vals[0] + vals[1]) / 2.0, (len(p), 5))
    out = np.empty((len(p), 5))
    early, late = end < 2, end >= last
    out[early] = vals[1]
    out[late] = vals[last - 1]
    middle = ~(early | late)
    i = end[middle] - 1
    q = p[middle]
    dt = (pars[i + 1] - pars[i])[:, None]
    u = (q - pars[i])[:, None] / dt
    slope = lambda a, b: (vals[b] - vals[a]) / (pars[b] - pars[a])[:, None]  # noqa: E731
    dp0 = (slope(i - 1, i) + slope(i, i + 1)) / 2.0 * dt
    dp1 = (slope(i + 1, i + 2) + slope(i, i + 1)) / 2.0 * dt
    out[middle] = (vals[i] * (2 * u * u * u - 3 * u * u + 1) + vals[i + 1] * (3 * u * u - 2 * u * u * u)
                   + dp0 * (u * u * u - 2 * u * u + u) + dp1 * (u * u * u - u * u))
    return out


_INTERPOLATE = {"linear": _linear, "quadratic": _quadratic, "natural": _natural}
