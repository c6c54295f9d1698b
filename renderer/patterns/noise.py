"""POV-Ray 3.7's solid noise, its vector noise and their turbulence sums.

Everything here follows ``source/backend/texture/texture.cpp`` and
``source/backend/pattern/pattern.cpp`` of POV-Ray 3.7.0.10, computed in the same
order of float64 operations so that the values agree with POV-Ray's to the last
bits (tests/test_noise.py; docs/patterns.md):

- the lattice hash table is POV-Ray's permutation of 0..4095, shuffled by its
  linear congruential generator ``r <- r*1812433253 + 12345 (mod 2**32)`` seeded
  with 0, whose 15 bits ``(r >> 16) & 0x7FFF`` pick the swaps; it is doubled to
  8192 entries so that ``hash[i] ^ j`` never needs a modulus;
- the lattice values are POV-Ray's fixed table of 267 numbers (``RTable``; no
  generator makes it, so it is carried as data below); a lattice point's hash
  picks four consecutive entries: a value and a gradient;
- generators 1 and 2 interpolate the eight corners with the cubic
  ``3t**2 - 2t**3``; 1 shifts the sum by 0.5 (its range is not [0, 1], so it
  clips and shows flat patches), 2 rescales it by POV-Ray's measured range;
- generator 3 is Perlin's gradient noise on 2048 unit gradients drawn by the
  same generator seeded with 1 (rejection sampling in the unit ball) and a
  permutation shuffled by the following draws;
- the vector noise ``dnoise`` reads three consecutive gradients per corner and is
  the same for every generator (POV-Ray's DNoise has no generator).

Points are ``(n, 3)`` float64 arrays; lattice cells are found with C's
truncation towards zero, so coordinates must stay within +-2**31.
"""
from __future__ import annotations

from collections.abc import Iterator
from functools import cache

import numpy as np

#: POV-Ray's EPSILON (``configbackend.h``), used where it rounds lattice cells.
EPSILON = 1e-10

#: Generator 3's cell count.
_SOLID_ENTRIES = 2048

#: POV-Ray's lattice value table (``RTable`` of texture.cpp, its even entries;
#: the odd ones are these halved).
_LATTICE_VALUES = np.array([
    -1, 0.604974, -0.937102, 0.414115, 0.576226, -0.0161593, 0.432334, 0.103685,
    0.590539, 0.0286412, 0.46981, -0.84622, -0.0734112, -0.304097, -0.40206, -0.210132,
    -0.919127, 0.652033, -0.83151, -0.183948, -0.671107, 0.852476, 0.043595, -0.404532,
    0.75494, -0.335653, 0.618433, 0.605707, 0.708583, -0.477195, 0.899474, 0.490623,
    0.221729, -0.400381, -0.853727, -0.932586, 0.659113, 0.961303, 0.325948, -0.750851,
    0.842466, 0.734401, -0.649866, 0.394491, -0.466056, -0.434073, 0.109026, 0.0847028,
    -0.738857, 0.241505, 0.16228, -0.71426, -0.883665, -0.150408, -0.90396, -0.686549,
    -0.785214, 0.488548, 0.0246433, 0.142473, -0.602136, 0.375845, -0.00779736, 0.498955,
    -0.268147, 0.856382, -0.386007, -0.596094, -0.867735, -0.570977, -0.914366, 0.28896,
    0.672206, -0.233783, 0.94815, 0.895262, 0.343252, -0.173388, -0.767971, -0.314748,
    0.824308, -0.342092, 0.721431, -0.24004, -0.63653, 0.553277, 0.376272, 0.158984,
    -0.452659, 0.396323, -0.420676, -0.454154, 0.122179, 0.295857, 0.0664225, -0.202075,
    -0.724788, 0.453513, 0.224567, -0.908812, 0.176349, -0.320516, -0.697139, 0.742702,
    -0.900786, 0.471489, -0.133532, 0.119127, -0.889769, -0.23183, -0.669673, -0.046891,
    -0.803433, -0.966735, 0.475578, -0.652644, 0.0112459, -0.730007, 0.128283, 0.145647,
    -0.619318, 0.272023, 0.392966, 0.646418, -0.0207675, -0.315908, 0.480797, 0.535668,
    -0.250172, -0.83093, -0.653773, -0.443809, 0.119982, -0.897642, 0.89453, 0.165789,
    0.633875, -0.886839, 0.930877, -0.537194, 0.587732, 0.722011, -0.209461, -0.0424659,
    -0.814267, -0.919432, 0.280262, -0.66302, -0.558099, -0.537469, -0.598779, 0.929656,
    -0.170794, -0.537163, 0.312581, 0.959442, 0.722652, 0.499931, 0.175616, -0.534874,
    -0.685115, 0.444999, 0.17171, 0.108202, -0.768704, -0.463828, 0.254231, 0.546014,
    0.869474, 0.875212, -0.944427, 0.130724, -0.110185, 0.312184, -0.33138, -0.629206,
    0.0606546, 0.722866, -0.0979477, 0.821561, 0.0931258, -0.972808, 0.0318151, -0.867033,
    -0.387228, 0.280995, -0.218189, -0.539178, -0.427359, -0.602075, 0.311971, 0.277974,
    0.773159, 0.592493, -0.0331884, -0.630854, -0.269947, 0.339132, 0.581079, 0.209461,
    -0.317433, -0.284993, 0.181323, 0.341634, 0.804959, -0.229572, -0.758907, -0.336721,
    0.605463, -0.991272, -0.0188754, -0.300191, 0.368307, -0.176135, -0.3832, -0.749569,
    0.62356, -0.573938, 0.278309, -0.971313, 0.839994, -0.830686, 0.439078, 0.66128,
    0.694514, 0.0565042, 0.54342, -0.438804, -0.0228428, -0.687068, 0.857267, 0.301991,
    -0.494255, -0.941039, 0.775509, 0.410575, -0.362081, -0.671534, -0.348379, 0.932433,
    0.886442, 0.868681, -0.225666, -0.062211, -0.0976425, -0.641444, -0.848112, 0.724697,
    0.473503, 0.998749, 0.174701, 0.559625, -0.029099, -0.337392, -0.958129, -0.659785,
    0.236042, -0.246937, 0.659449, -0.027512, 0.821897, -0.226215, 0.0181735, 0.500481,
    -0.420127, -0.427878, 0.566186,
])


