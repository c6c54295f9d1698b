"""The device and method registries (docs/design.md, "Adding a device" and
"Adding a solver method"): order, unknown names, a device without half-spaces,
and every method status with its text."""
import numpy as np
import pytest
import scipy.sparse as sp

from renderer.expressions import PixelExpressions, Symbol
from solver import FitStatus, fit
from solver import devices, methods
from solver.devices import DEVICES, UnknownNameError
from solver.devices.monitor import Monitor
from solver.methods import METHODS, TERMINATION_MESSAGES, MethodResult, MethodStatus


def test_devices_are_listed_in_registration_order():
    assert list(DEVICES) == ["srgb", "p3", "adobergb", "rec2020", "crt", "printer"]
    assert [name for name, _ in devices.list_devices()] == list(DEVICES)
    assert all(entry.description == devices.get(name).description
               for name, entry in DEVICES.items())


def test_every_device_follows_the_protocol():
    for name in DEVICES:
        assert isinstance(devices.get(name), devices.Device)
        assert devices.get(name).halfspaces() is not None  # every ddrc device is a polytope


def test_methods_are_listed_in_registration_order():
    assert list(METHODS) == ["ddr", "paper", "penalty"]
    assert all(callable(entry.solve) for entry in METHODS.values())


def test_an_unknown_device_names_the_known_ones():
    with pytest.raises(UnknownNameError) as error:
        devices.get("plotter")
    assert str(error.value) == ("unknown device 'plotter'; known devices: srgb, p3, adobergb, "
                                "rec2020, crt, printer")


@pytest.mark.parametrize("keyword,value,listing", [("method", "newton", "ddr, paper, penalty"),
                                                   ("target", "sliding", "moving, fixed")])
def test_an_unknown_method_or_target_names_the_known_ones(keyword, value, listing):
    with pytest.raises(UnknownNameError) as error:
        fit(picture(), devices.get("srgb"), **{keyword: value})
    assert isinstance(error.value, ValueError) and isinstance(error.value, KeyError)
    assert str(error.value) == f"unknown {keyword} {value!r}; known: {listing}"


def test_every_status_has_its_text():
    assert set(TERMINATION_MESSAGES) == set(MethodStatus)
    fields = MethodResult(None, None, MethodStatus.CONVERGED, 3, 50, mu=10.0).fields()
    for status, text in TERMINATION_MESSAGES.items():
        assert text.format(**fields) and "{" not in text.format(**fields)
    for entry in METHODS.values():
        assert set(entry.messages) <= set(MethodStatus)
        for status in MethodStatus:
            assert entry.message(MethodResult(None, None, status, 3, 50, mu=10.0))


def test_the_texts_are_the_methods_reasons():
    def text(method, status, **fields):
        result = MethodResult(None, None, status, fields.get("iterations", 0),
                              fields.get("max_iter", 0), fields.get("mu"))
        return METHODS[method].message(result)

    assert text("ddr", MethodStatus.CONVERGED) == "converged"
    assert (text("ddr", MethodStatus.MAX_ITER, max_iter=50)
            == text("penalty", MethodStatus.MAX_ITER, max_iter=50)
            == "the tolerance was not reached in 50 iterations")
    assert (text("paper", MethodStatus.MAX_ITER, max_iter=50)
            == "the paper's method did not reach the tolerance in 50 iterations")
    assert (text("paper", MethodStatus.STEP_NEGLIGIBLE, iterations=7)
            == "the paper's step is negligible after 7 iterations")
    assert (text("penalty", MethodStatus.LINE_SEARCH_FAILED, iterations=4, mu=1e4)
            == "no step lowers the merit after 4 iterations (mu 1e+04)")
    assert text("ddr", MethodStatus.TRUST_REGION_STALLED, iterations=9) == (
        "stalled after 9 iterations: no step within the trust region lowers the gamut error "
        "or the picture change")


# -- a device whose gamut has no half-space form ------------------------------------

class Ball(Monitor):
    """A toy gamut: the ball of radius 0.5 about mid-grey in linear sRGB."""

    kind = "toy"

    def __init__(self, name, description):
        super().__init__("srgb", description)  # sRGB's colorimetry
        self.name = name

    def _build_affine(self, working_space):
        return devices.get("srgb").affine(working_space)

    def project(self, x):
        x = np.asarray(x, dtype=np.float64)
        d = x - 0.5
        norm = np.linalg.norm(d, axis=-1, keepdims=True)
        return np.where(norm > 0.5, 0.5 + d * (0.5 / np.maximum(norm, 1e-300)), x)

    def contains(self, x, tol=1e-9):
        return np.linalg.norm(np.asarray(x, dtype=np.float64) - 0.5, axis=-1) <= 0.5 + tol

    def halfspaces(self):
        return None


@pytest.fixture
def ball():
    devices.register("ball", "a toy ball gamut (no half-spaces)", Ball)
    try:
        yield devices.get("ball")
    finally:
        devices.unregister("ball")
    assert "ball" not in DEVICES


def picture():
    """One pixel: a locked lamp of 1.5 on a paint, out of the sRGB cube and the ball."""
    lamp = Symbol(0, "Lamp", np.array([1.5, 1.5, 1.5]))
    paint = Symbol(1, "Paint", np.array([0.8, 0.4, 0.2]), variable=True, upper=np.ones(3))
    return PixelExpressions(1, 1, (lamp, paint), [(0, 1)], sp.csr_matrix([[1.0]]))


def test_a_registered_device_is_listed_and_built_once(ball):
    assert devices.list_devices()[-1] == ("ball", "a toy ball gamut (no half-spaces)")
    assert devices.get("ball") is ball and ball.name == "ball"
    assert isinstance(ball, devices.Device)


def test_a_method_that_needs_halfspaces_refuses_a_device_without_them(ball):
    with pytest.raises(methods.NoHalfspacesError) as error:
        fit(picture(), ball, method="ddr")
    message = str(error.value)
    assert "'ddr'" in message and "'ball'" in message and "half-spaces" in message
    assert "paper, penalty" in message  # the methods that take it
    assert isinstance(error.value, ValueError)


@pytest.mark.parametrize("method", ["paper", "penalty"])
def test_the_other_methods_fit_a_device_without_halfspaces(ball, method):
    result = fit(picture(), ball, method=method)
    assert result.status == FitStatus.CONVERGED
    assert result.final.max_de <= 0.5


def test_a_device_cannot_be_registered_twice():
    with pytest.raises(ValueError, match="registered already"):
        devices.register("srgb", "again", Monitor)


def test_the_solver_imports_none_of_the_other_packages():
    import ast
    from pathlib import Path

    root = Path(devices.__file__).resolve().parents[1]
    for path in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = ([alias.name for alias in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) and not node.level
                     else [])
            assert not [n for n in names if n.split(".")[0] in {"ddrlang", "renderer", "ddrc"}], path
