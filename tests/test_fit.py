"""solver.fit: the interface of docs/solver.md and the behaviour of each method."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import ddrc.pipeline
import ddrlang
from fit_cases import build, colour, ramp, spheres_case
from solver import FitStatus, WrittenPrecision, fit
from renderer import render
from solver.colorimetry import delta_E_2000
from solver.devices import get

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

METHODS = [dict(method="ddr"), dict(method="paper", target="moving"),
           dict(method="paper", target="fixed"), dict(method="penalty")]
METHOD_IDS = ["ddr", "paper-moving", "paper-fixed", "penalty"]


@pytest.fixture(scope="module")
def srgb():
    return get("srgb")


@pytest.fixture(scope="module")
def printer():
    return get("printer")


@pytest.fixture(scope="module")
def spheres():
    return spheres_case(48, 36)


def finite_everywhere(result) -> bool:
    numbers = [result.values.ravel()] + [np.asarray(v) for v in result.colors.values()]
    for record in result.history:
        numbers.append(np.array([record.seconds, record.max_de, record.mean_de, record.fraction_out,
                                 record.picture_change_mean, record.picture_change_p95, record.step]))
    text = result.message.lower()
    return all(np.isfinite(n).all() for n in numbers) and "nan" not in text and " inf" not in text


@pytest.mark.parametrize("options", METHODS, ids=METHOD_IDS)
def test_every_method_returns_a_complete_result(spheres, srgb, options):
    expressions, scene = spheres
    result = fit(expressions, srgb, max_iter=30, **options)
    assert result.status in set(FitStatus)
    assert result.values.shape == expressions.values.shape
    assert set(result.colors) == {"Lamp", "Red", "Green", "Floor"}
    assert result.history[0].iteration == 0 and result.history[0].step == 0
    assert [r.iteration for r in result.history] == list(range(result.iterations + 1))
    assert all(a.seconds <= b.seconds for a, b in zip(result.history, result.history[1:]))
    assert result.initial.max_de == pytest.approx(result.history[0].max_de)
    assert result.final.max_de == pytest.approx(result.history[-1].max_de)
    assert finite_everywhere(result)


@pytest.mark.parametrize("device_name", ["srgb", "printer"])
def test_default_method_converges_within_tolerance(spheres, device_name):
    expressions, scene = spheres
    device = get(device_name)
    result = fit(expressions, device)
    assert result.status == FitStatus.CONVERGED, result.message
    x = device.to_device(expressions.evaluate_flat(result.values))
    assert device.delta_e(x).max() <= 0.5
    assert result.iterations <= 15


@pytest.mark.parametrize("device_name", ["srgb", "printer"])
def test_default_method_ends_with_no_more_gamut_error_than_the_paper(spheres, device_name):
    expressions, scene = spheres
    device = get(device_name)
    ours = fit(expressions, device)
    paper = fit(expressions, device, method="paper", max_iter=50)
    # ddr lands on the gamut boundary: a residual of 1e-6 ΔE00 is far below measurement
    assert ours.final.max_de <= paper.final.max_de + 1e-6


def test_paper_moving_target_keeps_in_gamut_pixels_in_its_least_squares(spheres, srgb):
    """One paper step is pinv(J) dP with dP = 0 on in-gamut rows: compare with dense lstsq."""
    expressions, scene = spheres
    result = fit(expressions, srgb, method="paper", max_iter=1)
    from solver.problem import Problem

    problem = Problem.build(expressions, srgb)
    x = problem.x0
    dx = srgb.project(x) - x
    G = problem.monomial_derivatives(problem.z0)
    J = np.stack([problem.jvp(G, np.eye(len(problem.z0) * 3)[j].reshape(-1, 3)).ravel()
                  for j in range(len(problem.z0) * 3)], axis=1)
    dz = np.linalg.lstsq(J, dx.ravel(), rcond=None)[0].reshape(-1, 3)
    expected = problem.clip(problem.z0 + dz)
    assert np.allclose(result.values[problem.columns], expected, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("target", ["moving", "fixed"])
def test_the_papers_slack_bounds_change_no_bit_of_its_answer(spheres, printer, monkeypatch, target):
    """The paper tests again only the pixels its slack bound does not keep inside:
    the same iterates, to the last bit, as testing every pixel every iteration."""
    from solver.report import GamutState

    expressions, scene = spheres
    bounded = fit(expressions, printer, method="paper", target=target, max_iter=40)
    of = GamutState.of.__func__
    monkeypatch.setattr(GamutState, "of", classmethod(
        lambda cls, device, x, gamut=None, previous=None, exact_above=-np.inf:
        of(cls, device, x, gamut)))
    every = fit(expressions, printer, method="paper", target=target, max_iter=40)
    assert bounded.iterations == every.iterations > 1
    assert np.array_equal(bounded.values, every.values)
    assert [r.max_de for r in bounded.history] == [r.max_de for r in every.history]


@pytest.mark.parametrize("options", METHODS, ids=METHOD_IDS)
def test_bounds_are_respected_exactly(spheres, printer, options):
    expressions, scene = spheres
    result = fit(expressions, printer, max_iter=20, **options)
    for name, value in result.colors.items():
        lower, upper = scene.colors[name].bounds()
        assert np.all(value >= lower) and np.all(value <= upper), name


def test_locked_and_constant_colours_never_move(printer):
    n = 48 * 36
    pixels = np.arange(n)
    colours = [colour("Lamp", 1.4, "light"), colour("Logo", (0.9, 0.05, 0.05), locked=True),
               colour("Wall", (0.2, 0.6, 0.9)), colour("amb", 1.0, "ambient_light", declared=False)]
    regions = [(pixels[: n // 2], [(("Lamp", "Logo"), ramp(n // 2, 0.2, 0.9)), (("amb", "Logo"), 0.1)]),
               (pixels[n // 2:], [(("Lamp", "Wall"), ramp(n - n // 2, 0.2, 0.9))])]
    expressions, scene = build(colours, regions, 48, 36)
    result = fit(expressions, printer)
    assert set(result.colors) == {"Lamp", "Wall"}
    for s, symbol in enumerate(expressions.symbols):
        if not symbol.variable:
            assert np.array_equal(result.values[s], expressions.values[s])


@pytest.mark.parametrize("heavy, ratio", [("Lamp", 0.5), ("Skin", 0.8)])
def test_a_heavier_weight_moves_a_colour_less(printer, heavy, ratio):
    # The orange skin is too saturated for the printer.  A heavy lamp leaves the
    # change to the skin; a heavy skin can hand only part of it to the lamp,
    # whose chromaticity change costs far more than weight 100 (HUE_COST).
    def case(weight):
        n = 40 * 30
        pixels = np.arange(n)
        weights = {name: weight if name == heavy else 1.0 for name in ("Lamp", "Skin")}
        colours = [colour("Lamp", 1.3, "light", weight=weights["Lamp"]),
                   colour("Skin", (0.95, 0.3, 0.1), weight=weights["Skin"])]
        return build(colours, [(pixels, [(("Lamp", "Skin"), ramp(n, 0.3, 0.9))])], 40, 30)

    moves = []
    for weight in (1.0, 100.0):
        expressions, scene = case(weight)
        result = fit(expressions, printer)
        assert result.status == FitStatus.CONVERGED
        moves.append(np.abs(result.colors[heavy] - scene.colors[heavy].value).sum())
    assert moves[1] < ratio * moves[0]


def light_hue_drift_degrees(scene, result, name: str) -> float:
    """The angle between a light's original and new rgb: 0 for a pure dimming."""
    before, after = scene.colors[name].value, result.colors[name]
    cosine = before @ after / (np.linalg.norm(before) * np.linalg.norm(after))
    return float(np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0))))


