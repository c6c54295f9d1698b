"""Smoke tests of the benchmark harness (bench/): one tiny case of each part runs
end to end and its figures mean what the docs say they mean."""
import math

import numpy as np
import pytest

from bench import alternatives, scaling
from bench.common import EXAMPLES, growth_exponent, timed


@pytest.mark.povray
def test_alternatives_one_tiny_case_judges_every_method(tmp_path):
    case = alternatives.run_case(EXAMPLES / "saturated.pov", "srgb", 48, 36, repeats=1, slow_repeats=1,
                                 fd_max_iter=2, max_iter=20, tolerance=0.5, with_fd=True)
    rows = {r["method"]: r for r in case["rows"]}
    assert list(rows) == ["projection", "clip colours", "paper (moving)", "paper (fixed)", "ddrc",
                          alternatives.LEAST, alternatives.FD]
    assert case["initial"]["max"] > 0.5  # the scene starts out of gamut
    assert rows["projection"]["max_de"] == pytest.approx(0.0, abs=1e-9)
    # A per-pixel edit is not a rendering; a rendering with other colours is.
    assert rows["projection"]["integrity_rms"] > 1e-4
    assert rows["clip colours"]["integrity_rms"] < 1e-5
    for row in rows.values():
        assert math.isfinite(row["seconds"]) and row["seconds"] > 0
    assert rows[alternatives.FD]["note"].endswith("calls")
    # ddrc's time beside finite differences: whole runs interleaved with theirs
    for ddrc in ("ddrc", alternatives.LEAST):
        assert len(rows[ddrc]["runs"]) == alternatives.DDRC_RUNS_BESIDE_FD[ddrc]
    lines = alternatives.verdicts([case])
    assert all(line.startswith(("PASS", "FAIL", "----")) for line in lines)
    assert sum(f"({alternatives.LEAST})" in line for line in lines) == 3  # judged like the default
    assert [p.name for p in alternatives.plot_cases([case], tmp_path)] == ["error_vs_time_saturated.png"]


def test_scaling_measures_every_stage_in_its_own_process():
    row = scaling.measure(scaling.generated_scene(5), 32, 24, "srgb", repeats=1, solve_repeats=1)
    assert row["render"]["columns"] >= 5  # every generated colour reaches a pixel
    for stage in scaling.STAGES:
        assert row[stage]["seconds"] > 0 and row[stage]["peak_mib"] >= 0


def test_generated_scene_declares_the_requested_number_of_colours():
    import ddrlang

    scene = ddrlang.parse(scaling.generated_scene(30))
    assert len(scene.colors) == 30


def test_growth_exponent_of_a_linear_law_is_one():
    n = np.array([1e3, 1e4, 1e5, 1e6])
    assert growth_exponent(n, 3e-6 * n) == pytest.approx(1.0)


def test_least_change_moves_the_picture_less_than_the_paper_where_ddrc_moves_more():
    """saturated on srgb: the paper converges with a smaller change than ddrc's default;
    ddrc --least-change, within the tolerance, moves it less than either, and the checks
    judge both."""
    methods = ["paper (moving)", "ddrc", alternatives.LEAST]
    case = alternatives.run_case(EXAMPLES / "saturated.pov", "srgb", 64, 48, repeats=1,
                                 slow_repeats=1, fd_max_iter=2, max_iter=50, tolerance=0.5,
                                 with_fd=False, methods=methods)
    rows = {r["method"]: r for r in case["rows"]}
    assert list(rows) == methods
    paper, ddrc, least = (rows[m] for m in methods)
    assert paper["status"] == "converged" and ddrc["change_mean"] > paper["change_mean"]
    assert least["status"] == "converged" and least["max_de"] <= 0.5
    assert least["change_mean"] < paper["change_mean"] and least["iterations"] > ddrc["iterations"]
    lines = alternatives.verdicts([case])
    assert any(line.startswith("FAIL saturated on srgb: picture change ddrc") and "light hue drift" in line
               for line in lines)
    assert any(line.startswith(f"PASS saturated on srgb ({alternatives.LEAST}): picture change")
               for line in lines)


