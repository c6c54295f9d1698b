"""renderer.render: the symbolic tracer's own behaviour (no povray needed)."""
import importlib
from pathlib import Path

import numpy as np
import pytest

import ddrlang
from ddrlang.scene import Color, Object, Texture
from renderer import polynomial, render
from renderer.expressions import PixelExpressions
from renderer.render import MIN_ISECT_DEPTH
from renderer.shapes import make_shape
from shape_cases import box, cylinder, plane, sphere, triangle

# ``renderer.render`` is the exported function; the module behind it:
tracer_module = importlib.import_module("renderer.render")

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "tests" / "scenes"


def scene(name: str, width: int = 40, height: int = 30):
    path = SCENES / name if (SCENES / name).exists() else ROOT / "examples" / name
    return ddrlang.parse(path.read_text(), str(path), width, height)


def with_values(sc, new_values: dict[str, np.ndarray]):
    """The same scene with declared colours set to ``new_values``."""
    for name, value in new_values.items():
        sc.colors[name].value = np.asarray(value, dtype=np.float64)
    return sc


def column_values(expressions: PixelExpressions, sc) -> np.ndarray:
    return sc.symbol_values()[expressions.symbol_ids]


# -- evaluate() at new colours is the picture of the changed scene ----------------------

NEW_COLOURS = [
    ("roles.ddr", {"Sun": [0.7, 1.1, 0.9], "Sea": [0.5, 0.2, 0.35]}),   # light+pigment+reflection
    ("reflection_color.ddr", {"Tint": [0.9, 0.3, 0.7], "Ball": [0.8, 0.6, 0.1],
                              "Sky": [0.1, 0.6, 0.2], "Lamp": [2.0, 0.5, 1.0]}),
    ("mirror.pov", {"Ball": [0.2, 0.9, 0.4], "Glass": [0.5, 0.95, 0.7], "Lamp": [0.9, 1.4, 1.0]}),
    ("metallic.ddr", {"Gold": [0.3, 0.8, 0.95], "Lamp": [0.6, 1.0, 1.6]}),
    ("ambient.ddr", {"Clay": [0.1, 0.9, 0.5], "Glow": [1.5, 0.2, 0.1]}),
    ("emission.ddr", {"Neon": [0.9, 0.1, 0.3], "Warm": [0.1, 0.2, 2.0]}),
    ("fade.ddr", {"Bulb": [0.2, 2.0, 0.7], "Blue": [1.0, 1.0, 0.1]}),
]


@pytest.mark.parametrize("name,new", NEW_COLOURS, ids=[n for n, _ in NEW_COLOURS])
def test_evaluate_at_new_colours_equals_a_render_of_the_changed_scene(name, new):
    original = scene(name)
    expressions = render(original)
    changed = with_values(scene(name), new)
    direct = render(changed)
    np.testing.assert_array_equal(direct.symbol_ids, expressions.symbol_ids)
    predicted = expressions.evaluate(column_values(expressions, changed))
    np.testing.assert_allclose(predicted, direct.evaluate(), rtol=1e-9, atol=1e-12)
    assert np.abs(predicted - expressions.evaluate()).max() > 1e-3  # the colours mattered


def test_a_reflected_colour_enters_pixels_as_a_product():
    """The ball seen in the tinted mirror is a product of Ball and Tint (and more)."""
    sc = scene("reflection_color.ddr")
    expressions = render(sc)
    column = {n: k for k, n in enumerate(expressions.symbol_names) if n is not None}
    assert any({column["Ball"], column["Tint"]} <= set(m) for m in expressions.monomials)
    assert tuple(sorted((column["Tint"], column["Sky"]))) in expressions.monomials


# -- what the tracer leaves out ----------------------------------------------------------

def test_shadowless_lights_trace_no_shadow_rays():
    stats = {}
    render(scene("shadowless.ddr"), stats=stats)
    everything_shadowless = scene("shadowless.ddr")
    everything_shadowless.lights = [light for light in everything_shadowless.lights if light.shadowless]
    stats_fill = {}
    render(everything_shadowless, stats=stats_fill)
    assert stats["shadow_rays"] > 0
    assert stats_fill.get("shadow_rays", 0) == 0