@pytest.fixture(scope="module")
def highlight():
    scene = ddrlang.load(EXAMPLES / "highlight.pov", width=80, height=60)
    return scene, render(scene)


@pytest.mark.parametrize("device_name", ["srgb", "printer"])
def test_a_dimmed_light_keeps_its_chromaticity(highlight, device_name):
    # Pixels are Key * Ball, Key * Floor, ...: a cyan key light with warmer
    # reflectances looks almost like a dimmed warm one.  The colour term breaks
    # that tie in favour of the light's hue; a Euclidean term (hue_cost=1) does not.
    scene, expressions = highlight
    device = get(device_name)
    ours = fit(expressions, device)
    euclidean = fit(expressions, device, hue_cost=1.0)
    assert ours.status == euclidean.status == FitStatus.CONVERGED
    assert np.all(ours.colors["Key"] < 0.5 * scene.colors["Key"].value)  # dimmed
    for name in ("Key", "Fill"):
        assert light_hue_drift_degrees(scene, ours, name) < 1.0
    assert light_hue_drift_degrees(scene, euclidean, "Key") > 4.0


def test_written_precision_is_applied_and_verified(spheres, srgb):
    expressions, scene = spheres
    precision = WrittenPrecision(digits=2)
    result = fit(expressions, srgb, precision=precision)
    assert np.array_equal(result.values, precision.round(result.values, expressions.symbols))
    assert any(not np.array_equal(result.values[s], expressions.values[s])
               for s, symbol in enumerate(expressions.symbols) if symbol.variable)
    x = srgb.to_device(expressions.evaluate_flat(result.values))
    assert result.final.max_de == pytest.approx(srgb.delta_e(x).max(), abs=1e-12)
    assert (result.status == FitStatus.CONVERGED) == (result.final.max_de <= 0.5)


