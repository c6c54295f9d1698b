"""The compiled loops of :mod:`renderer.patterns.noise` (numba, imported on first use).

Each kernel evaluates POV-Ray's noise point by point, in the order of float64
operations of POV-Ray's ``texture.cpp`` (compiled without fast math), over an ``(n, 3)`` C-contiguous array, with the
tables of :mod:`renderer.patterns.noise` passed in: ``hashes`` (8192,) int64,
``rows`` (256, 12) float64 (per hash: halved value and gradient of each of the
three components), ``permutation`` (4098,) int64 and ``gradients`` (4098, 3)
for generator 3.  ``cache=True`` keeps the machine code in the user's cache folder
(:mod:`renderer.compiled`), so only the first use on a machine compiles; the loops release the GIL, so the
renderer's tile threads run them side by side.
"""
from __future__ import annotations

import numpy as np

from renderer.compiled import announce_first_compilation  # before numba: its cache folder

announce_first_compilation("_noise_kernels.noise_points", "POV-Ray's noise")

from numba import njit  # noqa: E402

from renderer.patterns.noise import EPSILON as _EPSILON

_RANGE_SHIFT, _RANGE_SCALE = 1.05242, 0.48985582
_ROLLOVER = 10000000.023157213
_SOLID_MASK = 2047


@njit(cache=True)
def _cell(coordinate):
    """Hash index (0..4095) of the lattice cell below ``coordinate``, and the offset
    in it (C truncation, negative coordinates moved down by ``1 - EPSILON``)."""
    if coordinate >= 0:
        whole = int(coordinate)
    else:
        whole = int(coordinate - (1 - _EPSILON))
    return (whole + 10000) & 0xFFF, coordinate - whole


@njit(cache=True)
def _scurve(t):
    return t * t * (3.0 - 2.0 * t)


@njit(cache=True)
def _term(rows, row, column, weight, x, y, z):
    return weight * (rows[row, column] + rows[row, column + 1] * x
                     + rows[row, column + 2] * y + rows[row, column + 3] * z)


@njit(cache=True)
def _lattice_noise(x, y, z, hashes, rows):
    """POV-Ray's raw Noise sum (generators 1 and 2) at one point."""
    ix, fx = _cell(x)
    iy, fy = _cell(y)
    iz, fz = _cell(z)
    gx, gy, gz = fx - 1, fy - 1, fz - 1
    sx, sy, sz = _scurve(fx), _scurve(fy), _scurve(fz)
    tx, ty, tz = 1 - sx, 1 - sy, 1 - sz
    txty, sxty, txsy, sxsy = tx * ty, sx * ty, tx * sy, sx * sy
    hx0, hx1 = hashes[ix], hashes[ix + 1]
    h00, h10 = hashes[hx0 ^ iy], hashes[hx1 ^ iy]
    h01, h11 = hashes[hx0 ^ (iy + 1)], hashes[hx1 ^ (iy + 1)]
    total = _term(rows, hashes[h00 ^ iz] & 0xFF, 0, txty * tz, fx, fy, fz)
    total += _term(rows, hashes[h10 ^ iz] & 0xFF, 0, sxty * tz, gx, fy, fz)
    total += _term(rows, hashes[h01 ^ iz] & 0xFF, 0, txsy * tz, fx, gy, fz)
    total += _term(rows, hashes[h11 ^ iz] & 0xFF, 0, sxsy * tz, gx, gy, fz)
    total += _term(rows, hashes[h00 ^ (iz + 1)] & 0xFF, 0, txty * sz, fx, fy, gz)
    total += _term(rows, hashes[h10 ^ (iz + 1)] & 0xFF, 0, sxty * sz, gx, fy, gz)
    total += _term(rows, hashes[h01 ^ (iz + 1)] & 0xFF, 0, txsy * sz, fx, gy, gz)
    total += _term(rows, hashes[h11 ^ (iz + 1)] & 0xFF, 0, sxsy * sz, gx, gy, gz)
    return total