def test_no_reflection_rays_without_reflection_or_beyond_max_trace_level():
    for name, expected_zero in [("phong.ddr", True), ("trace_level_1.ddr", True),
                                ("trace_level_2.ddr", False)]:
        stats = {}
        render(scene(name), stats=stats)
        assert (stats["reflection_rays"] == 0) == expected_zero, name


def test_adc_bailout_cuts_reflection_chains():
    strict, loose = {}, {}
    sc = scene("adc_bailout.ddr")
    render(sc, stats=strict)
    sc.settings = type(sc.settings)(sc.settings.ambient_light, sc.settings.max_trace_level, 1e-6)
    render(sc, stats=loose)
    assert 0 < strict["reflection_rays"] < loose["reflection_rays"]


def test_no_highlight_work_where_phong_and_specular_are_zero(monkeypatch):
    calls = []
    original = tracer_module.phong_factor
    monkeypatch.setattr(tracer_module, "phong_factor",
                        lambda *args: calls.append(1) or original(*args))
    stats = {}
    render(scene("diffuse.ddr"), stats=stats)
    assert calls == [] and "phong_evaluations" not in stats and "specular_evaluations" not in stats
    render(scene("phong.ddr"))
    assert calls


def test_zero_ambient_and_emission_leave_no_terms_and_unused_symbols_are_dropped():
    sc = ddrlang.parse("""#version 3.7;
global_settings { assumed_gamma 1.0 }
#declare Unused = rgb <0.3, 0.2, 0.1>;
#declare Paint = rgb <0.5, 0.6, 0.7>;
camera { location <0, 0, -3> look_at <0, 0, 0> }
light_source { <2, 3, -4> color rgb <1, 0.9, 0.8> }
sphere { <0, 0, 0>, 1 pigment { color Paint } finish { ambient 0 diffuse 0.7 } }
""", width=16, height=12)
    expressions = render(sc)
    ambient_light = sc.settings.ambient_light.terms[0][1]
    assert ambient_light not in expressions.symbol_ids
    assert sc.colors["Unused"].id not in expressions.symbol_ids
    assert [m for m in expressions.monomials if len(m) != 2] == []  # only Paint * light


# -- sampling, tiles, determinism ------------------------------------------------------

def test_aa_is_the_average_of_a_regular_subpixel_grid():
    """aa=2 samples are the pixel centres of the image at twice the resolution."""
    sc = scene("union.ddr")
    coarse = render(sc, 20, 15, aa=2).evaluate()
    fine = render(sc, 40, 30).evaluate()
    np.testing.assert_allclose(coarse, fine.reshape(15, 2, 20, 2, 3).mean(axis=(1, 3)),
                               rtol=1e-12, atol=1e-14)


def test_tiles_do_not_change_the_result_and_progress_reaches_the_end():
    sc = scene("reflection.ddr")
    whole = render(sc, 30, 20)
    calls = []
    tiled = render(sc, 30, 20, progress=lambda done, total: calls.append((done, total)),
                   batch_rays=64)
    assert calls[-1] == (20, 20) and len(calls) == 10
    assert [done for done, _ in calls] == sorted(done for done, _ in calls)
    np.testing.assert_allclose(tiled.evaluate(), whole.evaluate(), rtol=1e-13, atol=1e-15)


def test_coefficient_count_does_not_grow_with_aa():
    sc = scene("box.ddr")
    one = render(sc, 24, 18, aa=1)
    three = render(sc, 24, 18, aa=3)
    assert three.coefficients.shape == (24 * 18, len(three.monomials))
    assert three.coefficients.has_canonical_format
    assert three.coefficients.nnz <= 2 * one.coefficients.nnz


def test_render_is_deterministic():
    sc = scene("mirror.pov")
    a, b = render(sc, aa=2, width=16, height=12), render(sc, aa=2, width=16, height=12)
    assert a.monomials == b.monomials
    assert (a.coefficients != b.coefficients).nnz == 0


def test_defaults_to_the_scene_size_and_rejects_bad_sizes():
    sc = scene("ambient.ddr", width=12, height=9)
    expressions = render(sc)
    assert (expressions.width, expressions.height) == (12, 9)
    assert expressions.evaluate().shape == (9, 12, 3)
    with pytest.raises(ValueError, match="width, height, aa"):
        render(sc, 0, 9)


