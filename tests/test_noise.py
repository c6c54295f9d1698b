"""POV-Ray's noise and noise patterns (renderer.patterns) against POV-Ray 3.7 itself.

POV-Ray evaluates a pattern in a function (``function { pattern { ... } }``:
the pattern's warps, then the pattern, then frequency and wave), so one scene
declares a function per case below and prints its value at every test point
with ``#debug``; POV-Ray runs once for the whole table.  ``frequency 0
ramp_wave`` in each case leaves the pattern's own value (POV-Ray only folds a
negative one into [0, 1)); ripples and waves read the frequency inside, so they
keep a frequency and the test folds as POV-Ray does.  Every case must agree
with POV-Ray's printed value (12 decimals) within :data:`TOLERANCE`.

A few cases are also rendered (a plane seen through a grey colour map), for
what a function at parse time cannot show: ``number_of_waves``.
"""
from __future__ import annotations

import re
import subprocess
import sys
from functools import cache

import numpy as np
import pytest

from renderer.patterns import noisy
from renderer.patterns.noise import (dnoise, hash_table, noise, pattern_randoms,
                                     povray_random_draws, single, turbulence, turbulence_warp)
from renderer.povray import povray_executable

TOLERANCE = 1e-9


def _points() -> np.ndarray:
    """Points that reach every branch: random in [-6, 6], the integer lattice,
    half-integers, values a hair either side of 0 and of integers, and ~1e3."""
    rng = np.random.default_rng(21)
    groups = [
        rng.uniform(-6, 6, (160, 3)),
        rng.integers(-4, 5, (40, 3)).astype(float),
        rng.integers(-8, 8, (20, 3)) + 0.5,
        np.array([[1e-11, -1e-11, 0.0], [-1e-11, 2.0, -3.0], [-1.0, -2.0, -3.0],
                  [0.999999999, -0.999999999, 1.000000001], [-5e-7, 3e-7, -1.0000001]]),
        rng.uniform(-1200, 1200, (30, 3)),
    ]
    # written with 9 significant digits so that POV-Ray and Python read the same doubles
    return np.array([[float(f"{c:.9g}") for c in p] for p in np.concatenate(groups)])


POINTS = _points()


def _turbulence(amount, octaves=6, omega=0.5, lambda_=2.0):
    """The points moved by a turbulence warp (or classic turbulence)."""
    return lambda p: turbulence_warp(p, amount, octaves, omega, lambda_)


def _pattern(name, params=None, warp=None):
    """Our value of pattern ``name`` with ``params`` at points moved by ``warp``."""
    function = noisy.NOISY_PATTERNS[name]
    return lambda p: function(warp(p) if warp else p, params or {})


def _gradient(axis, warp):
    """POV-Ray's ``gradient`` along ``axis`` of warped points (shows one component
    of the vector turbulence)."""
    return lambda p: warp(p)[:, axis]


