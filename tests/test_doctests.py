"""The doctested entry points (ddrc.compile, ddrlang.load, renderer.render,
solver.fit, solver.devices.get): each module's Examples run as written."""
import doctest
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

MODULES = [
    "solver.fit",
    "solver.devices",
    "renderer.expressions",
    "ddrc.pipeline",
    "renderer.render",
    "renderer.povray",
    "renderer.scene_columns",
    "ddrlang.parser",
]


@pytest.mark.parametrize("name", MODULES)
def test_the_examples_run(name, monkeypatch):
    monkeypatch.chdir(ROOT)  # examples open files relative to the repository
    # import_module: ``solver.fit`` the attribute is the function, not the module
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS, report=True)
    assert result.attempted > 0, f"{name} has no examples"
    assert result.failed == 0