def test_an_empty_scene_is_its_background():
    sc = ddrlang.parse("""#version 3.7;
global_settings { assumed_gamma 1.0 }
#declare Sky = rgb <0.2, 0.4, 0.6>;
camera { location <0, 0, -3> look_at <0, 0, 0> }
background { color Sky }
""", width=8, height=6)
    image = render(sc).evaluate()
    np.testing.assert_allclose(image, np.broadcast_to([0.2, 0.4, 0.6], image.shape))


def test_save_and_load_keep_the_expressions(tmp_path):
    expressions = render(scene("roles.ddr"))
    expressions.save(tmp_path / "roles.npz")
    loaded = PixelExpressions.load(tmp_path / "roles.npz")
    assert loaded.monomials == expressions.monomials
    assert loaded.symbol_names == expressions.symbol_names
    np.testing.assert_array_equal(loaded.evaluate(), expressions.evaluate())


# -- shapes and polynomials, without a parser ------------------------------------------

def _translate(x, y, z):
    m = np.eye(4)
    m[:3, 3] = [x, y, z]
    return m


def _scale(x, y, z):
    return np.diag([x, y, z, 1.0])


SHAPE_CASES = [
    # shape, transform, expected t along +z from (0,0,-5), expected normal (unflipped)
    (sphere(np.zeros(3), 1.0), np.eye(4), 4.0, [0, 0, -1]),
    (sphere(np.zeros(3), 1.0), _scale(1, 1, 2), 3.0, [0, 0, -1]),              # ellipsoid
    (plane(np.array([0.0, 0.0, 1.0]), 2.0), np.eye(4), 7.0, [0, 0, 1]),
    (plane(np.array([0.0, 0.0, 1.0]), 2.0), _translate(0, 0, -1), 6.0, [0, 0, 1]),
    (box(np.array([-1.0, -1, -1]), np.array([1.0, 1, 1])), _translate(0, 0, 1), 5.0, [0, 0, -1]),
    (box(np.array([-1.0, -1, -1]), np.array([1.0, 1, 1])), _scale(1, 1, 3), 2.0, [0, 0, -1]),
    (cylinder(np.array([0.0, 0, -1]), np.array([0.0, 0, 1]), 0.5), np.eye(4), 4.0, [0, 0, -1]),
    (cylinder(np.array([-1.0, 0, 0]), np.array([1.0, 0, 0]), 0.5), np.eye(4), 4.5, [0, 0, -1]),
    (triangle(np.array([-1.0, -1, 0]), np.array([1.0, -1, 0]), np.array([0.0, 1, 0])), np.eye(4),
     5.0, [0, 0, -1]),                                   # POV-Ray's (a-b) x (c-b)
]


@pytest.mark.parametrize("shape,transform,t_expected,normal_expected", SHAPE_CASES,
                         ids=[f"{c[0].kind}-{i}" for i, c in enumerate(SHAPE_CASES)])
def test_each_shape_kind_hits_where_geometry_says(shape, transform, t_expected, normal_expected):
    intersector = make_shape(Object(shape, transform, Texture()))
    origin = np.array([[0.0, 0.0, -5.0], [0.0, 40.0, -5.0]])  # the second ray misses
    direction = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    t, part = intersector.intersect(origin, direction, MIN_ISECT_DEPTH)
    assert t[0] == pytest.approx(t_expected, abs=1e-12)
    if shape.kind != "plane":
        assert t[1] == np.inf
    point = origin[:1] + t[:1, None] * direction[:1]
    normal = intersector.normal(point, None if part is None else part[:1])
    np.testing.assert_allclose(normal[0], normal_expected, atol=1e-12)


@pytest.mark.parametrize("shape", [sphere(np.zeros(3), 1.0),
                                   box(np.array([-1.0, -1, -1]), np.array([1.0, 1, 1])),
                                   cylinder(np.array([0.0, -1, 0]), np.array([0.0, 1, 0]), 1.0)])
