"""The package graph: each stage knows only the stage before it (docs/design.md).

    grammar   imports nothing of ours
    ddrlang   imports only grammar
    renderer  imports only ddrlang's Scene types (ddrlang.scene)
    solver    imports none of ddrlang, renderer, ddrc
    ddrc      the face: the only package that imports every stage

Imports are read from the source (module level and inside functions alike), so
a lazy import counts as much as an eager one.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
OURS = ("grammar", "ddrlang", "renderer", "solver", "ddrc")
STAGES = {"ddrlang", "renderer", "solver"}

#: package -> the modules of ours (other than its own) it may import
ALLOWED = {
    "grammar": set(),
    "ddrlang": {"grammar"},
    "renderer": {"ddrlang.scene"},
    "solver": set(),
    "ddrc": {"grammar", "ddrlang", "renderer", "solver"},
}


def imported_modules(path: Path) -> set[str]:
    """Every absolute module name ``path`` imports, at any depth of its code."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
            # ``from ddrlang import scene`` imports the module ddrlang.scene
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return names


def ours_imported_by(package: str) -> set[str]:
    """The modules of other packages of ours that ``package`` imports."""
    found = set()
    for path in (ROOT / package).rglob("*.py"):
        for name in imported_modules(path):
            top = name.split(".")[0]
            if top in OURS and top != package:
                found.add(name)
    return found


def permitted(name: str, allowed: set[str]) -> bool:
    """``name`` is an allowed module or inside one; ``from ddrlang.scene import Span``
    also yields the name ``ddrlang.scene.Span``, which is inside ``ddrlang.scene``."""
    return any(name == a or name.startswith(a + ".") for a in allowed)


@pytest.mark.parametrize("package", list(ALLOWED))
def test_a_package_imports_only_the_stages_before_it(package):
    forbidden = sorted(n for n in ours_imported_by(package) if not permitted(n, ALLOWED[package]))
    assert forbidden == [], f"{package} imports {forbidden}"


@pytest.mark.parametrize("package", [p for p in OURS if p != "ddrc"])
def test_only_ddrc_imports_every_stage(package):
    reached = {n.split(".")[0] for n in ours_imported_by(package)} | {package}
    assert not STAGES <= reached


def test_ddrc_imports_every_stage():
    assert STAGES <= {n.split(".")[0] for n in ours_imported_by("ddrc")}


def test_the_graph_test_sees_lazy_imports(tmp_path):
    module = tmp_path / "m.py"
    module.write_text("def f():\n    from renderer import render\n    import solver.fit\n")
    assert {"renderer", "renderer.render", "solver.fit"} <= imported_modules(module)


def test_the_distribution_holds_every_package_of_ours():
    """The installed command imports what the wheel holds, not the checkout (a
    subpackage left out of it fails only there)."""
    import fnmatch
    import tomllib

    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    include = config["tool"]["setuptools"]["packages"]["find"]["include"]
    packages = {".".join(path.parent.relative_to(ROOT).parts)
                for top in OURS for path in (ROOT / top).rglob("__init__.py")}
    assert packages and all(any(fnmatch.fnmatch(p, pattern) for pattern in include)
                            for p in packages)
