"""Shared test fixtures.  Tests that need POV-Ray use the ``povray`` marker and
are skipped, with the reason, where the binary is missing (CI installs it)."""
from pathlib import Path

import pytest

from renderer.povray import povray_executable

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


def pytest_collection_modifyitems(config, items):
    if povray_executable() is not None:
        return
    skip = pytest.mark.skip(reason="povray 3.7 is not installed (apt-get install povray); "
                                   ".ci/run installs it so CI runs these")
    for item in items:
        if "povray" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(autouse=True, scope="session")
def icc_cache_in_a_temporary_folder(tmp_path_factory):
    """The sampled ICC gamuts go to a folder of this run, not the user's cache."""
    import os
    previous = os.environ.get("DDRC_CACHE_DIR")
    os.environ["DDRC_CACHE_DIR"] = str(tmp_path_factory.mktemp("icc-cache"))
    yield
    if previous is None:
        del os.environ["DDRC_CACHE_DIR"]
    else:
        os.environ["DDRC_CACHE_DIR"] = previous