def povray_random_draws(seed: int) -> Iterator[int]:
    """POV-Ray's linear congruential generator: endless 15-bit draws.

    Parameters
    ----------
    seed : int
        The generator's starting state (an ``int`` in POV-Ray).

    Yields
    ------
    int
        ``(r >> 16) & 0x7FFF`` after each step ``r <- r*1812433253 + 12345``.
    """
    state = seed & 0xFFFFFFFF
    while True:
        state = (state * 1812433253 + 12345) & 0xFFFFFFFF
        yield (state >> 16) & 0x7FFF


@cache
def hash_table() -> np.ndarray:
    """POV-Ray's 8192-entry lattice hash (a shuffled 0..4095, written twice)."""
    table = list(range(4096))
    for i, draw in zip(range(4095, -1, -1), povray_random_draws(0)):
        j = draw % 4096
        table[i], table[j] = table[j], table[i]
    table = np.array(table + table, dtype=np.int64)
    table.setflags(write=False)
    return table


@cache
def _lattice_rows() -> np.ndarray:
    """Row ``h`` of this (256, 12) table holds the four lattice numbers for each
    of the three components (value halved, then x, y, z gradient) that POV-Ray
    reads from ``RTable`` at hash ``h``."""
    values = _LATTICE_VALUES
    rows = np.empty((256, 12))
    for component in range(3):
        start = np.arange(256) + 4 * component
        rows[:, 4 * component] = values[start] * 0.5
        rows[:, 4 * component + 1:4 * component + 4] = values[start[:, None] + np.arange(1, 4)]
    rows.setflags(write=False)
    return rows


@cache
def _solid_noise_tables() -> tuple[np.ndarray, np.ndarray]:
    """Generator 3's permutation (4098,) and unit gradients (4098, 3)."""
    bits = povray_random_draws(1)
    gradients = []
    while len(gradients) < _SOLID_ENTRIES:
        v = [((next(bits) % (2 * _SOLID_ENTRIES)) - _SOLID_ENTRIES) / _SOLID_ENTRIES
             for _ in range(3)]
        s = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
        if 1.0e-5 <= s <= 1.0:
            scale = 1.0 / np.sqrt(s)
            gradients.append([c * scale for c in v])
    gradients = gradients + [[0.0, 0.0, 0.0]] * (_SOLID_ENTRIES + 2)
    # entry 2048 takes part in the shuffle with its initial (static) value 0
    permutation = list(range(_SOLID_ENTRIES)) + [0] * (_SOLID_ENTRIES + 2)
    for i in range(_SOLID_ENTRIES, 0, -2):
        j = next(bits) % _SOLID_ENTRIES
        permutation[i], permutation[j] = permutation[j], permutation[i]
    for i in range(_SOLID_ENTRIES + 2):  # in order: entry 2048 is overwritten first
        permutation[_SOLID_ENTRIES + i] = permutation[i]
        gradients[_SOLID_ENTRIES + i] = gradients[i]
    permutation, gradients = np.array(permutation, dtype=np.int64), np.array(gradients)
    permutation.setflags(write=False)
    gradients.setflags(write=False)
    return permutation, gradients


def as_points(points) -> np.ndarray:
    """``points`` as a C-contiguous (n, 3) float64 array, as the kernels take them."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"points must be an (n, 3) array, not {points.shape}")
    return points


def tables() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The kernels' tables: hashes, lattice rows, generator 3's permutation and gradients."""
    return (hash_table(), _lattice_rows(), *_solid_noise_tables())


def kernels():
    """The compiled loops, imported (and, on a machine's first use, compiled) here
    so that a scene without patterns never loads numba."""
    from renderer.patterns import _noise_kernels
    return _noise_kernels