#: case id -> (the pattern as POV-Ray's text, ours at (n, 3) points)
CASES = {
    # the noise generators, bare and with octave sums (turbulence)
    **{f"bozo_generator_{g}": (f"bozo noise_generator {g}", _pattern("bozo", {"noise_generator": g}))
       for g in (1, 2, 3)},
    "spotted": ("spotted", _pattern("spotted")),
    "spotted_turbulence_generator_1": ("spotted turbulence 0.6 lambda 3.1 noise_generator 1",
                                       _pattern("spotted", {"noise_generator": 1},
                                                _turbulence(0.6, lambda_=3.1))),
    "bumps_generator_3": ("bumps noise_generator 3", _pattern("bumps", {"noise_generator": 3})),
    "bumps_turbulence": ("bumps turbulence <0.2, 0.5, 0.9> omega 0.35",
                         _pattern("bumps", warp=_turbulence([0.2, 0.5, 0.9], omega=0.35))),
    "dents_turbulence": ("dents turbulence 0.5 octaves 2", _pattern("dents", warp=_turbulence(0.5, 2))),
    "wrinkles_turbulence_generator_3": (
        "wrinkles turbulence 0.25 noise_generator 3",
        _pattern("wrinkles", {"noise_generator": 3}, _turbulence(0.25))),
    **{f"dents_generator_{g}": (f"dents noise_generator {g}", _pattern("dents", {"noise_generator": g}))
       for g in (1, 2, 3)},
    **{f"granite_generator_{g}": (f"granite noise_generator {g}",
                                  _pattern("granite", {"noise_generator": g})) for g in (1, 2, 3)},
    "granite_turbulence": ("granite turbulence 0.5", _pattern("granite", warp=_turbulence(0.5))),
    "granite_turbulence_octaves": (
        "granite turbulence <0.3, 0.7, 0.1> octaves 3 omega 0.7 lambda 2.5 noise_generator 1",
        _pattern("granite", {"noise_generator": 1}, _turbulence([0.3, 0.7, 0.1], 3, 0.7, 2.5))),
    **{f"wrinkles_generator_{g}": (f"wrinkles noise_generator {g}",
                                   _pattern("wrinkles", {"noise_generator": g})) for g in (1, 2, 3)},
    "bozo_turbulence_generator_3": (
        "bozo turbulence 1.5 octaves 8 omega 0.4 lambda 3 noise_generator 3",
        _pattern("bozo", {"noise_generator": 3}, _turbulence(1.5, 8, 0.4, 3.0))),
    # marble and wood use their classic turbulence inside, agate both inside and as a warp
    "marble": ("marble", _pattern("marble")),
    **{f"marble_turbulence_generator_{g}": (
        f"marble turbulence 0.8 noise_generator {g}",
        _pattern("marble", {"turbulence": 0.8, "noise_generator": g})) for g in (1, 2, 3)},
    "marble_octaves": ("marble turbulence <1.2, 0, 0> octaves 2 omega 0.8 lambda 1.7",
                       _pattern("marble", {"turbulence": [1.2, 0, 0], "octaves": 2, "omega": 0.8,
                                           "lambda": 1.7})),
    "marble_warp_then_turbulence": (
        "marble warp { turbulence 0.4 octaves 4 } turbulence 0.6",
        _pattern("marble", {"turbulence": 0.6}, _turbulence(0.4, 4))),
    "wood": ("wood", _pattern("wood")),
    "wood_turbulence": ("wood turbulence <0.05, 0.08, 0> octaves 4 lambda 2.2",
                        _pattern("wood", {"turbulence": [0.05, 0.08, 0.0], "octaves": 4,
                                          "lambda": 2.2})),
    "agate": ("agate", _pattern("agate")),
    "agate_turb": ("agate agate_turb 0.3 noise_generator 1",
                   _pattern("agate", {"agate_turb": 0.3, "noise_generator": 1})),
    "agate_turbulence": (
        "agate turbulence 0.2 octaves 5 omega 0.6 noise_generator 3",
        _pattern("agate", {"octaves": 5, "omega": 0.6, "noise_generator": 3},
                 _turbulence(0.2, 5, 0.6))),
    "leopard": ("leopard", _pattern("leopard")),
    "leopard_turbulence": ("leopard turbulence 0.3", _pattern("leopard", warp=_turbulence(0.3))),
    # the vector noise and turbulence, one component at a time, through gradient x, y, z
    "dnoise_x": ("gradient x warp { turbulence 0.3 octaves 1 }", _gradient(0, _turbulence(0.3, 1))),
    **{f"dturbulence_{'xyz'[a]}": (
        f"gradient {'xyz'[a]} warp {{ turbulence <0.2, 0.3, 0.25> octaves 7 omega 0.45 lambda 2.3 }}",
        _gradient(a, _turbulence([0.2, 0.3, 0.25], 7, 0.45, 2.3))) for a in range(3)},
    # the cell patterns
    "cells": ("cells", _pattern("cells")),
    "cells_turbulence": ("cells turbulence 0.4", _pattern("cells", warp=_turbulence(0.4))),
    "crackle": ("crackle", _pattern("crackle")),
    "crackle_form": ("crackle form <1, 0, 0>", _pattern("crackle", {"form": [1, 0, 0]})),
    "crackle_form_3": ("crackle form <0.4, 0.3, 0.6>", _pattern("crackle", {"form": [0.4, 0.3, 0.6]})),
    "crackle_metric_1": ("crackle metric 1 form <0.6, -0.3, 0.2>",
                         _pattern("crackle", {"metric": 1, "form": [0.6, -0.3, 0.2]})),
    "crackle_metric_3_offset": ("crackle metric 3 offset 0.25",
                                _pattern("crackle", {"metric": 3, "offset": 0.25})),
    "crackle_offset": ("crackle offset 0.5 form <1, 0, 0>",
                       _pattern("crackle", {"offset": 0.5, "form": [1, 0, 0]})),
    **{f"crackle_solid_generator_{g}": (f"crackle solid noise_generator {g}",
                                        _pattern("crackle", {"solid": True, "noise_generator": g}))
       for g in (1, 3)},
    "crackle_turbulence": ("crackle turbulence 0.3 octaves 3",
                           _pattern("crackle", warp=_turbulence(0.3, 3))),
}