@njit(cache=True)
def _dnoise_add(x, y, z, scale, hashes, rows, out):
    """Add ``scale`` times POV-Ray's DNoise at one point to ``out`` (3,); its
    corners in DNoise's order, each component's sum started at its first corner."""
    ix, fx = _cell(x)
    iy, fy = _cell(y)
    iz, fz = _cell(z)
    gx, gy, gz = fx - 1, fy - 1, fz - 1
    sx, sy, sz = _scurve(fx), _scurve(fy), _scurve(fz)
    tx, ty, tz = 1 - sx, 1 - sy, 1 - sz
    txty, sxty, txsy, sxsy = tx * ty, sx * ty, tx * sy, sx * sy
    hx0, hx1 = hashes[ix], hashes[ix + 1]
    h00, h10 = hashes[hx0 ^ iy], hashes[hx1 ^ iy]
    h01, h11 = hashes[hx0 ^ (iy + 1)], hashes[hx1 ^ (iy + 1)]
    for c in range(3):
        column = 4 * c
        total = _term(rows, hashes[h00 ^ iz] & 0xFF, column, txty * tz, fx, fy, fz)
        total += _term(rows, hashes[h10 ^ iz] & 0xFF, column, sxty * tz, gx, fy, fz)
        total += _term(rows, hashes[h11 ^ iz] & 0xFF, column, sxsy * tz, gx, gy, fz)
        total += _term(rows, hashes[h01 ^ iz] & 0xFF, column, txsy * tz, fx, gy, fz)
        total += _term(rows, hashes[h01 ^ (iz + 1)] & 0xFF, column, txsy * sz, fx, gy, gz)
        total += _term(rows, hashes[h11 ^ (iz + 1)] & 0xFF, column, sxsy * sz, gx, gy, gz)
        total += _term(rows, hashes[h10 ^ (iz + 1)] & 0xFF, column, sxty * sz, gx, fy, gz)
        total += _term(rows, hashes[h00 ^ (iz + 1)] & 0xFF, column, txty * sz, fx, fy, gz)
        out[c] += scale * total


@njit(cache=True)
def _solid_setup(coordinate):
    t = coordinate + _ROLLOVER
    whole = int(np.floor(t))
    low = whole & _SOLID_MASK
    return low, (low + 1) & _SOLID_MASK, t - whole, t - whole - 1.0


@njit(cache=True)
def _gradient_dot(gradients, index, x, y, z):
    return x * gradients[index, 0] + y * gradients[index, 1] + z * gradients[index, 2]


@njit(cache=True)
def _lerp(t, a, b):
    return a + t * (b - a)


@njit(cache=True)
def _solid_noise(x, y, z, permutation, gradients):
    """Generator 3's raw gradient noise (POV-Ray's SolidNoise) at one point."""
    bx0, bx1, rx0, rx1 = _solid_setup(x)
    by0, by1, ry0, ry1 = _solid_setup(y)
    bz0, bz1, rz0, rz1 = _solid_setup(z)
    i, j = permutation[bx0], permutation[bx1]
    b00, b10 = permutation[i + by0], permutation[j + by0]
    b01, b11 = permutation[i + by1], permutation[j + by1]
    sx, sy, sz = _scurve(rx0), _scurve(ry0), _scurve(rz0)
    a = _lerp(sx, _gradient_dot(gradients, b00 + bz0, rx0, ry0, rz0),
              _gradient_dot(gradients, b10 + bz0, rx1, ry0, rz0))
    b = _lerp(sx, _gradient_dot(gradients, b01 + bz0, rx0, ry1, rz0),
              _gradient_dot(gradients, b11 + bz0, rx1, ry1, rz0))
    c = _lerp(sy, a, b)
    a = _lerp(sx, _gradient_dot(gradients, b00 + bz1, rx0, ry0, rz1),
              _gradient_dot(gradients, b10 + bz1, rx1, ry0, rz1))
    b = _lerp(sx, _gradient_dot(gradients, b01 + bz1, rx0, ry1, rz1),
              _gradient_dot(gradients, b11 + bz1, rx1, ry1, rz1))
    d = _lerp(sy, a, b)
    return _lerp(sz, c, d)


@njit(cache=True)
def _noise(x, y, z, generator, hashes, rows, permutation, gradients):
    """POV-Ray's Noise at one point, in [0, 1]."""
    if generator == 3:
        value = 0.5 * (1.59 * _solid_noise(x, y, z, permutation, gradients) + 0.985)
    elif generator == 2:
        value = (_lattice_noise(x, y, z, hashes, rows) + _RANGE_SHIFT) * _RANGE_SCALE
    else:
        value = _lattice_noise(x, y, z, hashes, rows) + 0.5
    return min(max(value, 0.0), 1.0)


@njit(cache=True, nogil=True)
def noise_points(points, generator, hashes, rows, permutation, gradients, out):
    """``out[k]`` = Noise at ``points[k]``."""
    for k in range(points.shape[0]):
        out[k] = _noise(points[k, 0], points[k, 1], points[k, 2], generator, hashes, rows,
                        permutation, gradients)