def test_the_paper_runs_past_ddrcs_cap_until_it_stops():
    """brand on srgb: the paper's moving target needs hundreds of iterations; it is
    judged where it stops, not at ddrc's cap."""
    methods = ["paper (moving)", "ddrc"]
    capped, free = (alternatives.run_case(EXAMPLES / "brand.pov", "srgb", 64, 48, repeats=1,
                                          slow_repeats=1, fd_max_iter=2, max_iter=50,
                                          tolerance=0.5, with_fd=False, methods=methods,
                                          paper_max_iter=cap)["rows"][0] for cap in (50, 2000))
    assert capped["status"] == "stalled" and capped["iterations"] == 50
    assert free["status"] == "converged" and 50 < free["iterations"] < 2000
    assert free["max_de"] < capped["max_de"] and free["change_mean"] > capped["change_mean"]


@pytest.mark.parametrize("enough,runs", [(float("inf"), 3), (0.0, 1)])
def test_timed_stops_after_a_run_long_enough(enough, runs):
    calls = []
    t = timed(lambda: calls.append(1) or len(calls), 3, enough=enough)
    assert len(t.runs) == len(calls) == runs and t.result == runs


@pytest.mark.povray
def test_bench_scaling_times_ddrc_and_povray_on_one_grid():
    from bench import bench_scaling
    (row,) = bench_scaling.run(True, progress=lambda row: None, counts=[60], mesh=False)
    assert row["objects"] == 60 and 0 < row["setup"] < row["render"]
    assert math.isfinite(row["povray"]) and row["parse"] > 0
    assert 0 <= row["povray_own"] < 10  # POV-Ray's statistics, read from its log
    from bench.common import machine_info
    assert "| 60 spheres |" in bench_scaling.report_markdown([row], "cmd", machine_info())


def test_bench_scaling_mesh_has_the_triangles_it_names():
    from bench import bench_scaling
    vertices, faces = bench_scaling.uv_sphere(8, 5)
    assert len(faces) == 2 * 8 * (5 - 1)
    scene = bench_scaling.mesh_scene_objects(vertices, faces)
    (mesh,) = [obj for obj in scene.objects if obj.shape.kind == "mesh"]
    assert mesh.shape.params["corners"].shape == (len(faces), 3, 3)
    assert f"face_indices {{ {len(faces)}," in bench_scaling.mesh_scene_text(vertices, faces)


def test_bench_devices_times_every_device_its_levers_and_the_two_device_fit():
    from bench import bench_devices
    from tests.icc_profiles import profile_path
    icc = [str(profile_path("default_cmyk"))]
    result = bench_devices.run(n=3000, repeats=1, icc=icc, progress=lambda line: None, fits=False)
    names = [name for name, _ in result["rows"]]
    assert names[-2:] == ["printer", "default_cmyk.icc"]
    levers = {(name, lever): facets for name, lever, facets, _ in result["levers"]}
    assert levers[("default_cmyk.icc", "sampled hull, 1024-point chunks")] == 996
    assert levers[("default_cmyk.icc", "simplified hull, chunks under the threshold")] == 204
    assert levers[("printer", "hull, chunks under the threshold")] == 296
    result["fits"] = bench_devices.fit_times(width=32, height=24, repeats=1)
    assert set(result["fits"]["times"]) == set(bench_devices.FIT_DEVICES)
    both = result["fits"]["times"]["srgb,printer"]
    assert set(both[4]) == {"srgb", "printer"} and max(both[4].values()) <= 0.5
    markdown = bench_devices.report_markdown(result, "python -m bench.bench_devices")
    assert "srgb,printer against srgb alone" in markdown and "| printer | hull," in markdown


def test_solve_vars_times_both_paths_and_every_phase():
    from bench import bench_solve_vars

    row = bench_solve_vars.measure(12, "srgb", 32, 24, repeats=1, dense_max=12)
    assert row["dense"]["status"] == row["sparse"]["status"] == "converged"
    assert row["max_difference"] <= 1e-6
    labels = [label for label, _, _ in bench_solve_vars.PHASES]
    assert set(row["phases"]) == set(labels) and row["phases"]["QP"] > 0
    # the wrappers are gone afterwards
    from solver import ddr
    from solver.constraints import solve_qp
    assert ddr.solve_qp is solve_qp
