"""renderer.shapes: the Shape interface, its registry, and the tracer's terms."""
import re

import numpy as np
import pytest
from shape_cases import ONE_OF_EACH

import ddrlang
from ddrlang import transforms
from ddrlang.evaluate_objects import ObjectEvaluator
from ddrlang.stream import SourceFile
from ddrlang.parser import _parser
from ddrlang.scene import Object, ShapeSpec, Texture
from renderer.render import (MIN_ISECT_DEPTH, BackgroundTerm, BaseTerm, HighlightTerm,
                             PigmentLightTerm)
from renderer.shapes import SHAPES, Bounded, Shape, make_shape, register

TRANSFORMS = {
    "identity": np.eye(4),
    "moved": transforms.translation((0.4, -0.3, 0.7)),
    "similar": transforms.translation((0.2, 0.1, -0.5)) @ transforms.rotation((20, 35, -10))
    @ transforms.scaling((1.7, 1.7, 1.7)),
    "stretched": transforms.rotation((-15, 40, 25)) @ transforms.scaling((1.6, 0.5, 1.1)),
}


def _grammar_shapes() -> set[str]:
    """The grammar's object alternatives that are primitives (not unions or copies)."""
    objects = {rule.expansion[0].name for rule in _parser().rules if rule.origin.name == "object"}
    return objects - {"csg", "object_ref"}


def test_the_registry_has_exactly_the_grammars_shapes():
    assert set(SHAPES) == _grammar_shapes()
    evaluator_entries = (set(ObjectEvaluator(SourceFile("<string>", ""), 1, 1)._object)
                         - {"csg", "object_ref", "other_block"})
    assert evaluator_entries == set(SHAPES)
    assert set(ONE_OF_EACH) == set(SHAPES)  # the tables below cover every shape
    assert all(cls.kind == kind and issubclass(cls, Shape) for kind, cls in SHAPES.items())


def _random_rays(rng, n):
    origin = rng.uniform(-5.0, 5.0, size=(n, 3))
    direction = rng.uniform(-1.5, 1.5, size=(n, 3)) - origin  # mostly towards the shape
    return origin, direction / np.linalg.norm(direction, axis=1)[:, None]


@pytest.mark.parametrize("transform", TRANSFORMS.values(), ids=TRANSFORMS.keys())
@pytest.mark.parametrize("kind", sorted(SHAPES))
def test_bounds_and_the_bounding_sphere_hold_every_hit(kind, transform):
    _, spec = ONE_OF_EACH[kind]
    shape = SHAPES[kind].create(spec.params, transform)
    origin, direction = _random_rays(np.random.default_rng(11), 20000)
    t, _ = shape.intersect(origin, direction, MIN_ISECT_DEPTH)
    hit = np.isfinite(t)
    assert hit.sum() > 500
    point = origin[hit] + t[hit, None] * direction[hit]
    box = shape.bounds()
    if box is None:  # unbounded: no cull either
        assert shape.bounding_sphere() is None
        assert not isinstance(make_shape(Object(spec, transform, Texture())), Bounded)
        return
    lower, upper = box
    tolerance = 1e-9 * (1.0 + np.abs(point))
    assert np.all(point >= lower - tolerance) and np.all(point <= upper + tolerance)
    centre, radius = shape.bounding_sphere()
    assert np.all(np.linalg.norm(point - centre, axis=1) <= radius * (1 + 1e-9) + 1e-9)


@pytest.mark.parametrize("kind", sorted(SHAPES))
def test_the_parser_builds_what_the_registered_class_reads(kind):
    """Each evaluator entry's parameters are the ones its renderer class reads."""
    text, spec = ONE_OF_EACH[kind]
    (obj,) = ddrlang.parse(text).objects
    assert obj.shape.kind == kind
    assert set(obj.shape.params) == set(spec.params)
    make_shape(obj)


def test_a_shape_the_renderer_does_not_have_is_named_in_the_error():
    obj = Object(ShapeSpec("sphere_sweep", {"radius": 4.0}), np.eye(4), Texture())
    message = f"the renderer has no shape 'sphere_sweep' (it has {', '.join(sorted(SHAPES))})"
    with pytest.raises(ValueError, match=re.escape(message)):
        make_shape(obj)


def test_a_keyword_takes_one_class():
    with pytest.raises(ValueError, match="two shape classes for 'sphere'"):
        register("sphere")(type("OtherSphere", (), {}))
    assert SHAPES["sphere"].__name__ == "Sphere"


def test_the_default_bounding_sphere_holds_the_bounds():
    class Unit(Shape):
        create = intersect = normal = contains = None

        def bounds(self):
            return np.array([-1.0, 0.0, 2.0]), np.array([1.0, 2.0, 4.0])

    centre, radius = Unit().bounding_sphere()
    np.testing.assert_array_equal(centre, [0.0, 1.0, 3.0])
    assert radius == pytest.approx(np.sqrt(3.0))


def test_terms_are_memo_keys_by_value():
    assert PigmentLightTerm(1) == PigmentLightTerm(1)
    assert hash(HighlightTerm(2)) == hash(HighlightTerm(2))
    keys = {BackgroundTerm(), BaseTerm(), PigmentLightTerm(0), HighlightTerm(0),
            PigmentLightTerm(1), BaseTerm()}
    assert len(keys) == 5


def test_a_cone_missed_across_its_axis_raises_nothing():
    """A ray across a cone's axis (no z in the cone's space) that misses it has no root:
    its distance is inf, and inf times that zero must not reach the arithmetic checks
    (incdemo/logo.pov's orthographic camera)."""
    shape = SHAPES["cone"].create({"base": np.zeros(3), "base_radius": 1.0,
                                   "cap": np.array([0.0, 0.0, 2.0]), "cap_radius": 0.5,
                                   "open": False}, np.eye(4))
    origin = np.array([[-5.0, 3.0, 1.0], [-5.0, 0.0, 1.0]])
    direction = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    with np.errstate(over="raise", divide="raise", invalid="raise", under="ignore"):
        t, _ = shape.intersect(origin, direction, MIN_ISECT_DEPTH)
    assert np.isinf(t[0]) and np.isfinite(t[1])