def checked_generator(generator) -> int:
    """``generator`` as an int, if it is one of POV-Ray's noise generators 1, 2, 3."""
    if generator not in (1, 2, 3):
        raise ValueError(f"noise_generator must be 1, 2 or 3, not {generator!r}")
    return int(generator)


def noise(points: np.ndarray, generator: int = 2) -> np.ndarray:
    """POV-Ray's scalar solid noise at each point, in [0, 1].

    Parameters
    ----------
    points : (n, 3) float64 array
    generator : {1, 2, 3}
        ``noise_generator``: 1 the original (sum + 0.5, clipped: flat patches
        where it leaves [0, 1]), 2 the range-corrected one (POV-Ray's default),
        3 Perlin's improved gradient noise.

    Returns
    -------
    (n,) float64 array
    """
    points = as_points(points)
    out = np.empty(len(points))
    kernels().noise_points(points, checked_generator(generator), *tables(), out)
    return out


def dnoise(points: np.ndarray) -> np.ndarray:
    """POV-Ray's vector noise (DNoise) at each point: (n, 3), each component
    roughly in [-1, 1]; the same for every noise generator."""
    return dturbulence(points, octaves=1)


def single(value: float) -> float:
    """``value`` rounded to a C ``float``, as POV-Ray stores most pattern
    parameters (omega, lambda, agate_turb, frequency, phase; not turbulence)."""
    return float(np.float32(value))


def _octave_ratios(omega: float, lambda_: float) -> tuple[float, float]:
    """Omega and lambda as POV-Ray uses them: stored as single floats."""
    return single(omega), single(lambda_)


def turbulence(points: np.ndarray, octaves: int = 6, omega: float = 0.5, lambda_: float = 2.0,
               generator: int = 2) -> np.ndarray:
    """POV-Ray's scalar turbulence (Turbulence): a sum of ``octaves`` noises.

    Octave 1 is ``noise(p)``; octave k adds ``omega**(k-1) * noise(lambda_**(k-1) p)``.
    With generators 2 and 3 each noise enters as ``2 noise - 0.5``, the first one
    clipped to [0, 1] and the others not (as POV-Ray does).

    Parameters
    ----------
    points : (n, 3) float64 array
    octaves : int
        At least 1 (POV-Ray's parser keeps it in 1..10).
    omega, lambda_ : float
        Amplitude and frequency ratios of successive octaves.
    generator : {1, 2, 3}

    Returns
    -------
    (n,) float64 array
    """
    points = as_points(points)
    out = np.empty(len(points))
    kernels().turbulence_points(points, int(octaves), *_octave_ratios(omega, lambda_),
                                 checked_generator(generator), *tables(), out)
    return out


def dturbulence(points: np.ndarray, octaves: int = 6, omega: float = 0.5,
                lambda_: float = 2.0) -> np.ndarray:
    """POV-Ray's vector turbulence (DTurbulence): ``dnoise(p)`` plus
    ``omega**(k-1) * dnoise(lambda_**(k-1) p)`` for octaves k = 2..octaves; (n, 3)."""
    points = as_points(points)
    out = np.empty((len(points), 3))
    kernels().dturbulence_points(points, int(octaves), *_octave_ratios(omega, lambda_),
                                  *tables()[:2], out)
    return out


def turbulence_warp(points: np.ndarray, amount, octaves: int = 6, omega: float = 0.5,
                    lambda_: float = 2.0) -> np.ndarray:
    """The points moved by ``turbulence amount`` (a turbulence warp, or a pattern's
    classic turbulence): ``p + dturbulence(p) * amount`` per axis.

    Parameters
    ----------
    points : (n, 3) float64 array
    amount : float or 3-vector
        POV-Ray's ``turbulence`` value (a float means the same on each axis).

    Returns
    -------
    (n, 3) float64 array
    """
    points = np.asarray(points, dtype=np.float64)
    return points + dturbulence(points, octaves, omega, lambda_) * np.broadcast_to(
        np.asarray(amount, dtype=np.float64), (3,))


def hash3d(ix: np.ndarray, iy: np.ndarray, iz: np.ndarray) -> np.ndarray:
    """POV-Ray's Hash3d of integer cells (each coordinate taken mod 4096): 0..4095."""
    hashes = hash_table()
    return hashes[hashes[hashes[ix & 0xFFF] ^ (iy & 0xFFF)] ^ (iz & 0xFFF)]


@cache
def pattern_randoms() -> np.ndarray:
    """The start of POV-Ray's PatternRands table, which cells and crackle index
    by a cell's hash (0..4095, plus 2): 4098 draws of boost's ``mt19937`` (default
    seed 5489) as ``uniform_real(0, 1)``, i.e. each 32-bit output / 2**32."""
    seeded = np.random.RandomState(5489).get_state(legacy=False)  # mt19937's own seeding
    twister = np.random.MT19937()
    twister.state = {"bit_generator": "MT19937", "state": seeded["state"]}
    values = twister.random_raw(4098).astype(np.float64) / 4294967296.0
    values.setflags(write=False)
    return values