def test_a_ray_leaving_a_surface_does_not_hit_it_again(shape):
    intersector = make_shape(Object(shape, np.eye(4), Texture()))
    origin = np.array([[0.0, 0.0, -1.0]])  # on the surface, leaving it
    t, _ = intersector.intersect(origin, np.array([[0.0, 0.0, -1.0]]), MIN_ISECT_DEPTH)
    assert t[0] == np.inf
    t, _ = intersector.intersect(origin, np.array([[0.0, 0.0, 1.0]]), MIN_ISECT_DEPTH)
    assert t[0] == pytest.approx(2.0)  # going in, it finds the far side


@pytest.mark.parametrize("shape", [box(np.array([-1.0, -1, -1]), np.array([1.0, 1, 1])),
                                   cylinder(np.array([0.0, -1, 0]), np.array([0.0, 1, 0]), 1.0),
                                   triangle(np.array([-1.0, -1, 0]), np.array([1.0, -1, 0]),
                                            np.array([0.0, 1, 0])),
                                   sphere(np.array([0.0, 0.5, 0.0]), 1.2)],
                         ids=["box", "cylinder", "triangle", "sphere"])
@pytest.mark.parametrize("start", [True, False], ids=["from-the-point", "towards-the-point"])
@pytest.mark.parametrize("transform", [_translate(0.3, 0.2, 0.0), _scale(1.5, 0.7, 1.0)],
                         ids=["moved", "stretched"])
def test_rays_through_one_point_hit_what_they_hit_without_it(shape, start, transform):
    """``through`` (the camera, or a light) only lets bounded shapes cull faster."""
    intersector = make_shape(Object(shape, transform, Texture()))
    rng = np.random.default_rng(5)
    point = np.array([0.5, 1.5, -6.0])
    others = rng.uniform(-3, 3, size=(4000, 3))
    direction = others - point if start else point - others
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    origin = np.broadcast_to(point, others.shape) if start else others
    t, part = intersector.intersect(origin, direction, MIN_ISECT_DEPTH)
    t_through, part_through = intersector.intersect(origin, direction, MIN_ISECT_DEPTH, point)
    t_exact, _ = intersector.shape.intersect(origin, direction, MIN_ISECT_DEPTH)  # no bound
    assert np.isfinite(t).sum() > 100  # some rays hit
    assert np.array_equal(t, t_exact)
    assert np.array_equal(t, t_through)
    hit = np.isfinite(t)
    assert part is None or np.array_equal(part[hit], part_through[hit])


def test_open_cylinders_have_no_caps():
    capped = make_shape(Object(cylinder(np.zeros(3), np.array([0.0, 0, 1]), 1.0), np.eye(4), Texture()))
    open_ = make_shape(Object(cylinder(np.zeros(3), np.array([0.0, 0, 1]), 1.0, open=True),
                              np.eye(4), Texture()))
    origin, direction = np.array([[0.2, 0.0, -3.0]]), np.array([[0.0, 0.0, 1.0]])
    assert capped.intersect(origin, direction, MIN_ISECT_DEPTH)[0][0] == pytest.approx(3.0)
    assert open_.intersect(origin, direction, MIN_ISECT_DEPTH)[0][0] == np.inf


def test_colour_products_expand_into_sorted_monomials():
    pigment = Color(((0.5, 3), (2.0, 1)))
    light = Color(((1.0, 2),))
    product = polynomial.multiply(polynomial.from_color(pigment), polynomial.from_color(light),
                                  polynomial.from_color(pigment))
    assert product == {(2, 3, 3): 0.25, (1, 2, 3): 2.0, (1, 1, 2): 4.0}
    assert polynomial.multiply() == polynomial.ONE
    assert polynomial.from_color(Color()) == {}


@pytest.mark.parametrize("direction,normal", [([2.0, 0.0, 4.0], [0, 0, -1]), ([4.0, 0.0, 2.0], [-1, 0, 0])])
def test_a_ray_through_a_box_edge_takes_the_face_it_is_steeper_towards(direction, normal):
    """POV-Ray's CLOSE_TOLERANCE tie-break (boxes.cpp): both faces are hit at the same depth."""
    intersector = make_shape(Object(box(np.array([-1.0, -1, -1]), np.array([1.0, 1, 1])), np.eye(4),
                                    Texture()))
    d = np.array([direction]) / np.linalg.norm(direction)
    origin = np.array([[-1.0, 0.0, -1.0]]) - 3.0 * d  # passes exactly through the edge x=-1, z=-1
    t, part = intersector.intersect(origin, d, MIN_ISECT_DEPTH)
    assert t[0] == pytest.approx(3.0)
    np.testing.assert_allclose(intersector.normal(origin + t[:, None] * d, part)[0], normal)


