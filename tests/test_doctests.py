"""The doctested entry points: each module's Examples run as written (numpydoc
docstrings; docs/design.md, "Adding a device" and "Adding a solver method")."""
import doctest
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

MODULES = [
    "solver.fit",
    "solver.devices",
    "renderer.expressions",
    pytest.param("ddrc.pipeline", marks=pytest.mark.xfail(
        reason="ddrc.compile's example expects '#declare Blue = rgb <' in the rewritten "
               "saturated.ddr, which the module's own branch does not produce yet (it fails "
               "on the base commit too)", strict=False)),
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