#: Patterns that read the frequency and phase inside: case id -> (pattern, frequency,
#: phase, turbulence).  A function evaluated while the scene is parsed always sees
#: POV-Ray's default 10 waves (number_of_waves reaches renders only: RENDER_CASES below).
WAVE_CASES = {
    "ripples": ("ripples", 1.0, 0.0, 0.0),
    "ripples_frequency": ("ripples", 3.5, 0.2, 0.0),
    "ripples_turbulence": ("ripples", 1.0, 0.0, 0.4),
    "waves": ("waves", 1.0, 0.0, 0.0),
    "waves_frequency": ("waves", 2.0, 0.3, 0.0),
    "waves_turbulence": ("waves", 1.5, 0.0, 0.7),
}


def _scene_text(texts: tuple[str, ...]) -> str:
    lines = ["#version 3.7;", "global_settings { assumed_gamma 1 }",
             f"#declare P = array[{len(POINTS)}] {{"
             + ", ".join(f"<{p[0]:.17g}, {p[1]:.17g}, {p[2]:.17g}>" for p in POINTS) + "}"]
    for k, text in enumerate(texts):
        lines.append(f"#declare F{k} = function {{ pattern {{ {text} }} }}")
        lines.append(f'#for (I, 0, {len(POINTS) - 1}) #debug concat("NZ {k} ", '
                     f'str(F{k}(P[I].x, P[I].y, P[I].z), 0, 12), "\\n") #end')
    return "\n".join(lines) + "\n"


@cache
def povray_table(texts: tuple[str, ...]) -> np.ndarray:
    """POV-Ray's value of each pattern ``texts[k]`` at every point, (len(texts), points):
    one POV-Ray run for the whole table."""
    import tempfile
    from pathlib import Path
    with tempfile.TemporaryDirectory(prefix="ddrc-noise-") as tmp:
        scene = Path(tmp) / "noise.pov"
        scene.write_text(_scene_text(texts))
        run = subprocess.run([povray_executable(), f"+I{scene}", "-D", "-F", "+W1", "+H1",
                              "+O/dev/null"], capture_output=True, text=True, timeout=600, cwd=tmp)
    output = run.stdout + run.stderr
    found = re.findall(r"^NZ (\d+) (\S+)$", output, re.MULTILINE)
    assert len(found) == len(texts) * len(POINTS), output[-3000:]
    return np.array([float(v) for _, v in found]).reshape(len(texts), len(POINTS))


def povray_values() -> np.ndarray:
    """POV-Ray's values of :data:`CASES`, raw (``frequency 0 ramp_wave``)."""
    return povray_table(tuple(f"{text} frequency 0 ramp_wave" for text, _ in CASES.values()))


def povray_wave_values() -> np.ndarray:
    """POV-Ray's values of :data:`WAVE_CASES`, each at its frequency and phase."""
    return povray_table(tuple(f"{name} frequency {f} phase {phase} turbulence {amount} ramp_wave"
                              for name, f, phase, amount in WAVE_CASES.values()))


def _fold(values: np.ndarray) -> np.ndarray:
    """POV-Ray's folding of a negative pattern value into [0, 1)."""
    return np.where(values < 0.0, values - np.floor(values), values)


def _circular_error(ours: np.ndarray, theirs: np.ndarray) -> np.ndarray:
    """Error modulo 1 where a value was folded (gradient's fmod, a negative marble)."""
    error = np.abs(ours - theirs) % 1.0
    return np.minimum(error, 1.0 - error)