def test_callback_sees_every_iteration(spheres, srgb):
    expressions, scene = spheres
    seen = []
    result = fit(expressions, srgb, callback=seen.append)
    assert [r.iteration for r in seen] == [r.iteration for r in result.history]


def test_picture_change_is_measured_only_when_read(spheres, printer, monkeypatch):
    """A run that never reads the picture change (the ddrc command without --report)
    never pays for CIELAB of its pictures."""
    from solver.report import PictureChange

    measured = []
    measure = PictureChange.__call__
    monkeypatch.setattr(PictureChange, "__call__",
                        lambda self, sampled: measured.append(1) or measure(self, sampled))
    expressions, scene = spheres
    result = fit(expressions, printer)
    assert result.iterations >= 2 and not measured
    changes = [r.picture_change_mean for r in result.history]
    assert len(measured) == len(result.history) - 1  # the scene's own picture is not measured
    assert changes[0] == 0.0 and all(c > 0 for c in changes[1:])
    [r.picture_change_p95 for r in result.history]  # read again: each was measured once
    assert len(measured) == len(result.history) - 1


def test_a_callback_sees_the_picture_change_the_history_keeps(spheres, printer):
    expressions, scene = spheres
    seen = []
    watched = fit(expressions, printer, callback=lambda r: seen.append(r.picture_change))
    unwatched = fit(expressions, printer)
    assert watched.iterations == unwatched.iterations >= 2
    assert [r.picture_change for r in watched.history] == [r.picture_change for r in unwatched.history]
    # the last record is measured again on every pixel after the fit
    assert seen[:-1] == [r.picture_change for r in watched.history[:-1]]


def test_results_are_deterministic_and_stable_under_tiny_perturbations(spheres, printer):
    from ddrlang.rewrite import written_value

    expressions, scene = spheres
    first = fit(expressions, printer)
    again = fit(expressions, printer)
    assert np.array_equal(first.values, again.values)
    perturbed = expressions.coefficients.copy()
    perturbed.data = perturbed.data * (1 + 1e-12)
    expressions_2 = dataclasses.replace(expressions, coefficients=perturbed)
    second = fit(expressions_2, printer)
    for name in first.colors:
        symbol = scene.colors[name]
        assert np.array_equal(written_value(symbol, first.colors[name]),
                              written_value(symbol, second.colors[name])), name


def test_unknown_method_or_target_is_an_error(spheres, srgb):
    expressions, scene = spheres
    with pytest.raises(ValueError, match="unknown method"):
        fit(expressions, srgb, method="newton")
    with pytest.raises(ValueError, match="unknown target"):
        fit(expressions, srgb, method="paper", target="sliding")


def test_stalled_message_names_pixels_and_colours(spheres, printer):
    expressions, scene = spheres
    result = fit(expressions, printer, method="paper", target="fixed", max_iter=3)
    assert result.status == FitStatus.STALLED
    assert "pixels" in result.message and "worst ΔE00" in result.message
    assert "Lamp" in result.message


SCENE = """
#version 3.7;
global_settings { assumed_gamma 1.0 }
#declare Lamp  = rgb <1.3, 1.25, 1.2>;
#declare Red   = rgb <0.95, 0.02, 0.02>;
#declare Floor = rgb 0.5;
camera { location <0, 1.5, -5>  look_at <0, 0.7, 0>  angle 40 }
light_source { <3, 9, -7> color Lamp }
background { color rgb 0.05 }
sphere { <0, 0.9, 0>, 0.9  pigment { color Red } finish { ambient 0.1 diffuse 0.65 phong 0.5 } }
plane  { y, 0  pigment { color Floor } finish { reflection 0.2 } }
"""


