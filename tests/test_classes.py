"""Pixel classes (solver/classes.py): the fit runs on them, and they never change its promise."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import ddrlang
from fit_cases import build, colour, ramp, spheres_case
from renderer import render
from solver import FitStatus, classes, ddr, fit
from solver.classes import RESOLUTION, pixel_classes
from solver.devices import get
from solver.problem import Problem
from solver.report import INSIDE_TOL, GamutState

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture(scope="module")
def saturated():
    """The saturated example's problem at 320x240 on srgb."""
    path = EXAMPLES / "saturated.pov"
    scene = ddrlang.parse(path.read_text(encoding="utf-8"), filename=str(path))
    return Problem.build(render(scene, 320, 240), get("srgb"))


def contribution_scale(problem):
    return np.maximum(np.abs(problem.monomial_values(problem.values0)).max(axis=1), 1.0)


def repeated_case():
    """Two regions whose coefficient ramps repeat exactly, so exact classes merge them."""
    colours = [colour("Lamp", 1.4, "light"), colour("Red", [0.95, 0.05, 0.05]),
               colour("Floor", 0.6)]
    pixels = np.arange(64 * 48)
    regions = [(pixels[:1536], [(("Lamp", "Red"), np.tile(ramp(48, 0.2, 0.9), 32)),
                                (("Red",), 0.1)]),
               (pixels[1536:3000], [(("Lamp", "Floor"), np.repeat(ramp(61, 0.1, 0.8), 24)),
                                    (("Floor",), 0.1)])]
    return build(colours, regions)


def test_every_pixel_is_within_the_resolution_of_its_class(saturated):
    scale = contribution_scale(saturated)
    found = pixel_classes(saturated.A, scale)
    members = saturated.A.toarray() * scale
    representatives = found.A.toarray()[found.of_pixel] * scale
    assert np.abs(members - representatives).max() <= RESOLUTION


def test_classes_account_for_every_pixel_once(saturated):
    found = pixel_classes(saturated.A, contribution_scale(saturated))
    assert found.counts.sum() == saturated.pixel_count
    assert np.array_equal(np.bincount(found.of_pixel, minlength=len(found.counts)), found.counts)
    assert found.A.shape[0] < saturated.pixel_count / 4  # the point of them


def test_identical_rows_form_one_class_and_pixels_no_colour_reaches_another():
    expressions, scene = repeated_case()
    problem = Problem.build(expressions, get("srgb"))
    found = pixel_classes(problem.A, contribution_scale(problem), resolution=1e-12)
    assert len(found.counts) == 48 + 61 + 1  # the two ramps' values, and the black pixels
    assert found.counts[found.of_pixel[-1]] == 64 * 48 - 3000


def test_a_hash_collision_cannot_merge_different_rows(saturated, monkeypatch):
    scale = contribution_scale(saturated)
    honest = pixel_classes(saturated.A, scale)
    ones = lambda n: (np.ones(n, dtype=np.int64), np.zeros(n, dtype=np.int64))
    monkeypatch.setattr(classes, "_column_hashes", ones)  # hash = sum of codes
    colliding = pixel_classes(saturated.A, scale)
    # the same partition of the pixels (the classes may be numbered differently)
    pairs = np.unique(np.stack([honest.of_pixel, colliding.of_pixel]), axis=1)
    assert pairs.shape[1] == len(honest.counts) == len(colliding.counts)


def test_hashed_classes_are_the_exact_ones_with_empty_rows_anywhere():
    import scipy.sparse as sp

    rng = np.random.default_rng(2)
    rows = rng.integers(0, 6, size=400)  # six kinds of row, repeated
    kinds = sp.random(6, 5, density=0.5, random_state=3, format="csr")
    A = sp.csr_matrix(kinds[rows])
    A = sp.vstack([sp.csr_matrix((3, 5)), A[:200], sp.csr_matrix((2, 5)), A[200:],
                   sp.csr_matrix((4, 5))], format="csr")  # empty rows first, between and last
    scale = np.ones(5)
    hashed = pixel_classes(A, scale)
    exact = classes._exact_classes(A, np.rint(A.data / RESOLUTION).astype(np.int64), np.inf)
    pairs = np.unique(np.stack([hashed.of_pixel, exact.of_pixel]), axis=1)
    assert pairs.shape[1] == len(hashed.counts) == len(exact.counts)
    assert np.allclose(hashed.A.toarray()[hashed.of_pixel], A.toarray())


def test_a_problem_that_merges_too_little_keeps_its_pixels(saturated):
    assert saturated.merged(min_reduction=1e9) is saturated
    assert saturated.merged().pixel_count < saturated.pixel_count