@pytest.mark.povray
@pytest.mark.parametrize("case", list(CASES))
def test_pattern_equals_povray(case):
    index = list(CASES).index(case)
    ours = CASES[case][1](POINTS)
    assert ours.shape == (len(POINTS),) and np.isfinite(ours).all()
    error = _circular_error(_fold(ours), povray_values()[index])
    worst = int(np.argmax(error))
    assert error[worst] <= TOLERANCE, (f"{case} at {POINTS[worst]}: ours {ours[worst]!r}, "
                                       f"povray {povray_values()[index][worst]!r}")


@pytest.mark.povray
@pytest.mark.parametrize("case", list(WAVE_CASES))
def test_wave_pattern_equals_povray(case):
    name, frequency, phase, amount = WAVE_CASES[case]
    value = noisy.NOISY_PATTERNS[name](turbulence_warp(POINTS, amount),
                                       {"frequency": frequency, "phase": phase})
    # POV-Ray's frequency step, with its single-precision frequency and phase
    ours = _fold(np.fmod(value * single(frequency) + single(phase), 1.00001))
    theirs = povray_wave_values()[list(WAVE_CASES).index(case)]
    error = _circular_error(ours, theirs)
    assert error.max() <= TOLERANCE, f"{case} at {POINTS[int(np.argmax(error))]}"
    assert theirs.std() > 0.01  # not flat


@pytest.mark.povray
def test_the_cases_are_not_flat():
    """Each case varies over the points (a constant would hide a wrong pattern)."""
    spread = povray_values().std(axis=1)
    flat = [case for case, s in zip(CASES, spread) if s < 0.01]
    assert not flat


def test_generators_tables():
    """The tables POV-Ray draws: a permutation of 0..4095, doubled; boost's mt19937
    output (the noise values themselves are checked against POV-Ray above)."""
    assert all(0 <= bits < 2 ** 15 for bits, _ in zip(povray_random_draws(7), range(1000)))
    table = hash_table()
    assert sorted(table[:4096]) == list(range(4096)) and (table[4096:] == table[:4096]).all()
    assert pattern_randoms()[0] == 3499211612 / 2 ** 32  # mt19937's first output


def test_values_stay_in_range_and_finite():
    points = np.random.default_rng(3).uniform(-1e4, 1e4, (20000, 3))
    for generator in (1, 2, 3):
        value = noise(points, generator)
        assert value.min() >= 0.0 and value.max() <= 1.0
        assert np.isfinite(turbulence(points, 10, 0.9, 3.0, generator)).all()
    assert np.isfinite(dnoise(points)).all()
    for name, pattern in noisy.NOISY_PATTERNS.items():
        assert np.isfinite(pattern(points[:2000], {})).all(), name


@pytest.mark.parametrize("generator", [0, 4, 2.5, "2"])
def test_an_unknown_generator_is_refused(generator):
    with pytest.raises(ValueError, match="noise_generator must be 1, 2 or 3"):
        noise(POINTS[:3], generator)
    with pytest.raises(ValueError, match="noise_generator must be 1, 2 or 3"):
        noisy.crackle(POINTS[:3], {"solid": True, "noise_generator": generator})


def test_points_must_be_n_by_3():
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        noise(np.zeros((4, 2)))


def test_threads_give_the_same_values():
    """The compiled loops release the GIL; tiles on threads get the same values."""
    from concurrent.futures import ThreadPoolExecutor
    points = np.random.default_rng(5).uniform(-50, 50, (40000, 3))
    whole = noisy.granite(turbulence_warp(points, 0.5), {})
    with ThreadPoolExecutor(4) as pool:
        tiles = list(pool.map(lambda p: noisy.granite(turbulence_warp(p, 0.5), {}),
                              np.array_split(points, 8)))
    assert np.array_equal(np.concatenate(tiles), whole)