@pytest.mark.parametrize("device_name", ["srgb", "printer"])
def test_a_rendered_scene_fits_and_its_rewrite_verifies(device_name):
    import ddrlang
    from renderer import render

    device = get(device_name)
    scene = ddrlang.parse(SCENE, width=64, height=48)
    expressions = render(scene)
    result = fit(expressions, device, precision=ddrc.pipeline.written_precision())
    assert result.status == FitStatus.CONVERGED, result.message
    text = ddrlang.rewrite(SCENE, scene, result.colors)
    again = ddrlang.parse(text, width=64, height=48)
    pixels = device.to_device(render(again).evaluate_flat(), again.working_space)
    assert device.delta_e(pixels).max() <= 0.5


def test_solver_benchmark_prints_its_table_and_writes_its_plot(tmp_path, monkeypatch, capsys):
    from bench import bench_solver

    monkeypatch.setattr(bench_solver, "RESULTS", tmp_path)
    bench_solver.main(["--size", "40x30", "--repeat", "1", "--scenes", "saturated",
                       "--devices", "printer", "--methods", "paper-moving,ddr"])
    out = capsys.readouterr().out
    assert "| saturated | printer | ddr | converged |" in out
    assert "| saturated | printer | paper-moving |" in out
    assert (tmp_path / "solver_error_vs_time.png").stat().st_size > 0


def test_a_start_inside_the_gamut_is_returned_as_it_is():
    expressions, scene = spheres_case(24, 18)
    device = get("srgb")
    fitted = fit(expressions, device)
    again = fit(expressions, device, start=fitted.colors)
    assert again.status == FitStatus.CONVERGED and again.iterations == 0
    for name, rgb in fitted.colors.items():
        assert np.array_equal(again.colors[name], rgb)


def test_fitting_from_another_start_measures_change_from_the_scene():
    expressions, scene = spheres_case(24, 18)
    device = get("srgb")
    fitted = fit(expressions, device)
    name = next(iter(fitted.colors))
    original = next(symbol.value for symbol in scene.symbols if symbol.name == name)
    start = {name: (fitted.colors[name] + original) / 2}
    restarted = fit(expressions, device, start=start)
    assert restarted.status == FitStatus.CONVERGED
    assert restarted.history[0].picture_change_mean > 0.0  # the start is not the scene's picture


@pytest.mark.parametrize("start, words", [
    ({"NoSuchColour": [0.5, 0.5, 0.5]}, "not a colour variable"),
    ({"Red": [0.5, 0.5]}, "must be 3 finite numbers"),
    ({"Red": [0.5, float("nan"), 0.5]}, "must be 3 finite numbers"),
])
def test_a_bad_start_is_refused_by_name(start, words):
    expressions, scene = spheres_case(24, 18)
    with pytest.raises(ValueError, match=words):
        fit(expressions, get("srgb"), start=start)


@pytest.mark.parametrize("size", [1.0, 7.0, 1e300, 1e-300])
def test_equal_change_weights_of_any_size_are_the_default(spheres, printer, size):
    """Weights are relative: only how they differ between pixels counts."""
    expressions, scene = spheres
    equal = np.full(expressions.width * expressions.height, size)
    weighted = fit(expressions, printer, change_weights=equal)
    assert np.array_equal(weighted.values, fit(expressions, printer).values)


def test_change_weights_keep_a_weighted_region_closer_to_its_original(spheres, printer):
    """Weighing the floor's pixels 100x moves the floor less and the rest more."""
    expressions, scene = spheres
    n = expressions.width * expressions.height
    floor = np.arange(n) >= 2 * n // 3
    original = printer.to_lab(printer.to_device(expressions.evaluate_flat(), scene.working_space))

    def change(result):
        lab = printer.to_lab(printer.to_device(expressions.evaluate_flat(result.values), scene.working_space))
        de = delta_E_2000(lab, original)
        return de[floor].mean(), de[~floor].mean()

    plain = fit(expressions, printer)
    weighted = fit(expressions, printer, change_weights=np.where(floor, 100.0, 1.0))
    assert plain.success and weighted.success
    (plain_floor, plain_rest), (floor_change, rest_change) = change(plain), change(weighted)
    assert floor_change < 0.8 * plain_floor and rest_change > plain_rest


@pytest.mark.parametrize("bad", [lambda n: np.ones(n - 1), lambda n: np.full(n, -1.0),
                                 lambda n: np.full(n, np.nan), lambda n: np.zeros(n)],
                         ids=["too-few", "negative", "nan", "all-zero"])