@njit(cache=True, nogil=True)
def turbulence_points(points, octaves, omega, lambda_, generator, hashes, rows, permutation,
                      gradients, out):
    """``out[k]`` = POV-Ray's Turbulence at ``points[k]``."""
    for k in range(points.shape[0]):
        x, y, z = points[k, 0], points[k, 1], points[k, 2]
        value = _noise(x, y, z, generator, hashes, rows, permutation, gradients)
        if generator > 1:
            value = min(max(2.0 * value - 0.5, 0.0), 1.0)
        frequency, amplitude = lambda_, omega
        for octave in range(2, octaves + 1):
            n = _noise(x * frequency, y * frequency, z * frequency, generator, hashes, rows,
                       permutation, gradients)
            value += amplitude * (2.0 * n - 0.5 if generator > 1 else n)
            if octave < octaves:
                frequency *= lambda_
                amplitude *= omega
        out[k] = value


@njit(cache=True, nogil=True)
def dturbulence_points(points, octaves, omega, lambda_, hashes, rows, out):
    """``out[k]`` = POV-Ray's DTurbulence at ``points[k]`` (octaves 1 is DNoise)."""
    for k in range(points.shape[0]):
        x, y, z = points[k, 0], points[k, 1], points[k, 2]
        out[k, 0] = out[k, 1] = out[k, 2] = 0.0
        _dnoise_add(x, y, z, 1.0, hashes, rows, out[k])
        frequency, amplitude = lambda_, omega
        for octave in range(2, octaves + 1):
            _dnoise_add(x * frequency, y * frequency, z * frequency, amplitude, hashes, rows, out[k])
            if octave < octaves:
                frequency *= lambda_
                amplitude *= omega


@njit(cache=True)
def _hash3d(hashes, x, y, z):
    return hashes[hashes[hashes[x & 0xFFF] ^ (y & 0xFFF)] ^ (z & 0xFFF)]


@njit(cache=True)
def _crackle_distance(dx, dy, dz, metric):
    if metric == 2.0:
        return dx * dx + dy * dy + dz * dz
    if metric == 1.0:
        return abs(dx) + abs(dy) + abs(dz)
    return abs(dx) ** metric + abs(dy) ** metric + abs(dz) ** metric


@njit(cache=True, nogil=True)
def crackle_points(points, metric, form, offset, solid, generator, cubes, randoms, hashes, rows,
                   permutation, gradients, out):
    """``out[k]`` = POV-Ray's crackle at ``points[k]``: the three nearest of the
    jittered points of the ``cubes`` (81 offsets) around the point's cube, found
    in POV-Ray's order (its first three sorted as it sorts them, ties kept)."""
    for k in range(points.shape[0]):
        x, y, z = points[k, 0], points[k, 1], points[k, 2]
        bx, by, bz = int(np.floor(x - _EPSILON)), int(np.floor(y - _EPSILON)), int(np.floor(z - _EPSILON))
        first = second = third = 0.0
        nearest = 0
        for i in range(cubes.shape[0]):
            cx, cy, cz = bx + cubes[i, 0], by + cubes[i, 1], bz + cubes[i, 2]
            seed = _hash3d(hashes, cx, cy, cz)
            distance = _crackle_distance(cx + randoms[seed] - x, cy + randoms[seed + 1] - y,
                                         cz + randoms[seed + 2] - z, metric)
            if i == 0:
                first = distance
            elif i == 1:
                second = distance
            elif i == 2:
                third = distance
                if second < first:
                    first, second, nearest = second, first, 1
                if third < first:
                    first, third, nearest = third, first, 2
                if third < second:
                    second, third = third, second
            elif distance < first:
                third, second, first, nearest = second, first, distance, i
            elif distance < second:
                third, second = second, distance
            elif distance < third:
                third = distance
        if solid:
            cx, cy, cz = bx + cubes[nearest, 0], by + cubes[nearest, 1], bz + cubes[nearest, 2]
            seed = _hash3d(hashes, cx, cy, cz)
            value = _noise(cx + randoms[seed], cy + randoms[seed + 1], cz + randoms[seed + 2],
                           generator, hashes, rows, permutation, gradients)
        else:
            if offset != 0.0:
                if metric == 2.0:
                    shift = offset * offset
                elif metric == 1.0:
                    shift = offset
                else:
                    shift = offset ** metric
                first, second, third = first + shift, second + shift, third + shift
            if metric == 2.0:
                value = form[0] * np.sqrt(first) + form[1] * np.sqrt(second) + form[2] * np.sqrt(third)
            elif metric == 1.0:
                value = form[0] * first + form[1] * second + form[2] * third
            else:
                value = (form[0] * first ** (1.0 / metric) + form[1] * second ** (1.0 / metric)
                         + form[2] * third ** (1.0 / metric))
        out[k] = max(min(value, 1.0), 0.0)