def test_numba_is_loaded_only_when_noise_is_evaluated():
    """``import ddrc`` (and importing the pattern modules) stays fast: the compiled
    loops, and numba with them, load on the first noise evaluated."""
    code = ("import sys, ddrc, renderer, renderer.patterns.noise, renderer.patterns.noisy\n"
            "assert 'numba' not in sys.modules, 'numba imported'\n"
            "import numpy as np\n"
            "renderer.patterns.noise.noise(np.zeros((1, 3)))\n"
            "assert 'numba' in sys.modules\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]


# --- in a render --------------------------------------------------------------------------
#: Orthographic view of the plane z = 0, 8 x 6 units: pixel (row, column) sees the
#: point ((column + 0.5)/W - 0.5) * 8, (0.5 - (row + 0.5)/H) * 6, 0).
RENDER_WIDTH, RENDER_HEIGHT = 64, 48

#: case id -> (global settings, pattern text, ours at (n, 3) points times the frequency)
RENDER_CASES = {
    # number_of_waves reaches a render (a function at parse time always sees 10)
    "ripples_3_waves": ("number_of_waves 3", "ripples frequency 1.5",
                        lambda p: noisy.ripples(p, {"frequency": 1.5, "number_of_waves": 3}) * 1.5),
    "waves_5_waves": ("number_of_waves 5", "waves",
                      lambda p: noisy.waves(p, {"number_of_waves": 5})),
    "granite_turbulence": ("", "granite turbulence 0.4 scale 3",
                           lambda p: noisy.granite(turbulence_warp(p / 3, 0.4), {})),
    "crackle_solid": ("", "crackle solid scale 0.7",
                      lambda p: noisy.crackle(p / 0.7, {"solid": True})),
}


def _render_points() -> np.ndarray:
    columns = ((np.arange(RENDER_WIDTH) + 0.5) / RENDER_WIDTH - 0.5) * 8.0
    rows = (0.5 - (np.arange(RENDER_HEIGHT) + 0.5) / RENDER_HEIGHT) * 6.0
    x, y = np.meshgrid(columns, rows)
    return np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])


@pytest.mark.povray
@pytest.mark.parametrize("case", list(RENDER_CASES))
def test_pattern_in_a_render_equals_povray(case):
    """A plane lit by ambient 1 alone shows the pattern value through a grey ramp:
    POV-Ray's half-float pixels equal ours (ramp wave: fmod(frequency v, 1.00001))."""
    from renderer.povray import render_povray
    settings, text, ours = RENDER_CASES[case]
    scene = ("#version 3.7;\n"
             f"global_settings {{ assumed_gamma 1 ambient_light 1 {settings} }}\n"
             "camera { orthographic location <0, 0, -10> direction z up 6*y right 8*x }\n"
             f"plane {{ z, 0 pigment {{ {text} color_map {{ [0 rgb 0] [1 rgb 1] }} }}"
             " finish { ambient 1 diffuse 0 } }\n")
    theirs = render_povray(scene, RENDER_WIDTH, RENDER_HEIGHT).image[:, :, 0].ravel()
    expected = np.minimum(np.fmod(ours(_render_points()), 1.00001), 1.0)
    error = np.abs(expected - theirs)
    assert error.max() <= 2e-3 * expected.max() + 1e-4, f"worst at pixel {int(np.argmax(error))}"
    assert theirs.std() > 0.01


def test_bench_noise_times_every_case():
    """bench.bench_noise (the speed figures of docs/patterns.md) runs every case."""
    from bench import bench_noise
    first_use, rows = bench_noise.measure(np.random.default_rng(1).uniform(-5, 5, (300, 3)), 1)
    assert first_use > 0 and len(rows) == len(bench_noise.cases())
    assert all(float(wall) >= 0 and float(cpu) >= 0 for _, wall, cpu in rows)


def _povray_wave(values: np.ndarray, wave: str) -> np.ndarray:
    """POV-Ray's frequency step at frequency 1 (fmod by 1.00001, negatives folded)
    and the two waves the noise patterns default to."""
    values = _fold(np.fmod(values, 1.00001))
    if wave == "ramp":
        return values
    assert wave == "triangle"
    offset = values - np.floor(values)
    return np.where(offset >= 0.5, 2.0 * (1.0 - offset), 2.0 * offset)


@pytest.mark.povray
def test_default_waves_are_povrays():
    """Each pattern written bare (no frequency, no wave) gives POV-Ray's value when
    its raw value goes through DEFAULT_WAVE's wave: the table the renderer reads."""
    names = sorted(noisy.DEFAULT_WAVE)
    assert set(names) == set(noisy.NOISY_PATTERNS)
    table = povray_table(tuple(names))
    for name, theirs in zip(names, table):
        ours = _povray_wave(noisy.NOISY_PATTERNS[name](POINTS, {}), noisy.DEFAULT_WAVE[name])
        error = np.abs(ours - theirs)
        assert error.max() <= TOLERANCE, f"{name} at {POINTS[int(np.argmax(error))]}"