def test_parallel_workers_give_bitwise_the_same_expressions():
    sc = scene("reflection_color.ddr")
    serial = render(sc, 40, 30, batch_rays=200)
    parallel = render(sc, 40, 30, batch_rays=200, workers=2)
    assert parallel.monomials == serial.monomials
    assert (parallel.coefficients != serial.coefficients).nnz == 0


def test_a_ray_through_a_triangle_edge_hits_it():
    """triangle.cpp rejects only points strictly outside an edge."""
    intersector = make_shape(Object(triangle(np.array([0.0, 0, 0]), np.array([1.0, 0, 0]),
                                             np.array([0.0, 1, 0])), np.eye(4), Texture()))
    origin = np.array([[0.5, 0.0, -1.0], [0.5, -1e-9, -1.0]])
    t, _ = intersector.intersect(origin, np.array([[0.0, 0.0, 1.0]] * 2), MIN_ISECT_DEPTH)
    assert t.tolist() == [1.0, np.inf]


def test_an_error_in_one_tile_stops_the_tiles_not_yet_started(monkeypatch):
    import importlib

    module = importlib.import_module("renderer.render")
    started = []
    original = module._TileJob.run

    def failing_run(self, tracer, rows):
        started.append(rows.start)
        if rows.start == 0:
            raise RuntimeError("tile failed")
        return original(self, tracer, rows)

    monkeypatch.setattr(module._TileJob, "run", failing_run)
    with pytest.raises(RuntimeError, match="tile failed"):
        render(scene("reflection_color.ddr"), 40, 300, batch_rays=40, workers=2)
    assert len(started) < 300 // 2  # most of the 300 one-row tiles were never traced


@pytest.mark.parametrize("cpus, workers, tiles, expected", [
    ({0}, None, 10, 1),        # taskset -c 0: one thread
    ({0, 1}, None, 10, 2),     # one per CPU the process may use
    ({0, 1}, None, 1, 1),      # never more than there are tiles
    ({0, 1}, 4, 10, 4),        # an explicit number wins
    ({0, 1}, 0, 10, 1),
])
def test_tile_threads_follow_the_cpus_the_process_may_use(monkeypatch, cpus, workers, tiles, expected):
    import importlib

    module = importlib.import_module("renderer.render")
    monkeypatch.setattr(module.os, "sched_getaffinity", lambda pid: cpus, raising=False)
    assert module.worker_count(workers, tiles) == expected


@pytest.mark.parametrize("helper, args", [
    ("take_rows", (np.array([4, 0, 4, 2]),)),
    ("times", (np.arange(9.0).reshape(3, 3) / 7.0,)),
])
def test_vector_helpers_give_row_major_results_in_the_input_layout(helper, args):
    """The tracer's arrays are column-major (renderer/vectors.py): the helpers keep that
    layout and compute exactly what they compute on row-major arrays."""
    from renderer import vectors

    rows = np.random.default_rng(1).normal(size=(5, 3))
    expected = getattr(vectors, helper)(rows, *args)
    got = getattr(vectors, helper)(np.asfortranarray(rows), *args)
    assert got.flags.f_contiguous and not got.flags.c_contiguous
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-15)


def test_camera_rays_are_column_major_unit_vectors():
    from renderer.camera import primary_rays

    scene = ddrlang.parse("camera { location <0, 1, -4> look_at <0, 0, 0> }", width=8, height=6)
    origin, direction, pixel = primary_rays(scene.camera, 8, 6, range(2, 5), aa=2)
    assert direction.flags.f_contiguous and origin.flags.f_contiguous
    np.testing.assert_allclose(np.linalg.norm(direction, axis=1), 1.0, atol=1e-15)
    assert np.array_equal(pixel, np.repeat(np.arange(16, 40), 4))
