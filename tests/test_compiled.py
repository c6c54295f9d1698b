"""The renderer's compiled kernels are cached per user, and their first compilation
is announced (renderer/compiled.py): whichever kernel a scene loads first."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
KERNELS = ["renderer.bvh_kernel", "renderer.patterns._noise_kernels",
           "renderer.shapes._mesh_kernel", "renderer.shapes._blob_kernel",
           "renderer.shapes._height_field_kernel", "renderer.shapes._superellipsoid_kernel",
           "renderer.shapes._julia_kernel", "renderer.shapes._loose_kernel"]


@pytest.mark.parametrize("module", KERNELS)
def test_a_kernel_imported_first_caches_in_the_users_folder(module, tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    run = subprocess.run([sys.executable, "-c", f"import {module}, numba.core.config as c; "
                          "print(c.CACHE_DIR)"], cwd=ROOT, env=env, capture_output=True,
                         text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == str(tmp_path / "ddrc" / "numba")
    assert "ddrc: compiling" in run.stderr  # an empty cache: the first compilation is said