def test_bad_change_weights_are_refused(spheres, srgb, bad):
    expressions, scene = spheres
    n = expressions.width * expressions.height
    with pytest.raises(ValueError, match=f"change_weights must be {n} finite non-negative "
                                         "numbers, one per pixel, not all zero"):
        fit(expressions, srgb, change_weights=bad(n))


def picture_change(expressions, scene, device, result) -> tuple[float, float]:
    """(mean, p95) CIEDE2000 of ``result``'s picture from the original."""
    def lab(values):
        return device.to_lab(device.to_device(expressions.evaluate_flat(values), scene.working_space))

    de = delta_E_2000(lab(result.values), lab(None))
    return float(de.mean()), float(np.percentile(de, 95))


@pytest.mark.parametrize("device_name", ["srgb", "printer"])
def test_an_allowance_keeps_pixels_within_it_and_moves_the_picture_less(spheres, device_name):
    """allowance=0.8: pixels may stay up to 0.8 x tolerance outside, so the picture
    need not move as far as it must to fit wholly inside."""
    expressions, scene = spheres
    device = get(device_name)
    inside = fit(expressions, device)
    allowed = fit(expressions, device, allowance=0.8)
    assert inside.success and allowed.success
    assert inside.final.max_de < 0.05 and 0.2 < allowed.final.max_de <= 0.45
    change_inside, change_allowed = (picture_change(expressions, scene, device, r)
                                     for r in (inside, allowed))
    assert change_allowed[0] < change_inside[0] and change_allowed[1] < change_inside[1]


@pytest.mark.parametrize("allowance", [-0.1, 0.9, 1.5, float("nan")])
def test_an_allowance_outside_zero_to_stop_is_refused(spheres, srgb, allowance):
    expressions, scene = spheres
    with pytest.raises(ValueError, match="allowance must be at least 0 and below stop"):
        fit(expressions, srgb, allowance=allowance)


def mean_power_of_change(expressions, scene, device, result, power):
    def lab(values):
        return device.to_lab(device.to_device(expressions.evaluate_flat(values), scene.working_space))

    return float(np.mean(delta_E_2000(lab(result.values), lab(None)) ** power))


@pytest.mark.parametrize("device_name", ["srgb", "printer"])
def test_reweighted_rounds_lower_the_mean_of_the_true_change_to_their_power(spheres, device_name):
    """change_power=1.5: the rounds minimise the mean of the true ΔE00^1.5, so they
    end below the one fit of the quadratic model's mean square, in gamut."""
    expressions, scene = spheres
    device = get(device_name)
    square, least = (fit(expressions, device, **options)
                     for options in ({}, {"change_power": 1.5}))
    assert least.success and least.final.max_de <= 0.5 * 0.9
    assert least.iterations > square.iterations  # the rounds iterate on
    assert (mean_power_of_change(expressions, scene, device, least, 1.5)
            < mean_power_of_change(expressions, scene, device, square, 1.5))
    assert finite_everywhere(least)


def test_reweighted_rounds_stay_within_the_iteration_limit(spheres, srgb):
    expressions, scene = spheres
    first = fit(expressions, srgb)
    capped = fit(expressions, srgb, change_power=1.5, max_iter=first.iterations)
    assert capped.success and capped.iterations == first.iterations


@pytest.mark.parametrize("options", [dict(change_power=0.5), dict(change_power=2.5),
                                     dict(change_power=float("nan")), dict(floor=0.0)])
def test_a_change_power_outside_one_to_two_is_refused(spheres, srgb, options):
    expressions, scene = spheres
    with pytest.raises(ValueError, match="change_power must be within"):
        fit(expressions, srgb, **options)


def test_a_long_fits_history_keeps_its_variables_not_its_pictures():
    """Each record measures its picture change from its variables when asked, so a
    fit of hundreds of iterations holds V x 3 numbers a record, not a picture sample."""
    import tracemalloc

    scene = ddrlang.load(EXAMPLES / "brand.pov", width=64, height=48)
    expressions = render(scene, 64, 48)
    printer = get("printer")
    fit(expressions, printer, method="paper", max_iter=2)  # imports, caches
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        result = fit(expressions, printer, method="paper", max_iter=200)
        held = tracemalloc.get_traced_memory()[0] - before
    finally:
        tracemalloc.stop()
    assert result.iterations == 200
    assert held < 2**20
    mean, _ = picture_change(expressions, scene, printer, result)
    assert result.history[-1].picture_change_mean == pytest.approx(mean, rel=1e-9)
