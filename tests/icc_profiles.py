"""The ICC profiles of Debian packages the tests use (.ci/run installs them); tests
that need one skip, saying which package, where it is missing."""
from pathlib import Path

import pytest

#: name -> (path, Debian package)
PROFILES = {
    "default_cmyk": ("/usr/share/color/icc/ghostscript/default_cmyk.icc", "libgs-common"),
    "sRGB": ("/usr/share/color/icc/sRGB.icc", "icc-profiles-free"),
    "AdobeRGB": ("/usr/share/color/icc/compatibleWithAdobeRGB1998.icc", "icc-profiles-free"),
    "LStar-RGB": ("/usr/share/color/icc/LStar-RGB.icc", "icc-profiles-free"),
    "Gray": ("/usr/share/color/icc/Gray.icc", "icc-profiles-free"),
    "ITULab": ("/usr/share/color/icc/ITULab.icc", "icc-profiles-free"),
}

RGB_PROFILES = ["sRGB", "AdobeRGB", "LStar-RGB"]


def profile_path(name: str) -> Path:
    """The profile's path, or a skip naming the package that ships it."""
    path, package = PROFILES[name]
    if not Path(path).exists():
        pytest.skip(f"{path} is missing: apt-get install {package} (.ci/run does)")
    return Path(path)