def test_row_means_average_a_per_pixel_quantity_over_each_class(saturated):
    merged = saturated.merged()
    per_pixel = np.random.default_rng(0).random(saturated.pixel_count)
    means = merged.row_means(per_pixel)
    for row in (0, len(means) // 2, len(means) - 1):
        assert means[row] == pytest.approx(per_pixel[merged.of_pixel == row].mean(), rel=1e-12)
    assert np.array_equal(saturated.row_means(per_pixel), per_pixel)  # rows are pixels


@pytest.mark.parametrize("options", [dict(method="ddr"), dict(method="paper", target="moving"),
                                     dict(method="paper", target="fixed"),
                                     dict(method="penalty")],
                         ids=["ddr", "paper-moving", "paper-fixed", "penalty"])
def test_exact_classes_weighted_by_their_counts_fit_like_the_pixels(monkeypatch, options):
    expressions, scene = repeated_case()
    printer = get("printer")
    merged = Problem.merged
    monkeypatch.setattr(Problem, "merged", lambda self: merged(self, resolution=1e-12))
    on_classes = fit(expressions, printer, **options)
    monkeypatch.setattr(Problem, "merged", lambda self: self)
    on_pixels = fit(expressions, printer, **options)
    assert on_classes.iterations == on_pixels.iterations
    assert np.allclose(on_classes.values, on_pixels.values, rtol=1e-9, atol=1e-12)
    for a, b in zip(on_classes.history, on_pixels.history):
        assert a.mean_de == pytest.approx(b.mean_de, rel=1e-9, abs=1e-12)
        assert a.fraction_out == pytest.approx(b.fraction_out, rel=1e-9, abs=1e-12)
        assert a.picture_change_mean == pytest.approx(b.picture_change_mean, rel=1e-9, abs=1e-12)
        assert a.picture_change_p95 == pytest.approx(b.picture_change_p95, rel=1e-9, abs=1e-12)


def test_fit_finishes_on_every_pixel_when_its_classes_hide_one(monkeypatch):
    expressions, scene = spheres_case(48, 36)
    srgb = get("srgb")
    merged = Problem.merged
    monkeypatch.setattr(Problem, "merged", lambda self: merged(self, resolution=0.3))
    rows_seen = []
    solve = ddr.solve

    def spy(problem, *args, **kwargs):
        rows_seen.append(problem.pixel_count)
        return solve(problem, *args, **kwargs)

    monkeypatch.setattr(ddr, "solve", spy)
    result = fit(expressions, srgb)
    assert rows_seen[0] < rows_seen[-1] == 48 * 36  # classes first, then every pixel
    assert result.status == FitStatus.CONVERGED
    x = srgb.to_device(expressions.evaluate_flat(result.values))
    assert srgb.delta_e(x).max() <= 0.5
    assert [r.iteration for r in result.history] == list(range(len(result.history)))


def test_the_classes_state_spread_to_the_pixels_bounds_their_exact_state():
    path = EXAMPLES / "saturated.pov"
    scene = ddrlang.parse(path.read_text(encoding="utf-8"), filename=str(path))
    printer = get("printer")
    pixels = Problem.build(render(scene, 320, 240), printer)
    merged = pixels.merged()
    gamut = printer.halfspaces()
    z = 0.8 * pixels.z0  # some classes out of gamut, most inside
    spread = GamutState.of(printer, merged.pixels(z), gamut).expanded(merged.of_pixel)
    plain = GamutState.of(printer, pixels.pixels(z), gamut)
    bounded = GamutState.of(printer, pixels.pixels(z), gamut, previous=spread,
                            exact_above=INSIDE_TOL)
    assert len(plain.outside) > 0
    assert np.array_equal(bounded.outside, plain.outside)
    assert np.array_equal(bounded.de, plain.de)
    assert np.all(bounded.slack >= plain.slack - 1e-12)  # an upper bound where it is kept


def wall_with_one_bright_pixel(width: int, height: int, pixel: int, brightness: float):
    """A grey wall in gamut, one ``pixel`` of which is lit ``brightness`` times (out
    of gamut above 2)."""
    pixels = np.arange(width * height)
    wall = np.delete(pixels, pixel)
    colours = [colour("Lamp", 1.0, "light"), colour("Wall", 0.5)]
    regions = [(wall, [(("Lamp", "Wall"), ramp(len(wall), 0.2, 0.9))]),
               (np.array([pixel]), [(("Lamp", "Wall"), brightness)])]
    return build(colours, regions, width, height)


def test_a_start_in_gamut_is_judged_on_every_pixel_without_classes(monkeypatch):
    expressions, scene = wall_with_one_bright_pixel(200, 100, pixel=0, brightness=1.5)

    def refuse(self, *args, **kwargs):
        raise AssertionError("classes built for a picture in gamut")

    monkeypatch.setattr(Problem, "merged", refuse)
    result = fit(expressions, get("srgb"))
    assert result.status == FitStatus.CONVERGED and result.iterations == 0
    assert result.message == "already in gamut: nothing changed"


def test_a_pixel_out_between_the_sampled_ones_is_still_found_and_fitted():
    # 20,000 pixels: the sample that looks for work takes every fifth one
    expressions, scene = wall_with_one_bright_pixel(200, 100, pixel=12346, brightness=2.6)
    srgb = get("srgb")
    result = fit(expressions, srgb)
    assert result.initial.pixels_out == 1
    assert result.status == FitStatus.CONVERGED and result.iterations >= 1
    x = srgb.to_device(expressions.evaluate_flat(result.values))
    assert srgb.delta_e(x).max() <= 0.5


@pytest.mark.parametrize("device_name", ["srgb", "printer"])
def test_a_start_clearly_out_is_summarised_on_the_classes_to_within_their_resolution(
        device_name):
    path = EXAMPLES / "saturated.pov"
    scene = ddrlang.parse(path.read_text(encoding="utf-8"), filename=str(path))
    device = get(device_name)
    expressions = render(scene, 320, 240)
    result = fit(expressions, device)
    exact = device.delta_e(device.to_device(expressions.evaluate_flat(), scene.working_space))
    assert result.initial.max_de == pytest.approx(exact.max(), abs=0.05)
    assert result.initial.mean_de == pytest.approx(exact.mean(), abs=0.005)
    assert result.initial.pixels_out == pytest.approx((exact > 0.5).sum(), rel=0.02)
